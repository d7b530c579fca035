//! Running the jobs of a sweep on a rayon pool with a progress bar.
//!
//! Unlike `cargo xtask repro`, a failed run does not stop the others: a long sweep should
//! finish what it can, and report every failure at the end.

use std::io::IsTerminal;
use std::panic::{AssertUnwindSafe, catch_unwind};

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use stamp_core::RunReport;

use super::manifest::RunFailure;
use super::rows::RunRow;
use super::shard::JobKey;

/// Runs `f` on a pool of `threads` threads (on the current one if no pool can be built).
pub fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    match rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
    {
        Ok(pool) => pool.install(f),
        Err(_) => f(),
    }
}

/// A progress bar with an ETA on a terminal, nothing otherwise (logs of batch jobs).
fn progress_bar(len: usize) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len as u64);
    if let Ok(style) =
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} runs, ETA {eta}")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

/// The text of a panic's payload.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// One job: `solve`'s report as a row, or its error (or panic, a bug that should not take the
/// rest of the sweep down with it) as a failure.
fn run_one(
    job: &JobKey<'_>,
    solve: &(dyn Fn(&JobKey<'_>) -> Result<RunReport, String> + Sync),
) -> Result<RunRow, RunFailure> {
    let outcome = catch_unwind(AssertUnwindSafe(|| solve(job)))
        .unwrap_or_else(|payload| Err(format!("panicked: {}", panic_message(&*payload))));
    outcome
        .map(|report| RunRow::from_report(job.problem, job.run, job.seed(), &report))
        .map_err(|message| RunFailure {
            problem: job.problem.to_string(),
            selector: job.selector,
            run: job.run,
            seed: job.seed(),
            message,
        })
}

/// Runs every job on the current pool; outcomes keep the jobs' order whatever the scheduling.
/// `finished` is called with each row as soon as its run ends (to journal it); its error fails
/// the run.
pub fn run_jobs(
    jobs: &[JobKey<'_>],
    solve: &(dyn Fn(&JobKey<'_>) -> Result<RunReport, String> + Sync),
    finished: &(dyn Fn(&RunRow) -> Result<(), String> + Sync),
) -> Vec<Result<RunRow, RunFailure>> {
    let progress = progress_bar(jobs.len());
    let outcomes = jobs
        .par_iter()
        .map(|job| {
            let outcome = run_one(job, solve).and_then(|row| match finished(&row) {
                Ok(()) => Ok(row),
                Err(message) => Err(RunFailure {
                    problem: job.problem.to_string(),
                    selector: job.selector,
                    run: job.run,
                    seed: job.seed(),
                    message,
                }),
            });
            progress.inc(1);
            outcome
        })
        .collect();
    progress.finish_and_clear();
    outcomes
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runner::tests::report;
    use crate::sweep::shard::work_list;
    use stamp_core::SelectorKind;

    fn fake(job: &JobKey<'_>) -> Result<RunReport, String> {
        match job.run {
            1 => Err("cannot plan".into()),
            2 => panic!("bug in run 2"),
            _ => Ok(report(
                job.selector,
                Some((10.0, 0.5)),
                0.25,
                &["ROOT", "r1"],
            )),
        }
    }

    #[test]
    fn failures_are_kept_with_their_coordinates_and_do_not_stop_the_rest() {
        let problems = vec!["p".to_string()];
        let jobs = work_list(&problems, &[SelectorKind::Mdp], 4);
        let outcomes = in_pool(2, || run_jobs(&jobs, &fake, &|_| Ok(())));
        assert_eq!(outcomes.len(), 4);
        let row = outcomes[0].as_ref().unwrap();
        assert_eq!(
            (row.run, row.seed, row.solved, row.prob),
            (0, 1, true, Some(0.5))
        );
        let failure = outcomes[1].as_ref().unwrap_err();
        assert_eq!(
            (failure.problem.as_str(), failure.selector, failure.seed),
            ("p", SelectorKind::Mdp, 2)
        );
        assert_eq!(failure.message, "cannot plan");
        assert_eq!(
            outcomes[2].as_ref().unwrap_err().message,
            "panicked: bug in run 2"
        );
        assert_eq!(outcomes[3].as_ref().unwrap().seed, 4);
    }
}
