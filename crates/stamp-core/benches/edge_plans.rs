//! Base-only and single-arm motion plans in the office fixtures, with the PR2 checker that
//! Algorithm 1 uses (forward kinematics, the fixture's walls, self-collision; only what the moving
//! joints affect) and the fixture's own planner settings (range, resolution).
//!
//! For every task edge u → v of a fixture: a **base** plan from a valid state in Q(u) into v's
//! base region with both arms held, and an **arm** plan for each arm whose target v changes, from
//! the same state with the base and the other arm held. Each case is planned from 15 seeds, to a
//! path or a cap of 200 000 iterations. A summary table (median, 90th percentile, validity checks
//! per second) is printed first; criterion then times one plan per iteration, cycling through the
//! cases and seeds.

use criterion::{Criterion, criterion_group, criterion_main};
use motion::space::{CompoundSpace, StateSpace};
use motion::{Budget, RrtConnect, RrtConnectSettings, StateValidityChecker, Subspace};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use stamp_core::Problem;
use stamp_core::planner::{EdgeGoal, RobotValidity, option_subspace};
use stamp_core::region::{GroupLayout, TaskRegion};
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tmm_graph::TaskEdge;

const SEEDS: u64 = 15;
const ITERATION_CAP: u64 = 200_000;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Base,
    Arm,
}

struct Case {
    label: String,
    kind: Kind,
    subspace: Subspace<CompoundSpace>,
    moving_groups: Vec<usize>,
    start: Vec<f64>,
    goal: TaskRegion,
    layouts: Arc<Vec<GroupLayout>>,
}

struct Plan {
    time: Duration,
    checks: u64,
    solved: bool,
}

fn load(fixture: &str) -> Problem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(fixture)
        .join("problem.toml");
    Problem::load(&path).expect("bundled fixture loads")
}

/// A collision-free state in Q(v): the initial state with every constrained group sampled.
fn representative(problem: &Problem, region: &TaskRegion, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let all: Vec<usize> = (0..problem.layouts.len()).collect();
    let full = RobotValidity::new(problem.robot.clone(), problem.scene.clone(), None);
    for _ in 0..10_000 {
        let mut state = problem.initial_state.clone();
        if region.sample_into(&problem.layouts, &all, rng, &mut state) && full.is_valid(&state) {
            return state;
        }
    }
    panic!("no valid state found in a fixture's task region");
}

fn only(region: &TaskRegion, group: usize) -> TaskRegion {
    let mut goal = TaskRegion::unconstrained(region.constraints.len());
    goal.constraints[group] = region.constraints[group].clone();
    goal
}

fn cases(fixture: &str, problem: &Problem) -> Vec<Case> {
    let graph = &problem.task;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let starts: Vec<Vec<f64>> = graph
        .vertex_ids()
        .map(|v| {
            if v == graph.root() {
                problem.initial_state.clone()
            } else {
                let region = graph.payload(v).expect("vertex of the graph");
                representative(problem, region, &mut rng)
            }
        })
        .collect();
    let dimension = problem.initial_state.len();
    // Shared by every planner, as in a run.
    let layouts = Arc::new(problem.layouts.clone());
    let mut out = Vec::new();
    for &TaskEdge { from, to } in graph.edges() {
        let target = graph.payload(to).expect("vertex of the graph");
        let start = &starts[from.index()];
        for (g, layout) in problem.layouts.iter().enumerate() {
            let goal = only(target, g);
            let kind = if layout.is_base {
                Kind::Base
            } else {
                Kind::Arm
            };
            // An arm plan only where the target changes the arm.
            if goal.constraints[g].is_none()
                || (kind == Kind::Arm && goal.contains(&problem.layouts, start))
            {
                continue;
            }
            let (subspace, _) = option_subspace(&problem.layouts, &[g], dimension);
            out.push(Case {
                label: format!(
                    "{fixture} {} → {} ({})",
                    graph.name(from).unwrap_or_default(),
                    graph.name(to).unwrap_or_default(),
                    layout.name
                ),
                kind,
                subspace,
                moving_groups: vec![g],
                start: start.clone(),
                goal,
                layouts: layouts.clone(),
            });
        }
    }
    out
}

/// One plan, timed from setting the planner up (checker, goal, trees) to the path.
fn plan(problem: &Problem, case: &Case, seed: u64) -> Plan {
    let started = Instant::now();
    let checker = RobotValidity::new(
        problem.robot.clone(),
        problem.scene.clone(),
        Some(case.subspace.moving()),
    );
    let goal = EdgeGoal::new(
        case.goal.clone(),
        case.layouts.clone(),
        case.moving_groups.clone(),
    );
    let p = &problem.parameters;
    let settings = RrtConnectSettings {
        range: Some(p.range_fraction * case.subspace.space().maximum_extent()),
        resolution: p.resolution,
        seed,
        ..RrtConnectSettings::default()
    };
    let mut planner = RrtConnect::new(
        case.subspace.clone(),
        checker,
        goal,
        case.start.clone(),
        settings,
    )
    .expect("the case's start is valid");
    let mut solved = false;
    while planner.statistics().iterations < ITERATION_CAP {
        let outcome = planner
            .solve(Budget::Iterations(500))
            .expect("planning succeeds or runs out of budget");
        if outcome.path.is_some() {
            solved = true;
            break;
        }
    }
    Plan {
        time: started.elapsed(),
        checks: planner.statistics().validity_checks,
        solved,
    }
}

fn percentile(sorted: &[Duration], q: f64) -> Duration {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn summary(fixture: &str, kind: Kind, problem: &Problem, cases: &[&Case]) {
    let mut times = Vec::new();
    let (mut checks, mut total, mut failures) = (0u64, Duration::ZERO, 0usize);
    for case in cases {
        for seed in 0..SEEDS {
            let p = plan(problem, case, 1000 + seed);
            if !p.solved {
                failures += 1;
                eprintln!(
                    "  unsolved within the cap: {} seed {}",
                    case.label,
                    1000 + seed
                );
            }
            checks += p.checks;
            total += p.time;
            times.push(p.time);
        }
    }
    times.sort();
    println!(
        "{fixture:<13} {:<5} {:>3} cases × {SEEDS} seeds: median {:>8.3} ms, p90 {:>8.3} ms, \
         {:>5.2} M checks/s, {failures} unsolved",
        format!("{kind:?}").to_lowercase(),
        cases.len(),
        percentile(&times, 0.5).as_secs_f64() * 1e3,
        percentile(&times, 0.9).as_secs_f64() * 1e3,
        checks as f64 / total.as_secs_f64() / 1e6,
    );
}

fn bench(c: &mut Criterion) {
    for fixture in ["office1", "office2"] {
        let problem = load(fixture);
        let all = cases(fixture, &problem);
        for kind in [Kind::Base, Kind::Arm] {
            let of_kind: Vec<&Case> = all.iter().filter(|c| c.kind == kind).collect();
            if of_kind.is_empty() {
                continue;
            }
            summary(fixture, kind, &problem, &of_kind);
            let mut next = 0u64;
            let name = format!("edge_plan/{fixture}/{}", format!("{kind:?}").to_lowercase());
            c.bench_function(&name, |b| {
                b.iter(|| {
                    let case = of_kind[next as usize % of_kind.len()];
                    next += 1;
                    plan(&problem, case, next)
                })
            });
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
