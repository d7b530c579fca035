//! Task selection that never stalls, end to end on the real PR2 under the deterministic budget:
//! problems of the shapes on which the paper's MDP ran to MaxT without a plan (tuck poses, a
//! vertex pair solved only by dark plans) and scored below Dijkstra (a layered task graph).

use stamp_core::runlog::SliceOutcome;
use stamp_core::{Problem, RecordsMode, RunOverrides, RunReport, SelectorKind, solve};
use std::path::{Path, PathBuf};

/// The budget the shapes were seen to fail with.
const ITERATIONS: u64 = 1000;
const SEEDS: [u64; 5] = [1, 2, 3, 4, 5];

fn problem(name: &str) -> Problem {
    let path: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/tests")
        .join(name);
    Problem::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn run(problem: &Problem, selector: SelectorKind, seed: u64) -> RunReport {
    let overrides = RunOverrides {
        selector: Some(selector),
        seed: Some(seed),
        iterations: Some(ITERATIONS),
        ..RunOverrides::default()
    };
    solve(problem, &overrides).unwrap_or_else(|e| panic!("{selector} seed {seed}: {e}"))
}

/// Solved by a proposal the selector accepted, not by the fallback at MaxT.
fn accepted(report: &RunReport) -> bool {
    report.solution.is_some() && !report.metrics.fallback
}

#[test]
fn the_default_selector_solves_the_tuck_shapes_for_every_seed() {
    for name in ["tuck-band.toml", "tuck-walls.toml"] {
        let problem = problem(name);
        for seed in SEEDS {
            let report = run(&problem, problem.parameters.selector, seed);
            assert!(
                accepted(&report),
                "{name} seed {seed}: {:?}",
                report.metrics
            );
            // Well before MaxT (120 slices of Δt = 0.5 s).
            assert!(report.metrics.slices < 60, "{name} seed {seed}");
        }
    }
}

#[test]
fn the_papers_mdp_accepts_no_proposal_on_a_tuck_shape() {
    // What the default avoids: the paper's MDP keeps proposing an option that cannot plan.
    let problem = problem("tuck-walls.toml");
    let report = run(&problem, SelectorKind::MdpPaper, 1);
    assert!(!accepted(&report), "{:?}", report.metrics);
}

fn mean_and_spread(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let variance = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, variance.sqrt())
}

#[test]
fn on_a_layered_task_graph_the_default_is_not_below_dijkstra() {
    let problem = problem("layers-disks.toml");
    let probs = |selector| -> Vec<f64> {
        SEEDS
            .iter()
            .map(|&seed| {
                let report = run(&problem, selector, seed);
                assert!(accepted(&report), "{selector} seed {seed}");
                report.metrics.prob.expect("solved")
            })
            .collect()
    };
    let (mdp, mdp_spread) = mean_and_spread(&probs(SelectorKind::Mdp));
    let (dijkstra, dijkstra_spread) = mean_and_spread(&probs(SelectorKind::Dijkstra));
    let spread = mdp_spread.max(dijkstra_spread);
    assert!(
        mdp >= dijkstra - spread,
        "MDP {mdp:.3} ± {mdp_spread:.3}, Dijkstra {dijkstra:.3} ± {dijkstra_spread:.3}"
    );
    // Its routes differ in brightness: the default finds the brighter one.
    assert!(
        mdp >= dijkstra + 0.1,
        "MDP {mdp:.3}, Dijkstra {dijkstra:.3}"
    );
}

#[test]
fn on_a_long_task_graph_the_default_completes_a_chain_within_the_budget() {
    // 30 layers of 8 vertices: exploring for brighter plans would take the whole budget and
    // leave no complete chain; the budget guard completes one, as Dijkstra does.
    let problem = problem("layers-30x8.toml");
    for seed in [1, 2, 3] {
        let dijkstra = run(&problem, SelectorKind::Dijkstra, seed);
        assert!(accepted(&dijkstra), "Dijkstra seed {seed}");
        let report = run(&problem, problem.parameters.selector, seed);
        assert!(accepted(&report), "seed {seed}: {:?}", report.metrics);
    }
}

#[test]
fn the_default_answers_with_the_brighter_chain_it_completed_while_exploring() {
    // Eq. 1–3 weigh each edge's chance of failing: having completed the fourteen edges through
    // the rooms, the MDP goes on to accept the dark direct edge, as Dijkstra does. The run holds
    // both chains and answers with the more probable one (D23). Some seeds accept the direct
    // edge before exploring at all, so the bar is on the mean, as in the sweeps.
    let problem = problem("office-rooms.toml");
    let mean_prob = |selector| {
        let probs: Vec<f64> = SEEDS
            .iter()
            .map(|&seed| {
                let report = run(&problem, selector, seed);
                assert!(
                    accepted(&report),
                    "{selector} seed {seed}: {:?}",
                    report.metrics
                );
                report.metrics.prob.expect("solved")
            })
            .collect();
        mean_and_spread(&probs).0
    };
    let (mdp, dijkstra) = (
        mean_prob(problem.parameters.selector),
        mean_prob(SelectorKind::Dijkstra),
    );
    assert!(
        mdp >= dijkstra + 0.1,
        "MDP {mdp:.3}, Dijkstra {dijkstra:.3}"
    );
}

/// How many planned edges out of the root were found infeasible from the initial state, a
/// slice record each, in a logged run of the tuck shape with these records.
fn root_edges_found_blocked(records: RecordsMode, selector: SelectorKind, seed: u64) -> usize {
    let overrides = RunOverrides {
        selector: Some(selector),
        seed: Some(seed),
        iterations: Some(ITERATIONS),
        records: Some(records),
        record_slices: true,
        ..RunOverrides::default()
    };
    let report = solve(&problem("tuck-band.toml"), &overrides).unwrap();
    report
        .slices
        .iter()
        .filter(|s| s.edge.from == "ROOT" && matches!(s.outcome, SliceOutcome::Infeasible { .. }))
        .count()
}

#[test]
fn with_chain_records_no_proposal_is_spent_finding_a_blocked_edge_at_the_root() {
    // The root's stance is the initial state for the whole run, and its blocked out-edges are
    // marked before the first proposal: no selector proposes one, nor SelectEdge retries one.
    // Aggregate records mark nothing before it is planned, so there the run finds them.
    let mut found_by_planning = 0;
    for seed in SEEDS {
        for selector in [SelectorKind::Mdp, SelectorKind::Dijkstra] {
            let chain = root_edges_found_blocked(RecordsMode::Chain, selector, seed);
            assert_eq!(chain, 0, "{selector} seed {seed}");
            found_by_planning += root_edges_found_blocked(RecordsMode::Aggregate, selector, seed);
        }
    }
    assert!(found_by_planning > 0);
}
