//! A static collision scene: named, posed primitive obstacles behind a BVH broad phase.
//!
//! Shapes handed to the queries are parry shapes at parry poses (build them with
//! [`crate::convert`]). Pairs parry cannot test (`Unsupported`) count as intersecting: a planner
//! must never accept a state it could not check.

use std::f32::consts::FRAC_PI_2;
use std::sync::Arc;

use nalgebra::Isometry3;
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::{Pose, Rotation, Vector};
use parry3d::partitioning::{Bvh, BvhBuildStrategy};
use parry3d::query;
use parry3d::shape::{Cuboid, Cylinder, Shape};

use crate::boxes::{OrientedBox, box_distance_lower_bound};
use crate::convert::{aabb_gap, pose_from_isometry};

/// The geometry of an obstacle, in its own frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObstacleShape {
    /// A box centred on the obstacle frame.
    Box {
        /// Half the side lengths along x, y, z (m).
        half_extents: [f64; 3],
    },
    /// A cylinder centred on the obstacle frame, its axis along the frame's z axis.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Half the length along z (m).
        half_height: f64,
    },
}

/// A named static obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Name used in error messages and reports.
    pub name: String,
    /// Geometry in the obstacle frame.
    pub shape: ObstacleShape,
    /// Pose of the obstacle frame in the world.
    pub pose: Isometry3<f64>,
}

impl Obstacle {
    /// An axis-aligned box with the given centre and half extents.
    pub fn axis_aligned_box(
        name: impl Into<String>,
        center: [f64; 3],
        half_extents: [f64; 3],
    ) -> Self {
        Obstacle {
            name: name.into(),
            shape: ObstacleShape::Box { half_extents },
            pose: Isometry3::translation(center[0], center[1], center[2]),
        }
    }
}

/// What was wrong with an obstacle handed to [`CollisionScene::new`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// A size (half extent, radius or half height) was zero, negative, not finite or past
    /// [`MAX_SCENE_EXTENT`].
    #[error(
        "obstacle {index} ({name:?}): {field} must be positive and at most {MAX_SCENE_EXTENT} m, got {value}"
    )]
    InvalidSize {
        /// Position of the obstacle in the input list.
        index: usize,
        /// The obstacle's name.
        name: String,
        /// Which size was wrong, e.g. `half_extents[1]` or `radius`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The pose contained a NaN or infinite component, or a position past
    /// [`MAX_SCENE_EXTENT`] from the origin.
    #[error(
        "obstacle {index} ({name:?}): pose is not finite or lies beyond {MAX_SCENE_EXTENT} m of the origin"
    )]
    NonFinitePose {
        /// Position of the obstacle in the input list.
        index: usize,
        /// The obstacle's name.
        name: String,
    },
}

/// Up to this many obstacles, a query scans the AABB array instead of walking the BVH: the same
/// candidates, without the traversal's stack (a third of an office query's cost).
const FLAT_SCAN_MAX: usize = 32;

/// A static set of obstacles with a BVH over their world AABBs.
#[derive(Clone)]
pub struct CollisionScene {
    obstacles: Vec<Obstacle>,
    shapes: Vec<Arc<dyn Shape>>,
    poses: Vec<Pose>,
    /// The world box of each box obstacle, for the cuboid fast path.
    boxes: Vec<Option<OrientedBox>>,
    /// Each obstacle's box, or the box around it (a cylinder's), for clearance bounds.
    bounds: Vec<OrientedBox>,
    aabbs: Vec<Aabb>,
    bvh: Bvh,
}

impl std::fmt::Debug for CollisionScene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CollisionScene")
            .field("obstacles", &self.obstacles)
            .finish_non_exhaustive()
    }
}

/// How far (m) from the origin a scene may reach, in each coordinate of a pose and in each size.
/// Queries run in parry's f32, which resolves 1 mm at 16 km and is left with no digits at all for
/// a wall 1e15 m long (parry's GJK panicked on one); 10 km holds any building and a wide campus.
pub const MAX_SCENE_EXTENT: f64 = 10_000.0;

