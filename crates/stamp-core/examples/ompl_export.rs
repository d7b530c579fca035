//! PR2 motion plans in the office fixtures and the shelf, written out for OMPL + FCL and
//! planned here.
//!
//! For `office1`, `office2` and `shelf`, the cases of `benches/edge_plans.rs` (every task edge's
//! base plan, and each arm plan the target changes, alone and with the base), each to one goal
//! *state*: the start with the moving groups sampled from the target region (a fixed seed per
//! case), valid under the exact checker. Each fixture becomes a text file
//! (`DIR/pr2_<fixture>.txt`, one record per line, read by
//! `crates/motion/benches/ompl/pr2_compare.cpp`): the robot's links with their joints and
//! collision shapes, the scene's obstacles, and per case the subspace, start, goal, resolution,
//! range, the links the exact checker tests against the scene and the self-collision pairs it
//! tests, and random states of the subspace with the exact checker's verdicts (`--agree` there).
//!
//! Then every case is planned with RRT-Connect from seeds 1000–1029, once with the exact checker
//! ([`RobotValidity`]) and once with the sphere motion check ([`SphereMotionCheck`]); per fixture
//! and kind it prints the median plan time, the median checks and how many paths fail a re-check
//! with the exact checker at 4× their segment count.
//!
//! `cargo run --release -p stamp-core --example ompl_export -- [DIR] [--export-only]` (DIR
//! defaults to `/tmp`). `OMPL_EXPORT_ONLY=office1:arm,office2:base:spheres` plans only those
//! fixtures and kinds (with both checkers or the one named; every file is still written).

use collision::ObstacleShape;
use motion::space::{CompoundSpace, StateSpace};
use motion::{
    Budget, GoalState, MotionValidator, PlanOutcome, Resolution, StateValidityChecker, Subspace,
};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use pr2_model::{JointKind, JointValue, RobotModel, ShapeKind};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use stamp_core::Problem;
use stamp_core::planner::{RobotValidity, SphereGeometry, SphereMotionCheck, option_subspace};
use stamp_core::region::{GroupLayout, TaskRegion};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};
use tmm_graph::TaskEdge;

#[path = "../tests/support/fixture_edges.rs"]
mod fixture_edges;
use fixture_edges::{load, only, vertex_starts};

#[path = "../tests/support/edge_cases.rs"]
mod edge_cases;
use edge_cases::{Kind, fixture_planner, group_sets};

/// Seeds 1000..1000 + SEEDS, as the OMPL side.
const SEEDS: u64 = 30;
/// OMPL's `GoalState` tolerance in `compare.cpp`, used on both sides.
const GOAL_TOLERANCE: f64 = 1e-6;
/// How much finer than planning the solutions are re-checked (as `benches/planners.rs`).
const RECHECK_FACTOR: usize = 4;
/// Random states per case with the exact checker's verdict, for the FCL checker's agreement test.
const AGREE_STATES: usize = 200;

struct Case {
    label: String,
    kind: Kind,
    groups: Vec<usize>,
    subspace: Subspace<CompoundSpace>,
    start: Vec<f64>,
    goal: Vec<f64>,
    spheres: SphereMotionCheck,
}

/// A goal state for `groups`: `start` with those groups sampled from `region` until the exact
/// checker of the whole robot accepts it.
fn goal_state(
    problem: &Problem,
    region: &TaskRegion,
    groups: &[usize],
    start: &[f64],
    seed: u64,
) -> Vec<f64> {
    let full = RobotValidity::new(problem.robot.clone(), problem.scene.clone(), None);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..10_000)
        .find_map(|_| {
            let mut state = start.to_vec();
            let sampled = region.sample_into(&problem.layouts, groups, &mut rng, &mut state);
            (sampled && full.is_valid(&state)).then_some(state)
        })
        .expect("a valid goal state in the target region")
}

