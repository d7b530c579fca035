//! Collision checks on the project's PR2 against brute-force references, subsets against full
//! checks, meshes, pair skipping; and the real PR2 when its description is found.

use super::checks::boxes_apart;
use super::*;
use crate::mesh::binary_stl_bytes;
use crate::model::MissingMesh;
use collision::CollisionScene;
use collision::Obstacle;
use collision::convert::pose_from_isometry;
use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose, Vector};
use parry3d::query;

fn pr2_tucked() -> (RobotModel, Vec<f64>) {
    let model = RobotModel::pr2();
    let mut state = model.default_state();
    model
        .apply_named_pose(&mut state, "left_arm", "tuck")
        .expect("pose");
    model
        .apply_named_pose(&mut state, "right_arm", "tuck")
        .expect("pose");
    (model, state)
}

#[test]
fn named_poses_and_default_state_are_free_of_self_collision() {
    let (model, tucked) = pr2_tucked();
    assert_eq!(model.first_self_collision(&model.default_state()), None);
    assert_eq!(model.first_self_collision(&tucked), None);
    for pose in model.named_poses() {
        let mut state = model.default_state();
        model
            .apply_named_pose(&mut state, &pose.group, &pose.name)
            .expect("pose");
        assert!(
            !model.in_self_collision(&state),
            "{} {}",
            pose.group,
            pose.name
        );
    }
}

#[test]
fn arm_folded_into_the_base_is_in_self_collision() {
    let model = RobotModel::pr2();
    let mut state = model.default_state();
    // Shoulder lift fully down and elbow folded back: the forearm reaches the base box.
    state[model.joint_index("r_shoulder_lift_joint").expect("joint")] = 1.3963;
    state[model.joint_index("r_elbow_flex_joint").expect("joint")] = -0.2;
    assert!(model.in_self_collision(&state));
    assert!(
        model
            .first_self_collision(&state)
            .is_some_and(|(a, _)| a == "base_link")
    );
}

#[test]
fn scene_collisions_follow_the_base_and_the_arm() {
    let (model, tucked) = pr2_tucked();
    let desk = CollisionScene::new(vec![Obstacle::axis_aligned_box(
        "desk",
        [1.2, 0.0, 0.4],
        [0.3, 0.5, 0.4],
    )])
    .expect("scene");
    assert!(model.is_state_valid(&tucked, &desk));
    let mut driven = tucked.clone();
    driven[0] = 0.9;
    assert!(
        model.in_collision_with_scene(&driven, &desk),
        "base driven into the desk"
    );
    assert!(!model.is_state_valid(&driven, &desk));
    // Arm straight out at shoulder height (0.79 m) passes over the 0.8 m desk? No: it is lower.
    let mut reaching = model.default_state();
    reaching[0] = 0.2;
    assert!(
        model.in_collision_with_scene(&reaching, &desk),
        "extended arms reach the desk"
    );
    reaching[model.joint_index("torso_lift_joint").expect("joint")] = 0.33;
    assert!(
        !model.in_collision_with_scene(&reaching, &desk),
        "raised torso clears the desk"
    );
}

#[test]
fn malformed_states_are_never_valid() {
    let model = RobotModel::pr2();
    let scene = CollisionScene::new(Vec::new()).expect("empty scene");
    assert!(model.is_state_valid(&model.default_state(), &scene));
    assert!(!model.is_state_valid(&[0.0; 3], &scene));
    assert!(model.in_self_collision(&[0.0; 3]));
    let mut state = model.default_state();
    state[5] = f64::NAN;
    assert!(model.in_collision_with_scene(&state, &scene));
    state[5] = 10.0;
    assert!(!model.is_state_valid(&state, &scene), "out of limits");
}

/// The checks as they were before any bound: every shape posed, every checked pair and
/// every shape against the scene through parry, nothing skipped.
fn reference_valid(model: &RobotModel, state: &[f64], scene: &CollisionScene) -> bool {
    reference_check(model, state, scene, false)
}

