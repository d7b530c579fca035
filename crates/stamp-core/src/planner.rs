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

use crate::explain::{OptionActivity, RunActivity, StopReason, TaskEdgeActivity};
pub use crate::options::option_subspace;
use crate::problem::{BudgetMode, HaveSolution, Problem, RecordsMode};
use crate::region::{GroupLayout, TaskRegion};
use crate::report::{Metrics, RunReport, SelectorKind, Solution, SolutionEdge};
use crate::runlog::{EdgeName, NoPlanReason, SelectorView, SliceOutcome, SliceRecord};
use crate::select::{self, RunProgress, SelectorSetup, TaskPathSelector};
use collision::CollisionScene;
use motion::space::{CompoundSpace, StateSpace};
use motion::{
    Budget, GoalRegion, PlanError, RrtConnect, RrtConnectSettings, StateValidityChecker, Subspace,
};
use pr2_model::{CollisionSubset, CollisionWorkspace, RobotModel};
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tmm_graph::{EdgeId, EdgeRecord, PlanningOption, Tmm, TmmError, VertexId};
use uncertainty::Probability;

/// Validity of full PR2 states: joint limits, the static scene and self-collision, through the
/// robot model. Planning in a subspace checks only what the moving joints can affect.
pub struct RobotValidity {
    robot: Arc<RobotModel>,
    scene: Arc<CollisionScene>,
    subset: Option<CollisionSubset>,
    workspace: Mutex<CollisionWorkspace>,
}

impl RobotValidity {
    /// Checks every link (`moving = None`) or only what `moving` state variables affect.
    pub fn new(
        robot: Arc<RobotModel>,
        scene: Arc<CollisionScene>,
        moving: Option<&[usize]>,
    ) -> Self {
        let workspace = Mutex::new(robot.collision_workspace());
        let subset = moving.map(|m| robot.collision_subset(m));
        Self {
            robot,
            scene,
            subset,
            workspace,
        }
    }
}

impl StateValidityChecker for RobotValidity {
    fn is_valid(&self, full_state: &[f64]) -> bool {
        // Uncontended: each planner owns its checker.
        let mut workspace = self.workspace.lock().unwrap_or_else(|e| e.into_inner());
        match &self.subset {
            Some(subset) => {
                self.robot
                    .is_state_valid_subset(full_state, &self.scene, subset, &mut workspace)
            }
            None => self
                .robot
                .is_state_valid_with(full_state, &self.scene, &mut workspace),
        }
    }
}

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

type EdgePlanner = RrtConnect<CompoundSpace, RobotValidity, EdgeGoal>;

/// A plan recorded for one (edge, start state).
#[derive(Debug, Clone)]
struct RecordedPlan {
    states: Vec<Vec<f64>>,
    probability: f64,
    length: f64,
}

/// What is known about planning one edge from one start state.
enum Attempt {
    /// The goal set is empty from this start: this group (an index into the layouts) is held
    /// by the edge's option and violates the target's constraint.
    Infeasible(usize),
    /// A planner, paused between slices, and its plan once found.
    Planning(Box<EdgePlanner>, Option<RecordedPlan>),
}

/// Bit-exact key of a start state: plans chain only from exactly the state they start at.
type StateKey = Vec<u64>;

/// An edge and the start state it is planned from.
type AttemptKey = (EdgeId, StateKey);

/// A motion plan: full states, in order.
type Path = Vec<Vec<f64>>;

fn key(state: &[f64]) -> StateKey {
    state.iter().map(|v| v.to_bits()).collect()
}

pub use crate::select::mdp::STALL_PROPOSALS;

/// One thing learnt by planning an edge from a start state.
#[derive(Debug, Clone, Copy)]
enum Note {
    /// A slice of this much time (in budget units) without a plan.
    Attempt(f64),
    /// A plan of this probability and length.
    Plan(f64, f64),
    /// The goal set is empty from this start.
    Infeasible,
}

impl Note {
    fn apply(self, record: &mut EdgeRecord) -> Result<(), tmm_graph::RecordError> {
        match self {
            Note::Attempt(time) => record.record_attempt(time),
            Note::Plan(p, length) => record.record_plan(p, length),
            Note::Infeasible => {
                record.mark_infeasible();
                Ok(())
            }
        }
    }
}

/// What planning each edge from each start state has shown, and which of it the TMM shows.
struct RecordBook {
    mode: RecordsMode,
    /// Per (edge, start state), with [`RecordsMode::Chain`]: what planning that edge from that
    /// start has shown.
    by_start: HashMap<(EdgeId, StateKey), EdgeRecord>,
    /// Per vertex, with [`RecordsMode::Chain`]: the start state whose records its out-edges
    /// show, the state the last walk along recorded plans reached there.
    stance: Vec<Option<StateKey>>,
}

impl RecordBook {
    fn new(mode: RecordsMode, vertices: usize) -> Self {
        Self {
            mode,
            by_start: HashMap::new(),
            stance: vec![None; vertices],
        }
    }

