//! `cargo xtask merge`: joins the outputs of the shards of one sweep into the outputs the
//! unsharded sweep would have written.
//!
//! Each input directory holds a `sweep.json` and a `runs.csv`. The inputs must have equal
//! settings (problems and their file contents, selectors, runs, budget, MaxT), and together
//! account for every run of the sweep exactly once: a run that two inputs both hold is
//! rejected (as a duplicate if they agree, as a conflict if not), and so is a sweep with runs
//! missing (a shard not given, or not finished). A run that failed in its shard counts as
//! accounted for, as it would in an unsharded sweep.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use stamp_core::SelectorKind;

use super::manifest::{FORMAT, Manifest, RunFailure, Settings};
use super::rows::{RunRow, parse_csv};
use super::shard::{JobKey, seed_of};

/// The outputs of one shard (or of a whole sweep).
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// Where they were read from.
    pub dir: PathBuf,
    /// Its `sweep.json`.
    pub manifest: Manifest,
    /// Its `runs.csv`.
    pub rows: Vec<RunRow>,
}

fn read(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))
}

/// Reads `dir/sweep.json` and `dir/runs.csv`.
pub fn read_part(dir: &Path) -> Result<Part, String> {
    let manifest_path = dir.join("sweep.json");
    let runs_path = dir.join("runs.csv");
    let manifest = Manifest::parse(&read(&manifest_path)?, &manifest_path.display().to_string())?;
    let rows = parse_csv(&read(&runs_path)?, &runs_path.display().to_string())?;
    Ok(Part {
        dir: dir.to_path_buf(),
        manifest,
        rows,
    })
}

type Key = (String, SelectorKind, u32);

fn owned(job: JobKey<'_>) -> Key {
    (job.problem.to_string(), job.selector, job.run)
}

/// What an input says about one run.
#[derive(Debug, Clone, PartialEq)]
enum RunOutcome {
    Finished(RunRow),
    Failed(RunFailure),
}

/// One run as found, with the input it came from.
struct Found<'a> {
    outcome: RunOutcome,
    dir: &'a Path,
}

fn describe(key: &Key) -> String {
    format!(
        "{} / {} / run {} (seed {})",
        key.0,
        key.1,
        key.2,
        seed_of(key.2)
    )
}

/// Checks that a run belongs to the sweep and to its input's shard; returns its work-list index.
fn place(key: &Key, seed: u64, index: &HashMap<Key, usize>, part: &Part) -> Result<usize, String> {
    let dir = part.dir.display();
    let k = *index
        .get(key)
        .ok_or_else(|| format!("{dir}: run {} is not part of the sweep", describe(key)))?;
    if seed != seed_of(key.2) {
        return Err(format!(
            "{dir}: run {} has seed {seed}, not {}",
            describe(key),
            seed_of(key.2)
        ));
    }
    if let Some(shard) = part.manifest.shard.filter(|s| !s.owns(k)) {
        return Err(format!(
            "{dir}: run {} does not belong to shard {shard}",
            describe(key)
        ));
    }
    Ok(k)
}

/// Records one run, rejecting a second copy of it.
fn insert<'a>(
    found: &mut HashMap<usize, Found<'a>>,
    k: usize,
    key: &Key,
    outcome: RunOutcome,
    dir: &'a Path,
) -> Result<(), String> {
    if let Some(earlier) = found.get(&k) {
        let what = if earlier.outcome == outcome {
            "duplicate"
        } else {
            "conflicting results for"
        };
        return Err(format!(
            "{what} run {} in {} and {}",
            describe(key),
            earlier.dir.display(),
            dir.display()
        ));
    }
    found.insert(k, Found { outcome, dir });
    Ok(())
}

fn check_settings(parts: &[Part]) -> Result<&Settings, String> {
    let first = parts.first().ok_or("no shard outputs given")?;
    let settings = &first.manifest.settings;
    for part in &parts[1..] {
        if let Some(difference) = settings.difference(&part.manifest.settings) {
            return Err(format!(
                "{} and {} are not shards of one sweep: {difference}",
                first.dir.display(),
                part.dir.display()
            ));
        }
    }
    Ok(settings)
}

/// Every run of `parts`, checked, by work-list index.
fn collect<'a>(
    parts: &'a [Part],
    index: &HashMap<Key, usize>,
) -> Result<HashMap<usize, Found<'a>>, String> {
    let mut found = HashMap::new();
    for part in parts {
        for row in &part.rows {
            let key = owned(row.job());
            let k = place(&key, row.seed, index, part)?;
            insert(
                &mut found,
                k,
                &key,
                RunOutcome::Finished(row.clone()),
                &part.dir,
            )?;
        }
        for failure in &part.manifest.failures {
            let key = owned(failure.job());
            let k = place(&key, failure.seed, index, part)?;
            insert(
                &mut found,
                k,
                &key,
                RunOutcome::Failed(failure.clone()),
                &part.dir,
            )?;
        }
    }
    Ok(found)
}

