//! Checks per second of the exact and the sphere checker on the office scene: single states, and
//! batches of 64 states along a motion (the sphere model's scene part alone, and its full check
//! with the exact self-collision pairs); then how many of the exact checker's valid states among
//! random ones in the office the sphere check accepts.
//!
//! ```text
//! cargo run --release -p pr2-model --example sphere_rate -- 200000 [left|base|both|whole [free|near [best|baseline]]]
//! ```
//!
//! With a check (and a spot) named, only that check's rates are measured (for an instruction
//! count under callgrind), and with an instruction set named, only that one's batches. The batches are measured with the best instructions the processor
//! has (AVX2 and FMA on x86-64-v3) and with the target's baseline.

#[path = "../benches/support/office.rs"]
mod office;

use office::{Check, Spot};
use pr2_model::{RobotModel, Simd, SphereBatchWorkspace, SphereModel, SphereScene};
use rand::{RngExt, SeedableRng};
use std::f64::consts::PI;
use std::hint::black_box;
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    let Some(Ok(iterations)) = std::env::args().nth(1).map(|a| a.parse::<usize>()) else {
        eprintln!("usage: sphere_rate ITERATIONS");
        return ExitCode::from(2);
    };
    let only = std::env::args().nth(2);
    let spot_only = std::env::args().nth(3);
    let model = RobotModel::pr2();
    let spheres = model.sphere_model();
    print_counts(&model, &spheres);
    for (name, label, check) in [
        ("left", "left arm", Check::LeftArm),
        ("base", "base", Check::Base),
        ("both", "base + left arm", Check::BaseLeftArm),
        ("whole", "whole robot", Check::Full),
    ] {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        for (spot_name, spot) in [("free", Spot::Free), ("near", Spot::Near)] {
            if spot_only.as_deref().is_some_and(|o| o != spot_name) {
                continue;
            }
            rates(&model, &spheres, label, check, spot, iterations);
        }
    }
    if only.is_none() {
        acceptance(&model, &spheres);
    }
    ExitCode::SUCCESS
}

/// Sphere counts per link.
fn print_counts(model: &RobotModel, spheres: &SphereModel) {
    let counts = spheres.counts();
    let total: usize = counts.iter().sum();
    println!(
        "{total} spheres on {} links",
        counts.iter().filter(|&&c| c > 0).count()
    );
    for (link, count) in model.links().iter().zip(&counts).filter(|(_, c)| **c > 0) {
        println!("  {} {count}", link.name);
    }
}

/// The moving variables of `check`, every variable for the full check.
fn variables(model: &RobotModel, check: Check) -> Vec<usize> {
    office::moving(model, check).unwrap_or_else(|| (0..model.state_dim()).collect())
}

/// Checks per second of each checker on 64 states along a small step of `check` at `spot`.
fn rates(
    model: &RobotModel,
    spheres: &SphereModel,
    label: &str,
    check: Check,
    spot: Spot,
    iterations: usize,
) {
    let scene = office::office();
    let prepared = SphereScene::new(&scene);
    let first = office::state(model, spot);
    let second = office::step(model, check, &first);
    let batch = office::segment(&first, &second, 64);
    // Both checkers as the planner uses them: only what the moving joints change.
    let subset = office::moving(model, check).map(|m| model.collision_subset(&m));
    let mut workspace = model.collision_workspace();
    let (exact, valid) = per_second(iterations, |i| {
        let s = black_box(&batch[i % 64]);
        match &subset {
            Some(subset) => model.is_state_valid_subset(s, &scene, subset, &mut workspace),
            None => model.is_state_valid_with(s, &scene, &mut workspace),
        }
    });
    let (single, single_valid) = per_second(iterations, |i| {
        let s = black_box(&batch[i % 64]);
        match &subset {
            Some(subset) => {
                spheres.is_state_valid_subset(model, s, &prepared, subset, &mut workspace)
            }
            None => spheres.is_state_valid(model, s, &prepared, &mut workspace),
        }
    });
    println!(
        "{label}, {spot:?}: exact {:.3} M/s ({valid}/{iterations} valid); spheres single {:.3} M/s ({single_valid} valid)",
        exact / 1e6,
        single / 1e6,
    );
    let plan = spheres.batch(model, &variables(model, check));
    let mut lanes = SphereBatchWorkspace::new(model);
    let mut out = Vec::new();
    let rounds = (iterations / 64).max(1);
    let simd_only = std::env::args().nth(4);
    for (simd, simd_name) in [(Simd::Best, "best"), (Simd::Baseline, "baseline")] {
        if simd_only.as_deref().is_some_and(|o| o != simd_name) {
            continue;
        }
        lanes.set_simd(simd);
        let (scene_rate, clear) = per_second(rounds, |_| {
            plan.scene_clear(
                model,
                spheres,
                black_box(&batch),
                &prepared,
                &mut lanes,
                &mut out,
            );
            out.iter().all(|&v| v)
        });
        let (full_rate, full_valid) = per_second(rounds, |_| {
            plan.check(
                model,
                spheres,
                black_box(&batch),
                &prepared,
                &mut lanes,
                &mut workspace,
                &mut out,
            );
            out.iter().all(|&v| v)
        });
        println!(
            "  batch, {simd_name} instructions: scene part {:.2} M/s ({clear}/{rounds} batches clear), \
             full {:.3} M/s ({full_valid}/{rounds} batches valid)",
            scene_rate * 64.0 / 1e6,
            full_rate * 64.0 / 1e6,
        );
    }
}

/// Calls per second of `f` over `n` calls, and how many returned true.
fn per_second(n: usize, mut f: impl FnMut(usize) -> bool) -> (f64, usize) {
    let started = Instant::now();
    let count = (0..n).filter(|&i| f(i)).count();
    (n as f64 / started.elapsed().as_secs_f64(), count)
}

/// Of random office states the exact check finds valid, how many the sphere check accepts: the
/// left arm anywhere within its limits beside the desk, and the whole robot (office arms) at
/// random places and headings across the office.
fn acceptance(model: &RobotModel, spheres: &SphereModel) {
    let scene = office::office();
    let prepared = SphereScene::new(&scene);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let mut workspace = model.collision_workspace();
    let near = office::state(model, Spot::Near);
    let left = variables(model, Check::LeftArm);
    let subset = model.collision_subset(&left);
    let (mut exact, mut both) = (0, 0);
    for _ in 0..20_000 {
        let mut s = near.clone();
        for &v in &left {
            s[v] = match model.variables()[v].bounds {
                Some(b) => rng.random_range(b.lower..=b.upper),
                None => rng.random_range(-PI..PI),
            };
        }
        if model.is_state_valid_subset(&s, &scene, &subset, &mut workspace) {
            exact += 1;
            both += usize::from(spheres.is_state_valid_subset(
                model,
                &s,
                &prepared,
                &subset,
                &mut workspace,
            ));
        }
    }
    println!("left arm beside the desk: spheres accept {both} of {exact} valid states");
    let (mut exact, mut both) = (0, 0);
    let free = office::state(model, Spot::Free);
    for _ in 0..20_000 {
        let mut s = free.clone();
        s[0] = rng.random_range(0.0..20.0);
        s[1] = rng.random_range(0.0..14.0);
        s[2] = rng.random_range(-PI..PI);
        if model.is_state_valid(&s, &scene) {
            exact += 1;
            both += usize::from(spheres.is_state_valid(model, &s, &prepared, &mut workspace));
        }
    }
    println!("whole robot across the office: spheres accept {both} of {exact} valid states");
}
