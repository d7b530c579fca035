//! The collision tests: cheap bounds first (link boxes, shape AABBs, the oriented-box
//! separating-axis test), parry's exact test last; bounds are recomputed only for links that moved.

use collision::convert::{aabb_from_f64, pose_from_isometry};
use collision::{CollisionScene, OrientedBox, oriented_boxes_separated};
use nalgebra::Vector3;
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::{Mat3, Pose, Rotation, Vector};

use parry3d::query;
use std::f32::consts::FRAC_PI_8;

use super::{CollisionModel, CollisionWorkspace, bound_margin};

impl CollisionModel {
    /// World AABB of link `link`'s box (with margin), recomputed only after the link moved.
    pub(super) fn link_aabb(&self, link: usize, workspace: &mut CollisionWorkspace) -> Aabb {
        if workspace.link_aabb_stale[link] {
            workspace.link_aabb_stale[link] = false;
            workspace.link_aabbs[link] = match &self.link_boxes[link] {
                Some(b) => {
                    let pose = &workspace.links.poses()[link];
                    // One rotation matrix serves the centre and the extents.
                    let turn = *pose.rotation.to_rotation_matrix().matrix();
                    let center = turn * b.center + pose.translation.vector;
                    let half = turn.abs() * b.half + Vector3::repeat(bound_margin(center.amax()));
                    let (lo, hi) = (center - half, center + half);
                    aabb_from_f64([lo.x, lo.y, lo.z], [hi.x, hi.y, hi.z])
                }
                None => Aabb::new_invalid(),
            };
        }
        workspace.link_aabbs[link]
    }

    /// Poses link `link`'s shapes and their AABBs, only after the link moved.
    pub(super) fn pose_link_shapes(&self, link: usize, workspace: &mut CollisionWorkspace) {
        if !workspace.shapes_stale[link] {
            return;
        }
        workspace.shapes_stale[link] = false;
        let link_pose = workspace.links.poses()[link];
        let (start, end) = self.link_shapes[link];
        for s in start..end {
            let pose = pose_from_isometry(&(link_pose * self.shapes[s].offset));
            // The local box turned into the world: exact for boxes, and no support-map queries.
            let aabb = self.local_aabbs[s].transform_by(&pose);
            let margin =
                Vector::splat(bound_margin(f64::from(aabb.center().abs().max_element())) as f32);
            workspace.shape_aabbs[s] = Aabb::new(aabb.mins - margin, aabb.maxs + margin);
            workspace.shape_poses[s] = pose;
        }
    }

    /// Whether links `a` and `b` intersect: their boxes first, then shape AABBs, then parry.
    pub(super) fn pair_collides(
        &self,
        (a, b): (usize, usize),
        workspace: &mut CollisionWorkspace,
    ) -> bool {
        if !self
            .link_aabb(a, workspace)
            .intersects(&self.link_aabb(b, workspace))
        {
            return false;
        }
        self.shapes_collide((a, b), workspace)
    }

    /// Whether any shape of link `a` intersects one of link `b`: shape AABBs, then parry.
    pub(super) fn shapes_collide(
        &self,
        (a, b): (usize, usize),
        workspace: &mut CollisionWorkspace,
    ) -> bool {
        self.pose_link_shapes(a, workspace);
        self.pose_link_shapes(b, workspace);
        let (a0, a1) = self.link_shapes[a];
        let (b0, b1) = self.link_shapes[b];
        (a0..a1).any(|sa| {
            (b0..b1).any(|sb| {
                let (pa, pb) = (&workspace.shape_poses[sa], &workspace.shape_poses[sb]);
                workspace.shape_aabbs[sa].intersects(&workspace.shape_aabbs[sb])
                    && !boxes_apart(&self.local_aabbs[sa], pa, &self.local_aabbs[sb], pb)
                    && query::intersection_test(
                        &workspace.shape_poses[sa],
                        self.shapes[sa].shape.as_ref(),
                        &workspace.shape_poses[sb],
                        self.shapes[sb].shape.as_ref(),
                    )
                    // A pair parry cannot test counts as colliding: never accept what was not checked.
                    .map_or(true, |r| r.intersecting)
            })
        })
    }

