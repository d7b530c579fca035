//! Invariants of normalisation and of the solvers on random MDPs.

use mdp::testing::TmmShape;
use mdp::{
    Mdp, MdpBuilder, MdpError, MdpSolution, Normalization, Outcome, SolveError, SolveOptions,
    Solver, SolverWorkspace, bellman_residual, solve,
};
use proptest::prelude::*;

/// One action: (next state, weight, reward) per outcome.
type ActionSpec = Vec<(usize, f64, f64)>;

/// A random MDP description: per state, terminal or a list of actions, each a list of
/// (next state, weight, reward). The last state is always terminal.
#[derive(Clone, Debug)]
struct Spec {
    states: Vec<Option<Vec<ActionSpec>>>,
}

impl Spec {
    fn build(&self, scale: impl Fn(usize, usize) -> f64) -> Mdp {
        let mut b = MdpBuilder::new();
        let ids: Vec<_> = self
            .states
            .iter()
            .enumerate()
            .map(|(i, actions)| b.add_state(format!("s{i}"), actions.is_none()).unwrap())
            .collect();
        for (i, actions) in self.states.iter().enumerate() {
            for (a, outcomes) in actions.iter().flatten().enumerate() {
                let c = scale(i, a);
                let outcomes = outcomes.iter().map(|&(to, w, r)| Outcome {
                    to: ids[to],
                    probability: c * w,
                    reward: r,
                });
                b.add_action(ids[i], &format!("a{a}"), outcomes).unwrap();
            }
        }
        b.build(Normalization::Normalize).unwrap()
    }
}

/// Random MDPs with 2–10 states; `acyclic` sends every transition to a later state.
fn spec(acyclic: bool) -> impl Strategy<Value = Spec> {
    (2usize..10).prop_flat_map(move |n| {
        let state = move |i: usize| {
            let last = i + 1 == n;
            let lowest = if acyclic { i + 1 } else { 0 };
            let outcome = (lowest.min(n - 1)..n, 0.01f64..5.0, -10.0f64..10.0);
            let action = prop::collection::vec(outcome, 1..4);
            let actions = prop::collection::vec(action, 1..4);
            (any::<bool>(), actions).prop_map(move |(terminal, actions)| {
                (!(last || (terminal && !acyclic))).then_some(actions)
            })
        };
        (0..n)
            .map(state)
            .collect::<Vec<_>>()
            .prop_map(|states| Spec { states })
    })
}

fn options(solver: Solver) -> SolveOptions {
    SolveOptions {
        gamma: 0.9,
        epsilon: 1e-9,
        max_iterations: 100_000,
        solver,
    }
}

fn row_sums(mdp: &Mdp) -> Vec<f64> {
    mdp.states()
        .flat_map(|s| mdp.actions_of(s))
        .map(|a| mdp.outcomes(a).map(|o| o.probability).sum())
        .collect()
}

