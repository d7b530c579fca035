//! A conservative sphere model of the robot's collision geometry, tested against the scene; the
//! self-collision pairs stay with the exact pair test.
//!
//! Every shape is covered by spheres, each the circumscribed sphere of one cell of a grid:
//!
//! - a box is cut into a grid of equal cells, chosen among the grids of at most 16 cells an axis
//!   as the one with the fewest cells whose spheres stand out of their cells by at most
//!   [`SPHERE_PROTRUSION`] along the cell's shortest axis (the most a corner sphere stands out of
//!   a face), or, when none does, the one that stands out least; each cell is covered by the
//!   sphere through its corners;
//! - a cylinder gets the grid of its bounding box, less the cells that miss the cylinder;
//! - a capsule is cut into pieces of its segment of half-length at most half its radius (at most
//!   16), each covered by a sphere of radius `r + l` (`l`: the piece's half-length);
//! - a ball is its own sphere; a convex hull (or any other shape) is covered as its bounding box.
//!
//! A cell lies inside its circumscribed sphere and the kept cells cover the shape (or its bounding
//! box), so every point of the link's geometry lies in one of its spheres; radii are grown by
//! the checks' bound margin (1 mm) so that the f32 rounding of the exact checks never finds a
//! contact the spheres miss. Hence a state the sphere model accepts, the exact checks accept too
//! (tested on random states); the converse does not hold, the spheres being larger.
//!
//! Self-collision is not tested sphere against sphere: the grown spheres of two links that sit
//! close together (a shoulder and the torso) overlap where the shapes do not, which would reject
//! most states. The sphere checks run the exact pair test instead.

use collision::{CollisionScene, ObstacleShape};
use nalgebra::{Matrix3, Point3, Vector3};

use super::sphere_batch::Identity;
use super::{BOUND_MARGIN, CollisionSubset, CollisionWorkspace, LinkShape};
use crate::fk::LinkPoses;
use crate::model::RobotModel;

/// A sphere in a link's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkSphere {
    /// Centre in the link frame (m).
    pub center: Point3<f64>,
    /// Radius (m), the bound margin included.
    pub radius: f64,
}

/// The sphere model of a robot: spheres per link and a bounding sphere per link.
#[derive(Debug, Clone, PartialEq)]
pub struct SphereModel {
    /// Per link, its spheres (empty without geometry).
    spheres: Vec<Vec<LinkSphere>>,
    /// Per link, a sphere around all of its spheres (link frame).
    bounds: Vec<Option<LinkSphere>>,
    geometry_links: Vec<usize>,
}

/// One obstacle as the sphere tests read it: the world-to-obstacle transform and its shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SphereObstacle {
    pub(super) to_local: Matrix3<f64>,
    pub(super) center: Vector3<f64>,
    pub(super) shape: ObstacleShape,
    /// World AABB (min, max) for a cheap first test.
    pub(super) lo: Vector3<f64>,
    pub(super) hi: Vector3<f64>,
}

/// A scene prepared for sphere tests (f64, no parry).
#[derive(Debug, Clone, PartialEq)]
pub struct SphereScene {
    obstacles: Vec<SphereObstacle>,
    identity: Identity,
}

impl SphereScene {
    /// The obstacles of `scene`.
    pub fn new(scene: &CollisionScene) -> Self {
        let obstacles = scene
            .obstacles()
            .iter()
            .map(|o| {
                let turn = *o.pose.rotation.to_rotation_matrix().matrix();
                let half = match o.shape {
                    ObstacleShape::Box { half_extents } => Vector3::from(half_extents),
                    ObstacleShape::Cylinder {
                        radius,
                        half_height,
                    } => Vector3::new(radius, radius, half_height),
                };
                let reach = turn.abs() * half;
                let center = o.pose.translation.vector;
                SphereObstacle {
                    to_local: turn.transpose(),
                    center,
                    shape: o.shape,
                    lo: center - reach,
                    hi: center + reach,
                }
            })
            .collect();
        Self {
            obstacles,
            identity: Identity::new(),
        }
    }

