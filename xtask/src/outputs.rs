//! `runs.csv` (every run) and the `--json` summary (group means).

use std::fmt::Write as _;

use serde::Serialize;

use crate::fidelity;
use crate::runner::RunRecord;
use crate::stats::GroupStats;

/// The columns of `runs.csv`, in order.
pub const CSV_HEADER: &str = "env,dt,selector,run,seed,solved,time,mem,pct,length,prob,slices,edges_tried,plans_found,selections,prob_with_priors,reroutes,pct_value_iteration";

/// Quotes a CSV field when it holds a separator, quote or line break (RFC 4180).
pub fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// An optional number as a CSV field: empty when absent.
pub fn optional(value: Option<f64>) -> String {
    value.map_or(String::new(), |v| v.to_string())
}

/// Every run, one line each; length, prob and prob_with_priors are empty for runs without a
/// solution, pct_value_iteration for runs that did not measure it (Dijkstra's).
pub fn runs_csv(records: &[RunRecord]) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for r in records {
        let m = &r.report.metrics;
        let solved = r.report.solution.is_some();
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            csv_field(&r.env),
            r.dt,
            r.selector.name(),
            r.run,
            r.seed,
            solved,
            m.time,
            m.mem,
            m.pct,
            optional(r.solved_metric(m.length)),
            optional(r.solved_metric(m.prob)),
            m.slices,
            m.edges_tried,
            m.plans_found,
            m.selections,
            optional(r.solved_metric(m.prob_with_priors)),
            m.reroutes,
            optional(m.pct_value_iteration),
        );
    }
    out
}

/// One row of the `--json` summary: a group's means.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReproSummaryRow {
    /// Environment name.
    pub env: String,
    /// Δt in seconds.
    pub dt: f64,
    /// Selector name.
    pub selector: String,
    /// Runs in the group.
    pub runs: usize,
    /// Mean motion-planning time, s.
    pub time: f64,
    /// Mean exploration memory, MB.
    pub mem: f64,
    /// Mean time in SelectPossibleTaskPath, ms.
    pub pct: f64,
    /// Mean solution length over solved runs (`null` if none solved).
    pub length: Option<f64>,
    /// Mean probability of feasibility over solved runs (`null` if none solved).
    pub prob: Option<f64>,
    /// Mean prob with each plan's prior m(e) over solved runs (`null` if none solved).
    pub prob_with_priors: Option<f64>,
    /// Mean pct with the MDP solved by value iteration from scratch, ms (`null` if not measured).
    pub pct_value_iteration: Option<f64>,
    /// Mean slices per run.
    pub slices: f64,
    /// Mean slices per plan found.
    pub slices_per_plan: f64,
    /// Mean reroutes per run.
    pub reroutes: f64,
    /// Share of runs with more slices than plans found.
    pub unfinished_slice_share: f64,
}

#[derive(Serialize)]
struct JsonFidelity {
    cells: Vec<fidelity::Cell>,
    prob_within: fidelity::ProbWithin,
}

#[derive(Serialize)]
struct JsonSummary {
    rows: Vec<ReproSummaryRow>,
    fidelity: JsonFidelity,
    statements: Vec<fidelity::Statement>,
}

