//! Writes a TMM-shaped MDP as CSV for other MDP toolboxes, and times this crate's solvers on it.
//!
//! `cargo run --release -p mdp --example export_tmm_mdp -- OUT_DIR [STATES] [acyclic|cyclic]`
//! writes `OUT_DIR/transitions.csv` (`action,from,to,probability`, one line per stored
//! transition, with a probability-1 self-loop under every action for terminal states, as
//! toolboxes without absorbing states need) and `OUT_DIR/rewards.csv` (`from,action,expected
//! reward`), then prints the time of value iteration (γ = 0.95, ε = 0.01) and of `auto`.

use mdp::testing::{PR2_OPTIONS, TmmShape};
use mdp::{SolveOptions, Solver, SolverWorkspace, solve};
use std::fmt::Write as _;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out_dir = args
        .next()
        .ok_or("usage: export_tmm_mdp OUT_DIR [STATES] [acyclic|cyclic]")?;
    let states: usize = args.next().map_or(Ok(100_000), |s| s.parse())?;
    let cyclic = match args.next().as_deref() {
        None | Some("acyclic") => false,
        Some("cyclic") => true,
        Some(other) => return Err(format!("expected acyclic or cyclic, got '{other}'").into()),
    };
    let shape = if cyclic {
        TmmShape::cyclic(states, 42)
    } else {
        TmmShape::acyclic(states, 42)
    };
    let started = Instant::now();
    let mdp = shape.build()?;
    let build_seconds = started.elapsed().as_secs_f64();

    let actions = PR2_OPTIONS.len();
    let mut transitions = String::new();
    let mut rewards = String::new();
    for s in mdp.states() {
        if mdp.is_terminal(s) {
            for a in 0..actions {
                writeln!(transitions, "{a},{},{},1", s.index(), s.index())?;
                writeln!(rewards, "{},{a},0", s.index())?;
            }
            continue;
        }
        for action in mdp.actions_of(s) {
            let a = action.index_in_state();
            for o in mdp.outcomes(action) {
                writeln!(
                    transitions,
                    "{a},{},{},{:e}",
                    s.index(),
                    o.to.index(),
                    o.probability
                )?;
            }
            writeln!(
                rewards,
                "{},{a},{:e}",
                s.index(),
                mdp.expected_reward(action)
            )?;
        }
    }
    std::fs::create_dir_all(&out_dir)?;
    std::fs::write(format!("{out_dir}/transitions.csv"), transitions)?;
    std::fs::write(format!("{out_dir}/rewards.csv"), rewards)?;
    println!(
        "{} states, {} actions, {} transitions, acyclic: {}, built in {:.1} ms",
        mdp.state_count(),
        mdp.action_count(),
        mdp.transition_count(),
        mdp.is_acyclic(),
        build_seconds * 1e3
    );
    for solver in [Solver::ValueIteration, Solver::GaussSeidel, Solver::Auto] {
        let options = SolveOptions {
            solver,
            ..SolveOptions::default()
        };
        let mut best = f64::INFINITY;
        let mut last = None;
        for _ in 0..5 {
            let started = Instant::now();
            let solution = solve(&mdp, &options)?;
            best = best.min(started.elapsed().as_secs_f64());
            last = Some(solution);
        }
        let solution = last.ok_or("no run")?;
        println!(
            "{solver}: best of 5 {:.2} ms, {} iterations, converged {}, V(v0) = {:.4}",
            best * 1e3,
            solution.iterations,
            solution.converged,
            solution.values[0]
        );
    }
    // The same solve into one workspace kept across calls, as the planner keeps it: no
    // allocation (and no page faults on fresh memory) inside the timed call.
    let mut workspace = SolverWorkspace::new();
    let options = SolveOptions {
        solver: Solver::Auto,
        ..SolveOptions::default()
    };
    workspace.solve(&mdp, &options)?;
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let started = Instant::now();
        workspace.solve(&mdp, &options)?;
        best = best.min(started.elapsed().as_secs_f64());
    }
    println!(
        "auto, reused workspace: best of 5 {:.2} ms, V(v0) = {:.4}",
        best * 1e3,
        workspace.solution().values[0]
    );
    Ok(())
}