    /// Which scene this is, for a batch workspace's prepared obstacles.
    pub(super) fn identity(&self) -> Identity {
        self.identity
    }

    /// The obstacles.
    pub(super) fn obstacles(&self) -> &[SphereObstacle] {
        &self.obstacles
    }

    /// Whether a ball at `c` of radius `r` meets an obstacle.
    pub(super) fn touches(&self, c: &Vector3<f64>, r: f64) -> bool {
        self.obstacles.iter().any(|o| {
            let outside = (o.lo - c).sup(&(c - o.hi)).sup(&Vector3::zeros());
            if outside.norm_squared() > r * r {
                return false;
            }
            let local = o.to_local * (c - o.center);
            let gap = match o.shape {
                ObstacleShape::Box { half_extents } => {
                    (local.abs() - Vector3::from(half_extents)).sup(&Vector3::zeros())
                }
                ObstacleShape::Cylinder {
                    radius,
                    half_height,
                } => {
                    let radial = (local.xy().norm() - radius).max(0.0);
                    Vector3::new(radial, 0.0, (local.z.abs() - half_height).max(0.0))
                }
            };
            gap.norm_squared() <= r * r
        })
    }
}

/// Most cells along one axis of a grid (a long thin shape gets longer cells, and so larger
/// spheres, rather than unbounded counts).
const MAX_CELLS: usize = 16;

/// How far (m) a cell's sphere may stand out of its cell along the cell's shortest axis when the
/// grid is chosen: the fewest cells that keep within it win.
pub const SPHERE_PROTRUSION: f64 = 0.025;

/// How far the sphere through the corners of a cell of half size `cell` stands out of the cell
/// along its shortest axis (the most it stands out in any direction of a box's face).
fn protrusion(cell: Vector3<f64>) -> f64 {
    cell.norm() - cell.min()
}

/// The cell counts along each axis of a grid over a box of half extents `half`: the fewest cells
/// whose spheres stand out by at most [`SPHERE_PROTRUSION`], or, when no grid of at most
/// [`MAX_CELLS`] an axis does, the grid whose spheres stand out least.
fn grid_counts(half: Vector3<f64>) -> Vector3<usize> {
    let mut best: Option<(bool, usize, f64, Vector3<usize>)> = None;
    for i in 1..=MAX_CELLS {
        for j in 1..=MAX_CELLS {
            for k in 1..=MAX_CELLS {
                let counts = Vector3::new(i, j, k);
                let out = protrusion(half.component_div(&counts.map(|n| n as f64)));
                let fits = out <= SPHERE_PROTRUSION;
                let cells = i * j * k;
                // Fitting grids first, by count then protrusion; else by protrusion alone.
                let better = best.is_none_or(|(bf, bc, bo, _)| match (fits, bf) {
                    (true, false) => true,
                    (false, true) => false,
                    (true, true) => (cells, out) < (bc, bo),
                    (false, false) => out < bo,
                });
                if better {
                    best = Some((fits, cells, out, counts));
                }
            }
        }
    }
    best.map_or(Vector3::repeat(1), |(.., counts)| counts)
}

/// Grid cells of a box of half extents `half` ([`grid_counts`]): their centres and their common
/// half size.
fn box_cells(half: Vector3<f64>) -> (Vec<Vector3<f64>>, Vector3<f64>) {
    let counts = grid_counts(half);
    let cell_half = half.component_div(&counts.map(|n| n as f64));
    let mut centres = Vec::with_capacity(counts.product());
    for i in 0..counts.x {
        for j in 0..counts.y {
            for k in 0..counts.z {
                let index = Vector3::new(i, j, k).map(|n| n as f64);
                centres
                    .push(-half + cell_half.component_mul(&(index * 2.0 + Vector3::repeat(1.0))));
            }
        }
    }
    (centres, cell_half)
}

