//! Reads a JSON array of cases from standard input and prints a JSON array of their durations
//! (seconds), for comparing with other time-parameterisations (see `compare/`).
//!
//! A case: `{"waypoints": [[…], …], "velocity": […], "acceleration": […], "tolerance": null |
//! number, "stages": number}`; `tolerance` null means no blending (stop at every waypoint).

use std::io::Read;

use serde::Deserialize;
use trajectory::{Blend, JointLimit, Limits, Options, parameterize};

#[derive(Deserialize)]
struct Case {
    waypoints: Vec<Vec<f64>>,
    velocity: Vec<f64>,
    acceleration: Vec<f64>,
    tolerance: Option<f64>,
    stages: usize,
}

fn duration(case: &Case) -> Result<f64, Box<dyn std::error::Error>> {
    let joints = case
        .velocity
        .iter()
        .zip(&case.acceleration)
        .map(|(&velocity, &acceleration)| JointLimit {
            velocity,
            acceleration,
        })
        .collect();
    let names = (0..case.velocity.len()).map(|j| format!("j{j}")).collect();
    let limits = Limits::new(names, joints)?;
    let blend = case
        .tolerance
        .map_or(Blend::None, |tolerance| Blend::Circular { tolerance });
    let options = Options {
        blend,
        stages: case.stages,
    };
    Ok(parameterize(&case.waypoints, &limits, &options)?.duration())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut input = String::new();
    std::io::stdin().read_to_string(&mut input)?;
    let cases: Vec<Case> = serde_json::from_str(&input)?;
    let durations = cases
        .iter()
        .map(duration)
        .collect::<Result<Vec<f64>, _>>()?;
    println!("{}", serde_json::to_string(&durations)?);
    Ok(())
}
