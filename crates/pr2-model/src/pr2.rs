//! The project's bundled PR2 model (`fixtures/pr2`), compiled into the crate.

use crate::model::{LoadOptions, RobotModel};

/// The project's PR2 URDF (primitive collision shapes, no meshes).
pub const PR2_URDF: &str = include_str!("../../../fixtures/pr2/pr2.urdf");

/// The project's PR2 SRDF: groups, tuck/untuck poses, disabled collision pairs.
pub const PR2_SRDF: &str = include_str!("../../../fixtures/pr2/pr2.srdf");

impl RobotModel {
    /// The project's PR2 with default options: planning groups `base`, `left_arm`, `right_arm`.
    pub fn pr2() -> RobotModel {
        match RobotModel::from_urdf_str(PR2_URDF, Some(PR2_SRDF), &LoadOptions::default()) {
            Ok(model) => model,
            // The bundled files are fixed at compile time and a unit test loads them, so this
            // can only fail if that test fails too.
            Err(err) => panic!("bundled PR2 model does not load: {err}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_pr2_loads() {
        let model = RobotModel::from_urdf_str(PR2_URDF, Some(PR2_SRDF), &LoadOptions::default())
            .expect("bundled PR2 must load");
        assert_eq!(model.name(), "pr2");
        assert!(model.warnings().is_empty(), "{:?}", model.warnings());
    }
}