/// The merged manifest and rows (in work-list order), or what is wrong with the inputs.
pub fn combine(parts: &[Part]) -> Result<(Manifest, Vec<RunRow>), String> {
    let settings = check_settings(parts)?;
    let keys: Vec<Key> = settings.with_work_list(|jobs| {
        jobs.iter()
            .map(|j| (j.problem.to_string(), j.selector, j.run))
            .collect()
    });
    let index: HashMap<Key, usize> = keys.iter().cloned().zip(0..).collect();
    let mut found = collect(parts, &index)?;
    let missing: Vec<&Key> = (0..keys.len())
        .filter(|k| !found.contains_key(k))
        .map(|k| &keys[k])
        .collect();
    if let Some(first) = missing.first() {
        return Err(format!(
            "{} of {} runs are missing, the first {}: is a shard missing or unfinished?",
            missing.len(),
            keys.len(),
            describe(first)
        ));
    }
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    for k in 0..keys.len() {
        match found.remove(&k).map(|f| f.outcome) {
            Some(RunOutcome::Finished(row)) => rows.push(row),
            Some(RunOutcome::Failed(failure)) => failures.push(failure),
            None => {}
        }
    }
    let manifest = Manifest {
        format: FORMAT,
        settings: settings.clone(),
        shard: None,
        failures,
    };
    Ok((manifest, rows))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::manifest::tests::settings;
    use crate::sweep::rows::tests::row;
    use crate::sweep::shard::{Shard, share};
    use SelectorKind::{Dijkstra, Mdp};

    /// Fake outputs of shard `index`/`count` of a 2 problem × 2 selector × 3 run sweep.
    fn part(index: u32, count: u32) -> Part {
        let settings = settings(&["p", "q"], &[Dijkstra, Mdp], 3);
        let shard = Shard { index, count };
        let rows = settings.with_work_list(|jobs| {
            share(jobs, Some(shard))
                .iter()
                .map(|j| row(j.problem, j.selector, j.run, Some((0.5, 1.0))))
                .collect()
        });
        Part {
            dir: PathBuf::from(format!("shards/{index}")),
            manifest: Manifest {
                format: FORMAT,
                settings,
                shard: Some(shard),
                failures: Vec::new(),
            },
            rows,
        }
    }

    #[test]
    fn shards_in_any_order_give_every_run_in_order() {
        let (manifest, rows) = combine(&[part(3, 3), part(1, 3), part(2, 3)]).unwrap();
        assert_eq!(manifest.shard, None);
        assert_eq!(rows.len(), 12);
        let job = |problem, selector, run| JobKey {
            problem,
            selector,
            run,
        };
        assert_eq!(rows[0].job(), job("p", Dijkstra, 0));
        assert_eq!(rows[11].job(), job("q", Mdp, 2));
    }

    #[test]
    fn a_failed_run_is_accounted_for() {
        let mut first = part(1, 2);
        let gone = first.rows.remove(0);
        first.manifest.failures.push(RunFailure {
            problem: gone.problem.clone(),
            selector: gone.selector,
            run: gone.run,
            seed: gone.seed,
            message: "boom".into(),
        });
        let (manifest, rows) = combine(&[first, part(2, 2)]).unwrap();
        assert_eq!(rows.len(), 11);
        assert_eq!(manifest.failures.len(), 1);
    }

    #[test]
    fn bad_combinations_are_rejected_with_reasons() {
        let mut changed = part(2, 2);
        changed.rows[0].prob = Some(0.75);
        let mut other_runs = part(2, 2);
        other_runs.manifest.settings.runs = 4;
        let mut stray = part(2, 2);
        stray.rows[0].run = 9;
        let mut reseeded = part(2, 2);
        reseeded.rows[0].seed = 77;
        let mut wrong_shard = part(2, 2);
        wrong_shard.rows.push(part(1, 2).rows[0].clone());
        let cases = [
            (
                vec![part(1, 2), part(1, 2), part(2, 2)],
                "duplicate run p / dijkstra / run 0 (seed 1) in shards/1 and shards/1",
            ),
            (
                vec![part(1, 2), changed, part(2, 2)],
                "conflicting results for run p / dijkstra / run 1 (seed 2)",
            ),
            (
                vec![part(1, 2)],
                "6 of 12 runs are missing, the first p / dijkstra / run 1 (seed 2)",
            ),
            (
                vec![part(1, 2), other_runs],
                "shards/1 and shards/2 are not shards of one sweep: runs: 3 vs 4",
            ),
            (
                vec![part(1, 2), stray],
                "shards/2: run p / dijkstra / run 9 (seed 10) is not part of the sweep",
            ),
            (vec![part(1, 2), reseeded], "has seed 77, not 2"),
            (
                vec![part(1, 2), wrong_shard],
                "shards/2: run p / dijkstra / run 0 (seed 1) does not belong to shard 2/2",
            ),
            (vec![], "no shard outputs given"),
        ];
        for (parts, expected) in cases {
            let err = combine(&parts).unwrap_err();
            assert!(err.contains(expected), "{err}\n  expected: {expected}");
        }
    }

    #[test]
    fn parts_are_read_back_from_disk() {
        let dir = tempfile::tempdir().unwrap();
        let written = part(1, 2);
        std::fs::write(
            dir.path().join("sweep.json"),
            written.manifest.to_json().unwrap(),
        )
        .unwrap();
        std::fs::write(
            dir.path().join("runs.csv"),
            crate::sweep::rows::to_csv(&written.rows),
        )
        .unwrap();
        let read = read_part(dir.path()).unwrap();
        assert_eq!((read.manifest, read.rows), (written.manifest, written.rows));
        let err = read_part(&dir.path().join("nowhere")).unwrap_err();
        assert!(err.contains("sweep.json: cannot read"), "{err}");
    }
}
