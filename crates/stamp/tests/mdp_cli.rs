//! `stamp mdp` end to end: fixtures, flags, JSON output, and every bad-file case (exit status 2).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/mdp")
        .join(name)
}

fn stamp_mdp(file: &Path, flags: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stamp"))
        .arg("mdp")
        .arg(file)
        .args(flags)
        .output()
        .expect("the stamp binary runs")
}

fn json(output: &Output) -> serde_json::Value {
    serde_json::from_slice(&output.stdout).expect("stdout is one JSON object")
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// Writes `text` to a temporary file and runs `stamp mdp` on it.
fn run_text(text: &str, flags: &[&str]) -> Output {
    let mut file = tempfile::NamedTempFile::new().unwrap();
    file.write_all(text.as_bytes()).unwrap();
    stamp_mdp(file.path(), flags)
}

/// The problem must be rejected with exit status 2 and one stderr line containing `needle`.
fn assert_bad(text: &str, flags: &[&str], needle: &str) {
    let output = run_text(text, flags);
    let message = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{text}: {message}");
    assert_eq!(message.trim_end().lines().count(), 1, "{message}");
    assert!(message.contains(needle), "{message:?} lacks {needle:?}");
    assert!(output.stdout.is_empty());
}

#[test]
fn detour_json_output_has_the_documented_keys() {
    let output = stamp_mdp(&fixture("detour.json"), &["--json"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let report = json(&output);
    assert_eq!(report["solver"], "dag");
    assert_eq!(report["iterations"], 1);
    assert_eq!(report["converged"], true);
    assert!(report["solve_seconds"].as_f64().unwrap() >= 0.0);
    assert_eq!(report["policy"]["ROOT"], "base");
    assert_eq!(report["policy"]["r2"], serde_json::Value::Null);
    assert_eq!(report["values"]["Fail"], 0.0);
    // r1 → r2 by hand: 0.81·6894 + 0.19·(−10000).
    let r1 = report["values"]["r1"].as_f64().unwrap();
    assert!((r1 - (0.81 * 6894.0 - 1900.0)).abs() < 1e-9, "{r1}");
}

#[test]
fn every_solver_flag_gives_the_same_policy() {
    let file = fixture("retry-loop.json");
    let reference = json(&stamp_mdp(&file, &["--json", "--solver", "pi"]));
    for solver in ["auto", "vi", "gs"] {
        let output = stamp_mdp(&file, &["--json", "--solver", solver, "--epsilon", "1e-9"]);
        assert!(output.status.success(), "{solver}: {}", stderr(&output));
        let report = json(&output);
        assert_eq!(report["policy"], reference["policy"], "{solver}");
        let (a, b) = (&report["values"]["start"], &reference["values"]["start"]);
        assert!((a.as_f64().unwrap() - b.as_f64().unwrap()).abs() < 1e-6);
    }
    assert_eq!(json(&stamp_mdp(&file, &["--json"]))["solver"], "vi");
}

#[test]
fn gamma_flag_overrides_the_file() {
    let file = fixture("one-step.json");
    let default = json(&stamp_mdp(&file, &["--json"]));
    let expected = 0.45 * -0.15 + 0.55 * -10000.0;
    assert!((default["values"]["ROOT"].as_f64().unwrap() - expected).abs() < 1e-9);
    // A one-step MDP has the same values for any γ; a two-step one does not.
    let detour = fixture("detour.json");
    let g95 = json(&stamp_mdp(&detour, &["--json"]))["values"]["ROOT"].as_f64();
    let g50 = json(&stamp_mdp(&detour, &["--json", "--gamma", "0.5"]))["values"]["ROOT"].as_f64();
    assert_ne!(g95, g50);
    let gamma_one = stamp_mdp(&detour, &["--json", "--gamma", "1"]);
    assert!(gamma_one.status.success());
}

#[test]
fn readable_table_lists_every_state() {
    let output = stamp_mdp(&fixture("detour.json"), &[]);
    assert!(output.status.success());
    let text = String::from_utf8(output.stdout).unwrap();
    assert!(
        text.starts_with("solver dag, 1 iteration(s), converged"),
        "{text}"
    );
    for state in ["ROOT", "r0", "r1", "r2", "Fail"] {
        assert!(
            text.lines().any(|l| l.starts_with(state)),
            "{state} missing:\n{text}"
        );
    }
    assert!(text.contains("(terminal)"));
}

#[test]
fn iteration_cap_is_reported_with_exit_status_one() {
    let output = stamp_mdp(
        &fixture("retry-loop.json"),
        &["--json", "--max-iterations", "3"],
    );
    assert_eq!(output.status.code(), Some(1));
    let report = json(&output);
    assert_eq!(report["iterations"], 3);
    assert_eq!(report["converged"], false);
    assert!(stderr(&output).contains("did not converge within 3 iterations"));
}

#[test]
fn backward_induction_on_a_cycle_is_bad_input() {
    let output = stamp_mdp(&fixture("retry-loop.json"), &["--solver", "dag"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("lies on the cycle start -> start"));
    let unknown = stamp_mdp(&fixture("retry-loop.json"), &["--solver", "fast"]);
    assert_eq!(unknown.status.code(), Some(2));
    assert!(stderr(&unknown).contains("unknown solver 'fast'"));
}

#[test]
fn strict_mode_refuses_unnormalised_rows() {
    let file = fixture("detour.json");
    let output = stamp_mdp(&file, &["--strict"]);
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("action 'base' of state 'ROOT' sum to 2"));
    assert!(
        stamp_mdp(&fixture("retry-loop.json"), &["--strict"])
            .status
            .success()
    );
}

const GOOD: &str = r#"{"states": ["s", "t"], "terminal": ["t"],
 "actions": [{"state": "s", "name": "go", "outcomes": [{"to": "t", "p": 1, "reward": 1}]}]}"#;

#[test]
fn a_minimal_file_without_gamma_solves() {
    let output = run_text(GOOD, &["--json"]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(json(&output)["values"]["s"], 1.0);
}

#[test]
fn bad_files_exit_with_status_two_naming_the_problem() {
    let missing = stamp_mdp(Path::new("/nonexistent/mdp.json"), &[]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(stderr(&missing).contains("/nonexistent/mdp.json: cannot read"));

    let with = |from: &str, to: &str| GOOD.replacen(from, to, 1);
    let cases: Vec<(String, &str)> = vec![
        ("{\"states\": [".into(), "EOF while parsing"),
        (
            with("\"p\": 1", "\"p\": \"high\""),
            "invalid type: string \"high\", expected f64",
        ),
        (
            with("\"p\": 1", "\"p\": -0.5"),
            "probability -0.5 of outcome 0 of action 'go' of state 's'",
        ),
        (with("\"p\": 1", "\"p\": 1e999"), "number out of range"),
        (
            with("\"reward\": 1", "\"reward\": null"),
            "invalid type: null, expected f64",
        ),
        (
            with("\"p\": 1", "\"p\": 0"),
            "action 'go' of state 's' sum to 0",
        ),
        (
            with("\"to\": \"t\"", "\"to\": \"x\""),
            "outcome 0 goes to unknown state 'x'",
        ),
        (
            with("\"state\": \"s\"", "\"state\": \"q\""),
            "unknown state 'q'",
        ),
        (
            with("[\"s\", \"t\"]", "[\"s\", \"t\", \"s\"]"),
            "duplicate state name 's'",
        ),
        (
            with("\"terminal\": [\"t\"]", "\"terminal\": [\"t\", \"t\"]"),
            "lists state 't' twice",
        ),
        (
            with("\"terminal\": [\"t\"]", "\"terminal\": [\"zz\"]"),
            "unknown state 'zz'",
        ),
        (
            with("\"state\": \"s\"", "\"state\": \"t\""),
            "action 'go' on terminal state 't'",
        ),
        (
            with("\"terminal\": [\"t\"]", "\"terminal\": []"),
            "non-terminal state 't' (index 1) has no actions",
        ),
        (r#"{"states": []}"#.into(), "the MDP has no states"),
        (
            format!("{{\"gamma\": 1.5, {}", &GOOD[1..]),
            "\"gamma\" = 1.5 is not in (0, 1]",
        ),
        (
            format!("{{\"gamma\": 0, {}", &GOOD[1..]),
            "\"gamma\" = 0 is not in (0, 1]",
        ),
        (
            with("\"name\": \"go\"", "\"nam\": \"go\""),
            "unknown field `nam`",
        ),
    ];
    for (text, needle) in &cases {
        assert_bad(text, &[], needle);
    }
    assert_bad(GOOD, &["--gamma", "-1"], "--gamma = -1 is not in (0, 1]");
    assert_bad(
        GOOD,
        &["--epsilon", "-0.1"],
        "--epsilon = -0.1 is not a finite number > 0",
    );
}

#[test]
fn the_one_step_example_without_r0s_action_is_refused() {
    // fixtures/mdp/one-step.json without the action of r0: a non-terminal state with no action.
    let verbatim = r#"{"gamma": 0.95,
 "states": ["ROOT", "r0", "r2", "Fail"],
 "terminal": ["r2", "Fail"],
 "actions": [{"state": "ROOT", "name": "base",
              "outcomes": [{"to": "r2", "p": 0.45, "reward": -0.15},
                           {"to": "Fail", "p": 0.55, "reward": -10000}]}]}"#;
    assert_bad(
        verbatim,
        &[],
        "non-terminal state 'r0' (index 1) has no actions",
    );
}
