//! Solvers: synchronous (Jacobi) and Gauss–Seidel value iteration, policy iteration with exact
//! sparse-LU evaluation, and exact backward induction on acyclic MDPs.

use crate::model::{ActionId, Mdp, StateId};
use crate::row_split::{NO_ROW, RowSplit};
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use rayon::prelude::*;
use std::fmt;
use std::str::FromStr;

/// Which algorithm [`solve`] runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Solver {
    /// Backward induction if the MDP is acyclic, value iteration otherwise.
    #[default]
    Auto,
    /// Synchronous value iteration: V_{k+1} = max_a (r_a + γ P_a V_k), one sparse mat-vec a sweep.
    ValueIteration,
    /// Value iteration updating V in place, sweeping states in reverse topological order.
    GaussSeidel,
    /// Howard's policy iteration; each policy is evaluated exactly with a sparse LU solve.
    PolicyIteration,
    /// One exact pass in reverse topological order; acyclic MDPs only.
    BackwardInduction,
}

impl Solver {
    /// Every solver, `Auto` first.
    pub const ALL: [Solver; 5] = [
        Solver::Auto,
        Solver::ValueIteration,
        Solver::GaussSeidel,
        Solver::PolicyIteration,
        Solver::BackwardInduction,
    ];

    /// Short name, as accepted by [`Solver::from_str`]: `auto`, `vi`, `gs`, `pi`, `dag`.
    pub fn name(self) -> &'static str {
        match self {
            Solver::Auto => "auto",
            Solver::ValueIteration => "vi",
            Solver::GaussSeidel => "gs",
            Solver::PolicyIteration => "pi",
            Solver::BackwardInduction => "dag",
        }
    }
}

impl fmt::Display for Solver {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A solver name that is not one of `auto`, `vi`, `gs`, `pi`, `dag`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown solver '{0}' (expected auto, vi, gs, pi or dag)")]
pub struct UnknownSolver(pub String);

impl FromStr for Solver {
    type Err = UnknownSolver;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Solver::ALL
            .into_iter()
            .find(|solver| solver.name() == s)
            .ok_or_else(|| UnknownSolver(s.to_owned()))
    }
}

/// Parameters of [`solve`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveOptions {
    /// Discount factor γ, in (0, 1].
    pub gamma: f64,
    /// Accuracy ε > 0: iteration stops once span(V_k − V_{k−1}) < ε(1 − γ)/γ.
    pub epsilon: f64,
    /// Cap on sweeps (value iteration) or policy evaluations (policy iteration); honoured exactly.
    pub max_iterations: usize,
    /// The algorithm.
    pub solver: Solver,
}

impl Default for SolveOptions {
    /// γ = 0.95 (the paper's), ε = 0.01, at most 10 000 iterations, [`Solver::Auto`].
    fn default() -> Self {
        Self {
            gamma: 0.95,
            epsilon: 0.01,
            max_iterations: 10_000,
            solver: Solver::Auto,
        }
    }
}

/// Why [`solve`] failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// γ is not in (0, 1].
    #[error("discount factor gamma = {0} is not in (0, 1]")]
    BadGamma(f64),
    /// ε is not a finite number > 0.
    #[error("epsilon = {0} is not a finite number > 0")]
    BadEpsilon(f64),
    /// Backward induction was asked for on an MDP with a cycle.
    #[error(
        "backward induction needs an acyclic MDP, but state '{state}' (index {index}) lies on the cycle {}",
        cycle.join(" -> ")
    )]
    Cyclic {
        /// Name of a state on the cycle.
        state: String,
        /// Its index.
        index: usize,
        /// The cycle's states in order, the first repeated at the end.
        cycle: Vec<String>,
    },
    /// Values stopped being finite (possible only with γ = 1 and rewards that grow forever).
    #[error("values diverged (non-finite) at iteration {iteration}")]
    Diverged {
        /// The sweep or evaluation at which it happened (1-based).
        iteration: usize,
    },
    /// Policy evaluation's linear system could not be solved (with γ = 1: a policy that never
    /// reaches a terminal state).
    #[error("policy evaluation failed at iteration {iteration}: {reason}")]
    PolicyEvaluation {
        /// The evaluation that failed (1-based).
        iteration: usize,
        /// What the linear solver said.
        reason: String,
    },
    /// A value vector whose length is not the number of states.
    #[error("{found} values given for an MDP with {expected} states")]
    ValuesLength {
        /// Number of states.
        expected: usize,
        /// Length given.
        found: usize,
    },
}

/// The result of a solve: values, greedy policy and how the solver got there.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MdpSolution {
    /// V(s) per state index; 0 for terminal states.
    pub values: Vec<f64>,
    /// Greedy action per state with respect to `values` (ties go to the lowest action index);
    /// `None` for terminal states.
    pub policy: Vec<Option<ActionId>>,
    /// Sweeps (value iteration), policy evaluations (policy iteration) or 1 (backward induction).
    pub iterations: usize,
    /// Whether the stopping rule was met within the cap (always true for backward induction).
    pub converged: bool,
    /// The algorithm that ran (never [`Solver::Auto`]).
    pub solver: Solver,
    /// span(V_k − V_{k−1}) of the last iteration; 0 for backward induction.
    pub last_span: f64,
}

