//! The statistics of a sweep: per problem × selector means with 95% intervals, each selector's
//! mean-prob difference to Dijkstra per problem and over problems, and the share of problems
//! where a selector does at least as well as Dijkstra, or clearly better.
//!
//! * Per group, [`Estimate`] (Student t) over the runs; prob and length over solved runs only.
//! * Per problem, selector − Dijkstra mean prob with Welch's interval: the two selectors' runs
//!   are independent samples of different sizes (different runs solve) and spreads, so neither
//!   pairing by seed nor pooling the variances is justified.
//! * Over problems, every problem counts once: the mean of the per-problem values, with the
//!   Student-t interval over problems (a problem is a sample of the population of problems).

use stamp_core::SelectorKind;

use super::manifest::Settings;
use super::rows::RunRow;
use crate::stats::{Estimate, t_975};

/// A selector "holds its own" on a problem when its mean prob is at least Dijkstra's minus
/// this much.
pub const NOT_WORSE_MARGIN: f64 = 0.02;
/// A selector is "clearly better" on a problem when its mean prob is at least Dijkstra's plus
/// this much.
pub const BETTER_MARGIN: f64 = 0.1;
/// Slack for the margin comparisons, so that 0.30 − 0.02 ≤ 0.28 holds despite rounding.
const MARGIN_SLACK: f64 = 1e-9;

/// A difference of two means and the half-width of its 95% interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Difference {
    /// Mean of the first sample minus mean of the second.
    pub mean: f64,
    /// Half-width of the Welch 95% interval; `None` unless both samples have ≥ 2 values.
    pub half_width: Option<f64>,
}

/// Welch's two-sample interval for mean(a) − mean(b); `None` if either sample is empty.
pub fn welch(a: &[f64], b: &[f64]) -> Option<Difference> {
    let (ea, eb) = (Estimate::of(a)?, Estimate::of(b)?);
    let mean = ea.mean - eb.mean;
    if ea.n < 2 || eb.n < 2 {
        return Some(Difference {
            mean,
            half_width: None,
        });
    }
    let variance_of_mean = |values: &[f64], m: f64| {
        let n = values.len() as f64;
        values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0) / n
    };
    let (va, vb) = (variance_of_mean(a, ea.mean), variance_of_mean(b, eb.mean));
    let se = (va + vb).sqrt();
    if se == 0.0 {
        // Both samples constant: no spread, and Welch's degrees of freedom are 0/0.
        return Some(Difference {
            mean,
            half_width: Some(0.0),
        });
    }
    // Welch–Satterthwaite; rounding down keeps the interval conservative.
    let df = (va + vb).powi(2) / (va.powi(2) / (ea.n - 1) as f64 + vb.powi(2) / (eb.n - 1) as f64);
    let df = (df.floor() as usize).max(1);
    Some(Difference {
        mean,
        half_width: Some(t_975(df) * se),
    })
}

/// What the runs of one selector on one problem give.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// Problem name.
    pub problem: String,
    /// Selector.
    pub selector: SelectorKind,
    /// Finished runs.
    pub runs: usize,
    /// Solved runs.
    pub solved: usize,
    /// Of those, runs solved by the fallback at MaxT (no proposal accepted).
    pub fallbacks: usize,
    /// Probability of feasibility over solved runs.
    pub prob: Option<Estimate>,
    /// Solution length over solved runs.
    pub length: Option<Estimate>,
    /// Motion-planning time, s.
    pub time: Estimate,
    /// Slices.
    pub slices: Estimate,
    /// Selection time, ms per run.
    pub pct: Estimate,
    /// Mean prob minus Dijkstra's on this problem (`None` for Dijkstra itself, or when either
    /// solved nothing).
    pub diff: Option<Difference>,
}

/// One selector over all problems.
#[derive(Debug, Clone, PartialEq)]
pub struct Overall {
    /// Selector.
    pub selector: SelectorKind,
    /// Problems with at least one finished run.
    pub problems: usize,
    /// Finished runs.
    pub runs: usize,
    /// Solved runs.
    pub solved: usize,
    /// Of those, runs solved by the fallback at MaxT.
    pub fallbacks: usize,
    /// Mean over problems of the per-problem mean prob (problems with a solved run).
    pub prob: Option<Estimate>,
    /// Mean over problems of the per-problem mean length.
    pub length: Option<Estimate>,
    /// Mean over problems of the mean motion time.
    pub time: Option<Estimate>,
    /// Mean over problems of the mean slices.
    pub slices: Option<Estimate>,
    /// Mean over problems of the mean selection time, ms.
    pub pct: Option<Estimate>,
    /// Mean over problems of the per-problem prob difference to Dijkstra.
    pub diff: Option<Estimate>,
    /// Problems where both this selector and Dijkstra solved something.
    pub compared: usize,
    /// Of those, problems where its mean prob ≥ Dijkstra's − [`NOT_WORSE_MARGIN`].
    pub not_worse: usize,
    /// Of those, problems where its mean prob ≥ Dijkstra's + [`BETTER_MARGIN`].
    pub better: usize,
}