    /// Records what planning `edge` from `start` showed: in the edge's record from that start
    /// and, as the mode says, in the TMM (added to the edge's one record, or shown if the
    /// chain stands at `start`).
    fn note<G>(
        &mut self,
        tmm: &mut Tmm<G>,
        edge: EdgeId,
        start: &StateKey,
        what: Note,
    ) -> Result<(), RunError> {
        if self.mode == RecordsMode::Aggregate {
            match what {
                Note::Attempt(time) => tmm.record_attempt(edge, time)?,
                Note::Plan(p, length) => tmm.record_plan(edge, p, length)?,
                Note::Infeasible => tmm.mark_infeasible(edge)?,
            }
            return Ok(());
        }
        let record = self.by_start.entry((edge, start.clone())).or_default();
        what.apply(record).map_err(|source| TmmError::Record {
            edge: edge.index(),
            source,
        })?;
        let record = *record;
        let from = tmm.endpoints(edge).expect("edge of the TMM").0;
        if self.stance[from.index()].as_ref() == Some(start) {
            tmm.set_record(edge, record)?;
        }
        Ok(())
    }

    /// With [`RecordsMode::Chain`]: makes `v`'s out-edges show their records from `state`
    /// (nothing known where nothing was tried), so that the selectors judge the edges out of
    /// `v` from where the chain of plans stands there.
    fn stand<G>(&mut self, tmm: &mut Tmm<G>, v: VertexId, state: &[f64]) -> Result<(), RunError> {
        if self.mode == RecordsMode::Aggregate {
            return Ok(());
        }
        let k = key(state);
        if self.stance[v.index()].as_ref() == Some(&k) {
            return Ok(());
        }
        let out: Vec<EdgeId> = tmm.out_edges(v).expect("vertex of the TMM").collect();
        for e in out {
            let record = self.by_start.get(&(e, k.clone())).copied();
            tmm.set_record(e, record.unwrap_or_default())?;
        }
        self.stance[v.index()] = Some(k);
        Ok(())
    }
}

/// Where walking a proposed task path along recorded plans ends.
enum Walk {
    /// Every edge has a plan: the TMM edges whose plans chain from the initial state.
    Complete(Vec<EdgeId>),
    /// The first edge without a plan from the state reached, with that state.
    Gap(EdgeId, Vec<f64>),
}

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
pub struct Run<'p> {
    problem: &'p Problem,
    selector: SelectorKind,
    dt: f64,
    max_time: f64,
    seed: u64,
    budget: BudgetMode,
    tmm: Tmm<TaskRegion>,
    subspaces: Vec<Subspace<CompoundSpace>>,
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

/// What one call of TMM-MotionPlan came to.
#[derive(Debug, Clone, Copy)]
enum Tried {
    /// A plan is recorded (found now, or earlier from the same start).
    Plan,
    /// No plan, for this reason.
    NoPlan(NoPlanReason),
    /// The edge is infeasible from the start: this group (a layout index) blocks it.
    Infeasible(usize),
}

/// A proposal as the run log shows it: its edges and what the selector read it from.
struct Shown {
    proposal: Vec<EdgeName>,
    view: Option<SelectorView>,
}

/// What planning one TMM edge has cost and shown over a run, from every start state.
#[derive(Debug, Clone, Default)]
struct EdgeTally {
    /// Planner slices run.
    slices: u64,
    /// Budget charged.
    time: f64,
    /// Plans found.
    plans: u64,
    /// Slices in which no valid goal state was sampled.
    goal_sampling: u64,
    /// Plans found and then rejected by the final check.
    rejected: u64,
    /// Start states it was first tried from.
    starts: u64,
    /// Groups (layout indices) that made it infeasible from some start.
    infeasible: std::collections::BTreeSet<usize>,
}

/// Why an edge is infeasible from a start, in words: `group` is held by the edge's option and
/// its value at the start violates the target vertex's constraint.
fn infeasible_reason(group: &str) -> String {
    format!("{group} target unreachable without moving {group}")
}

impl<'p> Run<'p> {
    /// Prepares a run: the TMM, one state space per planning option, priors m(e).
    pub fn new(problem: &'p Problem, overrides: &RunOverrides) -> Result<Self, RunError> {
        let p = &problem.parameters;
        let tmm = Tmm::new(
            problem.task.clone(),
            problem.catalog.clone(),
            problem.options.clone(),
        )?;
        let full_dimension = problem.initial_state.len();
        let mut subspaces = Vec::new();
        let mut moving_groups = Vec::new();
        let mut priors = Vec::new();
        for option in tmm.options() {
            let groups: Vec<usize> = option.groups.indices().collect();
            let (subspace, kind) = option_subspace(&problem.layouts, &groups, full_dimension);
            let prior = kind.prior(&problem.priors).get();
            subspaces.push(subspace);
            moving_groups.push(groups);
            priors.push(prior);
        }
        let seed = overrides.seed.unwrap_or(p.seed);
        let edge_count = tmm.edge_count();
        let selector = overrides.selector.unwrap_or(p.selector);
        let plan_bounds = plan_bounds(problem)?;
        let task_selector = selector.build(&SelectorSetup {
            tmm: &tmm,
            priors: &priors,
            plan_bounds: &plan_bounds,
            parameters: p,
        })?;
        Ok(Self {
            problem,
            selector,
            dt: overrides.dt.unwrap_or(p.dt),
            max_time: overrides.max_time.unwrap_or(p.max_time),
            seed,
            budget: overrides
                .iterations
                .map(BudgetMode::Iterations)
                .unwrap_or(p.budget),
            book: RecordBook::new(overrides.records.unwrap_or(p.records), tmm.vertex_count()),
            tmm,
            subspaces,
            moving_groups,
            priors,
            layouts: Arc::new(problem.layouts.clone()),
            task_selector,
            attempts: HashMap::new(),
            fallback: None,
            rng: ChaCha8Rng::seed_from_u64(seed),
            metrics: Metrics {
                time: 0.0,
                mem: 0.0,
                pct: 0.0,
                length: None,
                prob: None,
                success_probability: None,
                success_probability_with_priors: None,
                slices: 0,
                fallback: false,
                edges_tried: 0,
                plans_found: 0,
                selections: 0,
                prob_with_priors: None,
                reroutes: 0,
                pct_value_iteration: None,
            },
            time_spent: 0.0,
            motion_time: Duration::ZERO,
            select_time: Duration::ZERO,
            record_slices: overrides.record_slices,
            have_solution: p.have_solution,
            value_iteration_time: None,
            value_iteration_pct: overrides.value_iteration_pct,
            last_proposal: None,
            log: None,
            tally: vec![EdgeTally::default(); edge_count],
            route: None,
            stop: StopReason::MaxTime,
        })
    }

