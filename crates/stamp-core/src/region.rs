//! Q(v): the set of robot states a task vertex stands for, as constraints on joint groups.
//!
//! A vertex constrains some planning groups: the base to a region of the ground plane (with the
//! heading free or within an interval), any other group to a joint configuration within a
//! tolerance. Unconstrained groups may take any value. Q(v) can be tested and sampled; for a TMM
//! edge that moves only some groups, [`TaskRegion::reachable_from`] says whether the goal set
//! Q(v) ∩ {fixed groups keep their start values} is non-empty.

use rand::RngExt;
use std::f64::consts::PI;

/// A polygon or rectangle of the ground plane.
#[derive(Debug, Clone, PartialEq)]
pub enum RegionShape {
    /// Axis-aligned rectangle.
    Rectangle {
        /// Lower-left corner.
        min: [f64; 2],
        /// Upper-right corner.
        max: [f64; 2],
    },
    /// Simple polygon, vertices in order (either orientation).
    Polygon(Vec<[f64; 2]>),
}

impl RegionShape {
    /// Whether (x, y) lies inside (boundary included).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        match self {
            Self::Rectangle { min, max } => {
                p[0] >= min[0] && p[0] <= max[0] && p[1] >= min[1] && p[1] <= max[1]
            }
            Self::Polygon(vertices) => point_in_polygon(vertices, p),
        }
    }

    /// The bounding rectangle.
    pub fn bounding_box(&self) -> ([f64; 2], [f64; 2]) {
        match self {
            Self::Rectangle { min, max } => (*min, *max),
            Self::Polygon(vertices) => {
                let mut min = [f64::INFINITY; 2];
                let mut max = [f64::NEG_INFINITY; 2];
                for v in vertices {
                    for k in 0..2 {
                        min[k] = min[k].min(v[k]);
                        max[k] = max[k].max(v[k]);
                    }
                }
                (min, max)
            }
        }
    }

    /// The outline, counter-clockwise from the lower-left for rectangles.
    pub fn outline(&self) -> Vec<[f64; 2]> {
        match self {
            Self::Rectangle { min, max } => {
                vec![*min, [max[0], min[1]], *max, [min[0], max[1]]]
            }
            Self::Polygon(vertices) => vertices.clone(),
        }
    }

    /// The centroid of the bounding box (used for labels).
    pub fn label_point(&self) -> [f64; 2] {
        let (min, max) = self.bounding_box();
        [(min[0] + max[0]) / 2.0, (min[1] + max[1]) / 2.0]
    }
}

fn point_in_polygon(vertices: &[[f64; 2]], p: [f64; 2]) -> bool {
    // Even-odd rule, with points on an edge counted inside.
    let n = vertices.len();
    let mut inside = false;
    for i in 0..n {
        let a = vertices[i];
        let b = vertices[(i + 1) % n];
        let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        let within_x = p[0] >= a[0].min(b[0]) - 1e-12 && p[0] <= a[0].max(b[0]) + 1e-12;
        let within_y = p[1] >= a[1].min(b[1]) - 1e-12 && p[1] <= a[1].max(b[1]) + 1e-12;
        if cross.abs() < 1e-12 && within_x && within_y {
            return true;
        }
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// The base's part of Q(v): a ground region and optionally a heading interval.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseRegion {
    /// Where (x, y) must lie.
    pub shape: RegionShape,
    /// Heading interval [lo, hi] in radians (lo ≤ hi, within 2π); `None` = any heading.
    pub theta: Option<[f64; 2]>,
}

/// A joint group's part of Q(v): a configuration and a per-joint tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct JointTarget {
    /// The named pose this target came from, if any (for display).
    pub label: Option<String>,
    /// Target value per group variable, in group order.
    pub values: Vec<f64>,
    /// Allowed deviation per joint, radians or metres.
    pub tolerance: f64,
}

/// One planning group's constraint in a task vertex.
#[derive(Debug, Clone, PartialEq)]
pub enum GroupConstraint {
    /// The base must stand in a region.
    Base(BaseRegion),
    /// The group's joints must be near a configuration.
    Joints(JointTarget),
}

/// The layout of a planning group inside the full state: which variables, which wrap, bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupLayout {
    /// Group name.
    pub name: String,
    /// Full-state indices, in group order.
    pub variables: Vec<usize>,
    /// Per variable: whether it is an angle that wraps.
    pub wraps: Vec<bool>,
    /// Per variable: sampling bounds (joint limits, the world's bounds for the base, [−π, π) for
    /// wrapping variables).
    pub bounds: Vec<[f64; 2]>,
    /// Whether this group is the planar base (x, y, θ).
    pub is_base: bool,
}

