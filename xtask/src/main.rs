//! Project chores. `cargo xtask repro` runs the experiment of Şucan & Kavraki (ICRA 2012) on
//! the fixtures and writes Tables I–IV beside the paper's values, a CSV of every run, a JSON
//! summary and the figures of every environment.
//!
//! The harness knows the planner only through [`runner::Backend`]: statistics, tables,
//! outputs and figures work on plain [`stamp_core::RunReport`]s.

mod atomic;
mod backend;
mod cli;
mod compare;
mod fidelity;
mod figures;
mod fuzz;
mod generate;
mod ompl_log;
mod outputs;
mod paper;
mod reports;
mod repro;
mod resume;
mod runner;
mod seed;
mod stats;
mod sweep;
mod tables;
#[cfg(test)]
mod testing;
mod variant;

use std::process::ExitCode;

use clap::Parser;

use crate::cli::{Cli, Command, workspace_root};

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Repro(args) => {
            let cores = std::thread::available_parallelism().map_or(1, usize::from);
            let result = args
                .resolve(&workspace_root(), cores)
                .and_then(|plan| repro::run(&plan, &backend::StampCore::new(plan.records)));
            exit(result.map_err(|e| (e.exit_code(), e.to_string())))
        }
        Command::Generate(args) => {
            exit(generate::run(&args).map_err(|e| (e.exit_code(), e.to_string())))
        }
        Command::Sweep(args) => exit(sweep::run(&args).map_err(|e| (e.exit_code(), e.to_string()))),
        Command::Fuzz(args) => exit(fuzz::run(&args).map_err(|e| (e.exit_code(), e.to_string()))),
        Command::Merge(args) => {
            exit(sweep::merge(&args).map_err(|e| (e.exit_code(), e.to_string())))
        }
    }
}

/// Prints the error of a chore, if any, and turns its exit code (2 bad input, 1 otherwise) into
/// the process's.
fn exit(result: Result<(), (u8, String)>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err((code, message)) => {
            eprintln!("error: {message}");
            ExitCode::from(code)
        }
    }
}