    /// The TMM with its current records.
    pub fn tmm(&self) -> &Tmm<TaskRegion> {
        &self.tmm
    }

    /// Runs Algorithm 1 to a solution or MaxT.
    pub fn execute(mut self) -> Result<RunReport, RunError> {
        let mut stalled = 0u32;
        let mut solution_chain = None;
        while self.time_spent < self.max_time {
            let before = self.progress();
            let Some(path) = self.select_possible_task_path()? else {
                tracing::debug!(time = self.time_spent, "no task path proposed");
                self.stop = StopReason::NoProposal;
                break;
            };
            self.trace_proposal(&path);
            // Shown before the walk, which changes the records the TMM shows.
            let shown = self.record_slices.then(|| Shown {
                proposal: path.iter().map(|&e| self.edge_name(e)).collect(),
                view: self.task_selector.view(&self.tmm),
            });
            let (edge, start) = match self.select_edge_from_path(&path)? {
                // HaveSolution: every edge of the proposed path has a plan, chained from the
                // initial state. ExtractSolution returns that chain.
                Walk::Complete(chain) if self.task_selector.completing() => {
                    self.offer_fallback(chain);
                    solution_chain = self.fallback.take().map(|(_, best)| best);
                    self.stop = StopReason::Accepted;
                    break;
                }
                Walk::Complete(chain) => {
                    solution_chain = Some(chain);
                    self.stop = StopReason::Accepted;
                    break;
                }
                Walk::Gap(edge, start) => (edge, start),
            };
            tracing::debug!(time = self.time_spent, "plan {}", self.edge_label(edge));
            let plans_before = self.metrics.plans_found;
            // The retry is a slice of its own: it too must fit in MaxT.
            if !self.plan_logged(edge, &start, false, &shown)?
                && self.time_spent < self.max_time
                && let Some(next) = self.select_edge(edge, &start)
            {
                self.plan_logged(next, &start, true, &shown)?;
            }
            // HaveSolution by any chain: only a new plan can complete a chain.
            if self.have_solution == HaveSolution::AnyChain
                && self.metrics.plans_found != plans_before
                && let Some(chain) = self.best_recorded_chain()
            {
                solution_chain = Some(chain);
                self.stop = StopReason::Accepted;
                break;
            }
            // Nothing learnt (every option of the proposed pair known infeasible from here): the
            // next proposal would be the same, so give up after a few tries.
            if before == self.progress() {
                stalled += 1;
                if stalled > 64 {
                    self.stop = StopReason::NothingToLearn;
                    break;
                }
            } else {
                stalled = 0;
            }
        }
        // Anytime: a run that found a complete chain but accepted no proposal returns the best
        // chain found, not nothing.
        if solution_chain.is_none()
            && let Some((_, chain)) = self.fallback.take()
        {
            tracing::debug!("no proposal accepted by MaxT: returning the best complete chain");
            solution_chain = Some(chain);
            self.metrics.fallback = true;
        }
        self.finish(solution_chain)
    }

    /// The proposal at debug level, every edge's record at trace level.
    fn trace_proposal(&self, path: &[EdgeId]) {
        if tracing::enabled!(tracing::Level::DEBUG) {
            let labels: Vec<String> = path.iter().map(|&e| self.edge_label(e)).collect();
            tracing::debug!(time = self.time_spent, "P = {}", labels.join(" | "));
        }
        if tracing::enabled!(tracing::Level::TRACE) {
            for (id, e) in self.tmm.edges() {
                tracing::trace!("    {} {:?}", self.edge_label(id), e.record());
            }
        }
    }

    /// What only grows while a run learns something: budget spent, (edge, start) pairs tried
    /// (an infeasible start is one), plans found. The records the TMM shows are no measure: with
    /// [`RecordsMode::Chain`] they change with the chain's stance alone.
    fn progress(&self) -> (f64, usize, u64) {
        (
            self.time_spent,
            self.attempts.len(),
            self.metrics.plans_found,
        )
    }