/// Values within `tolerance`, and each policy's action optimal up to `tolerance` (ties allowed).
fn assert_agree(
    mdp: &Mdp,
    reference: &MdpSolution,
    other: &MdpSolution,
    gamma: f64,
    tolerance: f64,
) {
    for s in mdp.states() {
        let (a, b) = (reference.value(s), other.value(s));
        assert!(
            (a - b).abs() < tolerance,
            "{:?} V {a} vs {b} ({})",
            s,
            other.solver
        );
        match (reference.action(s), other.action(s)) {
            (None, None) => {}
            (Some(x), Some(y)) => {
                let qx = mdp.q_value(x, &reference.values, gamma);
                let qy = mdp.q_value(y, &reference.values, gamma);
                assert!((qx - qy).abs() < tolerance, "{s:?} Q {qx} vs {qy}");
            }
            mismatch => panic!("{s:?}: terminal disagreement {mismatch:?}"),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn normalised_rows_sum_to_one(spec in spec(false)) {
        let mdp = spec.build(|_, _| 1.0);
        for sum in row_sums(&mdp) {
            prop_assert!((sum - 1.0).abs() <= 1e-12, "row sum {sum}");
        }
        for s in mdp.states() {
            for a in mdp.actions_of(s) {
                for o in mdp.outcomes(a) {
                    prop_assert!((0.0..=1.0).contains(&o.probability));
                }
            }
        }
    }

    #[test]
    fn normalising_twice_changes_nothing(spec in spec(false)) {
        let once = spec.build(|_, _| 1.0);
        let mut b = MdpBuilder::new();
        for s in once.states() {
            b.add_state(once.state_name(s), once.is_terminal(s)).unwrap();
        }
        for s in once.states() {
            for a in once.actions_of(s) {
                b.add_action(s, once.action_name(a), once.outcomes(a)).unwrap();
            }
        }
        let twice = b.build(Normalization::Normalize).unwrap();
        let (p1, p2) = (once.transition_matrix().val(), twice.transition_matrix().val());
        prop_assert_eq!(p1.len(), p2.len());
        for (x, y) in p1.iter().zip(p2) {
            prop_assert!((x - y).abs() <= 2.0 * f64::EPSILON, "{x} vs {y}");
        }
        prop_assert_eq!(once.reward_matrix().val(), twice.reward_matrix().val());
    }

    #[test]
    fn scaling_a_row_before_normalising_changes_nothing(
        spec in spec(false),
        factors in prop::collection::vec(1e-3f64..1e3, 40),
    ) {
        let plain = spec.build(|_, _| 1.0);
        let scaled = spec.build(|s, a| factors[(3 * s + a) % factors.len()]);
        for (x, y) in plain.transition_matrix().val().iter().zip(scaled.transition_matrix().val()) {
            prop_assert!((x - y).abs() <= 1e-12, "{x} vs {y}");
        }
    }

    #[test]
    fn all_solvers_agree_on_acyclic_mdps(spec in spec(true), gamma in 0.5f64..=1.0) {
        let mdp = spec.build(|_, _| 1.0);
        prop_assert!(mdp.is_acyclic());
        let exact = solve(&mdp, &SolveOptions { gamma, ..options(Solver::BackwardInduction) }).unwrap();
        prop_assert!(bellman_residual(&mdp, &exact.values, gamma).unwrap() < 1e-9);
        for solver in [Solver::Auto, Solver::ValueIteration, Solver::GaussSeidel, Solver::PolicyIteration] {
            let solution = solve(&mdp, &SolveOptions { gamma, ..options(solver) }).unwrap();
            prop_assert!(solution.converged, "{} did not converge", solver);
            assert_agree(&mdp, &exact, &solution, gamma, 1e-6);
        }
    }

    #[test]
    fn all_solvers_agree_on_cyclic_mdps(spec in spec(false)) {
        let mdp = spec.build(|_, _| 1.0);
        let gamma = 0.9;
        let reference = solve(&mdp, &options(Solver::PolicyIteration)).unwrap();
        prop_assert!(reference.converged);
        for solver in [Solver::Auto, Solver::ValueIteration, Solver::GaussSeidel] {
            let solution = solve(&mdp, &options(solver)).unwrap();
            prop_assert!(solution.converged);
            prop_assert!(bellman_residual(&mdp, &solution.values, gamma).unwrap() < 1e-6);
            assert_agree(&mdp, &reference, &solution, gamma, 1e-6);
        }
        let dag = solve(&mdp, &options(Solver::BackwardInduction));
        match mdp.cycle() {
            None => prop_assert!(dag.is_ok()),
            Some(cycle) => {
                let on_cycle = matches!(&dag, Err(SolveError::Cyclic { index, .. }) if *index == cycle[0].index());
                prop_assert!(on_cycle, "{:?}", dag);
                // Each state of the reported cycle reaches the next with positive probability.
                for (i, &s) in cycle.iter().enumerate() {
                    let next = cycle[(i + 1) % cycle.len()];
                    prop_assert!(mdp.actions_of(s).any(|a| mdp.probability(a, next) > 0.0));
                }
            }
        }
    }
}

/// One in-place update: a row (modulo the row count), new weights and rewards for its pattern
/// (cycled to its length; weight 0 makes a transition impossible), and whether to toggle the
/// row's action on or off instead.
type Update = (usize, Vec<f64>, Vec<f64>, bool);

fn updates() -> impl Strategy<Value = Vec<Update>> {
    let weight = prop_oneof![Just(0.0), 0.01f64..5.0];
    let update = (
        0usize..64,
        prop::collection::vec(weight, 1..5),
        prop::collection::vec(-10.0f64..10.0, 1..5),
        prop::bool::weighted(0.2),
    );
    prop::collection::vec(update, 1..16)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// `set_outcome_values` stores what `set_outcomes` stores, and `resolve` after any
    /// sequence of in-place updates gives bit for bit the values and policy of a full solve.
    #[test]
    fn in_place_updates_and_incremental_solves_are_exact(
        spec in spec(true),
        updates in updates(),
        gamma in 0.5f64..=1.0,
    ) {
        let mut mdp = spec.build(|_, _| 1.0);
        let rows: Vec<_> = mdp.states().flat_map(|s| mdp.actions_of(s)).collect();
        prop_assume!(!rows.is_empty());
        let options = SolveOptions { gamma, ..options(Solver::Auto) };
        let mut workspace = SolverWorkspace::new();
        workspace.resolve(&mdp, &options).unwrap();
        for (row, weights, rewards, toggle) in updates {
            let action = rows[row % rows.len()];
            if toggle {
                let enabled = mdp.is_action_enabled(action);
                mdp.set_action_enabled(action, !enabled).unwrap();
            } else {
                let pattern: Vec<_> = mdp.outcomes(action).map(|o| o.to).collect();
                let p: Vec<f64> = (0..pattern.len()).map(|k| weights[k % weights.len()]).collect();
                let r: Vec<f64> = (0..pattern.len()).map(|k| rewards[k % rewards.len()]).collect();
                let mut reference = mdp.clone();
                let mut outcomes: Vec<Outcome> = pattern
                    .iter()
                    .zip(p.iter().zip(&r))
                    .map(|(&to, (&probability, &reward))| Outcome { to, probability, reward })
                    .rev()
                    .collect();
                let by_outcomes = reference.set_outcomes(action, &mut outcomes, Normalization::Normalize);
                let before: Vec<_> = mdp.outcomes(action).collect();
                let by_values = mdp.set_outcome_values(action, &p, &r, Normalization::Normalize);
                match (by_outcomes, by_values) {
                    (Ok(()), Ok(())) => {
                        prop_assert_eq!(mdp.transition_matrix().val(), reference.transition_matrix().val());
                        prop_assert_eq!(mdp.reward_matrix().val(), reference.reward_matrix().val());
                        prop_assert_eq!(mdp.expected_rewards(), reference.expected_rewards());
                        prop_assert_eq!(mdp.reverse_topological_order(), reference.reverse_topological_order());
                    }
                    (Err(MdpError::ZeroSumRow { .. }), Err(MdpError::ZeroSumRow { .. })) => {
                        prop_assert_eq!(mdp.outcomes(action).collect::<Vec<_>>(), before);
                    }
                    other => prop_assert!(false, "{:?}", other),
                }
            }
            let kept = workspace.resolve(&mdp, &options).unwrap();
            let full = solve(&mdp, &options).unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            prop_assert_eq!(bits(&kept.values), bits(&full.values));
            prop_assert_eq!(&kept.policy, &full.policy);
            prop_assert_eq!(kept.solver, full.solver);
        }
    }
}

#[test]
fn resolve_starts_afresh_for_another_mdp_gamma_or_a_cycle() {
    let acyclic = TmmShape::acyclic(40, 3).build().unwrap();
    let mut other = acyclic.clone();
    let first = other
        .states()
        .flat_map(|s| other.actions_of(s))
        .next()
        .unwrap();
    other.set_action_enabled(first, false).unwrap();
    let cyclic = TmmShape::cyclic(40, 4).build().unwrap();
    let mut workspace = SolverWorkspace::new();
    for (mdp, gamma) in [
        (&acyclic, 0.95),
        (&other, 0.95),
        (&acyclic, 0.95),
        (&acyclic, 0.8),
        (&cyclic, 0.95),
        (&acyclic, 0.95),
    ] {
        let options = SolveOptions {
            gamma,
            ..options(Solver::Auto)
        };
        let kept = workspace.resolve(mdp, &options).unwrap();
        let full = solve(mdp, &options).unwrap();
        assert_eq!(kept.values, full.values);
        assert_eq!(kept.policy, full.policy);
        assert_eq!(kept.solver, full.solver);
    }
    let bad = SolveOptions {
        gamma: 2.0,
        ..options(Solver::Auto)
    };
    assert_eq!(
        workspace.resolve(&acyclic, &bad).unwrap_err(),
        SolveError::BadGamma(2.0)
    );
}

#[test]
fn solvers_agree_on_tmm_shaped_mdps() {
    for shape in [TmmShape::acyclic(300, 1), TmmShape::cyclic(300, 2)] {
        let mdp = shape.build().unwrap();
        let reference = solve(&mdp, &options(Solver::PolicyIteration)).unwrap();
        assert!(reference.converged);
        for solver in Solver::ALL {
            let solution = match solve(&mdp, &options(solver)) {
                Err(SolveError::Cyclic { .. }) if !mdp.is_acyclic() => continue,
                result => result.unwrap(),
            };
            assert!(solution.converged, "{solver}");
            assert_agree(&mdp, &reference, &solution, 0.9, 1e-5);
        }
    }
}
