//! The MDP of Eq. 1–3 with Fail dominant (the chance of reaching a goal first, rewards second;
//! see [`with_dominant_fail`]), path read off the policy by each successor's contribution.

use super::incremental::{Extraction, MdpProposer};
use super::model::with_dominant_fail;
use super::{RunProgress, SelectError, SelectorSetup, TaskPathSelector};
use tmm_graph::{EdgeId, Tmm};

/// The `mdp-dominant` selector of one run.
#[derive(Debug)]
pub struct MdpDominant(MdpProposer);

impl MdpDominant {
    /// The selector for a run: the constants with Fail dominant are computed once, from the
    /// task graph's longest path.
    pub fn new<G>(setup: &SelectorSetup<'_, G>) -> Self {
        let params = with_dominant_fail(setup.tmm, &setup.parameters.mdp);
        Self(MdpProposer::new(
            setup.priors,
            params,
            Extraction::Contribution,
        ))
    }

    /// The same with each edge without a plan given its plan bound as Eq. 1's h (D17), as the
    /// default selector's stall guard proposes.
    pub fn bounded<G>(setup: &SelectorSetup<'_, G>) -> Self {
        Self(Self::new(setup).0.with_untried_bounds(setup.plan_bounds))
    }
}

impl<G> TaskPathSelector<G> for MdpDominant {
    fn propose(
        &mut self,
        tmm: &Tmm<G>,
        _progress: RunProgress,
    ) -> Result<Option<Vec<EdgeId>>, SelectError> {
        self.0.propose(tmm)
    }

    fn value_iteration_cost(
        &self,
        tmm: &Tmm<G>,
    ) -> Result<Option<std::time::Duration>, SelectError> {
        self.0.value_iteration_cost(tmm).map(Some)
    }

    fn view(&self, tmm: &Tmm<G>) -> Option<crate::runlog::SelectorView> {
        self.0.view(tmm, "fail-dominant")
    }
}