    fn select_possible_task_path(&mut self) -> Result<Option<Vec<EdgeId>>, RunError> {
        let started = Instant::now();
        let progress = RunProgress {
            plans_found: self.metrics.plans_found,
            spent: self.time_spent,
            max_time: self.max_time,
            slice: self.dt,
        };
        let path = self.task_selector.propose(&self.tmm, progress)?;
        self.select_time += started.elapsed();
        self.metrics.selections += 1;
        if self.value_iteration_pct
            && let Some(cost) = self.task_selector.value_iteration_cost(&self.tmm)?
        {
            *self.value_iteration_time.get_or_insert(Duration::ZERO) += cost;
        }
        if let Some(path) = &path {
            if self.last_proposal.as_ref().is_some_and(|last| last != path) {
                self.metrics.reroutes += 1;
            }
            self.last_proposal = Some(path.clone());
        }
        Ok(path)
    }

    fn plan_of(&self, edge: EdgeId, start: &[f64]) -> Option<&RecordedPlan> {
        match self.attempts.get(&(edge, key(start))) {
            Some(Attempt::Planning(_, plan)) => plan.as_ref(),
            _ => None,
        }
    }

    /// Walks P along recorded plans from the initial state, to the first edge without a plan
    /// from the state reached. With [`RecordsMode::Chain`] every vertex passed shows the
    /// records from the state reached there, and progress comes first: where P asks for a new
    /// plan across a vertex pair that another option's plan already crosses from that state
    /// (P explores for a better plan), the walk goes on along the most probable such plan to
    /// the next pair that no plan crosses, and plans that one. Only when the chain so reaches
    /// a goal is the first exploring edge planned, and the chain is kept as the run's fallback.
    fn select_edge_from_path(&mut self, path: &[EdgeId]) -> Result<Walk, RunError> {
        let mut state = self.problem.initial_state.clone();
        let root = self.tmm.root();
        self.book.stand(&mut self.tmm, root, &state)?;
        let mut chain = Vec::with_capacity(path.len());
        let mut exploring = None;
        for &edge in path {
            let used = if self.plan_of(edge, &state).is_some() {
                edge
            } else if let Some(other) = self.crossing(edge, &state) {
                exploring.get_or_insert_with(|| (edge, state.clone()));
                other
            } else {
                if self.route.as_ref().is_none_or(|(d, _)| chain.len() >= *d) {
                    self.route = Some((chain.len(), path.to_vec()));
                }
                return Ok(Walk::Gap(edge, state));
            };
            let plan = self.plan_of(used, &state).expect("crossings have plans");
            state = plan.states.last().expect("plans are non-empty").clone();
            chain.push(used);
            let (_, to) = self.tmm.endpoints(used).expect("edge of the TMM");
            self.book.stand(&mut self.tmm, to, &state)?;
        }
        match exploring {
            Some((edge, start)) => {
                self.offer_fallback(chain);
                Ok(Walk::Gap(edge, start))
            }
            None => Ok(Walk::Complete(chain)),
        }
    }

    /// With [`RecordsMode::Chain`], the most probable plan from `state` of another option of
    /// `edge`'s vertex pair (the first declared on ties).
    fn crossing(&self, edge: EdgeId, state: &[f64]) -> Option<EdgeId> {
        if self.book.mode == RecordsMode::Aggregate {
            return None;
        }
        let mut best: Option<(f64, EdgeId)> = None;
        for other in self.tmm.alternative_edges(edge).into_iter().flatten() {
            if let Some(plan) = self.plan_of(other, state)
                && best.is_none_or(|(p, _)| plan.probability > p)
            {
                best = Some((plan.probability, other));
            }
        }
        best.map(|(_, e)| e)
    }

    /// The most probable complete chain of recorded plans (by the reported `prob`, then the
    /// shorter; the first found on ties), over every chain from the initial state: a
    /// depth-first search along the plans recorded from each state reached, scored as
    /// [`offer_fallback`](Self::offer_fallback) scores. `None` while no chain reaches a goal.
    fn best_recorded_chain(&self) -> Option<Vec<EdgeId>> {
        type Score = (f64, f64);
        struct Search<'r, 'p> {
            run: &'r Run<'p>,
            chain: Vec<EdgeId>,
            plans: Vec<(f64, f64)>,
            best: Option<(Score, Vec<EdgeId>)>,
        }
        impl Search<'_, '_> {
            fn from(&mut self, v: VertexId, state: &[f64]) {
                let run = self.run;
                if run.tmm.is_goal(v) {
                    let score = (
                        chain_probability(&self.plans),
                        -self.plans.iter().map(|p| p.1).sum::<f64>(),
                    );
                    if self.best.as_ref().is_none_or(|(b, _)| score > *b) {
                        self.best = Some((score, self.chain.clone()));
                    }
                    return;
                }
                let out: Vec<EdgeId> = run.tmm.out_edges(v).into_iter().flatten().collect();
                for edge in out {
                    let Some(plan) = run.plan_of(edge, state) else {
                        continue;
                    };
                    let (_, to) = run.tmm.endpoints(edge).expect("edge of the TMM");
                    let end = plan.states.last().expect("plans are non-empty");
                    self.chain.push(edge);
                    self.plans.push((plan.probability, plan.length));
                    self.from(to, end);
                    self.chain.pop();
                    self.plans.pop();
                }
            }
        }
        let mut search = Search {
            run: self,
            chain: Vec::new(),
            plans: Vec::new(),
            best: None,
        };
        search.from(self.tmm.root(), &self.problem.initial_state);
        search.best.map(|(_, chain)| chain)
    }

