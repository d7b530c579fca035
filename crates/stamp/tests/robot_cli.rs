//! `stamp robot` end to end: summaries, forward kinematics and every bad-input path (exit 2).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/pr2")
}

fn stamp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stamp"))
        .args(args)
        .output()
        .expect("stamp runs")
}

fn pr2_args<'a>(urdf: &'a str, srdf: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["robot", urdf, "--srdf", srdf];
    args.extend_from_slice(extra);
    args
}

fn json(output: &Output) -> serde_json::Value {
    assert!(
        output.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("stdout is JSON")
}

fn bad_input(output: &Output) -> String {
    assert_eq!(
        output.status.code(),
        Some(2),
        "stdout: {}",
        String::from_utf8_lossy(&output.stdout)
    );
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "one line on stderr: {stderr}"
    );
    stderr
}

#[test]
fn json_summary_lists_groups_limits_and_collision() {
    let (urdf, srdf) = (fixtures().join("pr2.urdf"), fixtures().join("pr2.srdf"));
    let out = json(&stamp(&pr2_args(
        urdf.to_str().expect("utf-8"),
        srdf.to_str().expect("utf-8"),
        &["--json"],
    )));
    assert_eq!(out["name"], "pr2");
    assert!(out["links"].as_u64().is_some_and(|n| n > 20));
    let groups = out["groups"].as_array().expect("groups");
    let group = |name: &str| {
        groups
            .iter()
            .find(|g| g["name"] == name)
            .expect(name)
            .clone()
    };
    assert_eq!(group("base")["dim"], 3);
    assert_eq!(group("base")["joints"][0]["type"], "planar");
    let right = group("right_arm");
    assert_eq!(right["dim"], 7);
    assert_eq!(right["joints"][0]["name"], "r_shoulder_pan_joint");
    assert_eq!(right["joints"][0]["type"], "revolute");
    assert_eq!(right["joints"][0]["lower"], -2.2853981634);
    assert_eq!(right["joints"][4]["type"], "continuous");
    assert!(
        right["joints"][4].get("lower").is_none(),
        "continuous joints have no limits"
    );
    assert_eq!(group("torso")["joints"][0]["type"], "prismatic");
    assert_eq!(group("torso")["planning"], false);
    assert!(
        out["collision"]["self_collision_pairs"]
            .as_u64()
            .is_some_and(|n| n > 100)
    );
}

#[test]
fn summaries_list_the_srdf_named_poses() {
    let (urdf, srdf) = (fixtures().join("pr2.urdf"), fixtures().join("pr2.srdf"));
    let (urdf, srdf) = (urdf.to_str().expect("utf-8"), srdf.to_str().expect("utf-8"));
    let out = json(&stamp(&pr2_args(urdf, srdf, &["--json"])));
    let poses = out["named_poses"].as_array().expect("named_poses");
    let tuck = poses
        .iter()
        .find(|p| p["name"] == "tuck" && p["group"] == "left_arm")
        .expect("left_arm tuck");
    let values = tuck["values"].as_array().expect("values");
    assert_eq!(values.len(), 7, "one value per arm joint");
    assert_eq!(values[0][0], "l_shoulder_pan_joint");
    assert_eq!(values[1][0], "l_shoulder_lift_joint");
    assert!((values[1][1].as_f64().expect("number") - 1.248526).abs() < 1e-12);
    assert_eq!(poses.len(), 4, "tuck and untuck of both arms");

    let text = stamp(&pr2_args(urdf, srdf, &[]));
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(
        text.contains("pose untuck of right_arm: r_shoulder_pan_joint="),
        "{text}"
    );
    let without_srdf = stamp(&["robot", urdf, "--json"]);
    assert!(
        json(&without_srdf).get("named_poses").is_none(),
        "no SRDF, no poses"
    );
}

#[test]
fn text_summary_without_srdf_uses_pr2_defaults() {
    let urdf = fixtures().join("pr2.urdf");
    let output = stamp(&["robot", urdf.to_str().expect("utf-8")]);
    assert!(output.status.success());
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(
        text.contains("group left_arm (dim 7, planning group)"),
        "{text}"
    );
    assert!(text.contains("group torso (dim 1)"), "{text}");
    assert!(
        text.contains("torso_lift_joint prismatic [0, 0.33]"),
        "{text}"
    );
}

