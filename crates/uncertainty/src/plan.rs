//! The probability of feasibility of a motion plan and of a whole solution.

use crate::error::{PlanProbabilityError, SolutionProbabilityError};
use crate::map::{FeasibilityMap, Lookup, MAX_CELL_DISTANCE};
use crate::probability::Probability;

/// How close (in cells) a point must be to a grid line to count as on it.
const ON_LINE: f64 = 1e-9;

/// The probability of feasibility of a plan: the darkest value its ground-plane projection
/// touches (paper, Section IV-A).
///
/// `base_xy` are the base positions of the plan's states in order; a single state (an arm-only
/// plan, whose base stays put) gives the value at that point. Every segment between consecutive
/// states is followed exactly, not sampled:
///
/// * [`Lookup::Nearest`]: the result is the minimum over every cell the segment touches, cells
///   being closed squares (a supercover: a segment through a cell corner touches all four cells,
///   one along a cell border touches both sides, and a point on the map's border touches the
///   outside). Cells beyond the map take the outside value.
/// * [`Lookup::Bilinear`]: the interpolant along a segment is piecewise quadratic, with pieces
///   split where the segment crosses a line through cell centres or the map border; the result is
///   its exact minimum (ends, midpoints and interior vertices of every piece).
///
/// Cost is linear in the number of cells crossed inside the map; the walk stops early once the
/// range minimum is reached.
pub fn plan_probability(
    map: &FeasibilityMap,
    base_xy: impl IntoIterator<Item = [f64; 2]>,
) -> Result<Probability, PlanProbabilityError> {
    let grid = map.grid();
    let floor = map.range().min();
    let mut walker = Walker {
        map,
        breaks: Vec::new(),
    };
    let mut darkest: Option<Probability> = None;
    let mut previous: Option<[f64; 2]> = None;
    for (index, position) in base_xy.into_iter().enumerate() {
        if !(position[0].is_finite() && position[1].is_finite()) {
            return Err(PlanProbabilityError::NonFiniteState { index, position });
        }
        let cell = grid.to_cell_coordinates(position[0], position[1]);
        // Beyond this the cell indices of the walk below would overflow.
        if !cell.iter().all(|c| c.abs() <= MAX_CELL_DISTANCE) {
            return Err(PlanProbabilityError::FarFromMap { index, position });
        }
        if darkest == Some(floor) {
            // Nothing can be darker; keep validating the remaining states.
            continue;
        }
        let value = match previous {
            None => walker.at_point(cell),
            Some(start) => walker.segment_minimum(start, cell),
        };
        darkest = Some(darkest.map_or(value, |d| d.min(value)));
        previous = Some(cell);
    }
    darkest.ok_or(PlanProbabilityError::EmptyPlan)
}

impl FeasibilityMap {
    /// [`plan_probability`] on this map.
    pub fn plan_probability(
        &self,
        base_xy: impl IntoIterator<Item = [f64; 2]>,
    ) -> Result<Probability, PlanProbabilityError> {
        plan_probability(self, base_xy)
    }
}

/// Walks segments in continuous cell coordinates, reusing its breakpoint buffer.
struct Walker<'m> {
    map: &'m FeasibilityMap,
    breaks: Vec<f64>,
}

