//! The robot seen from above: each collision shape of chosen links projected on the ground plane,
//! for figures.
//!
//! A shape's ground outline is the polygon of its support points in evenly spread horizontal
//! directions. The shapes are convex, so that polygon is convex, in counter-clockwise order, and
//! inside the true outline; its corners are the true outline's corners for boxes and hulls (a
//! corner is missed only if its exterior angle is under one direction step) and it is a regular
//! polygon for cylinders and spheres.

use collision::convert::{pose_from_isometry, vector_to_f64};
use parry3d::math::Vector;

use crate::error::ModelError;
use crate::fk::LinkPoses;
use crate::model::RobotModel;

/// Horizontal directions sampled per shape (every 11.25°).
const DIRECTIONS: usize = 32;

/// Support points closer than this (m) are one corner.
const SAME_CORNER: f64 = 1e-6;

/// One collision shape's outline on the ground plane.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundOutline {
    /// The link it belongs to (an index into [`RobotModel::links`]).
    pub link: usize,
    /// The outline's corners `[x, y]`, world frame, counter-clockwise.
    pub corners: Vec<[f64; 2]>,
}

impl RobotModel {
    /// The ground outline of every collision shape of `links` at the full `state`, links in
    /// the order given, each link's shapes in model order. A shape without a support function
    /// (none of URDF's primitives or meshes' hulls) is left out.
    pub fn ground_outlines(
        &self,
        state: &[f64],
        links: &[usize],
    ) -> Result<Vec<GroundOutline>, ModelError> {
        let mut poses = LinkPoses::new(self);
        self.fk(state, &mut poses)?;
        let mut outlines = Vec::new();
        for &link in links {
            let Some(link_pose) = poses.pose(link) else {
                continue;
            };
            for shape in self.collision.link_shapes(link) {
                let Some(support) = shape.shape.as_support_map() else {
                    continue;
                };
                let pose = pose_from_isometry(&(link_pose * shape.offset));
                let mut corners: Vec<[f64; 2]> = Vec::with_capacity(DIRECTIONS);
                for k in 0..DIRECTIONS {
                    let angle = k as f64 * std::f64::consts::TAU / DIRECTIONS as f64;
                    let dir = Vector::new(angle.cos() as f32, angle.sin() as f32, 0.0);
                    let p = vector_to_f64(support.support_point(&pose, dir));
                    let corner = [p.x, p.y];
                    if corners.last().is_none_or(|c| !same_corner(c, &corner)) {
                        corners.push(corner);
                    }
                }
                if corners.len() > 1 && same_corner(&corners[0], &corners[corners.len() - 1]) {
                    corners.pop();
                }
                outlines.push(GroundOutline { link, corners });
            }
        }
        Ok(outlines)
    }
}

fn same_corner(a: &[f64; 2], b: &[f64; 2]) -> bool {
    (a[0] - b[0]).hypot(a[1] - b[1]) < SAME_CORNER
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_seen_from_above_is_its_rectangle_turned_with_its_link() {
        let robot = RobotModel::pr2();
        let mut state = robot.default_state();
        state[..3].copy_from_slice(&[2.0, 1.0, std::f64::consts::FRAC_PI_2]);
        let base = robot.link_index("base_link").unwrap();
        let outlines = robot.ground_outlines(&state, &[base]).unwrap();
        // Its first shape is the 0.668 m square box around the base link's origin, (2, 1).
        let square = &outlines[0];
        assert_eq!(square.link, base);
        assert_eq!(square.corners.len(), 4, "{:?}", square.corners);
        let d = 0.668 / 2.0;
        for c in &square.corners {
            assert!(((c[0] - 2.0).abs() - d).abs() < 1e-5, "{c:?}");
            assert!(((c[1] - 1.0).abs() - d).abs() < 1e-5, "{c:?}");
        }
        // Counter-clockwise: a positive shoelace area, the square's.
        let n = square.corners.len();
        let area: f64 = (0..n)
            .map(|i| {
                let (a, b) = (square.corners[i], square.corners[(i + 1) % n]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum::<f64>()
            / 2.0;
        assert!((area - 0.668 * 0.668).abs() < 1e-4, "{area}");
        // Turned by θ = π/2, the 0.079 m × 0.42 m box behind the base lies along x, below y = 1.
        let back = &outlines[1];
        let xs = back.corners.iter().map(|c| c[0]);
        let width = xs.clone().fold(f64::MIN, f64::max) - xs.fold(f64::MAX, f64::min);
        assert!((width - 0.42).abs() < 1e-5, "{:?}", back.corners);
        assert!(back.corners.iter().all(|c| c[1] < 1.0));
        assert!(robot.ground_outlines(&state[1..], &[base]).is_err());
    }
}
