//! Collision geometry: per-link parry shapes from the URDF, posed by forward kinematics and tested
//! against a [`CollisionScene`] and against each other.
//!
//! Self-collision checks skip a link pair when any of these holds (MoveIt's conventions):
//! - the links belong to the same rigid body (connected only through fixed joints);
//! - their rigid bodies are adjacent (one moving joint between them);
//! - the SRDF disables the pair (`<disable_collisions>`);
//! - with [`crate::LoadOptions::disable_default_collisions`], the pair already touches in
//!   [`RobotModel::default_state`] ("Default" pairs in MoveIt's setup assistant).

use crate::error::ModelError;
use crate::fk::LinkPoses;
use crate::mesh::{candidate_paths, read_stl};
use crate::model::{
    BASE_DOF, JointKind, JointValue, LoadOptions, MissingMesh, RobotModel, urdf_pose,
};
use crate::srdf::Srdf;
use crate::urdf::UrdfDocument;
use collision::convert::{aabb_from_f64, aabb_to_f64, pose_from_isometry};
use collision::{CollisionScene, OrientedBox, oriented_boxes_separated};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::{Mat3, Pose, Vector};
use parry3d::query;
use parry3d::shape::SharedShape;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Radius (m) of the sphere that replaces a missing mesh under
/// [`MissingMesh::WarnAndUsePrimitive`].
pub const MISSING_MESH_FALLBACK_RADIUS: f64 = 0.05;

/// Which URDF geometry a collision shape came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ShapeKind {
    /// `<box>`.
    Box,
    /// `<cylinder>` (along the geometry frame's z axis).
    Cylinder,
    /// `<capsule>` (along z).
    Capsule,
    /// `<sphere>`.
    Sphere,
    /// `<mesh>`, as the convex hull of its vertices.
    ConvexMesh,
    /// A missing mesh replaced by a sphere.
    MeshFallback,
}

impl ShapeKind {
    /// Lower-case name used in summaries.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Box => "box",
            Self::Cylinder => "cylinder",
            Self::Capsule => "capsule",
            Self::Sphere => "sphere",
            Self::ConvexMesh => "convex_mesh",
            Self::MeshFallback => "mesh_fallback",
        }
    }
}

/// One collision shape of a link.
#[derive(Clone)]
pub struct LinkShape {
    /// The link's index.
    pub link: usize,
    /// Pose of the parry shape in the link frame (includes the y→z turn of cylinders).
    pub offset: Isometry3<f64>,
    /// The shape.
    pub shape: SharedShape,
    /// Where it came from.
    pub kind: ShapeKind,
}

impl std::fmt::Debug for LinkShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LinkShape")
            .field("link", &self.link)
            .field("offset", &self.offset)
            .field("kind", &self.kind)
            .finish_non_exhaustive()
    }
}

/// Why a link pair is not checked for self-collision.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PairSkipReason {
    /// Same rigid body, or bodies one moving joint apart.
    Adjacent,
    /// Disabled by the SRDF.
    Srdf,
    /// In contact in the default state.
    Default,
}

/// The robot's collision geometry and the self-collision pairs to check.
#[derive(Debug, Clone, Default)]
pub struct CollisionModel {
    pub(crate) shapes: Vec<LinkShape>,
    /// Per link, the range of its shapes in `shapes`.
    pub(crate) link_shapes: Vec<(usize, usize)>,
    /// Link pairs (a < b) checked for self-collision.
    pub(crate) pairs: Vec<(usize, usize)>,
    /// Link pairs with geometry that are skipped, and why.
    pub(crate) skipped: Vec<((usize, usize), PairSkipReason)>,
    /// Per shape, its AABB in its own frame.
    pub(crate) local_aabbs: Vec<Aabb>,
    /// Per link, a box in the link frame around all its shapes (`None` without geometry).
    pub(crate) link_boxes: Vec<Option<LinkBox>>,
    /// Links with geometry, in link order.
    pub(crate) geometry_links: Vec<usize>,
}

/// An axis-aligned box in a link's frame enclosing the link's shapes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LinkBox {
    center: Vector3<f64>,
    half: Vector3<f64>,
}

/// Slack (m) added to every bound before it may rule a contact out: far above the f32 rounding
/// of shape poses (about 1 µm at 10 m) and parry's contact tolerance, far below any clearance
/// that matters, so a bound never drops a contact the exact test would find.
const BOUND_MARGIN: f64 = 1e-3;

/// [`BOUND_MARGIN`] plus f32 rounding at `magnitude` metres from the origin.
fn bound_margin(magnitude: f64) -> f64 {
    BOUND_MARGIN + 1e-6 * magnitude
}

/// Scratch space for collision checks: link poses (the forward-kinematics cache), and world
/// bounds and poses of links and shapes, each recomputed only after its link moved. One per
/// thread.
#[derive(Debug, Clone)]
pub struct CollisionWorkspace {
    links: LinkPoses,
    shape_poses: Vec<Pose>,
    shape_aabbs: Vec<Aabb>,
    /// Per link, the world AABB of its [`LinkBox`] (with margin).
    link_aabbs: Vec<Aabb>,
    /// Per link: `link_aabbs` is out of date.
    link_aabb_stale: Vec<bool>,
    /// Per link: its shapes' poses and AABBs are out of date.
    shapes_stale: Vec<bool>,
    /// Obstacle AABBs overlapping the bounds of the links being checked.
    candidates: Vec<Aabb>,
}

/// The part of the collision checks affected by a set of state variables: the links they move
/// (checked against the scene) and the self-collision pairs whose relative pose they change.
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionSubset {
    /// Links moved by the variables.
    pub moved_links: Vec<usize>,
    /// Moved links with geometry: those tested against the scene.
    pub(crate) scene_links: Vec<usize>,
    /// Self-collision pairs with a moving joint on the kinematic path between the two links.
    pub(crate) pairs: Vec<(usize, usize)>,
    /// Links of the model it was made for: a subset of another model is never used.
    pub(crate) link_count: usize,
}

impl CollisionSubset {
    /// The self-collision pairs this subset checks: those whose relative pose the variables
    /// change (each `(a, b)` with `a < b`).
    pub fn checked_pairs(&self) -> &[(usize, usize)] {
        &self.pairs
    }

