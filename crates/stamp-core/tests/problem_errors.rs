//! Problem-file errors: each broken variant of a small valid problem is rejected with a message
//! that names the file, the line and the offending key, and never panics.

use stamp_core::{Problem, ProblemError};
use std::path::Path;

/// A minimal valid problem; every case below breaks it in one place.
const BASE: &str = r#"format = 1
name = "base"

[world]
bounds = { x = [0.0, 5.0], y = [0.0, 4.0] }
walls = [{ from = [0.0, 0.05], to = [5.0, 0.05] }]
obstacles = [{ name = "crate", box = [0.4, 0.4, 0.5], center = [2.5, 3.4] }]

[uncertainty.map]
builder = "uniform"
bounds = { min = [0.0, 0.0], max = [5.0, 4.0] }
resolution = 0.1
value = 0.8

[robot]
initial = { base = [1.0, 2.0, 0.0], left_arm = "untuck", right_arm = "untuck" }

[task]
root = "ROOT"
goals = ["r1"]
edges = [["ROOT", "r1"]]

[[task.vertices]]
name = "r1"
base = { min = [3.5, 1.5], max = [4.2, 2.5] }
left_arm = { values = [0.8, 0.0, 0.0, -1.0, 0.0, -0.5, 0.0], tolerance = 0.05 }

[parameters]
selector = "mdp"
dt = 0.5
max_time = 30.0
seed = 3
"#;

const FILE: &str = "problem.toml";

/// One broken variant: replace `from` by `to` in [`BASE`]; the error must be reported on the line
/// where `line_of` first appears in the broken text and contain every string of `contains`.
struct Case {
    what: &'static str,
    from: &'static str,
    to: &'static str,
    line_of: &'static str,
    contains: &'static [&'static str],
}

