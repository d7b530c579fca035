//! The sweep's summary as markdown (printed and `summary.md`), CSV (`summary.csv`) and JSON
//! (`--json`). None of them mention threads, times of day or paths, so a merge of shards
//! writes the very bytes the unsharded sweep would.

use std::fmt::Write as _;

use serde::Serialize;
use stamp_core::SelectorKind;

use super::manifest::{Manifest, SliceBudget};
use super::summary::{BETTER_MARGIN, Difference, Group, NOT_WORSE_MARGIN, Overall, Summary};
use crate::outputs::{csv_field, optional};
use crate::stats::Estimate;

/// What `problem` says in the overall rows of `summary.csv`.
pub const ALL_PROBLEMS: &str = "(all)";

/// `mean` (already written out) with `± half_width` to `decimals` when there is one.
fn plus_minus(mean: String, half_width: Option<f64>, decimals: usize) -> String {
    match half_width {
        Some(hw) => format!("{mean} ± {hw:.decimals$}"),
        None => mean,
    }
}

fn estimate(e: Option<Estimate>, decimals: usize) -> String {
    e.map_or("—".to_string(), |e| {
        plus_minus(format!("{:.decimals$}", e.mean), e.half_width, decimals)
    })
}

fn difference(d: Option<Difference>) -> String {
    d.map_or("—".to_string(), |d| {
        plus_minus(format!("{:+.3}", d.mean), d.half_width, 3)
    })
}

fn share(count: usize, of: usize) -> String {
    if of == 0 {
        "—".to_string()
    } else {
        format!("{:.0}% ({count}/{of})", 100.0 * count as f64 / of as f64)
    }
}

fn solved_share(solved: usize, runs: usize, fallbacks: usize) -> String {
    let share = format!(
        "{:.1}% ({solved}/{runs})",
        100.0 * solved as f64 / runs.max(1) as f64
    );
    match fallbacks {
        0 => share,
        n => format!("{share}, {n} at MaxT"),
    }
}

/// Keeps a problem name from breaking a markdown table.
fn md_text(text: &str) -> String {
    text.replace('|', "\\|")
}

/// The settings in one sentence.
fn settings_line(manifest: &Manifest) -> String {
    let s = &manifest.settings;
    let selectors: Vec<&str> = s.selectors.iter().map(|k| k.name()).collect();
    let budget = match s.budget {
        SliceBudget::Problem => "each problem's own slice budget and Δt".to_string(),
        SliceBudget::Iterations { iterations } => {
            format!("{iterations} planner iterations per slice (Δt from each problem, nominal)")
        }
        SliceBudget::WallClock { dt } => format!("wall-clock slices of {dt} s"),
    };
    let max_time = s
        .max_time
        .map_or("each problem's MaxT".to_string(), |t| format!("MaxT {t} s"));
    format!(
        "{} problems × {} selectors ({}) × {} runs (seeds 1–{}); {budget}; {max_time}.",
        s.problems.len(),
        s.selectors.len(),
        selectors.join(", "),
        s.runs,
        s.runs
    )
}

fn overall_table(out: &mut String, overall: &[Overall]) {
    out.push_str("## Overall\n\n");
    out.push_str(
        "| selector | problems | solved | prob | length | time (s) | slices | pct (ms) |\n",
    );
    out.push_str("|:---|---:|---:|---:|---:|---:|---:|---:|\n");
    for o in overall {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            o.selector,
            o.problems,
            solved_share(o.solved, o.runs, o.fallbacks),
            estimate(o.prob, 3),
            estimate(o.length, 2),
            estimate(o.time, 4),
            estimate(o.slices, 1),
            estimate(o.pct, 3),
        );
    }
    out.push('\n');
}

