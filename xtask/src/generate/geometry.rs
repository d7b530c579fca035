//! Ground-plane shapes and the distances the clearance rules are checked with.
//!
//! Everything the generators place is axis-aligned (walls, boxes, base regions) or round
//! (cylinders), so exact distances stay short to write.

/// A point of the ground plane, in metres.
pub type Point = [f64; 2];

/// Rounds to whole centimetres, the precision every generated number is written with, so that
/// the clearances checked are those of the numbers in the file.
pub fn cm(x: f64) -> f64 {
    (x * 100.0).round() / 100.0
}

/// An axis-aligned rectangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Lower-left corner.
    pub min: Point,
    /// Upper-right corner.
    pub max: Point,
}

impl Rect {
    /// The rectangle of half-sizes `half` around `center`, corners rounded to centimetres.
    pub fn around(center: Point, half: [f64; 2]) -> Self {
        Self {
            min: [cm(center[0] - half[0]), cm(center[1] - half[1])],
            max: [cm(center[0] + half[0]), cm(center[1] + half[1])],
        }
    }

    /// The middle of the rectangle.
    pub fn center(&self) -> Point {
        [
            (self.min[0] + self.max[0]) / 2.0,
            (self.min[1] + self.max[1]) / 2.0,
        ]
    }

    /// Full sizes along x and y.
    pub fn size(&self) -> [f64; 2] {
        [self.max[0] - self.min[0], self.max[1] - self.min[1]]
    }

    /// Whether `p` lies inside or on the boundary.
    pub fn contains(&self, p: Point) -> bool {
        (self.min[0]..=self.max[0]).contains(&p[0]) && (self.min[1]..=self.max[1]).contains(&p[1])
    }

    /// Euclidean distance between the two rectangles (0 when they overlap).
    pub fn distance_to_rect(&self, other: &Rect) -> f64 {
        let dx = (other.min[0] - self.max[0])
            .max(self.min[0] - other.max[0])
            .max(0.0);
        let dy = (other.min[1] - self.max[1])
            .max(self.min[1] - other.max[1])
            .max(0.0);
        dx.hypot(dy)
    }

    /// Distance from the rectangle to a point (0 inside).
    pub fn distance_to_point(&self, p: Point) -> f64 {
        self.distance_to_rect(&Rect { min: p, max: p })
    }

    /// Distance from the rectangle to the segment `a`–`b` (0 when they meet).
    pub fn distance_to_segment(&self, a: Point, b: Point) -> f64 {
        if self.contains(a) || self.contains(b) {
            return 0.0;
        }
        let [x0, y0] = self.min;
        let [x1, y1] = self.max;
        let corners = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
        (0..4)
            .map(|i| segment_distance(a, b, corners[i], corners[(i + 1) % 4]))
            .fold(f64::INFINITY, f64::min)
    }
}

/// The ground-plane footprint of an obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Footprint {
    /// A box (or wall) standing on the floor.
    Rect(Rect),
    /// A vertical cylinder.
    Circle {
        /// Centre of the disc.
        center: Point,
        /// Radius of the disc.
        radius: f64,
    },
}

impl Footprint {
    /// Distance from the footprint to a rectangle (0 when they overlap).
    pub fn distance_to_rect(&self, rect: &Rect) -> f64 {
        match self {
            Footprint::Rect(r) => r.distance_to_rect(rect),
            Footprint::Circle { center, radius } => {
                (rect.distance_to_point(*center) - radius).max(0.0)
            }
        }
    }

    /// Distance from the footprint to the segment `a`–`b` (0 when they meet).
    pub fn distance_to_segment(&self, a: Point, b: Point) -> f64 {
        match self {
            Footprint::Rect(r) => r.distance_to_segment(a, b),
            Footprint::Circle { center, radius } => {
                (point_segment_distance(*center, a, b) - radius).max(0.0)
            }
        }
    }
}

fn sub(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1]]
}

fn cross(a: Point, b: Point) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Distance from `p` to the segment `a`–`b`.
pub fn point_segment_distance(p: Point, a: Point, b: Point) -> f64 {
    let ab = sub(b, a);
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * ab[0]).hypot(p[1] - a[1] - t * ab[1])
}

/// Whether the segments `a`–`b` and `c`–`d` cross properly (touching counts as crossing).
fn segments_cross(a: Point, b: Point, c: Point, d: Point) -> bool {
    let d1 = cross(sub(b, a), sub(c, a));
    let d2 = cross(sub(b, a), sub(d, a));
    let d3 = cross(sub(d, c), sub(a, c));
    let d4 = cross(sub(d, c), sub(b, c));
    d1 * d2 <= 0.0 && d3 * d4 <= 0.0 && (d1 != 0.0 || d2 != 0.0)
}

/// Distance between the segments `a`–`b` and `c`–`d`.
fn segment_distance(a: Point, b: Point, c: Point, d: Point) -> f64 {
    if segments_cross(a, b, c, d) {
        return 0.0;
    }
    point_segment_distance(a, c, d)
        .min(point_segment_distance(b, c, d))
        .min(point_segment_distance(c, a, b))
        .min(point_segment_distance(d, a, b))
}

#[cfg(test)]
mod tests {
    use super::*;

    const UNIT: Rect = Rect {
        min: [0.0, 0.0],
        max: [1.0, 1.0],
    };

    #[test]
    fn rectangle_distances() {
        let right = Rect {
            min: [4.0, 5.0],
            max: [5.0, 6.0],
        };
        assert_eq!(UNIT.distance_to_rect(&right), 5.0);
        assert_eq!(UNIT.distance_to_rect(&UNIT), 0.0);
        assert_eq!(UNIT.distance_to_point([0.5, 3.0]), 2.0);
    }

    #[test]
    fn segment_distances() {
        assert_eq!(UNIT.distance_to_segment([-1.0, 0.5], [2.0, 0.5]), 0.0);
        assert_eq!(UNIT.distance_to_segment([0.5, 0.5], [9.0, 9.0]), 0.0);
        assert_eq!(UNIT.distance_to_segment([3.0, -1.0], [3.0, 2.0]), 2.0);
        // Closest to the corner (1, 1) in the middle of the segment, on the line x + y = 5.
        let d = UNIT.distance_to_segment([2.0, 3.0], [3.0, 2.0]);
        assert!((d - 3.0 / 2.0f64.sqrt()).abs() < 1e-12, "{d}");
        let disc = Footprint::Circle {
            center: [5.0, 0.0],
            radius: 1.0,
        };
        assert_eq!(disc.distance_to_segment([0.0, 2.0], [10.0, 2.0]), 1.0);
        assert_eq!(disc.distance_to_rect(&UNIT), 3.0);
    }

    #[test]
    fn centimetres() {
        assert_eq!(cm(1.23456), 1.23);
        assert_eq!(Rect::around([1.0, 1.0], [0.333, 0.5]).min, [0.67, 0.5]);
    }
}
