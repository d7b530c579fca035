//! The run measurements beyond the paper's five: `prob_with_priors`, `reroutes`,
//! `pct_value_iteration`, and HaveSolution answered by any recorded chain, under the
//! deterministic budget with fixed seeds.

use stamp_core::problem::HaveSolution;
use stamp_core::{Problem, RunOverrides, RunReport, SelectorKind, solve};
use std::path::Path;

const ITERATIONS: u64 = 300;
const SEEDS: [u64; 3] = [1, 2, 3];

fn motivating() -> Problem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/motivating/problem.toml");
    Problem::load(&path).expect("the motivating fixture loads")
}

fn run_with(
    problem: &Problem,
    selector: SelectorKind,
    seed: u64,
    tune: impl FnOnce(&mut RunOverrides),
) -> RunReport {
    let mut overrides = RunOverrides {
        selector: Some(selector),
        seed: Some(seed),
        iterations: Some(ITERATIONS),
        ..RunOverrides::default()
    };
    tune(&mut overrides);
    solve(problem, &overrides).unwrap_or_else(|e| panic!("{selector} seed {seed}: {e}"))
}

fn run(problem: &Problem, selector: SelectorKind, seed: u64) -> RunReport {
    run_with(problem, selector, seed, |_| {})
}

/// m(e) of a solution plan, from the groups it moves.
fn prior(problem: &Problem, space: &[String]) -> f64 {
    let base = space.iter().any(|g| g == "base");
    let p = &problem.priors;
    match (base, space.len()) {
        (true, 1) => p.base_only.get(),
        (true, _) => p.mixed.get(),
        (false, _) => p.arm_only.get(),
    }
}

#[test]
fn prob_with_priors_weights_each_plan_by_its_prior_and_length() {
    let problem = motivating();
    for selector in [SelectorKind::Dijkstra, SelectorKind::Mdp] {
        for seed in SEEDS {
            let report = run(&problem, selector, seed);
            let solution = report.solution.as_ref().expect("solved");
            let (mut weighted, mut length) = (0.0, 0.0);
            for e in &solution.edges {
                weighted += prior(&problem, &e.space) * e.probability * e.length;
                length += e.length;
            }
            let expected = weighted / length;
            let got = report.metrics.prob_with_priors.unwrap();
            assert!(
                (got - expected).abs() < 1e-12,
                "{selector} seed {seed}: {got} vs {expected}"
            );
            // Every prior is below 1: the weighted prob is below the raw one, and at least
            // the smallest prior's share of it.
            let prob = report.metrics.prob.unwrap();
            assert!(got < prob && got >= 0.75 * prob - 1e-12, "{got} vs {prob}");
        }
    }
}

#[test]
fn reroutes_count_proposals_that_differ_from_the_one_before() {
    let problem = motivating();
    let mut any = false;
    for selector in [SelectorKind::Dijkstra, SelectorKind::Mdp] {
        for seed in SEEDS {
            let report = run_with(&problem, selector, seed, |o| o.record_slices = true);
            let m = &report.metrics;
            assert!(m.reroutes < m.selections, "{selector} seed {seed}");
            // The log shows each proposal that led to a slice (a retry repeats its proposal);
            // the accepted last proposal has no slice and may differ from the one before.
            let shown: Vec<_> = report
                .slices
                .iter()
                .filter(|s| !s.retry)
                .map(|s| &s.proposal)
                .collect();
            let changes = shown.windows(2).filter(|w| w[0] != w[1]).count() as u64;
            assert!(
                changes <= m.reroutes && m.reroutes <= changes + 1,
                "{selector} seed {seed}: {changes} changes in the log, {} reroutes",
                m.reroutes
            );
            any |= m.reroutes > 0;
            // Keeping the log changes no measurement.
            assert_eq!(
                run(&problem, selector, seed).metrics.reroutes,
                m.reroutes,
                "{selector} seed {seed}"
            );
        }
    }
    assert!(any, "some run on motivating changes its proposal");
}

#[test]
fn value_iteration_pct_is_measured_only_when_asked_and_changes_nothing_else() {
    let problem = motivating();
    for seed in SEEDS {
        let plain = run(&problem, SelectorKind::Mdp, seed);
        assert_eq!(plain.metrics.pct_value_iteration, None);
        let measured = run_with(&problem, SelectorKind::Mdp, seed, |o| {
            o.value_iteration_pct = true
        });
        let vi = measured.metrics.pct_value_iteration.expect("measured");
        assert!(vi > 0.0 && vi.is_finite(), "seed {seed}: {vi}");
        assert_eq!(measured.solution, plain.solution, "seed {seed}");
        let (a, b) = (&measured.metrics, &plain.metrics);
        assert_eq!(
            (a.slices, a.selections, a.reroutes, a.plans_found, a.prob),
            (b.slices, b.selections, b.reroutes, b.plans_found, b.prob),
            "seed {seed}"
        );
        for selector in [SelectorKind::MdpPaper, SelectorKind::MdpLookahead] {
            let report = run_with(&problem, selector, seed, |o| o.value_iteration_pct = true);
            assert!(report.metrics.pct_value_iteration.is_some(), "{selector}");
        }
        let dijkstra = run_with(&problem, SelectorKind::Dijkstra, seed, |o| {
            o.value_iteration_pct = true
        });
        assert_eq!(dijkstra.metrics.pct_value_iteration, None);
    }
}

#[test]
fn any_chain_returns_as_soon_as_a_chain_of_plans_reaches_the_goal() {
    let proposal = motivating();
    let mut any_chain = proposal.clone();
    any_chain.parameters.have_solution = HaveSolution::AnyChain;
    let mut earlier = false;
    for selector in [SelectorKind::Dijkstra, SelectorKind::Mdp] {
        for seed in SEEDS {
            let by_proposal = run(&proposal, selector, seed);
            let by_chain = run(&any_chain, selector, seed);
            let solution = by_chain.solution.as_ref().expect("solved");
            assert_eq!(solution.task_path().first(), Some(&"ROOT"));
            assert_eq!(solution.task_path().last(), Some(&"r2"));
            assert!(!by_chain.metrics.fallback);
            // The two runs agree until the first complete chain, where any_chain stops.
            assert!(
                by_chain.metrics.slices <= by_proposal.metrics.slices,
                "{selector} seed {seed}"
            );
            earlier |= by_chain.metrics.slices < by_proposal.metrics.slices;
        }
    }
    // The MDP declines the direct plan of 0.1 and goes on to the detour; any_chain does not.
    assert!(earlier, "any_chain stops earlier in some run");
}
