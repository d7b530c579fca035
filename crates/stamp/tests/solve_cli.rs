//! `stamp solve` as a user runs it: JSON report keys, selectors, reproducibility, the SVG figure,
//! and the exit statuses for bad problem files, bad flags and unsolvable runs.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn fixture(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(relative)
}

fn stamp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stamp"))
        .args(args)
        .output()
        .expect("the stamp binary runs")
}

fn motivating() -> String {
    fixture("motivating/problem.toml").display().to_string()
}

fn solve_json(extra: &[&str]) -> (Output, Value) {
    let problem = motivating();
    let mut args = vec![
        "solve",
        problem.as_str(),
        "--iterations",
        "300",
        "--seed",
        "1",
        "--json",
    ];
    args.extend_from_slice(extra);
    let out = stamp(&args);
    let json: Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "stdout is not JSON ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    });
    (out, json)
}

fn task_path(json: &Value) -> Vec<String> {
    let edges = json["solution"]["edges"].as_array().expect("edges");
    let mut path = vec![edges[0]["from"].as_str().expect("from").to_string()];
    path.extend(
        edges
            .iter()
            .map(|e| e["to"].as_str().expect("to").to_string()),
    );
    path
}

/// The report without the measured timings and memory, which vary between runs.
fn without_measurements(mut json: Value) -> Value {
    let metrics = json["metrics"].as_object_mut().expect("metrics");
    for key in ["time", "mem", "pct"] {
        assert!(metrics.remove(key).is_some(), "metrics.{key} present");
    }
    json
}