fn check_size(index: usize, name: &str, field: &'static str, value: f64) -> Result<(), SceneError> {
    if value > 0.0 && value <= MAX_SCENE_EXTENT {
        Ok(())
    } else {
        Err(SceneError::InvalidSize {
            index,
            name: name.to_owned(),
            field,
            value,
        })
    }
}

impl CollisionScene {
    /// Validates the obstacles and builds the broad phase.
    pub fn new(obstacles: Vec<Obstacle>) -> Result<Self, SceneError> {
        let mut shapes: Vec<Arc<dyn Shape>> = Vec::with_capacity(obstacles.len());
        let mut poses = Vec::with_capacity(obstacles.len());
        let mut aabbs = Vec::with_capacity(obstacles.len());
        let mut boxes = Vec::with_capacity(obstacles.len());
        let mut bounds = Vec::with_capacity(obstacles.len());
        for (index, obstacle) in obstacles.iter().enumerate() {
            let name = obstacle.name.as_str();
            let iso = &obstacle.pose;
            let finite = iso
                .translation
                .vector
                .iter()
                .all(|v| v.abs() <= MAX_SCENE_EXTENT)
                && iso.rotation.coords.iter().all(|v| v.is_finite());
            if !finite {
                return Err(SceneError::NonFinitePose {
                    index,
                    name: name.to_owned(),
                });
            }
            let world = pose_from_isometry(iso);
            let (shape, pose): (Arc<dyn Shape>, Pose) = match obstacle.shape {
                ObstacleShape::Box { half_extents: h } => {
                    const FIELDS: [&str; 3] =
                        ["half_extents[0]", "half_extents[1]", "half_extents[2]"];
                    for (field, value) in FIELDS.into_iter().zip(h) {
                        check_size(index, name, field, value)?;
                    }
                    let half = Vector::new(h[0] as f32, h[1] as f32, h[2] as f32);
                    (Arc::new(Cuboid::new(half)), world)
                }
                ObstacleShape::Cylinder {
                    radius,
                    half_height,
                } => {
                    check_size(index, name, "radius", radius)?;
                    check_size(index, name, "half_height", half_height)?;
                    // parry's cylinder axis is y; rotate it onto the obstacle's z axis.
                    let y_to_z = Pose::from_rotation(Rotation::from_rotation_x(FRAC_PI_2));
                    (
                        Arc::new(Cylinder::new(half_height as f32, radius as f32)),
                        world * y_to_z,
                    )
                }
            };
            aabbs.push(shape.compute_aabb(&pose));
            let half = match obstacle.shape {
                ObstacleShape::Box { half_extents: h } => h,
                ObstacleShape::Cylinder {
                    radius,
                    half_height,
                } => [radius, radius, half_height],
            };
            let half = Vector::new(half[0] as f32, half[1] as f32, half[2] as f32);
            bounds.push(OrientedBox::from_cuboid(&Cuboid::new(half), &world));
            boxes.push(
                shape
                    .as_cuboid()
                    .map(|c| OrientedBox::from_cuboid(c, &pose)),
            );
            shapes.push(shape);
            poses.push(pose);
        }
        let bvh = Bvh::from_leaves(BvhBuildStrategy::default(), &aabbs);
        Ok(CollisionScene {
            obstacles,
            shapes,
            poses,
            boxes,
            bounds,
            aabbs,
            bvh,
        })
    }

    /// The obstacles, in input order.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The AABB enclosing every obstacle, or `None` for an empty scene.
    pub fn aabb(&self) -> Option<Aabb> {
        self.aabbs.iter().copied().reduce(|a, b| a.merged(&b))
    }

    /// World AABB of obstacle `index` (as used by the broad phase).
    pub fn obstacle_aabb(&self, index: usize) -> Option<&Aabb> {
        self.aabbs.get(index)
    }

