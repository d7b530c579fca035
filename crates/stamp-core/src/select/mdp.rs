//! The default selector: the paper's MDP (Eq. 1–3, path by argmax T·R) with a stall guard.
//! After [`STALL_PROPOSALS`] proposals in a row without a new plan, proposals come from the MDP
//! with Fail dominant ([`MdpDominant`]) until a plan is found.
//!
//! Why: the paper's MDP can prefer an option that keeps failing, or one known infeasible from
//! where the chain stands (see [`with_dominant_fail`](super::model::with_dominant_fail)), and a
//! bound on how long it may do so makes the run give way within that many proposals. The two
//! MDPs are kept apart, so that switching between them rebuilds neither.

use super::mdp_dominant::MdpDominant;
use super::mdp_paper::MdpPaper;
use super::{RunProgress, SelectError, SelectorSetup, TaskPathSelector};
use tmm_graph::{EdgeId, Tmm};

/// Proposals in a row without a new plan after which the `mdp` selector proposes with Fail
/// dominant (until the next plan).
pub const STALL_PROPOSALS: u32 = 8;

/// The `mdp` selector of one run.
#[derive(Debug)]
pub struct Mdp {
    paper: MdpPaper,
    dominant: MdpDominant,
    /// Proposals in a row that led to no plan, this one included.
    proposals_without_plan: u32,
    /// The run's plan count when the last proposal was made.
    plans_seen: u64,
}

impl Mdp {
    /// The selector for a run with these priors and constants.
    pub fn new<G>(setup: &SelectorSetup<'_, G>) -> Self {
        Self {
            paper: MdpPaper::new(setup),
            dominant: MdpDominant::new(setup),
            proposals_without_plan: 0,
            plans_seen: 0,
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
        if self.proposals_without_plan >= STALL_PROPOSALS {
            self.dominant.propose(tmm, progress)
        } else {
            self.paper.propose(tmm, progress)
        }
    }
}
