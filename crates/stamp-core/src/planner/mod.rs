//! Algorithm 1 (TMM-Computation) with resumable RRT-Connect planners per (edge, start state).
//!
//! ```text
//! while timeSpent < MaxT:
//!     P ← SelectPossibleTaskPath(G_M)              // Dijkstra or the MDP
//!     (edge, x) ← SelectEdgeFromPath(P)            // first edge of P without a plan from the
//!                                                  //   state reached along recorded plans
//!     sol ← TMM-MotionPlan(edge, x, Δt)            // resumes that edge's planner from x
//!     if sol = nil: sol ← TMM-MotionPlan(SelectEdge(edge), x, Δt)
//!     if sol ≠ nil: RecordSolution(sol)            // probability from the map
//!     if HaveSolution(G_M): return ExtractSolution(G_M)
//! ```
//!
//! HaveSolution(G_M) is true when the task path SelectPossibleTaskPath proposes for the current
//! G_M has a chain of recorded plans from the initial state; ExtractSolution returns that chain.
//! So the check happens with the next proposal, and a selector can decline a complete but
//! improbable chain: this is how, in the paper's Fig. 2, the MDP goes on to plan the detour after
//! the direct plan is found with probability 0.1, while Dijkstra proposes (and returns) the
//! solved direct edge.
//!
//! An edge whose goal set is empty from x (a group it does not move violates the target vertex's
//! constraint) is reported infeasible at once, without spending time. In the
//! deterministic budget mode every slice counts Δt nominal towards t in Eq. 1, the Dijkstra cost
//! and MaxT; measured times are reported as metrics only.
//!
//! So that no selector stalls where another completes (docs/stamp-core.md, "Task selection that
//! never stalls"): with [`RecordsMode::Chain`] (the default) each TMM edge shows the selectors
//! its record from the state where the chain of plans stands at its source, the walk along P
//! plans the first pair no plan crosses before exploring a better plan for one that is crossed,
//! and a run that accepted no proposal by MaxT returns the best complete chain it found; the
//! default MDP selector proposes with Fail dominant after [`STALL_PROPOSALS`] proposals in a row
//! without a plan. [`RecordsMode::Aggregate`] with [`SelectorKind::MdpPaper`] is the paper's
//! letter.
//!
//! One concept a file: the robot's validity checker (`validity`), the sphere fast path of its
//! motion checks (`sphere_check`) and an edge's goal set (`goal`), which the planners are made
//! of; what is known per (edge, start state)
//! (`attempt`) and which of it the TMM shows (`records`); preparing a run (`setup`) and its loop
//! (`algorithm`); the walk along a proposal (`walk`) and the complete chains of plans it finds
//! (`chains`); one call of TMM-MotionPlan (`slice`), RecordSolution's final check (`record`),
//! the tallies and run log of each call (`tally`); and the report of a finished run (`finish`).
//!
//! It names no selector and no feasibility model: selectors are built through
//! [`SelectorKind`]'s registry, and plans are rated by the problem's model.

mod algorithm;
mod attempt;
mod chains;
mod finish;
mod goal;
mod record;
mod records;
mod setup;
mod slice;
mod sphere_check;
mod tally;
mod validity;
mod walk;

pub use crate::options::option_subspace;
pub use crate::select::guarded::STALL_PROPOSALS;
pub use goal::EdgeGoal;
pub use sphere_check::{SphereCounts, SphereGeometry, SphereMotionCheck};
pub use validity::RobotValidity;

use crate::explain::StopReason;
use crate::problem::{BudgetMode, HaveSolution, Problem, RecordsMode};
use crate::region::{GroupLayout, TaskRegion};
use crate::report::{Metrics, RunReport, SelectorKind};
use crate::runlog::SliceRecord;
use crate::select::{self, TaskPathSelector};
use attempt::{Attempt, AttemptKey};
use motion::space::CompoundSpace;
use motion::{PlanError, Subspace};
use rand_chacha::ChaCha8Rng;
use records::RecordBook;
use std::collections::HashMap;
use std::sync::Arc;
use std::time::Duration;
use tally::EdgeTally;
use tmm_graph::{EdgeId, Tmm};