/// The covering spheres of a cylinder of radius `r` and half-height `h` along y (parry's axis):
/// the cells of a grid over its bounding box that meet it. A cell that misses the cylinder holds
/// none of its points, so dropping it keeps the cover.
fn cylinder_spheres(r: f64, h: f64) -> Vec<(Point3<f64>, f64)> {
    let (centres, cell) = box_cells(Vector3::new(r, h, r));
    centres
        .into_iter()
        .filter(|c| {
            // The point of the cell's cross-section nearest the axis.
            let dx = (c.x.abs() - cell.x).max(0.0);
            let dz = (c.z.abs() - cell.z).max(0.0);
            dx.hypot(dz) <= r
        })
        .map(|c| (Point3::from(c), cell.norm()))
        .collect()
}

/// The covering spheres of one shape in its own frame (module docs).
fn shape_spheres(shape: &LinkShape) -> Vec<(Point3<f64>, f64)> {
    let s = shape.shape.as_ref();
    if let Some(ball) = s.as_ball() {
        return vec![(Point3::origin(), f64::from(ball.radius))];
    }
    if let Some(cylinder) = s.as_cylinder() {
        return cylinder_spheres(f64::from(cylinder.radius), f64::from(cylinder.half_height));
    }
    if let Some(capsule) = s.as_capsule() {
        let a = Vector3::new(
            capsule.segment.a.x,
            capsule.segment.a.y,
            capsule.segment.a.z,
        );
        let b = Vector3::new(
            capsule.segment.b.x,
            capsule.segment.b.y,
            capsule.segment.b.z,
        );
        let (a, b) = (a.cast::<f64>(), b.cast::<f64>());
        let r = f64::from(capsule.radius);
        let length = (b - a).norm();
        let n = ((length / r).ceil() as usize).clamp(1, MAX_CELLS);
        let piece = length / (2 * n) as f64;
        return (0..n)
            .map(|i| {
                let t = (2 * i + 1) as f64 / (2 * n) as f64;
                (Point3::from(a + (b - a) * t), r + piece)
            })
            .collect();
    }
    let (half, centre) = if let Some(cuboid) = s.as_cuboid() {
        let h = cuboid.half_extents;
        (Vector3::new(h.x, h.y, h.z).cast::<f64>(), Vector3::zeros())
    } else {
        let aabb = s.compute_local_aabb();
        let (lo, hi) = collision::convert::aabb_to_f64(&aabb);
        let (lo, hi) = (Vector3::from(lo), Vector3::from(hi));
        ((hi - lo) / 2.0, (hi + lo) / 2.0)
    };
    let (centres, cell_half) = box_cells(half);
    centres
        .into_iter()
        .map(|c| (Point3::from(centre + c), cell_half.norm()))
        .collect()
}

impl RobotModel {
    /// The sphere model of this robot's collision geometry (module docs).
    pub fn sphere_model(&self) -> SphereModel {
        let collision = &self.collision;
        let spheres: Vec<Vec<LinkSphere>> = (0..self.links.len())
            .map(|link| {
                collision
                    .link_shapes(link)
                    .iter()
                    .flat_map(|shape| {
                        shape_spheres(shape).into_iter().map(|(c, r)| LinkSphere {
                            center: shape.offset * c,
                            radius: r + BOUND_MARGIN,
                        })
                    })
                    .collect()
            })
            .collect();
        let bounds = spheres.iter().map(|s| enclosing(s.as_slice())).collect();
        SphereModel {
            spheres,
            bounds,
            geometry_links: collision.geometry_links.clone(),
        }
    }
}

/// A sphere around `spheres` (centred on their centres' mean), `None` for none.
pub(super) fn enclosing(spheres: &[LinkSphere]) -> Option<LinkSphere> {
    if spheres.is_empty() {
        return None;
    }
    let mean = spheres
        .iter()
        .map(|s| s.center.coords)
        .sum::<Vector3<f64>>()
        / spheres.len() as f64;
    let radius = spheres
        .iter()
        .map(|s| (s.center.coords - mean).norm() + s.radius)
        .fold(0.0, f64::max);
    Some(LinkSphere {
        center: Point3::from(mean),
        radius,
    })
}

impl SphereModel {
    /// Link `link`'s spheres in its frame.
    pub fn link_spheres(&self, link: usize) -> &[LinkSphere] {
        self.spheres.get(link).map_or(&[], Vec::as_slice)
    }

