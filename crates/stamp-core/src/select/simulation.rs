//! Algorithm 1 simulated on records alone, with each selector as the planner builds it: which
//! selectors complete where others do, and why the paper's Fail reward can stall.

use super::dijkstra::Dijkstra;
use super::guarded::GuardedMdp;
use super::incremental::Extraction;
use super::model::{build_mdp, largest_transition_reward, reward_r0, with_dominant_fail};
use super::plain::{FailReward, PlainMdp};
use super::testing::{edge, layered, paper, priors};
use super::{MdpParameters, RunProgress, SelectorSetup, TaskPathSelector};
use crate::problem::Parameters;
use mdp::SolveOptions;
use proptest::prelude::*;
use tmm_graph::{EdgeId, Tmm};

/// The MDP constants with Fail dominant.
fn dominant_params(tmm: &Tmm<()>) -> MdpParameters {
    with_dominant_fail(tmm, &paper())
}

/// What planning an edge will show, for a simulated Algorithm 1.
#[derive(Debug, Clone, Copy)]
enum Oracle {
    /// Never a plan.
    Impossible,
    /// Infeasible at once (a held group violates the target).
    Infeasible,
    /// A plan of this probability after this many failed slices.
    Solvable(u32, f64),
}

fn oracle() -> impl Strategy<Value = Oracle> {
    prop_oneof![
        3 => Just(Oracle::Impossible),
        1 => Just(Oracle::Infeasible),
        4 => (0u32..6, 0.05f64..=1.0).prop_map(|(k, p)| Oracle::Solvable(k, p)),
    ]
}

/// Which selector a simulated run uses.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Sim {
    Dijkstra,
    /// The paper's MDP and extraction (`mdp-paper`).
    Paper,
    /// Fail dominant, path by contribution (`mdp-dominant`).
    Dominant,
    /// The paper's until `STALL_PROPOSALS` proposals in a row found no plan, then Fail
    /// dominant until one does (`mdp`).
    Guarded,
}

/// The selector a simulated run uses, built as the planner builds it.
fn selector(sim: Sim, setup: &SelectorSetup<'_, ()>) -> Box<dyn TaskPathSelector<()>> {
    match sim {
        Sim::Dijkstra => Box::new(Dijkstra::new(setup).unwrap()),
        Sim::Paper => Box::new(PlainMdp::new(setup, Extraction::Paper, FailReward::AsGiven)),
        Sim::Dominant => Box::new(PlainMdp::new(
            setup,
            Extraction::Contribution,
            FailReward::Dominant,
        )),
        Sim::Guarded => Box::new(GuardedMdp::new(setup).unwrap()),
    }
}

/// Algorithm 1 on records alone, with chain records' progress-first walk: propose, plan the
/// first edge whose pair has no plan (or, if every pair has one, the first edge without a
/// plan) for one slice of 0.5 as `oracles` say. The slices until a proposed path has a plan
/// on every edge, `limit` if only a chain with other options' plans reached a goal (the
/// fallback), or `None`.
fn simulate(tmm: &mut Tmm<()>, oracles: &[Oracle], sim: Sim, limit: usize) -> Option<usize> {
    let pri = priors(tmm);
    let parameters = Parameters::default();
    let bounds = vec![1.0; tmm.task_graph().edge_count()];
    let setup = SelectorSetup {
        tmm,
        priors: &pri,
        plan_bounds: &bounds,
        parameters: &parameters,
    };
    let mut selector = selector(sim, &setup);
    let mut progress = RunProgress {
        max_time: limit as f64 * 0.5,
        slice: 0.5,
        ..RunProgress::default()
    };
    let mut fallback = false;
    for slice in 0..limit {
        progress.spent = slice as f64 * 0.5;
        let path = selector.propose(tmm, progress).unwrap()?;
        let open = |e: &EdgeId| !tmm.edge(*e).unwrap().record().solved;
        let crossed = |e: &EdgeId| {
            let (from, to) = tmm.endpoints(*e).unwrap();
            tmm.pair_solved(from, to)
        };
        let gap = match path.iter().find(|e| open(e) && !crossed(e)) {
            Some(&gap) => gap,
            None => match path.iter().find(|e| open(e)) {
                Some(&exploring) => {
                    fallback = true;
                    exploring
                }
                None => return Some(slice),
            },
        };
        let record = *tmm.edge(gap).unwrap().record();
        match oracles[gap.index() % oracles.len()] {
            Oracle::Infeasible => tmm.mark_infeasible(gap).unwrap(),
            Oracle::Solvable(k, p) if record.attempts >= k => {
                tmm.record_attempt(gap, 0.5).unwrap();
                tmm.record_plan(gap, p, 1.0).unwrap();
                progress.plans_found += 1;
            }
            _ => tmm.record_attempt(gap, 0.5).unwrap(),
        }
    }
    fallback.then_some(limit)
}

/// The shape of `tuck-a`: a pair whose only plan is dark makes every option's success on it
/// worth R⁰(p)·dim(a) ≈ −480·dim(a), less than the paper's Fail after a discounted future.
fn dark_pair_tmm() -> (Tmm<()>, EdgeId) {
    let mut tmm = layered(5, &[]);
    let dark = edge(&tmm, "v1", "v2", "base+left_arm+right_arm");
    tmm.record_plan(edge(&tmm, "v0", "v1", "base"), 1.0, 5.0)
        .unwrap();
    tmm.record_plan(dark, 0.16, 5.0).unwrap();
    let failing = edge(&tmm, "v1", "v2", "base+left_arm");
    (tmm, failing)
}