    /// The links this subset tests against the scene (moved links with geometry).
    pub fn scene_links(&self) -> &[usize] {
        &self.scene_links
    }
}

impl CollisionModel {
    /// Every collision shape, grouped by link.
    pub fn shapes(&self) -> &[LinkShape] {
        &self.shapes
    }

    /// The shapes of link `link`.
    pub fn link_shapes(&self, link: usize) -> &[LinkShape] {
        self.link_shapes
            .get(link)
            .map_or(&[], |&(start, end)| &self.shapes[start..end])
    }

    /// Link pairs checked for self-collision (each `(a, b)` with `a < b`).
    pub fn checked_pairs(&self) -> &[(usize, usize)] {
        &self.pairs
    }

    /// Link pairs with geometry that are not checked, and why.
    pub fn skipped_pairs(&self) -> &[((usize, usize), PairSkipReason)] {
        &self.skipped
    }

    pub(crate) fn build(
        model: &RobotModel,
        doc: &UrdfDocument,
        new_index: &[usize],
        srdf: Option<&Srdf>,
        base_dir: &Path,
        options: &LoadOptions,
    ) -> Result<(Self, Vec<String>), ModelError> {
        let mut warnings = Vec::new();
        let mut per_link: Vec<Vec<LinkShape>> = vec![Vec::new(); model.links.len()];
        let mut hull_cache: HashMap<(PathBuf, [u64; 3]), SharedShape> = HashMap::new();
        for (urdf_index, urdf_link) in doc.robot.links.iter().enumerate() {
            let link = new_index[urdf_index];
            for collision in &urdf_link.collision {
                let origin = urdf_pose(&collision.origin);
                let bad = |problem: String| ModelError::BadGeometry {
                    link: urdf_link.name.clone(),
                    problem,
                    at: doc.link_at(&urdf_link.name),
                };
                let positive = |what: &str, value: f64| {
                    if value.is_finite() && value > 0.0 {
                        Ok(value as f32)
                    } else {
                        Err(bad(format!(
                            "{what} must be positive and finite, got {value}"
                        )))
                    }
                };
                let (shape, offset, kind) = match &collision.geometry {
                    urdf_rs::Geometry::Box { size } => {
                        let [x, y, z] = size.0;
                        let half = Vector::new(
                            positive("box x", x)?,
                            positive("box y", y)?,
                            positive("box z", z)?,
                        ) * 0.5;
                        (
                            SharedShape::cuboid(half.x, half.y, half.z),
                            origin,
                            ShapeKind::Box,
                        )
                    }
                    urdf_rs::Geometry::Cylinder { radius, length } => {
                        // parry's cylinder axis is y; URDF's is z.
                        let y_to_z = UnitQuaternion::from_axis_angle(
                            &Vector3::x_axis(),
                            std::f64::consts::FRAC_PI_2,
                        );
                        (
                            SharedShape::cylinder(
                                positive("cylinder length", *length)? * 0.5,
                                positive("cylinder radius", *radius)?,
                            ),
                            origin * y_to_z,
                            ShapeKind::Cylinder,
                        )
                    }
                    urdf_rs::Geometry::Capsule { radius, length } => (
                        SharedShape::capsule_z(
                            positive("capsule length", *length)? * 0.5,
                            positive("capsule radius", *radius)?,
                        ),
                        origin,
                        ShapeKind::Capsule,
                    ),
                    urdf_rs::Geometry::Sphere { radius } => (
                        SharedShape::ball(positive("sphere radius", *radius)?),
                        origin,
                        ShapeKind::Sphere,
                    ),
                    urdf_rs::Geometry::Mesh { filename, scale } => {
                        let scale = scale.as_ref().map_or([1.0; 3], |s| s.0);
                        for (axis, value) in ["x", "y", "z"].iter().zip(scale) {
                            positive(&format!("mesh scale {axis}"), value)?;
                        }
                        let candidates =
                            candidate_paths(filename, &options.package_paths, base_dir);
                        match candidates.iter().find(|p| p.is_file()) {
                            Some(path) => {
                                let key = (path.clone(), scale.map(f64::to_bits));
                                let hull = match hull_cache.get(&key) {
                                    Some(hull) => hull.clone(),
                                    None => {
                                        let hull = mesh_hull(path, scale, &urdf_link.name)?;
                                        hull_cache.insert(key, hull.clone());
                                        hull
                                    }
                                };
                                (hull, origin, ShapeKind::ConvexMesh)
                            }
                            None if options.missing_mesh == MissingMesh::WarnAndUsePrimitive => {
                                warnings.push(format!(
                                    "link '{}': mesh '{filename}' not found, using a sphere of radius {MISSING_MESH_FALLBACK_RADIUS} m",
                                    urdf_link.name
                                ));
                                (
                                    SharedShape::ball(MISSING_MESH_FALLBACK_RADIUS as f32),
                                    origin,
                                    ShapeKind::MeshFallback,
                                )
                            }
                            None => {
                                return Err(ModelError::MeshNotFound {
                                    link: urdf_link.name.clone(),
                                    uri: filename.clone(),
                                    searched: candidates,
                                });
                            }
                        }
                    }
                };
                per_link[link].push(LinkShape {
                    link,
                    offset,
                    shape,
                    kind,
                });
            }
        }
        let mut shapes = Vec::new();
        let mut link_shapes = Vec::with_capacity(per_link.len());
        for link in per_link {
            let start = shapes.len();
            shapes.extend(link);
            link_shapes.push((start, shapes.len()));
        }

        // Rigid bodies: a link joined to its parent by a fixed joint moves with it.
        let body: Vec<usize> = {
            let mut body = vec![0; model.links.len()];
            for (i, link) in model.links.iter().enumerate() {
                let fixed = link
                    .parent_joint
                    .is_some_and(|j| model.joints[j].kind == JointKind::Fixed);
                body[i] = match (fixed, link.parent) {
                    (true, Some(parent)) => body[parent],
                    _ => i,
                };
            }
            body
        };
        let parent_body = |b: usize| model.links[b].parent.map(|p| body[p]);
        let mut srdf_disabled: Vec<(usize, usize)> = Vec::new();
        if let Some(srdf) = srdf {
            for pair in &srdf.disabled {
                let index = |name: &str| {
                    model.link_index(name).ok_or_else(|| ModelError::BadSrdf {
                        element: "disable_collisions".to_owned(),
                        problem: format!("unknown link '{name}'"),
                        at: pair.at.clone(),
                    })
                };
                let (a, b) = (index(&pair.link1)?, index(&pair.link2)?);
                srdf_disabled.push((a.min(b), a.max(b)));
            }
        }
        let with_geometry: Vec<usize> = (0..model.links.len())
            .filter(|&l| link_shapes[l].0 < link_shapes[l].1)
            .collect();
        let local_aabbs: Vec<Aabb> = shapes
            .iter()
            .map(|s| s.shape.compute_local_aabb())
            .collect();
        let link_boxes = link_shapes
            .iter()
            .map(|&(start, end)| link_box(&shapes[start..end]))
            .collect();
        let mut collision = CollisionModel {
            shapes,
            link_shapes,
            pairs: Vec::new(),
            skipped: Vec::new(),
            local_aabbs,
            link_boxes,
            geometry_links: with_geometry.clone(),
        };
        let mut candidates = Vec::new();
        for (k, &a) in with_geometry.iter().enumerate() {
            for &b in &with_geometry[k + 1..] {
                let (ba, bb) = (body[a], body[b]);
                if ba == bb || parent_body(ba) == Some(bb) || parent_body(bb) == Some(ba) {
                    collision.skipped.push(((a, b), PairSkipReason::Adjacent));
                } else if srdf_disabled.contains(&(a, b)) {
                    collision.skipped.push(((a, b), PairSkipReason::Srdf));
                } else {
                    candidates.push((a, b));
                }
            }
        }
        if options.disable_default_collisions {
            let mut workspace = CollisionWorkspace::for_collision(model, &collision);
            // A fresh workspace marks every link out of date, so poses are all it needs.
            model.fk(&model.default_state(), &mut workspace.links)?;
            for pair in candidates {
                if collision.pair_collides(pair, &mut workspace) {
                    collision.skipped.push((pair, PairSkipReason::Default));
                } else {
                    collision.pairs.push(pair);
                }
            }
        } else {
            collision.pairs = candidates;
        }
        Ok((collision, warnings))
    }