    /// Keeps `chain` (complete, from the initial state) as the fallback if it is more probable
    /// (by the reported `prob`) than the one kept, or as probable and shorter.
    fn offer_fallback(&mut self, chain: Vec<EdgeId>) {
        let mut state = self.problem.initial_state.clone();
        let mut plans = Vec::with_capacity(chain.len());
        for &edge in &chain {
            let plan = self
                .plan_of(edge, &state)
                .expect("complete chains have plans");
            plans.push((plan.probability, plan.length));
            state = plan.states.last().expect("plans are non-empty").clone();
        }
        let score = (
            chain_probability(&plans),
            -plans.iter().map(|p| p.1).sum::<f64>(),
        );
        if self.fallback.as_ref().is_none_or(|(best, _)| score > *best) {
            self.fallback = Some((score, chain));
        }
    }

    /// SelectEdge: another option for the same vertex pair, ∝ 1/dim, skipping options already
    /// known infeasible or solved from this start.
    fn select_edge(&mut self, edge: EdgeId, start: &[f64]) -> Option<EdgeId> {
        let start_key = key(start);
        let candidates: Vec<EdgeId> = self
            .tmm
            .alternative_edges(edge)
            .into_iter()
            .flatten()
            .filter(|&e| match self.attempts.get(&(e, start_key.clone())) {
                None => true,
                Some(Attempt::Planning(_, plan)) => plan.is_none(),
                Some(Attempt::Infeasible(_)) => false,
            })
            .collect();
        let uniform: f64 = self.rng.random_range(0.0..1.0);
        self.tmm
            .choose_by_inverse_dimension(&candidates, uniform)
            .ok()
            .flatten()
    }

    fn edge_label(&self, edge: EdgeId) -> String {
        self.tmm
            .edge_label(edge)
            .unwrap_or_else(|| format!("edge {edge:?}"))
    }

    /// TMM-MotionPlan, tallied and logged: true when a plan is now recorded.
    fn plan_logged(
        &mut self,
        edge: EdgeId,
        start: &[f64],
        retry: bool,
        shown: &Option<Shown>,
    ) -> Result<bool, RunError> {
        let (time, slices) = (self.time_spent, self.metrics.slices);
        let tried = self.motion_plan(edge, start)?;
        let spent = self.time_spent - time;
        let sliced = self.metrics.slices - slices;
        let tally = &mut self.tally[edge.index()];
        tally.time += spent;
        tally.slices += sliced;
        match tried {
            Tried::Plan if sliced > 0 => tally.plans += 1,
            Tried::Plan => {}
            Tried::NoPlan(NoPlanReason::GoalSampling) => tally.goal_sampling += 1,
            Tried::NoPlan(NoPlanReason::RejectedAtValidation) => tally.rejected += 1,
            Tried::NoPlan(NoPlanReason::Searching) => {}
            Tried::Infeasible(group) => {
                tally.infeasible.insert(group);
            }
        }
        if let Some(shown) = shown {
            let record = self.slice_record(edge, start, retry, tried, spent, shown);
            self.log.get_or_insert_with(Vec::new).push(record);
        }
        Ok(matches!(tried, Tried::Plan))
    }

    /// The run log's record of a call of TMM-MotionPlan that has just returned `tried`.
    fn slice_record(
        &self,
        edge: EdgeId,
        start: &[f64],
        retry: bool,
        tried: Tried,
        spent: f64,
        shown: &Shown,
    ) -> SliceRecord {
        let outcome = match tried {
            Tried::Plan => {
                let plan = self.plan_of(edge, start);
                let states = plan.map(|p| p.states.clone()).unwrap_or_default();
                SliceOutcome::Plan {
                    probability: plan.map_or(0.0, |p| p.probability),
                    length: plan.map_or(0.0, |p| p.length),
                    base_path: states.iter().map(|s| [s[0], s[1], s[2]]).collect(),
                    states,
                }
            }
            Tried::NoPlan(reason) => SliceOutcome::NoPlan { reason },
            Tried::Infeasible(group) => {
                let group = self.layouts[group].name.clone();
                SliceOutcome::Infeasible {
                    reason: infeasible_reason(&group),
                    group,
                }
            }
        };
        let tally = &self.tally[edge.index()];
        SliceRecord {
            index: self.log.as_ref().map_or(0, Vec::len),
            slice: self.metrics.slices,
            selection: self.metrics.selections,
            proposal: shown.proposal.clone(),
            edge: self.edge_name(edge),
            retry,
            outcome,
            spent,
            edge_time: tally.time,
            edge_attempts: tally.slices,
            run_time: self.time_spent,
            selector: shown.view.clone(),
        }
    }

    /// `edge` named by its task vertices and option.
    fn edge_name(&self, edge: EdgeId) -> EdgeName {
        let graph = self.tmm.task_graph();
        let name = |v| graph.name(v).unwrap_or_default().to_string();
        match self.tmm.edge(edge) {
            Some(e) => EdgeName {
                from: name(e.from()),
                to: name(e.to()),
                option: e.option().name(self.tmm.catalog()),
            },
            None => EdgeName {
                from: String::new(),
                to: String::new(),
                option: format!("edge {edge:?}"),
            },
        }
    }

