//! The `stamp` binary the fuzzer runs, and the regression inputs of its findings:
//! `fixtures/tests/bad/` holds one file per finding (its kind from its extension, run as the
//! fuzzer ran it), and each must be refused with exit status 2 and a message.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Builds the workspace's `stamp` binary (debug profile; nothing to do when it is up to date)
/// and returns its path.
pub fn build_stamp(workspace: &Path) -> Result<PathBuf, String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = Command::new(&cargo)
        .args(["build", "--quiet", "-p", "stamp", "--bin", "stamp"])
        .current_dir(workspace)
        .status()
        .map_err(|e| format!("cannot run {}: {e}", Path::new(&cargo).display()))?;
    if !status.success() {
        return Err(format!("cargo build -p stamp failed ({status})"));
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| workspace.join("target"), PathBuf::from);
    let binary = target
        .join("debug")
        .join(format!("stamp{}", std::env::consts::EXE_SUFFIX));
    if binary.is_file() {
        Ok(binary)
    } else {
        Err(format!("{}: not built", binary.display()))
    }
}

#[cfg(test)]
mod tests {
    use std::sync::OnceLock;
    use std::time::Duration;

    use super::super::target::{Ending, Kind, Runner, corpus, prepare};
    use super::*;

    fn bad_dir() -> PathBuf {
        crate::cli::workspace_root().join("fixtures/tests/bad")
    }

    fn runner() -> &'static Runner {
        static RUNNER: OnceLock<Runner> = OnceLock::new();
        RUNNER.get_or_init(|| Runner {
            stamp: build_stamp(&crate::cli::workspace_root()).unwrap(),
            iterations: 50,
            timeout: Duration::from_secs(30),
        })
    }

    /// Runs `fixtures/tests/bad/NAME` as the fuzzer ran it and asserts exit status 2 with a
    /// message.
    fn refused(name: &str) {
        let file = bad_dir().join(name);
        let kind = Kind::of_file(&file).unwrap_or_else(|| panic!("{name}: unknown extension"));
        let input = std::fs::read(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let (_, companions) = corpus(&crate::cli::workspace_root()).unwrap();
        // URDFs and SRDFs are tried both ways the fuzzer runs them.
        for via_problem in [false, true] {
            let dir = tempfile::tempdir().unwrap();
            let args = prepare(dir.path(), kind, &input, &companions, via_problem, 50).unwrap();
            let outcome = runner().run(dir.path(), &args).unwrap();
            assert_eq!(
                outcome.ending,
                Ending::Fine(2),
                "stamp {} on {name}: {}",
                args.join(" "),
                outcome.stderr
            );
            if !matches!(kind, Kind::Urdf | Kind::Srdf) {
                break;
            }
        }
    }

    /// One test per regression file; the unfixed ones are ignored with the reason.
    macro_rules! regressions {
        ($($(#[$attr:meta])* $test:ident => $file:literal,)*) => {
            const LISTED: &[&str] = &[$($file),*];
            $(
                $(#[$attr])*
                #[test]
                fn $test() {
                    refused($file);
                }
            )*
        };
    }

    regressions! {
        #[ignore = "stack overflow (SIGABRT) in the URDF reader of pr2-model: the XML is read without a depth limit"]
        deep_nesting_urdf => "deep-nesting.urdf",
        #[ignore = "stack overflow (SIGABRT) in the SRDF reader of pr2-model: the XML is read without a depth limit"]
        deep_nesting_srdf => "deep-nesting.srdf",
        #[ignore = "panic in stamp-core/src/region.rs:282 (unwrap of NonFinite): a goal tolerance must be finite at load"]
        huge_tolerance => "huge-tolerance.toml",
        #[ignore = "panic in uncertainty/src/plan.rs:212 (subtract with overflow): a PNG map's origin must keep its cells finite"]
        png_origin_1e308 => "png-origin-1e308.toml",
        start_outside_bounds => "start-outside-bounds.toml",
        start_in_collision => "start-in-collision.toml",
        goal_in_box => "goal-in-box.toml",
        region_inside_obstacle => "region-inside-obstacle.toml",
        region_outside_bounds => "region-outside-bounds.toml",
        #[ignore = "internal error (solution failed validation): a continuous joint's goal value of 9.2e18 is accepted at load"]
        huge_continuous_goal => "huge-continuous-goal.toml",
        #[ignore = "internal error (invalid start state): an SRDF pose of 1e9 rad for a continuous joint is accepted and lies outside [-pi, pi]"]
        continuous_pose_1e9 => "continuous-pose-1e9.srdf",
    }

    #[test]
    fn every_regression_file_has_its_test() {
        let Ok(entries) = std::fs::read_dir(bad_dir()) else {
            assert!(LISTED.is_empty(), "fixtures/tests/bad/ is missing");
            return;
        };
        let mut files: Vec<String> = entries
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n != "README.md")
            .collect();
        files.sort();
        let mut listed: Vec<String> = LISTED.iter().map(|s| s.to_string()).collect();
        listed.sort();
        assert_eq!(files, listed);
    }
}