const CASES: &[Case] = &[
    Case {
        what: "an unknown have_solution",
        from: "seed = 3",
        to: "seed = 3\nhave_solution = \"every\"",
        line_of: "have_solution",
        contains: &["parameters.have_solution", "every", "proposal, any_chain"],
    },
    Case {
        what: "an unknown collision_checker",
        from: "seed = 3",
        to: "seed = 3\ncollision_checker = \"boxes\"",
        line_of: "collision_checker",
        contains: &["parameters.collision_checker", "boxes", "exact, spheres"],
    },
    Case {
        what: "a collision_checker that is not a string",
        from: "seed = 3",
        to: "seed = 3\ncollision_checker = 2",
        line_of: "collision_checker",
        contains: &["expected a string"],
    },
    Case {
        what: "unknown top-level key",
        from: "name = \"base\"\n",
        to: "name = \"base\"\ncolour = \"blue\"\n",
        line_of: "colour",
        contains: &["colour"],
    },
    Case {
        what: "unknown key in a table",
        from: "seed = 3",
        to: "seed = 3\nspeed = 2.0",
        line_of: "speed",
        contains: &["speed"],
    },
    Case {
        what: "wrong type",
        from: "dt = 0.5",
        to: "dt = \"fast\"",
        line_of: "dt = ",
        contains: &["invalid type"],
    },
    Case {
        what: "an RRT-Connect range past the whole space",
        from: "seed = 3",
        to: "seed = 3\nrange = 1e308",
        line_of: "range = ",
        contains: &["parameters.range", "in (0, 1], got 1e308"],
    },
    Case {
        what: "a motion-check resolution of the smallest subnormal",
        from: "seed = 3",
        to: "seed = 3\nresolution = 5e-324",
        line_of: "resolution = 5e-324",
        contains: &["parameters.resolution", "at least 1e-4", "got 5e-324"],
    },
    Case {
        what: "a planning option listed twice",
        from: "[robot]\n",
        to: "[robot]\noptions = [\"base\", \"left_arm\", \"base\"]\n",
        line_of: "options = ",
        contains: &["robot.options", "'base' is listed twice"],
    },
    Case {
        what: "one planning option written two ways",
        from: "[robot]\n",
        to: "[robot]\noptions = [\"base+left_arm\", \"left_arm+base\"]\n",
        line_of: "options = ",
        contains: &["robot.options", "is the same option as 'base+left_arm'"],
    },
    Case {
        what: "a map whose origin puts the world beyond its cells' reach",
        from: "bounds = { min = [0.0, 0.0], max = [5.0, 4.0] }\nresolution = 0.1",
        to: "bounds = { min = [1e15, 0.0], max = [1.000000000000005e15, 4.0] }\nresolution = 0.1",
        line_of: "[uncertainty.map]",
        contains: &["uncertainty.map", "more than 2^40 cells"],
    },
    Case {
        what: "unsupported format version",
        from: "format = 1",
        to: "format = 2",
        line_of: "format = 2",
        contains: &["format:", "unsupported format version 2"],
    },
    Case {
        what: "inverted bounds",
        from: "bounds = { x = [0.0, 5.0], y = [0.0, 4.0] }",
        to: "bounds = { x = [5.0, 0.0], y = [0.0, 4.0] }",
        line_of: "bounds = { x",
        contains: &["world.bounds:", "min < max"],
    },
    Case {
        what: "wall of zero length",
        from: "walls = [{ from = [0.0, 0.05], to = [5.0, 0.05] }]",
        to: "walls = [{ from = [1.0, 1.0], to = [1.0, 1.0] }]",
        line_of: "walls = ",
        contains: &["world.walls[0]:", "distinct finite ends"],
    },
    Case {
        what: "box with a negative size",
        from: "box = [0.4, 0.4, 0.5]",
        to: "box = [0.4, -0.4, 0.5]",
        line_of: "obstacles = ",
        contains: &["world.obstacles[0] (crate):", "box sizes must be positive"],
    },
    Case {
        what: "unknown group in a vertex",
        from: "name = \"r1\"\n",
        to: "name = \"r1\"\nleft_leg = \"untuck\"\n",
        line_of: "left_leg = ",
        contains: &["task.vertices[0] (r1).left_leg:", "not a planning group"],
    },
    Case {
        what: "unknown named pose",
        from: "left_arm = { values = [0.8, 0.0, 0.0, -1.0, 0.0, -0.5, 0.0], tolerance = 0.05 }",
        to: "left_arm = \"wave\"",
        line_of: "left_arm = \"wave\"",
        contains: &["task.vertices[0] (r1).left_arm:", "no named pose 'wave'"],
    },
    Case {
        what: "values of the wrong length",
        from: "values = [0.8, 0.0, 0.0, -1.0, 0.0, -0.5, 0.0]",
        to: "values = [0.8, 0.0, 0.0]",
        line_of: "left_arm = { values",
        contains: &[
            "task.vertices[0] (r1).left_arm:",
            "needs 7 finite values, got 3",
        ],
    },
    Case {
        what: "joint value out of limits",
        from: "values = [0.8, 0.0, 0.0, -1.0, 0.0, -0.5, 0.0]",
        to: "values = [0.8, 0.0, 0.0, 1.0, 0.0, -0.5, 0.0]",
        line_of: "left_arm = { values",
        contains: &[
            "task.vertices[0] (r1).left_arm:",
            "l_elbow_flex_joint = 1 is outside its limits",
        ],
    },
    Case {
        what: "a joint value that is not a number",
        from: "values = [0.8, 0.0, 0.0, -1.0, 0.0, -0.5, 0.0]",
        to: "values = [0.8, nan, 0.0, -1.0, 0.0, -0.5, 0.0]",
        line_of: "left_arm = { values",
        contains: &[
            "task.vertices[0] (r1).left_arm:",
            "needs 7 finite values, but l_shoulder_lift_joint is NaN",
        ],
    },
    Case {
        what: "a huge joint value, written readably",
        from: "values = [0.8, 0.0, 0.0, -1.0, 0.0, -0.5, 0.0]",
        to: "values = [0.8, 0.0, 0.0, 1e300, 0.0, -0.5, 0.0]",
        line_of: "left_arm = { values",
        contains: &["l_elbow_flex_joint = 1e300 is outside its limits"],
    },
    Case {
        what: "initial values of the wrong length",
        from: "left_arm = \"untuck\", right_arm",
        to: "left_arm = [0.0, 0.0], right_arm",
        line_of: "initial = ",
        contains: &["robot.initial.left_arm:", "needs 7 finite values"],
    },
    Case {
        what: "unknown named pose in the initial state",
        from: "left_arm = \"untuck\", right_arm",
        to: "left_arm = \"wave\", right_arm",
        line_of: "initial = ",
        contains: &["robot.initial.left_arm:", "no named pose 'wave'"],
    },
    Case {
        what: "unknown vertex in an edge",
        from: "edges = [[\"ROOT\", \"r1\"]]",
        to: "edges = [[\"ROOT\", \"r1\"], [\"ROOT\", \"r9\"]]",
        line_of: "edges = ",
        contains: &["task:", "unknown vertex \"r9\""],
    },
    Case {
        what: "a cycle",
        from: "edges = [[\"ROOT\", \"r1\"]]",
        to: "edges = [[\"ROOT\", \"r1\"], [\"r1\", \"ROOT\"]]",
        line_of: "edges = ",
        contains: &["task:", "cycle"],
    },
    Case {
        what: "no goals",
        from: "goals = [\"r1\"]",
        to: "goals = []",
        line_of: "edges = ",
        contains: &["task:", "no goal vertex"],
    },
    Case {
        what: "unknown option",
        from: "[robot]\n",
        to: "[robot]\noptions = [\"base+left_leg\"]\n",
        line_of: "options = ",
        contains: &["robot.options:", "left_leg"],
    },
    Case {
        what: "bad selector",
        from: "selector = \"mdp\"",
        to: "selector = \"astar\"",
        line_of: "selector = ",
        contains: &["parameters.selector:", "unknown selector 'astar'"],
    },
    Case {
        what: "unknown feasibility model",
        from: "[uncertainty.map]\n",
        to: "[uncertainty]\nmodel = \"noise\"\n\n[uncertainty.map]\n",
        line_of: "model = ",
        contains: &[
            "uncertainty.model:",
            "unknown feasibility model 'noise' (expected one of ground-map)",
        ],
    },
    Case {
        what: "negative dt",
        from: "dt = 0.5",
        to: "dt = -0.5",
        line_of: "dt = ",
        contains: &["parameters.dt:", "must be a positive number, got -0.5"],
    },
    Case {
        what: "zero iterations",
        from: "seed = 3",
        to: "seed = 3\niterations = 0",
        line_of: "iterations = ",
        contains: &["parameters.iterations:", "at least 1"],
    },
    Case {
        what: "gamma above one",
        from: "seed = 3",
        to: "seed = 3\n\n[parameters.mdp]\ngamma = 1.5",
        line_of: "[parameters.mdp]",
        contains: &["parameters.mdp:", "gamma must be in (0, 1], got 1.5"],
    },
    Case {
        what: "unknown MDP constant",
        from: "seed = 3",
        to: "seed = 3\n\n[parameters.mdp]\ndelta = 0.5",
        line_of: "delta = ",
        contains: &["delta"],
    },
    Case {
        what: "map builder error",
        from: "resolution = 0.1",
        to: "resolution = -0.1",
        line_of: "[uncertainty.map]",
        contains: &["uncertainty.map:"],
    },
];

