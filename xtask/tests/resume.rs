//! `cargo xtask repro` and `sweep` killed part-way and resumed give the runs of an uninterrupted
//! run (iteration budget), and `--jobs 1` gives the same runs as `--jobs 2`.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[path = "../src/testing.rs"]
mod testing;

use testing::deterministic_columns;

fn xtask() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_xtask"));
    command.stdin(Stdio::null());
    command
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn run_to_end(args: &[&str]) -> String {
    let out = xtask().args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "xtask {args:?}: {stderr}");
    stderr
}

/// Starts `xtask ARGS`, kills it once its journal holds `lines` runs, and returns how many it
/// holds once killed.
fn kill_part_way(args: &[&str], journal: &Path, lines: usize) -> usize {
    let mut child = xtask()
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    let held = loop {
        let held = std::fs::read_to_string(journal).map_or(0, |t| t.lines().count());
        if held >= lines {
            break held;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "xtask {args:?} ended before it was killed"
        );
        assert!(started.elapsed() < Duration::from_secs(600), "no progress");
        std::thread::sleep(Duration::from_millis(5));
    };
    child.kill().unwrap();
    child.wait().unwrap();
    // A run may have ended between the count and the kill: count again, whole lines only.
    let text = std::fs::read_to_string(journal).unwrap();
    let after = text.matches('\n').count();
    assert!(after >= held);
    after
}

/// `args` as the `&str`s a command line takes.
fn strs(args: &[String]) -> Vec<&str> {
    args.iter().map(String::as_str).collect()
}

/// Kills `xtask ARGS` (8 runs, written to `out`) part-way, checks that it left no runs.csv, and
/// returns how many runs it had journaled.
fn kill_half_way(args: &[&str], out: &Path, command: &str) -> usize {
    let held = kill_part_way(args, &out.join("runs.journal"), 4);
    assert!((4..8).contains(&held), "{held} of 8 runs journaled");
    assert!(
        !out.join("runs.csv").exists(),
        "a killed {command} wrote runs.csv"
    );
    held
}

/// Resumes the killed `xtask ARGS` and checks that it kept the `held` runs it had journaled.
fn resume_after_kill(args: &[&str], held: usize) {
    let mut resumed = args.to_vec();
    resumed.push("--resume");
    let stderr = run_to_end(&resumed);
    assert!(
        stderr.contains(&format!("resuming: {held} of 8 runs already finished")),
        "{stderr}"
    );
}

#[test]
fn a_killed_repro_resumes_to_the_uninterrupted_runs() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    let cut = dir.path().join("cut");
    let common = [
        "repro",
        "--quick",
        "--env",
        "office2",
        "--runs",
        "4",
        "--fixtures",
    ];
    let fixtures = workspace().join("fixtures");
    let args = |out: &Path, jobs: &str| -> Vec<String> {
        common
            .iter()
            .map(|s| s.to_string())
            .chain([fixtures.display().to_string()])
            .chain([
                "--out".into(),
                out.display().to_string(),
                "--jobs".into(),
                jobs.into(),
            ])
            .collect()
    };
    run_to_end(&strs(&args(&whole, "2")));

    let cut_args = args(&cut, "1");
    let held = kill_half_way(&strs(&cut_args), &cut, "repro");
    assert!(
        std::fs::read_dir(&cut).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .ends_with(".tmp")),
        "a temporary file was left behind"
    );

    resume_after_kill(&strs(&cut_args), held);
    assert!(!cut.join("runs.journal").exists());
    // The same runs as the uninterrupted repro on two threads: resumable and thread-independent.
    assert_eq!(
        deterministic_columns(&read(&cut.join("runs.csv"))),
        deterministic_columns(&read(&whole.join("runs.csv")))
    );
}

#[test]
fn a_killed_sweep_resumes_to_the_uninterrupted_runs() {
    let dir = tempfile::tempdir().unwrap();
    let problem = workspace().join("fixtures/office2/problem.toml");
    let problem = problem.to_str().unwrap();
    let args = |out: &Path, jobs: &'static str| -> Vec<String> {
        [
            "sweep",
            problem,
            "--selector",
            "dijkstra",
            "--selector",
            "mdp",
            "--runs",
            "4",
            "--iterations",
            "1000",
            "--jobs",
            jobs,
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([out.display().to_string()])
        .collect()
    };
    let whole = dir.path().join("whole");
    run_to_end(&strs(&args(&whole, "2")));

    let cut = dir.path().join("cut");
    let cut_args = args(&cut, "1");
    let held = kill_half_way(&strs(&cut_args), &cut, "sweep");

    // A resume with other settings keeps nothing.
    let other_out = dir.path().join("other");
    std::fs::create_dir_all(&other_out).unwrap();
    std::fs::copy(cut.join("runs.journal"), other_out.join("runs.journal")).unwrap();
    let mut other_args = args(&other_out, "1");
    let budget = other_args.iter().position(|a| a == "1000").unwrap();
    other_args[budget] = "999".into();
    other_args.push("--resume".into());
    let stderr = run_to_end(&strs(&other_args));
    assert!(!stderr.contains("resuming"), "{stderr}");

    resume_after_kill(&strs(&cut_args), held);
    assert_eq!(
        deterministic_columns(&read(&cut.join("runs.csv"))),
        deterministic_columns(&read(&whole.join("runs.csv")))
    );
    assert_eq!(
        read(&cut.join("sweep.json")),
        read(&whole.join("sweep.json"))
    );
}

#[test]
fn repro_runs_are_the_same_on_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let fixtures = workspace().join("fixtures");
    let fixtures = fixtures.to_str().unwrap();
    let mut csvs = Vec::new();
    for jobs in ["1", "2"] {
        let out = dir.path().join(jobs);
        let out_text = out.display().to_string();
        run_to_end(&[
            "repro",
            "--quick",
            "--env",
            "motivating",
            "--env",
            "office1",
            "--runs",
            "3",
            "--selector",
            "dijkstra",
            "--selector",
            "mdp",
            "--selector",
            "mdp-lookahead",
            "--fixtures",
            fixtures,
            "--jobs",
            jobs,
            "--out",
            &out_text,
        ]);
        csvs.push(deterministic_columns(&read(&out.join("runs.csv"))));
    }
    assert_eq!(csvs[0].len(), 1 + 2 * 3 * 3);
    assert_eq!(csvs[0], csvs[1]);
}
