//! The collision workspace: link poses and world bounds kept between checks, brought up to a new
//! state by marking only the links that moved.

use parry3d::bounding_volume::Aabb;
use parry3d::math::Pose;

use super::{CollisionModel, CollisionWorkspace};
use crate::error::ModelError;
use crate::fk::LinkPoses;
use crate::model::RobotModel;

impl CollisionWorkspace {
    pub(super) fn for_collision(model: &RobotModel, collision: &CollisionModel) -> Self {
        let links = model.links.len();
        Self {
            links: LinkPoses::new(model),
            shape_poses: vec![Pose::IDENTITY; collision.shapes.len()],
            shape_aabbs: vec![Aabb::new_invalid(); collision.shapes.len()],
            link_aabbs: vec![Aabb::new_invalid(); links],
            link_aabb_stale: vec![true; links],
            shapes_stale: vec![true; links],
            candidates: Vec::new(),
        }
    }

    /// Link poses of the last checked state.
    pub fn link_poses(&self) -> &LinkPoses {
        &self.links
    }

    /// Whether this workspace was made for `model`'s links and shapes.
    pub(super) fn fits(&self, model: &RobotModel) -> bool {
        self.shape_poses.len() == model.collision.shapes.len()
            && self.link_aabbs.len() == model.links.len()
            && self.links.poses().len() == model.links.len()
    }

    /// Takes every link's pose from `poses`, marking all links so their bounds and shapes are
    /// recomputed when next needed.
    pub(super) fn pose_from(&mut self, model: &RobotModel, poses: &LinkPoses) {
        if !self.fits(model) {
            *self = model.collision_workspace();
        }
        self.links.clone_from(poses);
        self.link_aabb_stale.fill(true);
        self.shapes_stale.fill(true);
    }

    /// Recomputes the poses of `links` for `state` from their parents' poses here
    /// ([`RobotModel::fk_links`]), marking them; the other links keep theirs. For a workspace
    /// whose other links already hold `state`'s poses (a batch's held links, from
    /// [`Self::pose_from`]).
    pub(super) fn pose_links(&mut self, model: &RobotModel, state: &[f64], links: &[usize]) {
        let Self {
            links: poses,
            link_aabb_stale,
            shapes_stale,
            ..
        } = self;
        model.fk_links(state, links, poses, |link| {
            link_aabb_stale[link] = true;
            shapes_stale[link] = true;
        });
    }

    /// Brings the link poses up to `state` (a full state of finite values), marking every link
    /// that moved so its bounds and shapes are recomputed when next needed.
    pub(super) fn update(&mut self, model: &RobotModel, state: &[f64]) -> Result<(), ModelError> {
        if !self.fits(model) {
            *self = model.collision_workspace();
        }
        let Self {
            links,
            link_aabb_stale,
            shapes_stale,
            ..
        } = self;
        model.fk_update_marking(state, links, |link| {
            link_aabb_stale[link] = true;
            shapes_stale[link] = true;
        })?;
        Ok(())
    }
}
