//! The one boundary between the planner's `nalgebra` f64 vocabulary and parry's glam f32 types.
//!
//! Everything above this module speaks `nalgebra::Isometry3<f64>` and `[f64; 3]`; parry 0.31 speaks
//! `parry3d::math::{Pose, Vector}` in f32. Conversions live here so precision loss (f32 keeps about
//! 7 significant digits: ~1 µm at 10 m) happens in exactly one place.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use parry3d::bounding_volume::Aabb;
use parry3d::math::{Mat3, Pose, Rotation, Vector};
use parry3d::shape::Cuboid;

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

/// A box in the world: centre, axes (the columns of `axes`) and half extents along them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientedBox {
    /// Centre (m).
    pub center: Vector,
    /// Rotation whose columns are the box's axes.
    pub axes: Mat3,
    /// Half the side lengths along the axes (m).
    pub half_extents: Vector,
}

impl OrientedBox {
    /// `cuboid` at `pose`.
    #[inline]
    pub fn from_cuboid(cuboid: &Cuboid, pose: &Pose) -> Self {
        OrientedBox {
            center: pose.translation,
            axes: Mat3::from_quat(pose.rotation),
            half_extents: cuboid.half_extents,
        }
    }

    /// The world AABB around the box.
    #[inline]
    pub fn aabb(&self) -> Aabb {
        let a = &self.axes;
        let h = self.half_extents;
        let reach = a.x_axis.abs() * h.x + a.y_axis.abs() * h.y + a.z_axis.abs() * h.z;
        Aabb::new(self.center - reach, self.center + reach)
    }

    /// The box as a parry cuboid and pose (for queries against other shapes).
    pub fn to_cuboid(&self) -> (Cuboid, Pose) {
        let rotation = Rotation::from_mat3(&self.axes).normalize();
        (
            Cuboid::new(self.half_extents),
            Pose::from_parts(self.center, rotation),
        )
    }

    /// Whether the two boxes intersect (touching counts); see [`oriented_boxes_separated`].
    #[inline]
    pub fn intersects(&self, other: &OrientedBox) -> bool {
        !oriented_boxes_separated(self, other, 0.0)
    }
}

/// Slack added to each |aᵢ·bⱼ| of the separating-axis test: near-parallel edges give near-zero
/// cross axes, along which f32 rounding could otherwise "prove" a separation that is not there.
const PARALLEL_SLACK: f32 = 1e-6;

/// Whether one of the 15 separating axes of two boxes (3 face normals each, 9 edge crosses) puts
/// them more than `margin` apart. Stops at the first separating axis, faces of `a` first.
///
/// With `margin = 0` this is an exact box–box intersection test (touching is not separated), up to
/// f32 rounding and a 10⁻⁶ slack per axis that errs towards "not separated".
#[inline]
pub fn oriented_boxes_separated(a: &OrientedBox, b: &OrientedBox, margin: f32) -> bool {
    let (ea, eb) = (a.half_extents, b.half_extents);
    // r[i][j] = aᵢ · bⱼ and t in a's frame.
    let r = a.axes.transpose() * b.axes;
    let t = a.axes.transpose() * (b.center - a.center);
    let at = |i: usize, j: usize| r.col(j)[i];
    let abs = |i: usize, j: usize| at(i, j).abs() + PARALLEL_SLACK;
    for i in 0..3 {
        let rb = eb.x * abs(i, 0) + eb.y * abs(i, 1) + eb.z * abs(i, 2);
        if t[i].abs() > ea[i] + rb + margin {
            return true;
        }
    }
    for j in 0..3 {
        let ra = ea.x * abs(0, j) + ea.y * abs(1, j) + ea.z * abs(2, j);
        let d = t.x * at(0, j) + t.y * at(1, j) + t.z * at(2, j);
        if d.abs() > ra + eb[j] + margin {
            return true;
        }
    }
    for i in 0..3 {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        for j in 0..3 {
            let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
            let ra = ea[i1] * abs(i2, j) + ea[i2] * abs(i1, j);
            let rb = eb[j1] * abs(i, j2) + eb[j2] * abs(i, j1);
            let d = t[i2] * at(i1, j) - t[i1] * at(i2, j);
            if d.abs() > ra + rb + margin {
                return true;
            }
        }
    }
    false
}

