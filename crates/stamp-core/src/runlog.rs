//! The run log: what Algorithm 1 did, slice by slice, as data (for replaying a run).
//!
//! A run records it only when asked (`RunOverrides::record_slices`); otherwise nothing of it is
//! computed. Each [`SliceRecord`] is one call of TMM-MotionPlan: the proposal it served, the TMM
//! edge it planned, what came of it, and what the selector read the proposal from. Everything
//! serialises (serde), so the log can be embedded as JSON.

use serde::Serialize;

/// One TMM edge named as a reader sees it: its task vertices and its planning option.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize)]
pub struct EdgeName {
    /// Task vertex the edge leaves.
    pub from: String,
    /// Task vertex the edge enters.
    pub to: String,
    /// The planning option, its joint groups joined by `+` (e.g. `base+left_arm`).
    pub option: String,
}

impl std::fmt::Display for EdgeName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} -> {} [{}]", self.from, self.to, self.option)
    }
}

/// Why a slice ended without a plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NoPlanReason {
    /// The planner searched for the whole slice and connected no start to a goal.
    Searching,
    /// The goal sampler found no valid state in the target's Q(v) during the slice.
    GoalSampling,
    /// A plan was found but failed the final check at the validation resolution; the edge
    /// gets a fresh planner from this start.
    RejectedAtValidation,
}

impl NoPlanReason {
    /// A short phrase for text output.
    pub fn phrase(self) -> &'static str {
        match self {
            NoPlanReason::Searching => "no path yet",
            NoPlanReason::GoalSampling => "no valid goal state sampled",
            NoPlanReason::RejectedAtValidation => "plan rejected at the validation resolution",
        }
    }
}

/// What came of one call of TMM-MotionPlan.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SliceOutcome {
    /// A plan was found and recorded.
    Plan {
        /// Its probability of feasibility.
        probability: f64,
        /// Its length in its space's metric.
        length: f64,
        /// The base pose `[x, y, theta]` at each of its states.
        base_path: Vec<[f64; 3]>,
        /// Its full robot states, in the robot's state order.
        states: Vec<Vec<f64>>,
    },
    /// The slice was spent without a plan.
    NoPlan {
        /// Why.
        reason: NoPlanReason,
    },
    /// The edge's goal set is empty from the start state; no time was spent.
    Infeasible {
        /// The joint group whose target cannot be met while it is held.
        group: String,
        /// Why, in words (e.g. `right_arm target unreachable without moving right_arm`).
        reason: String,
    },
}

/// One task vertex as an MDP selector valued it at a selection.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VertexValue {
    /// The task vertex.
    pub vertex: String,
    /// V(s) of its MDP state.
    pub value: f64,
    /// The option the policy chooses there (`None` at a goal or a dead end).
    pub action: Option<String>,
}

/// The cheapest option of one task edge under the Dijkstra costs at a selection.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskEdgeCost {
    /// Task vertex the edge leaves.
    pub from: String,
    /// Task vertex the edge enters.
    pub to: String,
    /// Its cheapest option.
    pub option: String,
    /// That option's cost (`None`: no option of the pair has a cost).
    pub cost: Option<f64>,
}

/// What a selector read its proposal from.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SelectorView {
    /// An MDP selector: per task vertex, V(s) and the chosen action.
    Mdp {
        /// Which MDP proposed: `paper` or `fail-dominant` (the `mdp` selector's stall guard).
        mdp: String,
        /// Per task vertex, in declaration order.
        vertices: Vec<VertexValue>,
    },
    /// The Dijkstra selector: per task edge, its cheapest option's cost.
    Dijkstra {
        /// Per task edge, in declaration order.
        edges: Vec<TaskEdgeCost>,
    },
}

/// One call of TMM-MotionPlan in a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SliceRecord {
    /// Position in the log, from 0.
    pub index: usize,
    /// Planner slices run so far, this one included (an infeasible mark runs none).
    pub slice: u64,
    /// The selection (call of SelectPossibleTaskPath, from 1) this call served.
    pub selection: u64,
    /// The proposed task path P, root to goal.
    pub proposal: Vec<EdgeName>,
    /// The TMM edge planned.
    pub edge: EdgeName,
    /// Whether this is SelectEdge's retry with another option after the first call failed.
    pub retry: bool,
    /// What came of it.
    pub outcome: SliceOutcome,
    /// Budget charged by this call (seconds, or nominal Δt in iteration mode).
    pub spent: f64,
    /// Budget charged to this TMM edge so far, from every start state, this call included.
    pub edge_time: f64,
    /// Slices run on this TMM edge so far, from every start state, this call included.
    pub edge_attempts: u64,
    /// Budget charged to the run so far.
    pub run_time: f64,
    /// What the selector read P from (`None` for a selector that shows nothing).
    pub selector: Option<SelectorView>,
}