/// `{"rows": [...], "fidelity": {"cells": [...], "prob_within": {...}}, "statements": [...]}`
/// with one row per group, every published cell beside ours, and the paper's statements.
pub fn summary_json(stats: &[GroupStats]) -> Result<String, serde_json::Error> {
    let rows = stats
        .iter()
        .map(|g| ReproSummaryRow {
            env: g.env.clone(),
            dt: g.dt,
            selector: g.selector.name().to_string(),
            runs: g.runs,
            time: g.time.mean,
            mem: g.mem.mean,
            pct: g.pct.mean,
            length: g.length.map(|e| e.mean),
            prob: g.prob.map(|e| e.mean),
            prob_with_priors: g.prob_with_priors.map(|e| e.mean),
            pct_value_iteration: g.pct_value_iteration.map(|e| e.mean),
            slices: g.slices.mean,
            slices_per_plan: g.slices_per_plan.mean,
            reroutes: g.reroutes.mean,
            unfinished_slice_share: g.unfinished_slice_share,
        })
        .collect();
    let cells = fidelity::cells(stats);
    let summary = JsonSummary {
        rows,
        fidelity: JsonFidelity {
            prob_within: fidelity::prob_within(&cells),
            cells,
        },
        statements: fidelity::statements(stats),
    };
    let mut text = serde_json::to_string_pretty(&summary)?;
    text.push('\n');
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runner::tests::record;
    use crate::stats::group_stats;
    use stamp_core::SelectorKind;

    #[test]
    fn csv_has_one_line_per_run_and_empty_cells_without_solution() {
        let records = vec![
            record(
                "office1",
                0.5,
                SelectorKind::Mdp,
                0,
                Some((56.5, 0.46)),
                0.5,
            ),
            record("a,b", 0.1, SelectorKind::Dijkstra, 1, None, 0.25),
        ];
        let csv = runs_csv(&records);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[0], CSV_HEADER);
        let columns = CSV_HEADER.split(',').count();
        assert_eq!(columns, 18);
        assert!(CSV_HEADER.ends_with(",selections,prob_with_priors,reroutes,pct_value_iteration"));
        let seed = records[0].seed;
        let with_priors = 0.46 * 0.9;
        assert_eq!(
            lines[1],
            format!(
                "office1,0.5,mdp,0,{seed},true,0.5,0.01,0.5,56.5,0.46,4,3,2,2,{with_priors},1,20"
            )
        );
        let seed = records[1].seed;
        assert_eq!(
            lines[2],
            format!("\"a,b\",0.1,dijkstra,1,{seed},false,0.25,0.01,0.5,,,4,3,2,2,,1,")
        );
    }

    #[test]
    fn json_has_exactly_the_documented_shape() {
        let records = vec![
            record("office1", 0.5, SelectorKind::Mdp, 0, Some((50.0, 0.4)), 0.5),
            record("office1", 0.5, SelectorKind::Mdp, 1, Some((60.0, 0.6)), 1.5),
            record("office1", 0.5, SelectorKind::Dijkstra, 0, None, 1.0),
        ];
        let value: serde_json::Value =
            serde_json::from_str(&summary_json(&group_stats(&records)).unwrap()).unwrap();
        let rows = value["rows"].as_array().unwrap();
        let mut top: Vec<&str> = value
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        top.sort();
        assert_eq!(top, ["fidelity", "rows", "statements"]);
        assert_eq!(rows.len(), 2);
        let keys: Vec<&str> = rows[0]
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        let mut expected = vec![
            "env",
            "dt",
            "selector",
            "runs",
            "time",
            "mem",
            "pct",
            "length",
            "prob",
            "prob_with_priors",
            "pct_value_iteration",
            "slices",
            "slices_per_plan",
            "reroutes",
            "unfinished_slice_share",
        ];
        expected.sort();
        let mut keys_sorted = keys.clone();
        keys_sorted.sort();
        assert_eq!(keys_sorted, expected);
        assert_eq!(rows[0]["env"], "office1");
        assert_eq!(rows[0]["dt"], 0.5);
        assert_eq!(rows[0]["selector"], "mdp");
        assert_eq!(rows[0]["runs"], 2);
        assert_eq!(rows[0]["time"], 1.0);
        assert_eq!(rows[0]["length"], 55.0);
        assert!((rows[0]["prob"].as_f64().unwrap() - 0.5).abs() < 1e-12);
        assert!((rows[0]["prob_with_priors"].as_f64().unwrap() - 0.45).abs() < 1e-12);
        assert_eq!(rows[0]["pct_value_iteration"], 20.0);
        assert_eq!(rows[1]["selector"], "dijkstra");
        assert!(rows[1]["length"].is_null() && rows[1]["prob"].is_null());
        assert!(rows[1]["pct_value_iteration"].is_null());
        // office1 Δt 0.5: both selectors have paper rows, five cells each.
        let cells = value["fidelity"]["cells"].as_array().unwrap();
        assert_eq!(cells.len(), 10);
        assert_eq!(cells[0]["metric"], "time");
        assert_eq!(cells[0]["paper"], 0.55);
        assert_eq!(value["fidelity"]["prob_within"]["of"], 1);
        let statements = value["statements"].as_array().unwrap();
        assert_eq!(statements.len(), 6);
        assert_eq!(statements[0]["id"], "S1");
        assert_eq!(statements[1]["status"], "not run");
    }
}