fn cases(fixture: &str, problem: &Problem) -> Vec<Case> {
    let graph = &problem.task;
    let starts = vertex_starts(problem, 7);
    let geometry = Arc::new(SphereGeometry::new(problem.robot.clone(), &problem.scene));
    let mut out = Vec::new();
    for &TaskEdge { from, to } in graph.edges() {
        let target = graph.payload(to).expect("vertex of the graph");
        let start = &starts[from.index()];
        for (kind, groups) in group_sets(&problem.layouts, target, start) {
            let (subspace, _) =
                option_subspace(&problem.layouts, &groups, problem.initial_state.len());
            let names: Vec<&str> = groups
                .iter()
                .map(|&g| problem.layouts[g].name.as_str())
                .collect();
            let seed = 11 + out.len() as u64;
            let goal = goal_state(problem, &only(target, &groups), &groups, start, seed);
            let spheres = SphereMotionCheck::new(
                geometry.clone(),
                subspace.space(),
                subspace.moving(),
                resolution(problem),
            );
            out.push(Case {
                label: format!(
                    "{fixture}:{}->{}:{}",
                    graph.name(from).unwrap_or_default(),
                    graph.name(to).unwrap_or_default(),
                    names.join("+")
                ),
                kind,
                groups,
                subspace,
                start: start.clone(),
                goal,
                spheres,
            });
        }
    }
    out
}

fn resolution(problem: &Problem) -> Resolution {
    Resolution {
        fraction: problem.parameters.resolution,
        counting: problem.parameters.segment_counting,
    }
}

// ---- the text file ----------------------------------------------------------------------------