/// Why a run could not be carried out (never "no solution", which is a normal outcome).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Task-path selection failed.
    #[error(transparent)]
    Select(#[from] select::SelectError),
    /// The TMM rejected a record (a bug).
    #[error("recording planning results: {0}")]
    Record(#[from] tmm_graph::TmmError),
    /// A planner could not be set up.
    #[error("setting up the planner for {edge}: {source}")]
    Planner {
        /// The edge.
        edge: String,
        /// Why.
        source: PlanError,
    },
    /// The feasibility model could not rate a plan.
    #[error("rating the plan of {edge}: {source}")]
    Feasibility {
        /// The edge.
        edge: String,
        /// Why.
        source: crate::feasibility::FeasibilityError,
    },
    /// The extracted solution failed re-validation: a bug, reported loudly.
    #[error("solution failed validation: {0}")]
    InvalidSolution(String),
}

/// Overrides of a problem's parameters for one run.
#[derive(Debug, Clone, Default)]
pub struct RunOverrides {
    /// Selector.
    pub selector: Option<SelectorKind>,
    /// Δt, seconds.
    pub dt: Option<f64>,
    /// MaxT, seconds.
    pub max_time: Option<f64>,
    /// Seed.
    pub seed: Option<u64>,
    /// Deterministic budget: planner iterations per slice.
    pub iterations: Option<u64>,
    /// Which records the selectors read.
    pub records: Option<RecordsMode>,
    /// Whether to keep the run log ([`RunReport::slices`]); off by default, and then nothing of
    /// it is computed.
    pub record_slices: bool,
    /// Whether to measure [`Metrics::pct_value_iteration`]: every call of an MDP selector also
    /// builds its MDP afresh and solves it by value iteration from scratch, timed apart from
    /// `pct`. The run's decisions stay the selector's own; off by default.
    pub value_iteration_pct: bool,
}

/// One run of Algorithm 1 on a problem.
///
/// Its steps are methods defined in this module's files, which share its fields: prepared by
/// `setup`, run by `algorithm`, reported by `finish`.
pub struct Run<'p> {
    problem: &'p Problem,
    selector: SelectorKind,
    dt: f64,
    max_time: f64,
    seed: u64,
    budget: BudgetMode,
    tmm: Tmm<TaskRegion>,
    subspaces: Vec<Subspace<CompoundSpace>>,
    /// Per planning option, with `collision_checker = "spheres"`: the motion check its planners
    /// get a copy of (empty with the exact checker).
    sphere_checks: Vec<SphereMotionCheck>,
    moving_groups: Vec<Vec<usize>>,
    /// m(e) per planning option, in the TMM's option order.
    priors: Vec<f64>,
    layouts: Arc<Vec<GroupLayout>>,
    /// SelectPossibleTaskPath, with what it keeps between proposals.
    task_selector: Box<dyn TaskPathSelector>,
    attempts: HashMap<AttemptKey, Attempt>,
    book: RecordBook,
    /// With [`RecordsMode::Chain`]: the most probable complete chain of plans a walk found
    /// while its proposal explored, with its (prob, −length): returned if no proposal is
    /// accepted by MaxT.
    fallback: Option<((f64, f64), Vec<EdgeId>)>,
    rng: ChaCha8Rng,
    metrics: Metrics,
    /// Budget consumed, in the unit of the budget mode (seconds or nominal slices × Δt).
    time_spent: f64,
    motion_time: Duration,
    select_time: Duration,
    /// Whether to keep the run log.
    record_slices: bool,
    /// How HaveSolution is answered.
    have_solution: HaveSolution,
    /// The time the selector's MDPs took built afresh and solved by value iteration, when
    /// measured ([`RunOverrides::value_iteration_pct`]) and the selector has an MDP.
    value_iteration_time: Option<Duration>,
    /// Whether to measure it.
    value_iteration_pct: bool,
    /// The last proposal, for counting reroutes.
    last_proposal: Option<Vec<EdgeId>>,
    /// The run log, when kept.
    log: Option<Vec<SliceRecord>>,
    /// Per TMM edge (by index): what planning it has cost and shown, from every start.
    tally: Vec<EdgeTally>,
    /// The proposal whose walk along recorded plans got furthest (the latest on ties), with
    /// how many of its edges the walk crossed.
    route: Option<(usize, Vec<EdgeId>)>,
    /// Why the run stopped.
    stop: StopReason,
}

impl Run<'_> {
    /// The TMM with its current records.
    pub fn tmm(&self) -> &Tmm<TaskRegion> {
        &self.tmm
    }
}

/// Runs Algorithm 1 once.
pub fn solve(problem: &Problem, overrides: &RunOverrides) -> Result<RunReport, RunError> {
    Run::new(problem, overrides)?.execute()
}
