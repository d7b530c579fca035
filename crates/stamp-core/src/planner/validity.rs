//! The validity checker of every planner: full PR2 states against joint limits, the static
//! scene and self-collision.

use collision::CollisionScene;
use motion::StateValidityChecker;
use pr2_model::{CollisionSubset, CollisionWorkspace, RobotModel};
use std::sync::{Arc, Mutex};

/// Validity of full PR2 states: joint limits, the static scene and self-collision, through the
/// robot model. Planning in a subspace checks only what the moving joints can affect.
pub struct RobotValidity {
    robot: Arc<RobotModel>,
    scene: Arc<CollisionScene>,
    subset: Option<CollisionSubset>,
    workspace: Mutex<CollisionWorkspace>,
}

impl RobotValidity {
    /// Checks every link (`moving = None`) or only what `moving` state variables affect.
    pub fn new(
        robot: Arc<RobotModel>,
        scene: Arc<CollisionScene>,
        moving: Option<&[usize]>,
    ) -> Self {
        let workspace = Mutex::new(robot.collision_workspace());
        let subset = moving.map(|m| robot.collision_subset(m));
        Self {
            robot,
            scene,
            subset,
            workspace,
        }
    }
}

impl StateValidityChecker for RobotValidity {
    fn is_valid(&self, full_state: &[f64]) -> bool {
        // Uncontended: each planner owns its checker.
        let mut workspace = self.workspace.lock().unwrap_or_else(|e| e.into_inner());
        match &self.subset {
            Some(subset) => {
                self.robot
                    .is_state_valid_subset(full_state, &self.scene, subset, &mut workspace)
            }
            None => self
                .robot
                .is_state_valid_with(full_state, &self.scene, &mut workspace),
        }
    }
}
