//! Forward kinematics: every link's world pose for a full state, and an incremental update that
//! recomputes only the subtrees below joints whose values changed.

use crate::error::ModelError;
use crate::model::{BASE_DOF, JointKind, JointValue, RobotModel};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// World poses of every link (indexed like [`RobotModel::links`]), and the state they are for.
/// Reuse one per thread: it is also the cache [`RobotModel::fk_update`] works from.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkPoses {
    poses: Vec<Isometry3<f64>>,
    /// Each link's pose in its parent's frame: reused while its own joint keeps its value, so a
    /// moved base or shoulder costs one product per link below it, not a joint transform.
    local: Vec<Isometry3<f64>>,
    state: Vec<f64>,
    computed: bool,
}

impl LinkPoses {
    /// Poses for `model`, all identity until the first [`RobotModel::fk`].
    pub fn new(model: &RobotModel) -> Self {
        Self {
            poses: vec![Isometry3::identity(); model.links().len()],
            local: vec![Isometry3::identity(); model.links().len()],
            state: vec![0.0; model.state_dim()],
            computed: false,
        }
    }

    /// World pose of link `link` (an index into [`RobotModel::links`]).
    pub fn pose(&self, link: usize) -> Option<&Isometry3<f64>> {
        self.poses.get(link)
    }

    /// Every link's world pose.
    pub fn poses(&self) -> &[Isometry3<f64>] {
        &self.poses
    }

    /// The state the poses were computed for, `None` before the first computation.
    pub fn state(&self) -> Option<&[f64]> {
        self.computed.then_some(self.state.as_slice())
    }
}

impl RobotModel {
    /// The value of a joint in `state`.
    fn joint_value(value: JointValue, state: &[f64]) -> f64 {
        match value {
            JointValue::Fixed => 0.0,
            JointValue::Variable(v) => state[v],
            JointValue::Mimic {
                variable,
                multiplier,
                offset,
            } => multiplier * state[variable] + offset,
        }
    }

