//! The project's PR2 as a whole, and the same kinematics as the real PR2 when its description is
//! found (`shared/pr2` beside the workspace, or `STAMP_REAL_PR2`; a visible skip otherwise).

use pr2_model::{
    BASE_DOF, LinkPoses, LoadOptions, MissingMesh, PR2_LEFT_ARM, PR2_RIGHT_ARM, RobotModel,
    ShapeKind,
};

#[test]
fn state_layout_is_base_left_arm_right_arm_then_the_rest() {
    let model = RobotModel::pr2();
    let names = model.joint_names();
    assert_eq!(&names[..7], &PR2_LEFT_ARM);
    assert_eq!(&names[7..14], &PR2_RIGHT_ARM);
    assert_eq!(
        &names[14..],
        &["torso_lift_joint", "head_pan_joint", "head_tilt_joint"]
    );
    assert_eq!(model.state_dim(), BASE_DOF + 17);
    let planning: Vec<&str> = model.planning_groups().map(|g| g.name.as_str()).collect();
    assert_eq!(planning, ["base", "left_arm", "right_arm"]);
    assert_eq!(
        model.group("left_arm").map(|g| g.variables.clone()),
        Some((3..10).collect())
    );
    assert_eq!(
        model.group("right_arm").map(|g| g.variables.clone()),
        Some((10..17).collect())
    );
}

#[test]
fn limits_match_the_published_pr2_facts() {
    let model = RobotModel::pr2();
    let bounds = |name: &str| {
        model.variables()[model.joint_index(name).expect(name)]
            .bounds
            .map(|b| (b.lower, b.upper))
    };
    assert_eq!(bounds("torso_lift_joint"), Some((0.0, 0.33)));
    assert_eq!(
        bounds("r_shoulder_pan_joint"),
        Some((-2.2853981634, 0.714601836603))
    );
    assert_eq!(
        bounds("l_shoulder_pan_joint"),
        Some((-0.714601836603, 2.2853981634))
    );
    assert_eq!(bounds("r_upper_arm_roll_joint"), Some((-3.9, 0.8)));
    assert_eq!(bounds("l_upper_arm_roll_joint"), Some((-0.8, 3.9)));
    assert_eq!(bounds("r_elbow_flex_joint"), Some((-2.3213, 0.0)));
    assert_eq!(bounds("r_wrist_flex_joint"), Some((-2.18, 0.0)));
    assert_eq!(bounds("r_forearm_roll_joint"), None);
    assert!(model.variables()[model.joint_index("l_wrist_roll_joint").expect("joint")].wraps);
}

#[test]
fn named_poses_exist_for_both_arms_and_respect_limits() {
    let model = RobotModel::pr2();
    for group in ["left_arm", "right_arm"] {
        for name in ["tuck", "untuck"] {
            let values = model.named_pose(group, name).expect("pose");
            let mut state = model.default_state();
            model
                .apply_named_pose(&mut state, group, name)
                .expect("pose");
            assert!(model.check_state(&state).is_ok(), "{group} {name}");
            assert_eq!(values.len(), 7);
        }
    }
    assert!((model.named_pose("left_arm", "tuck").expect("pose")[1] - 1.248526).abs() < 1e-12);
}

#[test]
fn primitive_shapes_only_and_the_base_footprint_is_the_published_size() {
    let model = RobotModel::pr2();
    assert!(
        model
            .collision()
            .shapes()
            .iter()
            .all(|s| matches!(s.kind, ShapeKind::Box | ShapeKind::Cylinder))
    );
    let base = model.link_index("base_link").expect("base_link");
    let footprint = model.collision().link_shapes(base)[0]
        .shape
        .compute_local_aabb();
    assert!((footprint.maxs.x - footprint.mins.x - 0.668).abs() < 1e-6);
    assert!((footprint.maxs.y - footprint.mins.y - 0.668).abs() < 1e-6);
}

#[path = "support/real_pr2.rs"]
mod real_pr2;

#[test]
fn real_pr2_has_the_same_arm_and_torso_kinematics() {
    let Some(package) =
        real_pr2::real_pr2_package("real_pr2_has_the_same_arm_and_torso_kinematics")
    else {
        return;
    };
    let real = real_pr2::load_real_pr2(&package);
    assert_eq!(real.links().len(), 95);
    assert!(
        real.collision()
            .shapes()
            .iter()
            .any(|s| s.kind == ShapeKind::ConvexMesh)
    );
    let ours = RobotModel::pr2();
    let mut ours_poses = LinkPoses::new(&ours);
    let mut real_poses = LinkPoses::new(&real);
    let compared = [
        "torso_lift_link",
        "l_shoulder_pan_link",
        "l_elbow_flex_link",
        "l_gripper_palm_link",
        "r_shoulder_lift_link",
        "r_forearm_link",
        "r_gripper_tool_frame",
        "head_tilt_link",
    ];
    // A fixed sweep of configurations (no randomness): every variable ours has, set in both.
    for step in 0..25 {
        let mut ours_state = ours.default_state();
        let mut real_state = real.default_state();
        for (index, variable) in ours.variables().iter().enumerate() {
            let t = f64::from(step) / 24.0 + index as f64 * 0.137;
            let fraction = t - t.floor();
            let value = match variable.bounds {
                Some(b) => b.lower + fraction * (b.upper - b.lower),
                None => -3.0 + 6.0 * fraction,
            };
            ours_state[index] = value;
            real_state[real.joint_index(&variable.name).expect("same joint names")] = value;
        }
        ours.fk(&ours_state, &mut ours_poses).expect("fk");
        real.fk(&real_state, &mut real_poses).expect("fk");
        for name in compared {
            let a = ours_poses
                .pose(ours.link_index(name).expect(name))
                .expect("pose");
            let b = real_poses
                .pose(real.link_index(name).expect(name))
                .expect("pose");
            assert!(
                (a.translation.vector - b.translation.vector).norm() < 1e-9,
                "{name} at step {step}"
            );
            assert!(
                a.rotation.angle_to(&b.rotation) < 1e-9,
                "{name} at step {step}"
            );
        }
    }
}
