//! The public collision checks on [`RobotModel`]: self-collision, the scene, full validity, and
//! the subset of checks a set of moving variables can change.

use collision::CollisionScene;

use super::{CollisionModel, CollisionSubset, CollisionWorkspace};
use crate::model::{BASE_DOF, JointValue, RobotModel};

impl RobotModel {
    /// The collision geometry and self-collision pair lists.
    pub fn collision(&self) -> &CollisionModel {
        &self.collision
    }

    /// A workspace for the collision checks of this model.
    pub fn collision_workspace(&self) -> CollisionWorkspace {
        CollisionWorkspace::for_collision(self, &self.collision)
    }

    /// Brings `workspace` to `state`; false when the state is malformed (wrong length, non-finite
    /// values), which every check then treats as a collision.
    pub(super) fn pose_all(&self, state: &[f64], workspace: &mut CollisionWorkspace) -> bool {
        !state.iter().any(|v| !v.is_finite()) && workspace.update(self, state).is_ok()
    }

    /// Whether any two checked links intersect at `state`. Malformed states count as colliding.
    pub fn in_self_collision(&self, state: &[f64]) -> bool {
        self.in_self_collision_with(state, &mut self.collision_workspace())
    }

    /// [`RobotModel::in_self_collision`] reusing a workspace.
    pub fn in_self_collision_with(
        &self,
        state: &[f64],
        workspace: &mut CollisionWorkspace,
    ) -> bool {
        if !self.pose_all(state, workspace) {
            return true;
        }
        self.collision
            .self_collides(&self.collision.pairs, workspace)
    }

    /// The first checked link pair (by name) that intersects at `state`, for diagnostics.
    pub fn first_self_collision(&self, state: &[f64]) -> Option<(String, String)> {
        let mut workspace = self.collision_workspace();
        if !self.pose_all(state, &mut workspace) {
            return None;
        }
        self.collision
            .pairs
            .iter()
            .find(|&&pair| self.collision.pair_collides(pair, &mut workspace))
            .map(|&(a, b)| (self.links[a].name.clone(), self.links[b].name.clone()))
    }

    /// The first link (by name) whose geometry intersects `scene` at `state`, for diagnostics;
    /// `None` when none does or the state is malformed.
    pub fn first_scene_collision(&self, state: &[f64], scene: &CollisionScene) -> Option<String> {
        let mut workspace = self.collision_workspace();
        if !self.pose_all(state, &mut workspace) {
            return None;
        }
        self.collision
            .geometry_links
            .iter()
            .find(|&&link| {
                self.collision
                    .scene_collides(&[link], &mut workspace, scene)
            })
            .map(|&link| self.links[link].name.clone())
    }

    /// Whether any robot shape intersects the scene at `state`. Malformed states count as colliding.
    pub fn in_collision_with_scene(&self, state: &[f64], scene: &CollisionScene) -> bool {
        self.in_collision_with_scene_with(state, scene, &mut self.collision_workspace())
    }

    /// [`RobotModel::in_collision_with_scene`] reusing a workspace.
    pub fn in_collision_with_scene_with(
        &self,
        state: &[f64],
        scene: &CollisionScene,
        workspace: &mut CollisionWorkspace,
    ) -> bool {
        if !self.pose_all(state, workspace) {
            return true;
        }
        self.collision
            .scene_collides(&self.collision.geometry_links, workspace, scene)
    }

    /// Whether `state` is within limits, collision-free against `scene` and free of
    /// self-collision.
    pub fn is_state_valid(&self, state: &[f64], scene: &CollisionScene) -> bool {
        self.is_state_valid_with(state, scene, &mut self.collision_workspace())
    }

    /// [`RobotModel::is_state_valid`] reusing a workspace (links are re-posed only below
    /// joints that changed since the workspace's last state).
    pub fn is_state_valid_with(
        &self,
        state: &[f64],
        scene: &CollisionScene,
        workspace: &mut CollisionWorkspace,
    ) -> bool {
        if !self.state_in_limits(state) || workspace.update(self, state).is_err() {
            return false;
        }
        let collision = &self.collision;
        !collision.scene_collides(&collision.geometry_links, workspace, scene)
            && !collision.self_collides(&collision.pairs, workspace)
    }

    /// The checks that variables `variables` (state indices) can affect: for planning in a
    /// subspace whose other joints stay at values already known to be valid.
    ///
    /// The scene part keeps the links whose world pose the variables change. The self-collision
    /// part keeps a pair only when a joint driven by one of the variables lies on the kinematic
    /// path between the two links (below their lowest common ancestor): otherwise their relative
    /// pose, and so their contact, is the one already validated. Moving the base alone keeps no
    /// pair; moving an arm keeps the arm against the rest and its own links across moving joints.
    pub fn collision_subset(&self, variables: &[usize]) -> CollisionSubset {
        let moved_links = self.links_moved_by(variables);
        let own_joint_moves: Vec<bool> = (0..self.links.len())
            .map(|l| self.link_joint_moved_by(l, variables))
            .collect();
        let pairs: Vec<(usize, usize)> = self
            .collision
            .pairs
            .iter()
            .copied()
            .filter(|&(a, b)| self.path_has_moving_joint(a, b, &own_joint_moves))
            .collect();
        let scene_links = moved_links
            .iter()
            .copied()
            .filter(|&l| self.collision.link_boxes[l].is_some())
            .collect();
        CollisionSubset {
            moved_links,
            scene_links,
            pairs,
            link_count: self.links.len(),
        }
    }

    /// Whether link `link`'s own joint (the base, for the base link) is driven by `variables`.
    fn link_joint_moved_by(&self, link: usize, variables: &[usize]) -> bool {
        if link == self.base.link {
            return variables.iter().any(|&v| v < BASE_DOF);
        }
        self.links[link]
            .parent_joint
            .is_some_and(|j| match self.joints[j].value {
                JointValue::Variable(v) | JointValue::Mimic { variable: v, .. } => {
                    variables.contains(&v)
                }
                JointValue::Fixed => false,
            })
    }

    /// Whether a link flagged in `own_joint_moves` lies on the path from `a` or `b` up to (not
    /// including) their lowest common ancestor.
    fn path_has_moving_joint(&self, a: usize, b: usize, own_joint_moves: &[bool]) -> bool {
        // Depth-first order puts every ancestor before its descendants, so the larger index is
        // never the ancestor of the other: step it up until the two meet.
        let (mut a, mut b) = (a, b);
        while a != b {
            let lower = if a > b { &mut a } else { &mut b };
            if own_joint_moves[*lower] {
                return true;
            }
            match self.links[*lower].parent {
                Some(parent) => *lower = parent,
                // Two roots cannot happen in a loaded model; treat it as moving, to stay safe.
                None => return true,
            }
        }
        false
    }

    /// [`RobotModel::is_state_valid_with`] restricted to `subset`: checks only the moved links
    /// against the scene and only pairs whose relative pose the subset's variables change. Sound
    /// when the variables outside the subset hold values at which the full check passed.
    pub fn is_state_valid_subset(
        &self,
        state: &[f64],
        scene: &CollisionScene,
        subset: &CollisionSubset,
        workspace: &mut CollisionWorkspace,
    ) -> bool {
        // A subset made for another model could index outside this one: never valid.
        if subset.link_count != self.links.len()
            || !self.state_in_limits(state)
            || workspace.update(self, state).is_err()
        {
            return false;
        }
        let collision = &self.collision;
        !collision.scene_collides(&subset.scene_links, workspace, scene)
            && !collision.self_collides(&subset.pairs, workspace)
    }
}
