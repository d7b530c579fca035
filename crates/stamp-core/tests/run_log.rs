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
                // The guarded MDPs complete a run with Dijkstra when its budget runs low.
                (
                    Some(SelectorView::Dijkstra { edges }),
                    SelectorKind::Dijkstra | SelectorKind::Mdp | SelectorKind::MdpHalf,
                ) => assert_eq!(edges.len(), task_edges),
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

/// A run cut short by its budget: 50 iterations a slice, MaxT = 5 s of Δt = 0.5 s.
fn cut_short(problem: &Problem, selector: SelectorKind) -> RunReport {
    let overrides = RunOverrides {
        selector: Some(selector),
        seed: Some(1),
        iterations: Some(50),
        max_time: Some(5.0),
        record_slices: true,
        ..RunOverrides::default()
    };
    solve(problem, &overrides).unwrap_or_else(|e| panic!("{selector}: {e}"))
}

#[test]
fn a_run_cut_short_explains_which_edges_and_options_took_its_slices() {
    let problem = tuck_band();
    for selector in [SelectorKind::Mdp, SelectorKind::MdpPaper] {
        let report = cut_short(&problem, selector);
        assert!(report.solution.is_none(), "{selector}: solved in 10 slices");
        let explanation = report
            .explanation()
            .expect("no solution, so an explanation");
        assert_eq!(explanation.stop, stamp_core::StopReason::MaxTime);
        assert_eq!(explanation.slices, report.metrics.slices);
        assert!(!explanation.route.is_empty(), "{selector}");
        assert_eq!(explanation.route[0].activity.from, "ROOT");
        let edges: Vec<_> = explanation
            .route
            .iter()
            .map(|r| &r.activity)
            .chain(&explanation.elsewhere)
            .collect();
        // Every slice is accounted to one task edge and option, as the log has it.
        let total: u64 = edges.iter().map(|t| t.slices).sum();
        assert_eq!(total, report.metrics.slices, "{selector}");
        let text = explanation.to_string();
        println!("{selector}:\n{text}");
        for t in &edges {
            assert_eq!(t.slices, t.options.iter().map(|o| o.slices).sum::<u64>());
            for o in &t.options {
                let logged = report
                    .slices
                    .iter()
                    .filter(|r| {
                        (&r.edge.from, &r.edge.to, &r.edge.option) == (&t.from, &t.to, &o.option)
                            && !matches!(r.outcome, SliceOutcome::Infeasible { .. })
                    })
                    .count() as u64;
                assert_eq!(
                    o.slices, logged,
                    "{selector}: {} -> {} {}",
                    t.from, t.to, o.option
                );
                if o.slices > 0 {
                    let line = format!("{}: {} slice", o.option, o.slices);
                    assert!(text.contains(&line), "{selector}: {line:?} not in\n{text}");
                }
                for reason in &o.infeasible {
                    assert!(text.contains(reason.as_str()));
                }
            }
            assert!(text.contains(&format!("{} -> {}", t.from, t.to)), "{text}");
        }
        let json = serde_json::to_value(&explanation).unwrap();
        assert_eq!(json["stop"], "max_time");
        assert_eq!(json["route"][0]["from"], "ROOT");
        assert!(json["route"][0]["options"].is_array());
    }
}

#[test]
fn a_solved_run_has_no_explanation() {
    let problem = tuck_band();
    // The full budget of 1000 iterations a slice: 200 leave some seeds unsolved in 16 slices.
    let overrides = RunOverrides {
        selector: Some(SelectorKind::Dijkstra),
        seed: Some(1),
        iterations: Some(1000),
        ..RunOverrides::default()
    };
    let report = solve(&problem, &overrides).unwrap();
    assert!(report.solution.is_some());
    assert!(report.explanation().is_none());
    // The activity is kept but not printed.
    let json = serde_json::to_value(&report).unwrap();
    assert!(json.get("activity").is_none());
}

#[test]
fn success_probability_is_the_product_of_the_plans_probabilities() {
    let problem = tuck_band();
    for selector in [SelectorKind::Dijkstra, SelectorKind::Mdp] {
        let overrides = RunOverrides {
            selector: Some(selector),
            seed: Some(1),
            iterations: Some(1000),
            ..RunOverrides::default()
        };
        let report = solve(&problem, &overrides).unwrap();
        let solution = report.solution.as_ref().expect("solved");
        let product: f64 = solution.edges.iter().map(|e| e.probability).product();
        let m = &report.metrics;
        assert_eq!(m.success_probability, Some(product), "{selector}");
        // Every prior m(e) is in (0, 1), so the priors only lower it.
        let with_priors = m.success_probability_with_priors.unwrap();
        assert!(with_priors > 0.0 && with_priors < product, "{selector}");
        // Not the paper's length-weighted mean, unless every plan has the same probability.
        let same = solution
            .edges
            .iter()
            .all(|e| e.probability == solution.edges[0].probability);
        assert!(same || m.prob != m.success_probability, "{selector}");
    }
    let unsolved = cut_short(&problem, SelectorKind::Mdp);
    assert_eq!(unsolved.metrics.success_probability, None);
    assert_eq!(unsolved.metrics.success_probability_with_priors, None);
}
