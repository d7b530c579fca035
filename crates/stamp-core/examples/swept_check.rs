//! Re-checks every solution of a sweep far finer than the planner and the 4× re-validation do:
//! `cargo run --release -p stamp-core --example swept_check -- [--seeds N] [--refine K]
//! [--no-swept] FILE...` solves each problem with seeds 1..=N under `--iterations 1000`
//! (`--no-swept`: with `swept_check = false`) and checks every plan at the planning resolution
//! divided by K (default 40), printing the plans with an invalid state, what that state
//! touches and what the swept check says of its segment.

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
    // `--no-swept`: plan without the swept check, to see what it catches.
    let swept = match args.iter().position(|a| a == "--no-swept") {
        Some(i) => {
            args.remove(i);
            false
        }
        None => true,
    };
    let (mut plans, mut bad, mut runs, mut solved, mut probability) = (0, 0, 0, 0, 0.0);
    for file in &args {
        let mut problem =
            Problem::load(std::path::Path::new(file)).unwrap_or_else(|e| panic!("{e}"));
        problem.parameters.swept_check = swept;
        let checker = RobotValidity::new(problem.robot.clone(), problem.scene.clone(), None);
        let full = problem.initial_state.len();
        for seed in 1..=seeds {
            let overrides = RunOverrides {
                seed: Some(seed),
                iterations: Some(1000),
                ..RunOverrides::default()
            };
            let report = solve(&problem, &overrides).unwrap_or_else(|e| panic!("{e}"));
            runs += 1;
            let Some(solution) = report.solution else {
                continue;
            };
            solved += 1;
            probability += report.metrics.prob.unwrap_or(0.0);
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
                    explain(&problem, &edge.states, e.segment, e.fraction);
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
        "{bad} of {plans} plans have an invalid state at 1/{refine} of the planning resolution; \
         {solved} of {runs} runs solved, mean prob {:.3}",
        probability / f64::from(solved.max(1))
    );
}

/// What the state at `fraction` of segment `segment` touches, and what the swept check says of
/// the segment.
fn explain(problem: &Problem, path: &[Vec<f64>], segment: usize, fraction: f64) {
    let (a, b) = (&path[segment], &path[segment + 1]);
    let mut q: Vec<f64> = a
        .iter()
        .zip(b)
        .map(|(x, y)| x + (y - x) * fraction)
        .collect();
    let turn = (b[2] - a[2] + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
        - std::f64::consts::PI;
    q[2] = a[2] + turn * fraction;
    let robot = &problem.robot;
    let mut workspace = robot.swept_workspace();
    let verdict = robot.check_motion_swept(
        a,
        b,
        &problem.scene,
        &pr2_model::SweptSettings::default(),
        &mut workspace,
    );
    println!(
        "    self: {:?}, scene: {}, swept: {verdict:?}",
        robot.first_self_collision(&q),
        robot.in_collision_with_scene(&q, &problem.scene)
    );
}
