//! Re-checks every solution of a sweep far finer than the planner and the 4× re-validation do:
//! `cargo run --release -p stamp-core --example swept_check -- [--seeds N] [--refine K] FILE...`
//! solves each problem with seeds 1..=N under `--iterations 1000` and checks every plan at the
//! planning resolution divided by K (default 40), printing the plans with an invalid state.

use stamp_core::planner::{RobotValidity, option_subspace};
use stamp_core::{Problem, RunOverrides, solve};

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let take = |args: &mut Vec<String>, flag: &str, default: u64| -> u64 {
        match args.iter().position(|a| a == flag) {
            Some(i) => {
                let value = args[i + 1].parse().expect("a number");
                args.drain(i..=i + 1);
                value
            }
            None => default,
        }
    };
    let seeds = take(&mut args, "--seeds", 3);
    let refine = take(&mut args, "--refine", 40) as f64;
    let (mut plans, mut bad) = (0, 0);
    for file in &args {
        let problem = Problem::load(std::path::Path::new(file)).unwrap_or_else(|e| panic!("{e}"));
        let checker = RobotValidity::new(problem.robot.clone(), problem.scene.clone(), None);
        let full = problem.initial_state.len();
        for seed in 1..=seeds {
            let overrides = RunOverrides {
                seed: Some(seed),
                iterations: Some(1000),
                ..RunOverrides::default()
            };
            let report = solve(&problem, &overrides).unwrap_or_else(|e| panic!("{e}"));
            let Some(solution) = report.solution else {
                continue;
            };
            for edge in &solution.edges {
                let groups: Vec<usize> = edge
                    .space
                    .iter()
                    .map(|g| problem.layouts.iter().position(|l| &l.name == g).unwrap())
                    .collect();
                let (subspace, _) = option_subspace(&problem.layouts, &groups, full);
                let resolution = problem.parameters.resolution / refine;
                plans += 1;
                if let Err(e) = motion::check_path(&subspace, &checker, &edge.states, resolution) {
                    bad += 1;
                    println!(
                        "{file} seed {seed} {} -> {} [{}]: {e}",
                        edge.from,
                        edge.to,
                        edge.space.join("+")
                    );
                }
            }
        }
    }
    println!(
        "{bad} of {plans} plans have an invalid state at 1/{refine} of the planning resolution"
    );
}
