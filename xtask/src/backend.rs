//! The production [`Backend`]: Algorithm 1 of stamp-core on the fixtures' problem files.
//!
//! These two functions are the only place the harness touches the planner; everything else
//! works on [`RunReport`]s and [`EnvFigureData`].

use stamp_core::{RunReport, SelectorKind};

use crate::figures::EnvFigureData;
use crate::runner::{Backend, Env, Job};

/// Runs stamp-core for every job.
#[derive(Debug, Clone, Copy, Default)]
pub struct StampCore;

impl Backend for StampCore {
    fn run(&self, job: &Job<'_>) -> Result<RunReport, String> {
        run_one(
            job.env,
            job.dt,
            job.selector,
            job.run,
            job.seed,
            job.iterations,
        )
    }

    fn figure_data(&self, env: &Env) -> Result<EnvFigureData, String> {
        env_figure_data(env)
    }
}

/// One run of Algorithm 1 on `env` with slice length `dt` (seconds), `selector`, `seed`, and
/// `iterations` planner iterations per slice when given (deterministic budget), otherwise
/// wall-clock slices. `run` is the run's number within its group, for messages.
pub fn run_one(
    env: &Env,
    dt: f64,
    selector: SelectorKind,
    run: u32,
    seed: u64,
    iterations: Option<u64>,
) -> Result<RunReport, String> {
    let _ = (dt, selector, seed, iterations);
    Err(format!(
        "{} (run {run}): the reproduction is not yet connected to stamp-core's solver",
        env.problem.display()
    ))
}

/// The map, obstacles, task regions and task graph of `env`, from its problem file.
pub fn env_figure_data(env: &Env) -> Result<EnvFigureData, String> {
    Err(format!(
        "{}: the reproduction is not yet connected to stamp-core's problem loader",
        env.problem.display()
    ))
}