impl MdpSolution {
    /// The greedy action of a state, if it is not terminal.
    pub fn action(&self, state: StateId) -> Option<ActionId> {
        self.policy.get(state.index()).copied().flatten()
    }

    /// The value of a state.
    pub fn value(&self, state: StateId) -> f64 {
        self.values[state.index()]
    }
}

/// What a caller keeps between solves: the last [`MdpSolution`], the solvers' scratch vectors,
/// and which MDP revision and γ that solution is exact for. Solving again through the same
/// workspace allocates nothing once its vectors are large enough, and
/// [`SolverWorkspace::resolve`] recomputes only what in-place updates changed.
///
/// The solution lives inside the workspace so that the record of what it is exact for cannot be
/// paired with another one.
#[derive(Clone, Debug, Default)]
pub struct SolverWorkspace {
    /// The last solve's result (partial if that solve failed).
    solution: MdpSolution,
    /// The previous value vector of value and policy iteration.
    previous: Vec<f64>,
    /// Which MDP, at which revision and γ, an exact backward-induction pass produced
    /// `solution` from; what [`SolverWorkspace::resolve`] may start from.
    basis: Option<Basis>,
    /// Per state, whether a next state's value changed in this pass ([`SolverWorkspace::resolve`]).
    stale: Vec<bool>,
}

/// The MDP and parameters a backward-induction solution is exact for.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Basis {
    mdp: u64,
    revision: u64,
    gamma: f64,
}

/// Solves an MDP, maximising expected discounted reward.
///
/// Terminal states have value 0. Iterative solvers start from V = 0 and stop when
/// span(V_k − V_{k−1}) < ε(1 − γ)/γ, or when an iteration changes nothing at all (an exact fixed
/// point, which is how γ = 1 can converge), or at `max_iterations` with `converged = false`.
pub fn solve(mdp: &Mdp, options: &SolveOptions) -> Result<MdpSolution, SolveError> {
    let mut workspace = SolverWorkspace::new();
    workspace.solve(mdp, options)?;
    Ok(workspace.into_solution())
}

impl SolverWorkspace {
    /// An empty workspace; its solution is empty until the first solve.
    pub fn new() -> Self {
        Self::default()
    }

    /// The last solve's result (empty before the first; partial after a failed solve).
    pub fn solution(&self) -> &MdpSolution {
        &self.solution
    }

    /// The last solve's result, giving up the scratch vectors.
    pub fn into_solution(self) -> MdpSolution {
        self.solution
    }

    /// [`solve`], reusing this workspace's vectors (no allocation once they are big enough).
    pub fn solve(&mut self, mdp: &Mdp, options: &SolveOptions) -> Result<&MdpSolution, SolveError> {
        let gamma = options.gamma;
        if !(gamma > 0.0 && gamma <= 1.0) {
            return Err(SolveError::BadGamma(gamma));
        }
        if !(options.epsilon.is_finite() && options.epsilon > 0.0) {
            return Err(SolveError::BadEpsilon(options.epsilon));
        }
        let solver = match options.solver {
            Solver::Auto if mdp.is_acyclic() => Solver::BackwardInduction,
            Solver::Auto => Solver::ValueIteration,
            other => other,
        };
        let n = mdp.state_count();
        self.basis = None;
        let solution = &mut self.solution;
        // Backward induction writes every state's value and action; the others start from
        // V = 0 and no policy. Either way no value of an earlier solve survives.
        if solver == Solver::BackwardInduction && mdp.is_acyclic() {
            solution.values.resize(n, 0.0);
            solution.policy.resize(n, None);
        } else {
            solution.values.clear();
            solution.values.resize(n, 0.0);
            solution.policy.clear();
            solution.policy.resize(n, None);
        }
        solution.solver = solver;
        solution.iterations = 0;
        solution.converged = false;
        solution.last_span = f64::INFINITY;
        let threshold = options.epsilon * (1.0 - gamma) / gamma;
        let cap = options.max_iterations;
        let kernel = Kernel::new(mdp);
        let previous = &mut self.previous;
        match solver {
            Solver::BackwardInduction => backward_induction(mdp, &kernel, gamma, solution)?,
            Solver::ValueIteration => {
                jacobi_value_iteration(&kernel, gamma, threshold, cap, solution, previous)?
            }
            Solver::GaussSeidel => {
                gauss_seidel_value_iteration(mdp, &kernel, gamma, threshold, cap, solution)?
            }
            Solver::PolicyIteration => {
                policy_iteration(mdp, &kernel, gamma, cap, solution, previous)?
            }
            Solver::Auto => unreachable!("Auto was resolved above"),
        }
        if solver != Solver::BackwardInduction {
            kernel.greedy(gamma, &solution.values, &mut solution.policy);
        } else {
            self.basis = Some(Basis {
                mdp: mdp.id(),
                revision: mdp.revision(),
                gamma,
            });
        }
        Ok(&self.solution)
    }

