//! Checks per second of the exact and the sphere checker on the office scene, single states and
//! batches of 64 states along a motion:
//!
//! ```text
//! cargo run --release -p pr2-model --example sphere_rate -- 200000
//! ```

#[path = "../benches/support/office.rs"]
mod office;

use office::{Check, Spot};
use pr2_model::{LinkPoses, RobotModel, SphereScene};
use std::hint::black_box;
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    let Some(Ok(iterations)) = std::env::args().nth(1).map(|a| a.parse::<usize>()) else {
        eprintln!("usage: sphere_rate ITERATIONS");
        return ExitCode::from(2);
    };
    let model = RobotModel::pr2();
    let scene = office::office();
    let prepared = SphereScene::new(&scene);
    let spheres = model.sphere_model();
    let counts = spheres.counts();
    let total: usize = counts.iter().sum();
    println!(
        "{total} spheres on {} links",
        counts.iter().filter(|&&c| c > 0).count()
    );
    for (link, count) in model.links().iter().zip(&counts).filter(|(_, c)| **c > 0) {
        println!("  {} {count}", link.name);
    }
    for (label, check) in [
        ("left arm", Check::LeftArm),
        ("base", Check::Base),
        ("base + left arm", Check::BaseLeftArm),
        ("whole robot, full check", Check::Full),
    ] {
        for spot in [Spot::Free, Spot::Near] {
            let first = office::state(&model, spot);
            let second = office::step(&model, check, &first);
            // A batch: 64 states along first → second.
            let batch: Vec<Vec<f64>> = (0..64)
                .map(|k| {
                    let t = f64::from(k) / 63.0;
                    first
                        .iter()
                        .zip(&second)
                        .map(|(a, b)| a + (b - a) * t)
                        .collect()
                })
                .collect();
            // The exact check as the planner makes it: only what the moving joints change.
            let subset = office::moving(&model, check).map(|m| model.collision_subset(&m));
            let mut workspace = model.collision_workspace();
            let started = Instant::now();
            let mut valid = 0usize;
            for i in 0..iterations {
                let s = black_box(&batch[i % 64]);
                valid += usize::from(match &subset {
                    Some(subset) => model.is_state_valid_subset(s, &scene, subset, &mut workspace),
                    None => model.is_state_valid_with(s, &scene, &mut workspace),
                });
            }
            let exact = iterations as f64 / started.elapsed().as_secs_f64();
            let mut poses = LinkPoses::new(&model);
            let started = Instant::now();
            let mut sphere_valid = 0usize;
            for i in 0..iterations {
                sphere_valid += usize::from(spheres.is_state_valid(
                    &model,
                    black_box(&batch[i % 64]),
                    &prepared,
                    &mut poses,
                ));
            }
            let single = iterations as f64 / started.elapsed().as_secs_f64();
            let mut out = Vec::new();
            let started = Instant::now();
            for _ in 0..iterations / 64 {
                spheres.check_batch(&model, black_box(&batch), &prepared, &mut poses, &mut out);
            }
            let batched = (iterations / 64 * 64) as f64 / started.elapsed().as_secs_f64();
            println!(
                "{label}, {spot:?}: exact {:.3} M/s ({valid} valid), spheres single {:.4} M/s ({sphere_valid} valid), batched {:.4} M/s",
                exact / 1e6,
                single / 1e6,
                batched / 1e6
            );
        }
    }
    ExitCode::SUCCESS
}
