//! Robots other than the PR2, as MoveIt describes them: fixed and floating virtual joints (a
//! fixed base, no `base` group), elements MoveIt's SRDF reader passes over, named poses that list
//! mimic joints, and packages found by the name in their `package.xml`.

use pr2_model::{LoadOptions, MissingMesh, RobotModel, binary_stl_bytes};
use std::path::{Path, PathBuf};

/// A two-joint arm with a mimic finger, its collision mesh under `package://demo_arm_description`.
const ARM_URDF: &str = r#"<robot name="demo_arm">
  <link name="root"><collision><geometry><mesh filename="package://demo_arm_description/meshes/root.stl"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="root"/><child link="l1"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <link name="l1"><collision><origin xyz="0 0 0.2"/><geometry><box size="0.05 0.05 0.4"/></geometry></collision></link>
  <joint name="finger1" type="prismatic"><parent link="l1"/><child link="f1"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="1" velocity="0.1"/></joint>
  <link name="f1"/>
  <joint name="finger2" type="prismatic"><parent link="l1"/><child link="f2"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="1" velocity="0.1"/>
    <mimic joint="finger1"/></joint>
  <link name="f2"/>
</robot>"#;

fn srdf(virtual_joint: &str) -> String {
    format!(
        r#"<robot name="demo_arm">
  <group name="arm"><joint name="j1"/></group>
  <group name="hand"><joint name="finger1"/><passive_joint name="finger2"/></group>
  <group_state name="open" group="hand"><joint name="finger1" value="0.03"/><joint name="finger2" value="0.03"/></group_state>
  {virtual_joint}
  <end_effector name="hand" parent_link="l1" group="hand"/>
</robot>"#
    )
}

/// A package folder named otherwise than its package, as MoveIt's resources are laid out.
fn package_tree() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("tempdir");
    let package = dir.path().join("resources/arm_description");
    std::fs::create_dir_all(package.join("meshes")).expect("mkdir");
    std::fs::write(
        package.join("package.xml"),
        "<?xml version=\"1.0\"?>\n<package format=\"3\"><name>demo_arm_description</name><version>1.0.0</version></package>\n",
    )
    .expect("package.xml");
    let triangle = [[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]];
    let tetrahedron = binary_stl_bytes(&[
        triangle,
        [[0.0; 3], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]],
        [[0.0; 3], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]],
        [[0.0; 3], [0.0, 0.0, 0.1], [0.1, 0.0, 0.0]],
    ]);
    std::fs::write(package.join("meshes/root.stl"), tetrahedron).expect("stl");
    dir
}

fn load(srdf_text: &str, search: &Path) -> Result<RobotModel, pr2_model::ModelError> {
    let dir = tempfile::tempdir().expect("tempdir");
    let (urdf, srdf) = (dir.path().join("arm.urdf"), dir.path().join("arm.srdf"));
    std::fs::write(&urdf, ARM_URDF).expect("urdf");
    std::fs::write(&srdf, srdf_text).expect("srdf");
    let options = LoadOptions {
        package_paths: vec![search.to_path_buf()],
        ..LoadOptions::default()
    };
    RobotModel::from_urdf_file(&urdf, Some(&srdf), &options)
}

#[test]
fn a_fixed_virtual_joint_gives_a_fixed_base_without_a_base_group() {
    let tree = package_tree();
    let model = load(
        &srdf(
            r#"<virtual_joint name="mount" type="fixed" parent_frame="world" child_link="root"/>"#,
        ),
        tree.path(),
    )
    .expect("the arm loads");
    assert!(!model.base().mobile);
    assert_eq!(model.base().name, "mount");
    let groups: Vec<&str> = model.groups().iter().map(|g| g.name.as_str()).collect();
    assert_eq!(groups, ["arm", "hand"], "no base group is added");
    // The base variables still lead the state: they place the arm in the world.
    assert_eq!(model.joint_index("base_x"), Some(0));
    assert_eq!(
        model.collision().shapes().len(),
        2,
        "the mesh from the renamed package"
    );
}

