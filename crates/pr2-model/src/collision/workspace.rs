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
