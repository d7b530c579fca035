//! Algorithm 1 end to end under the deterministic budget: in the paper's Fig. 2 situation the MDP
//! takes the bright detour that Dijkstra skips, both selectors return valid solutions, runs are
//! reproducible from their seed, and an unsolvable problem ends without a solution.

use stamp_core::{Problem, RunOverrides, RunReport, SelectorKind, Solution, solve};
use std::path::{Path, PathBuf};

const ITERATIONS: u64 = 300;
const SEEDS: [u64; 4] = [1, 2, 3, 4];

fn fixture(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(relative)
}

fn motivating() -> Problem {
    Problem::load(&fixture("motivating/problem.toml")).expect("the motivating fixture loads")
}

fn run(problem: &Problem, selector: SelectorKind, seed: u64) -> RunReport {
    let overrides = RunOverrides {
        selector: Some(selector),
        seed: Some(seed),
        iterations: Some(ITERATIONS),
        ..RunOverrides::default()
    };
    solve(problem, &overrides).unwrap_or_else(|e| panic!("{selector} seed {seed}: {e}"))
}

fn solved(problem: &Problem, selector: SelectorKind, seed: u64) -> (RunReport, Solution) {
    let report = run(problem, selector, seed);
    let solution = report
        .solution
        .clone()
        .unwrap_or_else(|| panic!("{selector} seed {seed}: no solution"));
    (report, solution)
}

/// The full-state names of the variables a group moves, from the robot model.
fn group_joint_names(problem: &Problem, group: &str) -> Vec<String> {
    let layout = problem
        .layouts
        .iter()
        .find(|l| l.name == group)
        .unwrap_or_else(|| panic!("no planning group {group}"));
    layout
        .variables
        .iter()
        .map(|&i| problem.robot.variables()[i].name.clone())
        .collect()
}

/// Independent re-check of everything a reported solution promises.
fn check_solution(problem: &Problem, report: &RunReport, solution: &Solution) {
    let names: Vec<String> = problem
        .robot
        .variables()
        .iter()
        .map(|v| v.name.clone())
        .collect();
    let dim = problem.initial_state.len();
    assert_eq!(solution.joint_names.len(), dim, "one name per state value");
    assert_eq!(solution.joint_names, names, "joint_names in state order");
    assert_eq!(solution.initial_state, problem.initial_state);
    assert!(!solution.edges.is_empty());

    let graph = &problem.task;
    let root = graph.name(graph.root()).expect("the root has a name");
    let mut vertex = root.to_string();
    let mut state = solution.initial_state.clone();
    let mut total_length = 0.0;
    for (i, edge) in solution.edges.iter().enumerate() {
        let here = format!("plan {i} ({} → {})", edge.from, edge.to);
        assert_eq!(edge.from, vertex, "{here}: chains from the previous vertex");
        let (from, to) = (
            graph.vertex(&edge.from).expect("known vertex"),
            graph.vertex(&edge.to).expect("known vertex"),
        );
        assert!(
            graph.find_edge(from, to).is_some(),
            "{here}: is a task edge"
        );
        assert!(edge.states.len() >= 2, "{here}: has at least two states");
        for s in &edge.states {
            assert_eq!(s.len(), dim, "{here}: every state is a full state");
            assert!(s.iter().all(|v| v.is_finite()), "{here}: finite states");
        }
        assert_eq!(
            edge.states[0], state,
            "{here}: starts where the last plan ended"
        );

        let mut expected_moved: Vec<String> = edge
            .space
            .iter()
            .flat_map(|g| group_joint_names(problem, g))
            .collect();
        let mut moved = edge.moved_joints.clone();
        expected_moved.sort();
        moved.sort();
        assert_eq!(
            moved, expected_moved,
            "{here}: moved_joints are Space(e)'s joints"
        );
        for (j, name) in solution.joint_names.iter().enumerate() {
            if edge.moved_joints.contains(name) {
                continue;
            }
            for s in &edge.states {
                assert_eq!(
                    s[j], edge.states[0][j],
                    "{here}: {name} moved outside Space(e)"
                );
            }
        }
        assert!(
            problem
                .robot
                .is_state_valid(edge.states.last().unwrap(), &problem.scene),
            "{here}: ends in a valid state"
        );
        let region = graph.payload(to).expect("vertex payload");
        assert!(
            region.contains(&problem.layouts, edge.states.last().unwrap()),
            "{here}: ends in Q({})",
            edge.to
        );
        assert!(
            (0.0..=1.0).contains(&edge.probability),
            "{here}: probability"
        );
        assert!(
            edge.length.is_finite() && edge.length >= 0.0,
            "{here}: length"
        );
        total_length += edge.length;
        state = edge.states.last().unwrap().clone();
        vertex = edge.to.clone();
    }
    assert!(
        graph.is_goal(graph.vertex(&vertex).unwrap()),
        "ends in a goal"
    );

    let m = &report.metrics;
    let length = m.length.expect("a solved run reports its length");
    assert!(
        (length - total_length).abs() < 1e-9,
        "length is the sum of the plans'"
    );
    let prob = m.prob.expect("a solved run reports its probability");
    let lo = solution
        .edges
        .iter()
        .map(|e| e.probability)
        .fold(1.0, f64::min);
    let hi = solution
        .edges
        .iter()
        .map(|e| e.probability)
        .fold(0.0, f64::max);
    assert!(
        prob >= lo - 1e-9 && prob <= hi + 1e-9,
        "prob is a weighted mean"
    );
    assert!(m.slices >= 1 && m.plans_found >= solution.edges.len() as u64);
    assert!(m.selections >= 1 && m.edges_tried >= solution.edges.len() as u64);
    assert!(m.time >= 0.0 && m.mem >= 0.0 && m.pct >= 0.0);
}