/// Everything the tables, CSV, JSON and figure show.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Per problem × selector, in settings order (groups without a finished run left out).
    pub groups: Vec<Group>,
    /// Per selector, in settings order.
    pub overall: Vec<Overall>,
}

fn values(rows: &[&RunRow], f: impl Fn(&RunRow) -> Option<f64>) -> Vec<f64> {
    rows.iter().filter_map(|r| f(r)).collect()
}

/// One group's statistics, without the comparison to Dijkstra.
fn group(problem: &str, selector: SelectorKind, rows: &[&RunRow]) -> Option<Group> {
    Some(Group {
        problem: problem.to_string(),
        selector,
        runs: rows.len(),
        solved: rows.iter().filter(|r| r.solved).count(),
        fallbacks: rows.iter().filter(|r| r.fallback).count(),
        prob: Estimate::of(&values(rows, |r| r.prob)),
        length: Estimate::of(&values(rows, |r| r.length)),
        time: Estimate::of(&values(rows, |r| Some(r.time)))?,
        slices: Estimate::of(&values(rows, |r| Some(r.slices as f64)))?,
        pct: Estimate::of(&values(rows, |r| Some(r.pct)))?,
        diff: None,
    })
}

/// Groups `rows` by problem and selector in the order of `settings`; the order of `rows` does
/// not matter.
pub fn summarise(settings: &Settings, rows: &[RunRow]) -> Summary {
    let mut groups = Vec::new();
    for problem in &settings.problems {
        let mut of_problem: Vec<&RunRow> =
            rows.iter().filter(|r| r.problem == problem.name).collect();
        // Floating-point sums depend on order: sorting makes the result independent of the
        // order rows arrive in (shards, threads).
        of_problem.sort_by_key(|r| (r.selector, r.run));
        let probs = |selector: SelectorKind| {
            values(&of_problem, |r| r.prob.filter(|_| r.selector == selector))
        };
        let baseline = probs(SelectorKind::Dijkstra);
        for &selector in &settings.selectors {
            let of_group: Vec<&RunRow> = of_problem
                .iter()
                .copied()
                .filter(|r| r.selector == selector)
                .collect();
            let Some(mut g) = group(&problem.name, selector, &of_group) else {
                continue;
            };
            if selector != SelectorKind::Dijkstra
                && settings.selectors.contains(&SelectorKind::Dijkstra)
            {
                g.diff = welch(&probs(selector), &baseline);
            }
            groups.push(g);
        }
    }
    let overall = settings
        .selectors
        .iter()
        .map(|&s| overall(s, &groups))
        .collect();
    Summary { groups, overall }
}

