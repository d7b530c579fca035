//! Oriented boxes and the box–box separating-axis test.
//!
//! parry answers a cuboid pair through a dispatch on both shapes' types and evaluates both boxes'
//! face axes in full before the edge axes; the test here stops at the first separating axis and
//! takes an optional margin, so the same function serves the scene's box fast path (margin 0) and
//! a robot's conservative link-box pre-test (a positive margin).

use parry3d::bounding_volume::Aabb;
use parry3d::math::{Mat3, Pose, Rotation, Vector};
use parry3d::shape::Cuboid;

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
    let dot = |i: usize, j: usize| r.col(j)[i];
    let abs_dot = |i: usize, j: usize| dot(i, j).abs() + PARALLEL_SLACK;
    for i in 0..3 {
        let rb = eb.x * abs_dot(i, 0) + eb.y * abs_dot(i, 1) + eb.z * abs_dot(i, 2);
        if t[i].abs() > ea[i] + rb + margin {
            return true;
        }
    }
    for j in 0..3 {
        let ra = ea.x * abs_dot(0, j) + ea.y * abs_dot(1, j) + ea.z * abs_dot(2, j);
        let d = t.x * dot(0, j) + t.y * dot(1, j) + t.z * dot(2, j);
        if d.abs() > ra + eb[j] + margin {
            return true;
        }
    }
    for i in 0..3 {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        for j in 0..3 {
            let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
            let ra = ea[i1] * abs_dot(i2, j) + ea[i2] * abs_dot(i1, j);
            let rb = eb[j1] * abs_dot(i, j2) + eb[j2] * abs_dot(i, j1);
            let d = t[i2] * dot(i1, j) - t[i1] * dot(i2, j);
            if d.abs() > ra + rb + margin {
                return true;
            }
        }
    }
    false
}

