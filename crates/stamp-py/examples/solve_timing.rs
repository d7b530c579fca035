//! The Rust side of the bindings' benchmark (`bench/overhead.py`): times the same solves
//! `Problem.solve` runs, through the same function the bindings call.
//!
//! `solve_timing PROBLEM SEEDS ITERATIONS` prints the seconds of each solve as a JSON list;
//! `solve_timing PROBLEM SEEDS ITERATIONS THREADS` runs the seeds on that many threads and prints
//! the wall-clock seconds of the whole sweep (the reference for the Python thread sweep).

use stamp_py::upstream::stamp_core::{Problem, SolveRequest, load_problem, solve};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

fn solve_seed(problem: &Problem, seed: u64, iterations: u64) -> Result<(), String> {
    let request = SolveRequest {
        seed: Some(seed),
        iterations: Some(iterations),
        ..SolveRequest::default()
    };
    let report = solve(problem, &request).map_err(|e| format!("{e:?}"))?;
    std::hint::black_box(report);
    Ok(())
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let number = |s: &str| s.parse::<u64>().map_err(|e| format!("{s}: {e}"));
    let (path, seeds, iterations, threads) = match args.as_slice() {
        [p, s, i] => (p, number(s)?, number(i)?, None),
        [p, s, i, t] => (p, number(s)?, number(i)?, Some(number(t)?)),
        _ => return Err("usage: solve_timing PROBLEM SEEDS ITERATIONS [THREADS]".into()),
    };
    let problem = load_problem(&PathBuf::from(path)).map_err(|f| f.message)?;
    match threads {
        None => {
            let mut seconds = Vec::new();
            for seed in 1..=seeds {
                let start = Instant::now();
                solve_seed(&problem, seed, iterations)?;
                seconds.push(start.elapsed().as_secs_f64());
            }
            println!("{seconds:?}");
        }
        Some(threads) => {
            let next = AtomicU64::new(1);
            let start = Instant::now();
            std::thread::scope(|scope| {
                let workers: Vec<_> = (0..threads)
                    .map(|_| {
                        scope.spawn(|| {
                            loop {
                                let seed = next.fetch_add(1, Ordering::Relaxed);
                                if seed > seeds {
                                    return Ok::<(), String>(());
                                }
                                solve_seed(&problem, seed, iterations)?;
                            }
                        })
                    })
                    .collect();
                workers
                    .into_iter()
                    .try_for_each(|w| w.join().map_err(|_| "a worker panicked".to_string())?)
            })?;
            println!("{}", start.elapsed().as_secs_f64());
        }
    }
    Ok(())
}