    /// Whether any obstacle's AABB overlaps `aabb`. A `false` answer proves that nothing inside
    /// `aabb` can touch the scene, so a robot can test its overall bounding box first.
    pub fn aabb_may_intersect(&self, aabb: &Aabb) -> bool {
        if self.aabbs.len() <= FLAT_SCAN_MAX {
            return self.aabbs.iter().any(|b| b.intersects(aabb));
        }
        self.bvh.intersect_aabb(aabb).next().is_some()
    }

    fn pair_intersects(&self, obstacle: usize, shape: &dyn Shape, pose: &Pose) -> bool {
        query::intersection_test(
            pose,
            shape,
            &self.poses[obstacle],
            self.shapes[obstacle].as_ref(),
        )
        .map(|r| r.intersecting)
        .unwrap_or(true)
    }

    /// Whether `hit` holds for any obstacle whose AABB overlaps `aabb`.
    fn any_candidate(&self, aabb: &Aabb, mut hit: impl FnMut(usize) -> bool) -> bool {
        if self.aabbs.len() <= FLAT_SCAN_MAX {
            return self
                .aabbs
                .iter()
                .enumerate()
                .any(|(leaf, b)| b.intersects(aabb) && hit(leaf));
        }
        self.bvh.intersect_aabb(aabb).any(|leaf| hit(leaf as usize))
    }

    /// Whether `shape` at `pose` intersects any obstacle. Cuboids take [`Self::intersects_box`].
    pub fn intersects(&self, shape: &dyn Shape, pose: &Pose) -> bool {
        if let Some(cuboid) = shape.as_cuboid() {
            return self.intersects_box(&OrientedBox::from_cuboid(cuboid, pose));
        }
        self.any_candidate(&shape.compute_aabb(pose), |leaf| {
            self.pair_intersects(leaf, shape, pose)
        })
    }

    /// Whether the box intersects any obstacle: box obstacles by the separating-axis test (parry's
    /// answer, several times cheaper than its shape dispatch), others through parry.
    pub fn intersects_box(&self, query_box: &OrientedBox) -> bool {
        let mut as_parry = None;
        self.any_candidate(&query_box.aabb(), |leaf| match &self.boxes[leaf] {
            Some(obstacle) => query_box.intersects(obstacle),
            None => {
                let (cuboid, pose) = as_parry.get_or_insert_with(|| query_box.to_cuboid());
                self.pair_intersects(leaf, &*cuboid, pose)
            }
        })
    }

