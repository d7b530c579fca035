//! `runs.csv` (every run) and the `--json` summary (group means).

use std::fmt::Write as _;

use serde::Serialize;

use crate::runner::RunRecord;
use crate::stats::GroupStats;

/// The columns of `runs.csv`, in order.
pub const CSV_HEADER: &str = "env,dt,selector,run,seed,solved,time,mem,pct,length,prob,slices,edges_tried,plans_found,selections";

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

/// Every run, one line each; length and prob are empty for runs without a solution.
pub fn runs_csv(records: &[RunRecord]) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for r in records {
        let m = &r.report.metrics;
        let solved = r.report.solution.is_some();
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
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
        );
    }
    out
}

/// One row of the `--json` summary: a group's means.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JsonRow {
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
}

#[derive(Serialize)]
struct JsonSummary {
    rows: Vec<JsonRow>,
}

/// `{"rows": [...]}` with one row per group.
pub fn summary_json(stats: &[GroupStats]) -> Result<String, serde_json::Error> {
    let rows = stats
        .iter()
        .map(|g| JsonRow {
            env: g.env.clone(),
            dt: g.dt,
            selector: g.selector.name().to_string(),
            runs: g.runs,
            time: g.time.mean,
            mem: g.mem.mean,
            pct: g.pct.mean,
            length: g.length.map(|e| e.mean),
            prob: g.prob.map(|e| e.mean),
        })
        .collect();
    let mut text = serde_json::to_string_pretty(&JsonSummary { rows })?;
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
        assert_eq!(columns, 15);
        let seed = records[0].seed;
        assert_eq!(
            lines[1],
            format!("office1,0.5,mdp,0,{seed},true,0.5,0.01,0.5,56.5,0.46,4,3,2,2")
        );
        let seed = records[1].seed;
        assert_eq!(
            lines[2],
            format!("\"a,b\",0.1,dijkstra,1,{seed},false,0.25,0.01,0.5,,,4,3,2,2")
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
        assert_eq!(value.as_object().unwrap().len(), 1);
        assert_eq!(rows.len(), 2);
        let keys: Vec<&str> = rows[0]
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        let mut expected = vec![
            "env", "dt", "selector", "runs", "time", "mem", "pct", "length", "prob",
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
        assert_eq!(rows[1]["selector"], "dijkstra");
        assert!(rows[1]["length"].is_null() && rows[1]["prob"].is_null());
    }
}
