//! The experiment's jobs (environment × Δt × selector × run), run in parallel with rayon and
//! an indicatif progress bar, against a [`Backend`] that turns one job into a [`RunReport`].

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use stamp_core::{RunReport, SelectorKind};

use crate::seed::derive_seed;
use crate::variant::Variant;
use stamp_figures::Environment;

/// One environment of the experiment: a directory of the fixtures with a `problem.toml`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Env {
    /// The environment's name, e.g. `office1`.
    pub name: String,
    /// Its problem file, `<fixtures>/<name>/problem.toml`.
    pub problem: PathBuf,
}

/// One run to do.
#[derive(Debug, Clone, PartialEq)]
pub struct Job<'a> {
    /// The environment.
    pub env: &'a Env,
    /// Slice length Δt in seconds.
    pub dt: f64,
    /// Task-path selector.
    pub selector: SelectorKind,
    /// Run number within its group, from 0.
    pub run: u32,
    /// The run's seed, from [`derive_seed`].
    pub seed: u64,
    /// Planner iterations per slice (deterministic budget); `None` for wall-clock slices.
    pub iterations: Option<u64>,
    /// The change to the paper's protocol the run is made with, if any.
    pub variant: Option<Variant>,
    /// Whether the run keeps its run log (for its HTML report; it changes nothing of the run).
    pub record_slices: bool,
}

/// What executes runs and describes environments for the figures.
pub trait Backend: Sync {
    /// Runs Algorithm 1 once; an `Err` is a failure of the run itself (bad problem, bug), not
    /// "no solution", which is a report without a solution.
    fn run(&self, job: &Job<'_>) -> Result<RunReport, String>;

    /// What the figures of `env` show.
    fn environment(&self, env: &Env) -> Result<Environment, String>;

    /// MaxT of `env`'s runs, seconds (for OMPL's logs).
    fn time_limit(&self, env: &Env) -> Result<f64, String>;

    /// The HTML run report of `report`, a run in `env` (for `--reports`).
    fn run_report(&self, env: &Env, report: &RunReport) -> Result<String, String> {
        let _ = report;
        Err(format!("{}: this backend writes no run reports", env.name))
    }
}

/// A finished run with the coordinates that identify it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord {
    /// Environment name.
    pub env: String,
    /// Slice length Δt in seconds.
    pub dt: f64,
    /// Task-path selector.
    pub selector: SelectorKind,
    /// Run number within its group.
    pub run: u32,
    /// The seed used.
    pub seed: u64,
    /// What the run reported.
    pub report: RunReport,
}

impl RunRecord {
    /// `value` if the run found a solution, `None` otherwise.
    pub fn solved_metric(&self, value: Option<f64>) -> Option<f64> {
        self.report.solution.as_ref().and(value)
    }
}

/// A run that failed, with where it happened.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JobFailure {
    /// Environment name.
    pub env: String,
    /// Δt as given.
    pub dt: String,
    /// Selector.
    pub selector: SelectorKind,
    /// Run number.
    pub run: u32,
    /// The backend's message.
    pub message: String,
}

/// Every job of the experiment, in table order: environment, then Δt, then selector, then run.
pub fn plan_jobs<'a>(
    envs: &'a [Env],
    dts: &[f64],
    selectors: &[SelectorKind],
    runs: u32,
    iterations: Option<u64>,
) -> Vec<Job<'a>> {
    let mut jobs = Vec::new();
    for env in envs {
        for &dt in dts {
            for &selector in selectors {
                for run in 0..runs {
                    let seed = derive_seed(&env.name, dt, selector, run);
                    jobs.push(Job {
                        env,
                        dt,
                        selector,
                        run,
                        seed,
                        iterations,
                        variant: None,
                        record_slices: false,
                    });
                }
            }
        }
    }
    jobs
}

