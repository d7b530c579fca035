//! The sphere fast path of motion checks changes no plan: RRT-Connect with
//! [`SphereMotionCheck`] finds the same paths, bit for bit, as with the exact checker alone, for
//! the same seeds and iteration budgets (base, one-arm and base-and-arm edges of the office
//! fixtures and the shelf), and whole runs with `collision_checker = "spheres"` report the same
//! solutions.

use motion::space::{CompoundSpace, StateSpace};
use motion::{Budget, Resolution, RrtConnect, RrtConnectSettings, Subspace};
use stamp_core::planner::{
    EdgeGoal, RobotValidity, SphereGeometry, SphereMotionCheck, option_subspace,
};
use stamp_core::region::{GroupLayout, TaskRegion};
use stamp_core::{CollisionChecker, Problem, RunOverrides, solve};
use std::sync::Arc;
use tmm_graph::TaskEdge;

mod support;
use support::fixture_edges::{load, only, vertex_starts};

const SEEDS: [u64; 3] = [11, 12, 13];
/// Iterations per `solve` call, and the most a plan gets: deterministic budgets.
const STEP: u64 = 200;
const CAP: u64 = 2_000;

/// One edge plan: the groups it moves, from where, to which goal.
struct Case {
    label: String,
    groups: Vec<usize>,
    subspace: Subspace<CompoundSpace>,
    start: Vec<f64>,
    goal: TaskRegion,
}

/// Per task edge: the base alone, each arm the target changes alone, and the base with it.
fn group_sets(layouts: &[GroupLayout], target: &TaskRegion, start: &[f64]) -> Vec<Vec<usize>> {
    let base = layouts.iter().position(|l| l.is_base);
    let mut sets: Vec<Vec<usize>> = base.into_iter().map(|b| vec![b]).collect();
    for (g, layout) in layouts.iter().enumerate() {
        let goal = only(target, &[g]);
        if layout.is_base || goal.constraints[g].is_none() || goal.contains(layouts, start) {
            continue;
        }
        sets.push(vec![g]);
        sets.extend(base.map(|b| vec![b, g]));
    }
    sets
}

fn cases(fixture: &str, problem: &Problem) -> Vec<Case> {
    let graph = &problem.task;
    let starts = vertex_starts(problem, 7);
    let mut out = Vec::new();
    for &TaskEdge { from, to } in graph.edges() {
        let target = graph.payload(to).expect("vertex of the graph");
        let start = &starts[from.index()];
        for groups in group_sets(&problem.layouts, target, start) {
            let dimension = problem.initial_state.len();
            let (subspace, _) = option_subspace(&problem.layouts, &groups, dimension);
            let names: Vec<&str> = groups
                .iter()
                .map(|&g| problem.layouts[g].name.as_str())
                .collect();
            out.push(Case {
                label: format!(
                    "{fixture} {} → {} ({})",
                    graph.name(from).unwrap_or_default(),
                    graph.name(to).unwrap_or_default(),
                    names.join("+")
                ),
                goal: only(target, &groups),
                groups,
                subspace,
                start: start.clone(),
            });
        }
    }
    out
}

/// What a plan came to: its path (bit patterns), the iterations it took, exact checks made.
#[derive(Debug, PartialEq)]
struct Outcome {
    path: Option<Vec<Vec<u64>>>,
    iterations: u64,
    exact_checks: u64,
}

