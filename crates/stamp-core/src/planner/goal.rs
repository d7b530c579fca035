//! The goal set of every planner: the target vertex's Q(v), reached by moving only the edge's
//! groups.

use crate::region::{GroupLayout, TaskRegion};
use motion::GoalRegion;
use rand::Rng;
use std::sync::Arc;

/// The goal set of one TMM edge: Q(v_j) with the groups outside Space(e) held at the start.
pub struct EdgeGoal {
    region: TaskRegion,
    layouts: Arc<Vec<GroupLayout>>,
    moving_groups: Vec<usize>,
}

impl EdgeGoal {
    /// Q(v) reached by moving the groups `moving_groups` (indices into `layouts`); the others are
    /// held at the start state.
    pub fn new(
        region: TaskRegion,
        layouts: Arc<Vec<GroupLayout>>,
        moving_groups: Vec<usize>,
    ) -> Self {
        Self {
            region,
            layouts,
            moving_groups,
        }
    }
}

impl GoalRegion for EdgeGoal {
    fn is_satisfied(&self, full_state: &[f64]) -> bool {
        self.region.contains(&self.layouts, full_state)
    }

    fn sample(&self, rng: &mut dyn Rng, full_state_out: &mut [f64]) -> bool {
        self.region
            .sample_into(&self.layouts, &self.moving_groups, rng, full_state_out)
    }
}
