//! `stamp mdp`: read a finite MDP from JSON, solve it, print values and the greedy policy.
//!
//! The file format is the `mdp` crate's (`mdp::json`, documented in `docs/mdp.md`).

use crate::error::CliError;
use mdp::json::{JsonError, MdpFile};
use mdp::{Mdp, MdpSolution, Normalization, SolveError, SolveOptions, Solver};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `stamp mdp`.
#[derive(Debug, clap::Args)]
pub struct MdpArgs {
    /// The MDP, as JSON (see docs/mdp.md).
    file: PathBuf,
    /// Algorithm: auto (backward induction if acyclic, else value iteration), vi (value
    /// iteration), gs (Gauss–Seidel), pi (policy iteration), dag (backward induction).
    #[arg(long, default_value = "auto")]
    solver: Solver,
    /// Discount factor in (0, 1]; overrides the file's "gamma" (default 0.95).
    #[arg(long, allow_negative_numbers = true)]
    gamma: Option<f64>,
    /// Accuracy: iterate until span(V_k − V_{k−1}) < ε(1 − γ)/γ.
    #[arg(long, allow_negative_numbers = true, default_value_t = SolveOptions::default().epsilon)]
    epsilon: f64,
    /// Cap on iterations; reaching it is reported (exit status 1), never hidden.
    #[arg(long, default_value_t = SolveOptions::default().max_iterations)]
    max_iterations: usize,
    /// Refuse actions whose probabilities do not sum to 1 (within 1e-12) instead of normalising.
    #[arg(long)]
    strict: bool,
    /// Print the result as one JSON object.
    #[arg(long)]
    json: bool,
}

/// Runs `stamp mdp`.
pub fn run(args: MdpArgs) -> Result<(), CliError> {
    let file = &args.file;
    let bad = |message: String| CliError::bad_input(format_args!("{}: {message}", file.display()));
    let (mdp, file_gamma) = read_mdp(file, args.strict).map_err(|e| bad(e.to_string()))?;
    let gamma = args
        .gamma
        .or(file_gamma)
        .unwrap_or(SolveOptions::default().gamma);
    if !(gamma > 0.0 && gamma <= 1.0) {
        let source = if args.gamma.is_some() {
            "--gamma"
        } else {
            "\"gamma\""
        };
        return Err(bad(format!("{source} = {gamma} is not in (0, 1]")));
    }
    if !(args.epsilon.is_finite() && args.epsilon > 0.0) {
        return Err(bad(format!(
            "--epsilon = {} is not a finite number > 0",
            args.epsilon
        )));
    }
    let options = SolveOptions {
        gamma,
        epsilon: args.epsilon,
        max_iterations: args.max_iterations,
        solver: args.solver,
    };

    let started = Instant::now();
    let solved = mdp::solve(&mdp, &options);
    let solve_seconds = started.elapsed().as_secs_f64();
    let solution = solved.map_err(|err| match err {
        SolveError::Cyclic { .. } | SolveError::BadGamma(_) | SolveError::BadEpsilon(_) => {
            bad(format!("--solver {}: {err}", args.solver))
        }
        other => CliError::NoResult(format!("{}: {other}", file.display())),
    })?;

    if args.json {
        crate::output::write_stdout(&format!(
            "{}\n",
            json_report(&mdp, &solution, solve_seconds)
        ))?;
    } else {
        crate::output::write_stdout(&table_report(&mdp, &solution, solve_seconds))?;
    }
    if solution.converged {
        Ok(())
    } else {
        Err(CliError::NoResult(format!(
            "{}: {} did not converge within {} iterations (last span {:.3e})",
            file.display(),
            solution.solver,
            solution.iterations,
            solution.last_span
        )))
    }
}

/// Reads, resolves and validates the file, with the file's `gamma`.
fn read_mdp(path: &Path, strict: bool) -> Result<(Mdp, Option<f64>), JsonError> {
    let normalization = if strict {
        Normalization::Strict
    } else {
        Normalization::Normalize
    };
    let file = MdpFile::read(path)?;
    Ok((file.build(normalization)?, file.gamma))
}

fn json_report(mdp: &Mdp, solution: &MdpSolution, solve_seconds: f64) -> serde_json::Value {
    let mut values = serde_json::Map::new();
    let mut policy = serde_json::Map::new();
    for state in mdp.states() {
        let name = mdp.state_name(state).to_owned();
        values.insert(name.clone(), serde_json::json!(solution.value(state)));
        let action = solution.action(state).map(|a| mdp.action_name(a));
        policy.insert(name, serde_json::json!(action));
    }
    serde_json::json!({
        "values": values,
        "policy": policy,
        "iterations": solution.iterations,
        "converged": solution.converged,
        "solver": solution.solver.name(),
        "solve_seconds": solve_seconds,
    })
}

fn table_report(mdp: &Mdp, solution: &MdpSolution, solve_seconds: f64) -> String {
    let rows: Vec<[String; 3]> = mdp
        .states()
        .map(|state| {
            let action = match solution.action(state) {
                Some(a) => mdp.action_name(a).to_owned(),
                None => "(terminal)".to_owned(),
            };
            [
                mdp.state_name(state).to_owned(),
                format!("{:.6}", solution.value(state)),
                action,
            ]
        })
        .collect();
    let header = ["state", "value", "action"];
    let width = |column: usize| {
        rows.iter()
            .map(|row| row[column].chars().count())
            .chain([header[column].len()])
            .max()
            .unwrap_or(0)
    };
    let (w0, w1) = (width(0), width(1));
    let mut out = format!(
        "solver {}, {} iteration(s), {}, solved in {:.3} ms\n",
        solution.solver,
        solution.iterations,
        if solution.converged {
            "converged"
        } else {
            "NOT converged"
        },
        solve_seconds * 1e3
    );
    for row in std::iter::once(header.map(str::to_owned)).chain(rows) {
        out.push_str(&format!("{:<w0$}  {:>w1$}  {}\n", row[0], row[1], row[2]));
    }
    out
}