impl Walker<'_> {
    /// The value a single point touches under the map's lookup.
    fn at_point(&self, c: [f64; 2]) -> Probability {
        match self.map.lookup() {
            Lookup::Nearest => self.darkest_closed_cell(c),
            Lookup::Bilinear => self.map.value_at_cell_coordinates(c[0], c[1]),
        }
    }

    /// The darkest of the cells whose closed square contains `c`.
    fn darkest_closed_cell(&self, c: [f64; 2]) -> Probability {
        let columns = closed_cell_span(c[0]);
        let rows = closed_cell_span(c[1]);
        if columns.0 == columns.1 && rows.0 == rows.1 {
            return self.map.cell_or_outside(columns.0, rows.0);
        }
        let mut darkest = Probability::ONE;
        for column in columns.0..=columns.1 {
            for row in rows.0..=rows.1 {
                darkest = darkest.min(self.map.cell_or_outside(column, row));
            }
        }
        darkest
    }

    /// Exact minimum along the segment `a → b` (cell coordinates).
    fn segment_minimum(&mut self, a: [f64; 2], b: [f64; 2]) -> Probability {
        let grid = self.map.grid();
        let lookup = self.map.lookup();
        // Cell borders for nearest lookup, centre lines plus the map border for bilinear.
        let offsets: &[f64] = match lookup {
            Lookup::Nearest => &[0.0],
            Lookup::Bilinear => &[0.5, 0.0],
        };
        self.breaks.clear();
        self.breaks.push(0.0);
        for axis in 0..2 {
            let cells = if axis == 0 {
                grid.width()
            } else {
                grid.height()
            };
            let (from, to) = (a[axis], b[axis]);
            let delta = to - from;
            if delta.abs() <= f64::EPSILON {
                continue;
            }
            let (lo, hi) = (from.min(to), from.max(to));
            for &offset in offsets {
                // Only lines inside the map matter: beyond it every cell is decided by the
                // outside value, which the piece midpoints sample.
                let first = (floor_to_i64(lo - offset) + 1).max(0);
                let last = floor_to_i64(hi - offset).min(cells as i64);
                for line in first..=last {
                    let t = (line as f64 + offset - from) / delta;
                    if t > 0.0 && t < 1.0 {
                        self.breaks.push(t);
                    }
                }
            }
        }
        if self.breaks.len() > 2 {
            sort_breaks(&mut self.breaks);
            self.breaks.dedup();
        }
        self.breaks.push(1.0);

        let at = |t: f64| [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
        let floor = self.map.range().min();
        let mut darkest = self.at_point(a);
        for window in self.breaks.windows(2) {
            if darkest == floor {
                break;
            }
            let (t0, t1) = (window[0], window[1]);
            let tm = 0.5 * (t0 + t1);
            match lookup {
                Lookup::Nearest => {
                    darkest = darkest
                        .min(self.darkest_closed_cell(at(tm)))
                        .min(self.darkest_closed_cell(at(t1)));
                }
                Lookup::Bilinear => {
                    let value = |t: f64| {
                        let p = at(t);
                        self.map.value_at_cell_coordinates(p[0], p[1]).get()
                    };
                    let (v0, vm, v1) = (value(t0), value(tm), value(t1));
                    let mut low = v0.min(vm).min(v1);
                    // Within a piece the interpolant is a parabola through (−1, v0), (0, vm),
                    // (1, v1); a convex one may dip below all three.
                    let curvature = v0 - 2.0 * vm + v1;
                    if curvature > 0.0 {
                        let s = (v0 - v1) / (2.0 * curvature);
                        if s.abs() < 1.0 {
                            low = low.min(value(tm + s * 0.5 * (t1 - t0)));
                        }
                    }
                    darkest = darkest.min(Probability::saturating(low));
                }
            }
        }
        darkest
    }
}

/// Sorts breakpoints (finite, in [0, 1]); short segments have a handful, where insertion sort
/// beats the general sort.
fn sort_breaks(breaks: &mut [f64]) {
    if breaks.len() > 16 {
        breaks.sort_unstable_by(f64::total_cmp);
        return;
    }
    for i in 1..breaks.len() {
        let mut j = i;
        while j > 0 && breaks[j - 1] > breaks[j] {
            breaks.swap(j - 1, j);
            j -= 1;
        }
    }
}

/// The cell indices whose closed interval `[i, i+1]` contains coordinate `c`.
fn closed_cell_span(c: f64) -> (i64, i64) {
    let line = floor_to_i64(c + 0.5);
    if (c - line as f64).abs() <= ON_LINE {
        (line - 1, line)
    } else {
        let cell = floor_to_i64(c);
        (cell, cell)
    }
}

/// `c.floor() as i64` without a libm call (x86-64 baseline has no rounding instruction);
/// saturates far outside the i64 range like `as` does.
pub(crate) fn floor_to_i64(c: f64) -> i64 {
    let truncated = c as i64;
    if (truncated as f64) > c {
        truncated - 1
    } else {
        truncated
    }
}

