//! What the sphere-check test and the edge-plan bench share to make edge plans of the bundled
//! fixtures: loading a fixture, a valid state in a task region (and one per task vertex), a
//! region cut to some groups.

use motion::StateValidityChecker;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use stamp_core::Problem;
use stamp_core::planner::RobotValidity;
use stamp_core::region::TaskRegion;
use std::path::Path;

/// The bundled fixture `fixture` (a folder of `fixtures/`).
pub fn load(fixture: &str) -> Problem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(fixture)
        .join("problem.toml");
    Problem::load(&path).expect("bundled fixture loads")
}

/// A collision-free state in Q(v): the initial state with every constrained group sampled.
pub fn representative(problem: &Problem, region: &TaskRegion, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let all: Vec<usize> = (0..problem.layouts.len()).collect();
    let full = RobotValidity::new(problem.robot.clone(), problem.scene.clone(), None);
    (0..10_000)
        .find_map(|_| {
            let mut state = problem.initial_state.clone();
            let sampled = region.sample_into(&problem.layouts, &all, rng, &mut state);
            (sampled && full.is_valid(&state)).then_some(state)
        })
        .expect("a valid state in a fixture's task region")
}

/// Per task vertex, where its edges are planned from: the initial state at the root, a
/// [`representative`] state elsewhere, drawn in vertex order from one generator seeded `seed`.
pub fn vertex_starts(problem: &Problem, seed: u64) -> Vec<Vec<f64>> {
    let graph = &problem.task;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    graph
        .vertex_ids()
        .map(|v| match graph.payload(v) {
            Some(region) if v != graph.root() => representative(problem, region, &mut rng),
            _ => problem.initial_state.clone(),
        })
        .collect()
}

/// `region` restricted to `groups`.
pub fn only(region: &TaskRegion, groups: &[usize]) -> TaskRegion {
    let mut goal = TaskRegion::unconstrained(region.constraints.len());
    for &g in groups {
        goal.constraints[g] = region.constraints[g].clone();
    }
    goal
}
