//! Loading URDF and SRDF text: tree, base, joints, groups, mimic joints, poses and their errors.

use super::*;

/// A two-link arm on a base: `base` → (revolute `j1`, z) → `a` → (prismatic `j2`, x) → `b`.
fn arm(extra: &str) -> String {
    format!(
        r#"<robot name="arm">
  <link name="base"/>
  <link name="a"/>
  <link name="b"/>
  <joint name="j1" type="revolute">
<origin xyz="0 0 1"/><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="prismatic">
<origin xyz="0.5 0 0"/><parent link="a"/><child link="b"/><axis xyz="1 0 0"/>
<limit lower="0" upper="0.2" effort="1" velocity="1"/>
  </joint>
  {extra}
</robot>"#
    )
}

fn load(urdf: &str) -> Result<RobotModel, ModelError> {
    RobotModel::from_urdf_str(urdf, None, &LoadOptions::default())
}

#[test]
fn state_layout_is_base_then_urdf_order_without_groups() {
    let model = load(&arm("")).expect("valid URDF");
    let names: Vec<&str> = model.variables().iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["base_x", "base_y", "base_theta", "j1", "j2"]);
    assert_eq!(model.joint_names(), ["j1", "j2"]);
    assert_eq!(model.joint_index("j2"), Some(4));
    assert_eq!(model.joint_index("base_theta"), Some(2));
    assert_eq!(
        model.limits()[4],
        Some(Bounds {
            lower: 0.0,
            upper: 0.2
        })
    );
    assert_eq!(model.limits()[0], None);
    let groups: Vec<&str> = model.groups().iter().map(|g| g.name.as_str()).collect();
    assert_eq!(groups, ["base"], "no PR2 joints, so only the base group");
    assert_eq!(model.group("base").map(GroupJoints::dim), Some(3));
}

