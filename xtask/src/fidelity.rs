//! How close the reproduction comes to the paper: every published cell beside ours with the
//! difference, and the paper's own statements about its tables checked on our runs.
//!
//! The statements and their thresholds (docs/REPRODUCTION.md, "Outputs, checks and variants"):
//!
//! * S1: MDP's mean prob·m is above Dij.'s on `motivating`, `office1` and `office1-star`, at
//!   every Δt run;
//! * S2: on `office2` they are about equal: |MDP − Dij.| ≤ [`S2_TOLERANCE`] at every Δt;
//! * S3: MDP's mean solution length is above Dij.'s on the three environments of S1, at every Δt;
//! * S4: MDP's mean memory, averaged over Δt, is at least Dij.'s, on every environment run;
//! * S5: `office2`'s motion time, averaged over Δt, is at least [`S5_FACTOR`] times `office1`'s
//!   for each selector, and at least [`S5_MIN_SECONDS`] per run;
//! * S6: MDP's median pct with the MDP solved by value iteration from scratch
//!   (`pct_value_iteration`), averaged over Δt, is at least [`S6_FACTOR`] times Dij.'s median
//!   pct, on every environment run. Medians, because pct is wall-clock time summed over a run's
//!   calls: one call the operating system preempts (milliseconds) outweighs a whole run of
//!   Dijkstra calls (microseconds each) and would decide the comparison by itself.
//!
//! A statement whose environments were not run (or, for S6, whose value-iteration pct was not
//! measured) is "not run", not a failure.

use std::fmt::Write as _;

use serde::Serialize;
use stamp_core::SelectorKind;

use crate::paper::paper_row;
use crate::stats::GroupStats;

/// How close a prob·m cell must be to the paper's prob to count as reproduced.
pub const PROB_TOLERANCE: f64 = 0.15;
/// S2: the largest |MDP − Dij.| prob·m that is "about equal".
pub const S2_TOLERANCE: f64 = 0.1;
/// S5: how many times `office1`'s motion time `office2`'s must be.
pub const S5_FACTOR: f64 = 10.0;
/// S5: the least mean motion time per run on `office2`, seconds.
pub const S5_MIN_SECONDS: f64 = 1.0;
/// S6: how many times Dij.'s pct the from-scratch value-iteration pct must be.
pub const S6_FACTOR: f64 = 10.0;

/// The environments where the paper reports MDP's prob far above Dij.'s.
const CONTRAST_ENVS: [&str; 3] = ["motivating", "office1", "office1-star"];

/// The metrics compared with the paper's, in table order.
pub const METRICS: [&str; 5] = ["time", "mem", "pct", "length", "prob·m"];

/// One published number beside ours.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cell {
    /// Environment.
    pub env: String,
    /// Δt, s.
    pub dt: f64,
    /// Selector name.
    pub selector: String,
    /// One of [`METRICS`].
    pub metric: &'static str,
    /// Our mean (`null` when no run solved, for length and prob·m).
    pub ours: Option<f64>,
    /// The paper's value (its prob for prob·m).
    pub paper: f64,
    /// ours − paper.
    pub difference: Option<f64>,
}

/// Every cell of every group the paper published a row for, in table order.
pub fn cells(stats: &[GroupStats]) -> Vec<Cell> {
    let mut out = Vec::new();
    for g in stats {
        let Some(p) = paper_row(&g.env, g.dt, g.selector) else {
            continue;
        };
        let ours = [
            Some(g.time.mean),
            Some(g.mem.mean),
            Some(g.pct.mean),
            g.length.map(|e| e.mean),
            g.prob_with_priors.map(|e| e.mean),
        ];
        let paper = [p.time, p.mem, p.pct, p.length, p.prob];
        for ((metric, ours), paper) in METRICS.into_iter().zip(ours).zip(paper) {
            out.push(Cell {
                env: g.env.clone(),
                dt: g.dt,
                selector: g.selector.name().to_string(),
                metric,
                ours,
                paper,
                difference: ours.map(|o| o - paper),
            });
        }
    }
    out
}

