//! SelectPossibleTaskPath: the seam through which Algorithm 1 asks for a root-to-goal task path,
//! and the selectors that answer it.
//!
//! A selector implements [`TaskPathSelector`] and keeps whatever it learns during a run inside
//! itself; the planner holds one, built by the constructor of its [`registry`] entry, and asks it
//! for a proposal before every slice. The registry is the one list of selectors: its entries'
//! names, labels, colours and descriptions are what the command line, the problem parser's
//! messages, figures and reports read, through [`SelectorKind`].
//!
//! * [`dijkstra`]: Dijkstra over edge costs (the earlier TMM work);
//! * [`plain`]: the MDP ([`model`], kept between calls by [`incremental`]) without guards,
//!   parameterised by its extraction rule and whether Fail is dominant: the paper's MDP with
//!   the paper's and a look-ahead extraction rule, and the MDP with Fail dominant;
//! * [`guarded`]: the default, the paper's MDP with a stall guard that gives way to Fail
//!   dominant and a budget guard that gives way to Dijkstra.

pub mod dijkstra;
pub mod guarded;
pub mod incremental;
pub mod model;
pub mod plain;
pub mod registry;
#[cfg(test)]
mod simulation;
#[cfg(test)]
pub(crate) mod testing;

pub use dijkstra::{DijkstraParameters, dijkstra_task_path};
pub use incremental::{Extraction, MdpProposer, MdpSelector, mdp_task_path};
pub use model::{
    MdpParameters, TmmMdp, UntriedBounds, build_mdp, edge_transition, largest_transition_reward,
    longest_task_path, reward_r0, transition_reward, with_dominant_fail,
};
pub use registry::{SELECTORS, SelectorConstructor, SelectorEntry, SelectorKind};

use crate::problem::Parameters;
use crate::region::TaskRegion;
use tmm_graph::{EdgeId, Tmm};

/// What a run has done so far, as a selector may read it when proposing.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RunProgress {
    /// Motion plans found and recorded so far.
    pub plans_found: u64,
    /// Budget consumed so far, in the budget's unit (seconds, or nominal slices × Δt).
    pub spent: f64,
    /// The run's budget MaxT, in the same unit.
    pub max_time: f64,
    /// The length Δt of a slice, in the same unit.
    pub slice: f64,
}

impl RunProgress {
    /// The budget left before MaxT.
    pub fn left(&self) -> f64 {
        (self.max_time - self.spent).max(0.0)
    }

    /// The budget a plan has cost so far, on average over the run: budget spent per plan found,
    /// at least one slice.
    pub fn pace(&self) -> f64 {
        (self.spent / self.plans_found.max(1) as f64).max(self.slice)
    }
}

/// What a selector is built from at the start of a run.
#[derive(Debug, Clone, Copy)]
pub struct SelectorSetup<'a, G = TaskRegion> {
    /// The run's TMM, before any planning.
    pub tmm: &'a Tmm<G>,
    /// m(e) per planning option, in the TMM's option order.
    pub priors: &'a [f64],
    /// Per task edge (by index), an upper bound on the probability of any plan for it, from
    /// the feasibility model (1 where it knows none); see [`UntriedBounds`].
    pub plan_bounds: &'a [f64],
    /// The run's parameters (the MDP constants and Dijkstra costs among them).
    pub parameters: &'a Parameters,
}

/// SelectPossibleTaskPath for one run: proposes a root-to-goal path through the TMM from its
/// current records, keeping between calls whatever it needs (kept MDPs, counters).
pub trait TaskPathSelector<G = TaskRegion>: Send {
    /// The TMM edges of the proposed path, root to goal, or `None` when the selector has no
    /// path to propose.
    fn propose(
        &mut self,
        tmm: &Tmm<G>,
        progress: RunProgress,
    ) -> Result<Option<Vec<EdgeId>>, SelectError>;

    /// What the last proposal was read from (V(s) and actions, or costs), for run logs; `None`
    /// for a selector that shows nothing or before its first proposal. Only called when a run
    /// records its slices, so it may allocate.
    fn view(&self, _tmm: &Tmm<G>) -> Option<crate::runlog::SelectorView> {
        None
    }

    /// What the last proposal would have cost had the selector built its MDP afresh from
    /// `tmm`'s records and solved it by value iteration from scratch, as the paper did at every
    /// call: the time of that build and solve, measured now, leaving what the selector keeps
    /// untouched. `None` for a selector without an MDP (the default). Called right after
    /// [`propose`](Self::propose), only by runs that ask for the measurement.
    fn value_iteration_cost(
        &self,
        _tmm: &Tmm<G>,
    ) -> Result<Option<std::time::Duration>, SelectError> {
        Ok(None)
    }

    /// Whether the last proposal was made only to complete a chain of plans before the budget
    /// runs out. Accepted, it is then not the run's answer by itself: the run returns the most
    /// probable complete chain it holds, this one or one found while exploring.
    fn completing(&self) -> bool {
        false
    }

    /// Whether the run, on accepting the last proposal, answers with the most probable complete
    /// chain it holds (by the reported `prob`: this one or one its exploration completed)
    /// rather than with this one. By default only when the proposal was
    /// [`completing`](Self::completing); Algorithm 1's letter returns the accepted chain.
    fn answers_with_best_chain(&self) -> bool {
        self.completing()
    }
}

/// Why no task path could be proposed.
#[derive(Debug, thiserror::Error)]
pub enum SelectError {
    /// The MDP could not be built (a bug: the TMM always yields a valid MDP).
    #[error("building the MDP: {0}")]
    Build(#[from] ::mdp::MdpError),
    /// The MDP could not be solved.
    #[error("solving the MDP: {0}")]
    Solve(#[from] ::mdp::SolveError),
    /// The priors m(e) are not one per planning option.
    #[error("{found} priors m(e) given for {expected} planning options")]
    Priors {
        /// Number of planning options.
        expected: usize,
        /// Number of priors given.
        found: usize,
    },
    /// The Dijkstra costs are invalid.
    #[error("Dijkstra costs: {0}")]
    Costs(#[from] tmm_graph::CostsError),
}