    /// TMM-MotionPlan: one slice on `edge` from `start` (none if the edge is infeasible from
    /// there or already planned), and what came of it.
    fn motion_plan(&mut self, edge: EdgeId, start: &[f64]) -> Result<Tried, RunError> {
        let attempt_key = (edge, key(start));
        if !self.attempts.contains_key(&attempt_key)
            && let Some(group) = self.start_attempt(&attempt_key, start)?
        {
            return Ok(Tried::Infeasible(group));
        }
        match self.attempts.get(&attempt_key) {
            Some(Attempt::Planning(_, None)) => {}
            Some(Attempt::Planning(_, Some(_))) => return Ok(Tried::Plan),
            Some(Attempt::Infeasible(group)) => return Ok(Tried::Infeasible(*group)),
            None => return Ok(Tried::NoPlan(NoPlanReason::Searching)),
        }
        let path = match self.plan_slice(&attempt_key)? {
            Ok(path) => path,
            Err(reason) => return Ok(Tried::NoPlan(reason)),
        };
        let Some(path) = self.final_check(&attempt_key, path) else {
            return Ok(Tried::NoPlan(NoPlanReason::RejectedAtValidation));
        };
        self.record_plan(&attempt_key, path)?;
        Ok(Tried::Plan)
    }

    /// The first time `edge` is planned from `start`: a planner for it, or, if the edge's goal
    /// set is empty from there, the note that it is infeasible, and the group that makes it so.
    fn start_attempt(
        &mut self,
        attempt_key: &AttemptKey,
        start: &[f64],
    ) -> Result<Option<usize>, RunError> {
        let edge = attempt_key.0;
        let e = self
            .tmm
            .edge(edge)
            .expect("selected edges belong to the TMM");
        let (to, option) = (e.to(), e.option_index());
        self.metrics.edges_tried += 1;
        let region = self
            .tmm
            .task_graph()
            .payload(to)
            .expect("vertex of the TMM")
            .clone();
        self.tally[edge.index()].starts += 1;
        let moving = &self.moving_groups[option];
        if let Some(group) = region.blocking_group(&self.layouts, moving, start) {
            self.book
                .note(&mut self.tmm, edge, &attempt_key.1, Note::Infeasible)?;
            self.attempts
                .insert(attempt_key.clone(), Attempt::Infeasible(group));
            return Ok(Some(group));
        }
        let subspace = self.subspaces[option].clone();
        let checker = RobotValidity::new(
            self.problem.robot.clone(),
            self.problem.scene.clone(),
            Some(subspace.moving()),
        );
        let goal = EdgeGoal::new(region, self.layouts.clone(), moving.clone());
        let p = &self.problem.parameters;
        let settings = RrtConnectSettings {
            range: Some(p.range_fraction * subspace.space().maximum_extent()),
            resolution: p.resolution,
            seed: self.rng.random(),
            ..RrtConnectSettings::default()
        };
        let mut planner = RrtConnect::new(subspace, checker, goal, start.to_vec(), settings)
            .map_err(|source| RunError::Planner {
                edge: self.edge_label(edge),
                source,
            })?;
        planner
            .space_information_mut()
            .set_counting(p.segment_counting);
        self.attempts.insert(
            attempt_key.clone(),
            Attempt::Planning(Box::new(planner), None),
        );
        Ok(None)
    }

    /// One slice of the attempt's planner, charged to the run and noted: the path it found, or
    /// why it found none.
    fn plan_slice(
        &mut self,
        attempt_key: &AttemptKey,
    ) -> Result<Result<Path, NoPlanReason>, RunError> {
        let edge = attempt_key.0;
        // The last slice is cut to what is left of MaxT: in iteration mode, to that fraction of
        // the iterations, so a run never charges more than MaxT.
        let slice = self.dt.min(self.max_time - self.time_spent).max(0.0);
        let budget = match self.budget {
            BudgetMode::WallClock => Budget::Time(Duration::from_secs_f64(slice)),
            BudgetMode::Iterations(n) => Budget::Iterations(sliced_iterations(n, slice / self.dt)),
        };
        let Some(Attempt::Planning(planner, _)) = self.attempts.get_mut(attempt_key) else {
            return Ok(Err(NoPlanReason::Searching));
        };
        let started = Instant::now();
        let outcome = planner.solve(budget);
        let elapsed = started.elapsed();
        self.motion_time += elapsed;
        self.metrics.slices += 1;
        let charged = match self.budget {
            BudgetMode::WallClock => elapsed.as_secs_f64(),
            BudgetMode::Iterations(_) => slice,
        };
        self.time_spent += charged;
        self.book
            .note(&mut self.tmm, edge, &attempt_key.1, Note::Attempt(charged))?;
        match outcome {
            Ok(outcome) => Ok(outcome.path.ok_or(NoPlanReason::Searching)),
            // No valid goal sample yet (e.g. most of the region is blocked): a failed slice; the
            // planner keeps drawing goal samples on the next one.
            Err(PlanError::GoalSamplingFailed { .. }) => Ok(Err(NoPlanReason::GoalSampling)),
            Err(source) => Err(RunError::Planner {
                edge: self.edge_label(edge),
                source,
            }),
        }
    }

