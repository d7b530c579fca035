//! What is known about planning one edge from one start state: its planner, paused between
//! slices, and the plan once found; or that the edge is infeasible from there. Plans chain only
//! from exactly the state they start at, so start states are keyed bit for bit.

use super::Run;
use super::goal::EdgeGoal;
use super::validity::RobotValidity;
use motion::RrtConnect;
use motion::space::CompoundSpace;
use tmm_graph::EdgeId;

/// The planner of one (edge, start state).
pub(super) type EdgePlanner = RrtConnect<CompoundSpace, RobotValidity, EdgeGoal>;

/// A plan recorded for one (edge, start state).
#[derive(Debug, Clone)]
pub(super) struct RecordedPlan {
    pub(super) states: Vec<Vec<f64>>,
    pub(super) probability: f64,
    pub(super) length: f64,
}

/// What is known about planning one edge from one start state.
pub(super) enum Attempt {
    /// The goal set is empty from this start: this group (an index into the layouts) is held
    /// by the edge's option and violates the target's constraint.
    Infeasible(usize),
    /// A planner, paused between slices, and its plan once found.
    Planning(Box<EdgePlanner>, Option<RecordedPlan>),
}

/// Bit-exact key of a start state: plans chain only from exactly the state they start at.
pub(super) type StateKey = Vec<u64>;

/// An edge and the start state it is planned from.
pub(super) type AttemptKey = (EdgeId, StateKey);

/// A motion plan: full states, in order.
pub(super) type Path = Vec<Vec<f64>>;

/// The bit-exact key of `state`.
pub(super) fn state_key(state: &[f64]) -> StateKey {
    state.iter().map(|v| v.to_bits()).collect()
}

impl Run<'_> {
    /// The plan recorded for `edge` from exactly `start`, if any.
    pub(super) fn plan_of(&self, edge: EdgeId, start: &[f64]) -> Option<&RecordedPlan> {
        match self.attempts.get(&(edge, state_key(start))) {
            Some(Attempt::Planning(_, plan)) => plan.as_ref(),
            _ => None,
        }
    }
}