fn task_path(solution: &Solution) -> Vec<&str> {
    solution.task_path()
}

#[test]
fn mdp_takes_the_bright_detour_that_dijkstra_skips() {
    let problem = motivating();
    for seed in SEEDS {
        let (dij, dij_solution) = solved(&problem, SelectorKind::Dijkstra, seed);
        let (mdp, mdp_solution) = solved(&problem, SelectorKind::Mdp, seed);
        assert_eq!(
            task_path(&dij_solution),
            ["ROOT", "r2"],
            "Dijkstra, seed {seed}"
        );
        assert_eq!(
            task_path(&mdp_solution),
            ["ROOT", "r0", "r1", "r2"],
            "MDP, seed {seed}"
        );
        let (p_dij, p_mdp) = (dij.metrics.prob.unwrap(), mdp.metrics.prob.unwrap());
        assert!(
            p_mdp > p_dij,
            "seed {seed}: MDP prob {p_mdp} should beat Dijkstra's {p_dij}"
        );
        // The map falls from 1 at a wall to 0.1 at 6 m: the direct route crosses the dark
        // middle of the 12 m room, the detour keeps within about 2.5 m of a wall (0.6 and up).
        assert!(p_dij < 0.2, "seed {seed}: Dijkstra prob {p_dij}");
        assert!(p_mdp > 0.55, "seed {seed}: MDP prob {p_mdp}");
        assert_eq!(dij.selector, SelectorKind::Dijkstra);
        assert_eq!(mdp.selector, SelectorKind::Mdp);
        assert_eq!((dij.seed, mdp.seed), (seed, seed));
    }
}

#[test]
fn both_selectors_return_valid_solutions() {
    let problem = motivating();
    for selector in [SelectorKind::Dijkstra, SelectorKind::Mdp] {
        for seed in SEEDS {
            let (report, solution) = solved(&problem, selector, seed);
            check_solution(&problem, &report, &solution);
        }
    }
}

