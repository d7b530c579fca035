//! The paper's model: a plan is as feasible as the darkest value of the ground-plane map that
//! the robot's base passes over (segments between states included).

use super::{FeasibilityError, FeasibilityInputs, FeasibilityModel};
use crate::region::{GroupConstraint, TaskRegion};
use std::sync::Arc;
use uncertainty::{FeasibilityMap, OutsideValue, Probability};

/// The ground-plane map under the base's path. The base's x and y are the first two values of
/// a full state (the robot model's state layout puts the base's variables first).
#[derive(Debug, Clone)]
pub struct GroundMap {
    map: Arc<FeasibilityMap>,
    state_dim: usize,
}

impl GroundMap {
    /// The model of a problem's map.
    pub fn new(inputs: &FeasibilityInputs<'_>) -> Self {
        Self {
            map: inputs.map.clone(),
            state_dim: inputs.robot.state_dim(),
        }
    }
}

impl FeasibilityModel for GroundMap {
    fn plan_probability(&self, plan: &[Vec<f64>]) -> Result<Probability, FeasibilityError> {
        if let Some((index, state)) = plan
            .iter()
            .enumerate()
            .find(|(_, s)| s.len() < self.state_dim.max(2))
        {
            return Err(FeasibilityError::StateLength {
                index,
                found: state.len(),
                expected: self.state_dim,
            });
        }
        let base_xy = plan.iter().map(|s| [s[0], s[1]]);
        Ok(uncertainty::plan_probability(&self.map, base_xy)?)
    }

    /// The brightest value the map can give anywhere in the region's base area: the largest
    /// cell within one cell of its bounding box (both lookups read only cells that near), and
    /// the outside value where the box leaves the map. A region that leaves the base free
    /// bounds nothing.
    fn region_bound(&self, region: &TaskRegion) -> Probability {
        let Some(base) = region.constraints.iter().find_map(|c| match c {
            Some(GroupConstraint::Base(base)) => Some(base),
            _ => None,
        }) else {
            return Probability::ONE;
        };
        let (lo, hi) = base.shape.bounding_box();
        brightest_near(&self.map, lo, hi)
    }
}

/// The largest value `map` gives at any point of the box `lo`–`hi`.
fn brightest_near(map: &FeasibilityMap, lo: [f64; 2], hi: [f64; 2]) -> Probability {
    let [c0, r0] = map.grid().to_cell_coordinates(lo[0], lo[1]);
    let [c1, r1] = map.grid().to_cell_coordinates(hi[0], hi[1]);
    if ![c0, r0, c1, r1].iter().all(|v| v.is_finite()) {
        return Probability::ONE;
    }
    let (w, h) = (map.width() as f64, map.height() as f64);
    let leaves_map = c0 < 0.0 || r0 < 0.0 || c1 >= w || r1 >= h;
    let outside = match map.outside() {
        _ if !leaves_map => 0.0,
        OutsideValue::RangeMinimum => map.range().min().get(),
        // The border cells are among those read below.
        OutsideValue::NearestEdge => 0.0,
        OutsideValue::Value(v) => v.get(),
    };
    let clamp = |v: f64, n: f64| (v.floor() - 1.0).clamp(0.0, n - 1.0) as usize;
    let clamp_hi = |v: f64, n: f64| (v.floor() + 1.0).clamp(0.0, n - 1.0) as usize;
    let mut best = outside;
    for row in clamp(r0, h)..=clamp_hi(r1, h) {
        for column in clamp(c0, w)..=clamp_hi(c1, w) {
            if let Some(p) = map.cell(column, row) {
                best = best.max(p.get());
            }
        }
    }
    Probability::saturating(best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Problem;
    use std::path::Path;

    fn motivating() -> Problem {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/motivating/problem.toml");
        Problem::load(&path).expect("the motivating fixture loads")
    }

    #[test]
    fn a_plan_is_rated_by_the_map_under_its_base_path() {
        let problem = motivating();
        let model = GroundMap::new(&FeasibilityInputs {
            robot: &problem.robot,
            layouts: &problem.layouts,
            scene: &problem.scene,
            map: &problem.map,
        });
        let mut a = problem.initial_state.clone();
        let mut b = a.clone();
        (a[0], a[1], b[0], b[1]) = (0.5, 0.5, 4.0, 2.5);
        let plan = vec![a, b];
        let expected =
            uncertainty::plan_probability(&problem.map, [[0.5, 0.5], [4.0, 2.5]]).unwrap();
        assert_eq!(model.plan_probability(&plan), Ok(expected));
        // The problem's own model is this one.
        assert_eq!(problem.feasibility.plan_probability(&plan), Ok(expected));
    }

    #[test]
    fn plans_it_cannot_rate_are_errors() {
        let problem = motivating();
        let model = &problem.feasibility;
        assert_eq!(
            model.plan_probability(&[]),
            Err(FeasibilityError::Map(
                uncertainty::PlanProbabilityError::EmptyPlan
            ))
        );
        let mut state = problem.initial_state.clone();
        state[1] = f64::NAN;
        assert!(matches!(
            model.plan_probability(&[state]),
            Err(FeasibilityError::Map(
                uncertainty::PlanProbabilityError::NonFiniteState { index: 0, .. }
            ))
        ));
        let short = problem.initial_state[..2].to_vec();
        assert!(matches!(
            model.plan_probability(&[problem.initial_state.clone(), short]),
            Err(FeasibilityError::StateLength {
                index: 1,
                found: 2,
                ..
            })
        ));
    }

    /// A 10 × 10 map of 1 m cells, bright (1.0) except a dark (0.2) block of columns 0–4.
    fn half_dark(outside: OutsideValue) -> FeasibilityMap {
        let grid = uncertainty::Grid::new([0.0, 0.0], 1.0, 10, 10).unwrap();
        let values = (0..100)
            .map(|i| if i % 10 < 5 { 0.2 } else { 1.0 })
            .collect();
        FeasibilityMap::new(grid, values, uncertainty::ValueRange::PAPER)
            .unwrap()
            .with_outside(outside)
    }

    #[test]
    fn a_region_is_bounded_by_the_brightest_cell_it_can_reach() {
        let map = half_dark(OutsideValue::RangeMinimum);
        // Deep in the dark half: only dark cells are within one cell.
        assert_eq!(brightest_near(&map, [0.5, 2.0], [2.5, 4.0]).get(), 0.2);
        // One cell from the bright half: a lookup there may read a bright cell.
        assert_eq!(brightest_near(&map, [3.5, 2.0], [4.5, 4.0]).get(), 1.0);
        // Leaving the map adds the outside value: the range minimum bounds nothing more…
        assert_eq!(brightest_near(&map, [-3.0, 2.0], [1.0, 4.0]).get(), 0.2);
        // …a fixed outside value does.
        let lit = half_dark(OutsideValue::Value(Probability::new(0.7).unwrap()));
        assert_eq!(brightest_near(&lit, [-3.0, 2.0], [1.0, 4.0]).get(), 0.7);
        // Every point of the box reads at most the bound.
        for (x, y) in [(0.5, 2.0), (2.5, 4.0), (1.7, 3.3)] {
            assert!(map.value_at(x, y).get() <= brightest_near(&map, [0.5, 2.0], [2.5, 4.0]).get());
        }
    }
}
