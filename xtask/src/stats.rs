//! Means and 95% confidence intervals per (environment, Δt, selector) group.
//!
//! The interval is the Student-t one: mean ± t₀.₉₇₅(n − 1) · s / √n with s the sample standard
//! deviation. Runs without a solution count towards the group's size and success rate, and
//! towards time, mem and pct (they did spend that effort), but not towards length and prob,
//! which only exist for a solution.

use stamp_core::SelectorKind;
use statrs::distribution::{ContinuousCDF, StudentsT};
use statrs::statistics::{Data, Median};

use crate::runner::RunRecord;

/// Mean of a sample and the half-width of its 95% confidence interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Sample size.
    pub n: usize,
    /// Sample mean.
    pub mean: f64,
    /// Half-width of the 95% interval; `None` for a single value (no spread to estimate).
    pub half_width: Option<f64>,
    /// Sample median (`statrs`), for measurements one outlier can dominate.
    pub median: f64,
}

impl Estimate {
    /// The estimate of `values`; `None` when there are none.
    pub fn of(values: &[f64]) -> Option<Estimate> {
        let n = values.len();
        if n == 0 {
            return None;
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let half_width = (n > 1).then(|| {
            let variance = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            t_975(n - 1) * (variance / n as f64).sqrt()
        });
        let median = Data::new(values.to_vec()).median();
        Some(Estimate {
            n,
            mean,
            half_width,
            median,
        })
    }
}

/// t₀.₉₇₅ with `df` degrees of freedom (≥ 1), Student's t quantile from `statrs`; infinite for
/// `df = 0`, where a sample of one has no spread to estimate.
pub fn t_975(df: usize) -> f64 {
    if df == 0 {
        return f64::INFINITY;
    }
    StudentsT::new(0.0, 1.0, df as f64)
        .expect("a positive number of degrees of freedom is a valid Student's t")
        .inverse_cdf(0.975)
}

/// Everything the tables say about one (environment, Δt, selector) group.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupStats {
    /// Environment name.
    pub env: String,
    /// Slice length Δt in seconds.
    pub dt: f64,
    /// Task-path selector.
    pub selector: SelectorKind,
    /// Runs in the group.
    pub runs: usize,
    /// Runs that found a solution.
    pub solved: usize,
    /// Motion-planning time, s.
    pub time: Estimate,
    /// Exploration memory, MB.
    pub mem: Estimate,
    /// Time in SelectPossibleTaskPath, ms.
    pub pct: Estimate,
    /// Solution length, over solved runs.
    pub length: Option<Estimate>,
    /// Solution probability of feasibility, over solved runs.
    pub prob: Option<Estimate>,
    /// `prob` with each plan's probability times its option's prior m(e), over solved runs.
    pub prob_with_priors: Option<Estimate>,
    /// Time SelectPossibleTaskPath would have taken with the MDP built afresh and solved by
    /// value iteration at every call, ms, over the runs that measured it.
    pub pct_value_iteration: Option<Estimate>,
    /// Slices per run.
    pub slices: Estimate,
    /// Slices per plan found, per run (a run without a plan counts its slices).
    pub slices_per_plan: Estimate,
    /// Proposals per run that differed from the one before.
    pub reroutes: Estimate,
    /// Share of runs with more slices than plans found: some slice of Δt ended without a plan.
    pub unfinished_slice_share: f64,
}

