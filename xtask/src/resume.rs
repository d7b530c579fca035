//! The journal of a reproduction: one JSON line per finished run, appended as the run ends,
//! holding everything the tables and figures read from it (metrics and solution), with every
//! number written in Rust's shortest round-trip form so a resumed reproduction computes exactly
//! what an uninterrupted one does.
//!
//! Each line carries the settings it was run with (budget, records mode, the problem file's
//! fingerprint); `--resume` skips only runs whose line has the settings of the new command.

use serde::{Deserialize, Serialize};
use stamp_core::{Metrics, RecordsMode, RunReport, SelectorKind, Solution, SolutionEdge};

use crate::runner::RunRecord;
use crate::variant::Variant;

/// The journal's file name in the output directory.
pub const JOURNAL: &str = "runs.journal";

/// A float written as its shortest round-trip decimal text.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Exact(f64);

impl Serialize for Exact {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.0.to_string())
    }
}

impl<'de> Deserialize<'de> for Exact {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        text.parse().map(Exact).map_err(serde::de::Error::custom)
    }
}

fn exact(values: &[f64]) -> Vec<Exact> {
    values.iter().copied().map(Exact).collect()
}

fn plain(values: &[Exact]) -> Vec<f64> {
    values.iter().map(|e| e.0).collect()
}

#[derive(Debug, Serialize, Deserialize)]
struct EdgeLine {
    from: String,
    to: String,
    space: Vec<String>,
    moved_joints: Vec<String>,
    states: Vec<Vec<Exact>>,
    probability: Exact,
    length: Exact,
}

#[derive(Debug, Serialize, Deserialize)]
struct SolutionLine {
    joint_names: Vec<String>,
    initial_state: Vec<Exact>,
    edges: Vec<EdgeLine>,
}

/// One journal line.
#[derive(Debug, Serialize, Deserialize)]
struct Line {
    settings: String,
    env: String,
    dt: Exact,
    selector: String,
    run: u32,
    seed: u64,
    report_seed: u64,
    time: Exact,
    mem: Exact,
    pct: Exact,
    length: Option<Exact>,
    prob: Option<Exact>,
    #[serde(default)]
    success_probability: Option<Exact>,
    #[serde(default)]
    success_probability_with_priors: Option<Exact>,
    slices: u64,
    fallback: bool,
    edges_tried: u64,
    plans_found: u64,
    selections: u64,
    #[serde(default)]
    prob_with_priors: Option<Exact>,
    #[serde(default)]
    reroutes: u64,
    #[serde(default)]
    pct_value_iteration: Option<Exact>,
    solution: Option<SolutionLine>,
}

/// What makes two runs of the same (environment, Δt, selector, run) interchangeable: the
/// budget, the records mode, the variant of the protocol, the problem file's contents, and
/// that the run measured `pct_value_iteration`.
pub fn settings_key(
    iterations: Option<u64>,
    records: Option<RecordsMode>,
    variant: Option<Variant>,
    problem: &[u8],
) -> String {
    let budget = iterations.map_or_else(|| "wall-clock".to_string(), |n| format!("iterations={n}"));
    let records = records.map_or_else(|| "problem's".to_string(), |r| format!("{r:?}"));
    let variant = variant.map_or("paper's", Variant::name);
    format!(
        "{budget};records={records};variant={variant};problem={};measures=pct_value_iteration",
        crate::sweep::fingerprint(problem)
    )
}

/// The journal line of a finished run.
pub fn to_line(record: &RunRecord, settings: &str) -> String {
    let m = &record.report.metrics;
    let line = Line {
        settings: settings.to_string(),
        env: record.env.clone(),
        dt: Exact(record.dt),
        selector: record.selector.name().to_string(),
        run: record.run,
        seed: record.seed,
        report_seed: record.report.seed,
        time: Exact(m.time),
        mem: Exact(m.mem),
        pct: Exact(m.pct),
        length: m.length.map(Exact),
        prob: m.prob.map(Exact),
        success_probability: m.success_probability.map(Exact),
        success_probability_with_priors: m.success_probability_with_priors.map(Exact),
        slices: m.slices,
        fallback: m.fallback,
        edges_tried: m.edges_tried,
        plans_found: m.plans_found,
        selections: m.selections,
        prob_with_priors: m.prob_with_priors.map(Exact),
        reroutes: m.reroutes,
        pct_value_iteration: m.pct_value_iteration.map(Exact),
        solution: record.report.solution.as_ref().map(|s| SolutionLine {
            joint_names: s.joint_names.clone(),
            initial_state: exact(&s.initial_state),
            edges: s
                .edges
                .iter()
                .map(|e| EdgeLine {
                    from: e.from.clone(),
                    to: e.to.clone(),
                    space: e.space.clone(),
                    moved_joints: e.moved_joints.clone(),
                    states: e.states.iter().map(|s| exact(s)).collect(),
                    probability: Exact(e.probability),
                    length: Exact(e.length),
                })
                .collect(),
        }),
    };
    // A plain struct of strings, numbers and vectors always serialises.
    serde_json::to_string(&line).unwrap_or_default()
}