#[test]
fn fk_prints_every_link_pose() {
    let (urdf, srdf) = (fixtures().join("pr2.urdf"), fixtures().join("pr2.srdf"));
    let (urdf, srdf) = (urdf.to_str().expect("utf-8"), srdf.to_str().expect("utf-8"));
    let out = json(&stamp(&pr2_args(
        urdf,
        srdf,
        &["--fk", "base_x=1,torso_lift_joint=0.2"],
    )));
    let links = out["links"].as_object().expect("links");
    let tool = &links["r_gripper_tool_frame"];
    let xyz: Vec<f64> = tool["xyz"]
        .as_array()
        .expect("xyz")
        .iter()
        .map(|v| v.as_f64().expect("number"))
        .collect();
    let expected = [1.951, -0.188, 0.990675];
    assert!(
        xyz.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-9),
        "{xyz:?}"
    );
    assert_eq!(tool["wxyz"][0], 1.0);
    assert!(links.contains_key("base_footprint"));
}

#[test]
fn bad_inputs_exit_with_status_two_and_one_line() {
    let (urdf, srdf) = (fixtures().join("pr2.urdf"), fixtures().join("pr2.srdf"));
    let (urdf, srdf) = (urdf.to_str().expect("utf-8"), srdf.to_str().expect("utf-8"));
    assert!(
        bad_input(&stamp(&pr2_args(urdf, srdf, &["--fk", "elbow=1"])))
            .contains("unknown joint 'elbow'")
    );
    assert!(
        bad_input(&stamp(&pr2_args(
            urdf,
            srdf,
            &["--fk", "r_elbow_flex_joint=1"]
        )))
        .contains("outside its limits")
    );
    assert!(
        bad_input(&stamp(&pr2_args(
            urdf,
            srdf,
            &["--fk", "r_elbow_flex_joint"]
        )))
        .contains("NAME=VALUE")
    );
    assert!(bad_input(&stamp(&["robot", "/nonexistent/robot.urdf"])).contains("cannot read"));

    let dir = tempfile::tempdir().expect("tempdir");
    let write = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).expect("write");
        path.to_str().expect("utf-8").to_owned()
    };
    let malformed = write(
        "malformed.urdf",
        "<robot name=\"r\">\n<link name=\"a\">\n</robot>\n",
    );
    assert!(bad_input(&stamp(&["robot", &malformed])).contains("malformed.urdf:3"));
    let cycle = write(
        "cycle.urdf",
        r#"<robot name="c"><link name="root"/><link name="x"/><link name="y"/>
<joint name="xy" type="fixed"><parent link="x"/><child link="y"/></joint>
<joint name="yx" type="fixed"><parent link="y"/><child link="x"/></joint></robot>"#,
    );
    assert!(bad_input(&stamp(&["robot", &cycle])).contains("cycle"));
    let missing = write(
        "missing.urdf",
        r#"<robot name="m"><link name="a"/>
<joint name="j" type="fixed"><parent link="a"/><child link="ghost"/></joint></robot>"#,
    );
    assert!(bad_input(&stamp(&["robot", &missing])).contains("missing link 'ghost'"));
    let mesh = write(
        "mesh.urdf",
        r#"<robot name="m"><link name="a"><collision><geometry><mesh filename="package://p/m.stl"/></geometry></collision></link></robot>"#,
    );
    assert!(bad_input(&stamp(&["robot", &mesh])).contains("not found"));
    let fallback = stamp(&["robot", &mesh, "--allow-missing-meshes", "--json"]);
    assert!(fallback.status.success());
    assert!(String::from_utf8_lossy(&fallback.stderr).contains("warning"));
    let bad_srdf = write(
        "bad.srdf",
        "<robot name=\"m\"><group name=\"g\"><joint name=\"nope\"/></group></robot>",
    );
    assert!(
        bad_input(&stamp(&["robot", urdf, "--srdf", &bad_srdf])).contains("unknown joint 'nope'")
    );
}
