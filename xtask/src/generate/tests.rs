//! Tests of the whole command: determinism, loading, collision-free targets, safe writing.

use super::*;
use crate::generate::arms::{ArmPose, Arms, LAYER_POSES, Side, TRAVEL, WORK};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use stamp_core::region::GroupConstraint;

fn args(family: Family, count: u32, seed: u64, out: &Path) -> GenerateArgs {
    GenerateArgs {
        family,
        count,
        seed,
        out: out.to_path_buf(),
        rooms: None,
        depth: None,
        width: None,
    }
}

fn request(family: Family, count: u32, seed: u64) -> Request {
    resolve(&args(family, count, seed, Path::new("out"))).unwrap()
}

#[test]
fn the_same_seed_gives_the_same_text() {
    for family in [Family::Office, Family::Layers] {
        let a = render_all(&request(family, 3, 5)).unwrap();
        let b = render_all(&request(family, 3, 5)).unwrap();
        assert_eq!(a, b);
        assert_ne!(a[0].1, a[1].1, "different seeds give different problems");
        assert_eq!(
            a[1].0,
            Path::new("out").join(format!("{}-0002.toml", family.name()))
        );
    }
}

#[test]
fn a_problem_alone_equals_its_place_in_a_run() {
    let run = render_all(&request(Family::Office, 3, 10)).unwrap();
    let alone = render_all(&request(Family::Office, 1, 12)).unwrap();
    let body = |text: &str| {
        let start = text.find("\ndescription").unwrap();
        text[start..].to_string()
    };
    assert_eq!(body(&run[2].1), body(&alone[0].1));
}

#[test]
fn generated_problems_load() {
    // render_all loads every problem before returning it.
    render_all(&request(Family::Office, 16, 1)).unwrap();
    render_all(&request(Family::Layers, 6, 1)).unwrap();
    let mut big = request(Family::Layers, 1, 3);
    big.options = FamilyOptions::Layers(LayersOptions {
        depth: 30,
        width: 8,
    });
    let files = render_all(&big).unwrap();
    assert!(
        files[0]
            .1
            .contains("30 layers x 8 vertices, 1872 task edges")
    );
}

#[test]
fn headers_say_how_the_file_was_made() {
    let files = render_all(&request(Family::Layers, 2, 7)).unwrap();
    let text = &files[1].1;
    assert!(text.starts_with(output::MARKER), "{text}");
    for want in [
        "# command: cargo xtask generate --family layers --count 2 --seed 7 --out out --depth 4 --width 3\n",
        "# family: layers; problem 2 of 2; seed 8\n",
        "# this problem alone: cargo xtask generate --family layers --count 1 --seed 8",
    ] {
        assert!(text.contains(want), "missing {want:?} in\n{text}");
    }
}

/// A one-vertex problem whose initial arms are `arms`: it loads only if they are collision-free.
fn holdable(arms: Arms) -> bool {
    let text = format!(
        "format = 1\n[world]\nbounds = {{ x = [0.0, 6.0], y = [0.0, 6.0] }}\n\
         [uncertainty.map]\nbuilder = \"uniform\"\nbounds = {{ min = [0.0, 0.0], max = [6.0, 6.0] }}\n\
         resolution = 1.0\n[robot]\ninitial = {{ base = [3.0, 3.0, 0.0], left_arm = {}, right_arm = {} }}\n\
         [task]\nroot = \"ROOT\"\ngoals = [\"G\"]\nedges = [[\"ROOT\", \"G\"]]\n\
         [[task.vertices]]\nname = \"G\"\nbase = {{ min = [2.0, 2.0], max = [4.0, 4.0] }}\n",
        arms.left.initial_toml(Side::Left),
        arms.right.initial_toml(Side::Right)
    );
    stamp_core::Problem::from_toml_str(&text, Path::new("arms.toml")).is_ok()
}

#[test]
fn every_pose_pair_used_can_be_held() {
    let layer_pairs = LAYER_POSES
        .iter()
        .flat_map(|&left| LAYER_POSES.iter().map(move |&right| Arms { left, right }));
    let pairs = TRAVEL
        .iter()
        .map(|(a, _)| *a)
        .chain(WORK)
        .chain(layer_pairs);
    for arms in pairs.filter(|a| a.left != ArmPose::TuckLoose) {
        assert!(holdable(arms), "{}", arms.words());
    }
    // The loose tuck exists because the exact tuck is in the right arm's way.
    for pair in WORK.iter().filter(|a| a.left == ArmPose::TuckLoose) {
        assert!(!holdable(*pair), "{}", pair.words());
    }
}