/// Runs `jobs` on `threads` threads. Results keep the jobs' order whatever the scheduling; the
/// first failure stops the jobs not yet started and is returned.
#[cfg(test)]
pub fn run_all(
    backend: &dyn Backend,
    jobs: &[Job<'_>],
    threads: usize,
) -> Result<Vec<RunRecord>, JobFailure> {
    run_all_noting(backend, jobs, threads, &|_| Ok(()))
}

/// Runs `jobs` on `threads` threads as `run_all` does (results in the jobs' order, the first
/// failure stops the rest), calling `finished` with each run as soon as it ends (to journal it); an error
/// of `finished` fails the run.
pub fn run_all_noting(
    backend: &dyn Backend,
    jobs: &[Job<'_>],
    threads: usize,
    finished: &(dyn Fn(&RunRecord) -> Result<(), String> + Sync),
) -> Result<Vec<RunRecord>, JobFailure> {
    let progress = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::new(jobs.len() as u64);
        if let Ok(style) = ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} runs, ETA {eta} {msg}",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar
    } else {
        ProgressBar::hidden()
    };
    let failed = AtomicBool::new(false);
    let work = || {
        jobs.par_iter()
            .map(|job| {
                if failed.load(Ordering::Relaxed) {
                    return None;
                }
                let outcome = backend
                    .run(job)
                    .map(|report| RunRecord {
                        env: job.env.name.clone(),
                        dt: job.dt,
                        selector: job.selector,
                        run: job.run,
                        seed: job.seed,
                        report,
                    })
                    .and_then(|record| finished(&record).map(|()| record))
                    .map_err(|message| JobFailure {
                        env: job.env.name.clone(),
                        dt: job.dt.to_string(),
                        selector: job.selector,
                        run: job.run,
                        message,
                    });
                if outcome.is_err() {
                    failed.store(true, Ordering::Relaxed);
                }
                progress.inc(1);
                Some(outcome)
            })
            .collect::<Vec<_>>()
    };
    let outcomes = match rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
    {
        Ok(pool) => pool.install(work),
        Err(_) => work(),
    };
    progress.finish_and_clear();
    let mut records = Vec::with_capacity(jobs.len());
    for outcome in outcomes.into_iter().flatten() {
        records.push(outcome?);
    }
    Ok(records)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use stamp_core::{Metrics, Solution, SolutionEdge};
    use std::sync::Mutex;

    /// A synthetic run: `solution` is (length, prob) or `None` for no solution.
    pub(crate) fn record(
        env: &str,
        dt: f64,
        selector: SelectorKind,
        run: u32,
        solution: Option<(f64, f64)>,
        time: f64,
    ) -> RunRecord {
        RunRecord {
            env: env.to_string(),
            dt,
            selector,
            run,
            seed: derive_seed(env, dt, selector, run),
            report: report(selector, solution, time, &["ROOT", "r2"]),
        }
    }

    /// A synthetic report whose solution visits `task_path`, one base step per edge.
    pub(crate) fn report(
        selector: SelectorKind,
        solution: Option<(f64, f64)>,
        time: f64,
        task_path: &[&str],
    ) -> RunReport {
        let solution_value = solution.map(|(length, prob)| Solution {
            joint_names: vec!["base_x".into(), "base_y".into(), "base_theta".into()],
            initial_state: vec![0.0, 0.0, 0.0],
            edges: task_path
                .windows(2)
                .enumerate()
                .map(|(i, pair)| SolutionEdge {
                    from: pair[0].to_string(),
                    to: pair[1].to_string(),
                    space: vec!["base".into()],
                    moved_joints: vec!["base_x".into(), "base_y".into(), "base_theta".into()],
                    states: vec![vec![i as f64, 0.0, 0.0], vec![i as f64 + 1.0, prob, 0.0]],
                    probability: prob,
                    length: length / (task_path.len() - 1) as f64,
                })
                .collect(),
        });
        RunReport {
            selector,
            seed: 0,
            metrics: Metrics {
                time,
                mem: 0.01,
                pct: 0.5,
                length: solution.map(|s| s.0),
                prob: solution.map(|s| s.1),
                success_probability: solution.map(|s| s.1),
                success_probability_with_priors: solution.map(|s| s.1),
                slices: 4,
                fallback: false,
                edges_tried: 3,
                plans_found: 2,
                selections: 2,
                prob_with_priors: solution.map(|s| s.1 * 0.9),
                reroutes: 1,
                pct_value_iteration: (selector != SelectorKind::Dijkstra).then_some(20.0),
            },
            solution: solution_value,
            slices: Vec::new(),
            activity: Default::default(),
        }
    }

    /// Solves every run with prob = 0.1 + run/100 and remembers which jobs it saw.
    struct Recording {
        seen: Mutex<Vec<(String, u32, u64)>>,
        fail_on_run: Option<u32>,
    }

    impl Backend for Recording {
        fn run(&self, job: &Job<'_>) -> Result<RunReport, String> {
            if Some(job.run) == self.fail_on_run {
                return Err(format!("run {} exploded", job.run));
            }
            self.seen
                .lock()
                .unwrap()
                .push((job.env.name.clone(), job.run, job.seed));
            Ok(report(
                job.selector,
                Some((10.0, 0.1 + f64::from(job.run) / 100.0)),
                1.0,
                &["ROOT", "r2"],
            ))
        }

        fn environment(&self, env: &Env) -> Result<Environment, String> {
            Err(format!("{}: no figure data in this test", env.name))
        }

        fn time_limit(&self, _env: &Env) -> Result<f64, String> {
            Ok(60.0)
        }
    }

    fn envs() -> Vec<Env> {
        ["motivating", "office1"]
            .map(|name| Env {
                name: name.into(),
                problem: PathBuf::from(name),
            })
            .to_vec()
    }

    #[test]
    fn jobs_cover_the_grid_in_table_order_with_derived_seeds() {
        let envs = envs();
        let jobs = plan_jobs(
            &envs,
            &[0.1, 0.5],
            &[SelectorKind::Dijkstra, SelectorKind::Mdp],
            3,
            Some(7),
        );
        assert_eq!(jobs.len(), 2 * 2 * 2 * 3);
        assert_eq!(
            (
                jobs[0].env.name.as_str(),
                jobs[0].dt,
                jobs[0].selector,
                jobs[0].run
            ),
            ("motivating", 0.1, SelectorKind::Dijkstra, 0)
        );
        let last = jobs.last().unwrap();
        assert_eq!(
            (last.env.name.as_str(), last.dt, last.selector, last.run),
            ("office1", 0.5, SelectorKind::Mdp, 2)
        );
        assert!(jobs.iter().all(|j| j.iterations == Some(7)
            && j.seed == derive_seed(&j.env.name, j.dt, j.selector, j.run)));
    }

    #[test]
    fn results_keep_job_order_for_any_thread_count() {
        let envs = envs();
        let jobs = plan_jobs(&envs, &[0.5], &[SelectorKind::Mdp], 8, None);
        let backend = Recording {
            seen: Mutex::new(Vec::new()),
            fail_on_run: None,
        };
        let one = run_all(&backend, &jobs, 1).unwrap();
        let two = run_all(&backend, &jobs, 2).unwrap();
        assert_eq!(one, two);
        let order: Vec<(String, u32)> = one.iter().map(|r| (r.env.clone(), r.run)).collect();
        let expected: Vec<(String, u32)> =
            jobs.iter().map(|j| (j.env.name.clone(), j.run)).collect();
        assert_eq!(order, expected);
        assert_eq!(backend.seen.lock().unwrap().len(), 32);
    }

    #[test]
    fn a_failing_run_is_reported_with_its_coordinates() {
        let envs = envs();
        let jobs = plan_jobs(&envs[..1], &[0.5], &[SelectorKind::Dijkstra], 4, None);
        let backend = Recording {
            seen: Mutex::new(Vec::new()),
            fail_on_run: Some(2),
        };
        let failure = run_all(&backend, &jobs, 1).unwrap_err();
        assert_eq!(
            (failure.env.as_str(), failure.run, failure.selector),
            ("motivating", 2, SelectorKind::Dijkstra)
        );
        assert_eq!(failure.message, "run 2 exploded");
        // With one thread, the run after the failure is never started.
        assert!(
            backend
                .seen
                .lock()
                .unwrap()
                .iter()
                .all(|(_, run, _)| *run < 2)
        );
    }
}