/// [`reference_valid`]; with `confirmed`, a contact parry reports counts only when parry's
/// distance confirms it (GJK reports contacts between convex hulls a few mm apart).
fn reference_check(
    model: &RobotModel,
    state: &[f64],
    scene: &CollisionScene,
    confirmed: bool,
) -> bool {
    if model.check_state(state).is_err() {
        return false;
    }
    let mut poses = LinkPoses::new(model);
    model.fk(state, &mut poses).expect("fk");
    let c = model.collision();
    let posed: Vec<Pose> = c
        .shapes
        .iter()
        .map(|s| pose_from_isometry(&(poses.poses()[s.link] * s.offset)))
        .collect();
    let scene_hit = c.shapes.iter().zip(&posed).any(|(s, p)| {
        scene.intersects(s.shape.as_ref(), p)
            && (!confirmed || scene.distance(s.shape.as_ref(), p) <= 1e-5)
    });
    let self_hit = c.pairs.iter().any(|&(a, b)| {
        let (a0, a1) = c.link_shapes[a];
        let (b0, b1) = c.link_shapes[b];
        (a0..a1).any(|sa| {
            (b0..b1).any(|sb| {
                query::intersection_test(
                    &posed[sa],
                    c.shapes[sa].shape.as_ref(),
                    &posed[sb],
                    c.shapes[sb].shape.as_ref(),
                )
                .map_or(true, |r| r.intersecting)
                    && (!confirmed
                        || query::distance(
                            &posed[sa],
                            c.shapes[sa].shape.as_ref(),
                            &posed[sb],
                            c.shapes[sb].shape.as_ref(),
                        )
                        .map_or(true, |d| d.distance <= 1e-5))
            })
        })
    });
    !scene_hit && !self_hit
}

/// Furniture around the origin, close enough for arms and base to reach.
fn cluttered() -> CollisionScene {
    CollisionScene::new(vec![
        Obstacle::axis_aligned_box("desk", [0.9, 0.0, 0.36], [0.3, 0.6, 0.36]),
        Obstacle::axis_aligned_box("shelf", [0.0, -0.95, 0.9], [0.5, 0.15, 0.9]),
        Obstacle::axis_aligned_box("wall", [-1.1, 0.0, 1.0], [0.05, 2.0, 1.0]),
        Obstacle {
            name: "pillar".into(),
            shape: collision::ObstacleShape::Cylinder {
                radius: 0.15,
                half_height: 1.2,
            },
            pose: Isometry3::translation(0.2, 0.9, 1.2),
        },
    ])
    .expect("scene")
}

/// A state from fractions in [0, 1): limits spanned, unbounded joints in [-π, π), the base
/// within 0.5 m of the origin.
fn state_from(model: &RobotModel, fractions: &[f64]) -> Vec<f64> {
    use std::f64::consts::PI;
    model
        .variables()
        .iter()
        .zip(fractions.iter().cycle())
        .enumerate()
        .map(|(i, (variable, &f))| match (i, variable.bounds) {
            (0 | 1, _) => f - 0.5,
            (_, Some(b)) => b.lower + f * (b.upper - b.lower),
            (_, None) => -PI + 2.0 * PI * f,
        })
        .collect()
}

/// The planning options (every non-empty set of base, left arm, right arm) and two more
/// subsets: the torso with the head, and the left arm with the torso.
fn subsets(model: &RobotModel) -> Vec<Vec<usize>> {
    let group = |name: &str| model.group(name).expect("group").variables.clone();
    let planning = [group("base"), group("left_arm"), group("right_arm")];
    let mut out: Vec<Vec<usize>> = (1..8u32)
        .map(|mask| {
            (0..3)
                .filter(|g| mask & (1 << g) != 0)
                .flat_map(|g| planning[g].clone())
                .collect()
        })
        .collect();
    let torso = model.joint_index("torso_lift_joint").expect("torso");
    let head = model.joint_index("head_pan_joint").expect("head");
    out.push(vec![torso, head]);
    out.push([group("left_arm"), vec![torso]].concat());
    out
}