/// Task regions the planner could never reach.
const REGION_CASES: &[Case] = &[
    Case {
        what: "a base region outside the world's bounds",
        from: "base = { min = [3.5, 1.5], max = [4.2, 2.5] }",
        to: "base = { min = [6.5, 1.5], max = [7.2, 2.5] }",
        line_of: "base = { min = [6.5",
        contains: &["task.vertices", "lies outside world.bounds"],
    },
    Case {
        what: "a base region inside an obstacle",
        from: "base = { min = [3.5, 1.5], max = [4.2, 2.5] }",
        to: "base = { min = [2.4, 3.3], max = [2.6, 3.5] }",
        line_of: "base = { min = [2.4",
        contains: &["task.vertices[0] (r1).base", "inside obstacle 'crate'"],
    },
    Case {
        what: "a base region inside a box turned about the vertical",
        from: "{ name = \"crate\", box = [0.4, 0.4, 0.5], center = [2.5, 3.4] }",
        to: "{ name = \"crate\", box = [1.6, 1.6, 0.5], center = [3.85, 2.0], yaw = 0.3 }",
        line_of: "base = { min = [3.5",
        contains: &["task.vertices[0] (r1).base", "inside obstacle 'crate'"],
    },
    Case {
        what: "a base region inside a cylinder",
        from: "{ name = \"crate\", box = [0.4, 0.4, 0.5], center = [2.5, 3.4] }",
        to: "{ name = \"crate\", cylinder = { radius = 0.9, height = 0.5 }, center = [3.85, 2.0] }",
        line_of: "base = { min = [3.5",
        contains: &["task.vertices[0] (r1).base", "inside obstacle 'crate'"],
    },
];

