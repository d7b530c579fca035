//! The production [`Backend`]: Algorithm 1 of stamp-core on the fixtures' problem files.
//!
//! These functions are the only place the harness touches the planner; everything else works on
//! [`RunReport`]s and [`EnvFigureData`].

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use stamp_core::{Problem, RecordsMode, RunOverrides, RunReport, SelectorKind};

use crate::figures::{EnvFigureData, MapRaster, RegionOutline};
use crate::runner::{Backend, Env, Job};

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

    fn figure_data(&self, env: &Env) -> Result<EnvFigureData, String> {
        Ok(env_figure_data(&*self.problem(env)?))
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
    };
    stamp_core::solve(problem, &overrides)
        .map_err(|e| format!("{} (run {run}, seed {seed}): {e}", problem.path.display()))
}

/// The map, obstacles, task regions and task graph of a problem, as plain data.
pub fn env_figure_data(problem: &Problem) -> EnvFigureData {
    let map = &problem.map;
    let graph = &problem.task;
    let regions = stamp_core::figures::region_outlines(problem)
        .into_iter()
        .map(|(name, polygon)| RegionOutline { name, polygon })
        .collect();
    EnvFigureData {
        bounds: [
            [problem.bounds[0][0], problem.bounds[1][0]],
            [problem.bounds[0][1], problem.bounds[1][1]],
        ],
        map: Some(MapRaster {
            width: map.width(),
            height: map.height(),
            origin: map.origin(),
            resolution: map.resolution(),
            values: map.values().to_vec(),
        }),
        obstacles: stamp_core::figures::obstacle_outlines(problem),
        regions,
        vertices: graph.vertex_names().to_vec(),
        edges: graph
            .edges()
            .iter()
            .map(|e| {
                (
                    graph.name(e.from).unwrap_or_default().to_string(),
                    graph.name(e.to).unwrap_or_default().to_string(),
                )
            })
            .collect(),
        root: graph.name(graph.root()).unwrap_or_default().to_string(),
        goals: graph
            .goals()
            .iter()
            .map(|&g| graph.name(g).unwrap_or_default().to_string())
            .collect(),
    }
}
