//! Ground-plane shapes: walls for the distance builder and areas for the areas builder.
//!
//! Coordinates are metres in the world's x–y plane; angles are radians, counter-clockwise.

use serde::{Deserialize, Serialize};

/// An axis-aligned rectangle of the ground plane, `min` the lower-left and `max` the upper-right
/// corner. Used for map bounds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bounds2 {
    /// Lower-left corner (x, y).
    pub min: [f64; 2],
    /// Upper-right corner (x, y).
    pub max: [f64; 2],
}

impl Bounds2 {
    /// A rectangle from its two corners (not validated; see [`Bounds2::is_valid`]).
    pub fn new(min: [f64; 2], max: [f64; 2]) -> Self {
        Self { min, max }
    }

    /// True when all coordinates are finite and `min < max` on both axes.
    pub fn is_valid(&self) -> bool {
        self.min.iter().chain(&self.max).all(|c| c.is_finite())
            && self.min[0] < self.max[0]
            && self.min[1] < self.max[1]
    }

    /// The smallest rectangle holding both.
    pub fn union(&self, other: &Self) -> Self {
        Self {
            min: [self.min[0].min(other.min[0]), self.min[1].min(other.min[1])],
            max: [self.max[0].max(other.max[0]), self.max[1].max(other.max[1])],
        }
    }

    /// Width and height.
    pub fn size(&self) -> [f64; 2] {
        [self.max[0] - self.min[0], self.max[1] - self.min[1]]
    }
}

/// A wall of the ground plane (an obstacle's footprint) for the distance-to-walls builder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Wall2d {
    /// A rectangle centred at `center` with side lengths `size`, rotated by `angle`.
    Rectangle {
        /// Centre (x, y).
        center: [f64; 2],
        /// Side lengths along the rectangle's own x and y axes.
        size: [f64; 2],
        /// Rotation about the centre, radians counter-clockwise.
        #[serde(default)]
        angle: f64,
    },
    /// A straight wall from `from` to `to`, `thickness` wide (square ends, no caps); thickness 0
    /// is an ideal line that still marks every cell it passes through.
    Segment {
        /// One end (x, y).
        from: [f64; 2],
        /// The other end (x, y).
        to: [f64; 2],
        /// Full width across the segment, metres.
        #[serde(default)]
        thickness: f64,
    },
}

/// An oriented rectangle: centre, unit axis `u` (its local x), half extents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct OrientedBox {
    pub center: [f64; 2],
    pub axis_u: [f64; 2],
    pub half: [f64; 2],
}

impl OrientedBox {
    pub(crate) fn new(center: [f64; 2], size: [f64; 2], angle: f64) -> Self {
        Self {
            center,
            axis_u: [angle.cos(), angle.sin()],
            half: [size[0] / 2.0, size[1] / 2.0],
        }
    }

    fn axis_v(&self) -> [f64; 2] {
        [-self.axis_u[1], self.axis_u[0]]
    }

    /// The point in the box's own frame.
    fn local(&self, p: [f64; 2]) -> [f64; 2] {
        let d = [p[0] - self.center[0], p[1] - self.center[1]];
        let v = self.axis_v();
        [
            d[0] * self.axis_u[0] + d[1] * self.axis_u[1],
            d[0] * v[0] + d[1] * v[1],
        ]
    }

    /// Signed Euclidean distance: negative inside, zero on the border.
    pub(crate) fn signed_distance(&self, p: [f64; 2]) -> f64 {
        let l = self.local(p);
        let q = [l[0].abs() - self.half[0], l[1].abs() - self.half[1]];
        let outside = q[0].max(0.0).hypot(q[1].max(0.0));
        outside + q[0].max(q[1]).min(0.0)
    }

    /// Axis-aligned bounding box.
    pub(crate) fn aabb(&self) -> Bounds2 {
        let v = self.axis_v();
        let ex = (self.axis_u[0] * self.half[0]).abs() + (v[0] * self.half[1]).abs();
        let ey = (self.axis_u[1] * self.half[0]).abs() + (v[1] * self.half[1]).abs();
        Bounds2::new(
            [self.center[0] - ex, self.center[1] - ey],
            [self.center[0] + ex, self.center[1] + ey],
        )
    }