    /// Whether any shape of `links` intersects the scene. The union of the links' boxes goes
    /// through the scene's BVH once; only when it meets an obstacle are the obstacles it meets
    /// gathered and each link's box, then each shape's AABB, tested against them before parry.
    pub(super) fn scene_collides(
        &self,
        links: &[usize],
        workspace: &mut CollisionWorkspace,
        scene: &CollisionScene,
    ) -> bool {
        let Some((&first, rest)) = links.split_first() else {
            return false;
        };
        let mut bounds = self.link_aabb(first, workspace);
        for &link in rest {
            bounds.merge(&self.link_aabb(link, workspace));
        }
        if !scene.aabb_may_intersect(&bounds) {
            return false;
        }
        let mut candidates = std::mem::take(&mut workspace.candidates);
        candidates.clear();
        candidates.extend(
            (0..scene.obstacles().len())
                .filter_map(|i| scene.obstacle_aabb(i))
                .filter(|aabb| aabb.intersects(&bounds)),
        );
        let near = |aabb: &Aabb| candidates.iter().any(|c| c.intersects(aabb));
        let hit = links.iter().any(|&link| {
            if !near(&workspace.link_aabbs[link]) {
                return false;
            }
            self.pose_link_shapes(link, workspace);
            let (start, end) = self.link_shapes[link];
            (start..end).any(|s| {
                near(&workspace.shape_aabbs[s])
                    && scene.intersects(self.shapes[s].shape.as_ref(), &workspace.shape_poses[s])
            })
        });
        workspace.candidates = candidates;
        hit
    }

    /// Boxes that each contain shape `s` where the workspace last posed it, so that the largest
    /// of their distance bounds bounds the shape's (what a swept check proves clearances with):
    /// a box is its own, a cylinder has four square prisms turned by 22.5° about its axis (their
    /// intersection, a 16-sided prism, lies within 2 % of the radius of the cylinder). `None`
    /// for a shape only parry's distance measures (a convex mesh).
    pub(super) fn bounding_boxes(
        &self,
        s: usize,
        workspace: &CollisionWorkspace,
    ) -> Option<BoundingBoxes> {
        let shape = &self.shapes[s].shape;
        let pose = &workspace.shape_poses[s];
        if shape.as_cuboid().is_some() {
            let only = posed_box(&self.local_aabbs[s], pose);
            return Some(BoundingBoxes {
                boxes: [only; 4],
                len: 1,
            });
        }
        let cylinder = shape.as_cylinder()?;
        let half_extents = Vector::new(cylinder.radius, cylinder.half_height, cylinder.radius);
        // parry's cylinders stand along their frame's y axis.
        let boxes = [0.0f32, 1.0, 2.0, 3.0].map(|k| OrientedBox {
            center: pose.translation,
            axes: Mat3::from_quat(pose.rotation * Rotation::from_rotation_y(k * FRAC_PI_8)),
            half_extents,
        });
        Some(BoundingBoxes { boxes, len: 4 })
    }

    /// Whether any of `pairs` intersects, bringing up to date only the link boxes of those
    /// pairs: the same answer as [`Self::self_collides`], for a few pairs out of many links.
    pub(super) fn pairs_collide(
        &self,
        pairs: &[(usize, usize)],
        workspace: &mut CollisionWorkspace,
    ) -> bool {
        pairs
            .iter()
            .any(|&pair| self.pair_collides(pair, workspace))
    }

    /// Whether any of `pairs` intersects.
    pub(super) fn self_collides(
        &self,
        pairs: &[(usize, usize)],
        workspace: &mut CollisionWorkspace,
    ) -> bool {
        if pairs.is_empty() {
            return false;
        }
        // Bring every link box up to date once (only moved links recompute), so the pair loop
        // below is a bare box comparison for the many pairs that are far apart.
        for &link in &self.geometry_links {
            self.link_aabb(link, workspace);
        }
        pairs.iter().any(|&(a, b)| {
            workspace.link_aabbs[a].intersects(&workspace.link_aabbs[b])
                && self.shapes_collide((a, b), workspace)
        })
    }
}

/// One to four oriented boxes, each containing the same shape.
#[derive(Debug, Clone, Copy)]
pub(super) struct BoundingBoxes {
    boxes: [OrientedBox; 4],
    len: usize,
}

impl BoundingBoxes {
    /// The boxes.
    pub(super) fn as_slice(&self) -> &[OrientedBox] {
        &self.boxes[..self.len]
    }
}

/// The shape-frame box `bounds` at `pose`, as an oriented box in the world.
fn posed_box(bounds: &Aabb, pose: &Pose) -> OrientedBox {
    OrientedBox {
        center: pose * bounds.center(),
        axes: Mat3::from_quat(pose.rotation),
        half_extents: bounds.half_extents(),
    }
}

/// Whether the boxes `a` at `pa` and `b` at `pb` (shape-frame AABBs, so oriented boxes around
/// the shapes) are more than the bound margin apart along one of the separating-axis test's 15
/// axes: a proof, far cheaper than GJK, that the shapes inside do not touch. Near-parallel
/// edges give degenerate cross axes, which never prove anything, so the answer stays safe.
pub(super) fn boxes_apart(a: &Aabb, pa: &Pose, b: &Aabb, pb: &Pose) -> bool {
    let (oa, ob) = (posed_box(a, pa), posed_box(b, pb));
    let magnitude = oa
        .center
        .abs()
        .max_element()
        .max(ob.center.abs().max_element());
    let margin = bound_margin(f64::from(magnitude)) as f32;
    oriented_boxes_separated(&oa, &ob, margin)
}