/// How many prob·m cells are within [`PROB_TOLERANCE`] of the paper's prob, of those compared.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ProbWithin {
    /// The tolerance.
    pub tolerance: f64,
    /// Cells within it.
    pub count: usize,
    /// Cells compared (with a published value and a solved run).
    pub of: usize,
}

/// The prob·m count of `cells`.
pub fn prob_within(cells: &[Cell]) -> ProbWithin {
    let compared: Vec<f64> = cells
        .iter()
        .filter(|c| c.metric == "prob·m")
        .filter_map(|c| c.difference)
        .collect();
    ProbWithin {
        tolerance: PROB_TOLERANCE,
        count: compared
            .iter()
            .filter(|d| d.abs() <= PROB_TOLERANCE + 1e-12)
            .count(),
        of: compared.len(),
    }
}

/// Whether a statement holds on our runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Status {
    /// Every comparison it makes holds.
    #[serde(rename = "holds")]
    Holds,
    /// Some comparison fails.
    #[serde(rename = "fails")]
    Fails,
    /// Its environments (or measurements) are not among the runs.
    #[serde(rename = "not run")]
    NotRun,
}

impl Status {
    /// As the tables print it.
    pub fn label(self) -> &'static str {
        match self {
            Self::Holds => "holds",
            Self::Fails => "fails",
            Self::NotRun => "not run",
        }
    }
}

/// One of the paper's statements about its tables, checked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Statement {
    /// S1 … S6.
    pub id: &'static str,
    /// What the paper says, with our threshold.
    pub claim: &'static str,
    /// Whether it holds.
    pub status: Status,
    /// The numbers that decide it.
    pub evidence: String,
}

/// One comparison of a statement: whether it holds and its numbers.
type Check = (bool, String);

fn statement(id: &'static str, claim: &'static str, checks: Vec<Check>) -> Statement {
    let status = if checks.is_empty() {
        Status::NotRun
    } else if checks.iter().all(|c| c.0) {
        Status::Holds
    } else {
        Status::Fails
    };
    let evidence = if checks.is_empty() {
        "no runs of its environments".to_string()
    } else {
        checks
            .into_iter()
            .map(|c| c.1)
            .collect::<Vec<_>>()
            .join("; ")
    };
    Statement {
        id,
        claim,
        status,
        evidence,
    }
}

fn find<'a>(
    stats: &'a [GroupStats],
    env: &str,
    dt: f64,
    selector: SelectorKind,
) -> Option<&'a GroupStats> {
    stats
        .iter()
        .find(|g| g.env == env && g.dt == dt && g.selector == selector)
}

/// Every (Δt, Dij., MDP) of `env` with both selectors run, in run order.
fn pairs<'a>(stats: &'a [GroupStats], env: &str) -> Vec<(f64, &'a GroupStats, &'a GroupStats)> {
    let mut out: Vec<(f64, &GroupStats, &GroupStats)> = Vec::new();
    for g in stats.iter().filter(|g| g.env == env) {
        if out.iter().any(|p| p.0 == g.dt) {
            continue;
        }
        if let (Some(d), Some(m)) = (
            find(stats, env, g.dt, SelectorKind::Dijkstra),
            find(stats, env, g.dt, SelectorKind::Mdp),
        ) {
            out.push((g.dt, d, m));
        }
    }
    out
}

/// The environments run, in run order.
fn envs(stats: &[GroupStats]) -> Vec<&str> {
    let mut out: Vec<&str> = Vec::new();
    for g in stats {
        if !out.contains(&g.env.as_str()) {
            out.push(&g.env);
        }
    }
    out
}

fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let v: Vec<f64> = values.collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// MDP's value above Dij.'s at every Δt of the contrast environments.
fn mdp_above(
    stats: &[GroupStats],
    what: &str,
    value: impl Fn(&GroupStats) -> Option<f64>,
) -> Vec<Check> {
    let mut checks: Vec<Check> = Vec::new();
    for env in CONTRAST_ENVS {
        for (dt, d, m) in pairs(stats, env) {
            checks.push(match (value(d), value(m)) {
                (Some(dv), Some(mv)) => (
                    mv > dv,
                    format!(
                        "{env} Δt {dt}: MDP {what} {mv:.3} {} Dij. {dv:.3}",
                        if mv > dv { ">" } else { "≤" }
                    ),
                ),
                _ => (
                    false,
                    format!(
                        "{env} Δt {dt}: no {what} (solved Dij. {}/{}, MDP {}/{})",
                        d.solved, d.runs, m.solved, m.runs
                    ),
                ),
            });
        }
    }
    checks
}

/// The paper's statements about its tables, S1–S6, checked on `stats`.
pub fn statements(stats: &[GroupStats]) -> Vec<Statement> {
    vec![
        statement(
            "S1",
            "MDP prob·m higher than Dij.'s on motivating, office1 and office1-star, at every Δt",
            mdp_above(stats, "prob·m", prob_with_priors),
        ),
        statement(
            "S2",
            "MDP and Dij. prob·m about equal on office2: |MDP − Dij.| ≤ 0.1 at every Δt",
            s2_checks(stats),
        ),
        statement(
            "S3",
            "MDP solutions longer than Dij.'s on motivating, office1 and office1-star, at every Δt",
            mdp_above(stats, "length", |g| g.length.map(|e| e.mean)),
        ),
        statement(
            "S4",
            "MDP memory at least Dij.'s (\"slightly higher\"), each environment averaged over Δt",
            s4_checks(stats),
        ),
        statement(
            "S5",
            "office2 motion time much higher than office1's: ≥ 10× for each selector and ≥ 1 s per run",
            s5_checks(stats),
        ),
        statement(
            "S6",
            "MDP pct ≫ Dij.'s when the MDP is solved by value iteration from scratch: median ≥ 10× on each environment",
            s6_checks(stats),
        ),
    ]
}

/// A group's mean prob·m, if any of its runs was solved.
fn prob_with_priors(g: &GroupStats) -> Option<f64> {
    g.prob_with_priors.map(|e| e.mean)
}

/// S2: on office2, per Δt, whether MDP and Dij. prob·m lie within [`S2_TOLERANCE`].
fn s2_checks(stats: &[GroupStats]) -> Vec<Check> {
    pairs(stats, "office2")
        .into_iter()
        .map(|(dt, d, m)| match (prob_with_priors(d), prob_with_priors(m)) {
            (Some(dv), Some(mv)) => {
                let gap = (mv - dv).abs();
                (
                    gap <= S2_TOLERANCE + 1e-12,
                    format!(
                        "office2 Δt {dt}: |MDP {mv:.3} − Dij. {dv:.3}| = {gap:.3} {} {S2_TOLERANCE}",
                        if gap <= S2_TOLERANCE + 1e-12 { "≤" } else { ">" }
                    ),
                )
            }
            _ => (
                false,
                format!(
                    "office2 Δt {dt}: no prob·m (solved Dij. {}/{}, MDP {}/{})",
                    d.solved, d.runs, m.solved, m.runs
                ),
            ),
        })
        .collect()
}

/// S4: per environment, whether the MDP's memory averaged over Δt is at least Dij.'s.
fn s4_checks(stats: &[GroupStats]) -> Vec<Check> {
    let mut checks: Vec<Check> = Vec::new();
    for env in envs(stats) {
        let p = pairs(stats, env);
        if let (Some(d), Some(m)) = (
            mean(p.iter().map(|x| x.1.mem.mean)),
            mean(p.iter().map(|x| x.2.mem.mean)),
        ) {
            checks.push((
                m >= d,
                format!(
                    "{env}: MDP {m:.4} MB {} Dij. {d:.4} MB",
                    if m >= d { "≥" } else { "<" }
                ),
            ));
        }
    }
    checks
}

