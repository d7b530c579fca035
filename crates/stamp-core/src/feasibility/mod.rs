//! Probability of feasibility of a motion plan: the seam through which a recorded plan gets the
//! probability that Eq. 1–3 and the reported `prob` read, and the models that answer it.
//!
//! A model implements [`FeasibilityModel`] over the plan's full robot states and is built, once
//! per problem, by the constructor of its [`FEASIBILITY_MODELS`] entry from what a model may need
//! ([`FeasibilityInputs`]: the robot, its group layout, the scene, the problem's map). A problem
//! file chooses one by name (`[uncertainty] model`, default [`DEFAULT_MODEL`]). A model that
//! cannot rate a plan says why ([`FeasibilityError`]); the run reports it, never a made-up value.
//!
//! * [`ground_map`]: the darkest value of the ground-plane map under the base's path.

pub mod ground_map;

use crate::region::{GroupLayout, TaskRegion};
use collision::CollisionScene;
use pr2_model::RobotModel;
use std::fmt::Debug;
use std::sync::Arc;
use uncertainty::{FeasibilityMap, Probability};

/// The model a problem uses when its file names none.
pub const DEFAULT_MODEL: &str = "ground-map";

/// A plan's probability of feasibility, from its full robot states.
pub trait FeasibilityModel: Debug + Send + Sync {
    /// The probability that `plan` (full states, in order, at least one) can be executed.
    fn plan_probability(&self, plan: &[Vec<f64>]) -> Result<Probability, FeasibilityError>;

    /// An upper bound on the probability of any plan that starts or ends in `region` (a
    /// plan's probability can be no higher than at its ends). The default knows nothing: 1.
    /// Selectors read it as the most an edge without a plan can give (decisions.md D17).
    fn region_bound(&self, region: &TaskRegion) -> Probability {
        let _ = region;
        Probability::ONE
    }
}

/// What a feasibility model may be built from.
#[derive(Debug, Clone, Copy)]
pub struct FeasibilityInputs<'a> {
    /// The robot (its state layout, kinematics and collision shapes).
    pub robot: &'a Arc<RobotModel>,
    /// Where each planning group lives in the full state.
    pub layouts: &'a [GroupLayout],
    /// The static obstacles.
    pub scene: &'a Arc<CollisionScene>,
    /// The problem's ground-plane map of probability of feasibility.
    pub map: &'a Arc<FeasibilityMap>,
}

/// Why a model could not be built or could not rate a plan.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FeasibilityError {
    /// The map could not rate the plan's base path.
    #[error("plan probability: {0}")]
    Map(#[from] uncertainty::PlanProbabilityError),
    /// A plan state is shorter than the robot's full state.
    #[error("plan state {index} has {found} values, the robot's state {expected}")]
    StateLength {
        /// Position of the state in the plan.
        index: usize,
        /// Values the state has.
        found: usize,
        /// Values a full state has.
        expected: usize,
    },
}

/// Builds a feasibility model for one problem.
pub type FeasibilityConstructor =
    fn(&FeasibilityInputs<'_>) -> Result<Arc<dyn FeasibilityModel>, FeasibilityError>;

/// One feasibility model of the registry.
#[derive(Debug, Clone, Copy)]
pub struct FeasibilityEntry {
    /// The name used in problem files.
    pub name: &'static str,
    /// What it computes, in one line.
    pub about: &'static str,
    /// Its constructor.
    pub new: FeasibilityConstructor,
}

/// Every feasibility model: a new model is one file in this directory and one line here.
pub static FEASIBILITY_MODELS: &[FeasibilityEntry] = &[FeasibilityEntry {
    name: "ground-map",
    about: "the darkest map value under the base's path",
    new: |inputs| Ok(Arc::new(ground_map::GroundMap::new(inputs))),
}];

/// The entry of a model's name, or a message listing the names there are.
pub fn feasibility_model(name: &str) -> Result<&'static FeasibilityEntry, String> {
    FEASIBILITY_MODELS
        .iter()
        .find(|e| e.name == name)
        .ok_or_else(|| {
            let names: Vec<&str> = FEASIBILITY_MODELS.iter().map(|e| e.name).collect();
            format!(
                "unknown feasibility model '{name}' (expected one of {})",
                names.join(", ")
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_model_is_registered_and_unknown_names_list_the_known() {
        assert_eq!(
            feasibility_model(DEFAULT_MODEL).unwrap().name,
            DEFAULT_MODEL
        );
        assert_eq!(
            feasibility_model("noise").unwrap_err(),
            "unknown feasibility model 'noise' (expected one of ground-map)"
        );
        for (i, a) in FEASIBILITY_MODELS.iter().enumerate() {
            assert!(FEASIBILITY_MODELS[i + 1..].iter().all(|b| b.name != a.name));
        }
    }
}
