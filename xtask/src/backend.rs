//! The production [`Backend`]: Algorithm 1 of stamp-core on the fixtures' problem files.
//!
//! These functions are the only place the harness touches the planner; everything else works on
//! [`RunReport`]s and [`Environment`]s.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use stamp_core::{Problem, RecordsMode, RunOverrides, RunReport, SelectorKind};

use crate::runner::{Backend, Env, Job};
use crate::variant::Variant;
use stamp_figures::Environment;

/// A problem file under a variant of the protocol (`None`: as written).
type ProblemKey = (PathBuf, Option<Variant>);

/// Runs stamp-core for every job; each problem file is loaded once (and each variant of it
/// made once) and shared by all runs.
#[derive(Debug, Default)]
pub struct StampCore {
    problems: Mutex<HashMap<ProblemKey, Arc<Problem>>>,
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

    fn problem(&self, env: &Env, variant: Option<Variant>) -> Result<Arc<Problem>, String> {
        let mut cache = self.problems.lock().unwrap_or_else(|e| e.into_inner());
        let key = (env.problem.clone(), variant);
        if let Some(problem) = cache.get(&key) {
            return Ok(problem.clone());
        }
        let loaded = Problem::load(&env.problem).map_err(|e| e.to_string())?;
        let problem = Arc::new(match variant {
            Some(v) => v.apply(&loaded),
            None => loaded,
        });
        cache.insert(key, problem.clone());
        Ok(problem)
    }
}

impl Backend for StampCore {
    fn run(&self, job: &Job<'_>) -> Result<RunReport, String> {
        let problem = self.problem(job.env, job.variant)?;
        run_one(
            &problem,
            job.dt,
            job.selector,
            job.run,
            job.seed,
            (job.iterations, self.records, job.record_slices),
        )
    }

    fn environment(&self, env: &Env) -> Result<Environment, String> {
        Environment::from_problem(&*self.problem(env, None)?).map_err(|e| e.to_string())
    }

    fn time_limit(&self, env: &Env) -> Result<f64, String> {
        Ok(self.problem(env, None)?.parameters.max_time)
    }

    fn run_report(&self, env: &Env, report: &RunReport) -> Result<String, String> {
        stamp_figures::run_report(&*self.problem(env, None)?, report).map_err(|e| e.to_string())
    }
}

/// One run of Algorithm 1 on `problem` with slice length `dt` (seconds), `selector`, `seed`, and
/// `iterations` planner iterations per slice when given (deterministic budget), otherwise
/// wall-clock slices, and `records` when given, keeping its run log when `record_slices`.
/// `run` is the run's number within its group,
/// for messages. Every run measures `pct_value_iteration` (the MDP selectors' MDPs also built
/// afresh and solved by value iteration at every call, timed apart; `None` for Dijkstra).
pub fn run_one(
    problem: &Problem,
    dt: f64,
    selector: SelectorKind,
    run: u32,
    seed: u64,
    (iterations, records, record_slices): (Option<u64>, Option<RecordsMode>, bool),
) -> Result<RunReport, String> {
    let overrides = RunOverrides {
        selector: Some(selector),
        dt: Some(dt),
        max_time: None,
        seed: Some(seed),
        iterations,
        records,
        value_iteration_pct: true,
        record_slices,
    };
    stamp_core::solve(problem, &overrides)
        .map_err(|e| format!("{} (run {run}, seed {seed}): {e}", problem.path.display()))
}