    /// [`SolverWorkspace::solve`] that, when the workspace holds the backward-induction result
    /// for an earlier revision of the same MDP with the same γ (and the MDP is still acyclic),
    /// recomputes only the states whose actions were updated in place since
    /// ([`Mdp::set_outcomes`], [`Mdp::set_outcome_values`], [`Mdp::set_action_enabled`]) and the
    /// states before them whose next states' values changed. Each state's value is the same
    /// function of its rows and its successors' values as in a full pass, so the result is bit
    /// for bit that of [`SolverWorkspace::solve`]. In every other case it is
    /// [`SolverWorkspace::solve`].
    pub fn resolve(
        &mut self,
        mdp: &Mdp,
        options: &SolveOptions,
    ) -> Result<&MdpSolution, SolveError> {
        let n = mdp.state_count();
        let incremental = matches!(options.solver, Solver::Auto | Solver::BackwardInduction)
            && mdp.is_acyclic()
            && options.epsilon.is_finite()
            && options.epsilon > 0.0
            && self.solution.values.len() == n
            && self.solution.policy.len() == n
            && self.basis.is_some_and(|basis| {
                basis.mdp == mdp.id()
                    && basis.gamma == options.gamma
                    && basis.revision <= mdp.revision()
            });
        let Some(basis) = self.basis.filter(|_| incremental) else {
            return self.solve(mdp, options);
        };
        let kernel = Kernel::new(mdp);
        let gamma = options.gamma;
        let (solution, stale) = (&mut self.solution, &mut self.stale);
        stale.clear();
        stale.resize(n, false);
        // Successors come first in the order, so a state is visited after every change it sees.
        for &s in mdp.reverse_topological_order() {
            if !(stale[s] || mdp.state_changed(s) > basis.revision) {
                continue;
            }
            let old = solution.values[s];
            let (value, action) = match kernel.best_with_terminal_zero(s, gamma, &solution.values) {
                Some((q, index)) => (q, Some(action_id(s, index))),
                None => (0.0, None),
            };
            solution.values[s] = value;
            solution.policy[s] = action;
            if value.to_bits() != old.to_bits() {
                for &p in mdp.predecessors(s) {
                    stale[p] = true;
                }
            }
        }
        solution.solver = Solver::BackwardInduction;
        solution.iterations = 1;
        solution.converged = true;
        solution.last_span = 0.0;
        self.basis = Some(Basis {
            revision: mdp.revision(),
            ..basis
        });
        Ok(&self.solution)
    }
}

/// The greedy policy for given values: per non-terminal state the action maximising
/// Q(s, a) = Σ T·(R + γV), ties to the lowest action index; `None` for terminal states.
pub fn greedy_policy(
    mdp: &Mdp,
    values: &[f64],
    gamma: f64,
) -> Result<Vec<Option<ActionId>>, SolveError> {
    check_length(mdp, values)?;
    let mut policy = vec![None; mdp.state_count()];
    Kernel::new(mdp).greedy(gamma, values, &mut policy);
    Ok(policy)
}

/// max_s |max_a Q(s, a) − V(s)| over non-terminal states, together with max |V(s)| over terminal
/// ones: 0 exactly when `values` solve the Bellman optimality equation.
pub fn bellman_residual(mdp: &Mdp, values: &[f64], gamma: f64) -> Result<f64, SolveError> {
    check_length(mdp, values)?;
    let kernel = Kernel::new(mdp);
    let residual = (0..mdp.state_count())
        .map(|s| {
            let backed_up = kernel.best(s, gamma, values).map_or(0.0, |(q, _)| q);
            (backed_up - values[s]).abs()
        })
        .fold(0.0, f64::max);
    Ok(residual)
}

fn check_length(mdp: &Mdp, values: &[f64]) -> Result<(), SolveError> {
    if values.len() == mdp.state_count() {
        Ok(())
    } else {
        Err(SolveError::ValuesLength {
            expected: mdp.state_count(),
            found: values.len(),
        })
    }
}

/// The raw CSR arrays the hot loops read.
struct Kernel<'a> {
    state_rows: &'a [usize],
    row_ptr: &'a [usize],
    col_idx: &'a [usize],
    probabilities: &'a [f64],
    expected_rewards: &'a [f64],
    /// Per row: whether the action may be chosen (see [`Mdp::set_action_enabled`]).
    enabled: &'a [bool],
    /// Terminal rows apart from open ones, for passes in which terminal values are 0.
    split: &'a RowSplit,
    /// From this many states on, sweeps run in parallel ([`PARALLEL_STATES`]; tests vary it).
    parallel_from: usize,
}

impl<'a> Kernel<'a> {
    fn new(mdp: &'a Mdp) -> Self {
        let transitions = mdp.transition_matrix();
        Self {
            state_rows: mdp.state_row_offsets(),
            row_ptr: transitions.symbolic().row_ptr(),
            col_idx: transitions.symbolic().col_idx(),
            probabilities: transitions.val(),
            expected_rewards: mdp.expected_rewards(),
            enabled: mdp.enabled_rows(),
            split: mdp.row_split(),
            parallel_from: PARALLEL_STATES,
        }
    }

    /// Q of one row.
    #[inline]
    fn q(&self, row: usize, gamma: f64, values: &[f64]) -> f64 {
        let (start, end) = (self.row_ptr[row], self.row_ptr[row + 1]);
        let expected_next: f64 = self.col_idx[start..end]
            .iter()
            .zip(&self.probabilities[start..end])
            .map(|(&to, &p)| p * values[to])
            .sum();
        self.expected_rewards[row] + gamma * expected_next
    }