/// Outcome counts of [`check_subset_against_full`].
#[derive(Debug, Default)]
struct Agreement {
    valid_starts: usize,
    valid_targets: usize,
    invalid_targets: usize,
}

/// From `start`, moves the subset's variables to each of `targets` (fractions); asserts that
/// the full check equals the unbounded reference everywhere and, when the start is valid,
/// that the subset check equals the full check.
///
/// With `exact` false (meshes, where GJK reports contacts between hulls that are apart), the
/// full check need only lie between the reference and the confirmed reference, and the
/// subset may accept where the full check's only contacts are such unconfirmed ones.
fn check_subset_against_full(
    model: &RobotModel,
    scene: &CollisionScene,
    variables: &[usize],
    start: &[f64],
    targets: &[Vec<f64>],
    tally: &mut Agreement,
    exact: bool,
) -> Result<(), String> {
    let agrees = |full: bool, state: &[f64]| {
        if exact {
            full == reference_valid(model, state, scene)
        } else {
            (!full || reference_check(model, state, scene, true))
                && (full || !reference_valid(model, state, scene))
        }
    };
    let subset = model.collision_subset(variables);
    let mut full_workspace = model.collision_workspace();
    let mut subset_workspace = model.collision_workspace();
    let start_valid = model.is_state_valid_with(start, scene, &mut full_workspace);
    if !agrees(start_valid, start) {
        return Err(format!(
            "full check differs from the reference at {start:?}"
        ));
    }
    if !start_valid {
        return Ok(());
    }
    tally.valid_starts += 1;
    // Planners check their start first; the workspace then follows the targets.
    if !model.is_state_valid_subset(start, scene, &subset, &mut subset_workspace) {
        return Err(format!("subset rejects the valid start {start:?}"));
    }
    for target in targets {
        let drawn = state_from(model, target);
        let mut state = start.to_vec();
        for &v in variables {
            state[v] = drawn[v];
        }
        let full = model.is_state_valid_with(&state, scene, &mut full_workspace);
        if !agrees(full, &state) {
            return Err(format!(
                "full check differs from the reference at {state:?}"
            ));
        }
        let partial = model.is_state_valid_subset(&state, scene, &subset, &mut subset_workspace);
        let excused = !exact && partial && reference_check(model, &state, scene, true);
        if partial != full && !excused {
            return Err(format!(
                "subset {variables:?} says {partial}, full says {full} at {state:?}"
            ));
        }
        if full {
            tally.valid_targets += 1;
        } else {
            tally.invalid_targets += 1;
        }
    }
    Ok(())
}

#[test]
fn base_subset_keeps_no_pair_and_arm_subsets_only_pairs_across_their_joints() {
    let model = RobotModel::pr2();
    let group = |name: &str| model.group(name).expect("group").variables.clone();
    let base = model.collision_subset(&group("base"));
    assert!(base.checked_pairs().is_empty());
    assert_eq!(base.scene_links(), model.collision().geometry_links);
    let name = |l: usize| model.links()[l].name.as_str();
    for (arm, prefix, other) in [("left_arm", "l_", "r_"), ("right_arm", "r_", "l_")] {
        let subset = model.collision_subset(&group(arm));
        assert!(!subset.checked_pairs().is_empty());
        for &(a, b) in subset.checked_pairs() {
            assert!(
                name(a).starts_with(prefix) || name(b).starts_with(prefix),
                "{} {}",
                name(a),
                name(b)
            );
        }
        // Every checked pair touching the arm and no other is kept.
        let touching: Vec<(usize, usize)> = model
            .collision()
            .checked_pairs()
            .iter()
            .copied()
            .filter(|&(a, b)| {
                let ours = |l| name(l).starts_with(prefix);
                ours(a) != ours(b)
            })
            .collect();
        assert!(touching.iter().all(|p| subset.checked_pairs().contains(p)));
        assert!(
            subset
                .checked_pairs()
                .iter()
                .all(|&(a, b)| !(name(a).starts_with(other) && name(b).starts_with(other)))
        );
        // Adding the base adds no pair: it moves the whole robot rigidly.
        let with_base = model.collision_subset(&[group("base"), group(arm)].concat());
        assert_eq!(with_base.checked_pairs(), subset.checked_pairs());
        assert_eq!(with_base.scene_links(), base.scene_links());
    }
    // A wrist joint only separates the hand from the rest.
    let wrist = model.joint_index("l_wrist_roll_joint").expect("joint");
    let subset = model.collision_subset(&[wrist]);
    assert!(subset.checked_pairs().iter().all(|&(a, b)| {
        [name(a), name(b)].contains(&"l_wrist_roll_link")
            || [name(a), name(b)].contains(&"l_gripper_palm_link")
    }));
}