/// Q(v): one optional constraint per planning group (indexed like the group catalog).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TaskRegion {
    /// `constraints[g]` constrains planning group `g`; `None` leaves it free.
    pub constraints: Vec<Option<GroupConstraint>>,
}

/// The difference `a − b` of two angles, in (−π, π].
pub fn angle_difference(a: f64, b: f64) -> f64 {
    let mut d = (a - b) % (2.0 * PI);
    if d > PI {
        d -= 2.0 * PI;
    } else if d <= -PI {
        d += 2.0 * PI;
    }
    d
}

fn heading_within(theta: f64, interval: [f64; 2]) -> bool {
    // Measure from the interval's start, wrapped into [0, 2π).
    let offset = (theta - interval[0]).rem_euclid(2.0 * PI);
    let width = interval[1] - interval[0];
    offset <= width + 1e-9 || (2.0 * PI - offset) < 1e-9
}

impl TaskRegion {
    /// A region constraining nothing (the root vertex: its state is the initial state).
    pub fn unconstrained(groups: usize) -> Self {
        Self {
            constraints: vec![None; groups],
        }
    }

    /// Whether group `g` of `state` satisfies this region's constraint for it.
    pub fn group_satisfied(&self, g: usize, layout: &GroupLayout, state: &[f64]) -> bool {
        match self.constraints.get(g).and_then(Option::as_ref) {
            None => true,
            Some(GroupConstraint::Base(region)) => {
                let [ix, iy, it] = [
                    layout.variables[0],
                    layout.variables[1],
                    layout.variables[2],
                ];
                region.shape.contains([state[ix], state[iy]])
                    && region.theta.is_none_or(|t| heading_within(state[it], t))
            }
            Some(GroupConstraint::Joints(target)) => layout
                .variables
                .iter()
                .zip(&target.values)
                .zip(&layout.wraps)
                .all(|((&i, &v), &wraps)| {
                    let d = if wraps {
                        angle_difference(state[i], v)
                    } else {
                        state[i] - v
                    };
                    d.abs() <= target.tolerance + 1e-9
                }),
        }
    }

    /// Whether `state` lies in Q(v).
    pub fn contains(&self, layouts: &[GroupLayout], state: &[f64]) -> bool {
        (0..layouts.len()).all(|g| self.group_satisfied(g, &layouts[g], state))
    }

    /// The first group outside `moving` whose constraint `start` violates: if any, no plan that
    /// holds those groups fixed can end in Q(v).
    pub fn blocking_group(
        &self,
        layouts: &[GroupLayout],
        moving: &[usize],
        start: &[f64],
    ) -> Option<usize> {
        (0..layouts.len())
            .find(|g| !moving.contains(g) && !self.group_satisfied(*g, &layouts[*g], start))
    }

    /// Whether Q(v) ∩ {groups outside `moving` keep their `start` values} is non-empty.
    pub fn reachable_from(&self, layouts: &[GroupLayout], moving: &[usize], start: &[f64]) -> bool {
        self.blocking_group(layouts, moving, start).is_none()
    }

    /// Writes a sample of Q(v) into the `moving` groups of `state` (which arrives holding the
    /// start state). Unconstrained moving groups keep their start values: they need not move to
    /// reach the goal. Returns false when rejection sampling of a polygon failed.
    pub fn sample_into<R: rand::Rng + ?Sized>(
        &self,
        layouts: &[GroupLayout],
        moving: &[usize],
        rng: &mut R,
        state: &mut [f64],
    ) -> bool {
        for &g in moving {
            let layout = &layouts[g];
            match self.constraints.get(g).and_then(Option::as_ref) {
                None => {}
                Some(GroupConstraint::Base(region)) => {
                    let (min, max) = region.shape.bounding_box();
                    let mut found = false;
                    for _ in 0..64 {
                        let p = [
                            sample_interval(rng, min[0], max[0]),
                            sample_interval(rng, min[1], max[1]),
                        ];
                        if region.shape.contains(p) {
                            state[layout.variables[0]] = p[0];
                            state[layout.variables[1]] = p[1];
                            found = true;
                            break;
                        }
                    }
                    if !found {
                        return false;
                    }
                    let theta = match region.theta {
                        Some([lo, hi]) => sample_interval(rng, lo, hi),
                        None => sample_interval(rng, -PI, PI),
                    };
                    state[layout.variables[2]] = angle_difference(theta, 0.0);
                }
                Some(GroupConstraint::Joints(target)) => {
                    for (k, (&i, &v)) in layout.variables.iter().zip(&target.values).enumerate() {
                        let [lo, hi] = layout.bounds[k];
                        let mut x = v + sample_interval(rng, -target.tolerance, target.tolerance);
                        if layout.wraps[k] {
                            x = angle_difference(x, 0.0);
                        } else {
                            x = x.clamp(lo, hi);
                        }
                        state[i] = x;
                    }
                }
            }
        }
        true
    }
}