    /// Best Q of a state's enabled actions and the row index within the state achieving it
    /// (first on ties); `None` for terminal states and states with every action disabled.
    /// Always inlined: a call per state costs about 5 % of a backward-induction pass.
    #[inline(always)]
    fn best(&self, state: usize, gamma: f64, values: &[f64]) -> Option<(f64, usize)> {
        let (first, last) = (self.state_rows[state], self.state_rows[state + 1]);
        if first == last {
            return None;
        }
        // One state's transitions are contiguous; slicing once lets the loop skip bound checks.
        let bounds = &self.row_ptr[first..=last];
        let offset = bounds[0];
        let col_idx = &self.col_idx[offset..bounds[last - first]];
        let probabilities = &self.probabilities[offset..bounds[last - first]];
        let rewards = &self.expected_rewards[first..last];
        let enabled = &self.enabled[first..last];
        let ends = &bounds[1..];
        let mut best: Option<(f64, usize)> = None;
        // Rows are consecutive: each starts where the previous one ended. Plain indices here
        // take a third fewer instructions than zipped `windows` iterators.
        let mut start = 0;
        for index in 0..rewards.len() {
            let end = ends[index] - offset;
            if enabled[index] {
                let mut expected_next = 0.0;
                for k in start..end {
                    expected_next += probabilities[k] * values[col_idx[k]];
                }
                let q = rewards[index] + gamma * expected_next;
                if best.is_none_or(|(best_q, _)| q > best_q) {
                    best = Some((q, index));
                }
            }
            start = end;
        }
        best
    }

    /// [`Kernel::best`], bit for bit, where every terminal state's value is 0 (backward
    /// induction, and resolves of its result): the state's cached best terminal row, then its
    /// open rows alone. Ties still go to the lowest index. A state without an enabled terminal
    /// row, and a NaN Q (which the order-dependent first-row rule treats specially), take
    /// [`Kernel::best`].
    #[inline(always)]
    fn best_with_terminal_zero(
        &self,
        state: usize,
        gamma: f64,
        values: &[f64],
    ) -> Option<(f64, usize)> {
        let (mut best_q, mut best_index) = self.split.terminal_best(state);
        // No enabled terminal row: the full loop reads the same rows, contiguously.
        if best_index == NO_ROW {
            return self.best(state, gamma, values);
        }
        let first = self.state_rows[state];
        for &row in self.split.open_rows(state) {
            if !self.enabled[row] {
                continue;
            }
            let (start, end) = (self.row_ptr[row], self.row_ptr[row + 1]);
            let mut expected_next = 0.0;
            for k in start..end {
                expected_next += self.probabilities[k] * values[self.col_idx[k]];
            }
            let q = self.expected_rewards[row] + gamma * expected_next;
            let index = row - first;
            if q.is_nan() {
                return self.best(state, gamma, values);
            }
            if best_index == NO_ROW || q > best_q || (q == best_q && index < best_index) {
                (best_q, best_index) = (q, index);
            }
        }
        (best_index != NO_ROW).then_some((best_q, best_index))
    }

    /// One Jacobi sweep over the states `first..first + current.len()`: `current[i]` becomes
    /// the best Q of state `first + i` from `previous` (0 where no action is enabled); returns
    /// the range of the change.
    fn jacobi_sweep(
        &self,
        first: usize,
        gamma: f64,
        previous: &[f64],
        current: &mut [f64],
    ) -> Change {
        let mut change = Change::new();
        for (i, value) in current.iter_mut().enumerate() {
            let s = first + i;
            let new = self.best(s, gamma, previous).map_or(0.0, |(q, _)| q);
            change.add(new - previous[s]);
            *value = new;
        }
        change
    }

    fn greedy(&self, gamma: f64, values: &[f64], policy: &mut [Option<ActionId>]) {
        let fill = |first: usize, slots: &mut [Option<ActionId>]| {
            for (i, slot) in slots.iter_mut().enumerate() {
                let s = first + i;
                *slot = self
                    .best(s, gamma, values)
                    .map(|(_, index)| action_id(s, index));
            }
        };
        if policy.len() >= self.parallel_from {
            policy
                .par_chunks_mut(CHUNK_STATES)
                .enumerate()
                .for_each(|(chunk, slots)| fill(chunk * CHUNK_STATES, slots));
        } else {
            fill(0, policy);
        }
    }
}

fn action_id(state: usize, index_in_state: usize) -> ActionId {
    ActionId::new(StateId::new(state), index_in_state)
}

/// Tracks min and max of V_k − V_{k−1} over one sweep.
#[derive(Clone, Copy)]
struct Change {
    min: f64,
    max: f64,
}

impl Change {
    fn new() -> Self {
        Self { min: 0.0, max: 0.0 }
    }

    #[inline]
    fn add(&mut self, delta: f64) {
        self.min = self.min.min(delta);
        self.max = self.max.max(delta);
    }

    /// The range of two parts of a sweep (both include the initial 0, as the whole does).
    fn merge(self, other: Self) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// Records the sweep in `solution`; true if iteration should stop.
    fn finish(self, threshold: f64, solution: &mut MdpSolution) -> Result<bool, SolveError> {
        solution.iterations += 1;
        if !(self.min.is_finite() && self.max.is_finite()) {
            return Err(SolveError::Diverged {
                iteration: solution.iterations,
            });
        }
        solution.last_span = self.max - self.min;
        // The second test is an exact fixed point; it lets γ = 1 (threshold 0) converge.
        let converged = solution.last_span < threshold || (self.min == 0.0 && self.max == 0.0);
        solution.converged = converged;
        Ok(converged)
    }
}