fn numbers(values: impl IntoIterator<Item = f64>) -> String {
    values
        .into_iter()
        .map(|v| format!("{v:?}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Translation, then the quaternion as w x y z.
fn pose(p: &Isometry3<f64>) -> String {
    let (t, q) = (p.translation.vector, p.rotation.quaternion());
    numbers([t.x, t.y, t.z, q.w, q.i, q.j, q.k])
}

/// `link INDEX NAME PARENT KIND VARIABLE MULTIPLIER OFFSET ORIGIN(7) AXIS(3)`: how each link is
/// posed in its parent's frame (the base link: `base`, the planar joint on variables 0–2 after
/// the base origin; the root: `root`, identity).
fn write_links(out: &mut String, robot: &RobotModel) {
    let base = robot.base();
    writeln!(out, "links {}", robot.links().len()).unwrap();
    for (i, link) in robot.links().iter().enumerate() {
        let parent = link.parent.map_or(-1, |p| p as i64);
        let line = if i == base.link {
            format!("base 0 1 0 {} 0 0 1", pose(&base.origin))
        } else if let Some(j) = link.parent_joint {
            let joint = &robot.joints()[j];
            let kind = match joint.kind {
                JointKind::Revolute => "revolute",
                JointKind::Continuous => "continuous",
                JointKind::Prismatic => "prismatic",
                JointKind::Fixed | JointKind::Planar => "fixed",
            };
            let (variable, multiplier, offset) = match joint.value {
                JointValue::Fixed => (-1, 1.0, 0.0),
                JointValue::Variable(v) => (v as i64, 1.0, 0.0),
                JointValue::Mimic {
                    variable,
                    multiplier,
                    offset,
                } => (variable as i64, multiplier, offset),
            };
            let axis = joint.axis.into_inner();
            format!(
                "{kind} {variable} {multiplier:?} {offset:?} {} {}",
                pose(&joint.origin),
                numbers([axis.x, axis.y, axis.z])
            )
        } else {
            format!("root -1 1 0 {} 0 0 1", pose(&Isometry3::identity()))
        };
        writeln!(out, "link {i} {} {parent} {line}", link.name).unwrap();
    }
}

/// `shape LINK box HX HY HZ POSE(7)`, `shape LINK cylinder RADIUS HALF_HEIGHT POSE(7)` (axis
/// along the pose's z, as FCL's) or `shape LINK sphere RADIUS POSE(7)`, sizes as the exact
/// checker holds them (f32).
fn write_shapes(out: &mut String, robot: &RobotModel) {
    // parry's cylinders stand along y: the model's offset turns URDF's z onto y, undone here.
    let y_to_z = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2);
    let shapes = robot.collision().shapes();
    writeln!(out, "shapes {}", shapes.len()).unwrap();
    for s in shapes {
        let (kind, sizes, offset) = match s.kind {
            ShapeKind::Box => {
                let h = s.shape.as_cuboid().expect("a box").half_extents;
                ("box", vec![h.x, h.y, h.z], s.offset)
            }
            ShapeKind::Cylinder => {
                let c = s.shape.as_cylinder().expect("a cylinder");
                ("cylinder", vec![c.radius, c.half_height], s.offset * y_to_z)
            }
            ShapeKind::Sphere | ShapeKind::MeshFallback => {
                let b = s.shape.as_ball().expect("a ball");
                ("sphere", vec![b.radius], s.offset)
            }
            other => panic!("no FCL twin for a {} shape", other.as_str()),
        };
        let sizes = numbers(sizes.into_iter().map(f64::from));
        writeln!(out, "shape {} {kind} {sizes} {}", s.link, pose(&offset)).unwrap();
    }
}

/// `obstacle box HX HY HZ POSE(7)` or `obstacle cylinder RADIUS HALF_HEIGHT POSE(7)`.
fn write_scene(out: &mut String, problem: &Problem) {
    let obstacles = problem.scene.obstacles();
    writeln!(out, "obstacles {}", obstacles.len()).unwrap();
    for o in obstacles {
        let shape = match o.shape {
            ObstacleShape::Box { half_extents } => format!("box {}", numbers(half_extents)),
            ObstacleShape::Cylinder {
                radius,
                half_height,
            } => format!("cylinder {}", numbers([radius, half_height])),
        };
        writeln!(out, "obstacle {shape} {}", pose(&o.pose)).unwrap();
    }
}

/// One case: its subspace, the moving variables, full start and goal, resolution, range, what
/// the exact checker tests, and `AGREE_STATES` random states with the exact checker's verdict.
fn write_case(out: &mut String, problem: &Problem, case: &Case, seed: u64) {
    writeln!(out, "case {} {}", case.label, case.kind.name()).unwrap();
    write_subspace(out, &problem.layouts, &case.groups);
    let space = case.subspace.space();
    let range = problem.parameters.range_fraction * space.maximum_extent();
    let vector = |v: &[f64]| format!("{} {}", v.len(), numbers(v.iter().copied()));
    writeln!(out, "moving {}", list(case.subspace.moving())).unwrap();
    writeln!(out, "start {}", vector(&case.start)).unwrap();
    writeln!(out, "goal {}", vector(&case.goal)).unwrap();
    writeln!(out, "resolution {:?}", problem.parameters.resolution).unwrap();
    writeln!(out, "range {range:?}").unwrap();
    write_checks(out, &problem.robot, case.subspace.moving());
    write_agree_states(out, problem, case, seed);
    writeln!(out, "end").unwrap();
}

/// `N I1 … IN`.
fn list(v: &[usize]) -> String {
    let items: Vec<String> = v.iter().map(usize::to_string).collect();
    format!("{} {}", v.len(), items.join(" "))
}

/// Per group: `se2 XLO XHI YLO YHI`, or `joints N` then `LO HI WRAPS` per joint.
fn write_subspace(out: &mut String, layouts: &[GroupLayout], groups: &[usize]) {
    writeln!(out, "components {}", groups.len()).unwrap();
    for &g in groups {
        let l = &layouts[g];
        if l.is_base {
            let [x, y] = [l.bounds[0], l.bounds[1]];
            writeln!(out, "se2 {}", numbers([x[0], x[1], y[0], y[1]])).unwrap();
        } else {
            let joints: Vec<String> = l
                .bounds
                .iter()
                .zip(&l.wraps)
                .map(|(b, &w)| format!("{} {}", numbers(*b), u8::from(w)))
                .collect();
            writeln!(out, "joints {} {}", joints.len(), joints.join(" ")).unwrap();
        }
    }
}

/// What the exact checker of a plan moving `moving` tests: the links against the scene, the
/// links the variables move (to re-pose), and the self-collision pairs.
fn write_checks(out: &mut String, robot: &RobotModel, moving: &[usize]) {
    let subset = robot.collision_subset(moving);
    writeln!(out, "scene_links {}", list(subset.scene_links())).unwrap();
    writeln!(out, "moved_links {}", list(&subset.moved_links)).unwrap();
    let pairs: Vec<String> = subset
        .checked_pairs()
        .iter()
        .map(|(a, b)| format!("{a} {b}"))
        .collect();
    writeln!(out, "pairs {} {}", pairs.len(), pairs.join(" ")).unwrap();
}

/// `state VERDICT FULL_STATE`: the moving groups uniform in the subspace, the rest at the start.
fn write_agree_states(out: &mut String, problem: &Problem, case: &Case, seed: u64) {
    let moving = case.subspace.moving();
    let checker = RobotValidity::new(problem.robot.clone(), problem.scene.clone(), Some(moving));
    let space = case.subspace.space();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut sub = vec![0.0; space.dimension()];
    writeln!(out, "states {AGREE_STATES}").unwrap();
    for _ in 0..AGREE_STATES {
        space.sample_uniform(&mut rng, &mut sub);
        let mut full = case.start.clone();
        case.subspace.embed(&sub, &mut full);
        let verdict = u8::from(checker.is_valid(&full));
        writeln!(out, "state {verdict} {}", numbers(full)).unwrap();
    }
}

fn export(path: &Path, problem: &Problem, cases: &[Case]) {
    let mut out = String::from("stamp-pr2-export 1\n");
    writeln!(out, "state_dim {}", problem.robot.state_dim()).unwrap();
    write_links(&mut out, &problem.robot);
    write_shapes(&mut out, &problem.robot);
    write_scene(&mut out, problem);
    writeln!(out, "cases {}", cases.len()).unwrap();
    for (i, case) in cases.iter().enumerate() {
        write_case(&mut out, problem, case, 500 + i as u64);
    }
    std::fs::write(path, out).expect("the export file is writable");
    println!("wrote {} ({} cases)", path.display(), cases.len());
}

// ---- planning ---------------------------------------------------------------------------------

struct Plan {
    time: Duration,
    /// Exact validity checks (the planner's count).
    checks: u64,
    /// States the sphere check decided in motions (0 with the exact checker alone).
    sphere_states: u64,
    solved: bool,
    fails_recheck: bool,
}

/// One plan to the case's goal state, timed from building the planner (start check, goal,
/// trees) to the path, as `benches/planners.rs` times; the checker is built before.
fn plan(problem: &Problem, case: &Case, seed: u64, spheres: bool) -> Plan {
    let moving = case.subspace.moving();
    let checker = RobotValidity::new(problem.robot.clone(), problem.scene.clone(), Some(moving));
    let goal = GoalState::new(
        case.subspace.clone(),
        case.subspace.projected(&case.goal),
        GOAL_TOLERANCE,
    );
    let sphere_states = case.spheres.counts().states();
    let started = Instant::now();
    let outcome = timed_plan(problem, case, (checker, goal), seed, spheres);
    let time = started.elapsed();
    let exact = RobotValidity::new(problem.robot.clone(), problem.scene.clone(), Some(moving));
    Plan {
        time,
        checks: outcome.statistics.validity_checks,
        sphere_states: case.spheres.counts().states() - sphere_states,
        solved: outcome.path.is_some(),
        fails_recheck: outcome
            .path
            .as_deref()
            .is_some_and(|path| fails_recheck(problem, case, &exact, path)),
    }
}

/// The timed part of [`plan`]: building the planner and solving. Not inlined, so that a
/// profiler can count this part alone (`callgrind --toggle-collect='*timed_plan*'`).
#[inline(never)]
fn timed_plan(
    problem: &Problem,
    case: &Case,
    problem_parts: (RobotValidity, GoalState<CompoundSpace>),
    seed: u64,
    spheres: bool,
) -> PlanOutcome {
    let mut planner = fixture_planner(
        problem,
        &case.subspace,
        problem_parts,
        &case.start,
        seed,
        spheres.then_some(&case.spheres),
    );
    planner
        .solve(Budget::Iterations(1_000_000))
        .expect("planning succeeds or runs out of budget")
}

/// Whether `path` has a state the exact checker rejects when each segment is divided into
/// `RECHECK_FACTOR` times its planning segment count (OMPL's `setValidSegmentCountFactor`).
fn fails_recheck(problem: &Problem, case: &Case, exact: &RobotValidity, path: &[Vec<f64>]) -> bool {
    let space = case.subspace.space();
    let validator = MotionValidator::from_resolution(space, resolution(problem));
    let mut sub = vec![0.0; space.dimension()];
    let mut full = path[0].clone();
    path.windows(2).any(|pair| {
        let (a, b) = (
            case.subspace.projected(&pair[0]),
            case.subspace.projected(&pair[1]),
        );
        let steps = validator.segment_count(space, &a, &b) * RECHECK_FACTOR;
        (1..steps).any(|j| {
            space.interpolate(&a, &b, j as f64 / steps as f64, &mut sub);
            case.subspace.embed(&sub, &mut full);
            !exact.is_valid(&full)
        })
    })
}

/// The value at fraction `q` of the sorted values (the median at 0.5, as `pr2_compare.cpp`).
fn quantile<T: Ord + Copy>(mut values: Vec<T>, q: f64) -> T {
    values.sort();
    values[((values.len() - 1) as f64 * q).round() as usize]
}

/// Every case of one kind from every seed, with one checker: the summary line.
fn summary(fixture: &str, kind: Kind, problem: &Problem, cases: &[&Case], spheres: bool) {
    let plans: Vec<Plan> = cases
        .iter()
        .flat_map(|case| (0..SEEDS).map(move |s| plan(problem, case, 1000 + s, spheres)))
        .collect();
    let solved: Vec<&Plan> = plans.iter().filter(|p| p.solved).collect();
    let failing = solved.iter().filter(|p| p.fails_recheck).count();
    let times: Vec<Duration> = solved.iter().map(|p| p.time).collect();
    let checks = quantile(solved.iter().map(|p| p.checks).collect(), 0.5);
    let states = quantile(solved.iter().map(|p| p.sphere_states).collect(), 0.5);
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!(
        "ours {fixture:<8} {:<9} {:<7}: {:>3} cases x {SEEDS} seeds | median {:>8.3} ms | \
         p90 {:>8.3} ms | median {checks:>6} exact checks | median {states:>6} sphere states | \
         {failing} of {} fail a {RECHECK_FACTOR}x exact re-check | {} unsolved",
        kind.name(),
        if spheres { "spheres" } else { "exact" },
        cases.len(),
        ms(quantile(times.clone(), 0.5)),
        ms(quantile(times, 0.9)),
        solved.len(),
        plans.len() - solved.len(),
    );
}

/// Whether `OMPL_EXPORT_ONLY` selects this fixture, kind and checker for planning, to profile
/// one alone: comma-separated `FIXTURE:KIND` or `FIXTURE:KIND:CHECKER` (e.g. `office1:arm`,
/// `office1:base:spheres`); unset for all.
fn selected(fixture: &str, kind: Kind, spheres: bool) -> bool {
    let checker = if spheres { "spheres" } else { "exact" };
    let case = format!("{fixture}:{}", kind.name());
    std::env::var("OMPL_EXPORT_ONLY").map_or(true, |only| {
        only.split(',')
            .any(|item| item == case || item == format!("{case}:{checker}"))
    })
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let export_only = args.iter().any(|a| a == "--export-only");
    let dir = args
        .iter()
        .find(|a| !a.starts_with("--"))
        .map_or_else(|| PathBuf::from("/tmp"), PathBuf::from);
    std::fs::create_dir_all(&dir).expect("the export directory can be made");
    for fixture in ["office1", "office2", "shelf"] {
        let problem = load(fixture);
        let all = cases(fixture, &problem);
        export(&dir.join(format!("pr2_{fixture}.txt")), &problem, &all);
        if export_only {
            continue;
        }
        for kind in Kind::ALL {
            let of_kind: Vec<&Case> = all.iter().filter(|c| c.kind == kind).collect();
            for spheres in [false, true] {
                if !of_kind.is_empty() && selected(fixture, kind, spheres) {
                    summary(fixture, kind, &problem, &of_kind, spheres);
                }
            }
        }
    }
}
