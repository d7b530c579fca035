//! Tables I–IV in the paper's layout (Δt; rows Dij. and MDP; columns time, mem, pct, length,
//! prob), our mean ± 95% half-width in each cell with the paper's value beside it, with the
//! columns pct VI and prob·m; then the Δt table (where the slice length binds), the fidelity
//! table and the paper's statements ([`crate::fidelity`]).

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
    out.push_str(
        "| Δt (s) | | time (s) | mem (MB) | pct (ms) | pct VI (ms) | length | prob | prob·m | solved |\n",
    );
    out.push_str("|---:|:---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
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
            "| {dt} | {} | {} | {} | {} | {} | {} | {} | {} | {}/{} |",
            g.selector.label(),
            cell(Some(g.time), paper.map(|p| p.time), 2),
            cell(Some(g.mem), paper.map(|p| p.mem), 2),
            cell(Some(g.pct), paper.map(|p| p.pct), 1),
            cell(g.pct_value_iteration, None, 1),
            cell(g.length, paper.map(|p| p.length), 2),
            cell(g.prob, None, 2),
            cell(g.prob_with_priors, paper.map(|p| p.prob), 2),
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
         solution. pct is the time spent in SelectPossibleTaskPath. prob is the text's \
         definition, the length-weighted mean of the plans' probabilities; prob·m multiplies \
         each plan's probability by its option's prior m(e) (arm-only 0.99, base-only 0.90, \
         mixed 0.75), the scale of the paper's published prob, which is shown beside it. pct VI \
         (MDP rows) is what pct would be with the MDP built afresh and solved by value \
         iteration from scratch at every call, as the paper did, measured beside the run.\n\n",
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
    out.push_str(&dt_table(stats));
    out.push('\n');
    out.push_str(&crate::fidelity::markdown(stats));
    out
}

/// Where Δt binds: per environment, Δt and selector, the mean slices per run, slices per plan
/// found and reroutes, and the share of runs in which some slice ended without a plan.
pub fn dt_table(stats: &[GroupStats]) -> String {
    let mut out = String::from(
        "## Where Δt binds

",
    );
    out.push_str(
        "Means per run. slices per plan is slices / plans found: 1 when every slice of Δt ends \
         with a plan, more when plans take several slices (or slices go to edges that never \
         yield one). A run with more slices than plans had some slice end without a plan: \
         that is where Δt binds, and where Eq. 1's time term lowers an edge's worth. reroutes \
         counts proposals that differed from the one before.\n\n",
    );
    out.push_str(
        "| env | Δt (s) | | slices | slices per plan | reroutes | runs with a slice without a plan |\n",
    );
    out.push_str("|:---|---:|:---|---:|---:|---:|---:|\n");
    let mut previous: Option<(&str, f64)> = None;
    for g in stats {
        let (env, dt) = match previous {
            Some((e, d)) if e == g.env && d == g.dt => (String::new(), String::new()),
            Some((e, _)) if e == g.env => (String::new(), format!("{:.2}", g.dt)),
            _ => (g.env.clone(), format!("{:.2}", g.dt)),
        };
        previous = Some((&g.env, g.dt));
        let _ = writeln!(
            out,
            "| {env} | {dt} | {} | {:.2} | {:.2} | {:.2} | {:.0}% |",
            g.selector.label(),
            g.slices.mean,
            g.slices_per_plan.mean,
            g.reroutes.mean,
            g.unfinished_slice_share * 100.0
        );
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
            median: 0.12,
        };
        assert_eq!(cell(Some(e), Some(0.07), 2), "0.12 ± 0.05 (0.07)");
        assert_eq!(
            cell(
                Some(Estimate {
                    n: 1,
                    mean: 84.55,
                    half_width: None,
                    median: 84.55,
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
        assert!(text.contains(
            "| Δt (s) | | time (s) | mem (MB) | pct (ms) | pct VI (ms) | length | prob | prob·m | solved |"
        ));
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
        // Dij. has no value-iteration pct; prob carries no paper value, prob·m the paper's prob.
        for (row, end) in [
            (
                rows[0],
                "| — | 12.50 ± 6.35 (12.52) | 0.10 ± 0.00 | 0.09 ± 0.00 (0.07) | 2/2 |",
            ),
            (
                rows[1],
                "| 20.0 ± 0.0 | 13.40 (13.38) | 0.60 | 0.54 (0.57) | 1/2 |",
            ),
        ] {
            assert!(row.ends_with(end), "{row}");
        }
        assert!(text.contains("## `custom` (no table in the paper)"));
        assert!(
            text.contains("| 0.30 | MDP | 0.10 | 0.01 | 0.5 | 20.0 | 1.00 | 1.00 | 0.90 | 1/1 |"),
            "{text}"
        );
        // The Δt table, the fidelity table and the statements follow.
        assert!(text.contains(
            "| motivating | 0.50 | Dij. | 4.00 | 2.00 | 1.00 | 100% |\n|  |  | MDP | 4.00 | 2.00 | 1.00 | 100% |\n| custom | 0.30 | MDP |"
        ), "{text}");
        assert!(text.contains("## Fidelity to the paper"));
        assert!(text.contains("prob·m cells within 0.15 of the paper's prob: 2 of 2."));
        assert!(text.contains("- **S1** holds:"), "{text}");
        assert!(text.contains("- **S2** not run:"), "{text}");
    }
}
