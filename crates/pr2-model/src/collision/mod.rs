//! Collision geometry: per-link parry shapes from the URDF, posed by forward kinematics and tested
//! against a [`CollisionScene`] and against each other.
//!
//! Self-collision checks skip a link pair when any of these holds (MoveIt's conventions):
//! - the links belong to the same rigid body (connected only through fixed joints);
//! - their rigid bodies are adjacent (one moving joint between them);
//! - the SRDF disables the pair (`<disable_collisions>`);
//! - with [`crate::LoadOptions::disable_default_collisions`], the pair already touches in
//!   [`RobotModel::default_state`] ("Default" pairs in MoveIt's setup assistant).
//!
//! Building is a chain of steps: `shapes` (URDF geometry to parry shapes), the bounds the checks
//! use, then `pairs` (which pairs to check). `checks` holds the tests, `workspace` their scratch
//! space, `robot` the public checks on [`RobotModel`], `swept` the continuous check of a motion, `spheres` the conservative sphere model and
//! `sphere_batch` its SIMD check of many states at once.

mod checks;
mod pairs;
mod robot;
mod shapes;
mod sphere_batch;
mod spheres;
mod swept;
#[cfg(test)]
mod tests;
mod workspace;

use crate::error::ModelError;
use crate::fk::LinkPoses;
use crate::model::{LoadOptions, RobotModel};
use crate::srdf::Srdf;
use crate::urdf::UrdfDocument;
use nalgebra::{Isometry3, Vector3};
use parry3d::bounding_volume::Aabb;
use parry3d::math::Pose;
use parry3d::shape::SharedShape;
use std::path::Path;

pub use sphere_batch::{Simd, SphereBatch, SphereBatchWorkspace};
pub use spheres::{LinkSphere, SPHERE_PROTRUSION, SphereModel, SphereScene};
pub use swept::{SweptSettings, SweptVerdict, SweptWorkspace};

/// Radius (m) of the sphere that replaces a missing mesh under
/// [`crate::MissingMesh::WarnAndUsePrimitive`].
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
pub(crate) const BOUND_MARGIN: f64 = 1e-3;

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

    /// The collision model of `model` from the URDF's `<collision>` elements; `model_index`
    /// maps URDF links to model links. Returns the warnings about replaced meshes.
    pub(crate) fn build(
        model: &RobotModel,
        doc: &UrdfDocument,
        model_index: &[usize],
        srdf: Option<&Srdf>,
        base_dir: &Path,
        options: &LoadOptions,
    ) -> Result<(Self, Vec<String>), ModelError> {
        let shapes::ShapeTable {
            shapes,
            link_shapes,
            warnings,
        } = shapes::link_shapes(doc, model_index, model.links.len(), base_dir, options)?;
        let mut collision = Self::with_bounds(shapes, link_shapes);
        let candidates = pairs::candidate_pairs(model, srdf, &mut collision)?;
        if options.disable_default_collisions {
            pairs::skip_default_contacts(model, candidates, &mut collision)?;
        } else {
            collision.pairs = candidates;
        }
        Ok((collision, warnings))
    }

    /// The shapes with the bounds the checks test first (shape-frame AABBs, link boxes) and the
    /// links that have geometry; no pairs yet.
    fn with_bounds(shapes: Vec<LinkShape>, link_shapes: Vec<(usize, usize)>) -> Self {
        let geometry_links: Vec<usize> = (0..link_shapes.len())
            .filter(|&l| link_shapes[l].0 < link_shapes[l].1)
            .collect();
        let local_aabbs: Vec<Aabb> = shapes
            .iter()
            .map(|s| s.shape.compute_local_aabb())
            .collect();
        let link_boxes = link_shapes
            .iter()
            .map(|&(start, end)| shapes::link_box(&shapes[start..end]))
            .collect();
        CollisionModel {
            shapes,
            link_shapes,
            pairs: Vec::new(),
            skipped: Vec::new(),
            local_aabbs,
            link_boxes,
            geometry_links,
        }
    }
}