fn plan(problem: &Problem, case: &Case, seed: u64, spheres: Option<&SphereMotionCheck>) -> Outcome {
    let checker = RobotValidity::new(
        problem.robot.clone(),
        problem.scene.clone(),
        Some(case.subspace.moving()),
    );
    let layouts = Arc::new(problem.layouts.clone());
    let goal = EdgeGoal::new(case.goal.clone(), layouts, case.groups.clone());
    let p = &problem.parameters;
    let settings = RrtConnectSettings {
        range: Some(p.range_fraction * case.subspace.space().maximum_extent()),
        resolution: p.resolution,
        seed,
        ..RrtConnectSettings::default()
    };
    let (subspace, start) = (case.subspace.clone(), case.start.clone());
    let mut planner = RrtConnect::new(subspace, checker, goal, start, settings)
        .unwrap_or_else(|e| panic!("{}: {e}", case.label));
    let si = planner.space_information_mut();
    si.set_counting(p.segment_counting);
    if let Some(check) = spheres {
        si.set_motion_validator(Box::new(check.clone()));
    }
    let mut path = None;
    while path.is_none() && planner.statistics().iterations < CAP {
        let outcome = planner.solve(Budget::Iterations(STEP));
        path = outcome.expect("planning runs").path;
    }
    let bits = |s: &Vec<f64>| s.iter().map(|v| v.to_bits()).collect();
    Outcome {
        path: path.map(|p| p.iter().map(bits).collect()),
        iterations: planner.statistics().iterations,
        exact_checks: planner.statistics().validity_checks,
    }
}

/// 0 for the base alone, 1 for an arm alone, 2 for the base with an arm.
fn kind(problem: &Problem, groups: &[usize]) -> usize {
    match groups {
        [g] if problem.layouts[*g].is_base => 0,
        [_] => 1,
        _ => 2,
    }
}

#[test]
fn sphere_checked_plans_are_the_exact_plans_bit_for_bit() {
    let (mut states, mut rejected, mut solved, mut kinds) = (0, 0, 0, [0usize; 3]);
    for fixture in ["office1", "office2", "shelf"] {
        let problem = load(fixture);
        let geometry = Arc::new(SphereGeometry::new(problem.robot.clone(), &problem.scene));
        let p = &problem.parameters;
        let resolution = Resolution {
            fraction: p.resolution,
            counting: p.segment_counting,
        };
        for case in cases(fixture, &problem) {
            kinds[kind(&problem, &case.groups)] += 1;
            let (space, moving) = (case.subspace.space(), case.subspace.moving());
            let check = SphereMotionCheck::new(geometry.clone(), space, moving, resolution);
            for seed in SEEDS {
                let exact = plan(&problem, &case, seed, None);
                let fast = plan(&problem, &case, seed, Some(&check));
                assert_eq!(exact.path, fast.path, "{} seed {seed}", case.label);
                assert_eq!(exact.iterations, fast.iterations, "{}", case.label);
                assert!(fast.exact_checks <= exact.exact_checks, "{}", case.label);
                solved += usize::from(exact.path.is_some());
            }
            states += check.counts().states();
            rejected += check.counts().rejected();
        }
    }
    eprintln!(
        "cases (base, arm, base+arm) {kinds:?}, {solved} solved, {states} sphere states, {rejected} rejected"
    );
    assert!(
        kinds.iter().all(|&k| k > 0),
        "every kind of edge is planned"
    );
    assert!(solved > 0 && rejected > 0 && rejected < states);
}

#[test]
fn runs_with_the_sphere_checker_report_the_exact_runs_solutions() {
    for fixture in ["office1", "motivating"] {
        let exact = load(fixture);
        let mut spheres = exact.clone();
        spheres.parameters.collision_checker = CollisionChecker::Spheres;
        for seed in [1, 2] {
            let overrides = RunOverrides {
                seed: Some(seed),
                iterations: Some(300),
                ..RunOverrides::default()
            };
            let a = solve(&exact, &overrides).expect("the exact run");
            let b = solve(&spheres, &overrides).expect("the sphere run");
            let bits = |r: &stamp_core::RunReport| {
                let solution = r.solution.as_ref()?;
                let states = solution.edges.iter().flat_map(|e| &e.states);
                Some(states.flatten().map(|v| v.to_bits()).collect::<Vec<_>>())
            };
            assert!(a.solution.is_some(), "{fixture} seed {seed} solves");
            assert_eq!(bits(&a), bits(&b), "{fixture} seed {seed}");
            assert_eq!(a.metrics.slices, b.metrics.slices);
            assert_eq!(a.metrics.plans_found, b.metrics.plans_found);
            assert_eq!(a.metrics.length, b.metrics.length);
        }
    }
}