#[test]
fn a_floating_virtual_joint_is_held_fixed_with_a_warning() {
    let tree = package_tree();
    let model = load(
        &srdf(r#"<virtual_joint name="float" type="floating" parent_frame="world" child_link="root"/>"#),
        tree.path(),
    )
    .expect("the arm loads");
    assert!(!model.base().mobile);
    let warnings = model.warnings().join("\n");
    assert!(warnings.contains("'float' is floating"), "{warnings}");
    assert!(
        warnings.contains("<passive_joint> inside group 'hand'"),
        "{warnings}"
    );
    assert_eq!(
        model.named_pose("hand", "open"),
        Some(vec![0.03]),
        "the mimic joint follows"
    );
}

#[test]
fn a_planar_virtual_joint_keeps_the_mobile_base_group() {
    let tree = package_tree();
    let model = load(
        &srdf(
            r#"<virtual_joint name="odom" type="planar" parent_frame="world" child_link="root"/>"#,
        ),
        tree.path(),
    )
    .expect("the arm loads");
    assert!(model.base().mobile);
    assert_eq!(model.groups()[0].name, "base");
    let spherical = load(
        &srdf(
            r#"<virtual_joint name="s" type="spherical" parent_frame="world" child_link="root"/>"#,
        ),
        tree.path(),
    );
    assert!(
        spherical
            .expect_err("refused")
            .to_string()
            .contains("planar, fixed or floating")
    );
}

#[test]
fn a_package_is_found_by_its_manifest_name_not_its_folder() {
    let tree = package_tree();
    let fixed = srdf(
        r#"<virtual_joint name="mount" type="fixed" parent_frame="world" child_link="root"/>"#,
    );
    // Found from the tree's root, two levels up from the package.
    assert!(load(&fixed, tree.path()).is_ok());
    // Not found where no manifest names it.
    let empty = tempfile::tempdir().expect("tempdir");
    let err = load(&fixed, empty.path()).expect_err("no such package");
    assert!(err.to_string().contains("not found"), "{err}");
}

/// MoveIt's own robots, when `STAMP_MOVEIT_RESOURCES` names a folder holding the
/// `moveit/moveit_resources` packages: they load as they are.
#[test]
fn moveit_resources_panda_and_fanuc_load_as_they_are() {
    let Some(root) = std::env::var_os("STAMP_MOVEIT_RESOURCES").map(PathBuf::from) else {
        eprintln!(
            "SKIPPED moveit_resources_panda_and_fanuc_load_as_they_are: set STAMP_MOVEIT_RESOURCES to a moveit_resources checkout"
        );
        return;
    };
    let options = LoadOptions {
        package_paths: vec![root.clone()],
        missing_mesh: MissingMesh::Error,
        ..LoadOptions::default()
    };
    for (urdf, srdf, group, dim) in [
        (
            "panda_description/urdf/panda.urdf",
            "panda_moveit_config/config/panda.srdf",
            "panda_arm",
            7,
        ),
        (
            "fanuc_description/urdf/fanuc.urdf",
            "fanuc_moveit_config/config/fanuc.srdf",
            "manipulator",
            6,
        ),
    ] {
        let model = RobotModel::from_urdf_file(&root.join(urdf), Some(&root.join(srdf)), &options)
            .unwrap_or_else(|e| panic!("{urdf}: {e}"));
        assert!(!model.base().mobile, "{urdf}: a fixed base");
        assert_eq!(model.group(group).map(|g| g.dim()), Some(dim), "{urdf}");
        assert!(model.collision().shapes().len() >= 7, "{urdf}: its meshes");
    }
}

/// A xacro description with a property and a macro: what the `xacro` program expands.
const ARM_XACRO: &str = r#"<?xml version="1.0"?>
<robot name="xacro_arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="reach" value="0.4"/>
  <xacro:macro name="segment" params="n">
    <link name="l${n}"><collision><origin xyz="0 0 ${reach/2}"/><geometry><box size="0.05 0.05 ${reach}"/></geometry></collision></link>
  </xacro:macro>
  <xacro:segment n="0"/>
  <xacro:segment n="1"/>
  <joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/>
    <origin xyz="0 0 ${reach}"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"#;

fn xacro_installed() -> bool {
    std::process::Command::new("xacro")
        .arg("--help")
        .output()
        .is_ok()
}

#[test]
fn a_xacro_description_is_expanded_by_xacro_or_refused_naming_it() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("arm.urdf.xacro");
    std::fs::write(&path, ARM_XACRO).expect("write");
    let loaded = RobotModel::from_urdf_file(&path, None, &LoadOptions::default());
    if !xacro_installed() {
        let message = loaded.expect_err("no xacro, no model").to_string();
        assert!(
            message.contains("xacro") && message.contains("arm.urdf.xacro"),
            "{message}"
        );
        eprintln!(
            "SKIPPED a_xacro_description_is_expanded_by_xacro_or_refused_naming_it: expansion needs `xacro` on PATH (pip install xacro)"
        );
        return;
    }
    let model = loaded.unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(model.name(), "xacro_arm");
    assert_eq!(
        model.joint_index("j1"),
        Some(3),
        "the macro's joint, after the base"
    );
    assert_eq!(
        model.collision().shapes().len(),
        2,
        "one box per expanded segment"
    );
    // A xacro error is xacro's, named.
    let broken = dir.path().join("broken.xacro");
    std::fs::write(
        &broken,
        "<robot xmlns:xacro=\"http://www.ros.org/wiki/xacro\"><xacro:nope/></robot>",
    )
    .expect("write");
    let err = RobotModel::from_urdf_file(&broken, None, &LoadOptions::default())
        .expect_err("an unknown macro");
    assert!(err.to_string().contains("xacro failed"), "{err}");
}
