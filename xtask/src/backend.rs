//! The production [`Backend`]: Algorithm 1 of stamp-core on the fixtures' problem files.
//!
//! These functions are the only place the harness touches the planner; everything else works on
//! [`RunReport`]s and [`Environment`]s.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use stamp_core::{Problem, RecordsMode, RunOverrides, RunReport, SelectorKind};

use crate::runner::{Backend, Env, Job};
use stamp_figures::Environment;

/// Runs stamp-core for every job; each problem file is loaded once and shared by all runs.
#[derive(Debug, Default)]
pub struct StampCore {
    problems: Mutex<HashMap<PathBuf, Arc<Problem>>>,
    records: Option<RecordsMode>,
}

impl StampCore {
    /// A backend whose runs read `records` (`None`: each problem's own).
    pub fn new(records: Option<RecordsMode>) -> Self {
        Self {
            records,
            ..Self::default()
        }
    }

    fn problem(&self, env: &Env) -> Result<Arc<Problem>, String> {
        let mut cache = self.problems.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(problem) = cache.get(&env.problem) {
            return Ok(problem.clone());
        }
        let problem = Arc::new(Problem::load(&env.problem).map_err(|e| e.to_string())?);
        cache.insert(env.problem.clone(), problem.clone());
        Ok(problem)
    }
}

impl Backend for StampCore {
    fn run(&self, job: &Job<'_>) -> Result<RunReport, String> {
        let problem = self.problem(job.env)?;
        run_one(
            &problem,
            job.dt,
            job.selector,
            job.run,
            job.seed,
            (job.iterations, self.records),
        )
    }

    fn environment(&self, env: &Env) -> Result<Environment, String> {
        Environment::from_problem(&*self.problem(env)?).map_err(|e| e.to_string())
    }
}

/// One run of Algorithm 1 on `problem` with slice length `dt` (seconds), `selector`, `seed`, and
/// `iterations` planner iterations per slice when given (deterministic budget), otherwise
/// wall-clock slices, and `records` when given. `run` is the run's number within its group,
/// for messages.
pub fn run_one(
    problem: &Problem,
    dt: f64,
    selector: SelectorKind,
    run: u32,
    seed: u64,
    (iterations, records): (Option<u64>, Option<RecordsMode>),
) -> Result<RunReport, String> {
    let overrides = RunOverrides {
        selector: Some(selector),
        dt: Some(dt),
        max_time: None,
        seed: Some(seed),
        iterations,
        records,
        ..RunOverrides::default()
    };
    stamp_core::solve(problem, &overrides)
        .map_err(|e| format!("{} (run {run}, seed {seed}): {e}", problem.path.display()))
}