/// A lower bound on the distance between two boxes: the largest gap between their projections
/// onto the 15 axes of the separating-axis test (each a unit axis, so a projection gap never
/// exceeds the distance), less a rounding allowance, and 0 when no axis separates them. Exact
/// when the closest features are faces; smaller for edges and corners.
///
/// Why not parry's distance: for two nearly face-parallel boxes its f32 GJK was seen to answer
/// 24 mm, then 1 mm, then 24 mm again for poses 0.25 mm apart, so a clearance it gives cannot
/// bound a motion. This bound is continuous in the poses.
pub fn box_distance_lower_bound(a: &OrientedBox, b: &OrientedBox) -> f32 {
    /// Rounding allowance (m) of the f32 projections at room scale.
    const ROUNDING: f32 = 1e-5;
    /// Edge pairs closer to parallel than this add nothing the face axes miss.
    const PARALLEL: f32 = 1e-3;
    let (ea, eb) = (a.half_extents, b.half_extents);
    let r = a.axes.transpose() * b.axes;
    let t = a.axes.transpose() * (b.center - a.center);
    let dot = |i: usize, j: usize| r.col(j)[i];
    let abs_dot = |i: usize, j: usize| dot(i, j).abs() + PARALLEL_SLACK;
    let mut gap = f32::NEG_INFINITY;
    for i in 0..3 {
        let rb = eb.x * abs_dot(i, 0) + eb.y * abs_dot(i, 1) + eb.z * abs_dot(i, 2);
        gap = gap.max(t[i].abs() - ea[i] - rb);
    }
    for j in 0..3 {
        let ra = ea.x * abs_dot(0, j) + ea.y * abs_dot(1, j) + ea.z * abs_dot(2, j);
        let d = t.x * dot(0, j) + t.y * dot(1, j) + t.z * dot(2, j);
        gap = gap.max(d.abs() - ra - eb[j]);
    }
    for i in 0..3 {
        for j in 0..3 {
            // |aᵢ × bⱼ|, from the components of bⱼ across aᵢ: sqrt(1 − dot²) cancels
            // catastrophically in f32 for nearly parallel edges (4 % short at a 1.4 mrad angle),
            // and a short length inflates the gap it divides.
            let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
            let length = dot(i1, j).hypot(dot(i2, j));
            if length < PARALLEL {
                continue;
            }
            let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
            let ra = ea[i1] * abs_dot(i2, j) + ea[i2] * abs_dot(i1, j);
            let rb = eb[j1] * abs_dot(i, j2) + eb[j2] * abs_dot(i, j1);
            let d = t[i2] * dot(i1, j) - t[i1] * dot(i2, j);
            // The allowance comes off before the division: dividing by a short cross axis
            // would magnify the rounding as well as the gap.
            gap = gap.max((d.abs() - ra - rb - ROUNDING) / length + ROUNDING);
        }
    }
    (gap - ROUNDING).max(0.0)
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
    use crate::convert::pose_from_isometry;
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};
    use parry3d::shape::Shape;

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
    fn distance_bound_is_the_gap_of_facing_boxes_and_zero_when_they_touch() {
        let unit = Cuboid::new(Vector::new(0.5, 0.5, 0.5));
        let at = |x: f64, yaw: f64| {
            OrientedBox::from_cuboid(&unit, &cuboid_pose(x, 0.2, 0.0, 0.0, 0.0, yaw))
        };
        let origin = at(0.0, 0.0);
        let apart = box_distance_lower_bound(&origin, &at(1.3, 0.0));
        assert!((apart - 0.3).abs() < 1e-4, "{apart}");
        assert_eq!(box_distance_lower_bound(&origin, &at(0.9, 0.0)), 0.0);
        assert_eq!(box_distance_lower_bound(&origin, &at(1.0, 0.0)), 0.0);
        // A corner towards a face: the bound is positive and below the corner's distance.
        let turned = box_distance_lower_bound(&origin, &at(1.3, std::f64::consts::FRAC_PI_4));
        let corner = 1.3 - 0.5 * std::f64::consts::SQRT_2 - 0.5;
        assert!(
            turned > 0.0 && f64::from(turned) <= corner + 1e-6,
            "{turned} vs {corner}"
        );
    }

    /// The 27 points of a box's {−1, 0, 1}³ grid of half extents, in the world.
    fn grid_points(b: &OrientedBox) -> Vec<Vector> {
        let mut points = Vec::with_capacity(27);
        for i in [-1.0f32, 0.0, 1.0] {
            for j in [-1.0f32, 0.0, 1.0] {
                for k in [-1.0f32, 0.0, 1.0] {
                    let local = Vector::new(i, j, k) * b.half_extents;
                    points.push(b.center + b.axes * local);
                }
            }
        }
        points
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config {
            cases: 512,
            rng_seed: proptest::test_runner::RngSeed::Fixed(3),
            ..proptest::test_runner::Config::default()
        })]

        /// The bound never exceeds the distance (which no pair of the boxes' points beats), is
        /// zero exactly when the boxes intersect, and moves no more than the box does.
        #[test]
        fn distance_bound_is_a_continuous_lower_bound(
            ha in proptest::array::uniform3(0.01f32..1.0),
            hb in proptest::array::uniform3(0.01f32..1.0),
            centre in proptest::array::uniform3(-3.0f64..3.0),
            ra in proptest::array::uniform3(-3.2f64..3.2),
            rb in proptest::array::uniform3(-3.2f64..3.2),
            shift in proptest::array::uniform3(-0.01f64..0.01),
        ) {
            let a = OrientedBox::from_cuboid(
                &Cuboid::new(Vector::from(ha)),
                &cuboid_pose(0.0, 0.0, 0.0, ra[0], ra[1], ra[2]),
            );
            let place = |c: [f64; 3]| OrientedBox::from_cuboid(
                &Cuboid::new(Vector::from(hb)),
                &cuboid_pose(c[0], c[1], c[2], rb[0], rb[1], rb[2]),
            );
            let b = place(centre);
            let bound = box_distance_lower_bound(&a, &b);
            let (pa, pb) = (grid_points(&a), grid_points(&b));
            let sampled = pa
                .iter()
                .flat_map(|p| pb.iter().map(move |q| (*p - *q).length()))
                .fold(f32::INFINITY, f32::min);
            proptest::prop_assert!(bound <= sampled + 1e-5, "bound {bound}, points {sampled}");
            if a.intersects(&b) {
                proptest::prop_assert_eq!(bound, 0.0);
            }
            let moved = place([centre[0] + shift[0], centre[1] + shift[1], centre[2] + shift[2]]);
            let step = (shift[0].powi(2) + shift[1].powi(2) + shift[2].powi(2)).sqrt() as f32;
            let change = (box_distance_lower_bound(&a, &moved) - bound).abs();
            proptest::prop_assert!(change <= step + 1e-5, "moved {step}, bound changed {change}");
        }
    }
}