fn stderr_of(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn json_report_has_the_documented_keys() {
    let (out, json) = solve_json(&[]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr_of(&out));
    assert_eq!(json["selector"], "mdp");
    assert_eq!(json["seed"], 1);
    let metrics = &json["metrics"];
    for key in ["time", "mem", "pct", "length", "prob"] {
        assert!(
            metrics[key].is_f64(),
            "metrics.{key} is a number: {}",
            metrics[key]
        );
    }
    assert!(metrics["slices"].as_u64().is_some_and(|s| s >= 1));
    let solution = &json["solution"];
    let names = solution["joint_names"].as_array().expect("joint_names");
    let initial = solution["initial_state"].as_array().expect("initial_state");
    assert_eq!(names.len(), initial.len(), "one name per state value");
    assert_eq!(
        names[..3],
        ["base_x", "base_y", "base_theta"],
        "the base comes first"
    );
    let edges = solution["edges"].as_array().expect("edges");
    assert!(!edges.is_empty());
    for edge in edges {
        for key in ["from", "to"] {
            assert!(edge[key].is_string(), "edge.{key}");
        }
        assert!(edge["space"].as_array().is_some_and(|s| !s.is_empty()));
        let moved = edge["moved_joints"].as_array().expect("moved_joints");
        for joint in moved {
            assert!(names.contains(joint), "{joint} is one of joint_names");
        }
        let space: Vec<&str> = edge["space"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap())
            .collect();
        if space.contains(&"base") {
            for base in ["base_x", "base_y", "base_theta"] {
                assert!(moved.iter().any(|j| j == base), "a base edge moves {base}");
            }
        }
        let states = edge["states"].as_array().expect("states");
        assert!(states.len() >= 2);
        for s in states {
            assert_eq!(
                s.as_array().expect("state").len(),
                names.len(),
                "full states"
            );
        }
        let p = edge["probability"].as_f64().expect("probability");
        assert!((0.0..=1.0).contains(&p));
        assert!(edge["length"].as_f64().is_some_and(|l| l >= 0.0));
    }
    assert_eq!(task_path(&json), ["ROOT", "r0", "r1", "r2"]);
}

#[test]
fn dijkstra_takes_the_direct_route() {
    let (out, json) = solve_json(&["--selector", "dijkstra"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr_of(&out));
    assert_eq!(json["selector"], "dijkstra");
    assert_eq!(task_path(&json), ["ROOT", "r2"]);
}

#[test]
fn the_same_command_gives_the_same_json() {
    let (a, ja) = solve_json(&[]);
    let (b, jb) = solve_json(&[]);
    assert_eq!(a.status.code(), Some(0));
    assert_eq!(b.status.code(), Some(0));
    assert_eq!(without_measurements(ja), without_measurements(jb));
}

#[test]
fn readable_output_shows_the_task_path_and_metrics() {
    let problem = motivating();
    let out = stamp(&["solve", &problem, "--iterations", "300", "--seed", "1"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr_of(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("task path ROOT → r0 → r1 → r2"), "{text}");
    assert!(text.contains("slices"), "{text}");
    // Units: seconds, megabytes, milliseconds, the mixed length and the kind of prob.
    for unit in [
        " s   mem ",
        " MB   pct ",
        " ms   length ",
        " m+rad   prob ",
        "(length-weighted)",
    ] {
        assert!(text.contains(unit), "{unit:?} in {text}");
    }
}

#[test]
fn unwritable_outputs_are_refused_before_planning() {
    let problem = motivating();
    for flag in ["--svg", "--png", "--trajectory", "--report"] {
        let out = stamp(&["solve", &problem, flag, "/nonexistent/dir/out.json"]);
        assert_eq!(out.status.code(), Some(2), "{flag}: {}", stderr_of(&out));
        let stderr = stderr_of(&out);
        assert!(
            stderr.contains(flag) && stderr.contains("/nonexistent/dir/out.json"),
            "{stderr}"
        );
        assert!(
            out.stdout.is_empty(),
            "{flag}: nothing planned, nothing printed"
        );
    }
    let out = stamp(&["solve", &problem, "--json=/nonexistent/dir/out.json"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr_of(&out));
    let out = stamp(&["solve", &problem, "--trajectory", "/tmp/out.txt"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr_of(&out).contains("unknown trajectory format"));
}

#[test]
fn json_to_a_file_leaves_the_summary_on_stdout() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("run.json");
    let (_, printed) = solve_json(&[]);
    let problem = motivating();
    let arg = format!("--json={}", file.display());
    let out = stamp(&[
        "solve",
        &problem,
        "--iterations",
        "300",
        "--seed",
        "1",
        &arg,
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr_of(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("task path ROOT"));
    let written: Value = serde_json::from_slice(&std::fs::read(&file).unwrap()).unwrap();
    assert_eq!(without_measurements(written), without_measurements(printed));
}

#[test]
fn the_trajectory_is_written_in_all_three_formats_alike() {
    let dir = tempfile::tempdir().expect("temp dir");
    let problem = motivating();
    let mut points = Vec::new();
    for ext in ["csv", "json", "yaml"] {
        let file = dir.path().join(format!("plan.{ext}"));
        let out = stamp(&[
            "solve",
            &problem,
            "--iterations",
            "300",
            "--seed",
            "1",
            "--trajectory",
            file.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(0), "{ext}: {}", stderr_of(&out));
        let text = std::fs::read_to_string(&file).expect("written");
        points.push(match ext {
            "csv" => {
                assert!(
                    text.starts_with("time_from_start,base_x/position,"),
                    "{ext}"
                );
                text.lines().count() - 1
            }
            "json" => {
                let json: Value = serde_json::from_str(&text).expect("JSON");
                assert_eq!(json["joint_names"][0], "base_x");
                json["points"].as_array().unwrap().len()
            }
            _ => {
                assert!(text.starts_with("joint_names:"), "{ext}");
                text.matches("time_from_start:").count()
            }
        });
    }
    assert!(points[0] > 10, "{points:?}");
    assert!(points.iter().all(|n| *n == points[0]), "{points:?}");
}

#[test]
fn svg_and_png_write_the_same_figure() {
    let dir = tempfile::tempdir().expect("temp dir");
    let svg = dir.path().join("run.svg");
    let png = dir.path().join("run.png");
    let (out, _) = solve_json(&[
        "--svg",
        svg.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr_of(&out));
    let text = std::fs::read_to_string(&svg).expect("the SVG was written");
    let doc = roxmltree::Document::parse(&text).expect("the SVG is well-formed");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    let has = |tag: &str| doc.descendants().any(|n| n.has_tag_name(tag));
    assert!(has("image") && has("polygon") && has("polyline"), "{text}");
    let legend = doc
        .descendants()
        .filter_map(|n| n.text())
        .any(|t| t.starts_with("mdp (prob "));
    assert!(legend, "the run's legend entry names its selector and prob");

    let bytes = std::fs::read(&png).expect("the PNG was written");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "a PNG signature");
    let be = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
    let size = |name: &str| -> f64 { root.attribute(name).unwrap().parse().unwrap() };
    // IHDR: width and height at bytes 16 and 20, 1.5 PNG pixels per SVG unit.
    assert_eq!(be(16), (size("width") * 1.5).ceil() as u32);
    assert_eq!(be(20), (size("height") * 1.5).ceil() as u32);
}

#[test]
fn a_bad_problem_file_exits_2_with_one_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = std::fs::read_to_string(fixture("tests/minimal.toml")).expect("fixture");
    let broken = text.replacen("dt = 0.5", "dt = -0.5", 1);
    assert_ne!(broken, text);
    let path = dir.path().join("broken.toml");
    std::fs::write(&path, broken).expect("writes");
    let out = stamp(&["solve", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = stderr_of(&out);
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("broken.toml:"), "{stderr}");
    assert!(stderr.contains("parameters.dt"), "{stderr}");
    assert!(out.stdout.is_empty());

    let missing = dir.path().join("missing.toml");
    let out = stamp(&["solve", missing.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(stderr_of(&out).trim_end().lines().count(), 1);
}

#[test]
fn an_unsolvable_run_exits_1_with_a_null_solution() {
    let problem = motivating();
    let out = stamp(&[
        "solve",
        &problem,
        "--iterations",
        "1",
        "--max-time",
        "0.01",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr_of(&out));
    let json: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert!(json["solution"].is_null());
    assert!(json["metrics"]["length"].is_null());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("\"solution\": null"), "{stdout}");
    assert!(stderr_of(&out).contains("no solution"));

    let unreachable = fixture("tests/walled-off.toml").display().to_string();
    let out = stamp(&["solve", &unreachable, "--iterations", "300"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr_of(&out));
}

#[test]
fn bad_flag_values_exit_2() {
    let problem = motivating();
    for flags in [
        &["--dt", "-1"][..],
        &["--dt=-1"],
        &["--dt", "0"],
        &["--max-time", "nan"],
        &["--selector", "astar"],
        &["--iterations", "0"],
        &["--seed", "-3"],
    ] {
        let mut args = vec!["solve", problem.as_str()];
        args.extend_from_slice(flags);
        let out = stamp(&args);
        assert_eq!(out.status.code(), Some(2), "{flags:?}: {}", stderr_of(&out));
        assert!(out.stdout.is_empty(), "{flags:?}");
    }
}

#[test]
fn trace_prints_proposals_on_stderr_and_leaves_the_report_alone() {
    let (quiet, quiet_json) = solve_json(&[]);
    let (traced, traced_json) = solve_json(&["--trace"]);
    let times = |mut v: Value| {
        v["metrics"]["time"] = Value::Null;
        v["metrics"]["pct"] = Value::Null;
        v["metrics"]["mem"] = Value::Null;
        v
    };
    assert_eq!(times(quiet_json), times(traced_json));
    assert!(!String::from_utf8_lossy(&quiet.stderr).contains("P = "));
    let stderr = String::from_utf8_lossy(&traced.stderr);
    assert!(stderr.contains("P = ROOT -> "), "{stderr}");
    // RUST_LOG selects the same events without the flag.
    let problem = motivating();
    let out = Command::new(env!("CARGO_BIN_EXE_stamp"))
        .args(["solve", &problem, "--iterations", "300", "--seed", "1"])
        .env("RUST_LOG", "stamp_core=debug")
        .output()
        .expect("the stamp binary runs");
    assert!(String::from_utf8_lossy(&out.stderr).contains("P = ROOT -> "));
}

/// The report's embedded run data.
fn report_data(html: &str) -> Value {
    let start = html
        .find(r#"<script id="run-data" type="application/json">"#)
        .expect("the run data");
    let body = &html[start..];
    let body = &body[body.find('>').unwrap() + 1..body.find("</script>").unwrap()];
    serde_json::from_str(body).expect("the run data is JSON")
}

#[test]
fn a_report_of_a_run_to_max_t_is_self_contained_and_small() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("run.html");
    let problem = fixture("office2/problem.toml").display().to_string();
    let out = stamp(&[
        "solve",
        &problem,
        // With three iterations a slice, the default's budget guard completes a chain in about
        // 60 slices; the constant-h variant keeps exploring to MaxT.
        "--selector",
        "mdp-half",
        "--iterations",
        "3",
        "--dt",
        "0.5",
        "--max-time",
        "150",
        "--report",
        file.to_str().unwrap(),
    ]);
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "{}",
        stderr_of(&out)
    );
    let html = std::fs::read_to_string(&file).expect("the report is written");
    assert!(html.len() < 5_000_000, "{} bytes", html.len());
    // Nothing is fetched: the only URL is the SVG namespace.
    let urls = html.matches("http").count();
    assert_eq!(
        urls,
        html.matches("http://www.w3.org/2000/svg").count(),
        "no external URL"
    );
    assert!(!html.contains(" src="), "no external script or image");
    let data = report_data(&html);
    let slices = data["slices"].as_array().expect("slices");
    // A run to MaxT of 300 nominal slices; infeasible marks are records that run no slice.
    assert!(slices.len() >= 300, "{} records", slices.len());
    assert_eq!(slices.last().unwrap()["slice"], 300);
    for s in slices {
        assert!(s["proposal"].as_array().is_some_and(|p| !p.is_empty()));
        assert!(s["edge"]["option"].is_string() && s["outcome"]["kind"].is_string());
        assert!(s["edge_time"].as_f64().is_some());
    }
    assert!(
        data["regions"]
            .as_array()
            .unwrap()
            .iter()
            .all(|r| r["label"] != "ROOT")
    );
}

#[test]
fn a_run_without_a_solution_explains_itself_in_text_and_json() {
    let problem = fixture("tests/walled-off.toml").display().to_string();
    let out = stamp(&["solve", &problem, "--iterations", "300"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr_of(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("most promising route: ROOT -> pen"), "{text}");
    assert!(text.contains("ROOT -> pen: 10 slices"), "{text}");
    let out = stamp(&["solve", &problem, "--iterations", "300", "--json"]);
    assert_eq!(out.status.code(), Some(1));
    let json: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert!(json["solution"].is_null());
    assert!(json["explanation"].is_object(), "{json}");
    // A solved run has none.
    let (_, solved) = solve_json(&[]);
    assert!(solved.get("explanation").is_none());
}

#[test]
fn a_mesh_replaced_under_allow_missing_meshes_is_warned_about() {
    let dir = tempfile::tempdir().expect("tempdir");
    // The bundled PR2 with one more link whose mesh no package holds.
    let urdf = std::fs::read_to_string(fixture("pr2/pr2.urdf")).expect("pr2.urdf");
    let extra = r#"<link name="sensor_mount"><collision><geometry><mesh filename="package://absent_pkg/mount.stl"/></geometry></collision></link>
<joint name="sensor_mount_joint" type="fixed"><parent link="head_tilt_link"/><child link="sensor_mount"/><origin xyz="0 0 0.5"/></joint>
</robot>"#;
    let urdf = urdf.replacen("</robot>", extra, 1);
    std::fs::write(dir.path().join("robot.urdf"), urdf).expect("write urdf");
    let minimal = std::fs::read_to_string(fixture("tests/minimal.toml")).expect("minimal");
    let srdf = fixture("pr2/pr2.srdf");
    let robot_table = format!(
        "[robot]\nurdf = \"robot.urdf\"\nsrdf = {:?}\nallow_missing_meshes = true\n",
        srdf.display().to_string()
    );
    let problem = minimal.replacen("[robot]\n", &robot_table, 1);
    let path = dir.path().join("problem.toml");
    std::fs::write(&path, problem).expect("write problem");

    let path = path.display().to_string();
    let out = stamp(&["solve", &path, "--iterations", "300", "--json"]);
    let stderr = stderr_of(&out);
    assert_eq!(out.status.code(), Some(0), "stderr: {stderr}");
    assert!(
        stderr.contains("warning") && stderr.contains("absent_pkg/mount.stl"),
        "the replaced mesh is named: {stderr}"
    );
    let _: Value = serde_json::from_slice(&out.stdout).expect("stdout stays one JSON document");

    let strict = dir.path().join("strict.toml");
    let text = std::fs::read_to_string(&path).expect("read back");
    std::fs::write(&strict, text.replace("allow_missing_meshes = true\n", "")).expect("write");
    let refused = stamp(&[
        "solve",
        &strict.display().to_string(),
        "--iterations",
        "300",
    ]);
    assert_eq!(
        refused.status.code(),
        Some(2),
        "without the flag the mesh is bad input"
    );
    assert!(
        stderr_of(&refused).contains("absent_pkg"),
        "{}",
        stderr_of(&refused)
    );
}

#[test]
fn a_fixed_base_trajectory_lists_only_the_joints_that_move() {
    let dir = tempfile::tempdir().expect("tempdir");
    let csv = dir.path().join("arm.csv");
    let problem = fixture("arm/problem.toml").display().to_string();
    let out = stamp(&[
        "solve",
        &problem,
        "--iterations",
        "1000",
        "--trajectory",
        &csv.display().to_string(),
    ]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr_of(&out));
    let text = std::fs::read_to_string(&csv).expect("the trajectory is written");
    let header = text.lines().next().expect("a header");
    assert!(
        header.starts_with("time_from_start,shoulder_pan/position,"),
        "{header}"
    );
    assert!(
        !header.contains("base_"),
        "the fixed base is not a joint: {header}"
    );
}
