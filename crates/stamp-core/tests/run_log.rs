//! The run log (`RunOverrides::record_slices`): it changes nothing of the run, accounts for
//! every slice, and shows what each selector read its proposals from.

use stamp_core::runlog::{SelectorView, SliceOutcome};
use stamp_core::{Problem, RunOverrides, RunReport, SelectorKind, solve};
use std::path::Path;

fn tuck_band() -> Problem {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/tests/tuck-band.toml");
    Problem::load(&path).expect("the tuck-band fixture loads")
}

fn run(problem: &Problem, selector: SelectorKind, record_slices: bool) -> RunReport {
    let overrides = RunOverrides {
        selector: Some(selector),
        seed: Some(1),
        iterations: Some(200),
        max_time: Some(8.0),
        record_slices,
        ..RunOverrides::default()
    };
    solve(problem, &overrides).unwrap_or_else(|e| panic!("{selector}: {e}"))
}

/// The measured fields (time, memory, selection time) aside, two reports agree.
fn assert_same_run(a: &RunReport, b: &RunReport) {
    let (m, n) = (&a.metrics, &b.metrics);
    assert_eq!(
        (
            m.slices,
            m.selections,
            m.plans_found,
            m.edges_tried,
            m.fallback
        ),
        (
            n.slices,
            n.selections,
            n.plans_found,
            n.edges_tried,
            n.fallback
        )
    );
    assert_eq!((m.prob, m.length), (n.prob, n.length));
    assert_eq!(a.solution, b.solution);
}

#[test]
fn the_log_changes_nothing_and_accounts_for_every_slice() {
    let problem = tuck_band();
    let vertices = problem.task.vertex_count();
    let task_edges = problem.task.edge_count();
    for selector in [
        SelectorKind::Dijkstra,
        SelectorKind::Mdp,
        SelectorKind::MdpPaper,
    ] {
        let plain = run(&problem, selector, false);
        let logged = run(&problem, selector, true);
        assert!(plain.slices.is_empty(), "{selector}: no log unless asked");
        assert_same_run(&plain, &logged);
        let log = &logged.slices;
        assert!(!log.is_empty(), "{selector}: a log was asked for");
        let m = &logged.metrics;
        assert_eq!(log.last().unwrap().slice, m.slices, "{selector}");
        let plans = log
            .iter()
            .filter(|r| matches!(r.outcome, SliceOutcome::Plan { .. }))
            .count() as u64;
        assert_eq!(plans, m.plans_found, "{selector}");
        let mut previous = (0, 0);
        for (i, r) in log.iter().enumerate() {
            assert_eq!(r.index, i);
            assert!(
                r.slice >= previous.0 && r.selection >= previous.1,
                "{selector}"
            );
            assert!(r.selection <= m.selections);
            previous = (r.slice, r.selection);
            // The planned edge is on P, or is SelectEdge's retry across a pair of P.
            assert!(
                r.proposal
                    .iter()
                    .any(|e| (&e.from, &e.to) == (&r.edge.from, &r.edge.to)),
                "{selector}: {} not on P",
                r.edge
            );
            assert!(r.retry || r.proposal.contains(&r.edge), "{selector}");
            match &r.outcome {
                SliceOutcome::Plan {
                    base_path, states, ..
                } => {
                    assert_eq!(base_path.len(), states.len());
                    assert!(r.spent > 0.0);
                }
                SliceOutcome::NoPlan { .. } => assert!(r.spent > 0.0),
                SliceOutcome::Infeasible { group, reason } => {
                    assert_eq!(r.spent, 0.0);
                    assert!(reason.contains(group.as_str()), "{reason}");
                }
            }
            match (&r.selector, selector) {
                (Some(SelectorView::Dijkstra { edges }), SelectorKind::Dijkstra) => {
                    assert_eq!(edges.len(), task_edges)
                }
                (Some(SelectorView::Mdp { vertices: v, mdp }), _)
                    if selector != SelectorKind::Dijkstra =>
                {
                    assert_eq!(v.len(), vertices);
                    assert!(mdp == "paper" || mdp == "fail-dominant");
                    // Goals are terminal: no action, value 0.
                    for goal in problem.task.goals() {
                        let name = problem.task.name(*goal).unwrap();
                        let g = v.iter().find(|x| x.vertex == name).unwrap();
                        assert_eq!((g.value, &g.action), (0.0, &None));
                    }
                }
                (view, _) => panic!("{selector}: unexpected view {view:?}"),
            }
        }
        // Per edge, the running totals add up the slices' charges.
        let last = log.iter().rev().find(|r| r.edge == log[0].edge).unwrap();
        let spent: f64 = log
            .iter()
            .filter(|r| r.edge == log[0].edge)
            .map(|r| r.spent)
            .sum();
        assert!((last.edge_time - spent).abs() < 1e-9, "{selector}");
    }
}

#[test]
fn the_json_carries_the_log_only_when_kept() {
    let problem = tuck_band();
    let plain = serde_json::to_value(run(&problem, SelectorKind::Mdp, false)).unwrap();
    assert!(plain.get("slices").is_none());
    let logged = serde_json::to_value(run(&problem, SelectorKind::Mdp, true)).unwrap();
    let first = &logged["slices"][0];
    assert_eq!(first["index"], 0);
    assert_eq!(first["proposal"][0]["from"], "ROOT");
    assert!(first["outcome"]["kind"].is_string());
    assert_eq!(first["selector"]["kind"], "mdp");
}
