//! How far wall-clock runs overrun their budgets:
//! `cargo run --release -p stamp-core --example budget_overrun -- [--seeds N] [--dt S]
//! [--max-time S] [--selector NAME] FILE...` solves each problem with seeds 1..=N in wall-clock
//! slices (with the problem's selector unless one is named) and prints,
//! over every slice, how far the time charged to it passed its budget (Δt, or what was left of
//! MaxT), and over every run, how far its wall time passed MaxT (the charged time, the run's
//! clock, and the whole `solve` call, which adds loading nothing but the checks and
//! simplification around each plan).

use std::time::Instant;

use stamp_core::{Problem, RunOverrides, SelectorKind, solve};

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let selector = args.iter().position(|a| a == "--selector").map(|i| {
        let name = args.remove(i + 1);
        args.remove(i);
        SelectorKind::parse(&name).unwrap_or_else(|e| panic!("{e}"))
    });
    let mut take = |flag: &str, default: f64| -> f64 {
        match args.iter().position(|a| a == flag) {
            Some(i) => {
                let value = args[i + 1].parse().expect("a number");
                args.drain(i..=i + 1);
                value
            }
            None => default,
        }
    };
    let seeds = take("--seeds", 3.0) as u64;
    let dt = take("--dt", 0.5);
    let max_time = take("--max-time", 60.0);
    // Per slice: overrun as a fraction of its budget. Per run: wall time past MaxT (s).
    let (mut slices, mut runs_past) = (Vec::new(), Vec::new());
    let mut runs = 0;
    for file in &args {
        let problem = Problem::load(std::path::Path::new(file)).unwrap_or_else(|e| panic!("{e}"));
        for seed in 1..=seeds {
            let overrides = RunOverrides {
                seed: Some(seed),
                selector,
                dt: Some(dt),
                max_time: Some(max_time),
                record_slices: true,
                ..RunOverrides::default()
            };
            let started = Instant::now();
            let report = solve(&problem, &overrides).unwrap_or_else(|e| panic!("{e}"));
            let wall = started.elapsed().as_secs_f64();
            runs += 1;
            let mut clock = 0.0;
            for slice in &report.slices {
                let budget = dt.min(max_time - clock).max(1e-9);
                slices.push((slice.spent - budget).max(0.0) / budget);
                clock = slice.run_time;
            }
            if report.solution.is_none() {
                runs_past.push(wall - max_time);
            }
        }
    }
    let quantile = |values: &mut Vec<f64>, q: f64| -> f64 {
        values.sort_by(f64::total_cmp);
        values
            .get(((values.len() as f64 - 1.0) * q).round() as usize)
            .copied()
            .unwrap_or(0.0)
    };
    println!(
        "{runs} runs, {} slices (dt {dt} s): slice overrun past its budget p99 {:.2} %, max {:.2} %",
        slices.len(),
        100.0 * quantile(&mut slices, 0.99),
        100.0 * quantile(&mut slices, 1.0),
    );
    if !runs_past.is_empty() {
        println!(
            "{} runs to MaxT = {max_time} s: wall time past MaxT p99 {:.3} s, max {:.3} s",
            runs_past.len(),
            quantile(&mut runs_past, 0.99),
            quantile(&mut runs_past, 1.0)
        );
    }
}