/// S5: per selector, whether office2's motion time is [`S5_FACTOR`] office1's and at least
/// [`S5_MIN_SECONDS`], over the Δt both were run at.
fn s5_checks(stats: &[GroupStats]) -> Vec<Check> {
    let mut checks: Vec<Check> = Vec::new();
    for selector in [SelectorKind::Dijkstra, SelectorKind::Mdp] {
        let dts: Vec<f64> = stats
            .iter()
            .filter(|g| g.env == "office2" && g.selector == selector)
            .map(|g| g.dt)
            .filter(|&dt| find(stats, "office1", dt, selector).is_some())
            .collect();
        let time = |env: &str| {
            mean(
                dts.iter()
                    .filter_map(|&dt| find(stats, env, dt, selector))
                    .map(|g| g.time.mean),
            )
        };
        if let (Some(t1), Some(t2)) = (time("office1"), time("office2")) {
            let ok = t2 >= S5_FACTOR * t1 && t2 >= S5_MIN_SECONDS;
            checks.push((
                ok,
                format!(
                    "{}: office2 {t2:.3} s vs office1 {t1:.3} s ({:.1}×){}",
                    selector.label(),
                    if t1 > 0.0 { t2 / t1 } else { f64::INFINITY },
                    if t2 < S5_MIN_SECONDS {
                        format!(", below {S5_MIN_SECONDS} s")
                    } else {
                        String::new()
                    }
                ),
            ));
        }
    }
    checks
}

/// S6: per environment, whether the median MDP pct by value iteration from scratch is
/// [`S6_FACTOR`] Dij.'s.
fn s6_checks(stats: &[GroupStats]) -> Vec<Check> {
    let mut checks: Vec<Check> = Vec::new();
    for env in envs(stats) {
        let p = pairs(stats, env);
        let vi = mean(
            p.iter()
                .filter_map(|x| x.2.pct_value_iteration.map(|e| e.median)),
        );
        let (Some(vi), Some(dij), Some(incremental)) = (
            vi,
            mean(p.iter().map(|x| x.1.pct.median)),
            mean(p.iter().map(|x| x.2.pct.median)),
        ) else {
            continue;
        };
        let ok = vi >= S6_FACTOR * dij;
        checks.push((
            ok,
            format!(
                "{env}: median MDP pct by value iteration {vi:.2} ms {} {S6_FACTOR} × Dij. {dij:.2} ms (incremental MDP pct {incremental:.2} ms)",
                if ok { "≥" } else { "<" }
            ),
        ));
    }
    checks
}

/// The fidelity table, the prob·m count and the statements, as markdown.
pub fn markdown(stats: &[GroupStats]) -> String {
    let all = cells(stats);
    let mut out = String::from("## Fidelity to the paper\n\n");
    out.push_str(
        "Each cell: our mean / the paper's value / ours − the paper's. prob·m is compared with \
         the paper's prob (the paper's numbers are on that scale).\n\n",
    );
    out.push_str("| env | Δt (s) | | time (s) | mem (MB) | pct (ms) | length | prob·m |\n");
    out.push_str("|:---|---:|:---|---:|---:|---:|---:|---:|\n");
    for chunk in all.chunks(METRICS.len()) {
        let first = &chunk[0];
        let selector = SelectorKind::parse(&first.selector)
            .map_or(first.selector.clone(), |s| s.label().to_string());
        let _ = write!(out, "| {} | {:.2} | {selector} |", first.env, first.dt);
        for (cell, decimals) in chunk.iter().zip([2, 2, 1, 2, 2]) {
            let ours = cell
                .ours
                .map_or("—".to_string(), |o| format!("{o:.decimals$}"));
            let diff = cell
                .difference
                .map_or("—".to_string(), |d| format!("{d:+.decimals$}"));
            let _ = write!(out, " {ours} / {:.decimals$} / {diff} |", cell.paper);
        }
        out.push('\n');
    }
    let within = prob_within(&all);
    let _ = writeln!(
        out,
        "\nprob·m cells within {} of the paper's prob: {} of {}.\n",
        within.tolerance, within.count, within.of
    );
    out.push_str("## The paper's statements\n\n");
    for s in statements(stats) {
        let _ = writeln!(
            out,
            "- **{}** {}: {}. {}.",
            s.id,
            s.status.label(),
            s.claim,
            s.evidence
        );
    }
    out
}