fn comparison_table(out: &mut String, overall: &[Overall]) {
    let compared: Vec<&Overall> = overall
        .iter()
        .filter(|o| o.selector != SelectorKind::Dijkstra)
        .collect();
    if compared.is_empty() || overall.len() == compared.len() {
        return;
    }
    out.push_str("## Against Dijkstra\n\n");
    out.push_str(
        "prob − Dij.: the mean over problems of (selector's mean prob − Dijkstra's) on each \
         problem where both solved a run, with its 95% interval over problems.\n\n",
    );
    let _ = writeln!(
        out,
        "| selector | prob − Dij. | problems compared | ≥ Dij. − {NOT_WORSE_MARGIN} | ≥ Dij. + {BETTER_MARGIN} |"
    );
    out.push_str("|:---|---:|---:|---:|---:|\n");
    for o in compared {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} |",
            o.selector,
            difference(o.diff.map(|e| Difference {
                mean: e.mean,
                half_width: e.half_width,
            })),
            o.compared,
            share(o.not_worse, o.compared),
            share(o.better, o.compared),
        );
    }
    out.push('\n');
}

fn problem_table(out: &mut String, groups: &[Group]) {
    out.push_str("## Per problem\n\n");
    out.push_str(
        "prob − Dij.: difference of the mean probs over solved runs, with Welch's 95% interval.\n\n",
    );
    out.push_str(
        "| problem | selector | solved | prob | length | time (s) | slices | pct (ms) | prob − Dij. |\n",
    );
    out.push_str("|:---|:---|---:|---:|---:|---:|---:|---:|---:|\n");
    let mut previous: Option<&str> = None;
    for g in groups {
        let name = if previous == Some(g.problem.as_str()) {
            String::new()
        } else {
            md_text(&g.problem)
        };
        previous = Some(&g.problem);
        let _ = writeln!(
            out,
            "| {name} | {} | {} | {} | {} | {} | {} | {} | {} |",
            g.selector,
            solved_share(g.solved, g.runs, g.fallbacks),
            estimate(g.prob, 3),
            estimate(g.length, 2),
            estimate(Some(g.time), 4),
            estimate(Some(g.slices), 1),
            estimate(Some(g.pct), 3),
            difference(g.diff),
        );
    }
}

/// `summary.md`, also what the sweep prints.
pub fn markdown(manifest: &Manifest, summary: &Summary) -> String {
    let mut out = String::from("# Sweep\n\n");
    let _ = writeln!(out, "{}\n", settings_line(manifest));
    if let Some(shard) = manifest.shard {
        let _ = writeln!(out, "Shard {shard}: only this shard's runs.\n");
    }
    if !manifest.failures.is_empty() {
        let _ = writeln!(
            out,
            "{} runs failed and are left out (see sweep.json).\n",
            manifest.failures.len()
        );
    }
    out.push_str(
        "prob and length: means over solved runs; time, slices and pct (selection time per \
         run): over all runs; ± is the half-width of the 95% interval (Student t). Overall \
         rows count every problem once: means over problems of the per-problem means.\n\n",
    );
    overall_table(&mut out, &summary.overall);
    comparison_table(&mut out, &summary.overall);
    problem_table(&mut out, &summary.groups);
    out
}

/// The columns of `summary.csv`, in order.
pub const SUMMARY_HEADER: &str = "problem,selector,runs,solved,solved_pct,prob,prob_hw,length,length_hw,time,time_hw,slices,pct,prob_diff,prob_diff_hw,compared,not_worse,better";

fn mean(e: Option<Estimate>) -> String {
    optional(e.map(|e| e.mean))
}

fn half_width(e: Option<Estimate>) -> String {
    optional(e.and_then(|e| e.half_width))
}