    /// Whether the box overlaps (touching counts) the axis-aligned square `[lo, hi]`, by the
    /// separating axis theorem on the four candidate axes.
    pub(crate) fn overlaps_aabb(&self, lo: [f64; 2], hi: [f64; 2]) -> bool {
        let own = self.aabb();
        if own.max[0] < lo[0] || own.min[0] > hi[0] || own.max[1] < lo[1] || own.min[1] > hi[1] {
            return false;
        }
        let centre = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
        let half = [(hi[0] - lo[0]) / 2.0, (hi[1] - lo[1]) / 2.0];
        let d = [centre[0] - self.center[0], centre[1] - self.center[1]];
        for (axis, own_half) in [(self.axis_u, self.half[0]), (self.axis_v(), self.half[1])] {
            let distance = (d[0] * axis[0] + d[1] * axis[1]).abs();
            let square_radius = half[0] * axis[0].abs() + half[1] * axis[1].abs();
            if distance > own_half + square_radius {
                return false;
            }
        }
        true
    }
}

impl Wall2d {
    /// Checks the numbers: finite, non-negative sizes and thickness.
    pub(crate) fn validate(&self) -> Result<(), String> {
        match self {
            Self::Rectangle {
                center,
                size,
                angle,
            } => {
                if !center.iter().chain(size).all(|c| c.is_finite()) || !angle.is_finite() {
                    return Err("rectangle has a non-finite coordinate".into());
                }
                if size.iter().any(|s| *s < 0.0) {
                    return Err(format!("rectangle size {size:?} is negative"));
                }
            }
            Self::Segment {
                from,
                to,
                thickness,
            } => {
                if !from.iter().chain(to).all(|c| c.is_finite()) || !thickness.is_finite() {
                    return Err("segment has a non-finite coordinate".into());
                }
                if *thickness < 0.0 {
                    return Err(format!("segment thickness {thickness} is negative"));
                }
            }
        }
        Ok(())
    }

    /// The wall as an oriented rectangle.
    pub(crate) fn oriented_box(&self) -> OrientedBox {
        match *self {
            Self::Rectangle {
                center,
                size,
                angle,
            } => OrientedBox::new(center, size, angle),
            Self::Segment {
                from,
                to,
                thickness,
            } => {
                let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
                OrientedBox::new(
                    [(from[0] + to[0]) / 2.0, (from[1] + to[1]) / 2.0],
                    [dx.hypot(dy), thickness],
                    dy.atan2(dx),
                )
            }
        }
    }
}

/// A region of the ground plane with a feasibility value, for the areas builder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// A disc.
    Circle {
        /// Centre (x, y).
        center: [f64; 2],
        /// Radius, metres.
        radius: f64,
    },
    /// An axis-aligned rectangle by its corners.
    Rectangle {
        /// Lower-left corner (x, y).
        min: [f64; 2],
        /// Upper-right corner (x, y).
        max: [f64; 2],
    },
    /// A rectangle centred at `center` with side lengths `size`, rotated by `angle`.
    OrientedRectangle {
        /// Centre (x, y).
        center: [f64; 2],
        /// Side lengths along the rectangle's own axes.
        size: [f64; 2],
        /// Rotation about the centre, radians counter-clockwise.
        angle: f64,
    },
    /// A simple or self-intersecting polygon (even–odd rule), at least three vertices, implicitly
    /// closed.
    Polygon {
        /// Vertices (x, y) in order.
        vertices: Vec<[f64; 2]>,
    },
}

impl Shape {
    /// Checks the numbers: finite coordinates, positive sizes, enough polygon vertices.
    pub(crate) fn validate(&self) -> Result<(), String> {
        match self {
            Self::Circle { center, radius } => {
                if !finite(&mut center.iter().chain([radius])) {
                    return Err("circle has a non-finite coordinate".into());
                }
                if *radius < 0.0 {
                    return Err(format!("circle radius {radius} is negative"));
                }
            }
            Self::Rectangle { min, max } => {
                if !finite(&mut min.iter().chain(max)) {
                    return Err("rectangle has a non-finite coordinate".into());
                }
                if min[0] > max[0] || min[1] > max[1] {
                    return Err(format!("rectangle min {min:?} exceeds max {max:?}"));
                }
            }
            Self::OrientedRectangle {
                center,
                size,
                angle,
            } => {
                if !finite(&mut center.iter().chain(size).chain([angle])) {
                    return Err("oriented rectangle has a non-finite coordinate".into());
                }
                if size.iter().any(|s| *s < 0.0) {
                    return Err(format!("oriented rectangle size {size:?} is negative"));
                }
            }
            Self::Polygon { vertices } => {
                if vertices.len() < 3 {
                    return Err(format!(
                        "polygon needs at least 3 vertices, got {}",
                        vertices.len()
                    ));
                }
                if let Some(i) = vertices.iter().position(|v| !finite(&mut v.iter())) {
                    return Err(format!("polygon vertex {i} is not finite"));
                }
            }
        }
        Ok(())
    }

