//! Shared test fixtures: random MDPs shaped like the ones a task motion multigraph for the PR2
//! produces, for this crate's tests and benchmarks and for dependants' (enable the `testing`
//! feature in `[dev-dependencies]`). Not part of the library proper: it is compiled only for
//! tests or with that feature, and it is the one place in this crate that names a robot.
//!
//! States `v0 … v{n−3}` form a chain-like DAG (each state has the next one and, sometimes, one
//! more state a little further on as task successors), then a terminal `goal` and a terminal
//! `Fail`. Every non-terminal state has one action per planning option (up to the PR2's seven:
//! every non-empty subset of base, left arm, right arm). An option is feasible for a state with
//! probability `feasible_fraction`; a feasible action follows Eq. 1–3 of Şucan & Kavraki with
//! randomly drawn planning records (solved with probability ½, p ∈ [0.1, 1], time spent ∈
//! [0, 5]), an infeasible one sends all its mass to `Fail`. Optional back edges make it cyclic.

use crate::Mdp;
use crate::model::{MdpBuilder, MdpError, Normalization, Outcome, StateId};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The PR2's planning options (name, dimension), as actions.
pub const PR2_OPTIONS: [(&str, usize); 7] = [
    ("base", 3),
    ("left_arm", 7),
    ("right_arm", 7),
    ("base+left_arm", 10),
    ("base+right_arm", 10),
    ("left_arm+right_arm", 14),
    ("base+left_arm+right_arm", 17),
];

/// An [`Outcome`] from its three values, the short form tests write outcomes in.
pub fn outcome(to: StateId, probability: f64, reward: f64) -> Outcome {
    Outcome {
        to,
        probability,
        reward,
    }
}

/// Reward for entering `Fail` (Eq. 3).
pub const FAIL_REWARD: f64 = -10_000.0;

/// Parameters of a random TMM-shaped MDP.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TmmShape {
    /// Number of states, including `goal` and `Fail`; at least 3.
    pub states: usize,
    /// Actions per non-terminal state, 1 to 7 (the first ones of [`PR2_OPTIONS`]).
    pub actions: usize,
    /// Probability that an option is feasible for a state.
    pub feasible_fraction: f64,
    /// Probability that a state has a second task successor.
    pub branching: f64,
    /// Probability that a state also has a successor before it (0 keeps the MDP acyclic).
    pub back_edges: f64,
    /// Seed of the ChaCha8 generator; the same shape always gives the same MDP.
    pub seed: u64,
}

impl TmmShape {
    /// An acyclic shape with seven actions and about nine transitions per state.
    pub fn acyclic(states: usize, seed: u64) -> Self {
        Self {
            states,
            actions: PR2_OPTIONS.len(),
            feasible_fraction: 0.19,
            branching: 0.5,
            back_edges: 0.0,
            seed,
        }
    }

    /// Like [`TmmShape::acyclic`], but one state in five also leads back to an earlier state.
    pub fn cyclic(states: usize, seed: u64) -> Self {
        Self {
            back_edges: 0.2,
            ..Self::acyclic(states, seed)
        }
    }

    /// Fills a builder with the MDP's states and actions.
    pub fn builder(&self) -> Result<MdpBuilder, MdpError> {
        let n = self.states.max(3);
        let actions = self.actions.clamp(1, PR2_OPTIONS.len());
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let mut builder = MdpBuilder::with_capacity(n, n * actions, n * 10);
        let inner = n - 2;
        let mut ids = Vec::with_capacity(n);
        for i in 0..inner {
            ids.push(builder.add_state(format!("v{i}"), false)?);
        }
        let goal = builder.add_state("goal", true)?;
        let fail = builder.add_state("Fail", true)?;
        ids.push(goal);
        let mut successors: Vec<StateId> = Vec::with_capacity(3);
        let mut outcomes: Vec<Outcome> = Vec::with_capacity(4);
        for i in 0..inner {
            successors.clear();
            successors.push(ids[i + 1]);
            if rng.random_bool(self.branching) {
                let far = rng.random_range(i + 2..=i + 8).min(inner);
                if far != i + 1 {
                    successors.push(ids[far]);
                }
            }
            if i > 0 && rng.random_bool(self.back_edges) {
                successors.push(ids[rng.random_range(i.saturating_sub(8)..i)]);
            }
            for &(name, dimension) in &PR2_OPTIONS[..actions] {
                outcomes.clear();
                if rng.random_bool(self.feasible_fraction) {
                    let prior = prior_probability(name);
                    let mut fail_probability = 0.0;
                    for &to in &successors {
                        let (probability, reward) = edge_record(&mut rng, prior, dimension);
                        fail_probability += 1.0 - probability;
                        outcomes.push(Outcome {
                            to,
                            probability,
                            reward,
                        });
                    }
                    outcomes.push(Outcome {
                        to: fail,
                        probability: fail_probability,
                        reward: FAIL_REWARD,
                    });
                } else {
                    outcomes.push(Outcome {
                        to: fail,
                        probability: 1.0,
                        reward: FAIL_REWARD,
                    });
                }
                builder.add_action(ids[i], name, outcomes.iter().copied())?;
            }
        }
        Ok(builder)
    }

    /// Builds the MDP (normalising rows, as the paper does).
    pub fn build(&self) -> Result<Mdp, MdpError> {
        self.builder()?.build(Normalization::Normalize)
    }
}

/// m(e): 0.99 for one arm, 0.90 for the base alone, 0.75 otherwise.
fn prior_probability(option: &str) -> f64 {
    match option {
        "left_arm" | "right_arm" => 0.99,
        "base" => 0.90,
        _ => 0.75,
    }
}

/// T(s, a, s') and R(s, a, s') of Eq. 1 and 3 for a randomly drawn planning record, with the
/// paper's constants (P_C = 0.5, ξ = 0.05, α = 10, β = 1000, h = ½, dim(X) = 17).
fn edge_record(rng: &mut ChaCha8Rng, prior: f64, dimension: usize) -> (f64, f64) {
    const TRUST: f64 = 0.5;
    let dimension = dimension as f64;
    if rng.random_bool(0.5) {
        let p: f64 = rng.random_range(0.1..=1.0);
        let r0 = 1000.0 * (1.0 / (1.0 + (-10.0 * (p - TRUST)).exp()) - 0.5);
        let d = if p > TRUST {
            17.0 - dimension
        } else {
            dimension
        };
        (prior * p, r0 * d)
    } else {
        let time_spent: f64 = rng.random_range(0.0..5.0);
        (prior * 0.5 / (1.0 + time_spent), -0.05 * dimension)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_are_deterministic_and_sized_as_documented() {
        let a = TmmShape::acyclic(2000, 7).build().unwrap();
        let b = TmmShape::acyclic(2000, 7).build().unwrap();
        assert_eq!(a.state_count(), 2000);
        assert_eq!(a.action_count(), 1998 * 7);
        assert_eq!(a.transition_count(), b.transition_count());
        assert_eq!(a.expected_rewards(), b.expected_rewards());
        let per_state = a.transition_count() as f64 / a.state_count() as f64;
        assert!(
            (8.0..10.0).contains(&per_state),
            "{per_state} transitions per state"
        );
        assert!(a.is_acyclic());
        assert!(!TmmShape::cyclic(2000, 7).build().unwrap().is_acyclic());
    }
}
