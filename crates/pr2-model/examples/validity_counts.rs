//! Runs one PR2 validity check many times, for instruction counts under
//! `valgrind --tool=callgrind` (steadier than wall-clock time on a busy machine):
//!
//! ```text
//! cargo build --release -p pr2-model --example validity_counts
//! valgrind --tool=callgrind target/release/examples/validity_counts base free 20000
//! ```
//!
//! The instructions of one check are the difference between two runs of different lengths,
//! divided by the difference in iterations (so set-up cost cancels out).

#[path = "../benches/support/office.rs"]
mod office;

use office::{Check, Spot};
use pr2_model::RobotModel;
use std::hint::black_box;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: validity_counts base|left_arm|base_left_arm|full free|near ITERATIONS";
    let [check, spot, iterations] = args.as_slice() else {
        eprintln!("{usage}");
        return ExitCode::from(2);
    };
    let check = match check.as_str() {
        "base" => Check::Base,
        "left_arm" => Check::LeftArm,
        "base_left_arm" => Check::BaseLeftArm,
        "full" => Check::Full,
        _ => {
            eprintln!("{usage}");
            return ExitCode::from(2);
        }
    };
    let spot = match spot.as_str() {
        "free" => Spot::Free,
        "near" => Spot::Near,
        _ => {
            eprintln!("{usage}");
            return ExitCode::from(2);
        }
    };
    let Ok(iterations) = iterations.parse::<u64>() else {
        eprintln!("{usage}");
        return ExitCode::from(2);
    };
    let model = RobotModel::pr2();
    let scene = office::office();
    let first = office::state(&model, spot);
    let second = office::step(&model, check, &first);
    let subset = office::moving(&model, check).map(|m| model.collision_subset(&m));
    let mut workspace = model.collision_workspace();
    let mut valid = 0u64;
    for i in 0..iterations {
        let s = if i % 2 == 0 { &first } else { &second };
        let ok = match &subset {
            Some(subset) => {
                model.is_state_valid_subset(black_box(s), &scene, subset, &mut workspace)
            }
            None => model.is_state_valid_with(black_box(s), &scene, &mut workspace),
        };
        valid += u64::from(ok);
    }
    println!("{valid} of {iterations} valid");
    ExitCode::SUCCESS
}