fn backward_induction(
    mdp: &Mdp,
    kernel: &Kernel<'_>,
    gamma: f64,
    solution: &mut MdpSolution,
) -> Result<(), SolveError> {
    if let Some(cycle) = mdp.cycle() {
        let first = cycle[0];
        let mut names: Vec<String> = cycle
            .iter()
            .map(|&s| mdp.state_name(s).to_owned())
            .collect();
        names.push(mdp.state_name(first).to_owned());
        return Err(SolveError::Cyclic {
            state: mdp.state_name(first).to_owned(),
            index: first.index(),
            cycle: names,
        });
    }
    // Every state comes after all states it reaches, so one pass is exact. The order holds
    // every state once, so this writes every value and action (0 and `None` where no action is
    // enabled).
    let (values, policy) = (&mut solution.values, &mut solution.policy);
    for &s in mdp.reverse_topological_order() {
        let (value, action) = match kernel.best_with_terminal_zero(s, gamma, values) {
            Some((q, index)) => (q, Some(action_id(s, index))),
            None => (0.0, None),
        };
        values[s] = value;
        policy[s] = action;
    }
    solution.iterations = 1;
    solution.converged = true;
    solution.last_span = 0.0;
    Ok(())
}

fn jacobi_value_iteration(
    kernel: &Kernel<'_>,
    gamma: f64,
    threshold: f64,
    max_iterations: usize,
    solution: &mut MdpSolution,
    previous: &mut Vec<f64>,
) -> Result<(), SolveError> {
    let n = solution.values.len();
    previous.clear();
    previous.resize(n, 0.0);
    while solution.iterations < max_iterations {
        // `previous` holds V_{k−1}; values receives V_k.
        std::mem::swap(&mut solution.values, previous);
        let (current, previous) = (&mut solution.values, &*previous);
        let change = if n >= kernel.parallel_from {
            current
                .par_chunks_mut(CHUNK_STATES)
                .enumerate()
                .map(|(chunk, values)| {
                    kernel.jacobi_sweep(chunk * CHUNK_STATES, gamma, previous, values)
                })
                .reduce(Change::new, Change::merge)
        } else {
            kernel.jacobi_sweep(0, gamma, previous, current)
        };
        if change.finish(threshold, solution)? {
            break;
        }
    }
    Ok(())
}

/// From this many states on, a value-iteration sweep (and the greedy policy after it) runs on
/// rayon's threads, in chunks of [`CHUNK_STATES`]: below it, the hand-off costs more than the
/// sweep. States are independent within a Jacobi sweep and the change's minimum and maximum do
/// not depend on the order they are taken in, so the result is the same to the bit.
const PARALLEL_STATES: usize = 16_384;

/// States per parallel task of a sweep.
const CHUNK_STATES: usize = 4_096;

fn gauss_seidel_value_iteration(
    mdp: &Mdp,
    kernel: &Kernel<'_>,
    gamma: f64,
    threshold: f64,
    max_iterations: usize,
    solution: &mut MdpSolution,
) -> Result<(), SolveError> {
    let order = mdp.reverse_topological_order();
    while solution.iterations < max_iterations {
        let mut change = Change::new();
        for &s in order {
            if let Some((q, _)) = kernel.best(s, gamma, &solution.values) {
                change.add(q - solution.values[s]);
                solution.values[s] = q;
            }
        }
        if change.finish(threshold, solution)? {
            break;
        }
    }
    Ok(())
}

fn policy_iteration(
    mdp: &Mdp,
    kernel: &Kernel<'_>,
    gamma: f64,
    max_iterations: usize,
    solution: &mut MdpSolution,
    previous: &mut Vec<f64>,
) -> Result<(), SolveError> {
    let n = mdp.state_count();
    // Start greedy with respect to V = 0, i.e. the best expected immediate reward.
    kernel.greedy(gamma, &solution.values, &mut solution.policy);
    let mut rows: Vec<Option<usize>> = solution
        .policy
        .iter()
        .map(|action| action.map(|a| mdp.row_of(a)))
        .collect();
    let mut triplets = Vec::with_capacity(n + mdp.transition_count());
    previous.clear();
    previous.resize(n, 0.0);
    while solution.iterations < max_iterations {
        solution.iterations += 1;
        std::mem::swap(&mut solution.values, previous);
        evaluate_policy(
            kernel,
            gamma,
            &rows,
            &mut triplets,
            &mut solution.values,
            solution.iterations,
        )?;
        let mut change = Change::new();
        for (new, old) in solution.values.iter().zip(previous.iter()) {
            change.add(new - old);
        }
        solution.last_span = change.max - change.min;

        let mut stable = true;
        for (s, row) in rows.iter_mut().enumerate() {
            let Some(current) = *row else { continue };
            let current_q = kernel.q(current, gamma, &solution.values);
            if let Some((best_q, index)) = kernel.best(s, gamma, &solution.values) {
                // Switch only on a clear improvement, so round-off cannot make it cycle.
                if best_q > current_q + 1e-12 * (1.0 + current_q.abs()) {
                    *row = Some(kernel.state_rows[s] + index);
                    stable = false;
                }
            }
        }
        if stable {
            solution.converged = true;
            break;
        }
    }
    Ok(())
}