/// The probability of feasibility of a solution made of motion plans `(Prob(u), Length(u))`:
/// `Σ Prob(u)·Length(u) / Σ Length(u)` (paper, Section IV-A).
///
/// Lengths must be finite and non-negative. If every plan has length 0 (a solution whose plans
/// all stand still) the mean is undefined and [`SolutionProbabilityError::ZeroTotalLength`] is
/// returned; arm-only plans have non-zero joint-space length, so this only happens when nothing
/// moves at all, and the caller chooses what that means.
pub fn solution_probability(
    plans: &[(Probability, f64)],
) -> Result<Probability, SolutionProbabilityError> {
    if plans.is_empty() {
        return Err(SolutionProbabilityError::NoPlans);
    }
    let mut weighted = 0.0;
    let mut total = 0.0;
    for (index, &(probability, length)) in plans.iter().enumerate() {
        if !(length.is_finite() && length >= 0.0) {
            return Err(SolutionProbabilityError::InvalidLength { index, length });
        }
        weighted += probability.get() * length;
        total += length;
    }
    if total <= 0.0 || !total.is_finite() {
        return Err(SolutionProbabilityError::ZeroTotalLength { plans: plans.len() });
    }
    Ok(Probability::saturating(weighted / total))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::{Grid, OutsideValue};
    use crate::probability::ValueRange;

    /// 4 × 4 unit cells, all 1.0 except cell (1, 2) at 0.2.
    fn map_with_dark_cell(lookup: Lookup) -> FeasibilityMap {
        let grid = Grid::new([0.0, 0.0], 1.0, 4, 4).expect("valid");
        let mut values = vec![1.0; 16];
        values[grid.index(1, 2)] = 0.2;
        FeasibilityMap::new(grid, values, ValueRange::PAPER)
            .expect("valid")
            .with_lookup(lookup)
    }

    fn p(v: f64) -> Probability {
        Probability::new(v).expect("valid probability")
    }

    #[test]
    fn states_too_far_from_the_map_are_errors() {
        let map = map_with_dark_cell(Lookup::Nearest);
        let far = [1.5, 1e300];
        assert_eq!(
            plan_probability(&map, [[0.5, 0.5], far]),
            Err(PlanProbabilityError::FarFromMap {
                index: 1,
                position: far
            })
        );
        // Far outside but within reach: the outside value.
        assert_eq!(plan_probability(&map, [[0.5, 0.5], [1e9, 0.5]]), Ok(p(0.1)));
    }

    #[test]
    fn single_point_is_the_value_there() {
        let map = map_with_dark_cell(Lookup::Nearest);
        assert_eq!(plan_probability(&map, [[1.5, 2.5]]), Ok(p(0.2)));
        assert_eq!(plan_probability(&map, [[3.5, 0.5]]), Ok(p(1.0)));
    }

    #[test]
    fn segment_through_a_dark_cell_sees_it_between_waypoints() {
        let map = map_with_dark_cell(Lookup::Nearest);
        assert_eq!(plan_probability(&map, [[0.5, 2.5], [3.5, 2.5]]), Ok(p(0.2)));
        assert_eq!(plan_probability(&map, [[0.5, 0.5], [3.5, 0.5]]), Ok(p(1.0)));
    }

    #[test]
    fn corner_touch_counts_as_touching() {
        let map = map_with_dark_cell(Lookup::Nearest);
        // The dark cell spans [1, 2] × [2, 3]; this segment ends on its lower-right corner.
        assert_eq!(plan_probability(&map, [[3.5, 0.5], [2.0, 2.0]]), Ok(p(0.2)));
        assert_eq!(plan_probability(&map, [[3.5, 0.5], [2.5, 1.5]]), Ok(p(1.0)));
    }

    #[test]
    fn leaving_the_map_sees_the_outside_value() {
        let map = map_with_dark_cell(Lookup::Nearest);
        assert_eq!(
            plan_probability(&map, [[0.5, 0.5], [-3.0, 0.5]]),
            Ok(p(0.1))
        );
        let lenient = map.with_outside(OutsideValue::Value(p(0.9)));
        assert_eq!(
            plan_probability(&lenient, [[3.5, 0.5], [8.0, 0.5]]),
            Ok(p(0.9))
        );
    }

    #[test]
    fn bilinear_finds_the_dark_centre_between_waypoints() {
        let map = map_with_dark_cell(Lookup::Bilinear);
        let value = plan_probability(&map, [[0.6, 2.5], [3.5, 2.5]]).expect("valid");
        assert!((value.get() - 0.2).abs() < 1e-12, "got {value}");
        // Passing a quarter cell above the dark centre: interpolated, not the dark value.
        let value = plan_probability(&map, [[0.6, 2.75], [3.5, 2.75]]).expect("valid");
        assert!((value.get() - 0.4).abs() < 1e-12, "got {value}");
    }

    #[test]
    fn bad_plans_are_errors() {
        let map = map_with_dark_cell(Lookup::Nearest);
        assert_eq!(
            plan_probability(&map, std::iter::empty()),
            Err(PlanProbabilityError::EmptyPlan)
        );
        assert!(matches!(
            plan_probability(&map, [[0.5, 0.5], [1.5, 2.5], [f64::NAN, 0.0]]),
            Err(PlanProbabilityError::NonFiniteState { index: 2, .. })
        ));
    }

    #[test]
    fn breakpoints_sort_short_and_long() {
        let mut short = vec![0.0, 0.7, 0.2, 0.5];
        sort_breaks(&mut short);
        assert_eq!(short, [0.0, 0.2, 0.5, 0.7]);
        let mut long: Vec<f64> = (0..40).map(|i| f64::from((i * 17) % 40) / 40.0).collect();
        sort_breaks(&mut long);
        assert!(long.windows(2).all(|w| w[0] <= w[1]));
    }

    #[test]
    fn fast_floor_matches_floor() {
        for c in [
            -2.5,
            -2.0,
            -1e-12,
            0.0,
            1e-12,
            0.5,
            1.0,
            3.999_999,
            1e15 + 0.5,
        ] {
            assert_eq!(floor_to_i64(c), c.floor() as i64, "at {c}");
        }
    }

    #[test]
    fn solution_probability_is_length_weighted() {
        let value = solution_probability(&[(p(1.0), 3.0), (p(0.2), 1.0)]).expect("valid");
        assert!((value.get() - 0.8).abs() < 1e-12);
        assert_eq!(
            solution_probability(&[]),
            Err(SolutionProbabilityError::NoPlans)
        );
        assert_eq!(
            solution_probability(&[(p(0.5), 0.0), (p(0.7), 0.0)]),
            Err(SolutionProbabilityError::ZeroTotalLength { plans: 2 })
        );
        assert!(matches!(
            solution_probability(&[(p(0.5), 1.0), (p(0.7), -1.0)]),
            Err(SolutionProbabilityError::InvalidLength { index: 1, .. })
        ));
        assert!(solution_probability(&[(p(0.5), f64::NAN)]).is_err());
    }
}
