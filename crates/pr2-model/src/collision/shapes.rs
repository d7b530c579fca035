//! Collision shapes from the URDF: primitives as parry shapes, meshes as convex hulls of their STL
//! vertices (each file and scale hulled once), missing meshes as errors or warned spheres.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use collision::convert::{aabb_to_f64, pose_from_isometry};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::Vector;
use parry3d::shape::SharedShape;

use super::{LinkBox, LinkShape, MISSING_MESH_FALLBACK_RADIUS, ShapeKind};
use crate::error::ModelError;
use crate::mesh::{candidate_paths, read_stl};
use crate::model::{LoadOptions, MAX_ROBOT_REACH, MissingMesh, pose_within_reach, urdf_pose};
use crate::urdf::UrdfDocument;

/// Every link's shapes, grouped by link in model order (`shapes[link_shapes[l].0..link_shapes[l].1]`
/// belong to link `l`), and the warnings about replaced meshes.
pub(super) struct ShapeTable {
    pub(super) shapes: Vec<LinkShape>,
    pub(super) link_shapes: Vec<(usize, usize)>,
    pub(super) warnings: Vec<String>,
}

/// Reads the `<collision>` elements of every URDF link (URDF order, so the first bad one is
/// named); `model_index` maps URDF links to model links, `link_count` is the model's link count.
pub(super) fn link_shapes(
    doc: &UrdfDocument,
    model_index: &[usize],
    link_count: usize,
    base_dir: &Path,
    options: &LoadOptions,
) -> Result<ShapeTable, ModelError> {
    let mut reader = ShapeReader {
        doc,
        base_dir,
        options,
        hull_cache: HashMap::new(),
        warnings: Vec::new(),
    };
    let mut per_link: Vec<Vec<LinkShape>> = vec![Vec::new(); link_count];
    for (urdf_index, urdf_link) in doc.robot.links.iter().enumerate() {
        let link = model_index[urdf_index];
        for collision in &urdf_link.collision {
            let (shape, offset, kind) = reader.shape(urdf_link, collision)?;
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
    Ok(ShapeTable {
        shapes,
        link_shapes,
        warnings: reader.warnings,
    })
}

/// A parry shape, its pose in the link frame, and where it came from.
type ReadShape = (SharedShape, Isometry3<f64>, ShapeKind);

/// What reading shapes needs across links: where meshes are searched and the hulls made so far.
struct ShapeReader<'a> {
    doc: &'a UrdfDocument,
    base_dir: &'a Path,
    options: &'a LoadOptions,
    /// Hulls by mesh file and scale (bits), so a mesh shared by several links is hulled once.
    hull_cache: HashMap<(PathBuf, [u64; 3]), SharedShape>,
    warnings: Vec<String>,
}

impl ShapeReader<'_> {
    /// One `<collision>` of `urdf_link`; sizes must be positive and finite.
    fn shape(
        &mut self,
        urdf_link: &urdf_rs::Link,
        collision: &urdf_rs::Collision,
    ) -> Result<ReadShape, ModelError> {
        let origin = urdf_pose(&collision.origin);
        if !pose_within_reach(&origin) {
            return Err(ModelError::BadGeometry {
                link: urdf_link.name.clone(),
                problem: format!(
                    "collision origin {:?} is not finite or lies beyond {MAX_ROBOT_REACH} m",
                    collision.origin.xyz.0
                ),
                location: self.doc.link_at(&urdf_link.name),
            });
        }
        let positive = |what: &str, value: f64| positive_size(self.doc, urdf_link, what, value);
        Ok(match &collision.geometry {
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
                self.mesh(urdf_link, filename, scale, origin)?
            }
        })
    }

    /// A mesh's convex hull, found through the package paths; a missing file is an error or,
    /// with [`MissingMesh::WarnAndUsePrimitive`], a warned sphere.
    fn mesh(
        &mut self,
        urdf_link: &urdf_rs::Link,
        filename: &str,
        scale: [f64; 3],
        origin: Isometry3<f64>,
    ) -> Result<ReadShape, ModelError> {
        let candidates = candidate_paths(filename, &self.options.package_paths, self.base_dir);
        match candidates.iter().find(|p| p.is_file()) {
            Some(path) => {
                let cache_key = (path.clone(), scale.map(f64::to_bits));
                let hull = match self.hull_cache.get(&cache_key) {
                    Some(hull) => hull.clone(),
                    None => {
                        let hull = mesh_hull(path, scale, &urdf_link.name)?;
                        self.hull_cache.insert(cache_key, hull.clone());
                        hull
                    }
                };
                Ok((hull, origin, ShapeKind::ConvexMesh))
            }
            None if self.options.missing_mesh == MissingMesh::WarnAndUsePrimitive => {
                self.warnings.push(format!(
                    "link '{}': mesh '{filename}' not found, using a sphere of radius {MISSING_MESH_FALLBACK_RADIUS} m",
                    urdf_link.name
                ));
                Ok((
                    SharedShape::ball(MISSING_MESH_FALLBACK_RADIUS as f32),
                    origin,
                    ShapeKind::MeshFallback,
                ))
            }
            None => Err(ModelError::MeshNotFound {
                link: urdf_link.name.clone(),
                uri: filename.to_owned(),
                searched: candidates,
            }),
        }
    }
}

/// `value` as f32 when positive, at most [`MAX_ROBOT_REACH`] and not zero as an f32 (1e-50
/// would be), else a [`ModelError::BadGeometry`] naming `what`.
fn positive_size(
    doc: &UrdfDocument,
    urdf_link: &urdf_rs::Link,
    what: &str,
    value: f64,
) -> Result<f32, ModelError> {
    let single = value as f32;
    if value <= MAX_ROBOT_REACH && single > 0.0 {
        Ok(single)
    } else {
        Err(ModelError::BadGeometry {
            link: urdf_link.name.clone(),
            problem: format!(
                "{what} must be positive and at most {MAX_ROBOT_REACH} m, got {value:?}"
            ),
            location: doc.link_at(&urdf_link.name),
        })
    }
}

/// The box in the link frame around `shapes` (all of one link), `None` for no shapes.
pub(super) fn link_box(shapes: &[LinkShape]) -> Option<LinkBox> {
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

/// The convex hull of an STL file's vertices, scaled; flat or non-finite meshes are errors.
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