/// Errors found only once the whole initial state is assembled: they belong to `robot.initial`.
const INITIAL_CASES: &[Case] = &[
    Case {
        what: "initial state in collision",
        from: "center = [2.5, 3.4]",
        to: "center = [1.0, 2.0]",
        line_of: "initial = ",
        contains: &[
            "robot.initial:",
            "initial state is invalid",
            "link 'base_link' touches obstacle 'crate'",
        ],
    },
    Case {
        what: "initial base outside the world's bounds",
        from: "base = [1.0, 2.0, 0.0]",
        to: "base = [-5.0, 2.0, 0.0]",
        line_of: "initial = ",
        contains: &["robot.initial:", "[-5, 2] lies outside world.bounds"],
    },
    Case {
        what: "initial joint value out of limits",
        from: "right_arm = \"untuck\" }",
        to: "right_arm = \"untuck\", torso_lift_joint = 0.5 }",
        line_of: "initial = ",
        contains: &["robot.initial:", "torso_lift_joint"],
    },
];

/// Misspelt keys inside a vertex's group target: the message must name the misspelt key.
const TARGET_KEY_CASES: &[Case] = &[
    Case {
        what: "misspelt key in a joint target",
        from: "tolerance = 0.05",
        to: "tolerence = 0.05",
        line_of: "left_arm = { values",
        contains: &["tolerence"],
    },
    Case {
        what: "misspelt key in a base region",
        from: "max = [4.2, 2.5]",
        to: "maximum = [4.2, 2.5]",
        line_of: "base = { min",
        contains: &["maximum"],
    },
];

fn line_of(text: &str, needle: &str) -> usize {
    let at = text
        .find(needle)
        .unwrap_or_else(|| panic!("{needle:?} is not in the broken text"));
    text[..at].matches('\n').count() + 1
}

fn load(text: &str) -> Result<Problem, ProblemError> {
    Problem::from_toml_str(text, Path::new(FILE))
}

#[test]
fn have_solution_defaults_to_the_proposal_and_reads_any_chain() {
    use stamp_core::problem::HaveSolution;
    assert_eq!(
        load(BASE).unwrap().parameters.have_solution,
        HaveSolution::Proposal
    );
    let any = BASE.replace("seed = 3", "seed = 3\nhave_solution = \"any_chain\"");
    assert_eq!(
        load(&any).unwrap().parameters.have_solution,
        HaveSolution::AnyChain
    );
}

#[test]
fn the_collision_checker_defaults_to_exact_and_reads_spheres() {
    use stamp_core::CollisionChecker;
    let checker = |text: &str| load(text).unwrap().parameters.collision_checker;
    assert_eq!(checker(BASE), CollisionChecker::Exact);
    for c in CollisionChecker::ALL {
        let named = format!("seed = 3\ncollision_checker = \"{}\"", c.name());
        assert_eq!(checker(&BASE.replace("seed = 3", &named)), c);
    }
}

#[test]
fn reversed_task_edges_are_the_same_graph_declared_backwards() {
    let two = BASE
        .replace(
            "edges = [[\"ROOT\", \"r1\"]]",
            "edges = [[\"ROOT\", \"r0\"], [\"ROOT\", \"r1\"], [\"r0\", \"r1\"]]",
        )
        .replace(
            "[[task.vertices]]\nname = \"r1\"",
            "[[task.vertices]]\nname = \"r0\"\nbase = { min = [2.0, 1.5], max = [2.6, 2.5] }\n\n[[task.vertices]]\nname = \"r1\"",
        );
    let problem = load(&two).unwrap();
    let reversed = problem.with_task_edges_reversed();
    let names = |p: &Problem| -> Vec<(String, String)> {
        let g = &p.task;
        g.edges()
            .iter()
            .map(|e| {
                (
                    g.name(e.from).unwrap().to_string(),
                    g.name(e.to).unwrap().to_string(),
                )
            })
            .collect()
    };
    let mut forward = names(&problem);
    assert_eq!(forward.len(), 3);
    forward.reverse();
    assert_eq!(names(&reversed), forward);
    assert_eq!(reversed.task.vertex_names(), problem.task.vertex_names());
    assert_eq!(reversed.task.root(), problem.task.root());
    assert_eq!(reversed.task.goals(), problem.task.goals());
    assert_eq!(reversed.task.payloads(), problem.task.payloads());
    assert_eq!(reversed.parameters, problem.parameters);
}

