//! `variants.md`: the paper's protocol beside each variant of it ([`crate::variant`]), per
//! environment, and which of the paper's statements S1–S5 each variant keeps.

use std::fmt::Write as _;

use stamp_core::SelectorKind;

use crate::fidelity::{Status, statements};
use crate::runner::RunRecord;
use crate::stats::GroupStats;
use crate::variant::Variant;

/// The runs of one protocol: the paper's (`variant: None`) or a variant's.
#[derive(Debug, Clone, Copy)]
pub struct Protocol<'a> {
    /// The change, if any.
    pub variant: Option<Variant>,
    /// Its runs.
    pub records: &'a [RunRecord],
    /// Their group statistics.
    pub stats: &'a [GroupStats],
}

impl Protocol<'_> {
    fn label(&self) -> &'static str {
        self.variant.map_or("paper's protocol", Variant::name)
    }
}

/// The statements the comparison follows (S6 needs the value-iteration measurement, which no
/// variant changes).
const COMPARED: usize = 5;

fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

fn number(value: Option<f64>, decimals: usize) -> String {
    value.map_or("—".to_string(), |v| format!("{v:.decimals$}"))
}

/// Pooled over every Δt: (prob·m, length, time, "solved/runs") of `selector` on `env`.
fn pooled(
    records: &[RunRecord],
    env: &str,
    selector: SelectorKind,
) -> (Option<f64>, Option<f64>, Option<f64>, String) {
    let runs: Vec<&RunRecord> = records
        .iter()
        .filter(|r| r.env == env && r.selector == selector)
        .collect();
    let solved = |f: &dyn Fn(&RunRecord) -> Option<f64>| -> Vec<f64> {
        runs.iter().filter_map(|r| r.solved_metric(f(r))).collect()
    };
    let prob_m = mean(&solved(&|r| r.report.metrics.prob_with_priors));
    let length = mean(&solved(&|r| r.report.metrics.length));
    let time = mean(
        &runs
            .iter()
            .map(|r| r.report.metrics.time)
            .collect::<Vec<_>>(),
    );
    let count = runs.iter().filter(|r| r.report.solution.is_some()).count();
    (prob_m, length, time, format!("{count}/{}", runs.len()))
}

