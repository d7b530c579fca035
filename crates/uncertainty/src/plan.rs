//! The probability of feasibility of a motion plan and of a whole solution.

use crate::error::{PlanProbabilityError, SolutionProbabilityError};
use crate::map::{FeasibilityMap, Lookup};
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
    let floor = map.range().min();
    let mut darkest: Option<Probability> = None;
    let mut previous: Option<[f64; 2]> = None;
    for (index, position) in base_xy.into_iter().enumerate() {
        if !(position[0].is_finite() && position[1].is_finite()) {
            return Err(PlanProbabilityError::NonFiniteState { index, position });
        }
        if darkest == Some(floor) {
            // Nothing can be darker; keep validating the remaining states.
            continue;
        }
        let value = match previous {
            None => touched_at_point(map, position),
            Some(start) => segment_minimum(map, start, position),
        };
        darkest = Some(darkest.map_or(value, |d| d.min(value)));
        previous = Some(position);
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

/// The value a single point touches under the map's lookup.
fn touched_at_point(map: &FeasibilityMap, p: [f64; 2]) -> Probability {
    match map.lookup() {
        Lookup::Nearest => darkest_closed_cell(map, p),
        Lookup::Bilinear => map.value_at(p[0], p[1]),
    }
}

/// The darkest of the cells whose closed square contains `p`.
fn darkest_closed_cell(map: &FeasibilityMap, p: [f64; 2]) -> Probability {
    let [cx, cy] = map.grid().to_cell_coordinates(p[0], p[1]);
    let columns = closed_cell_span(cx);
    let rows = closed_cell_span(cy);
    let mut darkest = Probability::ONE;
    for column in columns.0..=columns.1 {
        for row in rows.0..=rows.1 {
            darkest = darkest.min(map.cell_or_outside(column, row));
        }
    }
    darkest
}

/// The cell indices whose closed interval `[i, i+1]` contains coordinate `c`.
fn closed_cell_span(c: f64) -> (i64, i64) {
    let nearest = c.round();
    if (c - nearest).abs() <= ON_LINE {
        let line = nearest as i64;
        (line - 1, line)
    } else {
        let cell = c.floor() as i64;
        (cell, cell)
    }
}

/// Exact minimum along the segment `a → b`.
fn segment_minimum(map: &FeasibilityMap, a: [f64; 2], b: [f64; 2]) -> Probability {
    let grid = map.grid();
    let ca = grid.to_cell_coordinates(a[0], a[1]);
    let cb = grid.to_cell_coordinates(b[0], b[1]);
    // Cell borders for nearest lookup, centre lines plus the map border for bilinear.
    let offsets: &[f64] = match map.lookup() {
        Lookup::Nearest => &[0.0],
        Lookup::Bilinear => &[0.5, 0.0],
    };
    let mut breaks = vec![0.0, 1.0];
    for axis in 0..2 {
        let cells = if axis == 0 {
            grid.width()
        } else {
            grid.height()
        };
        let (from, to) = (ca[axis], cb[axis]);
        let delta = to - from;
        if delta.abs() <= f64::EPSILON {
            continue;
        }
        let (lo, hi) = (from.min(to), from.max(to));
        for &offset in offsets {
            // Lines at integer + offset, only those inside the map matter: beyond it every cell
            // is decided by the outside value, which the piece midpoints sample.
            let first = (lo - offset).ceil().max(0.0);
            let last = (hi - offset).floor().min(cells as f64);
            let mut line = first;
            while line <= last {
                let t = (line + offset - from) / delta;
                if t > 0.0 && t < 1.0 {
                    breaks.push(t);
                }
                line += 1.0;
            }
        }
    }
    breaks.sort_unstable_by(f64::total_cmp);
    breaks.dedup();

    let at = |t: f64| [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
    let floor = map.range().min();
    let mut darkest = touched_at_point(map, at(0.0));
    for window in breaks.windows(2) {
        if darkest == floor {
            break;
        }
        let (t0, t1) = (window[0], window[1]);
        let tm = 0.5 * (t0 + t1);
        match map.lookup() {
            Lookup::Nearest => {
                darkest = darkest
                    .min(darkest_closed_cell(map, at(tm)))
                    .min(darkest_closed_cell(map, at(t1)));
            }
            Lookup::Bilinear => {
                let (p0, pm, p1) = (at(t0), at(tm), at(t1));
                let v0 = map.value_at(p0[0], p0[1]).get();
                let vm = map.value_at(pm[0], pm[1]).get();
                let v1 = map.value_at(p1[0], p1[1]).get();
                let mut low = v0.min(vm).min(v1);
                // Within a piece the interpolant is a parabola through (−1, v0), (0, vm), (1, v1).
                let curvature = v0 - 2.0 * vm + v1;
                if curvature > 0.0 {
                    let s = (v0 - v1) / (2.0 * curvature);
                    if s.abs() < 1.0 {
                        let pv = at(tm + s * 0.5 * (t1 - t0));
                        low = low.min(map.value_at(pv[0], pv[1]).get());
                    }
                }
                darkest = darkest.min(Probability::saturating(low));
            }
        }
    }
    darkest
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