/// Solves (I − γ P_π) V = r_π exactly; terminal states keep V = 0.
fn evaluate_policy(
    kernel: &Kernel<'_>,
    gamma: f64,
    rows: &[Option<usize>],
    triplets: &mut Vec<Triplet<usize, usize, f64>>,
    values: &mut [f64],
    iteration: usize,
) -> Result<(), SolveError> {
    let n = rows.len();
    triplets.clear();
    for (s, row) in rows.iter().enumerate() {
        triplets.push(Triplet::new(s, s, 1.0));
        if let Some(row) = *row {
            let (start, end) = (kernel.row_ptr[row], kernel.row_ptr[row + 1]);
            for (&to, &p) in kernel.col_idx[start..end]
                .iter()
                .zip(&kernel.probabilities[start..end])
            {
                triplets.push(Triplet::new(s, to, -gamma * p));
            }
        }
    }
    let failed = |reason: String| SolveError::PolicyEvaluation { iteration, reason };
    let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, triplets)
        .map_err(|err| failed(format!("{err:?}")))?;
    let lu = matrix.sp_lu().map_err(|err| failed(err.to_string()))?;
    let rhs = faer::Col::<f64>::from_fn(n, |s| {
        rows[s].map_or(0.0, |row| kernel.expected_rewards[row])
    });
    let solved = lu.solve(&rhs);
    for (s, value) in values.iter_mut().enumerate() {
        *value = solved[s];
    }
    if values.iter().any(|v| !v.is_finite()) {
        return Err(failed(
            "the linear system is singular (a policy that never reaches a terminal state with gamma = 1?)"
                .to_owned(),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::outcome;
    use crate::{MdpBuilder, Normalization};

    fn options(solver: Solver) -> SolveOptions {
        SolveOptions {
            solver,
            epsilon: 1e-9,
            ..SolveOptions::default()
        }
    }

    /// Two routes: ROOT → r2 directly (risky) or via r0.
    fn detour() -> Mdp {
        let mut b = MdpBuilder::new();
        let root = b.add_state("ROOT", false).unwrap();
        let r0 = b.add_state("r0", false).unwrap();
        let r2 = b.add_state("r2", true).unwrap();
        let fail = b.add_state("Fail", true).unwrap();
        b.add_action(
            root,
            "base",
            [outcome(r2, 0.45, -0.15), outcome(fail, 0.55, -10000.0)],
        )
        .unwrap();
        b.add_action(
            root,
            "via",
            [outcome(r0, 0.9, 100.0), outcome(fail, 0.1, -10000.0)],
        )
        .unwrap();
        b.add_action(
            r0,
            "base",
            [outcome(r2, 0.95, 200.0), outcome(fail, 0.05, -10000.0)],
        )
        .unwrap();
        b.build(Normalization::Normalize).unwrap()
    }

    /// One state that can stay (reward 1 forever) or leave for a terminal (reward 10).
    fn stay_or_leave(stay_reward: f64) -> Mdp {
        let mut b = MdpBuilder::new();
        let s = b.add_state("s", false).unwrap();
        let t = b.add_state("t", true).unwrap();
        b.add_action(s, "leave", [outcome(t, 1.0, 10.0)]).unwrap();
        b.add_action(s, "stay", [outcome(s, 1.0, stay_reward)])
            .unwrap();
        b.build(Normalization::Normalize).unwrap()
    }

    #[test]
    fn backward_induction_matches_hand_computation() {
        let mdp = detour();
        let solution = solve(&mdp, &SolveOptions::default()).unwrap();
        assert_eq!(solution.solver, Solver::BackwardInduction);
        let r0 = 0.95 * 200.0 + 0.05 * -10000.0;
        let via = 0.9 * (100.0 + 0.95 * r0) + 0.1 * -10000.0;
        let direct = 0.45 * -0.15 + 0.55 * -10000.0;
        assert!(via > direct);
        assert!((solution.values[1] - r0).abs() < 1e-9);
        assert!((solution.values[0] - via).abs() < 1e-9);
        let root = mdp.state_id("ROOT").unwrap();
        assert_eq!(mdp.action_name(solution.action(root).unwrap()), "via");
        assert_eq!(solution.policy[2], None);
        assert_eq!((solution.iterations, solution.converged), (1, true));
    }

    #[test]
    fn every_solver_agrees_on_the_detour() {
        let mdp = detour();
        let exact = solve(&mdp, &options(Solver::BackwardInduction)).unwrap();
        for solver in [
            Solver::ValueIteration,
            Solver::GaussSeidel,
            Solver::PolicyIteration,
        ] {
            let solution = solve(&mdp, &options(solver)).unwrap();
            assert!(solution.converged, "{solver}");
            assert_eq!(solution.policy, exact.policy, "{solver}");
            for (a, b) in solution.values.iter().zip(&exact.values) {
                assert!((a - b).abs() < 1e-6, "{solver}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn cyclic_mdp_solves_iteratively_and_refuses_backward_induction() {
        let mdp = stay_or_leave(1.0);
        let err = solve(&mdp, &options(Solver::BackwardInduction)).unwrap_err();
        assert_eq!(
            err.to_string(),
            "backward induction needs an acyclic MDP, but state 's' (index 0) lies on the cycle s -> s"
        );
        assert_eq!(
            solve(&mdp, &options(Solver::Auto)).unwrap().solver,
            Solver::ValueIteration
        );
        for solver in [
            Solver::ValueIteration,
            Solver::GaussSeidel,
            Solver::PolicyIteration,
        ] {
            let solution = solve(&mdp, &options(solver)).unwrap();
            assert!(solution.converged);
            assert!(
                (solution.values[0] - 20.0).abs() < 1e-6,
                "{solver}: {}",
                solution.values[0]
            );
            assert_eq!(solution.policy[0].unwrap().index_in_state(), 1, "{solver}");
            assert!(bellman_residual(&mdp, &solution.values, 0.95).unwrap() < 1e-6);
        }
    }

    #[test]
    fn gamma_one_converges_exactly_on_acyclic_mdps() {
        let mdp = detour();
        let gamma_one = |solver| SolveOptions {
            gamma: 1.0,
            ..options(solver)
        };
        let exact = solve(&mdp, &gamma_one(Solver::BackwardInduction)).unwrap();
        let vi = solve(&mdp, &gamma_one(Solver::ValueIteration)).unwrap();
        assert!(vi.converged);
        // Depth 2: two sweeps to propagate, one to see nothing change.
        assert_eq!(vi.iterations, 3);
        assert_eq!(vi.values, exact.values);
        let gs = solve(&mdp, &gamma_one(Solver::GaussSeidel)).unwrap();
        assert_eq!((gs.iterations, gs.converged), (2, true));
        assert_eq!(gs.values, exact.values);
    }

    #[test]
    fn gamma_one_on_a_growing_cycle_honours_the_cap() {
        let mdp = stay_or_leave(1.0);
        let capped = SolveOptions {
            gamma: 1.0,
            max_iterations: 25,
            ..options(Solver::ValueIteration)
        };
        for solver in [Solver::ValueIteration, Solver::GaussSeidel] {
            let solution = solve(&mdp, &SolveOptions { solver, ..capped }).unwrap();
            assert_eq!(
                (solution.iterations, solution.converged),
                (25, false),
                "{solver}"
            );
            // V_k = max(10, 1 + V_{k−1}) = 9 + k.
            assert_eq!(solution.values[0], 34.0);
            assert_eq!(solution.last_span, 1.0);
        }
        let zero = solve(
            &mdp,
            &SolveOptions {
                max_iterations: 0,
                ..capped
            },
        )
        .unwrap();
        assert_eq!(
            (zero.iterations, zero.converged, zero.values[0]),
            (0, false, 0.0)
        );
    }

    #[test]
    fn policy_iteration_reports_a_singular_evaluation() {
        // With γ = 1 the first greedy policy (stay, reward −1 > −5) never terminates.
        let mdp = stay_or_leave(-1.0);
        let mut b = MdpBuilder::new();
        let s = b.add_state("s", false).unwrap();
        let t = b.add_state("t", true).unwrap();
        b.add_action(s, "leave", [outcome(t, 1.0, -5.0)]).unwrap();
        b.add_action(s, "stay", [outcome(s, 1.0, -1.0)]).unwrap();
        let improper = b.build(Normalization::Normalize).unwrap();
        let gamma_one = SolveOptions {
            gamma: 1.0,
            ..options(Solver::PolicyIteration)
        };
        assert!(matches!(
            solve(&improper, &gamma_one),
            Err(SolveError::PolicyEvaluation { iteration: 1, .. })
        ));
        // Discounted, the same kind of MDP is fine.
        let solution = solve(&mdp, &options(Solver::PolicyIteration)).unwrap();
        assert!((solution.values[0] - 10.0).abs() < 1e-12);
    }

    #[test]
    fn ties_go_to_the_lowest_action_index() {
        let mut b = MdpBuilder::new();
        let s = b.add_state("s", false).unwrap();
        let t = b.add_state("t", true).unwrap();
        for name in ["first", "second", "third"] {
            b.add_action(s, name, [outcome(t, 1.0, 3.0)]).unwrap();
        }
        let mdp = b.build(Normalization::Normalize).unwrap();
        for solver in Solver::ALL {
            let solution = solve(&mdp, &options(solver)).unwrap();
            assert_eq!(solution.policy[0].unwrap().index_in_state(), 0, "{solver}");
        }
    }

    #[test]
    fn bad_options_and_inputs_are_typed_errors() {
        let mdp = detour();
        for gamma in [0.0, -0.5, 1.5, f64::NAN] {
            let bad = SolveOptions {
                gamma,
                ..SolveOptions::default()
            };
            assert!(matches!(solve(&mdp, &bad), Err(SolveError::BadGamma(_))));
        }
        for epsilon in [0.0, -1.0, f64::INFINITY] {
            let bad = SolveOptions {
                epsilon,
                ..SolveOptions::default()
            };
            assert!(matches!(solve(&mdp, &bad), Err(SolveError::BadEpsilon(_))));
        }
        assert_eq!(
            greedy_policy(&mdp, &[0.0], 0.9).unwrap_err(),
            SolveError::ValuesLength {
                expected: 4,
                found: 1
            }
        );
        assert!(bellman_residual(&mdp, &[], 0.9).is_err());
        assert_eq!("gs".parse::<Solver>(), Ok(Solver::GaussSeidel));
        assert!("fast".parse::<Solver>().is_err());
    }

    #[test]
    fn a_reused_workspace_matches_fresh_solves() {
        let small = detour();
        let big = stay_or_leave(1.0);
        let mut workspace = SolverWorkspace::new();
        for mdp in [&big, &small, &big] {
            for solver in Solver::ALL {
                let fresh = solve(mdp, &options(solver));
                let again = workspace.solve(mdp, &options(solver));
                match fresh {
                    Ok(fresh) => assert_eq!(&fresh, again.unwrap(), "{solver}"),
                    Err(err) => assert_eq!(again.unwrap_err(), err),
                }
            }
        }
    }

    #[test]
    fn parallel_sweeps_give_the_sequential_result_to_the_bit() {
        for mdp in [
            crate::testing::TmmShape::cyclic(3_000, 7).build().unwrap(),
            crate::testing::TmmShape::acyclic(3_000, 8).build().unwrap(),
        ] {
            let run = |parallel_from: usize| {
                let kernel = Kernel {
                    parallel_from,
                    ..Kernel::new(&mdp)
                };
                let mut solution = MdpSolution {
                    values: vec![0.0; mdp.state_count()],
                    policy: vec![None; mdp.state_count()],
                    ..MdpSolution::default()
                };
                let threshold = 0.01 * 0.05 / 0.95;
                let mut previous = Vec::new();
                jacobi_value_iteration(
                    &kernel,
                    0.95,
                    threshold,
                    10_000,
                    &mut solution,
                    &mut previous,
                )
                .unwrap();
                kernel.greedy(0.95, &solution.values, &mut solution.policy);
                solution
            };
            let (sequential, parallel) = (run(usize::MAX), run(0));
            assert!(sequential.converged && sequential.iterations > 3);
            assert_eq!(sequential.iterations, parallel.iterations);
            assert_eq!(sequential.policy, parallel.policy);
            assert_eq!(sequential.last_span.to_bits(), parallel.last_span.to_bits());
            for (a, b) in sequential.values.iter().zip(&parallel.values) {
                assert_eq!(a.to_bits(), b.to_bits());
            }
        }
    }

    /// Backward induction over every row with [`Kernel::best`]: the reference for the pass
    /// that reads terminal rows from the MDP's cache.
    fn full_row_pass(mdp: &Mdp, gamma: f64) -> (Vec<u64>, Vec<Option<ActionId>>) {
        let kernel = Kernel::new(mdp);
        let mut values = vec![0.0; mdp.state_count()];
        let mut policy = vec![None; mdp.state_count()];
        for &s in mdp.reverse_topological_order() {
            let best = kernel.best(s, gamma, &values);
            values[s] = best.map_or(0.0, |(q, _)| q);
            policy[s] = best.map(|(_, index)| action_id(s, index));
        }
        (values.iter().map(|v| v.to_bits()).collect(), policy)
    }

    #[test]
    fn cached_terminal_rows_give_the_full_pass_to_the_bit_through_updates() {
        use rand::{RngExt, SeedableRng};
        let mut mdp = crate::testing::TmmShape::acyclic(2_000, 9).build().unwrap();
        let rows: Vec<ActionId> = mdp.states().flat_map(|s| mdp.actions_of(s)).collect();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut workspace = SolverWorkspace::new();
        for round in 0..40 {
            // Small whole-number rewards (and −0) make ties between terminal and open rows.
            for _ in 0..50 {
                let action = rows[rng.random_range(0..rows.len())];
                if rng.random_bool(0.3) {
                    let enabled = mdp.is_action_enabled(action);
                    mdp.set_action_enabled(action, !enabled).unwrap();
                    continue;
                }
                let n = mdp.outcomes(action).len();
                let p: Vec<f64> = (0..n).map(|_| rng.random_range(1..4) as f64).collect();
                let r: Vec<f64> = (0..n)
                    .map(|_| [-0.0, 0.0, -1.0, 1.0][rng.random_range(0..4)])
                    .collect();
                mdp.set_outcome_values(action, &p, &r, Normalization::Normalize)
                    .unwrap();
            }
            let options = options(Solver::BackwardInduction);
            let (values, policy) = full_row_pass(&mdp, options.gamma);
            let fresh = solve(&mdp, &options).unwrap();
            let kept = workspace.resolve(&mdp, &options).unwrap();
            for solution in [&fresh, kept] {
                let bits: Vec<u64> = solution.values.iter().map(|v| v.to_bits()).collect();
                assert_eq!(bits, values, "round {round}");
                assert_eq!(solution.policy, policy, "round {round}");
            }
        }
    }

    #[test]
    fn a_failed_solve_leaves_nothing_to_resolve_from() {
        let mdp = detour();
        let mut workspace = SolverWorkspace::new();
        workspace.solve(&mdp, &options(Solver::Auto)).unwrap();
        assert!(workspace.basis.is_some());
        // A cyclic MDP refused by backward induction clears the basis: the values in the
        // workspace are no longer those of `mdp`.
        let cyclic = stay_or_leave(1.0);
        assert!(
            workspace
                .solve(&cyclic, &options(Solver::BackwardInduction))
                .is_err()
        );
        assert_eq!(workspace.basis, None);
        let again = workspace
            .resolve(&mdp, &options(Solver::Auto))
            .unwrap()
            .clone();
        assert_eq!(again, solve(&mdp, &options(Solver::Auto)).unwrap());
    }
}