#[test]
fn missing_link_is_named_with_line() {
    let urdf =
        arm(r#"<joint name="j3" type="fixed"><parent link="b"/><child link="ghost"/></joint>"#);
    let err = load(&urdf).expect_err("missing link must fail");
    assert!(
        matches!(&err, ModelError::MissingLink { joint, link, location } if joint == "j3" && link == "ghost" && location.line == 13),
        "{err}"
    );
}

#[test]
fn second_parent_is_rejected() {
    let urdf = arm(r#"<joint name="j3" type="fixed"><parent link="a"/><child link="b"/></joint>"#);
    assert!(matches!(
        load(&urdf),
        Err(ModelError::MultipleParents { .. })
    ));
}

#[test]
fn cycle_is_rejected() {
    let urdf = r#"<robot name="c">
  <link name="root"/><link name="x"/><link name="y"/>
  <joint name="rx" type="fixed"><parent link="root"/><child link="root"/></joint>
</robot>"#;
    // root is its own parent: no root at all among {root}, and x, y are roots.
    assert!(load(urdf).is_err());
    let urdf = r#"<robot name="c">
  <link name="root"/><link name="x"/><link name="y"/>
  <joint name="rx" type="fixed"><parent link="root"/><child link="x"/></joint>
  <joint name="xy" type="fixed"><parent link="x"/><child link="y"/></joint>
  <joint name="yx" type="fixed"><parent link="y"/><child link="root"/></joint>
</robot>"#;
    assert!(matches!(load(urdf), Err(ModelError::KinematicCycle { .. })));
}

#[test]
fn cycle_below_a_root_is_rejected() {
    let urdf = r#"<robot name="c">
  <link name="root"/><link name="x"/><link name="y"/>
  <joint name="xy" type="fixed"><parent link="x"/><child link="y"/></joint>
  <joint name="yx" type="fixed"><parent link="y"/><child link="x"/></joint>
</robot>"#;
    let err = load(urdf).expect_err("cycle must fail");
    assert!(
        matches!(&err, ModelError::KinematicCycle { links, .. } if links.len() == 2),
        "{err}"
    );
}

#[test]
fn two_roots_are_rejected() {
    let urdf = r#"<robot name="r"><link name="a"/><link name="b"/></robot>"#;
    assert!(matches!(load(urdf), Err(ModelError::RootCount { roots, .. }) if roots.len() == 2));
}

#[test]
fn planar_joint_below_root_becomes_the_base() {
    let urdf = r#"<robot name="p">
  <link name="world"/><link name="body"/>
  <joint name="floor" type="planar"><origin xyz="0 0 0.1"/><parent link="world"/><child link="body"/><axis xyz="0 0 1"/></joint>
</robot>"#;
    let model = load(urdf).expect("planar base");
    assert_eq!(model.base().name, "floor");
    assert_eq!(
        model.group("base").map(|g| g.joints.clone()),
        Some(vec!["floor".to_owned()])
    );
    let pose = model.link_pose_in(&[1.0, 2.0, 0.0], "body").expect("fk");
    assert!((pose.translation.vector - Vector3::new(1.0, 2.0, 0.1)).norm() < 1e-12);
}

#[test]
fn planar_joint_elsewhere_is_unsupported() {
    let urdf = arm(
        r#"<link name="c"/><joint name="jp" type="planar"><parent link="b"/><child link="c"/></joint>"#,
    );
    let err = load(&urdf).expect_err("planar mid-chain must fail");
    assert!(
        matches!(&err, ModelError::UnsupportedJoint { joint, .. } if joint == "jp"),
        "{err}"
    );
}

#[test]
fn bad_limits_and_zero_axis_are_rejected() {
    let urdf = arm("").replace(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#);
    assert!(matches!(load(&urdf), Err(ModelError::BadJoint { joint, .. }) if joint == "j1"));
    // An origin past single precision, where the collision checks run.
    let urdf = arm("").replace(r#"<origin xyz="0.5 0 0"/>"#, r#"<origin xyz="1e39 0 0"/>"#);
    assert!(matches!(load(&urdf), Err(ModelError::BadJoint { joint, .. }) if joint == "j2"));
    // Finite in single precision, but past the robot's reach.
    let urdf = arm("").replace(r#"<origin xyz="0.5 0 0"/>"#, r#"<origin xyz="1e9 0 0"/>"#);
    assert!(matches!(load(&urdf), Err(ModelError::BadJoint { joint, .. }) if joint == "j2"));
    let urdf = arm("").replace(r#"lower="0" upper="0.2""#, r#"lower="0" upper="2000""#);
    assert!(matches!(load(&urdf), Err(ModelError::BadJoint { joint, .. }) if joint == "j2"));
    // Finite ends, but a width past f64's range.
    let urdf = arm("").replace(r#"lower="-1" upper="1""#, r#"lower="-1e308" upper="1e308""#);
    assert!(matches!(load(&urdf), Err(ModelError::BadJoint { joint, .. }) if joint == "j1"));
    let urdf = arm("").replace(r#"<axis xyz="1 0 0"/>"#, r#"<axis xyz="0 0 0"/>"#);
    assert!(matches!(load(&urdf), Err(ModelError::BadJoint { joint, .. }) if joint == "j2"));
}

#[test]
fn mimic_joints_follow_their_joint_and_are_not_in_the_state() {
    let urdf = arm(r#"<link name="c"/>
  <joint name="jm" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/>
<limit lower="-5" upper="5" effort="1" velocity="1"/><mimic joint="j1" multiplier="2" offset="0.5"/></joint>"#);
    let model = load(&urdf).expect("mimic");
    assert_eq!(model.state_dim(), 5);
    let jm = model.joints().iter().find(|j| j.name == "jm").expect("jm");
    assert_eq!(
        jm.value,
        JointValue::Mimic {
            variable: 3,
            multiplier: 2.0,
            offset: 0.5
        }
    );
    let bad = arm(r#"<link name="c"/>
  <joint name="jm" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/>
<limit lower="-5" upper="5" effort="1" velocity="1"/><mimic joint="nope"/></joint>"#);
    assert!(matches!(load(&bad), Err(ModelError::BadMimic { target, .. }) if target == "nope"));
}

#[test]
fn urdf_errors_pass_through_with_file_name() {
    let err =
        load(r#"<robot name="r"><joint name="j" type="revolute"/></robot>"#).expect_err("invalid");
    assert!(
        matches!(&err, ModelError::Urdf { file, .. } if file == "<URDF string>"),
        "{err}"
    );
}

const ARM_SRDF: &str = r#"<robot name="arm">
  <virtual_joint name="world_joint" type="planar" parent_frame="odom" child_link="base"/>
  <group name="arm"><chain base_link="base" tip_link="b"/></group>
  <group name="tip"><link name="b"/></group>
  <group name="all"><group name="arm"/><joint name="world_joint"/></group>
  <group_state name="home" group="arm"><joint name="j1" value="0.5"/></group_state>
</robot>"#;

#[test]
fn srdf_groups_chains_links_nesting_and_poses() {
    let options = LoadOptions {
        planning_groups: Some(vec!["base".into(), "tip".into(), "arm".into()]),
        ..LoadOptions::default()
    };
    let model = RobotModel::from_urdf_str(&arm(""), Some(ARM_SRDF), &options).expect("valid");
    // Planning group order decides the state order: tip (j2) before arm's remaining j1.
    assert_eq!(model.joint_names(), ["j2", "j1"]);
    let arm_group = model.group("arm").expect("arm");
    assert_eq!(arm_group.joints, ["j1", "j2"]);
    assert_eq!(arm_group.variables, [4, 3]);
    let all = model.group("all").expect("all");
    assert_eq!(all.dim(), 5);
    assert!(!all.planning);
    assert!(
        model.group("base").is_some_and(|g| g.planning),
        "base group is added when the SRDF has none"
    );
    assert_eq!(model.named_pose("arm", "home"), Some(vec![0.5, 0.0]));
    assert_eq!(model.named_pose("arm", "away"), None);
    let mut state = model.default_state();
    model
        .apply_named_pose(&mut state, "arm", "home")
        .expect("pose");
    assert_eq!(state[4], 0.5);
}

#[test]
fn srdf_reference_errors() {
    let load_srdf =
        |srdf: &str| RobotModel::from_urdf_str(&arm(""), Some(srdf), &LoadOptions::default());
    let unknown = r#"<robot name="arm"><group name="g"><joint name="nope"/></group></robot>"#;
    assert!(matches!(
        load_srdf(unknown),
        Err(ModelError::SrdfUnknown { kind: "joint", .. })
    ));
    let broken =
        r#"<robot name="arm"><group name="g"><chain base_link="b" tip_link="a"/></group></robot>"#;
    assert!(matches!(
        load_srdf(broken),
        Err(ModelError::BrokenChain { .. })
    ));
    let cycle = r#"<robot name="arm"><group name="g"><group name="h"/></group><group name="h"><group name="g"/></group></robot>"#;
    assert!(matches!(
        load_srdf(cycle),
        Err(ModelError::GroupCycle { .. })
    ));
    let outside = r#"<robot name="arm"><group name="g"><joint name="j1"/></group>
<group_state name="p" group="g"><joint name="j1" value="3"/></group_state></robot>"#;
    assert!(matches!(
        load_srdf(outside),
        Err(ModelError::BadSrdf { .. })
    ));
    let spherical = r#"<robot name="arm"><virtual_joint name="w" type="spherical" parent_frame="o" child_link="base"/></robot>"#;
    assert!(matches!(
        load_srdf(spherical),
        Err(ModelError::BadSrdf { .. })
    ));
    let options = LoadOptions {
        planning_groups: Some(vec!["legs".into()]),
        ..LoadOptions::default()
    };
    assert!(
        matches!(RobotModel::from_urdf_str(&arm(""), None, &options), Err(ModelError::UnknownGroup(g)) if g == "legs")
    );
}

#[test]
fn check_state_reports_the_joint() {
    let model = load(&arm("")).expect("valid");
    assert!(model.check_state(&[0.0, 0.0, 0.0, 0.5, 0.1]).is_ok());
    assert!(matches!(
        model.check_state(&[0.0; 4]),
        Err(ModelError::StateLength {
            expected: 5,
            actual: 4
        })
    ));
    let err = model
        .check_state(&[0.0, 0.0, 0.0, 0.5, 0.3])
        .expect_err("out of limits");
    assert!(
        matches!(&err, ModelError::OutOfLimits { joint, .. } if joint == "j2"),
        "{err}"
    );
    assert!(model.check_state(&[f64::NAN, 0.0, 0.0, 0.5, 0.1]).is_err());
}

#[test]
fn links_moved_by_follow_the_tree() {
    let model = load(&arm("")).expect("valid");
    let names = |links: Vec<usize>| {
        links
            .into_iter()
            .map(|l| model.links()[l].name.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(names(model.links_moved_by(&[4])), ["b"]);
    assert_eq!(names(model.links_moved_by(&[3])), ["a", "b"]);
    assert_eq!(names(model.links_moved_by(&[0])), ["base", "a", "b"]);
}
