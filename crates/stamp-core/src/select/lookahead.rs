//! The paper's MDP with the path read off the policy by argmax T·(R + γV): the successor that
//! is best in expectation, not only immediately. A named variant of the paper's rule.

use super::incremental::{Extraction, MdpProposer};
use super::{RunProgress, SelectError, SelectorSetup, TaskPathSelector};
use tmm_graph::{EdgeId, Tmm};

/// The `mdp-lookahead` selector of one run.
#[derive(Debug)]
pub struct MdpLookahead(MdpProposer);

impl MdpLookahead {
    /// The selector for a run with these priors and constants.
    pub fn new<G>(setup: &SelectorSetup<'_, G>) -> Self {
        Self(MdpProposer::new(
            setup.priors,
            setup.parameters.mdp,
            Extraction::Lookahead,
        ))
    }
}

impl<G> TaskPathSelector<G> for MdpLookahead {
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
        self.0.view(tmm, "paper")
    }
}
