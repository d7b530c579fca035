//! The default selector: the paper's MDP (Eq. 1–3), its path read by each successor's
//! contribution T·(R + γV − R_Fail), with a stall guard. After [`STALL_PROPOSALS`] proposals in
//! a row without a new plan, proposals come from the MDP with Fail dominant ([`MdpDominant`])
//! until a plan is found.
//!
//! Why the contribution: the paper's argmax T·R (and T·(R + γV)) multiplies T by a negative
//! number wherever a successor is worth less than nothing, and then prefers the successor that
//! is *less* likely to be reached: on layered graphs it walks into dark plans. Shifting by
//! R_Fail makes every term the successor's gain over failing, so a likelier and better
//! successor always wins (decisions.md D12).
//!
//! Why the guard: the paper's MDP can prefer an option that keeps failing, or one known
//! infeasible from where the chain stands (see
//! [`with_dominant_fail`](super::model::with_dominant_fail)), and a bound on how long it may do
//! so makes the run give way within that many proposals (D8). The two MDPs are kept apart, so
//! that switching between them rebuilds neither.

use super::incremental::{Extraction, MdpProposer};
use super::mdp_dominant::MdpDominant;
use super::{RunProgress, SelectError, SelectorSetup, TaskPathSelector};
use tmm_graph::{EdgeId, Tmm};

/// Proposals in a row without a new plan after which the `mdp` selector proposes with Fail
/// dominant (until the next plan).
pub const STALL_PROPOSALS: u32 = 8;

/// The `mdp` selector of one run.
#[derive(Debug)]
pub struct Mdp {
    paper: MdpProposer,
    dominant: MdpDominant,
    /// Proposals in a row that led to no plan, this one included.
    proposals_without_plan: u32,
    /// The run's plan count when the last proposal was made.
    plans_seen: u64,
    /// Whether the last proposal came from the MDP with Fail dominant.
    dominant_last: bool,
}

impl Mdp {
    /// The selector for a run with these priors and constants.
    pub fn new<G>(setup: &SelectorSetup<'_, G>) -> Self {
        Self::with(
            MdpProposer::new(setup.priors, setup.parameters.mdp, Extraction::Contribution),
            MdpDominant::new(setup),
        )
    }

    /// The `mdp-optimistic` variant: the same, with every edge without a plan given the most
    /// its plan bound allows as Eq. 1's h (decisions.md D17). It finds brighter routes on
    /// small task graphs and explores too widely to finish large ones within the budget.
    pub fn optimistic<G>(setup: &SelectorSetup<'_, G>) -> Self {
        Self::with(
            MdpProposer::new(setup.priors, setup.parameters.mdp, Extraction::Contribution)
                .with_untried_bounds(setup.plan_bounds),
            MdpDominant::bounded(setup),
        )
    }

    fn with(paper: MdpProposer, dominant: MdpDominant) -> Self {
        Self {
            paper,
            dominant,
            proposals_without_plan: 0,
            plans_seen: 0,
            dominant_last: false,
        }
    }
}

impl<G> TaskPathSelector<G> for Mdp {
    fn propose(
        &mut self,
        tmm: &Tmm<G>,
        progress: RunProgress,
    ) -> Result<Option<Vec<EdgeId>>, SelectError> {
        if progress.plans_found != self.plans_seen {
            self.plans_seen = progress.plans_found;
            self.proposals_without_plan = 0;
        }
        self.proposals_without_plan += 1;
        self.dominant_last = self.proposals_without_plan >= STALL_PROPOSALS;
        if self.dominant_last {
            self.dominant.propose(tmm, progress)
        } else {
            self.paper.propose(tmm)
        }
    }

    fn view(&self, tmm: &Tmm<G>) -> Option<crate::runlog::SelectorView> {
        if self.dominant_last {
            TaskPathSelector::<G>::view(&self.dominant, tmm)
        } else {
            self.paper.view(tmm, "paper")
        }
    }
}