#[test]
fn mdp_lookahead_also_solves() {
    let problem = motivating();
    for seed in SEEDS {
        let (report, solution) = solved(&problem, SelectorKind::MdpLookahead, seed);
        assert_eq!(report.selector, SelectorKind::MdpLookahead);
        check_solution(&problem, &report, &solution);
    }
}

#[test]
fn the_same_seed_gives_the_same_run() {
    let problem = motivating();
    for selector in SelectorKind::ALL {
        let a = run(&problem, selector, 7);
        let b = run(&problem, selector, 7);
        assert!(a.solution.is_some(), "{selector}: solved");
        assert_eq!(a.solution, b.solution, "{selector}: same solution");
        let (ma, mb) = (&a.metrics, &b.metrics);
        assert_eq!(
            (
                ma.length,
                ma.prob,
                ma.slices,
                ma.edges_tried,
                ma.plans_found,
                ma.selections
            ),
            (
                mb.length,
                mb.prob,
                mb.slices,
                mb.edges_tried,
                mb.plans_found,
                mb.selections
            ),
            "{selector}: same metrics"
        );
    }
}

#[test]
fn different_seeds_give_different_plans() {
    let problem = motivating();
    let a = run(&problem, SelectorKind::Mdp, 1).solution.unwrap();
    let b = run(&problem, SelectorKind::Mdp, 2).solution.unwrap();
    assert_ne!(a.edges, b.edges, "the seed reaches the planners");
}

#[test]
fn the_problem_parameters_apply_without_overrides() {
    let mut problem = motivating();
    problem.parameters.selector = SelectorKind::Dijkstra;
    problem.parameters.seed = 5;
    problem.parameters.budget = stamp_core::problem::BudgetMode::Iterations(ITERATIONS);
    let report = solve(&problem, &RunOverrides::default()).expect("runs");
    assert_eq!((report.selector, report.seed), (SelectorKind::Dijkstra, 5));
    let solution = report.solution.expect("solved");
    assert_eq!(task_path(&solution), ["ROOT", "r2"]);
}

#[test]
fn a_fixed_base_arm_plans_its_arm_alone_with_every_selector() {
    let problem = Problem::load(&fixture("arm/problem.toml")).expect("the arm fixture loads");
    assert!(!problem.robot.base().mobile);
    let options: Vec<String> = problem
        .options
        .iter()
        .map(|o| o.name(&problem.catalog))
        .collect();
    assert_eq!(options, ["arm"], "the TMM's options are the arm's groups");
    let placement = problem.initial_state[..3].to_vec();
    assert_eq!(placement, [2.0, 1.5, 0.0]);
    for selector in SelectorKind::ALL {
        let (report, solution) = solved(&problem, selector, 1);
        check_solution(&problem, &report, &solution);
        for edge in &solution.edges {
            assert_eq!(edge.space, ["arm"]);
            assert!(
                edge.states.iter().all(|s| s[..3] == placement[..]),
                "{selector}: the base never moves"
            );
        }
        // The map reads the fixed placement: a uniform 0.9.
        assert!((report.metrics.prob.unwrap() - 0.9).abs() < 1e-9);
    }
}

#[test]
fn a_minimal_problem_solves_with_every_selector() {
    let problem = Problem::load(&fixture("tests/minimal.toml")).expect("loads");
    for selector in SelectorKind::ALL {
        let (report, solution) = solved(&problem, selector, 3);
        check_solution(&problem, &report, &solution);
        assert_eq!(task_path(&solution), ["ROOT", "r1"]);
        // A uniform map of 0.8: every plan has that probability.
        assert!((report.metrics.prob.unwrap() - 0.8).abs() < 1e-9);
    }
}

