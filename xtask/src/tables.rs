//! Tables I–IV in the paper's layout (Δt; rows Dij. and MDP; columns time, mem, pct, length,
//! prob), our mean ± 95% half-width in each cell with the paper's value beside it.

use std::fmt::Write as _;

use crate::paper::{PaperRow, paper_row, paper_table};
use crate::stats::{Estimate, GroupStats};

/// The settings a reproduction was run with, stated above the tables.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSettings {
    /// Runs per group.
    pub runs: u32,
    /// Planner iterations per slice, or `None` for wall-clock slices.
    pub iterations: Option<u64>,
    /// Worker threads.
    pub jobs: usize,
}

fn cell(estimate: Option<Estimate>, paper: Option<f64>, decimals: usize) -> String {
    let ours = match estimate {
        None => "—".to_string(),
        Some(Estimate {
            mean,
            half_width: Some(hw),
            ..
        }) => format!("{mean:.decimals$} ± {hw:.decimals$}"),
        Some(Estimate {
            mean,
            half_width: None,
            ..
        }) => format!("{mean:.decimals$}"),
    };
    match paper {
        Some(p) => format!("{ours} ({p:.decimals$})"),
        None => ours,
    }
}

/// The markdown table of one environment from its groups (in run order).
pub fn env_table(env: &str, groups: &[&GroupStats]) -> String {
    let mut out = String::new();
    match paper_table(env) {
        Some(t) => {
            let _ = writeln!(
                out,
                "## Table {} — {} (`{env}`, the paper's Fig. {})\n",
                t.table, t.caption, t.figure
            );
        }
        None => {
            let _ = writeln!(out, "## `{env}` (no table in the paper)\n");
        }
    }
    out.push_str("| Δt (s) | | time (s) | mem (MB) | pct (ms) | length | prob | solved |\n");
    out.push_str("|---:|:---|---:|---:|---:|---:|---:|---:|\n");
    let mut previous_dt = None;
    for g in groups {
        let paper: Option<&PaperRow> = paper_row(env, g.dt, g.selector);
        let dt = if previous_dt == Some(g.dt) {
            String::new()
        } else {
            format!("{:.2}", g.dt)
        };
        previous_dt = Some(g.dt);
        let _ = writeln!(
            out,
            "| {dt} | {} | {} | {} | {} | {} | {} | {}/{} |",
            g.selector.label(),
            cell(Some(g.time), paper.map(|p| p.time), 2),
            cell(Some(g.mem), paper.map(|p| p.mem), 2),
            cell(Some(g.pct), paper.map(|p| p.pct), 1),
            cell(g.length, paper.map(|p| p.length), 2),
            cell(g.prob, paper.map(|p| p.prob), 2),
            g.solved,
            g.runs,
        );
    }
    out
}

/// The whole `tables.md`: settings, a key, then one table per environment in run order.
pub fn markdown(stats: &[GroupStats], settings: &RunSettings) -> String {
    let mut out = String::from("# Reproduction of Tables I–IV\n\n");
    let budget = match settings.iterations {
        Some(n) => format!("deterministic budget of {n} planner iterations per slice"),
        None => "wall-clock slices of Δt seconds, as in the paper".to_string(),
    };
    let _ = writeln!(
        out,
        "{} runs per row, {budget}, {} worker threads; seeds derived from (environment, Δt, selector, run).\n",
        settings.runs, settings.jobs
    );
    out.push_str(
        "Each cell: our mean ± the half-width of its 95% confidence interval (Student t), then the \
         paper's published value in parentheses (Şucan & Kavraki, ICRA 2012, Tables I–IV). \
         length and prob are averaged over solved runs only; `solved` counts runs that found a \
         solution. pct is the time spent in SelectPossibleTaskPath.\n\n",
    );
    let mut envs: Vec<&str> = Vec::new();
    for g in stats {
        if !envs.contains(&g.env.as_str()) {
            envs.push(&g.env);
        }
    }
    for env in envs {
        let groups: Vec<&GroupStats> = stats.iter().filter(|g| g.env == env).collect();
        out.push_str(&env_table(env, &groups));
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runner::tests::record;
    use crate::stats::group_stats;
    use stamp_core::SelectorKind;

    #[test]
    fn cells_show_mean_interval_and_paper_value() {
        let e = Estimate {
            n: 3,
            mean: 0.123,
            half_width: Some(0.0456),
        };
        assert_eq!(cell(Some(e), Some(0.07), 2), "0.12 ± 0.05 (0.07)");
        assert_eq!(
            cell(
                Some(Estimate {
                    n: 1,
                    mean: 84.55,
                    half_width: None
                }),
                None,
                1
            ),
            "84.5"
        );
        assert_eq!(cell(None, Some(12.66), 2), "— (12.66)");
    }

    #[test]
    fn table_has_the_papers_layout() {
        let records = vec![
            record(
                "motivating",
                0.5,
                SelectorKind::Dijkstra,
                0,
                Some((12.0, 0.1)),
                0.04,
            ),
            record(
                "motivating",
                0.5,
                SelectorKind::Dijkstra,
                1,
                Some((13.0, 0.1)),
                0.04,
            ),
            record("motivating", 0.5, SelectorKind::Mdp, 0, None, 0.1),
            record(
                "motivating",
                0.5,
                SelectorKind::Mdp,
                1,
                Some((13.4, 0.6)),
                0.1,
            ),
            record("custom", 0.3, SelectorKind::Mdp, 0, Some((1.0, 1.0)), 0.1),
        ];
        let text = markdown(
            &group_stats(&records),
            &RunSettings {
                runs: 2,
                iterations: Some(500),
                jobs: 2,
            },
        );
        assert!(text.contains("deterministic budget of 500 planner iterations per slice"));
        assert!(
            text.contains("## Table I — the motivating example (`motivating`, the paper's Fig. 2)")
        );
        assert!(
            text.contains("| Δt (s) | | time (s) | mem (MB) | pct (ms) | length | prob | solved |")
        );
        let rows: Vec<&str> = text
            .lines()
            .filter(|l| l.starts_with("| 0.50 |") || l.starts_with("|  | MDP"))
            .collect();
        assert_eq!(rows.len(), 2, "{text}");
        assert!(
            rows[0].starts_with("| 0.50 | Dij. | 0.04 ± 0.00 (0.04) |"),
            "{}",
            rows[0]
        );
        assert!(
            rows[0].ends_with("| 12.50 ± 6.35 (12.52) | 0.10 ± 0.00 (0.07) | 2/2 |"),
            "{}",
            rows[0]
        );
        assert!(
            rows[1].ends_with("| 13.40 (13.38) | 0.60 (0.57) | 1/2 |"),
            "{}",
            rows[1]
        );
        assert!(text.contains("## `custom` (no table in the paper)"));
        assert!(
            text.contains("| 0.30 | MDP | 0.10 | 0.01 | 0.5 | 1.00 | 1.00 | 1/1 |"),
            "{text}"
        );
    }
}
