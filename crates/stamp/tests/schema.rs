//! The JSON Schemas in `docs/schema/` describe what the commands print: every bundled fixture's
//! `stamp solve --json` (with and without `--report`, with and without a solution), every bundled
//! MDP's `stamp mdp --json`, and the PR2's `stamp robot --json` and `--fk` validate against them.
//! A key or a type that changes without its schema fails here.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn schema(name: &str) -> jsonschema::Validator {
    let path = root()
        .join("docs/schema")
        .join(format!("{name}.schema.json"));
    let text = std::fs::read_to_string(&path).expect("the schema is readable");
    let schema: Value = serde_json::from_str(&text).expect("the schema is JSON");
    jsonschema::draft202012::new(&schema).expect("the schema is a valid draft 2020-12 schema")
}

/// Runs `stamp` and parses its stdout; exit 0 or 1 (no solution) are both reports.
fn stamp(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_stamp"))
        .args(args)
        .output()
        .expect("the stamp binary runs");
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "stamp {args:?}: {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON document")
}

fn assert_valid(validator: &jsonschema::Validator, document: &Value, what: &str) {
    let errors: Vec<String> = validator
        .iter_errors(document)
        .map(|e| format!("{} at {}", e, e.instance_path()))
        .collect();
    assert!(errors.is_empty(), "{what}:\n{}", errors.join("\n"));
}

/// Every problem file the project ships.
fn problems() -> Vec<PathBuf> {
    let fixtures = root().join("fixtures");
    let mut out = Vec::new();
    for dir in [fixtures.clone(), fixtures.join("v1")] {
        for entry in std::fs::read_dir(&dir).expect("the fixtures directory is readable") {
            let problem = entry.expect("a fixtures entry").path().join("problem.toml");
            if problem.is_file() {
                out.push(problem);
            }
        }
    }
    for entry in std::fs::read_dir(fixtures.join("tests")).expect("fixtures/tests is readable") {
        let path = entry.expect("a fixtures/tests entry").path();
        if path.extension().is_some_and(|e| e == "toml") {
            out.push(path);
        }
    }
    out.sort();
    out
}

#[test]
fn every_fixtures_solve_report_matches_its_schema() {
    let validator = schema("solve");
    for problem in problems() {
        let problem = problem.to_str().expect("utf-8 path");
        for selector in ["dijkstra", "mdp"] {
            let args = ["solve", problem, "--selector", selector, "--seed", "1"];
            let report = stamp(&[&args[..], &["--iterations", "1000", "--json"]].concat());
            assert_valid(&validator, &report, &format!("{problem} {selector}"));
        }
    }
}

#[test]
fn a_report_without_a_solution_and_with_the_run_log_matches_the_schema() {
    let validator = schema("solve");
    let dir = tempfile::tempdir().expect("temp dir");
    let html = dir.path().join("run.html");
    let problem = root().join("fixtures/office2/problem.toml");
    // Three iterations a slice and a short MaxT: the run ends without a solution.
    let report = stamp(&[
        "solve",
        problem.to_str().expect("utf-8 path"),
        "--selector",
        "mdp-half",
        "--iterations",
        "3",
        "--dt",
        "0.5",
        "--max-time",
        "5",
        "--json",
        "--report",
        html.to_str().expect("utf-8 path"),
    ]);
    assert!(report["solution"].is_null(), "the run has no solution");
    assert!(report["explanation"].is_object(), "{report}");
    assert!(report["slices"].is_array(), "--report adds the run log");
    assert_valid(&validator, &report, "office2 without a solution");
}

#[test]
fn the_schemas_selectors_are_the_registrys() {
    let text = std::fs::read_to_string(root().join("docs/schema/solve.schema.json")).unwrap();
    let schema: Value = serde_json::from_str(&text).unwrap();
    let mut listed: Vec<&str> = schema["properties"]["selector"]["enum"]
        .as_array()
        .expect("the selector is an enum")
        .iter()
        .map(|v| v.as_str().expect("a name"))
        .collect();
    let mut registry: Vec<&str> = stamp_core::select::SELECTORS
        .iter()
        .map(|e| e.name)
        .collect();
    listed.sort_unstable();
    registry.sort_unstable();
    assert_eq!(listed, registry);
}

#[test]
fn a_report_missing_a_key_is_rejected() {
    let validator = schema("solve");
    let problem = root().join("fixtures/motivating/problem.toml");
    let mut report = stamp(&[
        "solve",
        problem.to_str().expect("utf-8 path"),
        "--iterations",
        "1000",
        "--json",
    ]);
    assert!(validator.is_valid(&report));
    report.as_object_mut().unwrap().remove("metrics");
    assert!(!validator.is_valid(&report), "metrics is required");
    report["metrics"] = Value::String("fast".into());
    assert!(!validator.is_valid(&report), "metrics is an object");
}

#[test]
fn every_bundled_mdps_solution_matches_its_schema() {
    let validator = schema("mdp");
    for entry in std::fs::read_dir(root().join("fixtures/mdp")).expect("fixtures/mdp") {
        let path = entry.expect("an entry").path();
        let path = path.to_str().expect("utf-8 path");
        assert_valid(&validator, &stamp(&["mdp", path, "--json"]), path);
    }
}

#[test]
fn the_pr2s_robot_summary_and_poses_match_their_schema() {
    let validator = schema("robot");
    let urdf = root().join("fixtures/pr2/pr2.urdf");
    let srdf = root().join("fixtures/pr2/pr2.srdf");
    let (urdf, srdf) = (urdf.to_str().unwrap(), srdf.to_str().unwrap());
    let summary = stamp(&["robot", urdf, "--srdf", srdf, "--json"]);
    assert_valid(&validator, &summary, "robot --json");
    let fk = stamp(&["robot", urdf, "--srdf", srdf, "--fk", "base_x=1"]);
    assert_valid(&validator, &fk, "robot --fk");
}
