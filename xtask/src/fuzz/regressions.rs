//! The `stamp` binary the fuzzer runs, and the regression inputs of its findings:
//! `fixtures/tests/bad/` holds one file per finding (its kind from its extension, run as the
//! fuzzer ran it). Most must be refused with exit status 2 and a message; a few, found when the
//! program failed on an input it should solve, must end as a solve does (exit status 0 or 1).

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

    /// How a regression input must end.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    enum Expect {
        /// Refused: exit status 2 with a message.
        Refused,
        /// Solved or not (exit status 0 or 1): the input is legitimate.
        Survives,
    }

    /// Runs `fixtures/tests/bad/NAME` as the fuzzer ran it and asserts the ending `expect`
    /// names.
    fn check(name: &str, expect: Expect) {
        let file = bad_dir().join(name);
        let kind = Kind::of_file(&file).unwrap_or_else(|| panic!("{name}: unknown extension"));
        let input = std::fs::read(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let (_, companions) = corpus(&crate::cli::workspace_root()).unwrap();
        // URDFs and SRDFs are tried both ways the fuzzer runs them.
        for via_problem in [false, true] {
            let dir = tempfile::tempdir().unwrap();
            let args = prepare(dir.path(), kind, &input, &companions, via_problem, 50).unwrap();
            let outcome = runner().run(dir.path(), &args).unwrap();
            let fine = match expect {
                Expect::Refused => outcome.ending == Ending::Fine(2),
                Expect::Survives => matches!(outcome.ending, Ending::Fine(0 | 1)),
            };
            assert!(
                fine,
                "stamp {} on {name}: expected {expect:?}, got {:?}: {}",
                args.join(" "),
                outcome.ending,
                outcome.stderr
            );
            if !matches!(kind, Kind::Urdf | Kind::Srdf) {
                break;
            }
        }
    }

    /// One test per regression file: `test => "file"` must be refused, `test => survives
    /// "file"` must end as a solve does.
    macro_rules! regressions {
        (@expect) => { Expect::Refused };
        (@expect survives) => { Expect::Survives };
        ($($test:ident => $($survives:ident)? $file:literal,)*) => {
            const LISTED: &[&str] = &[$($file),*];
            $(
                #[test]
                fn $test() {
                    check($file, regressions!(@expect $($survives)?));
                }
            )*
        };
    }

    regressions! {
        deep_nesting_urdf => "deep-nesting.urdf",
        deep_nesting_srdf => "deep-nesting.srdf",
        huge_tolerance => survives "huge-tolerance.toml",
        png_origin_1e308 => "png-origin-1e308.toml",
        start_outside_bounds => "start-outside-bounds.toml",
        start_in_collision => "start-in-collision.toml",
        goal_in_box => "goal-in-box.toml",
        region_inside_obstacle => "region-inside-obstacle.toml",
        region_outside_bounds => "region-outside-bounds.toml",
        region_off_map => "region-off-map.toml",
        huge_continuous_goal => survives "huge-continuous-goal.toml",
        continuous_pose_1e9 => survives "continuous-pose-1e9.srdf",
        duplicate_option => "duplicate-option.toml",
        joint_range_inf => "joint-range-inf.urdf",
        huge_dark_distance => "huge-dark-distance.toml",
        deep_nesting_toml => "deep-nesting.toml",
        many_areas => "many-areas.toml",
        huge_initial_heading => survives "huge-initial-heading.toml",
        huge_range => "huge-range.toml",
        tiny_resolution => "tiny-resolution.toml",
        box_past_f32 => "box-past-f32.urdf",
        huge_link_box => "huge-link-box.urdf",
        huge_wall => "huge-wall.toml",
        duplicate_wall => "duplicate-wall.toml",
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