/// One selector's figures over problems, from its groups.
fn overall(selector: SelectorKind, groups: &[Group]) -> Overall {
    let mine: Vec<&Group> = groups.iter().filter(|g| g.selector == selector).collect();
    let over = |f: &dyn Fn(&Group) -> Option<f64>| {
        Estimate::of(&mine.iter().filter_map(|g| f(g)).collect::<Vec<_>>())
    };
    let diffs: Vec<f64> = mine.iter().filter_map(|g| g.diff.map(|d| d.mean)).collect();
    let slack = |margin: f64| {
        diffs
            .iter()
            .filter(|&&d| d >= margin - MARGIN_SLACK)
            .count()
    };
    Overall {
        selector,
        problems: mine.len(),
        runs: mine.iter().map(|g| g.runs).sum(),
        solved: mine.iter().map(|g| g.solved).sum(),
        fallbacks: mine.iter().map(|g| g.fallbacks).sum(),
        prob: over(&|g| g.prob.map(|e| e.mean)),
        length: over(&|g| g.length.map(|e| e.mean)),
        time: over(&|g| Some(g.time.mean)),
        slices: over(&|g| Some(g.slices.mean)),
        pct: over(&|g| Some(g.pct.mean)),
        diff: Estimate::of(&diffs),
        compared: diffs.len(),
        not_worse: slack(-NOT_WORSE_MARGIN),
        better: slack(BETTER_MARGIN),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::manifest::tests::settings;
    use crate::sweep::rows::tests::row;
    use SelectorKind::{Dijkstra, Mdp, MdpLookahead};

    const THREE: [SelectorKind; 3] = [Dijkstra, Mdp, MdpLookahead];

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn welch_of_a_known_sample() {
        // a: 1, 2, 3 (mean 2, s² 1); b: 2, 4, 6, 8 (mean 5, s² 20/3).
        // va = 1/3, vb = 5/3, se = √2, df = 4 / (1/18 + 25/27) = 4.07… → 4, t₀.₉₇₅(4).
        let d = welch(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0, 8.0]).unwrap();
        assert!(close(d.mean, -3.0));
        assert!(
            close(d.half_width.unwrap(), t_975(4) * 2f64.sqrt()),
            "{d:?}"
        );
    }

    #[test]
    fn welch_edge_cases() {
        assert_eq!(welch(&[], &[1.0]), None);
        assert_eq!(
            welch(&[0.5], &[0.25, 0.75]),
            Some(Difference {
                mean: 0.0,
                half_width: None
            })
        );
        assert_eq!(
            welch(&[1.0, 1.0], &[0.25, 0.25, 0.25]).unwrap().half_width,
            Some(0.0)
        );
        // One constant sample: df is the other's n − 1.
        let d = welch(&[1.0, 1.0, 1.0], &[0.0, 1.0]).unwrap();
        assert!(close(d.half_width.unwrap(), t_975(1) * 0.5), "{d:?}");
    }

    fn sample() -> Vec<RunRow> {
        vec![
            // p: Dijkstra 0.1, 0.3 (one unsolved); MDP 0.9, 1.0; look-ahead 0.2, 0.3.
            row("p", Dijkstra, 0, Some((0.1, 10.0))),
            row("p", Dijkstra, 1, Some((0.3, 12.0))),
            row("p", Dijkstra, 2, None),
            row("p", Mdp, 0, Some((0.9, 20.0))),
            row("p", Mdp, 1, Some((1.0, 22.0))),
            row("p", MdpLookahead, 0, Some((0.2, 9.0))),
            row("p", MdpLookahead, 1, Some((0.3, 9.0))),
            // q: Dijkstra 0.5; MDP 0.49 (holds its own, not better); look-ahead unsolved.
            row("q", Dijkstra, 0, Some((0.5, 5.0))),
            row("q", Mdp, 0, Some((0.49, 6.0))),
            row("q", MdpLookahead, 0, None),
        ]
    }

    #[test]
    fn groups_of_a_known_sample() {
        let s = summarise(&settings(&["p", "q"], &THREE, 3), &sample());
        assert_eq!(s.groups.len(), 6);
        let p_dij = &s.groups[0];
        assert_eq!((p_dij.problem.as_str(), p_dij.selector), ("p", Dijkstra));
        assert_eq!((p_dij.runs, p_dij.solved), (3, 2));
        assert!(close(p_dij.prob.unwrap().mean, 0.2));
        assert!(close(p_dij.length.unwrap().mean, 11.0));
        assert!(close(p_dij.slices.mean, 5.0)); // 4, 5, 6
        assert!(close(p_dij.time.mean, 0.002)); // 0.001, 0.002, 0.003
        assert_eq!(p_dij.diff, None);
        let p_mdp = &s.groups[1];
        let d = p_mdp.diff.unwrap();
        assert!(close(d.mean, 0.75));
        // va = 0.005/2, vb = 0.02/2, df = 1.47… → 1, t₀.₉₇₅(1).
        assert!(close(d.half_width.unwrap(), t_975(1) * 0.0125f64.sqrt()));
        let q_la = &s.groups[5];
        assert_eq!((q_la.solved, q_la.prob, q_la.diff), (0, None, None));
    }

    #[test]
    fn overall_counts_every_problem_once() {
        let s = summarise(&settings(&["p", "q"], &THREE, 3), &sample());
        let [dij, mdp, la] = &s.overall[..] else {
            panic!("{:?}", s.overall)
        };
        assert_eq!((dij.problems, dij.runs, dij.solved), (2, 4, 3));
        // Mean of the per-problem means 0.2 and 0.5, not of the three runs.
        assert!(close(dij.prob.unwrap().mean, 0.35));
        assert_eq!((dij.diff, dij.compared), (None, 0));
        // MDP: differences 0.75 and −0.01.
        let diff = mdp.diff.unwrap();
        assert!(close(diff.mean, 0.37));
        let sd = ((0.38f64.powi(2) * 2.0) / 1.0).sqrt();
        assert!(close(diff.half_width.unwrap(), t_975(1) * sd / 2f64.sqrt()));
        assert_eq!((mdp.compared, mdp.not_worse, mdp.better), (2, 2, 1));
        // Look-ahead: only p compares (0.25 − 0.2 = 0.05): holds its own, not better.
        assert_eq!((la.compared, la.not_worse, la.better), (1, 1, 0));
        assert_eq!(la.solved, 2);
    }

    #[test]
    fn row_order_does_not_matter() {
        let settings = settings(&["p", "q"], &THREE, 3);
        let mut rows = sample();
        let forward = summarise(&settings, &rows);
        rows.reverse();
        rows.swap(0, 4);
        assert_eq!(summarise(&settings, &rows), forward);
    }

    #[test]
    fn no_comparison_without_dijkstra() {
        let s = summarise(&settings(&["p", "q"], &[Mdp], 3), &sample());
        assert_eq!(s.groups.len(), 2);
        assert!(s.groups.iter().all(|g| g.diff.is_none()));
        assert_eq!(s.overall[0].compared, 0);
    }
}