/// The comparison of `protocols` (the paper's first) as markdown.
pub fn markdown(protocols: &[Protocol<'_>]) -> String {
    let mut out = String::from("# Variants of the paper's protocol\n\n");
    out.push_str(
        "Each variant re-runs the experiment (the same environments, Δt, selectors, runs and \
         seeds) with one change; its own tables are in `variants/NAME/tables.md` and its runs in \
         `variants/NAME/runs.csv`. Means over every run of an environment (all Δt together); \
         prob·m and length over solved runs.\n\n",
    );
    for p in protocols {
        if let Some(v) = p.variant {
            let _ = writeln!(out, "- `{}`: {}", v.name(), v.description());
        }
    }
    means_table(&mut out, protocols);
    statements_section(&mut out, protocols);
    out
}

/// The means of every variant and environment, one row each.
fn means_table(out: &mut String, protocols: &[Protocol<'_>]) {
    out.push_str(
        "\n| variant | env | Dij. prob·m | MDP prob·m | Dij. length | MDP length | Dij. time (s) | MDP time (s) | Dij. solved | MDP solved |\n",
    );
    out.push_str("|:---|:---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for p in protocols {
        let mut envs: Vec<&str> = Vec::new();
        for r in p.records {
            if !envs.contains(&r.env.as_str()) {
                envs.push(&r.env);
            }
        }
        for env in envs {
            let d = pooled(p.records, env, SelectorKind::Dijkstra);
            let m = pooled(p.records, env, SelectorKind::Mdp);
            let _ = writeln!(
                out,
                "| {} | {env} | {} | {} | {} | {} | {} | {} | {} | {} |",
                p.label(),
                number(d.0, 2),
                number(m.0, 2),
                number(d.1, 2),
                number(m.1, 2),
                number(d.2, 3),
                number(m.2, 3),
                d.3,
                m.3,
            );
        }
    }
}

/// Which of the paper's statements each variant keeps, and a verdict per statement.
fn statements_section(out: &mut String, protocols: &[Protocol<'_>]) {
    out.push_str("\n## The paper's statements under each variant\n\n");
    let checked: Vec<(&Protocol<'_>, Vec<crate::fidelity::Statement>)> =
        protocols.iter().map(|p| (p, statements(p.stats))).collect();
    let Some((_, first)) = checked.first() else {
        return;
    };
    out.push_str("| variant |");
    for s in first.iter().take(COMPARED) {
        let _ = write!(out, " {} |", s.id);
    }
    out.push_str("\n|:---|");
    out.push_str(&":---:|".repeat(COMPARED.min(first.len())));
    out.push('\n');
    for (p, all) in &checked {
        let _ = write!(out, "| {} |", p.label());
        for s in all.iter().take(COMPARED) {
            let _ = write!(out, " {} |", s.status.label());
        }
        out.push('\n');
    }
    out.push('\n');
    for (i, s) in first.iter().take(COMPARED).enumerate() {
        let status_of = |all: &[crate::fidelity::Statement]| all.get(i).map(|s| s.status);
        let broken: Vec<&str> = checked
            .iter()
            .filter(|(p, all)| p.variant.is_some() && status_of(all) == Some(Status::Fails))
            .map(|(p, _)| p.label())
            .collect();
        let verdict = match (s.status, broken.is_empty()) {
            (Status::Fails, true) => {
                "fails under the paper's protocol; no variant breaks it further".to_string()
            }
            (Status::Fails, false) => format!(
                "fails under the paper's protocol, and under {}",
                broken.join(", ")
            ),
            (_, true) => "survives all variants".to_string(),
            (_, false) => format!("broken by {}", broken.join(", ")),
        };
        let _ = writeln!(out, "- **{}** ({}): {verdict}.", s.id, s.claim);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fidelity::tests::paper_like;
    use crate::stats::group_stats;

    #[test]
    fn the_comparison_lists_every_protocol_and_who_breaks_what() {
        let paper = paper_like();
        let paper_stats = group_stats(&paper);
        // any-chain: MDP stops at the first dark chain, so S1 and S3 break.
        let mut dark = paper.clone();
        for r in dark.iter_mut().filter(|r| r.selector == SelectorKind::Mdp) {
            if r.env != "office2" {
                r.report.metrics.prob_with_priors = Some(0.075);
                r.report.metrics.length = Some(11.0);
            }
        }
        let dark_stats = group_stats(&dark);
        let text = markdown(&[
            Protocol {
                variant: None,
                records: &paper,
                stats: &paper_stats,
            },
            Protocol {
                variant: Some(Variant::AnyChain),
                records: &dark,
                stats: &dark_stats,
            },
            Protocol {
                variant: Some(Variant::NoShortcut),
                records: &paper,
                stats: &paper_stats,
            },
        ]);
        assert!(
            text.contains("- `any-chain`: have_solution = \"any_chain\""),
            "{text}"
        );
        assert!(
            text.contains("| paper's protocol | motivating | 0.07 | 0.55 | 12.00 | 14.00 | 0.100 | 0.120 | 2/2 | 2/2 |"),
            "{text}"
        );
        assert!(
            text.contains("| any-chain | office1 | 0.07 | 0.07 | 12.00 | 11.00 |"),
            "{text}"
        );
        assert!(
            text.contains("| variant | S1 | S2 | S3 | S4 | S5 |"),
            "{text}"
        );
        assert!(
            text.contains("| any-chain | fails | holds | fails | holds | holds |"),
            "{text}"
        );
        assert!(text.contains("- **S1** (MDP prob·m higher"), "{text}");
        assert!(
            text.contains("at every Δt): broken by any-chain."),
            "{text}"
        );
        assert!(text.contains("- **S2** (MDP and Dij. prob·m about equal on office2: |MDP − Dij.| ≤ 0.1 at every Δt): survives all variants."), "{text}");
    }
}
