//! The per-option prior m(e) of the MDP's transition probabilities (paper, Section III-B).

use serde::{Deserialize, Serialize};

use crate::error::PriorError;
use crate::probability::Probability;

/// Prior probability m(e) that an edge's planning option yields a feasible plan.
///
/// The paper sets 0.99 "when Space(e) corresponds to an arm", 0.90 "to the base" and 0.75
/// "otherwise". Here an option that moves arms but not the base (one arm or both) is
/// arm-only, one that moves only the base is base-only, and one that moves the base and at least
/// one arm is mixed. Written in problem files as a table with any of the three keys.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Priors {
    /// Options that move arms only.
    pub arm_only: Probability,
    /// Options that move the base only.
    pub base_only: Probability,
    /// Options that move the base and arms.
    pub mixed: Probability,
}

impl Priors {
    /// The paper's values: 0.99, 0.90, 0.75.
    pub const PAPER: Self = Self {
        arm_only: Probability::from_const(0.99),
        base_only: Probability::from_const(0.90),
        mixed: Probability::from_const(0.75),
    };

    /// m(e) for an option by which joint groups it moves.
    pub fn prior(&self, moves_base: bool, moves_arm: bool) -> Result<Probability, PriorError> {
        match (moves_base, moves_arm) {
            (false, true) => Ok(self.arm_only),
            (true, false) => Ok(self.base_only),
            (true, true) => Ok(self.mixed),
            (false, false) => Err(PriorError::EmptyOption),
        }
    }
}

impl Default for Priors {
    fn default() -> Self {
        Self::PAPER
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_defaults_by_option() {
        let priors = Priors::default();
        assert_eq!(priors.prior(false, true).map(Probability::get), Ok(0.99));
        assert_eq!(priors.prior(true, false).map(Probability::get), Ok(0.90));
        assert_eq!(priors.prior(true, true).map(Probability::get), Ok(0.75));
        assert_eq!(priors.prior(false, false), Err(PriorError::EmptyOption));
    }

    #[test]
    fn deserialises_partially_and_rejects_unknown_or_invalid() {
        let priors: Priors = toml::from_str("mixed = 0.5").expect("valid");
        assert_eq!(priors.mixed.get(), 0.5);
        assert_eq!(priors.arm_only.get(), 0.99);
        assert!(toml::from_str::<Priors>("arms = 0.5").is_err());
        assert!(toml::from_str::<Priors>("base_only = 1.2").is_err());
    }
}