#[test]
fn with_the_papers_fail_reward_a_success_can_be_worth_less_than_failing() {
    let (tmm, _) = dark_pair_tmm();
    let pri = priors(&tmm);
    for (params, worse_than_fail) in [(paper(), true), (dominant_params(&tmm), false)] {
        let model = build_mdp(&tmm, &pri, &params).unwrap();
        let options = SolveOptions {
            gamma: params.gamma,
            ..SolveOptions::default()
        };
        let solution = mdp::solve(&model.mdp, &options).unwrap();
        let v1 = model.mdp.state_id("v1").unwrap();
        let v2 = model.mdp.state_id("v2").unwrap();
        let action = model.mdp.action_id(v1, "base+left_arm").unwrap();
        let success = model.mdp.outcomes(action).find(|o| o.to == v2).unwrap();
        let worth = success.reward + params.gamma * solution.value(v2);
        assert_eq!(worth < params.fail_reward, worse_than_fail, "{worth}");
    }
}

#[test]
fn on_a_chain_of_dark_pairs_the_papers_mdp_accepts_no_proposal() {
    // A chain of five vertices where one option per pair is solvable, and only dark (0.05):
    // the paper's MDP settles on options that never plan, since failing is worth more
    // than a dark success, and never accepts a proposal; Dijkstra does.
    use Oracle::*;
    let oracles = [
        Impossible,
        Impossible,
        Impossible,
        Solvable(0, 0.05),
        Impossible,
    ];
    let tmm = layered(5, &[]);
    let run = |sim| simulate(&mut tmm.clone(), &oracles, sim, 400);
    let accepted = |slices: Option<usize>| slices.is_some_and(|n| n < 400);
    assert!(accepted(run(Sim::Dijkstra)));
    // Every option but one per pair is impossible and that one dark, so the MDPs explore
    // long; the chain of dark plans is there by the end all the same.
    assert!(run(Sim::Guarded).is_some());
    assert!(run(Sim::Dominant).is_some());
    // Only the fallback: a chain of other options' plans, no proposal accepted.
    assert_eq!(run(Sim::Paper), Some(400));
}

#[test]
fn with_dominant_fail_changes_only_the_fail_reward_and_gamma() {
    let p = paper();
    let tmm = layered(5, &[(0, 1)]);
    let dominant = with_dominant_fail(&tmm, &p);
    // Four edges on the longest task path; R⁰(0) · 17 is the largest |R|.
    let largest = reward_r0(0.0, &p).abs() * 17.0;
    assert!((largest_transition_reward(&p, 17) - largest).abs() < 1e-9);
    assert!((dominant.fail_reward + 1e6 * 4.0 * largest).abs() < 1e-3);
    // Any failing run (at most 4 · largest collected) is below any successful one.
    assert!(dominant.fail_reward + 4.0 * largest < -4.0 * largest);
    assert_eq!(dominant.gamma, 1.0);
    let restored = MdpParameters {
        fail_reward: p.fail_reward,
        gamma: p.gamma,
        ..dominant
    };
    assert_eq!(restored, p);
    // A fail reward already lower is kept.
    let deep = MdpParameters {
        fail_reward: -1e15,
        ..p
    };
    assert_eq!(with_dominant_fail(&tmm, &deep).fail_reward, -1e15);
}

proptest! {
    // A fixed seed: the same cases on every run.
    #![proptest_config(ProptestConfig {
        cases: 256,
        rng_seed: proptest::test_runner::RngSeed::Fixed(12),
        ..ProptestConfig::default()
    })]

    /// Algorithm 1 with the default MDP selector (and with Fail dominant throughout)
    /// completes whenever it does with Dijkstra,
    /// on random layered task graphs with edges that are impossible, infeasible, or solvable
    /// after a few slices.
    #[test]
    fn the_default_mdp_completes_whenever_dijkstra_does(
        vertices in 3usize..8,
        extra in prop::collection::vec((0usize..8, 0usize..4), 0..6),
        oracles in prop::collection::vec(oracle(), 1..64),
    ) {
        const LIMIT: usize = 400;
        let tmm = layered(vertices, &extra);
        let dijkstra = simulate(&mut tmm.clone(), &oracles, Sim::Dijkstra, LIMIT);
        if dijkstra.is_some_and(|n| n < LIMIT) {
            for sim in [Sim::Dominant, Sim::Guarded] {
                let mdp = simulate(&mut tmm.clone(), &oracles, sim, LIMIT);
                prop_assert!(
                    mdp.is_some_and(|n| n < LIMIT),
                    "Dijkstra in {dijkstra:?} slices, {sim:?} not in {LIMIT}"
                );
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        rng_seed: proptest::test_runner::RngSeed::Fixed(13),
        ..ProptestConfig::default()
    })]

    /// Under a tight budget the default MDP selector accepts a proposal within it whenever
    /// Dijkstra accepts one within a quarter of it: the budget guard leaves the end of the
    /// budget to completing a chain, on long task graphs where exploring would take it all.
    #[test]
    fn under_a_tight_budget_the_default_mdp_completes_whenever_dijkstra_does_early(
        vertices in 3usize..16,
        extra in prop::collection::vec((0usize..16, 0usize..4), 0..12),
        oracles in prop::collection::vec(oracle(), 1..64),
        limit in 16usize..160,
    ) {
        let tmm = layered(vertices, &extra);
        let dijkstra = simulate(&mut tmm.clone(), &oracles, Sim::Dijkstra, limit);
        if dijkstra.is_some_and(|n| 4 * n < limit) {
            let mdp = simulate(&mut tmm.clone(), &oracles, Sim::Guarded, limit);
            prop_assert!(
                mdp.is_some_and(|n| n < limit),
                "Dijkstra in {dijkstra:?} slices, the default MDP not in {limit}"
            );
        }
    }
}