    /// A sphere (link frame) around all of link `link`'s spheres, `None` without geometry.
    pub fn link_bound(&self, link: usize) -> Option<LinkSphere> {
        self.bounds.get(link).copied().flatten()
    }

    /// How many spheres each link has, in link order.
    pub fn counts(&self) -> Vec<usize> {
        self.spheres.iter().map(Vec::len).collect()
    }

    /// Whether a sphere of any of `links`, posed by `poses`, meets `scene`: the scalar (f64)
    /// reference of the batch check. Each link is tested first through its bounding sphere.
    pub fn links_touch_scene(
        &self,
        links: &[usize],
        poses: &LinkPoses,
        scene: &SphereScene,
    ) -> bool {
        let world = |link: usize, s: &LinkSphere| (poses.poses()[link] * s.center).coords;
        links.iter().any(|&link| {
            let Some(bound) = self.link_bound(link) else {
                return false;
            };
            scene.touches(&world(link, &bound), bound.radius)
                && self.spheres[link]
                    .iter()
                    .any(|s| scene.touches(&world(link, s), s.radius))
        })
    }

    /// Whether `state` is within limits, its spheres clear of `scene` and its checked link pairs
    /// free of contact by the exact pair test. Sound: never true for a state the exact
    /// [`RobotModel::is_state_valid`] rejects, since the spheres cover the geometry.
    pub fn is_state_valid(
        &self,
        model: &RobotModel,
        state: &[f64],
        scene: &SphereScene,
        workspace: &mut CollisionWorkspace,
    ) -> bool {
        if !model.state_in_limits(state) || workspace.update(model, state).is_err() {
            return false;
        }
        let collision = &model.collision;
        !self.links_touch_scene(&self.geometry_links, workspace.link_poses(), scene)
            && !collision.self_collides(&collision.pairs, workspace)
    }

