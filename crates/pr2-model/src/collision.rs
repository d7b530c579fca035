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
use crate::model::{JointKind, LoadOptions, MissingMesh, RobotModel, urdf_pose};
use crate::srdf::Srdf;
use crate::urdf::UrdfDocument;
use motion::geometry::pose_from_isometry;
use motion::scene::CollisionScene;
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::{Pose, Vector};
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
}

/// Scratch space for collision checks: link poses (the forward-kinematics cache) and world poses
/// and bounding boxes of every shape. One per thread.
#[derive(Debug, Clone)]
pub struct CollisionWorkspace {
    links: LinkPoses,
    shape_poses: Vec<Pose>,
    shape_aabbs: Vec<Aabb>,
}

/// The part of the collision checks affected by a set of state variables: the links they move,
/// and the self-collision pairs with at least one moved link.
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionSubset {
    /// Links moved by the variables.
    pub moved_links: Vec<usize>,
    /// Shapes to pose: those of moved links and of their pair partners.
    pub(crate) posed_shapes: Vec<usize>,
    /// Shapes tested against the scene: those of moved links.
    pub(crate) scene_shapes: Vec<usize>,
    /// Self-collision pairs touching a moved link.
    pub(crate) pairs: Vec<(usize, usize)>,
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
        let mut collision = CollisionModel {
            shapes,
            link_shapes,
            pairs: Vec::new(),
            skipped: Vec::new(),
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
            let state = model.default_state();
            model.fk(&state, &mut workspace.links)?;
            collision.pose_shapes(&mut workspace, 0..collision.shapes.len());
            for pair in candidates {
                if collision.pair_collides(pair, &workspace) {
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

    fn pose_shapes(
        &self,
        workspace: &mut CollisionWorkspace,
        shapes: impl IntoIterator<Item = usize>,
    ) {
        for s in shapes {
            let shape = &self.shapes[s];
            let pose = pose_from_isometry(&(workspace.links.poses()[shape.link] * shape.offset));
            workspace.shape_aabbs[s] = shape.shape.compute_aabb(&pose);
            workspace.shape_poses[s] = pose;
        }
    }

    fn pair_collides(&self, (a, b): (usize, usize), workspace: &CollisionWorkspace) -> bool {
        let (a0, a1) = self.link_shapes[a];
        let (b0, b1) = self.link_shapes[b];
        (a0..a1).any(|sa| {
            (b0..b1).any(|sb| {
                workspace.shape_aabbs[sa].intersects(&workspace.shape_aabbs[sb])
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

    fn scene_collides(
        &self,
        shapes: impl IntoIterator<Item = usize>,
        workspace: &CollisionWorkspace,
        scene: &CollisionScene,
    ) -> bool {
        shapes.into_iter().any(|s| {
            scene.aabb_may_intersect(&workspace.shape_aabbs[s])
                && scene.intersects(self.shapes[s].shape.as_ref(), &workspace.shape_poses[s])
        })
    }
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
        Self {
            links: LinkPoses::new(model),
            shape_poses: vec![Pose::IDENTITY; collision.shapes.len()],
            shape_aabbs: vec![Aabb::new_invalid(); collision.shapes.len()],
        }
    }

    /// Link poses of the last checked state.
    pub fn link_poses(&self) -> &LinkPoses {
        &self.links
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

    /// Poses every link and shape for `state`; false when the state is malformed (wrong length,
    /// non-finite values), which every check then treats as a collision.
    fn pose_all(&self, state: &[f64], workspace: &mut CollisionWorkspace) -> bool {
        if state.iter().any(|v| !v.is_finite())
            || self.fk_update(state, &mut workspace.links).is_err()
        {
            return false;
        }
        if workspace.shape_poses.len() != self.collision.shapes.len() {
            *workspace = self.collision_workspace();
            if self.fk(state, &mut workspace.links).is_err() {
                return false;
            }
        }
        self.collision
            .pose_shapes(workspace, 0..self.collision.shapes.len());
        true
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
            .pairs
            .iter()
            .any(|&pair| self.collision.pair_collides(pair, workspace))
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
            .find(|&&pair| self.collision.pair_collides(pair, &workspace))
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
            .scene_collides(0..self.collision.shapes.len(), workspace, scene)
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
        if self.check_state(state).is_err() || !self.pose_all(state, workspace) {
            return false;
        }
        let collision = &self.collision;
        !collision.scene_collides(0..collision.shapes.len(), workspace, scene)
            && !collision
                .pairs
                .iter()
                .any(|&pair| collision.pair_collides(pair, workspace))
    }

    /// The checks that variables `variables` (state indices) can affect: for planning in a
    /// subspace whose other joints stay at values already known to be valid.
    pub fn collision_subset(&self, variables: &[usize]) -> CollisionSubset {
        let moved_links = self.links_moved_by(variables);
        let moved = |l: usize| moved_links.binary_search(&l).is_ok();
        let pairs: Vec<(usize, usize)> = self
            .collision
            .pairs
            .iter()
            .copied()
            .filter(|&(a, b)| moved(a) || moved(b))
            .collect();
        let shapes_of = |l: usize| {
            let (start, end) = self.collision.link_shapes[l];
            start..end
        };
        let scene_shapes: Vec<usize> = moved_links.iter().flat_map(|&l| shapes_of(l)).collect();
        let mut posed_shapes = scene_shapes.clone();
        for &(a, b) in &pairs {
            posed_shapes.extend(shapes_of(a).chain(shapes_of(b)));
        }
        posed_shapes.sort_unstable();
        posed_shapes.dedup();
        CollisionSubset {
            moved_links,
            posed_shapes,
            scene_shapes,
            pairs,
        }
    }

    /// [`RobotModel::is_state_valid_with`] restricted to `subset`: checks only the shapes of
    /// moved links against the scene and only pairs touching a moved link. Sound when the
    /// variables outside the subset hold values whose own checks already passed.
    pub fn is_state_valid_subset(
        &self,
        state: &[f64],
        scene: &CollisionScene,
        subset: &CollisionSubset,
        workspace: &mut CollisionWorkspace,
    ) -> bool {
        if self.check_state(state).is_err()
            || workspace.shape_poses.len() != self.collision.shapes.len()
            || self.fk_update(state, &mut workspace.links).is_err()
        {
            return false;
        }
        let collision = &self.collision;
        collision.pose_shapes(workspace, subset.posed_shapes.iter().copied());
        !collision.scene_collides(subset.scene_shapes.iter().copied(), workspace, scene)
            && !subset
                .pairs
                .iter()
                .any(|&pair| collision.pair_collides(pair, workspace))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::binary_stl_bytes;
    use motion::scene::Obstacle;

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
