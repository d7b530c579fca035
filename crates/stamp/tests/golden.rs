//! Golden files: `stamp solve --json` on every bundled problem, with every selector and seeds 1–5
//! under the iteration budget, prints exactly what `tests/golden/<problem>.jsonl` holds, times
//! aside. A refactoring that claims to leave behaviour unchanged must keep this test green;
//! a change that means to alter behaviour re-blesses the files (`STAMP_BLESS=1 cargo test -p
//! stamp --test golden`) and says why in its commit.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The metrics that measure the machine rather than the run: excluded from the comparison.
const MEASURED: [&str; 3] = ["time", "mem", "pct"];
const SEEDS: std::ops::RangeInclusive<u64> = 1..=5;
const ITERATIONS: &str = "1000";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Every problem file the project ships, by a short name for its golden file.
fn problems() -> Vec<(String, PathBuf)> {
    let fixtures = root().join("fixtures");
    let mut out = Vec::new();
    // The paper's environments, and their earlier reconstructions under `v1/`.
    for (dir, prefix) in [(fixtures.clone(), ""), (fixtures.join("v1"), "v1-")] {
        for entry in std::fs::read_dir(&dir).expect("the fixtures directory is readable") {
            let dir = entry.expect("a fixtures entry").path();
            let problem = dir.join("problem.toml");
            if problem.is_file() {
                let name = dir.file_name().unwrap().to_string_lossy();
                out.push((format!("{prefix}{name}"), problem));
            }
        }
    }
    for entry in std::fs::read_dir(fixtures.join("tests")).expect("fixtures/tests is readable") {
        let path = entry.expect("a fixtures/tests entry").path();
        if path.extension().is_some_and(|e| e == "toml") {
            let name = format!("tests-{}", path.file_stem().unwrap().to_string_lossy());
            out.push((name, path));
        }
    }
    out.sort();
    out
}

/// One run's report with the measured metrics removed, as one compact JSON line.
fn run(problem: &Path, selector: &str, seed: u64) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_stamp"))
        .arg("solve")
        .arg(problem)
        .args(["--selector", selector, "--seed", &seed.to_string()])
        .args(["--iterations", ITERATIONS, "--json"])
        .output()
        .expect("the stamp binary runs");
    let code = out.status.code();
    assert!(
        matches!(code, Some(0 | 1)),
        "{} --selector {selector} --seed {seed}: exit {code:?}: {}",
        problem.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let mut report: Value = serde_json::from_slice(&out.stdout).expect("--json prints JSON");
    let metrics = report["metrics"]
        .as_object_mut()
        .expect("the report has metrics");
    for key in MEASURED {
        metrics.remove(key);
    }
    // The explanation of a run without a solution is derived from the run, an output added
    // beside the behaviour these files record; its own tests are in solve_cli.rs.
    report.as_object_mut().map(|r| r.remove("explanation"));
    serde_json::to_string(&report).expect("a JSON value serialises")
}

fn lines_for(problem: &Path) -> Vec<String> {
    let mut lines = Vec::new();
    for kind in stamp_core::SelectorKind::ALL {
        for seed in SEEDS {
            lines.push(run(problem, kind.name(), seed));
        }
    }
    lines
}

#[test]
fn every_bundled_problem_solves_exactly_as_its_golden_file_says() {
    let golden_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let bless = std::env::var_os("STAMP_BLESS").is_some();
    let mut differing = Vec::new();
    for (name, problem) in problems() {
        let lines = lines_for(&problem);
        let path = golden_dir.join(format!("{name}.jsonl"));
        if bless {
            std::fs::create_dir_all(&golden_dir).expect("the golden directory can be made");
            std::fs::write(&path, lines.join("\n") + "\n").expect("a golden file can be written");
            continue;
        }
        let expected = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{}: {e} (bless with STAMP_BLESS=1)", path.display()));
        let expected: Vec<&str> = expected.lines().collect();
        if expected.len() != lines.len() {
            differing.push(format!(
                "{name}: {} runs, golden file has {}",
                lines.len(),
                expected.len()
            ));
            continue;
        }
        for (got, want) in lines.iter().zip(expected) {
            if got != want {
                differing.push(format!("{name}:\n  got  {got:.300}\n  want {want:.300}"));
                break;
            }
        }
    }
    assert!(
        differing.is_empty(),
        "behaviour changed on {} problem(s):\n{}",
        differing.len(),
        differing.join("\n")
    );
}