    /// [`SphereModel::is_state_valid`] restricted to `subset`, as
    /// [`RobotModel::is_state_valid_subset`] is: sound when the variables outside the subset
    /// hold values at which the full check passed.
    pub fn is_state_valid_subset(
        &self,
        model: &RobotModel,
        state: &[f64],
        scene: &SphereScene,
        subset: &CollisionSubset,
        workspace: &mut CollisionWorkspace,
    ) -> bool {
        if subset.link_count != model.links.len()
            || !model.state_in_limits(state)
            || workspace.update(model, state).is_err()
        {
            return false;
        }
        !self.links_touch_scene(&subset.scene_links, workspace.link_poses(), scene)
            && !model.collision.self_collides(&subset.pairs, workspace)
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use collision::Obstacle;
    use nalgebra::Isometry3;
    use parry3d::math::Vector;
    use rand::{RngExt, SeedableRng};

    /// Points of a shape (its frame): random points it contains and its extreme points along
    /// 26 directions.
    fn points_of(shape: &LinkShape, rng: &mut impl rand::Rng) -> Vec<Point3<f64>> {
        let s = shape.shape.as_ref();
        let aabb = s.compute_local_aabb();
        let mut points = Vec::new();
        for _ in 0..400 {
            let p = Vector::new(
                rng.random_range(aabb.mins.x..=aabb.maxs.x),
                rng.random_range(aabb.mins.y..=aabb.maxs.y),
                rng.random_range(aabb.mins.z..=aabb.maxs.z),
            );
            if s.contains_local_point(p) {
                points.push(p);
            }
        }
        if let Some(support) = s.as_support_map() {
            for i in -1..=1 {
                for j in -1..=1 {
                    for k in -1..=1 {
                        if (i, j, k) != (0, 0, 0) {
                            let d = Vector::new(i as f32, j as f32, k as f32);
                            points.push(support.local_support_point(d));
                        }
                    }
                }
            }
        }
        points
            .into_iter()
            .map(|p| Point3::new(f64::from(p.x), f64::from(p.y), f64::from(p.z)))
            .collect()
    }

    #[test]
    fn every_point_of_every_link_lies_in_one_of_its_spheres() {
        let model = RobotModel::pr2();
        let spheres = model.sphere_model();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut tested = 0;
        for shape in model.collision().shapes() {
            let own = spheres.link_spheres(shape.link);
            for p in points_of(shape, &mut rng) {
                let in_link = shape.offset * p;
                // Without the margin: the geometry itself is covered.
                let covered = own
                    .iter()
                    .any(|s| (in_link - s.center).norm() <= s.radius - BOUND_MARGIN + 1e-6);
                assert!(covered, "link {} point {in_link:?}", shape.link);
                tested += 1;
            }
        }
        assert!(tested > 10_000, "{tested} points");
        let counts = spheres.counts();
        for &link in &model.collision().geometry_links {
            assert!(counts[link] > 0, "link {link} has geometry but no sphere");
        }
    }

    /// Furniture close around the robot, a thin plate, a pillar and a turned box (the batch
    /// tests use it too).
    pub(in crate::collision) fn cluttered() -> CollisionScene {
        CollisionScene::new(vec![
            Obstacle::axis_aligned_box("desk", [0.75, 0.0, 0.36], [0.3, 0.6, 0.36]),
            Obstacle::axis_aligned_box("shelf", [0.0, -0.8, 0.9], [0.5, 0.15, 0.9]),
            Obstacle::axis_aligned_box("plate", [0.0, 0.75, 1.0], [0.4, 0.004, 0.3]),
            Obstacle {
                name: "pillar".into(),
                shape: ObstacleShape::Cylinder {
                    radius: 0.1,
                    half_height: 1.0,
                },
                pose: Isometry3::translation(-0.6, 0.4, 1.0),
            },
            Obstacle {
                name: "tilted".into(),
                shape: ObstacleShape::Box {
                    half_extents: [0.2, 0.02, 0.3],
                },
                pose: Isometry3::new(Vector3::new(-0.5, -0.5, 0.8), Vector3::z() * 0.7),
            },
        ])
        .expect("scene")
    }

    #[test]
    fn the_sphere_check_never_accepts_a_state_the_exact_check_rejects() {
        use std::f64::consts::PI;
        let model = RobotModel::pr2();
        let spheres = model.sphere_model();
        let scene = cluttered();
        let prepared = SphereScene::new(&scene);
        let mut workspace = model.collision_workspace();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (mut both, mut exact_only, mut rejected) = (0, 0, 0);
        let mut tucked = model.default_state();
        for arm in ["left_arm", "right_arm"] {
            model
                .apply_named_pose(&mut tucked, arm, "tuck")
                .expect("pose");
        }
        for k in 0..20_000 {
            // Half the states near the tucked pose (mostly valid), half anywhere.
            let state: Vec<f64> = model
                .variables()
                .iter()
                .enumerate()
                .map(|(i, v)| {
                    let near = k % 2 == 0;
                    match (i, v.bounds) {
                        (0, _) if near => rng.random_range(-0.15..-0.05),
                        (1, _) if near => rng.random_range(-0.05..0.05),
                        (2, _) if near => rng.random_range(-0.3..0.3),
                        (0 | 1, _) => rng.random_range(-0.8..0.8),
                        (2, _) => rng.random_range(-PI..PI),
                        (_, Some(b)) if near => b.clamp(tucked[i] + rng.random_range(-0.3..0.3)),
                        (_, Some(b)) => rng.random_range(b.lower..=b.upper),
                        (_, None) => rng.random_range(-PI..PI),
                    }
                })
                .collect();
            let exact = model.is_state_valid(&state, &scene);
            let sphere = spheres.is_state_valid(&model, &state, &prepared, &mut workspace);
            assert!(
                exact || !sphere,
                "the spheres accept a colliding state: {state:?}"
            );
            match (exact, sphere) {
                (true, true) => both += 1,
                (true, false) => exact_only += 1,
                _ => rejected += 1,
            }
        }
        // Both kinds are well represented, and the spheres accept most of what the exact check
        // does (453 of 484 at this seed): tight enough to serve as a fast path.
        assert!(
            both >= 20 && rejected >= 1000 && both * 10 >= (both + exact_only) * 8,
            "{both} both, {exact_only} exact only, {rejected} rejected"
        );
    }
}