fn sample_interval<R: rand::Rng + ?Sized>(rng: &mut R, lo: f64, hi: f64) -> f64 {
    if hi > lo && (hi - lo).is_finite() {
        rng.random_range(lo..hi)
    } else if hi > lo {
        // An interval wider than f64's range (a huge tolerance): `lo..hi` refuses its width,
        // a convex combination does not.
        let u: f64 = rng.random();
        lo * (1.0 - u) + hi * u
    } else {
        lo
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn layouts() -> Vec<GroupLayout> {
        vec![
            GroupLayout {
                name: "base".into(),
                variables: vec![0, 1, 2],
                wraps: vec![false, false, true],
                bounds: vec![[0.0, 10.0], [0.0, 10.0], [-PI, PI]],
                is_base: true,
            },
            GroupLayout {
                name: "arm".into(),
                variables: vec![3, 4],
                wraps: vec![false, true],
                bounds: vec![[-1.0, 1.0], [-PI, PI]],
                is_base: false,
            },
        ]
    }

    fn region() -> TaskRegion {
        TaskRegion {
            constraints: vec![
                Some(GroupConstraint::Base(BaseRegion {
                    shape: RegionShape::Rectangle {
                        min: [1.0, 1.0],
                        max: [2.0, 2.0],
                    },
                    theta: Some([3.0, 3.5]),
                })),
                Some(GroupConstraint::Joints(JointTarget {
                    label: None,
                    values: vec![0.5, PI - 0.01],
                    tolerance: 0.05,
                })),
            ],
        }
    }

    #[test]
    fn containment_respects_wrapping_and_heading_intervals() {
        let l = layouts();
        let r = region();
        // θ = 3.2 is inside [3.0, 3.5]; the wrapping joint at −π + 0.02 is 0.03 from π − 0.01.
        assert!(r.contains(&l, &[1.5, 1.5, 3.2, 0.52, -PI + 0.02]));
        // The same heading expressed as 3.2 − 2π.
        assert!(r.contains(&l, &[1.5, 1.5, 3.2 - 2.0 * PI, 0.52, -PI + 0.02]));
        assert!(!r.contains(&l, &[1.5, 1.5, 2.9, 0.52, -PI + 0.02]));
        assert!(!r.contains(&l, &[2.5, 1.5, 3.2, 0.52, -PI + 0.02]));
        assert!(!r.contains(&l, &[1.5, 1.5, 3.2, 0.6, -PI + 0.02]));
    }

    #[test]
    fn blocked_when_a_fixed_group_violates_its_constraint() {
        let l = layouts();
        let r = region();
        let start = [5.0, 5.0, 0.0, 0.5, PI - 0.01];
        // Moving only the arm cannot bring the base into the region.
        assert_eq!(r.blocking_group(&l, &[1], &start), Some(0));
        assert!(r.reachable_from(&l, &[0], &start));
        assert!(r.reachable_from(&l, &[0, 1], &start));
    }

    #[test]
    fn samples_lie_in_the_region_and_keep_fixed_groups() {
        let l = layouts();
        let r = region();
        let start = [5.0, 5.0, 0.0, 0.5, PI - 0.01];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..200 {
            let mut s = start;
            assert!(r.sample_into(&l, &[0], &mut rng, &mut s));
            assert!(r.contains(&l, &s));
            assert_eq!(&s[3..], &start[3..]);
        }
    }

    #[test]
    fn polygon_membership() {
        let tri = RegionShape::Polygon(vec![[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]]);
        assert!(tri.contains([1.0, 1.0]));
        assert!(tri.contains([2.0, 2.0])); // on the hypotenuse
        assert!(!tri.contains([3.0, 3.0]));
    }
}