/// Groups `records` by (env, Δt, selector) in first-appearance order and summarises each.
pub fn group_stats(records: &[RunRecord]) -> Vec<GroupStats> {
    let mut keys: Vec<(&str, f64, SelectorKind)> = Vec::new();
    for r in records {
        let key = (r.env.as_str(), r.dt, r.selector);
        if !keys.contains(&key) {
            keys.push(key);
        }
    }
    keys.into_iter()
        .filter_map(|(env, dt, selector)| {
            let group: Vec<&RunRecord> = records
                .iter()
                .filter(|r| r.env == env && r.dt == dt && r.selector == selector)
                .collect();
            let metric = |f: &dyn Fn(&RunRecord) -> Option<f64>| -> Vec<f64> {
                group.iter().filter_map(|r| f(r)).collect()
            };
            Some(GroupStats {
                env: env.to_string(),
                dt,
                selector,
                runs: group.len(),
                solved: group.iter().filter(|r| r.report.solution.is_some()).count(),
                time: Estimate::of(&metric(&|r| Some(r.report.metrics.time)))?,
                mem: Estimate::of(&metric(&|r| Some(r.report.metrics.mem)))?,
                pct: Estimate::of(&metric(&|r| Some(r.report.metrics.pct)))?,
                length: Estimate::of(&metric(&|r| r.solved_metric(r.report.metrics.length))),
                prob: Estimate::of(&metric(&|r| r.solved_metric(r.report.metrics.prob))),
                prob_with_priors: Estimate::of(&metric(&|r| {
                    r.solved_metric(r.report.metrics.prob_with_priors)
                })),
                pct_value_iteration: Estimate::of(&metric(&|r| {
                    r.report.metrics.pct_value_iteration
                })),
                slices: Estimate::of(&metric(&|r| Some(r.report.metrics.slices as f64)))?,
                slices_per_plan: Estimate::of(&metric(&|r| {
                    let m = &r.report.metrics;
                    Some(m.slices as f64 / m.plans_found.max(1) as f64)
                }))?,
                reroutes: Estimate::of(&metric(&|r| Some(r.report.metrics.reroutes as f64)))?,
                unfinished_slice_share: group
                    .iter()
                    .filter(|r| r.report.metrics.slices > r.report.metrics.plans_found)
                    .count() as f64
                    / group.len() as f64,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runner::tests::record;

    #[test]
    fn estimate_of_known_sample() {
        // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, sample sd √(32/7), t(7) = 2.365.
        let e = Estimate::of(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).unwrap();
        assert_eq!(e.n, 8);
        assert!((e.mean - 5.0).abs() < 1e-12);
        let expected = t_975(7) * (32.0f64 / 7.0 / 8.0).sqrt();
        assert!((e.half_width.unwrap() - expected).abs() < 1e-12);
    }

    #[test]
    fn estimate_edge_cases() {
        assert_eq!(Estimate::of(&[]), None);
        assert_eq!(
            Estimate::of(&[3.0]),
            Some(Estimate {
                n: 1,
                mean: 3.0,
                half_width: None,
                median: 3.0,
            })
        );
        assert_eq!(
            Estimate::of(&[1.0, 1.0, 1.0]).unwrap().half_width,
            Some(0.0)
        );
        // One outlier moves the mean, not the median.
        let e = Estimate::of(&[1.0, 2.0, 30.0]).unwrap();
        assert_eq!((e.mean, e.median), (11.0, 2.0));
    }

    #[test]
    fn t_quantiles_match_the_published_table_and_decrease_to_the_normal_limit() {
        // Standard tables, three decimals.
        for (df, t) in [
            (1, 12.706),
            (7, 2.365),
            (29, 2.045),
            (40, 2.021),
            (120, 1.980),
        ] {
            assert!((t_975(df) - t).abs() < 5e-4, "df {df}: {}", t_975(df));
        }
        assert!((t_975(1_000_000) - 1.960).abs() < 1e-3);
        let mut previous = f64::INFINITY;
        for df in 1..500 {
            let t = t_975(df);
            assert!(t < previous, "df {df}");
            previous = t;
        }
    }

    #[test]
    fn unsolved_runs_count_in_size_and_effort_but_not_in_length_or_prob() {
        let records = vec![
            record(
                "motivating",
                0.5,
                SelectorKind::Mdp,
                0,
                Some((10.0, 0.5)),
                1.0,
            ),
            record("motivating", 0.5, SelectorKind::Mdp, 1, None, 3.0),
            record(
                "motivating",
                0.5,
                SelectorKind::Mdp,
                2,
                Some((14.0, 0.7)),
                2.0,
            ),
            record("motivating", 0.5, SelectorKind::Dijkstra, 0, None, 1.0),
        ];
        let stats = group_stats(&records);
        assert_eq!(stats.len(), 2);
        let mdp = &stats[0];
        assert_eq!(
            (mdp.env.as_str(), mdp.selector, mdp.runs, mdp.solved),
            ("motivating", SelectorKind::Mdp, 3, 2)
        );
        assert!((mdp.time.mean - 2.0).abs() < 1e-12);
        assert!((mdp.length.unwrap().mean - 12.0).abs() < 1e-12);
        assert!((mdp.prob.unwrap().mean - 0.6).abs() < 1e-12);
        assert!((mdp.prob_with_priors.unwrap().mean - 0.54).abs() < 1e-12);
        assert_eq!(mdp.pct_value_iteration.unwrap().mean, 20.0);
        // Four slices for two plans in every synthetic run.
        assert_eq!(
            (
                mdp.slices.mean,
                mdp.reroutes.mean,
                mdp.unfinished_slice_share
            ),
            (4.0, 1.0, 1.0)
        );
        assert!((mdp.slices_per_plan.mean - 2.0).abs() < 1e-12);
        let dij = &stats[1];
        assert_eq!(
            (dij.runs, dij.solved, dij.length, dij.prob),
            (1, 0, None, None)
        );
        assert_eq!(
            (dij.prob_with_priors, dij.pct_value_iteration),
            (None, None)
        );
    }
}