    /// World AABB of link `link`'s box (with margin), recomputed only after the link moved.
    fn link_aabb(&self, link: usize, workspace: &mut CollisionWorkspace) -> Aabb {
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
    fn pose_link_shapes(&self, link: usize, workspace: &mut CollisionWorkspace) {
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
    fn pair_collides(&self, (a, b): (usize, usize), workspace: &mut CollisionWorkspace) -> bool {
        if !self
            .link_aabb(a, workspace)
            .intersects(&self.link_aabb(b, workspace))
        {
            return false;
        }
        self.shapes_collide((a, b), workspace)
    }

    /// Whether any shape of link `a` intersects one of link `b`: shape AABBs, then parry.
    fn shapes_collide(&self, (a, b): (usize, usize), workspace: &mut CollisionWorkspace) -> bool {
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
    fn scene_collides(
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

    /// Whether any of `pairs` intersects.
    fn self_collides(&self, pairs: &[(usize, usize)], workspace: &mut CollisionWorkspace) -> bool {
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

/// Whether the boxes `a` at `pa` and `b` at `pb` (shape-frame AABBs, so oriented boxes around
/// the shapes) are more than the bound margin apart along one of the separating-axis test's 15
/// axes: a proof, far cheaper than GJK, that the shapes inside do not touch. Near-parallel
/// edges give degenerate cross axes, which never prove anything, so the answer stays safe.
fn boxes_apart(a: &Aabb, pa: &Pose, b: &Aabb, pb: &Pose) -> bool {
    let oriented = |bounds: &Aabb, pose: &Pose| OrientedBox {
        center: pose * bounds.center(),
        axes: Mat3::from_quat(pose.rotation),
        half_extents: bounds.half_extents(),
    };
    let (oa, ob) = (oriented(a, pa), oriented(b, pb));
    let magnitude = oa
        .center
        .abs()
        .max_element()
        .max(ob.center.abs().max_element());
    let margin = bound_margin(f64::from(magnitude)) as f32;
    oriented_boxes_separated(&oa, &ob, margin)
}

/// The box in the link frame around `shapes` (all of one link), `None` for no shapes.
fn link_box(shapes: &[LinkShape]) -> Option<LinkBox> {
    let mut bounds: Option<Aabb> = None;
    for shape in shapes {
        let aabb = shape.shape.compute_aabb(&pose_from_isometry(&shape.offset));
        bounds = Some(bounds.map_or(aabb, |b| b.merged(&aabb)));
    }
    bounds.map(|b| {
        let (lo, hi) = aabb_to_f64(&b);
        let (lo, hi) = (Vector3::from(lo), Vector3::from(hi));
        LinkBox {
            center: (lo + hi) / 2.0,
            half: (hi - lo) / 2.0,
        }
    })
}

fn mesh_hull(path: &Path, scale: [f64; 3], link: &str) -> Result<SharedShape, ModelError> {
    let is_stl = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("stl"));
    if !is_stl {
        return Err(ModelError::BadMesh {
            path: path.to_path_buf(),
            problem: format!("link '{link}': only STL collision meshes are supported"),
        });
    }
    let points: Vec<Vector> = read_stl(path)?
        .into_iter()
        .map(|[x, y, z]| {
            Vector::new(
                x * scale[0] as f32,
                y * scale[1] as f32,
                z * scale[2] as f32,
            )
        })
        .collect();
    if points.iter().any(|p| !p.is_finite()) {
        return Err(ModelError::BadMesh {
            path: path.to_path_buf(),
            problem: "a vertex is not finite".to_owned(),
        });
    }
    let degenerate = || ModelError::BadMesh {
        path: path.to_path_buf(),
        problem: format!(
            "link '{link}': the mesh is flat or degenerate, its convex hull has no volume"
        ),
    };
    let hull = SharedShape::convex_hull(&points).ok_or_else(degenerate)?;
    // A flat mesh still yields a (zero-volume) hull; reject it rather than collide with a sheet.
    if hull.mass_properties(1.0).mass() <= 1e-12 {
        return Err(degenerate());
    }
    Ok(hull)
}

impl CollisionWorkspace {
    fn for_collision(model: &RobotModel, collision: &CollisionModel) -> Self {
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
    fn fits(&self, model: &RobotModel) -> bool {
        self.shape_poses.len() == model.collision.shapes.len()
            && self.link_aabbs.len() == model.links.len()
            && self.links.poses().len() == model.links.len()
    }

    /// Brings the link poses up to `state` (a full state of finite values), marking every link
    /// that moved so its bounds and shapes are recomputed when next needed.
    fn update(&mut self, model: &RobotModel, state: &[f64]) -> Result<(), ModelError> {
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
    fn pose_all(&self, state: &[f64], workspace: &mut CollisionWorkspace) -> bool {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::binary_stl_bytes;
    use collision::Obstacle;

    fn pr2_tucked() -> (RobotModel, Vec<f64>) {
        let model = RobotModel::pr2();
        let mut state = model.default_state();
        model
            .apply_named_pose(&mut state, "left_arm", "tuck")
            .expect("pose");
        model
            .apply_named_pose(&mut state, "right_arm", "tuck")
            .expect("pose");
        (model, state)
    }

    #[test]
    fn named_poses_and_default_state_are_free_of_self_collision() {
        let (model, tucked) = pr2_tucked();
        assert_eq!(model.first_self_collision(&model.default_state()), None);
        assert_eq!(model.first_self_collision(&tucked), None);
        for pose in model.named_poses() {
            let mut state = model.default_state();
            model
                .apply_named_pose(&mut state, &pose.group, &pose.name)
                .expect("pose");
            assert!(
                !model.in_self_collision(&state),
                "{} {}",
                pose.group,
                pose.name
            );
        }
    }

    #[test]
    fn arm_folded_into_the_base_is_in_self_collision() {
        let model = RobotModel::pr2();
        let mut state = model.default_state();
        // Shoulder lift fully down and elbow folded back: the forearm reaches the base box.
        state[model.joint_index("r_shoulder_lift_joint").expect("joint")] = 1.3963;
        state[model.joint_index("r_elbow_flex_joint").expect("joint")] = -0.2;
        assert!(model.in_self_collision(&state));
        assert!(
            model
                .first_self_collision(&state)
                .is_some_and(|(a, _)| a == "base_link")
        );
    }

    #[test]
    fn scene_collisions_follow_the_base_and_the_arm() {
        let (model, tucked) = pr2_tucked();
        let desk = CollisionScene::new(vec![Obstacle::axis_aligned_box(
            "desk",
            [1.2, 0.0, 0.4],
            [0.3, 0.5, 0.4],
        )])
        .expect("scene");
        assert!(model.is_state_valid(&tucked, &desk));
        let mut driven = tucked.clone();
        driven[0] = 0.9;
        assert!(
            model.in_collision_with_scene(&driven, &desk),
            "base driven into the desk"
        );
        assert!(!model.is_state_valid(&driven, &desk));
        // Arm straight out at shoulder height (0.79 m) passes over the 0.8 m desk? No: it is lower.
        let mut reaching = model.default_state();
        reaching[0] = 0.2;
        assert!(
            model.in_collision_with_scene(&reaching, &desk),
            "extended arms reach the desk"
        );
        reaching[model.joint_index("torso_lift_joint").expect("joint")] = 0.33;
        assert!(
            !model.in_collision_with_scene(&reaching, &desk),
            "raised torso clears the desk"
        );
    }

    #[test]
    fn malformed_states_are_never_valid() {
        let model = RobotModel::pr2();
        let scene = CollisionScene::new(Vec::new()).expect("empty scene");
        assert!(model.is_state_valid(&model.default_state(), &scene));
        assert!(!model.is_state_valid(&[0.0; 3], &scene));
        assert!(model.in_self_collision(&[0.0; 3]));
        let mut state = model.default_state();
        state[5] = f64::NAN;
        assert!(model.in_collision_with_scene(&state, &scene));
        state[5] = 10.0;
        assert!(!model.is_state_valid(&state, &scene), "out of limits");
    }

    /// The checks as they were before any bound: every shape posed, every checked pair and
    /// every shape against the scene through parry, nothing skipped.
    fn reference_valid(model: &RobotModel, state: &[f64], scene: &CollisionScene) -> bool {
        reference_check(model, state, scene, false)
    }

    /// [`reference_valid`]; with `confirmed`, a contact parry reports counts only when parry's
    /// distance confirms it (GJK reports contacts between convex hulls a few mm apart).
    fn reference_check(
        model: &RobotModel,
        state: &[f64],
        scene: &CollisionScene,
        confirmed: bool,
    ) -> bool {
        if model.check_state(state).is_err() {
            return false;
        }
        let mut poses = LinkPoses::new(model);
        model.fk(state, &mut poses).expect("fk");
        let c = model.collision();
        let posed: Vec<Pose> = c
            .shapes
            .iter()
            .map(|s| pose_from_isometry(&(poses.poses()[s.link] * s.offset)))
            .collect();
        let scene_hit = c.shapes.iter().zip(&posed).any(|(s, p)| {
            scene.intersects(s.shape.as_ref(), p)
                && (!confirmed || scene.distance(s.shape.as_ref(), p) <= 1e-5)
        });
        let self_hit = c.pairs.iter().any(|&(a, b)| {
            let (a0, a1) = c.link_shapes[a];
            let (b0, b1) = c.link_shapes[b];
            (a0..a1).any(|sa| {
                (b0..b1).any(|sb| {
                    query::intersection_test(
                        &posed[sa],
                        c.shapes[sa].shape.as_ref(),
                        &posed[sb],
                        c.shapes[sb].shape.as_ref(),
                    )
                    .map_or(true, |r| r.intersecting)
                        && (!confirmed
                            || query::distance(
                                &posed[sa],
                                c.shapes[sa].shape.as_ref(),
                                &posed[sb],
                                c.shapes[sb].shape.as_ref(),
                            )
                            .map_or(true, |d| d.distance <= 1e-5))
                })
            })
        });
        !scene_hit && !self_hit
    }

    /// Furniture around the origin, close enough for arms and base to reach.
    fn cluttered() -> CollisionScene {
        CollisionScene::new(vec![
            Obstacle::axis_aligned_box("desk", [0.9, 0.0, 0.36], [0.3, 0.6, 0.36]),
            Obstacle::axis_aligned_box("shelf", [0.0, -0.95, 0.9], [0.5, 0.15, 0.9]),
            Obstacle::axis_aligned_box("wall", [-1.1, 0.0, 1.0], [0.05, 2.0, 1.0]),
            Obstacle {
                name: "pillar".into(),
                shape: collision::ObstacleShape::Cylinder {
                    radius: 0.15,
                    half_height: 1.2,
                },
                pose: Isometry3::translation(0.2, 0.9, 1.2),
            },
        ])
        .expect("scene")
    }

    /// A state from fractions in [0, 1): limits spanned, unbounded joints in [-π, π), the base
    /// within 0.5 m of the origin.
    fn state_from(model: &RobotModel, fractions: &[f64]) -> Vec<f64> {
        use std::f64::consts::PI;
        model
            .variables()
            .iter()
            .zip(fractions.iter().cycle())
            .enumerate()
            .map(|(i, (variable, &f))| match (i, variable.bounds) {
                (0 | 1, _) => f - 0.5,
                (_, Some(b)) => b.lower + f * (b.upper - b.lower),
                (_, None) => -PI + 2.0 * PI * f,
            })
            .collect()
    }

    /// The planning options (every non-empty set of base, left arm, right arm) and two more
    /// subsets: the torso with the head, and the left arm with the torso.
    fn subsets(model: &RobotModel) -> Vec<Vec<usize>> {
        let group = |name: &str| model.group(name).expect("group").variables.clone();
        let planning = [group("base"), group("left_arm"), group("right_arm")];
        let mut out: Vec<Vec<usize>> = (1..8u32)
            .map(|mask| {
                (0..3)
                    .filter(|g| mask & (1 << g) != 0)
                    .flat_map(|g| planning[g].clone())
                    .collect()
            })
            .collect();
        let torso = model.joint_index("torso_lift_joint").expect("torso");
        let head = model.joint_index("head_pan_joint").expect("head");
        out.push(vec![torso, head]);
        out.push([group("left_arm"), vec![torso]].concat());
        out
    }

    /// Outcome counts of [`check_subset_against_full`].
    #[derive(Debug, Default)]
    struct Agreement {
        valid_starts: usize,
        valid_targets: usize,
        invalid_targets: usize,
    }

    /// From `start`, moves the subset's variables to each of `targets` (fractions); asserts that
    /// the full check equals the unbounded reference everywhere and, when the start is valid,
    /// that the subset check equals the full check.
    ///
    /// With `exact` false (meshes, where GJK reports contacts between hulls that are apart), the
    /// full check need only lie between the reference and the confirmed reference, and the
    /// subset may accept where the full check's only contacts are such unconfirmed ones.
    fn check_subset_against_full(
        model: &RobotModel,
        scene: &CollisionScene,
        variables: &[usize],
        start: &[f64],
        targets: &[Vec<f64>],
        tally: &mut Agreement,
        exact: bool,
    ) -> Result<(), String> {
        let agrees = |full: bool, state: &[f64]| {
            if exact {
                full == reference_valid(model, state, scene)
            } else {
                (!full || reference_check(model, state, scene, true))
                    && (full || !reference_valid(model, state, scene))
            }
        };
        let subset = model.collision_subset(variables);
        let mut full_workspace = model.collision_workspace();
        let mut subset_workspace = model.collision_workspace();
        let start_valid = model.is_state_valid_with(start, scene, &mut full_workspace);
        if !agrees(start_valid, start) {
            return Err(format!(
                "full check differs from the reference at {start:?}"
            ));
        }
        if !start_valid {
            return Ok(());
        }
        tally.valid_starts += 1;
        // Planners check their start first; the workspace then follows the targets.
        if !model.is_state_valid_subset(start, scene, &subset, &mut subset_workspace) {
            return Err(format!("subset rejects the valid start {start:?}"));
        }
        for target in targets {
            let drawn = state_from(model, target);
            let mut state = start.to_vec();
            for &v in variables {
                state[v] = drawn[v];
            }
            let full = model.is_state_valid_with(&state, scene, &mut full_workspace);
            if !agrees(full, &state) {
                return Err(format!(
                    "full check differs from the reference at {state:?}"
                ));
            }
            let partial =
                model.is_state_valid_subset(&state, scene, &subset, &mut subset_workspace);
            let excused = !exact && partial && reference_check(model, &state, scene, true);
            if partial != full && !excused {
                return Err(format!(
                    "subset {variables:?} says {partial}, full says {full} at {state:?}"
                ));
            }
            if full {
                tally.valid_targets += 1;
            } else {
                tally.invalid_targets += 1;
            }
        }
        Ok(())
    }

    #[test]
    fn base_subset_keeps_no_pair_and_arm_subsets_only_pairs_across_their_joints() {
        let model = RobotModel::pr2();
        let group = |name: &str| model.group(name).expect("group").variables.clone();
        let base = model.collision_subset(&group("base"));
        assert!(base.checked_pairs().is_empty());
        assert_eq!(base.scene_links(), model.collision().geometry_links);
        let name = |l: usize| model.links()[l].name.as_str();
        for (arm, prefix, other) in [("left_arm", "l_", "r_"), ("right_arm", "r_", "l_")] {
            let subset = model.collision_subset(&group(arm));
            assert!(!subset.checked_pairs().is_empty());
            for &(a, b) in subset.checked_pairs() {
                assert!(
                    name(a).starts_with(prefix) || name(b).starts_with(prefix),
                    "{} {}",
                    name(a),
                    name(b)
                );
            }
            // Every checked pair touching the arm and no other is kept.
            let touching: Vec<(usize, usize)> = model
                .collision()
                .checked_pairs()
                .iter()
                .copied()
                .filter(|&(a, b)| {
                    let ours = |l| name(l).starts_with(prefix);
                    ours(a) != ours(b)
                })
                .collect();
            assert!(touching.iter().all(|p| subset.checked_pairs().contains(p)));
            assert!(
                subset
                    .checked_pairs()
                    .iter()
                    .all(|&(a, b)| !(name(a).starts_with(other) && name(b).starts_with(other)))
            );
            // Adding the base adds no pair: it moves the whole robot rigidly.
            let with_base = model.collision_subset(&[group("base"), group(arm)].concat());
            assert_eq!(with_base.checked_pairs(), subset.checked_pairs());
            assert_eq!(with_base.scene_links(), base.scene_links());
        }
        // A wrist joint only separates the hand from the rest.
        let wrist = model.joint_index("l_wrist_roll_joint").expect("joint");
        let subset = model.collision_subset(&[wrist]);
        assert!(subset.checked_pairs().iter().all(|&(a, b)| {
            [name(a), name(b)].contains(&"l_wrist_roll_link")
                || [name(a), name(b)].contains(&"l_gripper_palm_link")
        }));
    }

    /// [`check_subset_against_full`] over `rounds` fixed pseudo-random starts (`spread` of the
    /// way from the default state to a random one), 8 random targets each, cycling through
    /// [`subsets`].
    fn fixed_sample(
        model: &RobotModel,
        scene: &CollisionScene,
        rounds: usize,
        spread: f64,
        exact: bool,
    ) -> Agreement {
        let subsets = subsets(model);
        // splitmix64: a fixed stream, no dependency.
        let mut seed = 0x5eed_u64;
        let mut next = move || {
            seed = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = seed;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        let dim = model.state_dim();
        let mut tally = Agreement::default();
        for round in 0..rounds {
            let drawn = state_from(model, &(0..dim).map(|_| next()).collect::<Vec<_>>());
            // Starts between the default state and the drawn one, by `spread`.
            let start: Vec<f64> = model
                .default_state()
                .iter()
                .zip(&drawn)
                .map(|(d, r)| d + spread * (r - d))
                .collect();
            let targets: Vec<Vec<f64>> =
                (0..8).map(|_| (0..dim).map(|_| next()).collect()).collect();
            let variables = &subsets[round % subsets.len()];
            check_subset_against_full(model, scene, variables, &start, &targets, &mut tally, exact)
                .unwrap_or_else(|e| panic!("{e}"));
        }
        tally
    }

    #[test]
    fn subset_and_full_checks_agree_with_the_reference_on_a_fixed_sample() {
        let tally = fixed_sample(&RobotModel::pr2(), &cluttered(), 400, 1.0, true);
        // Not vacuous: many valid starts, and targets of both kinds.
        assert!(tally.valid_starts > 40, "{tally:?}");
        assert!(tally.valid_targets > 100, "{tally:?}");
        assert!(tally.invalid_targets > 100, "{tally:?}");
    }

    #[test]
    fn real_pr2_subset_and_full_checks_agree_with_the_reference() {
        // The real description (convex hulls of its meshes), when STAMP_REAL_PR2 names it.
        let Some(dir) = std::env::var_os("STAMP_REAL_PR2").map(PathBuf::from) else {
            return;
        };
        let options = LoadOptions {
            package_paths: vec![dir.clone()],
            missing_mesh: MissingMesh::WarnAndUsePrimitive,
            ..LoadOptions::default()
        };
        let real = RobotModel::from_urdf_file(
            &dir.join("urdf/robot.urdf"),
            Some(&dir.join("srdf/robot.srdf")),
            &options,
        )
        .expect("real PR2 loads");
        // Random states of the real arms mostly collide (fingers, grippers): start nearer the
        // default state.
        let tally = fixed_sample(&real, &cluttered(), 300, 0.3, false);
        assert!(tally.valid_starts >= 5, "{tally:?}");
        assert!(tally.valid_targets >= 10, "{tally:?}");
        assert!(tally.invalid_targets >= 10, "{tally:?}");
        let base = real.collision_subset(&real.group("base").expect("base").variables);
        assert!(base.checked_pairs().is_empty());
    }

    proptest::proptest! {
        #[test]
        fn subset_validity_equals_full_validity_when_the_held_part_is_valid(
            start in proptest::collection::vec(0.0f64..1.0, 20),
            targets in proptest::collection::vec(proptest::collection::vec(0.0f64..1.0, 20), 1..6),
            which in 0usize..9,
        ) {
            let model = RobotModel::pr2();
            let scene = cluttered();
            let subsets = subsets(&model);
            let start = state_from(&model, &start);
            let mut tally = Agreement::default();
            let outcome = check_subset_against_full(
                &model, &scene, &subsets[which % subsets.len()], &start, &targets, &mut tally, true,
            );
            proptest::prop_assert!(outcome.is_ok(), "{:?}", outcome);
        }
    }

    proptest::proptest! {
        #[test]
        fn boxes_proven_apart_never_touch(
            half_a in proptest::array::uniform3(0.01f32..0.5),
            half_b in proptest::array::uniform3(0.01f32..0.5),
            at in proptest::array::uniform3(-1.0f32..1.0),
            turn_a in proptest::array::uniform3(-3.2f32..3.2),
            turn_b in proptest::array::uniform3(-3.2f32..3.2),
        ) {
            use parry3d::math::Rotation;
            use parry3d::shape::Cuboid;
            let (a, b) = (Cuboid::new(Vector::from(half_a)), Cuboid::new(Vector::from(half_b)));
            let pa = Pose::from_parts(Vector::ZERO, Rotation::from_scaled_axis(Vector::from(turn_a)));
            let pb = Pose::from_parts(Vector::from(at), Rotation::from_scaled_axis(Vector::from(turn_b)));
            let touching = query::intersection_test(&pa, &a, &pb, &b).map_or(true, |r| r.intersecting);
            let local = |c: &Cuboid| Aabb::from_half_extents(Vector::ZERO, c.half_extents);
            let apart = boxes_apart(&local(&a), &pa, &local(&b), &pb);
            proptest::prop_assert!(!(apart && touching));
            // The test is exact for boxes up to the margin: well-separated boxes are proven apart.
            let grown = (Cuboid::new(a.half_extents + 0.01), Cuboid::new(b.half_extents + 0.01));
            let near = query::intersection_test(&pa, &grown.0, &pb, &grown.1).map_or(true, |r| r.intersecting);
            proptest::prop_assert!(near || apart);
        }
    }

    #[test]
    fn one_workspace_serves_mixed_checks_and_foreign_subsets_are_invalid() {
        let model = RobotModel::pr2();
        let scene = cluttered();
        let subsets = subsets(&model);
        let mut shared = model.collision_workspace();
        let mut seed = 7u64;
        let mut next = move || {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for round in 0..300 {
            let fractions: Vec<f64> = (0..model.state_dim()).map(|_| next()).collect();
            let state = state_from(&model, &fractions);
            let subset = model.collision_subset(&subsets[round % subsets.len()]);
            // The shared workspace, used by every kind of check in turn, answers as fresh ones.
            assert_eq!(
                model.is_state_valid_with(&state, &scene, &mut shared),
                model.is_state_valid(&state, &scene)
            );
            assert_eq!(
                model.is_state_valid_subset(&state, &scene, &subset, &mut shared),
                model.is_state_valid_subset(
                    &state,
                    &scene,
                    &subset,
                    &mut model.collision_workspace()
                )
            );
            assert_eq!(
                model.in_self_collision_with(&state, &mut shared),
                model.in_self_collision(&state)
            );
        }
        let other = RobotModel::from_urdf_str(
            r#"<robot name="o"><link name="a"><collision><geometry><sphere radius="0.1"/></geometry></collision></link></robot>"#,
            None,
            &LoadOptions::default(),
        )
        .expect("loads");
        let foreign = model.collision_subset(&[0, 1, 2]);
        let empty = CollisionScene::new(Vec::new()).expect("scene");
        assert!(!other.is_state_valid_subset(
            &other.default_state(),
            &empty,
            &foreign,
            &mut model.collision_workspace()
        ));
        // A workspace of another model is rebuilt rather than misread.
        assert!(other.is_state_valid_subset(
            &other.default_state(),
            &empty,
            &other.collision_subset(&[0]),
            &mut model.collision_workspace()
        ));
    }

    #[test]
    fn contact_is_found_at_the_same_step_with_and_without_bounds() {
        // Drive the base and swing an arm towards obstacles in 0.1 mm steps: the first colliding
        // step must be the reference's, so no bound hides a contact.
        let (model, mut state) = pr2_tucked();
        let scene = cluttered();
        let mut workspace = model.collision_workspace();
        let base = model.collision_subset(&model.group("base").expect("base").variables);
        let mut subset_workspace = model.collision_workspace();
        let mut switches = 0;
        let mut last = true;
        for step in 0..6000 {
            state[0] = 0.1 + f64::from(step) * 1e-4;
            let full = model.is_state_valid_with(&state, &scene, &mut workspace);
            assert_eq!(full, reference_valid(&model, &state, &scene), "step {step}");
            let partial = model.is_state_valid_subset(&state, &scene, &base, &mut subset_workspace);
            assert_eq!(partial, full, "step {step}");
            switches += usize::from(full != last);
            last = full;
        }
        assert_eq!(switches, 1, "the base reaches the desk once");
        let pan = model.joint_index("r_shoulder_pan_joint").expect("joint");
        let arm = model.collision_subset(&model.group("right_arm").expect("arm").variables);
        let mut state = model.default_state();
        state[1] = -0.2;
        let mut switches = 0;
        let mut last = true;
        for step in 0..5000 {
            state[pan] = -2.1 + f64::from(step) * 4e-4;
            let full = model.is_state_valid_with(&state, &scene, &mut workspace);
            assert_eq!(full, reference_valid(&model, &state, &scene), "step {step}");
            let partial = model.is_state_valid_subset(&state, &scene, &arm, &mut subset_workspace);
            assert_eq!(partial, full, "step {step}");
            switches += usize::from(full != last);
            last = full;
        }
        assert!(switches >= 1, "the arm sweeps into the shelf");
    }

    #[test]
    fn subset_check_agrees_with_the_full_check_for_arm_motions() {
        let model = RobotModel::pr2();
        let scene = CollisionScene::new(vec![Obstacle::axis_aligned_box(
            "shelf",
            [0.8, -0.5, 0.8],
            [0.1, 0.3, 0.8],
        )])
        .expect("scene");
        let arm = model.group("right_arm").expect("arm").variables.clone();
        let subset = model.collision_subset(&arm);
        assert!(
            subset
                .moved_links
                .iter()
                .all(|&l| model.links()[l].name.starts_with("r_"))
        );
        let mut workspace = model.collision_workspace();
        let mut full_workspace = model.collision_workspace();
        let mut state = model.default_state();
        model
            .apply_named_pose(&mut state, "left_arm", "tuck")
            .expect("pose");
        let mut disagreements = 0;
        for step in 0..40 {
            let t = f64::from(step) / 40.0;
            state[arm[0]] = -2.0 + 2.6 * t;
            state[arm[1]] = -0.4 + 1.7 * t;
            state[arm[3]] = -2.2 * t;
            let full = model.is_state_valid_with(&state, &scene, &mut full_workspace);
            let partial = model.is_state_valid_subset(&state, &scene, &subset, &mut workspace);
            disagreements += usize::from(full != partial);
        }
        assert_eq!(disagreements, 0);
    }

    fn cube_triangles(half: f32) -> Vec<[[f32; 3]; 3]> {
        let corner = |i: usize| {
            [
                if i & 1 == 0 { -half } else { half },
                if i & 2 == 0 { -half } else { half },
                if i & 4 == 0 { -half } else { half },
            ]
        };
        // Triangle fan over all corner triples is enough for a convex hull.
        let mut triangles = Vec::new();
        for a in 0..8 {
            triangles.push([corner(a), corner((a + 1) % 8), corner((a + 3) % 8)]);
        }
        triangles
    }

    fn mesh_urdf(uri: &str) -> String {
        format!(
            r#"<robot name="m"><link name="base"/><link name="body"><collision><origin xyz="0 0 1"/>
<geometry><mesh filename="{uri}" scale="2 2 2"/></geometry></collision></link>
<joint name="j" type="fixed"><parent link="base"/><child link="body"/></joint></robot>"#
        )
    }

    #[test]
    fn stl_meshes_become_convex_hulls_through_package_paths() {
        let dir = tempfile::tempdir().expect("tempdir");
        let package = dir.path().join("my_robot");
        std::fs::create_dir_all(package.join("meshes")).expect("mkdir");
        std::fs::write(
            package.join("meshes/cube.stl"),
            binary_stl_bytes(&cube_triangles(0.1)),
        )
        .expect("write");
        let options = LoadOptions {
            package_paths: vec![dir.path().to_path_buf()],
            ..LoadOptions::default()
        };
        let model = RobotModel::from_urdf_str(
            &mesh_urdf("package://my_robot/meshes/cube.stl"),
            None,
            &options,
        )
        .expect("mesh loads");
        let shapes = model.collision().shapes();
        assert_eq!(shapes.len(), 1);
        assert_eq!(shapes[0].kind, ShapeKind::ConvexMesh);
        // Scaled by 2: a 0.4 m cube centred 1 m up.
        let hit = CollisionScene::new(vec![Obstacle::axis_aligned_box(
            "o",
            [0.0, 0.0, 1.15],
            [0.05, 0.05, 0.05],
        )])
        .expect("scene");
        let miss = CollisionScene::new(vec![Obstacle::axis_aligned_box(
            "o",
            [0.0, 0.0, 1.3],
            [0.05, 0.05, 0.05],
        )])
        .expect("scene");
        assert!(model.in_collision_with_scene(&[0.0; 3], &hit));
        assert!(!model.in_collision_with_scene(&[0.0; 3], &miss));
    }

    #[test]
    fn ascii_stl_from_a_relative_path_is_read() {
        let dir = tempfile::tempdir().expect("tempdir");
        let mut text = String::from("solid cube\n");
        for triangle in cube_triangles(0.1) {
            text.push_str("facet normal 0 0 0\nouter loop\n");
            for [x, y, z] in triangle {
                text.push_str(&format!("vertex {x} {y} {z}\n"));
            }
            text.push_str("endloop\nendfacet\n");
        }
        text.push_str("endsolid cube\n");
        std::fs::write(dir.path().join("cube.stl"), text).expect("write");
        let urdf_path = dir.path().join("m.urdf");
        std::fs::write(&urdf_path, mesh_urdf("cube.stl")).expect("write");
        let model =
            RobotModel::from_urdf_file(&urdf_path, None, &LoadOptions::default()).expect("loads");
        assert_eq!(model.collision().shapes()[0].kind, ShapeKind::ConvexMesh);
    }

    #[test]
    fn missing_mesh_is_an_error_or_a_warned_fallback() {
        let urdf = mesh_urdf("package://nowhere/m.stl");
        let err = RobotModel::from_urdf_str(&urdf, None, &LoadOptions::default())
            .expect_err("missing mesh");
        assert!(
            matches!(&err, ModelError::MeshNotFound { link, .. } if link == "body"),
            "{err}"
        );
        let options = LoadOptions {
            missing_mesh: MissingMesh::WarnAndUsePrimitive,
            ..LoadOptions::default()
        };
        let model = RobotModel::from_urdf_str(&urdf, None, &options).expect("fallback");
        assert_eq!(model.collision().shapes()[0].kind, ShapeKind::MeshFallback);
        assert_eq!(model.warnings().len(), 1);
        assert!(model.warnings()[0].contains("body"));
    }

    #[test]
    fn flat_meshes_and_bad_sizes_are_rejected() {
        let dir = tempfile::tempdir().expect("tempdir");
        let flat = [[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]];
        std::fs::write(dir.path().join("flat.stl"), binary_stl_bytes(&flat)).expect("write");
        let urdf_path = dir.path().join("m.urdf");
        std::fs::write(&urdf_path, mesh_urdf("flat.stl")).expect("write");
        let err = RobotModel::from_urdf_file(&urdf_path, None, &LoadOptions::default())
            .expect_err("flat");
        assert!(matches!(err, ModelError::BadMesh { .. }), "{err}");
        let urdf = r#"<robot name="b"><link name="a"><collision><geometry><sphere radius="-1"/></geometry></collision></link></robot>"#;
        let err =
            RobotModel::from_urdf_str(urdf, None, &LoadOptions::default()).expect_err("bad radius");
        assert!(
            matches!(&err, ModelError::BadGeometry { link, .. } if link == "a"),
            "{err}"
        );
    }

    #[test]
    fn adjacent_srdf_and_default_pairs_are_skipped() {
        let urdf = r#"<robot name="s">
<link name="a"><collision><geometry><box size="1 1 1"/></geometry></collision></link>
<link name="b"><collision><geometry><box size="1 1 1"/></geometry></collision></link>
<link name="c"><collision><geometry><box size="1 1 1"/></geometry></collision></link>
<link name="far"><collision><origin xyz="5 0 0"/><geometry><sphere radius="0.1"/></geometry></collision></link>
<joint name="ab" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
<joint name="bc" type="continuous"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/></joint>
<joint name="af" type="continuous"><parent link="a"/><child link="far"/><axis xyz="0 0 1"/></joint>
</robot>"#;
        let model = RobotModel::from_urdf_str(urdf, None, &LoadOptions::default()).expect("loads");
        let reasons: Vec<PairSkipReason> = model
            .collision()
            .skipped_pairs()
            .iter()
            .map(|(_, r)| *r)
            .collect();
        // a-b, b-c, a-far adjacent; a-c touching by default; b-far and c-far checked.
        assert_eq!(
            reasons
                .iter()
                .filter(|r| **r == PairSkipReason::Adjacent)
                .count(),
            3
        );
        assert_eq!(
            reasons
                .iter()
                .filter(|r| **r == PairSkipReason::Default)
                .count(),
            1
        );
        assert_eq!(model.collision().checked_pairs().len(), 2);
        let keep_all = LoadOptions {
            disable_default_collisions: false,
            ..LoadOptions::default()
        };
        let strict = RobotModel::from_urdf_str(urdf, None, &keep_all).expect("loads");
        assert_eq!(strict.collision().checked_pairs().len(), 3);
        assert!(strict.in_self_collision(&strict.default_state()));
        let srdf = r#"<robot name="s"><disable_collisions link1="far" link2="c"/></robot>"#;
        let with_srdf = RobotModel::from_urdf_str(urdf, Some(srdf), &keep_all).expect("loads");
        assert_eq!(with_srdf.collision().checked_pairs().len(), 2);
        let bad = r#"<robot name="s"><disable_collisions link1="far" link2="ghost"/></robot>"#;
        assert!(matches!(
            RobotModel::from_urdf_str(urdf, Some(bad), &keep_all),
            Err(ModelError::BadSrdf { .. })
        ));
    }
}