/// `summary.csv`: one row per problem × selector, then one `(all)` row per selector.
pub fn summary_csv(summary: &Summary) -> String {
    let mut out = String::from(SUMMARY_HEADER);
    out.push('\n');
    for g in &summary.groups {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},,,",
            csv_field(&g.problem),
            g.selector,
            g.runs,
            g.solved,
            100.0 * g.solved as f64 / g.runs.max(1) as f64,
            mean(g.prob),
            half_width(g.prob),
            mean(g.length),
            half_width(g.length),
            g.time.mean,
            half_width(Some(g.time)),
            g.slices.mean,
            g.pct.mean,
            optional(g.diff.map(|d| d.mean)),
            optional(g.diff.and_then(|d| d.half_width)),
        );
    }
    for o in &summary.overall {
        // Dijkstra is not compared with itself: its share cells stay empty.
        let shares = if o.selector == SelectorKind::Dijkstra {
            ",,".to_string()
        } else {
            format!("{},{},{}", o.compared, o.not_worse, o.better)
        };
        let _ = writeln!(
            out,
            "{ALL_PROBLEMS},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{shares}",
            o.selector,
            o.runs,
            o.solved,
            100.0 * o.solved as f64 / o.runs.max(1) as f64,
            mean(o.prob),
            half_width(o.prob),
            mean(o.length),
            half_width(o.length),
            mean(o.time),
            half_width(o.time),
            mean(o.slices),
            mean(o.pct),
            mean(o.diff),
            half_width(o.diff),
        );
    }
    out
}

/// One row of the `--json` summary: one problem × selector.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepSummaryRow {
    /// Problem name.
    pub problem: String,
    /// Selector name.
    pub selector: String,
    /// Finished runs.
    pub runs: usize,
    /// Solved runs.
    pub solved: usize,
    /// Of those, runs solved by the fallback at MaxT (no proposal accepted).
    pub fallbacks: usize,
    /// Mean prob over solved runs (`null` if none).
    pub prob: Option<f64>,
    /// Mean length over solved runs (`null` if none).
    pub length: Option<f64>,
    /// Mean motion time, s.
    pub time: f64,
    /// Mean slices.
    pub slices: f64,
    /// Mean selection time, ms.
    pub pct: f64,
    /// Mean prob minus Dijkstra's on this problem (`null` for Dijkstra or without both).
    pub prob_diff: Option<f64>,
}

#[derive(Serialize)]
struct JsonSummary {
    rows: Vec<SweepSummaryRow>,
}

