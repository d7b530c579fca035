//! The one boundary between the workspace's `nalgebra` f64 vocabulary and parry's glam f32 types.
//!
//! Everything outside this module speaks `nalgebra::Isometry3<f64>` and `[f64; 3]`; parry 0.31 speaks
//! `parry3d::math::{Pose, Vector}` in f32. Conversions live here so precision loss (f32 keeps about
//! 7 significant digits: ~1 µm at 10 m) happens in exactly one place.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose, Rotation, Vector};

/// Converts an f64 rigid transform into parry's f32 pose.
pub fn pose_from_isometry(iso: &Isometry3<f64>) -> Pose {
    let q = iso.rotation.quaternion();
    let rotation = Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize();
    let t = &iso.translation.vector;
    Pose::from_parts(Vector::new(t.x as f32, t.y as f32, t.z as f32), rotation)
}

/// Converts parry's f32 pose back into an f64 rigid transform.
pub fn isometry_from_pose(pose: &Pose) -> Isometry3<f64> {
    let r = pose.rotation;
    let rotation = UnitQuaternion::from_quaternion(Quaternion::new(
        f64::from(r.w),
        f64::from(r.x),
        f64::from(r.y),
        f64::from(r.z),
    ));
    let t = pose.translation;
    Isometry3::from_parts(
        Translation3::new(f64::from(t.x), f64::from(t.y), f64::from(t.z)),
        rotation,
    )
}

/// Converts an f64 vector into parry's f32 vector.
pub fn vector_from_f64(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

/// Converts parry's f32 vector into an f64 vector.
pub fn vector_to_f64(v: Vector) -> Vector3<f64> {
    Vector3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z))
}

/// Builds a parry AABB from f64 corners (`mins` must not exceed `maxs` component-wise).
pub fn aabb_from_f64(mins: [f64; 3], maxs: [f64; 3]) -> Aabb {
    Aabb::new(
        Vector::new(mins[0] as f32, mins[1] as f32, mins[2] as f32),
        Vector::new(maxs[0] as f32, maxs[1] as f32, maxs[2] as f32),
    )
}

/// Returns the corners of a parry AABB as f64 `(mins, maxs)`.
pub fn aabb_to_f64(aabb: &Aabb) -> ([f64; 3], [f64; 3]) {
    let (a, b) = (aabb.mins, aabb.maxs);
    (
        [f64::from(a.x), f64::from(a.y), f64::from(a.z)],
        [f64::from(b.x), f64::from(b.y), f64::from(b.z)],
    )
}

/// Euclidean gap between two AABBs (0 when they overlap): a lower bound on the distance of anything
/// they contain.
pub fn aabb_gap(a: &Aabb, b: &Aabb) -> f64 {
    let gap = |lo_a: f32, hi_a: f32, lo_b: f32, hi_b: f32| {
        f64::from((lo_b - hi_a).max(lo_a - hi_b).max(0.0))
    };
    let dx = gap(a.mins.x, a.maxs.x, b.mins.x, b.maxs.x);
    let dy = gap(a.mins.y, a.maxs.y, b.mins.y, b.maxs.y);
    let dz = gap(a.mins.z, a.maxs.z, b.mins.z, b.maxs.z);
    (dx * dx + dy * dy + dz * dz).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isometry_round_trips_through_pose() {
        let iso = Isometry3::new(Vector3::new(1.5, -2.25, 0.75), Vector3::new(0.3, -0.2, 1.1));
        let back = isometry_from_pose(&pose_from_isometry(&iso));
        assert!((back.translation.vector - iso.translation.vector).norm() < 1e-6);
        assert!(back.rotation.angle_to(&iso.rotation) < 1e-6);
    }

    #[test]
    fn pose_transforms_points_like_the_isometry() {
        let iso = Isometry3::new(Vector3::new(0.5, 1.0, -1.0), Vector3::new(0.0, 0.0, 1.2));
        let p = nalgebra::Point3::new(0.3, -0.4, 2.0);
        let expected = iso * p;
        let got = pose_from_isometry(&iso).transform_point(Vector::new(0.3, -0.4, 2.0));
        assert!((vector_to_f64(got) - expected.coords).norm() < 1e-5);
    }

    #[test]
    fn aabb_gap_is_zero_on_overlap_and_euclidean_apart() {
        let a = aabb_from_f64([0.0; 3], [1.0; 3]);
        let b = aabb_from_f64([0.5; 3], [2.0; 3]);
        assert_eq!(aabb_gap(&a, &b), 0.0);
        let c = aabb_from_f64([4.0, 5.0, 0.0], [5.0, 6.0, 1.0]);
        assert!((aabb_gap(&a, &c) - 5.0).abs() < 1e-6);
        let (mins, maxs) = aabb_to_f64(&c);
        assert_eq!((mins, maxs), ([4.0, 5.0, 0.0], [5.0, 6.0, 1.0]));
    }
}