/// [`check_subset_against_full`] over `rounds` fixed pseudo-random starts (`spread` of the
/// way from the default state to a random one), 8 random targets each, cycling through
/// [`subsets`].
fn fixed_sample(
    model: &RobotModel,
    scene: &CollisionScene,
    rounds: usize,
    spread: f64,
    exact: bool,
) -> Agreement {
    let subsets = subsets(model);
    // splitmix64: a fixed stream, no dependency.
    let mut seed = 0x5eed_u64;
    let mut next = move || {
        seed = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let dim = model.state_dim();
    let mut tally = Agreement::default();
    for round in 0..rounds {
        let drawn = state_from(model, &(0..dim).map(|_| next()).collect::<Vec<_>>());
        // Starts between the default state and the drawn one, by `spread`.
        let start: Vec<f64> = model
            .default_state()
            .iter()
            .zip(&drawn)
            .map(|(d, r)| d + spread * (r - d))
            .collect();
        let targets: Vec<Vec<f64>> = (0..8).map(|_| (0..dim).map(|_| next()).collect()).collect();
        let variables = &subsets[round % subsets.len()];
        check_subset_against_full(model, scene, variables, &start, &targets, &mut tally, exact)
            .unwrap_or_else(|e| panic!("{e}"));
    }
    tally
}

#[test]
fn subset_and_full_checks_agree_with_the_reference_on_a_fixed_sample() {
    let tally = fixed_sample(&RobotModel::pr2(), &cluttered(), 400, 1.0, true);
    // Not vacuous: many valid starts, and targets of both kinds.
    assert!(tally.valid_starts > 40, "{tally:?}");
    assert!(tally.valid_targets > 100, "{tally:?}");
    assert!(tally.invalid_targets > 100, "{tally:?}");
}

#[path = "../../tests/support/real_pr2.rs"]
mod real_pr2;

#[test]
fn real_pr2_subset_and_full_checks_agree_with_the_reference() {
    // The real description (convex hulls of its meshes), when it is found.
    let Some(package) =
        real_pr2::real_pr2_package("real_pr2_subset_and_full_checks_agree_with_the_reference")
    else {
        return;
    };
    let real = real_pr2::load_real_pr2(&package);
    // Random states of the real arms mostly collide (fingers, grippers): start nearer the
    // default state.
    let tally = fixed_sample(&real, &cluttered(), 300, 0.3, false);
    assert!(tally.valid_starts >= 5, "{tally:?}");
    assert!(tally.valid_targets >= 10, "{tally:?}");
    assert!(tally.invalid_targets >= 10, "{tally:?}");
    let base = real.collision_subset(&real.group("base").expect("base").variables);
    assert!(base.checked_pairs().is_empty());
}

proptest::proptest! {
    #[test]
    fn subset_validity_equals_full_validity_when_the_held_part_is_valid(
        start in proptest::collection::vec(0.0f64..1.0, 20),
        targets in proptest::collection::vec(proptest::collection::vec(0.0f64..1.0, 20), 1..6),
        which in 0usize..9,
    ) {
        let model = RobotModel::pr2();
        let scene = cluttered();
        let subsets = subsets(&model);
        let start = state_from(&model, &start);
        let mut tally = Agreement::default();
        let outcome = check_subset_against_full(
            &model, &scene, &subsets[which % subsets.len()], &start, &targets, &mut tally, true,
        );
        proptest::prop_assert!(outcome.is_ok(), "{:?}", outcome);
    }
}

proptest::proptest! {
    #[test]
    fn boxes_proven_apart_never_touch(
        half_a in proptest::array::uniform3(0.01f32..0.5),
        half_b in proptest::array::uniform3(0.01f32..0.5),
        centre_b in proptest::array::uniform3(-1.0f32..1.0),
        turn_a in proptest::array::uniform3(-3.2f32..3.2),
        turn_b in proptest::array::uniform3(-3.2f32..3.2),
    ) {
        use parry3d::math::Rotation;
        use parry3d::shape::Cuboid;
        let (a, b) = (Cuboid::new(Vector::from(half_a)), Cuboid::new(Vector::from(half_b)));
        let pa = Pose::from_parts(Vector::ZERO, Rotation::from_scaled_axis(Vector::from(turn_a)));
        let pb = Pose::from_parts(Vector::from(centre_b), Rotation::from_scaled_axis(Vector::from(turn_b)));
        let touching = query::intersection_test(&pa, &a, &pb, &b).map_or(true, |r| r.intersecting);
        let local = |c: &Cuboid| Aabb::from_half_extents(Vector::ZERO, c.half_extents);
        let apart = boxes_apart(&local(&a), &pa, &local(&b), &pb);
        proptest::prop_assert!(!(apart && touching));
        // The test is exact for boxes up to the margin: well-separated boxes are proven apart.
        let grown = (Cuboid::new(a.half_extents + 0.01), Cuboid::new(b.half_extents + 0.01));
        let near = query::intersection_test(&pa, &grown.0, &pb, &grown.1).map_or(true, |r| r.intersecting);
        proptest::prop_assert!(near || apart);
    }
}

#[test]
fn one_workspace_serves_mixed_checks_and_foreign_subsets_are_invalid() {
    let model = RobotModel::pr2();
    let scene = cluttered();
    let subsets = subsets(&model);
    let mut shared = model.collision_workspace();
    let mut seed = 7u64;
    let mut next = move || {
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for round in 0..300 {
        let fractions: Vec<f64> = (0..model.state_dim()).map(|_| next()).collect();
        let state = state_from(&model, &fractions);
        let subset = model.collision_subset(&subsets[round % subsets.len()]);
        // The shared workspace, used by every kind of check in turn, answers as fresh ones.
        assert_eq!(
            model.is_state_valid_with(&state, &scene, &mut shared),
            model.is_state_valid(&state, &scene)
        );
        assert_eq!(
            model.is_state_valid_subset(&state, &scene, &subset, &mut shared),
            model.is_state_valid_subset(&state, &scene, &subset, &mut model.collision_workspace())
        );
        assert_eq!(
            model.in_self_collision_with(&state, &mut shared),
            model.in_self_collision(&state)
        );
    }
    let other = RobotModel::from_urdf_str(
        r#"<robot name="o"><link name="a"><collision><geometry><sphere radius="0.1"/></geometry></collision></link></robot>"#,
        None,
        &LoadOptions::default(),
    )
    .expect("loads");
    let foreign = model.collision_subset(&[0, 1, 2]);
    let empty = CollisionScene::new(Vec::new()).expect("scene");
    assert!(!other.is_state_valid_subset(
        &other.default_state(),
        &empty,
        &foreign,
        &mut model.collision_workspace()
    ));
    // A workspace of another model is rebuilt rather than misread.
    assert!(other.is_state_valid_subset(
        &other.default_state(),
        &empty,
        &other.collision_subset(&[0]),
        &mut model.collision_workspace()
    ));
}

#[test]
fn contact_is_found_at_the_same_step_with_and_without_bounds() {
    // Drive the base and swing an arm towards obstacles in 0.1 mm steps: the first colliding
    // step must be the reference's, so no bound hides a contact.
    let (model, mut state) = pr2_tucked();
    let scene = cluttered();
    let mut workspace = model.collision_workspace();
    let base = model.collision_subset(&model.group("base").expect("base").variables);
    let mut subset_workspace = model.collision_workspace();
    let mut switches = 0;
    let mut last = true;
    for step in 0..6000 {
        state[0] = 0.1 + f64::from(step) * 1e-4;
        let full = model.is_state_valid_with(&state, &scene, &mut workspace);
        assert_eq!(full, reference_valid(&model, &state, &scene), "step {step}");
        let partial = model.is_state_valid_subset(&state, &scene, &base, &mut subset_workspace);
        assert_eq!(partial, full, "step {step}");
        switches += usize::from(full != last);
        last = full;
    }
    assert_eq!(switches, 1, "the base reaches the desk once");
    let pan = model.joint_index("r_shoulder_pan_joint").expect("joint");
    let arm = model.collision_subset(&model.group("right_arm").expect("arm").variables);
    let mut state = model.default_state();
    state[1] = -0.2;
    let mut switches = 0;
    let mut last = true;
    for step in 0..5000 {
        state[pan] = -2.1 + f64::from(step) * 4e-4;
        let full = model.is_state_valid_with(&state, &scene, &mut workspace);
        assert_eq!(full, reference_valid(&model, &state, &scene), "step {step}");
        let partial = model.is_state_valid_subset(&state, &scene, &arm, &mut subset_workspace);
        assert_eq!(partial, full, "step {step}");
        switches += usize::from(full != last);
        last = full;
    }
    assert!(switches >= 1, "the arm sweeps into the shelf");
}

#[test]
fn subset_check_agrees_with_the_full_check_for_arm_motions() {
    let model = RobotModel::pr2();
    let scene = CollisionScene::new(vec![Obstacle::axis_aligned_box(
        "shelf",
        [0.8, -0.5, 0.8],
        [0.1, 0.3, 0.8],
    )])
    .expect("scene");
    let arm = model.group("right_arm").expect("arm").variables.clone();
    let subset = model.collision_subset(&arm);
    assert!(
        subset
            .moved_links
            .iter()
            .all(|&l| model.links()[l].name.starts_with("r_"))
    );
    let mut workspace = model.collision_workspace();
    let mut full_workspace = model.collision_workspace();
    let mut state = model.default_state();
    model
        .apply_named_pose(&mut state, "left_arm", "tuck")
        .expect("pose");
    let mut disagreements = 0;
    for step in 0..40 {
        let t = f64::from(step) / 40.0;
        state[arm[0]] = -2.0 + 2.6 * t;
        state[arm[1]] = -0.4 + 1.7 * t;
        state[arm[3]] = -2.2 * t;
        let full = model.is_state_valid_with(&state, &scene, &mut full_workspace);
        let partial = model.is_state_valid_subset(&state, &scene, &subset, &mut workspace);
        disagreements += usize::from(full != partial);
    }
    assert_eq!(disagreements, 0);
}

fn cube_triangles(half: f32) -> Vec<[[f32; 3]; 3]> {
    let corner = |i: usize| {
        [
            if i & 1 == 0 { -half } else { half },
            if i & 2 == 0 { -half } else { half },
            if i & 4 == 0 { -half } else { half },
        ]
    };
    // Triangle fan over all corner triples is enough for a convex hull.
    let mut triangles = Vec::new();
    for a in 0..8 {
        triangles.push([corner(a), corner((a + 1) % 8), corner((a + 3) % 8)]);
    }
    triangles
}

fn mesh_urdf(uri: &str) -> String {
    format!(
        r#"<robot name="m"><link name="base"/><link name="body"><collision><origin xyz="0 0 1"/>
<geometry><mesh filename="{uri}" scale="2 2 2"/></geometry></collision></link>
<joint name="j" type="fixed"><parent link="base"/><child link="body"/></joint></robot>"#
    )
}

#[test]
fn stl_meshes_become_convex_hulls_through_package_paths() {
    let dir = tempfile::tempdir().expect("tempdir");
    let package = dir.path().join("my_robot");
    std::fs::create_dir_all(package.join("meshes")).expect("mkdir");
    std::fs::write(
        package.join("meshes/cube.stl"),
        binary_stl_bytes(&cube_triangles(0.1)),
    )
    .expect("write");
    let options = LoadOptions {
        package_paths: vec![dir.path().to_path_buf()],
        ..LoadOptions::default()
    };
    let model = RobotModel::from_urdf_str(
        &mesh_urdf("package://my_robot/meshes/cube.stl"),
        None,
        &options,
    )
    .expect("mesh loads");
    let shapes = model.collision().shapes();
    assert_eq!(shapes.len(), 1);
    assert_eq!(shapes[0].kind, ShapeKind::ConvexMesh);
    // Scaled by 2: a 0.4 m cube centred 1 m up.
    let hit = CollisionScene::new(vec![Obstacle::axis_aligned_box(
        "o",
        [0.0, 0.0, 1.15],
        [0.05, 0.05, 0.05],
    )])
    .expect("scene");
    let miss = CollisionScene::new(vec![Obstacle::axis_aligned_box(
        "o",
        [0.0, 0.0, 1.3],
        [0.05, 0.05, 0.05],
    )])
    .expect("scene");
    assert!(model.in_collision_with_scene(&[0.0; 3], &hit));
    assert!(!model.in_collision_with_scene(&[0.0; 3], &miss));
}

#[test]
fn ascii_stl_from_a_relative_path_is_read() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut text = String::from("solid cube\n");
    for triangle in cube_triangles(0.1) {
        text.push_str("facet normal 0 0 0\nouter loop\n");
        for [x, y, z] in triangle {
            text.push_str(&format!("vertex {x} {y} {z}\n"));
        }
        text.push_str("endloop\nendfacet\n");
    }
    text.push_str("endsolid cube\n");
    std::fs::write(dir.path().join("cube.stl"), text).expect("write");
    let urdf_path = dir.path().join("m.urdf");
    std::fs::write(&urdf_path, mesh_urdf("cube.stl")).expect("write");
    let model =
        RobotModel::from_urdf_file(&urdf_path, None, &LoadOptions::default()).expect("loads");
    assert_eq!(model.collision().shapes()[0].kind, ShapeKind::ConvexMesh);
}

#[test]
fn missing_mesh_is_an_error_or_a_warned_fallback() {
    let urdf = mesh_urdf("package://nowhere/m.stl");
    let err =
        RobotModel::from_urdf_str(&urdf, None, &LoadOptions::default()).expect_err("missing mesh");
    assert!(
        matches!(&err, ModelError::MeshNotFound { link, .. } if link == "body"),
        "{err}"
    );
    let options = LoadOptions {
        missing_mesh: MissingMesh::WarnAndUsePrimitive,
        ..LoadOptions::default()
    };
    let model = RobotModel::from_urdf_str(&urdf, None, &options).expect("fallback");
    assert_eq!(model.collision().shapes()[0].kind, ShapeKind::MeshFallback);
    assert_eq!(model.warnings().len(), 1);
    assert!(model.warnings()[0].contains("body"));
}

#[test]
fn flat_meshes_and_bad_sizes_are_rejected() {
    let dir = tempfile::tempdir().expect("tempdir");
    let flat = [[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]];
    std::fs::write(dir.path().join("flat.stl"), binary_stl_bytes(&flat)).expect("write");
    let urdf_path = dir.path().join("m.urdf");
    std::fs::write(&urdf_path, mesh_urdf("flat.stl")).expect("write");
    let err =
        RobotModel::from_urdf_file(&urdf_path, None, &LoadOptions::default()).expect_err("flat");
    assert!(matches!(err, ModelError::BadMesh { .. }), "{err}");
    let urdf = r#"<robot name="b"><link name="a"><collision><geometry><sphere radius="-1"/></geometry></collision></link></robot>"#;
    let err =
        RobotModel::from_urdf_str(urdf, None, &LoadOptions::default()).expect_err("bad radius");
    assert!(
        matches!(&err, ModelError::BadGeometry { link, .. } if link == "a"),
        "{err}"
    );
}

#[test]
fn sizes_and_origins_past_single_precision_are_rejected() {
    // Finite in f64, but infinite (or zero) in the f32 of collision checks, where every test
    // against them would silently fail.
    for (geometry, origin) in [
        (r#"<box size="1e39 1 1"/>"#, "0 0 0"),
        (r#"<sphere radius="1e-50"/>"#, "0 0 0"),
        (r#"<box size="1 1 1"/>"#, "1e39 0 0"),
        (r#"<box size="1 1 1"/>"#, "nan 0 0"),
        // Finite in single precision, but past the robot's reach.
        (r#"<box size="1 1 9007199254740993"/>"#, "0 0 0"),
        (r#"<box size="1 1 1"/>"#, "0 1e9 0"),
    ] {
        let urdf = format!(
            r#"<robot name="b"><link name="a"><collision><origin xyz="{origin}"/><geometry>{geometry}</geometry></collision></link></robot>"#
        );
        let err = RobotModel::from_urdf_str(&urdf, None, &LoadOptions::default())
            .expect_err("out of single precision");
        assert!(
            matches!(&err, ModelError::BadGeometry { link, .. } if link == "a"),
            "{geometry} at {origin}: {err}"
        );
    }
}

#[test]
fn adjacent_srdf_and_default_pairs_are_skipped() {
    let urdf = r#"<robot name="s">
<link name="a"><collision><geometry><box size="1 1 1"/></geometry></collision></link>
<link name="b"><collision><geometry><box size="1 1 1"/></geometry></collision></link>
<link name="c"><collision><geometry><box size="1 1 1"/></geometry></collision></link>
<link name="far"><collision><origin xyz="5 0 0"/><geometry><sphere radius="0.1"/></geometry></collision></link>
<joint name="ab" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
<joint name="bc" type="continuous"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/></joint>
<joint name="af" type="continuous"><parent link="a"/><child link="far"/><axis xyz="0 0 1"/></joint>
</robot>"#;
    let model = RobotModel::from_urdf_str(urdf, None, &LoadOptions::default()).expect("loads");
    let reasons: Vec<PairSkipReason> = model
        .collision()
        .skipped_pairs()
        .iter()
        .map(|(_, r)| *r)
        .collect();
    // a-b, b-c, a-far adjacent; a-c touching by default; b-far and c-far checked.
    assert_eq!(
        reasons
            .iter()
            .filter(|r| **r == PairSkipReason::Adjacent)
            .count(),
        3
    );
    assert_eq!(
        reasons
            .iter()
            .filter(|r| **r == PairSkipReason::Default)
            .count(),
        1
    );
    assert_eq!(model.collision().checked_pairs().len(), 2);
    let keep_all = LoadOptions {
        disable_default_collisions: false,
        ..LoadOptions::default()
    };
    let strict = RobotModel::from_urdf_str(urdf, None, &keep_all).expect("loads");
    assert_eq!(strict.collision().checked_pairs().len(), 3);
    assert!(strict.in_self_collision(&strict.default_state()));
    let srdf = r#"<robot name="s"><disable_collisions link1="far" link2="c"/></robot>"#;
    let with_srdf = RobotModel::from_urdf_str(urdf, Some(srdf), &keep_all).expect("loads");
    assert_eq!(with_srdf.collision().checked_pairs().len(), 2);
    let bad = r#"<robot name="s"><disable_collisions link1="far" link2="ghost"/></robot>"#;
    assert!(matches!(
        RobotModel::from_urdf_str(urdf, Some(bad), &keep_all),
        Err(ModelError::BadSrdf { .. })
    ));
}