/// `Ok` with a summary when every statement that was run holds; `Err` naming those that fail.
pub fn check_statements(stats: &[GroupStats]) -> Result<String, String> {
    let all = statements(stats);
    let failing: Vec<String> = all
        .iter()
        .filter(|s| s.status == Status::Fails)
        .map(|s| format!("{} ({})", s.id, s.evidence))
        .collect();
    if !failing.is_empty() {
        return Err(failing.join("; "));
    }
    let summary: Vec<String> = all
        .iter()
        .map(|s| format!("{} {}", s.id, s.status.label()))
        .collect();
    Ok(format!("statements: {}", summary.join(", ")))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::runner::RunRecord;
    use crate::runner::tests::record;
    use crate::stats::group_stats;

    /// A synthetic run with prob·m `prob_m`, length, time, mem and pct as given.
    pub(crate) fn run(
        env: &str,
        dt: f64,
        selector: SelectorKind,
        (prob_m, length, time): (f64, f64, f64),
        (mem, pct, pct_vi): (f64, f64, Option<f64>),
    ) -> RunRecord {
        let mut r = record(env, dt, selector, 0, Some((length, prob_m)), time);
        let m = &mut r.report.metrics;
        m.prob_with_priors = Some(prob_m);
        m.mem = mem;
        m.pct = pct;
        m.pct_value_iteration = pct_vi;
        r
    }

    /// The paper's picture: MDP brighter and longer on the first three, equal on office2,
    /// office2 slow, MDP's memory a little higher, value iteration slow.
    pub(crate) fn paper_like() -> Vec<RunRecord> {
        let mut records = Vec::new();
        for env in ["motivating", "office1", "office1-star", "office2"] {
            let slow = if env == "office2" { 20.0 } else { 1.0 };
            let (dij, mdp) = if env == "office2" {
                (0.40, 0.42)
            } else {
                (0.075, 0.55)
            };
            for dt in [0.5, 1.0] {
                records.push(run(
                    env,
                    dt,
                    SelectorKind::Dijkstra,
                    (dij, 12.0, 0.1 * slow),
                    (0.01, 0.2, None),
                ));
                records.push(run(
                    env,
                    dt,
                    SelectorKind::Mdp,
                    (mdp, 14.0, 0.12 * slow),
                    (0.02, 0.3, Some(80.0)),
                ));
            }
        }
        records
    }

    fn status(stats: &[GroupStats]) -> Vec<(&'static str, Status)> {
        statements(stats).iter().map(|s| (s.id, s.status)).collect()
    }

    #[test]
    fn every_statement_holds_on_the_papers_picture() {
        let stats = group_stats(&paper_like());
        let all = statements(&stats);
        for s in &all {
            assert_eq!(s.status, Status::Holds, "{s:?}");
        }
        assert!(
            all[0]
                .evidence
                .contains("motivating Δt 0.5: MDP prob·m 0.550 > Dij. 0.075")
        );
        assert!(
            all[4]
                .evidence
                .contains("Dij.: office2 2.000 s vs office1 0.100 s (20.0×)"),
            "{}",
            all[4].evidence
        );
        assert!(all[5].evidence.contains("incremental MDP pct 0.30 ms"));
        assert!(check_statements(&stats).unwrap().contains("S1 holds"));
    }

    #[test]
    fn statements_fail_with_the_numbers_that_break_them() {
        let mut records = paper_like();
        for r in &mut records {
            let m = &mut r.report.metrics;
            if r.env == "office1" && r.dt == 1.0 && r.selector == SelectorKind::Mdp {
                // S1 and S3 break at one Δt of office1.
                m.prob_with_priors = Some(0.05);
                m.length = Some(10.0);
            }
            if r.env == "office2" && r.selector == SelectorKind::Mdp {
                // S2: 0.42 → 0.6 is more than 0.1 from Dij.'s 0.4.
                m.prob_with_priors = Some(0.6);
                // S4: less memory than Dij. on office2.
                m.mem = 0.001;
                // S5: MDP only 5× slower on office2 than office1.
                m.time = 0.6;
            }
            if r.selector == SelectorKind::Mdp && r.env == "motivating" {
                // S6: value iteration no slower than Dij.
                m.pct_value_iteration = Some(1.0);
            }
        }
        let stats = group_stats(&records);
        assert_eq!(
            status(&stats),
            [
                ("S1", Status::Fails),
                ("S2", Status::Fails),
                ("S3", Status::Fails),
                ("S4", Status::Fails),
                ("S5", Status::Fails),
                ("S6", Status::Fails)
            ]
        );
        let all = statements(&stats);
        assert!(
            all[0]
                .evidence
                .contains("office1 Δt 1: MDP prob·m 0.050 ≤ Dij. 0.075")
        );
        assert!(
            all[1].evidence.contains("= 0.200 > 0.1"),
            "{}",
            all[1].evidence
        );
        assert!(all[3].evidence.contains("office2: MDP 0.0010 MB < Dij."));
        assert!(
            all[4]
                .evidence
                .contains("MDP: office2 0.600 s vs office1 0.120 s (5.0×)")
        );
        assert!(
            all[5]
                .evidence
                .contains("motivating: median MDP pct by value iteration 1.00 ms <")
        );
        let err = check_statements(&stats).unwrap_err();
        assert!(err.starts_with("S1 ("), "{err}");
    }

    #[test]
    fn statements_about_environments_not_run_are_not_run() {
        let only: Vec<RunRecord> = paper_like()
            .into_iter()
            .filter(|r| r.env == "motivating")
            .map(|mut r| {
                r.report.metrics.pct_value_iteration = None;
                r
            })
            .collect();
        let stats = group_stats(&only);
        assert_eq!(
            status(&stats),
            [
                ("S1", Status::Holds),
                ("S2", Status::NotRun),
                ("S3", Status::Holds),
                ("S4", Status::Holds),
                ("S5", Status::NotRun),
                ("S6", Status::NotRun)
            ]
        );
        assert!(check_statements(&stats).is_ok());
        // A group without a solved run is data, and fails the comparison.
        let mut unsolved = only.clone();
        for r in unsolved
            .iter_mut()
            .filter(|r| r.selector == SelectorKind::Mdp)
        {
            r.report.solution = None;
        }
        let s = &statements(&group_stats(&unsolved))[0];
        assert_eq!(s.status, Status::Fails);
        assert!(
            s.evidence.contains("no prob·m (solved Dij. 1/1, MDP 0/1)"),
            "{}",
            s.evidence
        );
    }

    #[test]
    fn cells_pair_ours_with_the_papers_and_count_close_probs() {
        let stats = group_stats(&paper_like());
        let all = cells(&stats);
        // Two Δt of four environments × two selectors, five metrics each.
        assert_eq!(all.len(), 4 * 2 * 2 * 5);
        let c = all
            .iter()
            .find(|c| {
                c.env == "motivating"
                    && c.dt == 0.5
                    && c.selector == "dijkstra"
                    && c.metric == "prob·m"
            })
            .unwrap();
        assert_eq!((c.ours, c.paper), (Some(0.075), 0.07));
        assert!((c.difference.unwrap() - 0.005).abs() < 1e-12);
        let within = prob_within(&all);
        assert_eq!(within.of, 16);
        // Out of reach: Dij.'s 0.075 on office1 (paper 0.34, 0.31) and office1-star (0.37,
        // 0.26), and MDP's 0.55 on office1-star (0.75, 0.75).
        assert_eq!(within.count, 10);
        let text = markdown(&stats);
        assert!(
            text.contains("| motivating | 0.50 | Dij. | 0.10 / 0.04 / +0.06 | 0.01 / 0.00 / +0.01 | 0.2 / 0.2 / +0.0 | 12.00 / 12.52 / -0.52 |"),
            "{text}"
        );
        assert!(text.contains("prob·m cells within 0.15 of the paper's prob: 10 of 16."));
        assert!(text.contains("- **S2** holds: MDP and Dij. prob·m about equal on office2"));
    }
}