    /// Whether any of the posed shapes intersects any obstacle; stops at the first hit.
    pub fn intersects_any<'a>(
        &self,
        posed: impl IntoIterator<Item = (&'a dyn Shape, &'a Pose)>,
    ) -> bool {
        posed
            .into_iter()
            .any(|(shape, pose)| self.intersects(shape, pose))
    }

    /// A lower bound on the clearance between the box `query` and the nearest obstacle,
    /// continuous in the box's pose: [`box_distance_lower_bound`] against each obstacle's box
    /// (a cylinder's enclosing box); 0 when they intersect, `f64::INFINITY` for an empty scene.
    /// What a motion's clearance is proven with; [`CollisionScene::distance`] measures.
    pub fn clearance_lower_bound(&self, query: &OrientedBox) -> f64 {
        self.nearest(&query.aabb(), |index, _| {
            f64::from(box_distance_lower_bound(query, &self.bounds[index]))
        })
    }

    /// Clearance between `shape` at `pose` and the nearest obstacle by parry's distance query:
    /// 0 when intersecting, `f64::INFINITY` for an empty scene. Near a contact between nearly
    /// parallel faces parry's f32 answer can jump by centimetres between close poses; bound a
    /// motion with [`CollisionScene::clearance_lower_bound`] instead.
    pub fn distance(&self, shape: &dyn Shape, pose: &Pose) -> f64 {
        self.nearest(&shape.compute_aabb(pose), |index, gap| {
            match query::distance(pose, shape, &self.poses[index], self.shapes[index].as_ref()) {
                Ok(r) => f64::from(r.distance.max(0.0)),
                // Unknown pair: the AABB gap is the best safe answer.
                Err(_) => gap,
            }
        })
    }

    /// The smallest `measure(obstacle, AABB gap)` over the obstacles, visited in order of their
    /// AABB gap to `aabb` and stopping once a gap cannot beat the best (or the best is 0):
    /// `f64::INFINITY` for an empty scene.
    fn nearest(&self, aabb: &Aabb, mut measure: impl FnMut(usize, f64) -> f64) -> f64 {
        let mut order: Vec<(f64, usize)> = self
            .aabbs
            .iter()
            .enumerate()
            .map(|(i, b)| (aabb_gap(aabb, b), i))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut best = f64::INFINITY;
        for (gap, index) in order {
            if gap >= best || best == 0.0 {
                break;
            }
            best = best.min(measure(index, gap));
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d::shape::Ball;

    fn office() -> CollisionScene {
        CollisionScene::new(vec![
            Obstacle::axis_aligned_box("wall", [0.0, 2.0, 0.5], [3.0, 0.05, 0.5]),
            Obstacle {
                name: "pillar".into(),
                shape: ObstacleShape::Cylinder {
                    radius: 0.2,
                    half_height: 1.0,
                },
                pose: Isometry3::translation(2.0, 0.0, 1.0),
            },
        ])
        .expect("valid scene")
    }

    fn translated(x: f32, y: f32, z: f32) -> Pose {
        Pose::translation(x, y, z)
    }

    #[test]
    fn ball_hits_wall_and_misses_in_free_space() {
        let scene = office();
        let ball = Ball::new(0.1);
        assert!(scene.intersects(&ball, &translated(0.0, 1.9, 0.5)));
        assert!(!scene.intersects(&ball, &translated(0.0, 1.0, 0.5)));
    }

    #[test]
    fn cylinder_axis_is_z() {
        let scene = office();
        let ball = Ball::new(0.05);
        // 0.9 m up the axis is inside a z-axis cylinder of half height 1 centred at z = 1.
        assert!(scene.intersects(&ball, &translated(2.0, 0.0, 1.9)));
        // 0.5 m along y would be inside a y-axis cylinder but is outside this one.
        assert!(!scene.intersects(&ball, &translated(2.0, 0.5, 1.0)));
    }

    #[test]
    fn intersects_any_reports_one_hit_among_many() {
        let scene = office();
        let ball = Ball::new(0.1);
        let free = translated(0.0, 0.0, 0.5);
        let hit = translated(0.0, 2.0, 0.5);
        let shapes: [(&dyn Shape, &Pose); 2] = [(&ball, &free), (&ball, &hit)];
        assert!(scene.intersects_any(shapes));
        assert!(!scene.intersects_any([(&ball as &dyn Shape, &free)]));
    }

    #[test]
    fn distance_is_clearance_and_zero_when_touching() {
        let scene = office();
        let ball = Ball::new(0.1);
        let d = scene.distance(&ball, &translated(0.0, 1.0, 0.5));
        assert!((d - 0.85).abs() < 1e-4, "got {d}");
        assert_eq!(scene.distance(&ball, &translated(0.0, 2.0, 0.5)), 0.0);
        let empty = CollisionScene::new(Vec::new()).expect("empty scene is valid");
        assert_eq!(empty.distance(&ball, &free_pose()), f64::INFINITY);
        assert!(empty.aabb().is_none());
    }

    fn free_pose() -> Pose {
        translated(0.0, 0.0, 0.0)
    }

    #[test]
    fn aabb_fast_path_and_scene_bounds() {
        let scene = office();
        let bounds = scene.aabb().expect("non-empty");
        assert!(bounds.mins.x <= -3.0 + 1e-6 && bounds.maxs.x >= 3.0 - 1e-6);
        let far = crate::convert::aabb_from_f64([10.0; 3], [11.0; 3]);
        assert!(!scene.aabb_may_intersect(&far));
        let near = crate::convert::aabb_from_f64([-0.1, 1.9, 0.0], [0.1, 2.1, 0.1]);
        assert!(scene.aabb_may_intersect(&near));
    }

    proptest::proptest! {
        #[test]
        fn cuboid_queries_agree_with_parry_on_every_obstacle(
            half in proptest::array::uniform3(0.02f32..0.6),
            centre in proptest::array::uniform3(-1.0f64..3.0),
            angles in proptest::array::uniform3(-3.2f64..3.2),
        ) {
            let mut obstacles = office().obstacles().to_vec();
            obstacles.push(Obstacle {
                name: "tilted".into(),
                shape: ObstacleShape::Box { half_extents: [0.4, 0.1, 0.3] },
                pose: Isometry3::new(
                    nalgebra::Vector3::new(1.0, 1.0, 0.8),
                    nalgebra::Vector3::new(0.4, -0.3, 0.9),
                ),
            });
            let scene = CollisionScene::new(obstacles).expect("valid scene");
            let cuboid = Cuboid::new(Vector::from(half));
            let pose = pose_from_isometry(&Isometry3::new(
                nalgebra::Vector3::from(centre),
                nalgebra::Vector3::from(angles),
            ));
            let parry_hits = (0..scene.shapes.len()).any(|i| {
                query::intersection_test(&pose, &cuboid, &scene.poses[i], scene.shapes[i].as_ref())
                    .expect("supported")
                    .intersecting
            });
            if scene.intersects(&cuboid, &pose) != parry_hits {
                let depth = (0..scene.shapes.len())
                    .filter_map(|i| {
                        query::contact(&pose, &cuboid, &scene.poses[i], scene.shapes[i].as_ref(), 1.0)
                            .expect("supported")
                    })
                    .map(|c| c.dist.abs())
                    .fold(f32::INFINITY, f32::min);
                proptest::prop_assert!(depth < 1e-5, "disagreement {depth} m from touching");
            }
        }
    }

    #[test]
    fn bad_sizes_name_the_obstacle() {
        let err = CollisionScene::new(vec![
            Obstacle::axis_aligned_box("ok", [0.0; 3], [1.0; 3]),
            Obstacle::axis_aligned_box("flat", [0.0; 3], [1.0, 0.0, 1.0]),
        ])
        .unwrap_err();
        assert_eq!(
            err,
            SceneError::InvalidSize {
                index: 1,
                name: "flat".into(),
                field: "half_extents[1]",
                value: 0.0
            }
        );
        let err = CollisionScene::new(vec![Obstacle {
            name: "post".into(),
            shape: ObstacleShape::Cylinder {
                radius: f64::NAN,
                half_height: 1.0,
            },
            pose: Isometry3::identity(),
        }])
        .unwrap_err();
        assert!(matches!(
            err,
            SceneError::InvalidSize {
                field: "radius",
                ..
            }
        ));
        assert!(err.to_string().contains("post"));
        let mut pose = Isometry3::identity();
        pose.translation.vector.x = f64::INFINITY;
        let err = CollisionScene::new(vec![Obstacle {
            name: "lost".into(),
            shape: ObstacleShape::Box {
                half_extents: [1.0; 3],
            },
            pose,
        }])
        .unwrap_err();
        assert_eq!(
            err,
            SceneError::NonFinitePose {
                index: 0,
                name: "lost".into()
            }
        );
        // Finite, but past what f32 queries resolve: a wall 1e15 m long, or one far away.
        let err = CollisionScene::new(vec![Obstacle::axis_aligned_box(
            "long wall",
            [0.0; 3],
            [0.1, 5e14, 1.0],
        )])
        .unwrap_err();
        assert!(matches!(
            err,
            SceneError::InvalidSize {
                field: "half_extents[1]",
                ..
            }
        ));
        let err = CollisionScene::new(vec![Obstacle::axis_aligned_box(
            "far wall",
            [2e4, 0.0, 0.0],
            [0.1; 3],
        )])
        .unwrap_err();
        assert!(matches!(err, SceneError::NonFinitePose { index: 0, .. }));
    }
}
