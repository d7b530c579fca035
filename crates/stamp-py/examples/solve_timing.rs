//! The Rust side of the bindings' overhead benchmark (`bench/overhead.py`): times the same
//! solves `Problem.solve` runs, through the same function the bindings call, and prints the
//! seconds of each solve as a JSON list.
//!
//! `cargo run --release -p stamp-py --example solve_timing -- PROBLEM SEEDS ITERATIONS`

use stamp_py::upstream::stamp_core::{SolveRequest, load_problem, solve};
use std::path::PathBuf;
use std::time::Instant;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [path, seeds, iterations] = args.as_slice() else {
        return Err("usage: solve_timing PROBLEM SEEDS ITERATIONS".into());
    };
    let number = |s: &str| s.parse::<u64>().map_err(|e| format!("{s}: {e}"));
    let (seeds, iterations) = (number(seeds)?, number(iterations)?);
    let problem = load_problem(&PathBuf::from(path)).map_err(|f| f.message)?;
    let mut seconds = Vec::new();
    for seed in 1..=seeds {
        let request = SolveRequest {
            seed: Some(seed),
            iterations: Some(iterations),
            ..SolveRequest::default()
        };
        let start = Instant::now();
        let report = solve(&problem, &request).map_err(|e| format!("{e:?}"))?;
        seconds.push(start.elapsed().as_secs_f64());
        std::hint::black_box(report);
    }
    println!("{seconds:?}");
    Ok(())
}
