//! The MDP selectors without guards: every proposal comes from one MDP, read off its policy by
//! one rule. They differ only in that rule ([`Extraction`]) and in whether Fail is dominant
//! ([`FailReward`]); the registry names three:
//!
//! * `mdp-paper`: the paper's MDP as written (Eq. 1–3, Fail rewarded −10000), path by argmax
//!   T·R ([`Extraction::Paper`], [`FailReward::AsGiven`]);
//! * `mdp-lookahead`: the paper's MDP with the path read by argmax T·(R + γV), the successor
//!   that is best in expectation, not only immediately: a named variant of the paper's rule
//!   ([`Extraction::Lookahead`], [`FailReward::AsGiven`]);
//! * `mdp-dominant`: the MDP of Eq. 1–3 with Fail dominant (the chance of reaching a goal
//!   first, rewards second; see [`with_dominant_fail`]), path by each successor's contribution
//!   ([`Extraction::Contribution`], [`FailReward::Dominant`]).

use super::incremental::{Extraction, MdpProposer};
use super::model::with_dominant_fail;
use super::{RunProgress, SelectError, SelectorSetup, TaskPathSelector};
use tmm_graph::{EdgeId, Tmm};

/// What failing is worth in a plain MDP selector's constants.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FailReward {
    /// The run's MDP constants as given (the paper's −10000 by default).
    AsGiven,
    /// Fail dominant: the constants of [`with_dominant_fail`], computed once from the task
    /// graph's longest path.
    Dominant,
}

impl FailReward {
    /// The name of the MDP in run logs.
    fn view_name(self) -> &'static str {
        match self {
            Self::AsGiven => "paper",
            Self::Dominant => "fail-dominant",
        }
    }
}

/// An MDP selector without guards, for one run.
#[derive(Debug)]
pub struct PlainMdp {
    proposer: MdpProposer,
    fail: FailReward,
}

impl PlainMdp {
    /// The selector for a run with these priors and constants, reading paths by `extraction`
    /// with Fail rewarded as `fail` says.
    pub fn new<G>(setup: &SelectorSetup<'_, G>, extraction: Extraction, fail: FailReward) -> Self {
        let params = match fail {
            FailReward::AsGiven => setup.parameters.mdp,
            FailReward::Dominant => with_dominant_fail(setup.tmm, &setup.parameters.mdp),
        };
        Self {
            proposer: MdpProposer::new(setup.priors, params, extraction),
            fail,
        }
    }

    /// The same with each edge without a plan given its plan bound as Eq. 1's h (D17), as the
    /// default selector's stall guard proposes.
    pub fn with_untried_bounds(self, bounds: &[f64]) -> Self {
        Self {
            proposer: self.proposer.with_untried_bounds(bounds),
            ..self
        }
    }

    /// Starts from `other`'s kept MDP of `tmm` under this selector's constants, if it keeps none
    /// yet ([`MdpProposer::seed_from`]): the proposals are a fresh build's, without its cost.
    pub fn seed_from<G>(&mut self, other: &MdpProposer, tmm: &Tmm<G>) -> Result<(), SelectError> {
        self.proposer.seed_from(other, tmm)
    }
}

impl<G> TaskPathSelector<G> for PlainMdp {
    fn propose(
        &mut self,
        tmm: &Tmm<G>,
        _progress: RunProgress,
    ) -> Result<Option<Vec<EdgeId>>, SelectError> {
        self.proposer.propose(tmm)
    }

    fn value_iteration_cost(
        &self,
        tmm: &Tmm<G>,
    ) -> Result<Option<std::time::Duration>, SelectError> {
        self.proposer.value_iteration_cost(tmm).map(Some)
    }

    fn view(&self, tmm: &Tmm<G>) -> Option<crate::runlog::SelectorView> {
        self.proposer.view(tmm, self.fail.view_name())
    }
}
