//! Sparse finite Markov decision processes on faer, with value iteration, Gauss–Seidel, policy
//! iteration and exact backward induction.
//!
//! An MDP here is a set of named states, some terminal (absorbing, value 0, no actions), and per
//! non-terminal state one or more named actions, each a sparse distribution over next states with
//! a reward per transition R(s, a, s'). [`MdpBuilder`] validates everything as it is added and
//! [`MdpBuilder::build`] normalises each action's probabilities (or, in strict mode, refuses rows
//! that do not sum to 1). The result, [`Mdp`], stores one faer sparse row per (state, action).
//!
//! [`solve`] maximises the expected discounted return
//! V(s) = max_a Σ_s' T(s, a, s')·(R(s, a, s') + γ·V(s')), with V = 0 on terminal states:
//!
//! - [`Solver::ValueIteration`]: synchronous (Jacobi) sweeps, one sparse mat-vec each;
//! - [`Solver::GaussSeidel`]: in-place sweeps in reverse topological order;
//! - [`Solver::PolicyIteration`]: Howard's algorithm, exact evaluation by sparse LU;
//! - [`Solver::BackwardInduction`]: one exact pass, for acyclic MDPs (any γ ∈ (0, 1]);
//! - [`Solver::Auto`]: backward induction when acyclic, value iteration otherwise.
//!
//! [`solve`] returns an [`MdpSolution`]. A caller that solves again and again keeps a
//! [`SolverWorkspace`] (the last solution and the solvers' scratch), so repeated solves allocate
//! nothing. A planner that keeps one MDP and changes a few rows between solves updates them in
//! place ([`Mdp::set_outcome_values`], [`Mdp::set_action_enabled`]) and re-solves with
//! [`SolverWorkspace::resolve`], which recomputes only the states those rows affect, with the
//! same result.
//!
//! Iterative solvers stop when span(V_k − V_{k−1}) < ε(1 − γ)/γ, at an exact fixed point, or at
//! the iteration cap, and say which. Greedy policies break ties towards the lowest action index
//! (the order actions were added to their state).
//!
//! With the `json` feature (off by default, so the solver alone needs no serde), the [`json`]
//! module reads the one file format the crate knows, the JSON form of an MDP that `stamp mdp`
//! solves, into an [`Mdp`] through the same builder, with typed errors that say where the file
//! is at fault.
//!
//! This crate deliberately knows no robots, no task graphs and no other file or output formats:
//! building an MDP from a task motion multigraph, and printing a solution, happen in the crates
//! above it. The `testing` module (tests, or the `testing` feature) holds shared fixtures only.

#[cfg(feature = "json")]
pub mod json;
mod model;
mod row_split;
mod solve;

#[cfg(any(test, feature = "testing"))]
pub mod testing;

/// The faer version this crate is built on: [`Mdp::transition_matrix`] and
/// [`Mdp::reward_matrix`] return its sparse matrix views, so a caller reads them with these
/// types rather than a faer of its own that would have to match.
pub use faer;

pub use model::{
    ActionId, Mdp, MdpBuilder, MdpError, Normalization, Outcome, STRICT_ROW_SUM_TOLERANCE, StateId,
};
pub use solve::{
    MdpSolution, SolveError, SolveOptions, Solver, SolverWorkspace, UnknownSolver,
    bellman_residual, greedy_policy, solve,
};
