//! Project chores. `cargo xtask repro` runs the experiment of Şucan & Kavraki (ICRA 2012) on
//! the fixtures and writes Tables I–IV beside the paper's values, a CSV of every run, a JSON
//! summary and the figures of every environment.
//!
//! The harness knows the planner only through [`runner::Backend`]: statistics, tables,
//! outputs and figures work on plain [`stamp_core::RunReport`]s.

mod backend;
mod cli;
mod figures;
mod outputs;
mod paper;
mod repro;
mod runner;
mod seed;
mod stats;
mod tables;

use std::process::ExitCode;

use clap::Parser;

use crate::cli::{Cli, Command, workspace_root};

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Repro(args) => {
            let cores = std::thread::available_parallelism().map_or(1, usize::from);
            args.resolve(&workspace_root(), cores)
                .and_then(|plan| repro::run(&plan, &backend::StampCore::default()))
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::from(error.exit_code())
        }
    }
}
