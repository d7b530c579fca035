//! Variants of the experiment where the paper leaves a choice open: each re-runs the whole
//! grid with one change to every problem, into its own subdirectory of `--out`.

use stamp_core::Problem;
use stamp_core::problem::HaveSolution;

/// One change to the paper's protocol.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variant {
    /// HaveSolution answered by any recorded chain of plans (`have_solution = "any_chain"`).
    AnyChain,
    /// Plans recorded as the planner found them, without shortcutting (`simplify = false`).
    NoShortcut,
    /// RRT-Connect range 0.2 of each space's extent (the crate's default).
    Range02,
    /// RRT-Connect range 0.05 of each space's extent.
    Range005,
    /// Each problem's task edges declared in the reverse order (ties go the other way).
    ReversedEdges,
}

impl Variant {
    /// Every variant, in the order of the comparison table.
    pub const ALL: [Variant; 5] = [
        Self::AnyChain,
        Self::NoShortcut,
        Self::Range02,
        Self::Range005,
        Self::ReversedEdges,
    ];

    /// The name on the command line and of its output directory.
    pub fn name(self) -> &'static str {
        match self {
            Self::AnyChain => "any-chain",
            Self::NoShortcut => "no-shortcut",
            Self::Range02 => "range-0.2",
            Self::Range005 => "range-0.05",
            Self::ReversedEdges => "reversed-edges",
        }
    }

    /// What it changes, in words.
    pub fn description(self) -> &'static str {
        match self {
            Self::AnyChain => {
                "have_solution = \"any_chain\": a run ends as soon as any recorded chain of plans reaches a goal"
            }
            Self::NoShortcut => "simplify = false: plans are recorded as RRT-Connect found them",
            Self::Range02 => "range = 0.2: RRT-Connect steps of a fifth of each space's extent",
            Self::Range005 => {
                "range = 0.05: RRT-Connect steps of a twentieth of each space's extent"
            }
            Self::ReversedEdges => {
                "task edges declared in the reverse order, so ties go the other way"
            }
        }
    }

    /// The variants a `--variant` value names: one, or every one for `all`.
    pub fn parse_list(text: &str) -> Result<Vec<Variant>, String> {
        if text == "all" {
            return Ok(Self::ALL.to_vec());
        }
        Self::ALL
            .into_iter()
            .find(|v| v.name() == text)
            .map(|v| vec![v])
            .ok_or_else(|| {
                let names: Vec<&str> = Self::ALL.iter().map(|v| v.name()).collect();
                format!(
                    "unknown variant {text:?} (expected all or one of {})",
                    names.join(", ")
                )
            })
    }

    /// `problem` with this variant's change.
    pub fn apply(self, problem: &Problem) -> Problem {
        let mut changed = match self {
            Self::ReversedEdges => problem.with_task_edges_reversed(),
            _ => problem.clone(),
        };
        let p = &mut changed.parameters;
        match self {
            Self::AnyChain => p.have_solution = HaveSolution::AnyChain,
            Self::NoShortcut => p.simplify = false,
            Self::Range02 => p.range_fraction = 0.2,
            Self::Range005 => p.range_fraction = 0.05,
            Self::ReversedEdges => {}
        }
        changed
    }
}

impl std::fmt::Display for Variant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;
    use tmm_graph::testing::edge_names;

    fn motivating() -> Problem {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/motivating/problem.toml");
        Problem::load(&path).unwrap()
    }

    #[test]
    fn names_parse_back_and_all_names_every_variant() {
        for v in Variant::ALL {
            assert_eq!(Variant::parse_list(v.name()).unwrap(), vec![v]);
        }
        assert_eq!(Variant::parse_list("all").unwrap(), Variant::ALL.to_vec());
        let err = Variant::parse_list("range-1").unwrap_err();
        assert!(err.contains("any-chain, no-shortcut"), "{err}");
    }

    #[test]
    fn each_variant_changes_its_one_parameter() {
        let problem = motivating();
        let base = &problem.parameters;
        assert_eq!(base.have_solution, HaveSolution::Proposal);
        assert!(base.simplify);
        let any = Variant::AnyChain.apply(&problem).parameters;
        assert_eq!(any.have_solution, HaveSolution::AnyChain);
        assert_eq!(
            stamp_core::Parameters {
                have_solution: HaveSolution::Proposal,
                ..any
            },
            *base
        );
        let no = Variant::NoShortcut.apply(&problem).parameters;
        assert!(!no.simplify);
        assert_eq!(
            Variant::Range02.apply(&problem).parameters.range_fraction,
            0.2
        );
        let short = Variant::Range005.apply(&problem).parameters;
        assert_eq!(short.range_fraction, 0.05);
        assert_eq!(
            stamp_core::Parameters {
                range_fraction: base.range_fraction,
                ..short
            },
            *base
        );
        for v in [Variant::AnyChain, Variant::NoShortcut, Variant::Range005] {
            assert_eq!(
                edge_names(&v.apply(&problem).task),
                edge_names(&problem.task),
                "{v}"
            );
        }
    }

    #[test]
    fn reversed_edges_are_really_reversed() {
        let problem = motivating();
        let reversed = Variant::ReversedEdges.apply(&problem);
        let mut expected = edge_names(&problem.task);
        assert_eq!(expected.first(), Some(&("ROOT", "r2")));
        expected.reverse();
        assert_eq!(edge_names(&reversed.task), expected);
        assert_eq!(reversed.parameters, problem.parameters);
        assert_eq!(reversed.task.vertex_names(), problem.task.vertex_names());
    }
}
