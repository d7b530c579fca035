//! The work list of a sweep (problem × selector × run, in a fixed order) and its split into
//! shards.
//!
//! Shard `I/N` owns the jobs whose index `k` in the work list has `k mod N = I − 1`. Every
//! shard computes the same list from the same command line, so the shards of one sweep cover
//! its jobs exactly once without talking to each other; dealing jobs out round-robin (runs are
//! the innermost loop) spreads slow problems over all shards.

use std::fmt;

use serde::{Deserialize, Serialize};
use stamp_core::SelectorKind;

/// One shard of a sweep: the `index`-th (1-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which shard, 1 ≤ index ≤ count.
    pub index: u32,
    /// How many shards the sweep is split into.
    pub count: u32,
}

impl Shard {
    /// Whether job `k` of the work list belongs to this shard.
    pub fn owns(&self, k: usize) -> bool {
        // `count` ≥ 1 is guaranteed by `parse_shard`; the max keeps a hand-made value harmless.
        k % self.count.max(1) as usize == (self.index as usize).saturating_sub(1)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Parses `I/N` with 1 ≤ I ≤ N (the value of `--shard`).
pub fn parse_shard(text: &str) -> Result<Shard, String> {
    let bad = || format!("shard {text:?} must be I/N with 1 ≤ I ≤ N, e.g. 3/8");
    let (index, count) = text.trim().split_once('/').ok_or_else(bad)?;
    let index: u32 = index.trim().parse().map_err(|_| bad())?;
    let count: u32 = count.trim().parse().map_err(|_| bad())?;
    if index == 0 || count == 0 || index > count {
        return Err(bad());
    }
    Ok(Shard { index, count })
}

/// One run of the work list.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JobKey<'a> {
    /// The problem's name.
    pub problem: &'a str,
    /// The selector.
    pub selector: SelectorKind,
    /// Run number, from 0.
    pub run: u32,
}

impl JobKey<'_> {
    /// The run's seed: run r uses seed r + 1, as `stamp solve --seed` would.
    pub fn seed(&self) -> u64 {
        seed_of(self.run)
    }
}

/// The seed of run `run` (0-based): `run + 1`, so `--runs 5` means seeds 1 to 5.
pub fn seed_of(run: u32) -> u64 {
    u64::from(run) + 1
}

/// Every job of a sweep, problems outermost, then selectors, then runs, in the given orders.
pub fn work_list<'a>(
    problems: &'a [String],
    selectors: &[SelectorKind],
    runs: u32,
) -> Vec<JobKey<'a>> {
    let mut jobs = Vec::with_capacity(problems.len() * selectors.len() * runs as usize);
    for problem in problems {
        for &selector in selectors {
            for run in 0..runs {
                jobs.push(JobKey {
                    problem,
                    selector,
                    run,
                });
            }
        }
    }
    jobs
}

/// The jobs of `shard` (all of them for `None`), in work-list order.
pub fn share<'a>(jobs: &[JobKey<'a>], shard: Option<Shard>) -> Vec<JobKey<'a>> {
    jobs.iter()
        .enumerate()
        .filter(|(k, _)| shard.is_none_or(|s| s.owns(*k)))
        .map(|(_, job)| *job)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("p{i}")).collect()
    }

    #[test]
    fn shards_cover_every_job_exactly_once() {
        let problems = names(3);
        let jobs = work_list(&problems, &SelectorKind::ALL, 5);
        assert_eq!(jobs.len(), 3 * SelectorKind::ALL.len() * 5);
        // Including more shards than jobs, where some shards are empty.
        for count in [1, 2, 3, 4, 7, 45, 100] {
            let mut seen: HashMap<JobKey<'_>, u32> = HashMap::new();
            for index in 1..=count {
                for job in share(&jobs, Some(Shard { index, count })) {
                    *seen.entry(job).or_default() += 1;
                }
            }
            assert_eq!(seen.len(), jobs.len(), "N = {count}");
            assert!(seen.values().all(|&n| n == 1), "N = {count}");
        }
    }

    #[test]
    fn shards_are_balanced_and_keep_work_list_order() {
        let problems = names(2);
        let jobs = work_list(&problems, &[SelectorKind::Dijkstra, SelectorKind::Mdp], 5);
        let sizes: Vec<usize> = (1..=3)
            .map(|index| share(&jobs, Some(Shard { index, count: 3 })).len())
            .collect();
        assert_eq!(sizes, [7, 7, 6]);
        let first = share(&jobs, Some(Shard { index: 1, count: 3 }));
        assert_eq!(first[0], jobs[0]);
        assert_eq!(first[1], jobs[3]);
        assert_eq!(share(&jobs, None), jobs);
    }

    #[test]
    fn work_list_order_and_seeds() {
        let problems = names(2);
        let jobs = work_list(&problems, &[SelectorKind::Dijkstra, SelectorKind::Mdp], 2);
        let listed: Vec<(&str, &str, u32, u64)> = jobs
            .iter()
            .map(|j| (j.problem, j.selector.name(), j.run, j.seed()))
            .collect();
        assert_eq!(
            listed,
            [
                ("p0", "dijkstra", 0, 1),
                ("p0", "dijkstra", 1, 2),
                ("p0", "mdp", 0, 1),
                ("p0", "mdp", 1, 2),
                ("p1", "dijkstra", 0, 1),
                ("p1", "dijkstra", 1, 2),
                ("p1", "mdp", 0, 1),
                ("p1", "mdp", 1, 2),
            ]
        );
    }

    #[test]
    fn shard_specs_parse() {
        assert_eq!(parse_shard("1/1"), Ok(Shard { index: 1, count: 1 }));
        assert_eq!(parse_shard(" 3 / 8 "), Ok(Shard { index: 3, count: 8 }));
        assert_eq!(parse_shard("8/8").unwrap().to_string(), "8/8");
    }

    #[test]
    fn bad_shard_specs_are_rejected() {
        for bad in [
            "", "1", "0/4", "5/4", "1/0", "0/0", "-1/4", "a/b", "1/4/2", "1.5/4", "/4", "1/",
        ] {
            let err = parse_shard(bad).unwrap_err();
            assert!(err.contains("I/N"), "{bad:?}: {err}");
        }
    }
}