#[test]
fn the_base_problem_is_valid() {
    let problem = load(BASE).expect("the base problem loads");
    assert_eq!(problem.name, "base");
    assert_eq!(problem.task.vertex_count(), 2);
    assert_eq!(problem.options.len(), 7);
}

fn check_cases(cases: &[Case]) {
    let mut failures = Vec::new();
    for case in cases {
        assert!(
            BASE.contains(case.from),
            "{}: {:?} is not in the base problem",
            case.what,
            case.from
        );
        let text = BASE.replacen(case.from, case.to, 1);
        let prefix = format!("{FILE}:{}:", line_of(&text, case.line_of));
        let result = std::panic::catch_unwind(|| load(&text));
        let message = match result {
            Err(_) => {
                failures.push(format!("{}: panicked", case.what));
                continue;
            }
            Ok(Ok(_)) => {
                failures.push(format!("{}: accepted", case.what));
                continue;
            }
            Ok(Err(e)) => {
                if !matches!(
                    e,
                    ProblemError::Syntax { .. } | ProblemError::Invalid { .. }
                ) {
                    failures.push(format!("{}: unexpected error kind {e:?}", case.what));
                }
                e.to_string()
            }
        };
        if !message.starts_with(&prefix) {
            failures.push(format!("{}: expected {prefix:?} in {message:?}", case.what));
        }
        for part in case.contains {
            if !message.contains(part) {
                failures.push(format!("{}: expected {part:?} in {message:?}", case.what));
            }
        }
        if message.contains('\n') {
            failures.push(format!(
                "{}: message is not one line: {message:?}",
                case.what
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Broken `[robot.limits]` tables, added after `[robot]`'s initial state.
const LIMITS_CASES: &[Case] = &[
    Case {
        what: "limits of a joint the robot lacks",
        from: "right_arm = \"untuck\" }\n",
        to: "right_arm = \"untuck\" }\n[robot.limits.joint_limits.elbow]\nhas_velocity_limits = true\nmax_velocity = 1.0\n",
        line_of: "[robot.limits.joint_limits.elbow]",
        contains: &["robot.limits.joint_limits.elbow:", "no joint"],
    },
    Case {
        what: "a flagged velocity without its value",
        from: "right_arm = \"untuck\" }\n",
        to: "right_arm = \"untuck\" }\n[robot.limits.joint_limits.l_elbow_flex_joint]\nhas_velocity_limits = true\n",
        line_of: "[robot.limits.joint_limits.l_elbow_flex_joint]",
        contains: &[
            "robot.limits.joint_limits.l_elbow_flex_joint.max_velocity:",
            "missing",
        ],
    },
    Case {
        what: "a negative acceleration",
        from: "right_arm = \"untuck\" }\n",
        to: "right_arm = \"untuck\" }\n[robot.limits.joint_limits.base_x]\nhas_acceleration_limits = true\nmax_acceleration = -2.0\n",
        line_of: "[robot.limits.joint_limits.base_x]",
        contains: &["robot.limits.joint_limits.base_x.max_acceleration:", "-2"],
    },
    Case {
        what: "a zero base speed",
        from: "right_arm = \"untuck\" }\n",
        to: "right_arm = \"untuck\" }\n[robot.limits]\nbase_linear_velocity = 0.0\n",
        line_of: "base_linear_velocity",
        contains: &["robot.limits.base_linear_velocity:", "positive"],
    },
    Case {
        what: "an unknown key of the limits",
        from: "right_arm = \"untuck\" }\n",
        to: "right_arm = \"untuck\" }\n[robot.limits]\nmax_speed = 1.0\n",
        line_of: "max_speed",
        contains: &["max_speed"],
    },
    Case {
        what: "a velocity that is not a number",
        from: "right_arm = \"untuck\" }\n",
        to: "right_arm = \"untuck\" }\n[robot.limits.joint_limits.base_y]\nhas_velocity_limits = true\nmax_velocity = \"fast\"\n",
        line_of: "max_velocity",
        contains: &["invalid type", "fast"],
    },
];

#[test]
fn broken_limits_tables_name_file_line_and_key() {
    check_cases(LIMITS_CASES);
}

#[test]
fn a_limits_table_is_read_as_joint_limits_yaml_is() {
    let text = BASE.replacen(
        "right_arm = \"untuck\" }\n",
        "right_arm = \"untuck\" }\n[robot.limits]\nbase_angular_velocity = 0.4\n\
         default_velocity_scaling_factor = 0.1\n\
         [robot.limits.joint_limits.l_elbow_flex_joint]\nhas_velocity_limits = true\n\
         max_velocity = 0.3\nhas_acceleration_limits = false\nmax_acceleration = 0\n\
         has_position_limits = true\n",
        1,
    );
    let problem = load(&text).expect("valid limits");
    let limits = &problem.limits;
    assert_eq!(limits.joints.velocity("l_elbow_flex_joint"), Some(0.3));
    assert_eq!(limits.joints.acceleration("l_elbow_flex_joint"), None);
    assert_eq!(
        (limits.base_linear_velocity, limits.base_angular_velocity),
        (None, Some(0.4))
    );
    assert_eq!(load(BASE).expect("valid").limits, Default::default());
}

#[test]
fn every_broken_variant_names_file_line_and_key() {
    check_cases(CASES);
}

#[test]
fn unreachable_regions_are_refused_naming_the_vertex() {
    check_cases(REGION_CASES);
}

/// Every file of `fixtures/tests/bad/` is refused with an error naming its file and a line, and
/// containing what its first line (`# expect: ...`) says.
#[test]
fn the_bad_fixtures_are_refused_with_file_and_line() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/tests/bad");
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).expect("fixtures/tests/bad is readable") {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        // Files without the line are regressions the fuzzer found that the xtask suite runs
        // through the command line; this test checks the messages of those with it.
        let Some(expect) = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
        else {
            continue;
        };
        let message = Problem::load(&path)
            .err()
            .unwrap_or_else(|| panic!("{}: accepted", path.display()))
            .to_string();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            message.contains(&format!("{name}:")) && message.contains(expect),
            "{name}: {message}"
        );
        seen += 1;
    }
    assert!(seen >= 3, "only {seen} bad fixtures");
}

#[test]
fn continuous_joints_of_the_initial_state_are_angles_in_the_half_open_circle() {
    let text = BASE.replacen(
        "base = [1.0, 2.0, 0.0], left_arm = \"untuck\"",
        "base = [1.0, 2.0, 7.0], left_arm = [0.4, 1.0, 0.0, -2.05, 1e9, -0.1, -3.5]",
        1,
    );
    let problem = load(&text).expect("any angle is a valid initial value");
    let value = |joint: &str| {
        let i = problem.robot.joint_index(joint).expect("a PR2 joint");
        problem.initial_state[i]
    };
    let pi = std::f64::consts::PI;
    assert_eq!(
        value("l_forearm_roll_joint"),
        stamp_core::region::angle_difference(1e9, 0.0)
    );
    assert!(value("l_forearm_roll_joint").abs() <= pi);
    assert!((value("l_wrist_roll_joint") - (2.0 * pi - 3.5)).abs() < 1e-12);
    assert!(
        (problem.initial_state[2] - (7.0 - 2.0 * pi)).abs() < 1e-12,
        "base heading"
    );
}

#[test]
fn initial_state_errors_name_the_line_of_robot_initial() {
    check_cases(INITIAL_CASES);
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/tests/no-such-problem.toml");
    let err = Problem::load(&path).expect_err("the file does not exist");
    assert!(matches!(err, ProblemError::Io { .. }), "{err:?}");
    let message = err.to_string();
    assert!(
        message.contains("no-such-problem.toml: cannot read"),
        "{message}"
    );
}

#[test]
fn invalid_errors_carry_the_key_and_line_as_fields() {
    let text = BASE.replacen("dt = 0.5", "dt = -0.5", 1);
    match load(&text) {
        Err(ProblemError::Invalid {
            path, line, key, ..
        }) => {
            assert_eq!(path, FILE);
            assert_eq!(line, line_of(&text, "dt = "));
            assert_eq!(key, "parameters.dt");
        }
        other => panic!("expected an Invalid error, got {other:?}"),
    }
}

#[test]
fn the_test_fixtures_load() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    for file in ["tests/minimal.toml", "motivating/problem.toml"] {
        let problem = Problem::load(&root.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(problem.initial_state.len(), problem.robot.variables().len());
    }
}

#[test]
fn misspelt_keys_in_vertex_targets_are_named() {
    check_cases(TARGET_KEY_CASES);
}

#[test]
fn a_file_past_the_size_limit_is_refused_before_it_is_read() {
    // Sparse: the file claims its size without the disk holding it.
    let path = std::env::temp_dir().join(format!("stamp-huge-problem-{}.toml", std::process::id()));
    let file = std::fs::File::create(&path).expect("temp file");
    file.set_len(stamp_core::problem::MAX_PROBLEM_BYTES + 1)
        .expect("sparse length");
    let err = Problem::load(&path).expect_err("too large");
    std::fs::remove_file(&path).ok();
    assert!(matches!(err, ProblemError::TooLarge { .. }), "{err:?}");
    assert!(
        err.to_string()
            .contains("more than a problem file may hold"),
        "{err}"
    );
}

/// The base problem on a ROS map written into `dir` as `map.yaml` (with `yaml`'s text) beside a
/// 5 × 4 PGM with one occupied pixel, the second of the second row from the top.
fn ros_map_problem(dir: &Path, yaml: &str) -> (String, std::path::PathBuf) {
    std::fs::write(dir.join("map.yaml"), yaml).expect("writes the YAML");
    let mut pixels = [254; 20];
    pixels[6] = 0;
    let pgm = [b"P5 5 4 255\n".as_slice(), &pixels].concat();
    std::fs::write(dir.join("map.pgm"), pgm).expect("writes the PGM");
    let text = BASE.replacen(
        "builder = \"uniform\"\nbounds = { min = [0.0, 0.0], max = [5.0, 4.0] }\nresolution = 0.1\nvalue = 0.8",
        "builder = \"ros_map\"\npath = \"map.yaml\"\noccupied_as_obstacles = true",
        1,
    );
    assert!(text.contains("ros_map"));
    (text, dir.join("problem.toml"))
}

const ROS_YAML: &str = "image: map.pgm\nresolution: 1.0\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n\
                        occupied_thresh: 0.65\nfree_thresh: 0.196\n";

#[test]
fn ros_map_errors_name_the_problem_line_the_yaml_and_its_key() {
    let dir = tempfile::tempdir().expect("temp dir");
    let without_image: String = ROS_YAML.lines().skip(1).map(|l| format!("{l}\n")).collect();
    let yaml_path = dir.path().join("map.yaml").display().to_string();
    for (yaml, says) in [
        (without_image, "image"),
        (
            ROS_YAML.replace("resolution: 1.0", "resolution: 0"),
            "resolution: must be a positive",
        ),
        (
            ROS_YAML.replace("0.65", "1.2"),
            "occupied_thresh: must lie in [0, 1]",
        ),
        (
            ROS_YAML.replace("0.196", "0.7"),
            "free_thresh: must be below occupied_thresh",
        ),
        (
            ROS_YAML.replace("0.0, 0.0, 0.0", "0.0, 0.0, 1.57"),
            "origin: yaw 1.57 is not supported",
        ),
        (ROS_YAML.replace("map.pgm", "missing.pgm"), "missing.pgm"),
    ] {
        let (text, path) = ros_map_problem(dir.path(), &yaml);
        let err = Problem::from_toml_str(&text, &path).expect_err(says);
        let message = err.to_string();
        let line = line_of(&text, "[uncertainty.map]");
        assert!(
            message.contains(&format!("problem.toml:{line}: uncertainty.map: ")),
            "{message}"
        );
        assert!(
            message.contains(&yaml_path) || says == "missing.pgm",
            "{message}"
        );
        assert!(message.contains(says), "{message}");
    }
}

#[test]
fn a_ros_maps_occupied_cells_are_obstacles_the_start_may_not_touch() {
    let dir = tempfile::tempdir().expect("temp dir");
    // The occupied cell covers x 1–2 m, y 2–3 m: the base at (1, 2) stands on its corner.
    let (text, path) = ros_map_problem(dir.path(), ROS_YAML);
    let err = Problem::from_toml_str(&text, &path).expect_err("starts in the map's wall");
    assert!(err.to_string().contains("touches obstacle 'map0'"), "{err}");
    // Without occupied_as_obstacles the same map only rates the ground.
    let text = text.replacen("occupied_as_obstacles = true", "", 1);
    let problem = Problem::from_toml_str(&text, &path).expect("loads");
    assert_eq!(problem.obstacles.len(), 2);
    assert!((problem.map.value_at(1.5, 2.5).get() - 0.1).abs() < 1e-12);
    assert_eq!(problem.map.value_at(0.5, 2.5).get(), 1.0);
}