/// `{"rows": [...]}`.
pub fn summary_json(summary: &Summary) -> Result<String, serde_json::Error> {
    let rows = summary
        .groups
        .iter()
        .map(|g| SweepSummaryRow {
            problem: g.problem.clone(),
            selector: g.selector.name().to_string(),
            runs: g.runs,
            solved: g.solved,
            fallbacks: g.fallbacks,
            prob: g.prob.map(|e| e.mean),
            length: g.length.map(|e| e.mean),
            time: g.time.mean,
            slices: g.slices.mean,
            pct: g.pct.mean,
            prob_diff: g.diff.map(|d| d.mean),
        })
        .collect();
    let mut text = serde_json::to_string_pretty(&JsonSummary { rows })?;
    text.push('\n');
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::manifest::tests::settings;
    use crate::sweep::manifest::{FORMAT, RunFailure};
    use crate::sweep::rows::tests::row;
    use crate::sweep::shard::Shard;
    use crate::sweep::summary::summarise;
    use stamp_core::SelectorKind::{Dijkstra, Mdp};

    fn manifest() -> Manifest {
        Manifest {
            format: FORMAT,
            settings: settings(&["p", "q|r"], &[Dijkstra, Mdp], 2),
            shard: None,
            failures: Vec::new(),
        }
    }

    fn sample() -> Summary {
        let rows = vec![
            row("p", Dijkstra, 0, Some((0.1, 10.0))),
            row("p", Dijkstra, 1, Some((0.1, 12.0))),
            row("p", Mdp, 0, Some((0.9, 20.0))),
            row("p", Mdp, 1, None),
            row("q|r", Dijkstra, 0, None),
            row("q|r", Mdp, 0, Some((0.5, 5.0))),
        ];
        summarise(&manifest().settings, &rows)
    }

    #[test]
    fn json_has_the_documented_shape() {
        let value: serde_json::Value =
            serde_json::from_str(&summary_json(&sample()).unwrap()).unwrap();
        assert_eq!(value.as_object().unwrap().len(), 1);
        let rows = value["rows"].as_array().unwrap();
        assert_eq!(rows.len(), 4);
        for key in [
            "problem", "selector", "runs", "solved", "prob", "length", "time", "slices",
        ] {
            assert!(rows.iter().all(|r| r.get(key).is_some()), "{key}");
        }
        assert_eq!(rows[0]["problem"], "p");
        assert_eq!(rows[0]["selector"], "dijkstra");
        assert_eq!(
            (rows[0]["runs"].as_u64(), rows[0]["solved"].as_u64()),
            (Some(2), Some(2))
        );
        assert_eq!(rows[0]["prob"], 0.1);
        assert_eq!(rows[0]["length"], 11.0);
        assert_eq!(rows[0]["slices"], 4.5);
        assert!((rows[0]["time"].as_f64().unwrap() - 0.0015).abs() < 1e-12);
        assert!(rows[0]["prob_diff"].is_null());
        assert!((rows[1]["prob_diff"].as_f64().unwrap() - 0.8).abs() < 1e-12);
        assert_eq!(rows[2]["solved"], 0);
        assert!(rows[2]["prob"].is_null() && rows[2]["length"].is_null());
        assert!(rows[3]["prob_diff"].is_null());
    }

    #[test]
    fn markdown_states_settings_and_comparisons() {
        let mut manifest = manifest();
        manifest.shard = Some(Shard { index: 2, count: 5 });
        manifest.failures.push(RunFailure {
            problem: "p".into(),
            selector: Mdp,
            run: 1,
            seed: 2,
            message: "x".into(),
        });
        let text = markdown(&manifest, &sample());
        assert!(
            text.contains(
                "2 problems × 2 selectors (dijkstra, mdp) × 2 runs (seeds 1–2); 1000 planner \
             iterations per slice (Δt from each problem, nominal); each problem's MaxT."
            ),
            "{text}"
        );
        assert!(text.contains("Shard 2/5: only this shard's runs."));
        assert!(text.contains("1 runs failed"));
        assert!(
            text.contains("| mdp | +0.800 | 1 | 100% (1/1) | 100% (1/1) |"),
            "{text}"
        );
        assert!(
            text.contains("| dijkstra | 2 | 66.7% (2/3) | 0.100 | 11.00 |"),
            "{text}"
        );
        assert!(
            text.contains("| p | dijkstra | 100.0% (2/2) | 0.100 ± 0.000 | 11.00 ± 12.71 |"),
            "{text}"
        );
        assert!(
            text.contains("| q\\|r | dijkstra | 0.0% (0/1) | — | — |"),
            "{text}"
        );
    }

    #[test]
    fn markdown_has_no_comparison_without_dijkstra() {
        let mut manifest = manifest();
        manifest.settings.selectors = vec![Mdp];
        let rows = vec![row("p", Mdp, 0, Some((0.9, 20.0)))];
        let text = markdown(&manifest, &summarise(&manifest.settings, &rows));
        assert!(!text.contains("Against Dijkstra"), "{text}");
    }

    #[test]
    fn summary_csv_has_group_and_overall_rows() {
        let text = summary_csv(&sample());
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], SUMMARY_HEADER);
        assert_eq!(lines.len(), 1 + 4 + 2);
        let columns = SUMMARY_HEADER.split(',').count();
        assert!(
            lines.iter().all(|l| l.split(',').count() == columns),
            "{text}"
        );
        for (line, start) in [
            (lines[1], "p,dijkstra,2,2,100,0.1,0,11,"),
            (lines[3], "q|r,dijkstra,1,0,0,,,,,"),
            (lines[6], "(all),mdp,3,2,"),
        ] {
            assert!(line.starts_with(start), "{line}");
        }
        assert!(lines[6].ends_with(",1,1,1"), "{}", lines[6]);
    }
}