    /// Signed Euclidean distance from `p` to the shape's border: negative inside.
    pub fn signed_distance(&self, p: [f64; 2]) -> f64 {
        match self {
            Self::Circle { center, radius } => (p[0] - center[0]).hypot(p[1] - center[1]) - radius,
            Self::Rectangle { min, max } => OrientedBox::new(
                [(min[0] + max[0]) / 2.0, (min[1] + max[1]) / 2.0],
                [max[0] - min[0], max[1] - min[1]],
                0.0,
            )
            .signed_distance(p),
            Self::OrientedRectangle {
                center,
                size,
                angle,
            } => OrientedBox::new(*center, *size, *angle).signed_distance(p),
            Self::Polygon { vertices } => polygon_signed_distance(vertices, p),
        }
    }

    /// The smallest axis-aligned rectangle holding the shape (a polygon's: its vertices'); every
    /// point outside it has a positive signed distance at least its distance to the rectangle.
    pub fn aabb(&self) -> Bounds2 {
        match self {
            Self::Circle { center, radius } => Bounds2::new(
                [center[0] - radius, center[1] - radius],
                [center[0] + radius, center[1] + radius],
            ),
            Self::Rectangle { min, max } => Bounds2::new(*min, *max),
            Self::OrientedRectangle {
                center,
                size,
                angle,
            } => OrientedBox::new(*center, *size, *angle).aabb(),
            Self::Polygon { vertices } => {
                let mut min = [f64::INFINITY; 2];
                let mut max = [f64::NEG_INFINITY; 2];
                for v in vertices {
                    min = [min[0].min(v[0]), min[1].min(v[1])];
                    max = [max[0].max(v[0]), max[1].max(v[1])];
                }
                Bounds2::new(min, max)
            }
        }
    }
}

fn finite<'a>(mut numbers: impl Iterator<Item = &'a f64>) -> bool {
    numbers.all(|c| c.is_finite())
}

/// Distance to the nearest edge, negated when `p` is inside by the even–odd rule.
fn polygon_signed_distance(vertices: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let mut nearest = f64::INFINITY;
    let mut inside = false;
    let n = vertices.len();
    for i in 0..n {
        let a = vertices[i];
        let b = vertices[(i + 1) % n];
        nearest = nearest.min(point_segment_distance(p, a, b));
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x_cross = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x_cross {
                inside = !inside;
            }
        }
    }
    if inside { -nearest } else { nearest }
}

fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let ap = [p[0] - a[0], p[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if len2 > 0.0 {
        ((ap[0] * ab[0] + ap[1] * ab[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (ap[0] - t * ab[0]).hypot(ap[1] - t * ab[1])
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_4;

    #[test]
    fn box_signed_distance_inside_border_outside() {
        let b = OrientedBox::new([0.0, 0.0], [2.0, 1.0], 0.0);
        assert!((b.signed_distance([0.0, 0.0]) + 0.5).abs() < 1e-12);
        assert!(b.signed_distance([1.0, 0.0]).abs() < 1e-12);
        assert!((b.signed_distance([2.0, 0.0]) - 1.0).abs() < 1e-12);
        assert!((b.signed_distance([2.0, 1.5]) - 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn rotated_box_overlap_uses_the_box_axes() {
        // A unit square rotated 45°: its corner reaches x = 0.707, its AABB overlaps the square
        // [0.6, 0.6]–[0.7, 0.7], the box itself does not.
        let b = OrientedBox::new([0.0, 0.0], [1.0, 1.0], FRAC_PI_4);
        assert!(b.overlaps_aabb([0.6, -0.05], [0.7, 0.05]));
        assert!(!b.overlaps_aabb([0.6, 0.6], [0.7, 0.7]));
        assert!(b.overlaps_aabb([-0.1, -0.1], [0.1, 0.1]));
    }

    #[test]
    fn segment_becomes_a_box_along_it() {
        let wall = Wall2d::Segment {
            from: [0.0, 0.0],
            to: [0.0, 4.0],
            thickness: 0.2,
        };
        let b = wall.oriented_box();
        assert!((b.center[1] - 2.0).abs() < 1e-12);
        assert!(b.signed_distance([0.0, 2.0]) < 0.0);
        assert!((b.signed_distance([1.1, 2.0]) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn polygon_signed_distance_matches_a_square() {
        let square = Shape::Polygon {
            vertices: vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]],
        };
        let rectangle = Shape::Rectangle {
            min: [0.0, 0.0],
            max: [2.0, 2.0],
        };
        for p in [[1.0, 1.0], [0.5, 1.5], [3.0, 1.0], [-1.0, -1.0]] {
            assert!(
                (square.signed_distance(p) - rectangle.signed_distance(p)).abs() < 1e-12,
                "at {p:?}"
            );
        }
    }

    #[test]
    fn points_outside_a_shapes_aabb_are_outside_the_shape() {
        let shapes = [
            Shape::Circle {
                center: [1.0, -2.0],
                radius: 0.5,
            },
            Shape::Rectangle {
                min: [0.0, 0.0],
                max: [2.0, 1.0],
            },
            Shape::OrientedRectangle {
                center: [0.0, 0.0],
                size: [2.0, 1.0],
                angle: 0.3,
            },
            Shape::Polygon {
                vertices: vec![[0.0, 0.0], [3.0, 0.5], [1.0, 2.0]],
            },
        ];
        for shape in &shapes {
            let b = shape.aabb();
            assert!(b.is_valid(), "{shape:?}");
            let [w, h] = b.size();
            // Just outside each side, and each corner, the signed distance is positive.
            for (fx, fy) in [
                (-0.01, 0.5),
                (1.01, 0.5),
                (0.5, -0.01),
                (0.5, 1.01),
                (1.01, 1.01),
            ] {
                let p = [b.min[0] + fx * w, b.min[1] + fy * h];
                assert!(shape.signed_distance(p) > 0.0, "{shape:?} at {p:?}");
            }
            // The rectangle is tight: its centre lines touch the shape.
            let c = [(b.min[0] + b.max[0]) / 2.0, (b.min[1] + b.max[1]) / 2.0];
            assert!(
                shape.signed_distance([b.min[0], c[1]]) < w * 0.5,
                "{shape:?}"
            );
        }
        let circle = shapes[0].aabb();
        assert_eq!(circle, Bounds2::new([0.5, -2.5], [1.5, -1.5]));
    }

    #[test]
    fn validation_names_the_problem() {
        let polygon = Shape::Polygon {
            vertices: vec![[0.0, 0.0], [1.0, 0.0]],
        };
        assert!(polygon.validate().unwrap_err().contains("3 vertices"));
        let circle = Shape::Circle {
            center: [0.0, f64::NAN],
            radius: 1.0,
        };
        assert!(circle.validate().unwrap_err().contains("non-finite"));
        let wall = Wall2d::Segment {
            from: [0.0, 0.0],
            to: [1.0, 0.0],
            thickness: -1.0,
        };
        assert!(wall.validate().unwrap_err().contains("negative"));
    }

    #[test]
    fn bounds_validity_and_union() {
        assert!(Bounds2::new([0.0, 0.0], [1.0, 1.0]).is_valid());
        assert!(!Bounds2::new([0.0, 0.0], [0.0, 1.0]).is_valid());
        assert!(!Bounds2::new([0.0, f64::NAN], [1.0, 1.0]).is_valid());
        let u = Bounds2::new([0.0, 0.0], [1.0, 1.0]).union(&Bounds2::new([-1.0, 0.5], [0.5, 3.0]));
        assert_eq!(u, Bounds2::new([-1.0, 0.0], [1.0, 3.0]));
    }
}
