//! Time-parameterisation of a 7-DoF, 20-waypoint path: blended (the default) and stopping at
//! every waypoint.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use trajectory::{Blend, JointLimit, Limits, Options, parameterize};

/// A deterministic 20-waypoint path in 7 joints (a low-discrepancy walk, no RNG dependency).
fn path() -> Vec<Vec<f64>> {
    (0..20)
        .map(|i| {
            (0..7)
                .map(|j| ((i * 7 + j) as f64 * 0.618_033_988_75).fract() * 2.0 - 1.0)
                .collect()
        })
        .collect()
}

fn limits() -> Limits {
    let velocity = [2.088, 2.082, 3.27, 3.6, 3.3, 3.078, 3.6];
    Limits::new(
        (1..=7).map(|j| format!("joint{j}")).collect(),
        velocity
            .iter()
            .map(|&v| JointLimit {
                velocity: v,
                acceleration: 2.0,
            })
            .collect(),
    )
    .expect("valid limits")
}

fn bench(c: &mut Criterion) {
    let (path, limits) = (path(), limits());
    c.bench_function("parameterize 7-DoF 20 waypoints, blended", |b| {
        b.iter(|| parameterize(black_box(&path), &limits, &Options::default()).expect("valid"))
    });
    let none = Options {
        blend: Blend::None,
        ..Options::default()
    };
    c.bench_function("parameterize 7-DoF 20 waypoints, no blend", |b| {
        b.iter(|| parameterize(black_box(&path), &limits, &none).expect("valid"))
    });
    let timed = parameterize(&path, &limits, &Options::default()).expect("valid");
    c.bench_function("sample 7-DoF 20 waypoints at 10 ms", |b| {
        b.iter(|| timed.sample(black_box(0.01)).expect("valid"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