/// The world-frame box of a box obstacle standing unturned, as `[min, max]` corners.
fn box_extent(obstacle: &collision::Obstacle) -> Option<([f64; 3], [f64; 3])> {
    let collision::ObstacleShape::Box { half_extents: h } = obstacle.shape else {
        return None;
    };
    let c = obstacle.pose.translation.vector;
    Some((
        [c.x - h[0], c.y - h[1], c.z - h[2]],
        [c.x + h[0], c.y + h[1], c.z + h[2]],
    ))
}

#[test]
fn a_ros_map_is_the_walls_too_and_its_problem_solves_with_every_selector() {
    let problem = Problem::load(&fixture("tests/ros-map.toml")).expect("loads");
    // The world declares no walls: every obstacle is a box of the map's occupied cells,
    // standing 2 m tall on the floor.
    assert!(problem.obstacles.len() > 4);
    assert_eq!(problem.scene.obstacles().len(), problem.obstacles.len());
    assert_eq!(problem.footprints.len(), problem.obstacles.len());
    let extents: Vec<_> = problem
        .obstacles
        .iter()
        .map(|o| {
            assert!(o.name.starts_with("map"), "{}", o.name);
            box_extent(o).expect("a box")
        })
        .collect();
    assert!(
        extents
            .iter()
            .all(|(lo, hi)| lo[2].abs() < 1e-12 && (hi[2] - 2.0).abs() < 1e-12)
    );
    let inside = |[x, y]: [f64; 2]| {
        extents
            .iter()
            .any(|(lo, hi)| (lo[0]..=hi[0]).contains(&x) && (lo[1]..=hi[1]).contains(&y))
    };
    // The partition stands either side of the doorway (y 1.2–2.8 m at x 3.0–3.1 m).
    assert!(inside([3.05, 0.6]) && inside([3.05, 3.4]));
    assert!(!inside([3.05, 2.0]));
    for selector in SelectorKind::ALL {
        let (report, solution) = solved(&problem, selector, 1);
        check_solution(&problem, &report, &solution);
        let end = solution.edges.last().unwrap().states.last().unwrap();
        assert!(end[0] > 3.1, "{selector}: ends in the east room");
    }
}

fn assert_unsolved(file: &str) {
    let problem = Problem::load(&fixture(file)).expect("loads");
    for selector in [SelectorKind::Dijkstra, SelectorKind::Mdp] {
        let report = run(&problem, selector, 1);
        assert!(
            report.solution.is_none(),
            "{file} {selector}: no solution exists"
        );
        let m = &report.metrics;
        assert_eq!((m.length, m.prob), (None, None), "{file} {selector}");
        assert_eq!(m.plans_found, 0, "{file} {selector}");
        // MaxT = 5 s nominal at Δt = 0.5 s: ten slices, SelectEdge retries included.
        assert_eq!(m.slices, 10, "{file} {selector}");
    }
}

#[test]
fn the_last_slice_is_cut_to_what_is_left_of_max_time() {
    let problem = Problem::load(&fixture("tests/walled-off.toml")).expect("loads");
    for selector in [SelectorKind::Dijkstra, SelectorKind::Mdp] {
        let overrides = RunOverrides {
            selector: Some(selector),
            seed: Some(1),
            iterations: Some(ITERATIONS),
            max_time: Some(1.2),
            ..RunOverrides::default()
        };
        let report = solve(&problem, &overrides).expect("runs");
        assert!(report.solution.is_none());
        // 0.5 + 0.5 + 0.2 nominal seconds: the third slice is cut, never a fourth.
        assert_eq!(report.metrics.slices, 3, "{selector}");
    }
}

#[test]
fn a_goal_inside_an_obstacle_is_refused_at_load() {
    let Err(err) = Problem::load(&fixture("tests/bad/goal-in-box.toml")) else {
        panic!("a goal region inside an obstacle is refused");
    };
    assert!(err.to_string().contains("inside obstacle 'block'"), "{err}");
}

#[test]
fn a_walled_off_goal_ends_without_a_solution() {
    assert_unsolved("tests/walled-off.toml");
}