    /// RecordSolution keeps only plans that survive the final check (full collision checks at
    /// the validation resolution): discrete motion checks can step over a thin collision.
    /// Shortcuts hug obstacles, so the plan is simplified at that resolution too, and the
    /// planner's own path is the fallback when the simplified one still fails. When neither
    /// passes, a fresh planner (new seed) takes over this (edge, start) on the next slice.
    fn final_check(&mut self, attempt_key: &AttemptKey, path: Path) -> Option<Path> {
        let edge = attempt_key.0;
        let fine = crate::validate::validation_resolution(&self.problem.parameters);
        let full = RobotValidity::new(self.problem.robot.clone(), self.problem.scene.clone(), None);
        let swept = self.problem.parameters.swept_check;
        let passes = |path: &[Vec<f64>], planner: &EdgePlanner| {
            motion::check_path(planner.space_information().subspace(), &full, path, fine).is_ok()
                && (!swept || crate::validate::swept_free(self.problem, path).is_ok())
        };
        let Some(Attempt::Planning(planner, _)) = self.attempts.get_mut(attempt_key) else {
            return None;
        };
        let mut candidates = Vec::with_capacity(2);
        if self.problem.parameters.simplify && path.len() > 2 {
            let started = Instant::now();
            let mut rng = ChaCha8Rng::seed_from_u64(self.seed ^ ((edge.index() as u64) << 32));
            let mut simplified = path.clone();
            let si = planner.space_information_mut();
            let planning = si.resolution();
            let validated = "the problem's resolution was validated";
            si.set_resolution(fine.fraction).expect(validated);
            si.simplify(&mut simplified, &mut rng, 5);
            si.set_resolution(planning).expect(validated);
            self.motion_time += started.elapsed();
            candidates.push(simplified);
        }
        candidates.push(path);
        let found = candidates.into_iter().find(|p| passes(p, planner));
        if found.is_none() {
            tracing::debug!(
                edge = %self.edge_label(edge),
                "plan rejected at the validation resolution"
            );
            self.attempts.remove(attempt_key);
        }
        found
    }

    /// RecordSolution: the plan with its length and its probability of feasibility, in the
    /// attempt and the records.
    fn record_plan(&mut self, attempt_key: &AttemptKey, path: Path) -> Result<(), RunError> {
        let edge = attempt_key.0;
        let probability = self
            .problem
            .feasibility
            .plan_probability(&path)
            .map_err(|source| RunError::Feasibility {
                edge: self.edge_label(edge),
                source,
            })?
            .get();
        let Some(Attempt::Planning(planner, recorded)) = self.attempts.get_mut(attempt_key) else {
            return Ok(());
        };
        let length = planner.space_information().path_length(&path);
        *recorded = Some(RecordedPlan {
            states: path,
            probability,
            length,
        });
        self.metrics.plans_found += 1;
        self.book.note(
            &mut self.tmm,
            edge,
            &attempt_key.1,
            Note::Plan(probability, length),
        )?;
        Ok(())
    }

    fn finish(mut self, chain: Option<Vec<EdgeId>>) -> Result<RunReport, RunError> {
        self.metrics.time = self.motion_time.as_secs_f64();
        self.metrics.pct = self.select_time.as_secs_f64() * 1e3;
        self.metrics.pct_value_iteration =
            self.value_iteration_time.map(|vi| vi.as_secs_f64() * 1e3);
        let bytes: usize = self
            .attempts
            .values()
            .map(|a| match a {
                Attempt::Planning(p, _) => p.statistics().memory_bytes,
                _ => 0,
            })
            .sum();
        self.metrics.mem = bytes as f64 / (1024.0 * 1024.0);
        let solution = match &chain {
            Some(chain) => Some(self.build_solution(chain)?),
            None => None,
        };
        if let Some(solution) = &solution {
            let plans: Vec<(f64, f64)> = solution
                .edges
                .iter()
                .map(|e| (e.probability, e.length))
                .collect();
            self.metrics.length = Some(plans.iter().map(|p| p.1).sum());
            self.metrics.prob = Some(chain_probability(&plans));
            let weighted: Vec<(f64, f64)> = chain
                .iter()
                .flatten()
                .zip(&plans)
                .map(|(&e, &(p, length))| {
                    let option = self.tmm.edge(e).expect("edge of the TMM").option_index();
                    (self.priors[option] * p, length)
                })
                .collect();
            self.metrics.prob_with_priors = Some(chain_probability(&weighted));
            let product: f64 = plans.iter().map(|p| p.0).product();
            self.metrics.success_probability = Some(product);
            let priors: f64 = chain
                .iter()
                .flatten()
                .flat_map(|&e| self.tmm.edge(e))
                .map(|e| self.priors[e.option_index()])
                .product();
            self.metrics.success_probability_with_priors = Some(product * priors);
        }
        let activity = self.activity();
        Ok(RunReport {
            selector: self.selector,
            seed: self.seed,
            metrics: self.metrics,
            activity,
            solution,
            slices: self.log.take().unwrap_or_default(),
        })
    }