/// The run of a journal line and the settings it was run with; `None` for a line that does not
/// parse (a journal written by another version).
pub fn from_line(text: &str) -> Option<(String, RunRecord)> {
    let line: Line = serde_json::from_str(text).ok()?;
    let selector = SelectorKind::parse(&line.selector).ok()?;
    let solution = line.solution.map(|s| Solution {
        joint_names: s.joint_names,
        initial_state: plain(&s.initial_state),
        edges: s
            .edges
            .into_iter()
            .map(|e| SolutionEdge {
                from: e.from,
                to: e.to,
                space: e.space,
                moved_joints: e.moved_joints,
                states: e.states.iter().map(|s| plain(s)).collect(),
                probability: e.probability.0,
                length: e.length.0,
            })
            .collect(),
    });
    let record = RunRecord {
        env: line.env,
        dt: line.dt.0,
        selector,
        run: line.run,
        seed: line.seed,
        report: RunReport {
            selector,
            seed: line.report_seed,
            metrics: Metrics {
                time: line.time.0,
                mem: line.mem.0,
                pct: line.pct.0,
                length: line.length.map(|e| e.0),
                prob: line.prob.map(|e| e.0),
                success_probability: line.success_probability.map(|e| e.0),
                success_probability_with_priors: line.success_probability_with_priors.map(|e| e.0),
                slices: line.slices,
                fallback: line.fallback,
                edges_tried: line.edges_tried,
                plans_found: line.plans_found,
                selections: line.selections,
                prob_with_priors: line.prob_with_priors.map(|e| e.0),
                reroutes: line.reroutes,
                pct_value_iteration: line.pct_value_iteration.map(|e| e.0),
            },
            solution,
            slices: Vec::new(),
            activity: Default::default(),
        },
    };
    Some((line.settings, record))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runner::tests::record;

    #[test]
    fn a_run_survives_the_journal_bit_for_bit() {
        let mut r = record(
            "office1",
            0.1,
            SelectorKind::Mdp,
            3,
            Some((56.123456789, 0.1 + 0.2)),
            0.3,
        );
        r.report.metrics.time = 1.0 / 3.0;
        let line = to_line(&r, "iterations=50;records=problem's;problem=00");
        assert!(!line.contains('\n'));
        let (settings, back) = from_line(&line).unwrap();
        assert_eq!(settings, "iterations=50;records=problem's;problem=00");
        assert_eq!(back, r);
        let unsolved = record("a", 2.0, SelectorKind::Dijkstra, 0, None, 5.0);
        assert_eq!(from_line(&to_line(&unsolved, "s")).unwrap().1, unsolved);
        assert!(from_line("{\"settings\": 1}").is_none());
        assert!(from_line("not json").is_none());
    }

    #[test]
    fn settings_differ_by_budget_records_variant_and_problem() {
        let base = settings_key(Some(50), None, None, b"p");
        assert_ne!(base, settings_key(Some(51), None, None, b"p"));
        assert_ne!(base, settings_key(None, None, None, b"p"));
        assert_ne!(
            base,
            settings_key(Some(50), Some(RecordsMode::Aggregate), None, b"p")
        );
        assert_ne!(base, settings_key(Some(50), None, None, b"q"));
        assert_ne!(
            base,
            settings_key(Some(50), None, Some(Variant::NoShortcut), b"p")
        );
        assert_eq!(base, settings_key(Some(50), None, None, b"p"));
    }
}
