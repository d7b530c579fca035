//! Where the tests find the real PR2 description (MoveIt's `moveit_resources_pr2_description`
//! package: URDF, SRDF and STL meshes), shared by the unit and the integration tests.
//!
//! `STAMP_REAL_PR2`, when set, names the package directory (or a directory holding it) and must
//! be right: a wrong path fails the test. Otherwise the package is looked for in `shared/pr2`
//! beside the workspace root. When neither holds it, the caller skips and says so on stderr, so a
//! skipped comparison is never reported silently as a pass.

use std::path::{Path, PathBuf};

// From the including module: the unit tests see these as `crate::…`, the integration tests as
// `pr2_model::…`.
use super::{LoadOptions, MissingMesh, RobotModel};

/// The package's directory name.
const PACKAGE: &str = "moveit_resources_pr2_description";

/// The package directory at or directly below `dir`, if either holds the URDF.
fn package_in(dir: &Path) -> Option<PathBuf> {
    [dir.to_path_buf(), dir.join(PACKAGE)]
        .into_iter()
        .find(|candidate| candidate.join("urdf/robot.urdf").is_file())
}

/// The real PR2 package directory, or `None` (with a skip line on stderr naming `test`).
///
/// # Panics
/// When `STAMP_REAL_PR2` is set but holds no `urdf/robot.urdf`: an explicit path that is wrong
/// is a broken setup, not a reason to skip.
pub fn real_pr2_package(test: &str) -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("STAMP_REAL_PR2") {
        let dir = PathBuf::from(dir);
        let found = package_in(&dir);
        assert!(
            found.is_some(),
            "STAMP_REAL_PR2={} holds no urdf/robot.urdf (nor {PACKAGE}/urdf/robot.urdf)",
            dir.display()
        );
        return found;
    }
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/pr2");
    let found = package_in(&shared);
    if found.is_none() {
        eprintln!(
            "SKIPPED {test}: needs the real PR2 at {} (or STAMP_REAL_PR2 naming its package)",
            shared.display()
        );
    }
    found
}

/// The real PR2 from its package directory: convex hulls of its STL meshes, the torso's missing
/// collision mesh replaced by a primitive (the package does not ship it).
pub fn load_real_pr2(package: &Path) -> RobotModel {
    let options = LoadOptions {
        package_paths: vec![package.to_path_buf()],
        missing_mesh: MissingMesh::WarnAndUsePrimitive,
        ..LoadOptions::default()
    };
    RobotModel::from_urdf_file(
        &package.join("urdf/robot.urdf"),
        Some(&package.join("srdf/robot.srdf")),
        &options,
    )
    .expect("the real PR2 loads")
}
