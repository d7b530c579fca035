//! The `stamp` command-line program: thin subcommands over the library crates.
//!
//! Every subcommand lives in its own module with a `clap::Args` struct and a `run` function that
//! returns [`CliError`]; this file only dispatches and turns errors into exit statuses
//! (2 for bad input, 1 for "no solution", never a panic).

mod error;
mod files;
mod mdp_cmd;
mod output;
mod robot_cmd;
mod solve_cmd;
mod trajectory_file;

use clap::{Parser, Subcommand};
use error::CliError;
use std::process::ExitCode;

/// Uncertainty-aware simultaneous task and motion planning.
#[derive(Debug, Parser)]
#[command(name = "stamp", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    // Subcommands, one module each.
    /// Solve a task and motion planning problem from a TOML file (Algorithm 1).
    Solve(solve_cmd::SolveArgs),
    /// Solve a finite MDP from a JSON file.
    Mdp(mdp_cmd::MdpArgs),
    /// Inspect a robot model: joint groups, limits, collision geometry, forward kinematics.
    Robot(robot_cmd::RobotArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: Result<(), CliError> = match cli.command {
        // Dispatch, one arm per subcommand.
        Command::Solve(args) => solve_cmd::run(args),
        Command::Mdp(args) => mdp_cmd::run(args),
        Command::Robot(args) => robot_cmd::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("stamp: {err}");
            ExitCode::from(err.exit_status())
        }
    }
}