    /// Pose of link `i` in its parent's frame (the root's in the world).
    pub(crate) fn local_pose(&self, i: usize, state: &[f64]) -> Isometry3<f64> {
        if i == self.base.link {
            let planar = Isometry3::from_parts(
                Translation3::new(state[0], state[1], 0.0),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), state[2]),
            );
            return self.base.origin * planar;
        }
        let Some(j) = self.links[i].parent_joint else {
            return Isometry3::identity();
        };
        let joint = &self.joints[j];
        let q = Self::joint_value(joint.value, state);
        match joint.kind {
            JointKind::Revolute | JointKind::Continuous => {
                joint.origin * UnitQuaternion::from_axis_angle(&joint.axis, q)
            }
            JointKind::Prismatic => joint.origin * Translation3::from(joint.axis.into_inner() * q),
            JointKind::Fixed | JointKind::Planar => joint.origin,
        }
    }

    /// Whether link `i`'s own joint (or the base, for the base link) differs between two states.
    fn own_joint_changed(&self, i: usize, a: &[f64], b: &[f64]) -> bool {
        if i == self.base.link {
            return a[..BASE_DOF] != b[..BASE_DOF];
        }
        self.links[i]
            .parent_joint
            .is_some_and(|j| match self.joints[j].value {
                JointValue::Variable(v) | JointValue::Mimic { variable: v, .. } => a[v] != b[v],
                JointValue::Fixed => false,
            })
    }

    /// Computes every link's world pose for a full `state` (see [`RobotModel`] for its layout).
    /// Values are used as given (no limit check; see [`RobotModel::check_state`]).
    pub fn fk(&self, state: &[f64], out: &mut LinkPoses) -> Result<(), ModelError> {
        self.check_length(state)?;
        if out.poses.len() != self.links.len() {
            *out = LinkPoses::new(self);
        }
        for i in 0..self.links.len() {
            out.local[i] = self.local_pose(i, state);
            out.poses[i] = match self.links[i].parent {
                Some(p) => out.poses[p] * out.local[i],
                None => out.local[i],
            };
        }
        out.state.copy_from_slice(state);
        out.computed = true;
        Ok(())
    }

    /// Like [`RobotModel::fk`], but recomputes only the links below joints whose values differ
    /// from the state `poses` was last computed for. Returns how many links were recomputed.
    pub fn fk_update(&self, state: &[f64], poses: &mut LinkPoses) -> Result<usize, ModelError> {
        self.fk_update_marking(state, poses, |_| ())
    }

    /// [`RobotModel::fk_update`], calling `recomputed(link)` for every link whose pose it
    /// recomputes (every link after a full computation).
    pub(crate) fn fk_update_marking(
        &self,
        state: &[f64],
        poses: &mut LinkPoses,
        mut recomputed: impl FnMut(usize),
    ) -> Result<usize, ModelError> {
        self.check_length(state)?;
        if !poses.computed || poses.poses.len() != self.links.len() {
            self.fk(state, poses)?;
            (0..self.links.len()).for_each(recomputed);
            return Ok(self.links.len());
        }
        // Links are in depth-first order, so a dirty subtree is a contiguous range; ranges nest,
        // hence one running end suffices.
        let mut dirty_until = 0;
        let mut count = 0;
        for i in 0..self.links.len() {
            if self.own_joint_changed(i, state, &poses.state) {
                dirty_until = dirty_until.max(self.links[i].subtree_end);
                poses.local[i] = self.local_pose(i, state);
            }
            if i < dirty_until {
                poses.poses[i] = match self.links[i].parent {
                    Some(p) => poses.poses[p] * poses.local[i],
                    None => poses.local[i],
                };
                recomputed(i);
                count += 1;
            }
        }
        poses.state.copy_from_slice(state);
        Ok(count)
    }

    /// Recomputes the world poses of `links` for `state` (each listed after its parent when both
    /// are, as in depth-first order) from their parents' poses in `poses`, with the products
    /// [`RobotModel::fk`] makes, so a link whose parent's pose is the one `fk` would give gets
    /// `fk`'s pose bit for bit; every other link keeps its pose. `poses` then no longer stands
    /// for one state, so its cache is dropped: a later [`RobotModel::fk_update`] computes all.
    pub(crate) fn fk_links(
        &self,
        state: &[f64],
        links: &[usize],
        poses: &mut LinkPoses,
        mut recomputed: impl FnMut(usize),
    ) {
        poses.computed = false;
        for &i in links {
            let local = self.local_pose(i, state);
            poses.poses[i] = match self.links[i].parent {
                Some(p) => poses.poses[p] * local,
                None => local,
            };
            recomputed(i);
        }
    }

    /// World pose of link `link` for `state`, from the links above it only (no length check:
    /// `state` must be a full state).
    pub(crate) fn chain_pose(&self, link: usize, state: &[f64]) -> Isometry3<f64> {
        let local = self.local_pose(link, state);
        match self.links[link].parent {
            Some(p) => self.chain_pose(p, state) * local,
            None => local,
        }
    }

    /// World pose of one link for `state` (computes all links; use [`RobotModel::fk`] in loops).
    pub fn link_pose_in(&self, state: &[f64], link: &str) -> Result<Isometry3<f64>, ModelError> {
        let index = self
            .link_index(link)
            .ok_or_else(|| ModelError::UnknownLink(link.to_owned()))?;
        let mut poses = LinkPoses::new(self);
        self.fk(state, &mut poses)?;
        Ok(poses.poses[index])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;
    use proptest::prelude::*;
    use std::f64::consts::FRAC_PI_2;

    /// Shoulder height above the floor at torso 0: 0.051 + 0.739675.
    const SHOULDER_Z: f64 = 0.790675;

    fn position(model: &RobotModel, state: &[f64], link: &str) -> Vector3<f64> {
        model
            .link_pose_in(state, link)
            .expect("fk")
            .translation
            .vector
    }

    fn close(a: Vector3<f64>, b: [f64; 3]) -> bool {
        (a - Vector3::from(b)).norm() < 1e-9
    }

    #[test]
    fn pr2_zero_configuration_matches_hand_computed_poses() {
        let model = RobotModel::pr2();
        let state = model.default_state();
        assert!(close(
            position(&model, &state, "base_link"),
            [0.0, 0.0, 0.051]
        ));
        assert!(close(
            position(&model, &state, "r_shoulder_pan_link"),
            [-0.05, -0.188, SHOULDER_Z]
        ));
        assert!(close(
            position(&model, &state, "l_shoulder_pan_link"),
            [-0.05, 0.188, SHOULDER_Z]
        ));
        // 0.1 (lift) + 0.4 (elbow) + 0.321 (wrist) + 0.18 (tool) forward of the shoulder.
        assert!(close(
            position(&model, &state, "r_elbow_flex_link"),
            [0.45, -0.188, SHOULDER_Z]
        ));
        assert!(close(
            position(&model, &state, "r_wrist_flex_link"),
            [0.771, -0.188, SHOULDER_Z]
        ));
        assert!(close(
            position(&model, &state, "r_gripper_tool_frame"),
            [0.951, -0.188, SHOULDER_Z]
        ));
    }

    #[test]
    fn pr2_base_torso_and_arm_joints_move_links_as_computed_by_hand() {
        let model = RobotModel::pr2();
        let set = |pairs: &[(&str, f64)]| {
            let mut state = model.default_state();
            for (name, value) in pairs {
                state[model.joint_index(name).expect("joint")] = *value;
            }
            state
        };
        // Base at (1, 2) turned 90°: (x, y) → (1 − y, 2 + x).
        let state = set(&[("base_x", 1.0), ("base_y", 2.0), ("base_theta", FRAC_PI_2)]);
        assert!(close(
            position(&model, &state, "r_gripper_tool_frame"),
            [1.188, 2.951, SHOULDER_Z]
        ));
        // Torso up 0.2 m lifts both shoulders.
        let state = set(&[("torso_lift_joint", 0.2)]);
        assert!(close(
            position(&model, &state, "l_shoulder_pan_link"),
            [-0.05, 0.188, SHOULDER_Z + 0.2]
        ));
        // Shoulder lift +90° about y points the upper arm straight down.
        let state = set(&[("r_shoulder_lift_joint", FRAC_PI_2 - 0.17)]);
        let elbow = position(&model, &state, "r_elbow_flex_link");
        let angle = FRAC_PI_2 - 0.17;
        assert!(close(
            elbow,
            [
                0.05 + 0.4 * angle.cos(),
                -0.188,
                SHOULDER_Z - 0.4 * angle.sin()
            ]
        ));
        // Shoulder pan −90° about z swings the right arm to the robot's right.
        let state = set(&[("r_shoulder_pan_joint", -FRAC_PI_2)]);
        assert!(close(
            position(&model, &state, "r_elbow_flex_link"),
            [-0.05, -0.688, SHOULDER_Z]
        ));
        // Elbow flex −90° points the forearm down: the wrist is 0.321 m below the elbow.
        let state = set(&[("l_elbow_flex_joint", -FRAC_PI_2)]);
        let wrist = position(&model, &state, "l_wrist_flex_link");
        assert!(close(wrist, [0.45, 0.188, SHOULDER_Z + 0.321]), "{wrist:?}");
        // A roll joint turns the gripper about the arm axis without moving the wrist.
        let state = set(&[("l_forearm_roll_joint", 1.0)]);
        assert!(close(
            position(&model, &state, "l_wrist_flex_link"),
            [0.771, 0.188, SHOULDER_Z]
        ));
        let palm = model
            .link_pose_in(&state, "l_gripper_palm_link")
            .expect("fk");
        let side = palm * Point3::new(0.0, 1.0, 0.0) - palm * Point3::origin();
        assert!((side - Vector3::new(0.0, 1.0f64.cos(), 1.0f64.sin())).norm() < 1e-9);
    }

    #[test]
    fn update_recomputes_only_the_moved_subtree() {
        let model = RobotModel::pr2();
        let mut poses = LinkPoses::new(&model);
        let mut state = model.default_state();
        assert_eq!(
            model.fk_update(&state, &mut poses).expect("fk"),
            model.links().len()
        );
        assert_eq!(model.fk_update(&state, &mut poses).expect("fk"), 0);
        state[model.joint_index("r_wrist_flex_joint").expect("joint")] = -0.5;
        // wrist_flex, wrist_roll, gripper_palm, gripper_tool_frame.
        assert_eq!(model.fk_update(&state, &mut poses).expect("fk"), 4);
        assert_eq!(poses.state(), Some(state.as_slice()));
        assert!(matches!(
            model.fk(&state[1..], &mut poses),
            Err(ModelError::StateLength { .. })
        ));
    }

    proptest! {
        #[test]
        fn incremental_update_equals_full_fk(
            seed_state in proptest::collection::vec(-1.0f64..1.0, 20),
            changes in proptest::collection::vec((0usize..20, -1.0f64..1.0), 1..6),
        ) {
            let model = RobotModel::pr2();
            prop_assume!(model.state_dim() == 20);
            let mut poses = LinkPoses::new(&model);
            model.fk(&seed_state, &mut poses).expect("fk");
            let mut state = seed_state.clone();
            for (index, value) in changes {
                state[index] = value;
            }
            model.fk_update(&state, &mut poses).expect("fk");
            let mut full = LinkPoses::new(&model);
            model.fk(&state, &mut full).expect("fk");
            // Bit for bit: both compose the same cached joint transforms in the same order, so a
            // check never depends on which states came before it.
            prop_assert_eq!(poses.poses(), full.poses());
        }
    }
}
