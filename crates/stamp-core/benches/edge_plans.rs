//! Base-only, single-arm and base-and-arm motion plans in the office fixtures and the shelf,
//! with the PR2 checker that Algorithm 1 uses (forward kinematics, the fixture's walls,
//! self-collision; only what the moving joints affect) and the fixture's own planner settings
//! (range, resolution, segment counting), once with the exact checker alone and once with the
//! sphere fast path (`collision_checker = "spheres"`, [`SphereMotionCheck`]), which finds the
//! same paths.
//!
//! For every task edge u → v of a fixture: a **base** plan from a valid state in Q(u) into v's
//! base region with both arms held, an **arm** plan for each arm whose target v changes, from
//! the same state with the base and the other arm held, and a **base+arm** plan into v's base
//! region and that arm's target together (SE(2) and 7 joints). Each case is planned from 15
//! seeds, to a path or a cap of 200 000 iterations. A summary (median, 90th percentile, exact
//! validity checks per second, per checker) is printed first; criterion then times one plan per
//! iteration, cycling through the cases and seeds (`-- nomatch` prints the summary only;
//! `EDGE_PLANS_ONLY=office2` or `="office1 base"` keeps the fixtures and kinds whose
//! "fixture kind" contains it).

use criterion::{Criterion, criterion_group, criterion_main};
use motion::space::CompoundSpace;
use motion::{Budget, Resolution, Subspace};
use stamp_core::Problem;
use stamp_core::planner::{
    EdgeGoal, RobotValidity, SphereGeometry, SphereMotionCheck, option_subspace,
};
use stamp_core::region::{GroupLayout, TaskRegion};
use std::sync::Arc;
use std::time::{Duration, Instant};
use tmm_graph::TaskEdge;

#[path = "../tests/support/fixture_edges.rs"]
mod fixture_edges;
use fixture_edges::{load, only, vertex_starts};

#[path = "../tests/support/edge_cases.rs"]
mod edge_cases;
use edge_cases::{Kind, fixture_planner, group_sets};

const SEEDS: u64 = 15;
const ITERATION_CAP: u64 = 200_000;

struct Case {
    label: String,
    kind: Kind,
    subspace: Subspace<CompoundSpace>,
    moving_groups: Vec<usize>,
    start: Vec<f64>,
    goal: TaskRegion,
    layouts: Arc<Vec<GroupLayout>>,
    /// The case's sphere check, built once as a run builds one per planning option.
    spheres: SphereMotionCheck,
}

struct Plan {
    time: Duration,
    checks: u64,
    solved: bool,
}

fn cases(fixture: &str, problem: &Problem) -> Vec<Case> {
    let graph = &problem.task;
    let starts = vertex_starts(problem, 7);
    let dimension = problem.initial_state.len();
    // Shared by every planner, as in a run.
    let layouts = Arc::new(problem.layouts.clone());
    let geometry = Arc::new(SphereGeometry::new(problem.robot.clone(), &problem.scene));
    let p = &problem.parameters;
    let resolution = Resolution {
        fraction: p.resolution,
        counting: p.segment_counting,
    };
    let mut out = Vec::new();
    for &TaskEdge { from, to } in graph.edges() {
        let target = graph.payload(to).expect("vertex of the graph");
        let start = &starts[from.index()];
        for (kind, groups) in group_sets(&problem.layouts, target, start) {
            let (subspace, _) = option_subspace(&problem.layouts, &groups, dimension);
            let names: Vec<&str> = groups
                .iter()
                .map(|&g| problem.layouts[g].name.as_str())
                .collect();
            let spheres = SphereMotionCheck::new(
                geometry.clone(),
                subspace.space(),
                subspace.moving(),
                resolution,
            );
            out.push(Case {
                label: format!(
                    "{fixture} {} → {} ({})",
                    graph.name(from).unwrap_or_default(),
                    graph.name(to).unwrap_or_default(),
                    names.join("+")
                ),
                kind,
                subspace,
                goal: only(target, &groups),
                moving_groups: groups,
                start: start.clone(),
                layouts: layouts.clone(),
                spheres,
            });
        }
    }
    out
}

/// One plan, timed from setting the planner up (checker, goal, trees) to the path, with the
/// sphere fast path when `spheres`.
fn plan(problem: &Problem, case: &Case, seed: u64, spheres: bool) -> Plan {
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
    let mut planner = fixture_planner(
        problem,
        &case.subspace,
        (checker, goal),
        &case.start,
        seed,
        spheres.then_some(&case.spheres),
    );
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

/// Median, p90, exact checks per second and unsolved plans of every case and seed.
fn measure(problem: &Problem, cases: &[&Case], spheres: bool) -> (Duration, Duration, f64, usize) {
    let mut times = Vec::new();
    let (mut checks, mut total, mut failures) = (0u64, Duration::ZERO, 0usize);
    for case in cases {
        for seed in 0..SEEDS {
            let p = plan(problem, case, 1000 + seed, spheres);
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
    let rate = checks as f64 / total.as_secs_f64() / 1e6;
    (
        percentile(&times, 0.5),
        percentile(&times, 0.9),
        rate,
        failures,
    )
}

fn summary(fixture: &str, kind: Kind, problem: &Problem, cases: &[&Case]) {
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    for (checker, spheres) in [("exact", false), ("spheres", true)] {
        let (median, p90, rate, failures) = measure(problem, cases, spheres);
        println!(
            "{fixture:<13} {:<8} {:>3} cases × {SEEDS} seeds, {checker:<7}: median {:>8.3} ms, \
             p90 {:>8.3} ms, {rate:>5.2} M exact checks/s, {failures} unsolved",
            kind.name(),
            cases.len(),
            ms(median),
            ms(p90),
        );
    }
    let counts = cases.iter().map(|c| c.spheres.counts());
    let [states, rejected, overruled] = counts.fold([0; 3], |[s, r, o], c| {
        [s + c.states(), r + c.rejected(), o + c.overruled()]
    });
    let pct = |n: u64| 100.0 * n as f64 / states.max(1) as f64;
    println!(
        "{:<22} spheres checked {:.2} M motion states: rejected {:.1} %, of which the exact \
         checker accepted {:.1} points",
        "",
        states as f64 / 1e6,
        pct(rejected),
        pct(overruled),
    );
}

fn bench(c: &mut Criterion) {
    for fixture in ["office1", "office2", "shelf"] {
        let problem = load(fixture);
        let all = cases(fixture, &problem);
        for kind in Kind::ALL {
            let of_kind: Vec<&Case> = all.iter().filter(|c| c.kind == kind).collect();
            let wanted = std::env::var("EDGE_PLANS_ONLY")
                .map_or(true, |w| format!("{fixture} {}", kind.name()).contains(&w));
            if of_kind.is_empty() || !wanted {
                continue;
            }
            summary(fixture, kind, &problem, &of_kind);
            for (checker, spheres) in [("exact", false), ("spheres", true)] {
                let mut next = 0u64;
                let name = format!("edge_plan/{fixture}/{}/{checker}", kind.name());
                c.bench_function(&name, |b| {
                    b.iter(|| {
                        let case = of_kind[next as usize % of_kind.len()];
                        next += 1;
                        plan(&problem, case, next, spheres)
                    })
                });
            }
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