/// How many states one motion of `case` from its start to `to` through `check` asked the exact
/// checker `exact` about.
fn exact_calls(
    check: &mut SphereMotionCheck,
    case: &Case,
    exact: &RobotValidity,
    to: &[f64],
) -> usize {
    use motion::{Motion, MotionCheck, StateValidityChecker};
    let from = case.subspace.projected(&case.start);
    let motion = Motion {
        space: case.subspace.space(),
        from: &from,
        to,
        moving: case.subspace.moving(),
        held: &case.start,
    };
    let mut calls = 0;
    let mut full = case.start.clone();
    check.check_motion(&motion, &mut |sub| {
        calls += 1;
        case.subspace.embed(sub, &mut full);
        exact.is_valid(&full)
    });
    calls
}

#[test]
fn end_states_go_to_the_batch_while_they_are_mostly_valid_and_to_the_exact_checker_while_not() {
    use motion::{MotionValidator, StateValidityChecker};
    use rand::SeedableRng;
    let problem = load("office1");
    let p = &problem.parameters;
    let resolution = Resolution {
        fraction: p.resolution,
        counting: p.segment_counting,
    };
    let all = cases("office1", &problem);
    let case = all
        .iter()
        .find(|c| kind(&problem, &c.groups) == 1)
        .expect("an arm case");
    let (space, moving) = (case.subspace.space(), case.subspace.moving());
    let exact = RobotValidity::new(problem.robot.clone(), problem.scene.clone(), Some(moving));
    // Short valid motions (several steps each) and motions into invalid states, towards
    // states drawn uniformly from the arm's bounds.
    let from = case.subspace.projected(&case.start);
    let mut validator = MotionValidator::from_resolution(space, resolution);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let (mut far, mut full) = (from.clone(), case.start.clone());
    let (mut short_valid, mut into_invalid) = (Vec::new(), Vec::new());
    while short_valid.len() < 40 || into_invalid.len() < 40 {
        space.sample_uniform(&mut rng, &mut far);
        case.subspace.embed(&far, &mut full);
        if !exact.is_valid(&full) {
            into_invalid.push(far.clone());
            continue;
        }
        let mut near = from.clone();
        space.interpolate(&from, &far, 0.05, &mut near);
        let valid = validator.check_motion(space, &from, &near, |sub| {
            let mut full = case.start.clone();
            case.subspace.embed(sub, &mut full);
            exact.is_valid(&full)
        });
        if valid && validator.segment_count(space, &from, &near) >= 3 {
            short_valid.push(near);
        }
    }
    let geometry = Arc::new(SphereGeometry::new(problem.robot.clone(), &problem.scene));
    let mut check = SphereMotionCheck::new(geometry, space, moving, resolution);
    let mut calls = |targets: &[Vec<f64>]| -> Vec<usize> {
        targets
            .iter()
            .map(|to| exact_calls(&mut check, case, &exact, to))
            .collect()
    };
    let valid_ends = calls(&short_valid);
    assert!(
        valid_ends[0] >= 2,
        "a new check asks the exact checker first: {valid_ends:?}"
    );
    let late: usize = valid_ends[30..].iter().sum();
    assert!(
        late < 10,
        "after valid ends, the batch takes them: {valid_ends:?}"
    );
    let invalid_ends = calls(&into_invalid);
    assert!(invalid_ends.iter().all(|&c| c >= 1), "{invalid_ends:?}");
    let after = calls(&short_valid[..1]);
    assert!(
        after[0] >= 2,
        "after invalid ends, the exact checker goes first: {after:?}"
    );
}