    /// The run's tallies per task edge and option, with its most promising route.
    fn activity(&self) -> RunActivity {
        let graph = self.tmm.task_graph();
        let name = |v| graph.name(v).unwrap_or_default().to_string();
        let mut task_edges: Vec<TaskEdgeActivity> = graph
            .edges()
            .iter()
            .map(|t| TaskEdgeActivity {
                from: name(t.from),
                to: name(t.to),
                ..TaskEdgeActivity::default()
            })
            .collect();
        for (id, e) in self.tmm.edges() {
            let tally = &self.tally[id.index()];
            if tally.starts == 0 {
                continue;
            }
            let t = &mut task_edges[e.task_edge().index()];
            t.slices += tally.slices;
            t.time += tally.time;
            t.options.push(OptionActivity {
                option: e.option().name(self.tmm.catalog()),
                slices: tally.slices,
                time: tally.time,
                plans: tally.plans,
                starts: tally.starts,
                goal_sampling_failures: tally.goal_sampling,
                rejected_plans: tally.rejected,
                infeasible: tally
                    .infeasible
                    .iter()
                    .map(|&g| infeasible_reason(&self.layouts[g].name))
                    .collect(),
            });
        }
        let (reached, route) = match &self.route {
            Some((reached, path)) => (
                *reached,
                path.iter()
                    .filter_map(|&e| Some(self.tmm.edge(e)?.task_edge().index()))
                    .collect(),
            ),
            None => (0, Vec::new()),
        };
        RunActivity {
            stop: self.stop,
            slices: self.metrics.slices,
            time_spent: self.time_spent,
            max_time: self.max_time,
            task_edges,
            route,
            reached,
        }
    }

    fn build_solution(&self, chain: &[EdgeId]) -> Result<Solution, RunError> {
        let robot = &self.problem.robot;
        // Every state variable, the base's three included, in state order.
        let joint_names: Vec<String> = robot.variables().iter().map(|v| v.name.clone()).collect();
        let mut state = self.problem.initial_state.clone();
        let mut edges = Vec::new();
        for &edge in chain {
            let plan = self
                .plan_of(edge, &state)
                .expect("chain edges have plans")
                .clone();
            let e = self.tmm.edge(edge).expect("edge of the TMM");
            let option = e.option_index();
            let moving = self.subspaces[option].moving().to_vec();
            let graph = self.tmm.task_graph();
            edges.push(SolutionEdge {
                from: graph.name(e.from()).unwrap_or_default().to_string(),
                to: graph.name(e.to()).unwrap_or_default().to_string(),
                space: option_group_names(self.tmm.options()[option], &self.problem.layouts),
                moved_joints: moving.iter().map(|&i| joint_names[i].clone()).collect(),
                states: plan.states.clone(),
                probability: plan.probability,
                length: plan.length,
            });
            state = plan.states.last().expect("non-empty").clone();
        }
        let solution = Solution {
            joint_names,
            initial_state: self.problem.initial_state.clone(),
            edges,
        };
        crate::validate::validate_solution(self.problem, &solution, &self.subspaces_by_edge(chain))
            .map_err(RunError::InvalidSolution)?;
        Ok(solution)
    }

    fn subspaces_by_edge(&self, chain: &[EdgeId]) -> Vec<Subspace<CompoundSpace>> {
        chain
            .iter()
            .map(|&e| {
                self.subspaces[self.tmm.edge(e).expect("edge of the TMM").option_index()].clone()
            })
            .collect()
    }
}

/// The `prob` of a chain of plans given as (probability, length): the length-weighted mean of
/// the plans' probabilities, or the plain mean if every plan has length zero.
fn chain_probability(plans: &[(f64, f64)]) -> f64 {
    let weighted: Vec<(uncertainty::Probability, f64)> = plans
        .iter()
        .filter_map(|&(p, length)| uncertainty::Probability::new(p).ok().map(|p| (p, length)))
        .collect();
    match uncertainty::solution_probability(&weighted) {
        Ok(p) => p.get(),
        _ => plans.iter().map(|p| p.0).sum::<f64>() / plans.len().max(1) as f64,
    }
}

/// The iterations of a slice cut to `fraction` of Δt: at least one, so every slice makes progress.
fn sliced_iterations(per_slice: u64, fraction: f64) -> u64 {
    if fraction >= 1.0 {
        per_slice
    } else {
        ((per_slice as f64 * fraction).ceil() as u64).clamp(1, per_slice)
    }
}

fn option_group_names(option: PlanningOption, layouts: &[GroupLayout]) -> Vec<String> {
    option
        .groups
        .indices()
        .map(|g| layouts[g].name.clone())
        .collect()
}

/// Per task edge, the most the feasibility model allows any plan for it: the lower of its two
/// ends' bounds, where the root's end is the initial state itself (every plan from the root
/// starts there).
fn plan_bounds(problem: &Problem) -> Result<Vec<f64>, RunError> {
    let graph = &problem.task;
    let model = &problem.feasibility;
    let at_root = model
        .plan_probability(std::slice::from_ref(&problem.initial_state))
        .map_err(|source| RunError::Feasibility {
            edge: "the initial state".into(),
            source,
        })?;
    let bound = |v: VertexId| match graph.payload(v) {
        _ if v == graph.root() => at_root,
        Some(region) => model.region_bound(region),
        None => Probability::ONE,
    };
    Ok(graph
        .edges()
        .iter()
        .map(|e| bound(e.from).min(bound(e.to)).get())
        .collect())
}

/// Runs Algorithm 1 once.
pub fn solve(problem: &Problem, overrides: &RunOverrides) -> Result<RunReport, RunError> {
    Run::new(problem, overrides)?.execute()
}