/// Whether two posed cuboids intersect (touching counts): parry's `intersection_test` answer for
/// a cuboid pair, by a separating-axis test that stops at the first separating axis.
#[inline]
pub fn cuboids_intersect(pose_a: &Pose, a: &Cuboid, pose_b: &Pose, b: &Cuboid) -> bool {
    OrientedBox::from_cuboid(a, pose_a).intersects(&OrientedBox::from_cuboid(b, pose_b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d::shape::Shape;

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

    fn cuboid_pose(x: f64, y: f64, z: f64, roll: f64, pitch: f64, yaw: f64) -> Pose {
        let iso = Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(roll, pitch, yaw),
        );
        pose_from_isometry(&iso)
    }

    fn parry_says(pa: &Pose, a: &Cuboid, pb: &Pose, b: &Cuboid) -> bool {
        parry3d::query::intersection_test(pa, a, pb, b)
            .expect("cuboid pairs are supported")
            .intersecting
    }

    #[test]
    fn cuboid_test_separates_faces_edges_and_touching() {
        let unit = Cuboid::new(Vector::new(0.5, 0.5, 0.5));
        let origin = Pose::IDENTITY;
        // Face contact, just apart, overlapping.
        assert!(cuboids_intersect(
            &origin,
            &unit,
            &Pose::translation(1.0, 0.0, 0.0),
            &unit
        ));
        assert!(!cuboids_intersect(
            &origin,
            &unit,
            &Pose::translation(1.001, 0.0, 0.0),
            &unit
        ));
        assert!(cuboids_intersect(
            &origin,
            &unit,
            &Pose::translation(0.3, 0.4, -0.2),
            &unit
        ));
        // One box rolled 45°, the other yawed 45°: their ridges cross at right angles, and only
        // the edge–edge axis (world y) separates them; no face axis does at these gaps.
        let s = std::f64::consts::FRAC_PI_4;
        let a = cuboid_pose(0.0, 0.0, 0.0, s, 0.0, 0.0);
        let b = |gap: f64| cuboid_pose(0.0, 0.5_f64.sqrt() * 2.0 + gap, 0.0, 0.0, 0.0, s);
        let (apart, close) = (b(0.05), b(-0.05));
        assert!(!parry_says(&a, &unit, &apart, &unit));
        assert!(!cuboids_intersect(&a, &unit, &apart, &unit));
        assert!(parry_says(&a, &unit, &close, &unit));
        assert!(cuboids_intersect(&a, &unit, &close, &unit));
    }

    #[test]
    fn oriented_box_aabb_and_round_trip_match_parry() {
        let cuboid = Cuboid::new(Vector::new(0.3, 0.1, 0.2));
        let pose = cuboid_pose(1.0, -2.0, 0.5, 0.4, -1.1, 2.0);
        let ob = OrientedBox::from_cuboid(&cuboid, &pose);
        let (ours, theirs) = (ob.aabb(), cuboid.compute_aabb(&pose));
        assert!((ours.mins - theirs.mins).abs().max_element() < 1e-6);
        assert!((ours.maxs - theirs.maxs).abs().max_element() < 1e-6);
        let (back, back_pose) = ob.to_cuboid();
        assert_eq!(back.half_extents, cuboid.half_extents);
        assert!((back_pose.translation - pose.translation).length() < 1e-6);
        assert!(back_pose.rotation.angle_between(pose.rotation) < 1e-3);
    }

    proptest::proptest! {
        #[test]
        fn cuboid_test_agrees_with_parry(
            ha in proptest::array::uniform3(0.01f32..1.0),
            hb in proptest::array::uniform3(0.01f32..1.0),
            centre in proptest::array::uniform3(-2.0f64..2.0),
            ra in proptest::array::uniform3(-3.2f64..3.2),
            rb in proptest::array::uniform3(-3.2f64..3.2),
        ) {
            let a = Cuboid::new(Vector::from(ha));
            let b = Cuboid::new(Vector::from(hb));
            let pa = cuboid_pose(0.0, 0.0, 0.0, ra[0], ra[1], ra[2]);
            let pb = cuboid_pose(centre[0], centre[1], centre[2], rb[0], rb[1], rb[2]);
            let ours = cuboids_intersect(&pa, &a, &pb, &b);
            let theirs = parry_says(&pa, &a, &pb, &b);
            if ours != theirs {
                // Only when touching to within rounding: signed distance (negative = depth).
                let contact = parry3d::query::contact(&pa, &a, &pb, &b, 1.0).expect("supported");
                let signed = contact.map_or(f32::INFINITY, |c| c.dist);
                proptest::prop_assert!(
                    signed.abs() < 1e-5,
                    "ours {ours}, parry {theirs}, signed distance {signed}"
                );
            }
        }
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