/// For each vertex of `text` other than ROOT: how many of `samples` states of its Q(v)
/// (anywhere in the base region, any heading) are collision-free, first with the arms exactly
/// at their targets, then anywhere within the targets' tolerances.
fn valid_targets(text: &str, samples: usize) -> Vec<(String, usize, usize)> {
    let problem = stamp_core::Problem::from_toml_str(text, Path::new("p.toml")).unwrap();
    let moving: Vec<usize> = (0..problem.layouts.len()).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let root = problem.task.root();
    let names = problem.task.vertex_names();
    let mut counts = Vec::new();
    for (v, id) in problem.task.vertex_ids().enumerate() {
        if id == root {
            continue;
        }
        let region = &problem.task.payloads()[v];
        let mut valid = [0, 0];
        for _ in 0..samples {
            let mut state = problem.initial_state.clone();
            assert!(region.sample_into(&problem.layouts, &moving, &mut rng, &mut state));
            valid[1] += usize::from(problem.robot.is_state_valid(&state, &problem.scene));
            for (layout, constraint) in problem.layouts.iter().zip(&region.constraints) {
                if let Some(GroupConstraint::Joints(target)) = constraint {
                    for (&i, &value) in layout.variables.iter().zip(&target.values) {
                        state[i] = value;
                    }
                }
            }
            valid[0] += usize::from(problem.robot.is_state_valid(&state, &problem.scene));
        }
        counts.push((names[v].clone(), valid[0], valid[1]));
    }
    counts
}

#[test]
fn every_target_is_collision_free_anywhere_in_its_region() {
    let office = render_all(&request(Family::Office, 6, 100)).unwrap();
    let layers = render_all(&request(Family::Layers, 2, 100)).unwrap();
    let samples = 60;
    for (path, text) in office.iter().chain(&layers) {
        for (name, exact, within) in valid_targets(text, samples) {
            let here = format!("{}: {name}: {exact} exact, {within} within", path.display());
            let [left, right] = arm_lines(text, &name);
            if left.contains("tolerance = 0.15") {
                // Meant to be blocked at the exact tuck, and partly free within the tolerance.
                assert!(exact == 0 && within > 0, "{here}");
            } else if left.contains("\"tuck\"") || right.contains("\"tuck\"") {
                // The SRDF's tucked arms lie a few millimetres from the other arm, so some
                // states within the tolerance touch (for tuck/tuck most of them); the goal
                // sampler draws again.
                assert!(exact == samples && within >= samples / 20, "{here}");
            } else {
                assert!(exact == samples && within == samples, "{here}");
            }
        }
    }
}

/// The `left_arm = …` and `right_arm = …` lines of vertex `name` in `text`.
fn arm_lines(text: &str, name: &str) -> [String; 2] {
    let block = text
        .split(&format!("name = \"{name}\"\n"))
        .nth(1)
        .unwrap_or("");
    let line = |key: &str| {
        let found = block.lines().find(|l| l.starts_with(key));
        found.unwrap_or_default().to_string()
    };
    [line("left_arm"), line("right_arm")]
}

#[test]
fn foreign_files_are_never_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("new/office");
    run(&args(Family::Office, 2, 1, &out)).unwrap();
    let ours = std::fs::read_to_string(out.join("office-0001.toml")).unwrap();
    run(&args(Family::Office, 2, 1, &out)).unwrap();
    assert_eq!(
        std::fs::read_to_string(out.join("office-0001.toml")).unwrap(),
        ours
    );

    std::fs::write(out.join("office-0002.toml"), "format = 1\n").unwrap();
    std::fs::remove_file(out.join("office-0001.toml")).unwrap();
    let err = run(&args(Family::Office, 2, 1, &out)).unwrap_err();
    assert!(matches!(err, GenerateError::Foreign { .. }), "{err}");
    assert_eq!(err.exit_code(), 2);
    assert!(err.to_string().contains("office-0002.toml"), "{err}");
    assert_eq!(
        std::fs::read_to_string(out.join("office-0002.toml")).unwrap(),
        "format = 1\n"
    );
    assert!(
        !out.join("office-0001.toml").exists(),
        "nothing is written after a refusal"
    );
}

#[test]
fn bad_options_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("file");
    std::fs::write(&file, "x").unwrap();
    let base = args(Family::Layers, 1, 1, dir.path());
    let cases = [
        GenerateArgs {
            rooms: Some(3),
            ..base.clone()
        },
        GenerateArgs {
            depth: Some(0),
            ..base.clone()
        },
        GenerateArgs {
            width: Some(51),
            ..base.clone()
        },
        GenerateArgs {
            family: Family::Office,
            depth: Some(3),
            ..base.clone()
        },
        GenerateArgs {
            family: Family::Office,
            rooms: Some(1),
            ..base.clone()
        },
        GenerateArgs {
            seed: u64::MAX,
            count: 2,
            ..base.clone()
        },
        GenerateArgs {
            out: file.clone(),
            ..base.clone()
        },
    ];
    for case in cases {
        let err = run(&case).unwrap_err();
        assert_eq!(err.exit_code(), 2, "{case:?}: {err}");
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
}

#[test]
fn shell_words_are_quoted_when_needed() {
    assert_eq!(shell_word("target/gen-1"), "target/gen-1");
    assert_eq!(shell_word("my dir"), "'my dir'");
    assert_eq!(shell_word("it's"), "'it'\\''s'");
}
