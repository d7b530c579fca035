//! Properties of whole trajectories: limits hold at every sample, positions stay within the
//! stated tolerance of the planned polyline, samples are consistent (velocities are the
//! derivative of positions), durations are monotone in the limits and match the analytic
//! optimum on one segment, and degenerate input never panics.

use proptest::prelude::*;
use trajectory::{
    Blend, JointLimit, Limits, Options, Sample, Trajectory, TrajectoryError, distance_to_polyline,
    parameterize,
};

/// Relative slack on every limit: the limits are imposed exactly at the start, middle and end of
/// each TOPP-RA stage and vary between those points only on blend arcs, by a second-order amount
/// (at most ≈ 10⁻⁴ of a limit seen over hundreds of random paths with arcs' stages of 1/64 rad);
/// 10⁻³ leaves room on top of that.
const LIMIT_SLACK: f64 = 1e-3;
/// Absolute slack, for limits met with equality at rounding level.
const ABSOLUTE_SLACK: f64 = 1e-9;

fn names(n: usize) -> Vec<String> {
    (0..n).map(|j| format!("j{j}")).collect()
}

fn limits(v: &[f64], a: &[f64]) -> Limits {
    let joints = v
        .iter()
        .zip(a)
        .map(|(&velocity, &acceleration)| JointLimit {
            velocity,
            acceleration,
        })
        .collect();
    Limits::new(names(v.len()), joints).unwrap()
}

/// The largest ratio |value| / limit over all samples, joints, velocities and accelerations
/// (and the planar speed, when there is one).
fn worst_ratio(samples: &[Sample], limits: &Limits) -> f64 {
    let mut worst: f64 = 0.0;
    for s in samples {
        for (j, l) in limits.joints().iter().enumerate() {
            worst = worst.max((s.velocities[j].abs() - ABSOLUTE_SLACK) / l.velocity);
            worst = worst.max((s.accelerations[j].abs() - ABSOLUTE_SLACK) / l.acceleration);
        }
        if let Some(p) = limits.planar_speed() {
            let speed = s.velocities[p.x].hypot(s.velocities[p.y]);
            worst = worst.max((speed - ABSOLUTE_SLACK) / p.max_speed);
        }
    }
    worst
}

fn check_limits(t: &Trajectory, limits: &Limits, dt: f64) -> Vec<Sample> {
    let samples = t.sample(dt).unwrap();
    let worst = worst_ratio(&samples, limits);
    assert!(
        worst <= 1.0 + LIMIT_SLACK,
        "a limit is exceeded by a factor {worst}"
    );
    samples
}

fn check_tolerance(samples: &[Sample], waypoints: &[Vec<f64>], tolerance: f64) {
    let refs: Vec<&[f64]> = waypoints.iter().map(Vec::as_slice).collect();
    for s in samples {
        let d = distance_to_polyline(&refs, &s.positions);
        assert!(
            d <= tolerance + 1e-9,
            "t = {}: {d} from the polyline",
            s.time
        );
    }
}

/// Positions' central differences match the reported velocities, velocities' differences the
/// accelerations, away from the instants where the acceleration jumps.
fn check_consistency(t: &Trajectory) {
    let h = 1e-6;
    for k in 1..50 {
        let time = t.duration() * k as f64 / 50.0;
        let (a, b, c) = (
            t.sample_at(time - h),
            t.sample_at(time),
            t.sample_at(time + h),
        );
        for j in 0..b.positions.len() {
            let v = (c.positions[j] - a.positions[j]) / (2.0 * h);
            let acc = (c.velocities[j] - a.velocities[j]) / (2.0 * h);
            let (rv, ra) = (b.velocities[j], b.accelerations[j]);
            assert!(
                (v - rv).abs() < 1e-4 * (1.0 + v.abs()),
                "t = {time}: v {v} vs {rv}"
            );
            assert!(
                (acc - ra).abs() < 1e-3 * (1.0 + acc.abs()),
                "t = {time}: a {acc} vs {ra}"
            );
        }
    }
}

fn path_strategy() -> impl Strategy<Value = (Vec<Vec<f64>>, Vec<f64>, Vec<f64>)> {
    (1usize..=7, 2usize..=8).prop_flat_map(|(n, m)| {
        (
            prop::collection::vec(prop::collection::vec(-2.0..2.0f64, n), m),
            prop::collection::vec(0.2..4.0f64, n),
            prop::collection::vec(0.5..5.0f64, n),
        )
    })
}

fn blend_strategy() -> impl Strategy<Value = Blend> {
    prop_oneof![
        Just(Blend::None),
        (0.001..0.3f64).prop_map(|tolerance| Blend::Circular { tolerance }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn limits_hold_and_path_is_followed_within_tolerance(
        (path, v, a) in path_strategy(),
        blend in blend_strategy(),
    ) {
        let l = limits(&v, &a);
        let options = Options { blend, ..Options::default() };
        let t = parameterize(&path, &l, &options).unwrap();
        let samples = check_limits(&t, &l, (t.duration() / 400.0).max(1e-3));
        check_tolerance(&samples, &path, t.tolerance());
        let (first, last) = (&samples[0], samples.last().unwrap());
        prop_assert_eq!(&first.positions, &path[0]);
        for (q, w) in last.positions.iter().zip(path.last().unwrap()) {
            prop_assert!((q - w).abs() < 1e-9);
        }
        prop_assert!(last.velocities.iter().all(|&v| v == 0.0));
    }

    #[test]
    fn scaling_limits_up_never_lengthens_the_trajectory(
        (path, v, a) in path_strategy(),
        blend in blend_strategy(),
        kv in 1.0..3.0f64,
        ka in 1.0..3.0f64,
    ) {
        let l = limits(&v, &a);
        let options = Options { blend, ..Options::default() };
        let slow = parameterize(&path, &l, &options).unwrap().duration();
        let fast = parameterize(&path, &l.scaled(kv, ka).unwrap(), &options).unwrap().duration();
        prop_assert!(fast <= slow * (1.0 + 1e-9), "×({kv}, {ka}) limits: {fast} > {slow}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Any numbers at all — NaN, infinities, subnormals, huge and tiny — give an error or a
    /// trajectory that samples without panicking.
    #[test]
    fn arbitrary_numbers_never_panic(
        path in prop::collection::vec(prop::collection::vec(prop::num::f64::ANY, 2), 0..5),
        tolerance in prop::num::f64::ANY,
        dt in prop::num::f64::ANY,
    ) {
        let l = limits(&[1.0, 2.0], &[1.0, 3.0]);
        let options = Options { blend: Blend::Circular { tolerance }, ..Options::default() };
        if let Ok(t) = parameterize(&path, &l, &options) {
            prop_assert!(t.duration().is_finite() && t.duration() >= 0.0);
            let _ = t.sample(dt);
            let _ = t.sample(t.duration() / 7.0 + 1e-3);
        }
    }
}

#[test]
fn velocities_and_accelerations_are_derivatives_of_positions() {
    let path = [
        vec![0.0, 0.0, 0.0],
        vec![1.0, 0.5, -0.3],
        vec![0.2, 1.0, 0.4],
        vec![0.8, 1.2, 1.0],
    ];
    let l = limits(&[1.0, 1.5, 2.0], &[2.0, 1.0, 3.0]);
    for blend in [Blend::None, Blend::Circular { tolerance: 0.1 }] {
        check_consistency(
            &parameterize(
                &path,
                &l,
                &Options {
                    blend,
                    ..Options::default()
                },
            )
            .unwrap(),
        );
    }
}

/// The time-optimal duration of a rest-to-rest move of length `d` under `v`, `a`.
fn trapezoid(d: f64, v: f64, a: f64) -> f64 {
    if d >= v * v / a {
        d / v + v / a
    } else {
        2.0 * (d / a).sqrt()
    }
}

#[test]
fn one_segment_takes_the_analytic_bang_bang_or_trapezoidal_time() {
    // Joint 0 moves 2.0 under (1.0, 0.5); joint 1 moves 1.0 under (3.0, 4.0). Along the line the
    // path speed is limited by each joint's limit over its share of the direction.
    let cases: [(&[f64], &[f64], &[f64]); 3] = [
        (&[2.0, 1.0], &[1.0, 3.0], &[0.5, 4.0]), // trapezoid, joint 0 limits
        (&[0.3, 0.1], &[5.0, 5.0], &[1.0, 1.0]), // bang-bang
        (&[1.0, -3.0], &[0.4, 2.0], &[9.0, 1.0]), // mixed: velocity of one, acceleration of other
    ];
    for (d, v, a) in cases {
        let len = d.iter().map(|x| x * x).sum::<f64>().sqrt();
        let speed = d
            .iter()
            .zip(v)
            .map(|(d, v)| v * len / d.abs())
            .fold(f64::INFINITY, f64::min);
        let accel = d
            .iter()
            .zip(a)
            .map(|(d, a)| a * len / d.abs())
            .fold(f64::INFINITY, f64::min);
        let expected = trapezoid(len, speed, accel);
        let path = [vec![0.0; 2], d.to_vec()];
        for blend in [Blend::None, Blend::default()] {
            let t = parameterize(
                &path,
                &limits(v, a),
                &Options {
                    blend,
                    ..Options::default()
                },
            )
            .unwrap();
            let err = (t.duration() - expected) / expected;
            assert!(
                (-1e-9..2e-3).contains(&err),
                "{d:?}: {} vs analytic {expected}",
                t.duration()
            );
        }
    }
}

#[test]
fn planar_speed_limit_binds_on_a_diagonal() {
    // Each axis may go 1 m/s, so unconstrained the diagonal goes √2 m/s; the combined limit is 1.
    let l = limits(&[1.0, 1.0, 1.0], &[10.0, 10.0, 10.0])
        .with_planar_speed("j0", "j1", 1.0)
        .unwrap();
    let path = [
        vec![0.0, 0.0, 0.0],
        vec![3.0, 3.0, 0.5],
        vec![3.0, 6.0, 0.0],
    ];
    let t = parameterize(&path, &l, &Options::default()).unwrap();
    let samples = check_limits(&t, &l, 0.01);
    let top = samples
        .iter()
        .map(|s| s.velocities[0].hypot(s.velocities[1]))
        .fold(0.0, f64::max);
    assert!(top > 0.99, "the planar limit is reached: {top}");
    let free = limits(&[1.0, 1.0, 1.0], &[10.0, 10.0, 10.0]);
    assert!(
        parameterize(&path, &free, &Options::default())
            .unwrap()
            .duration()
            < t.duration()
    );
}

#[test]
fn repeated_waypoints_zero_segments_and_reversals_are_handled() {
    let l = limits(&[1.0, 1.0], &[1.0, 1.0]);
    let a = vec![0.0, 0.0];
    let b = vec![1.0, 0.0];
    let plain = parameterize(&[a.clone(), b.clone()], &l, &Options::default()).unwrap();
    let repeated = [
        a.clone(),
        a.clone(),
        b.clone(),
        vec![1.0 + 1e-12, 0.0],
        b.clone(),
    ];
    let t = parameterize(&repeated, &l, &Options::default()).unwrap();
    assert!((t.duration() - plain.duration()).abs() < 1e-12);
    // There and back: a reversal, stopping at the far end even with blending.
    let back = parameterize(&[a.clone(), b.clone(), a.clone()], &l, &Options::default()).unwrap();
    assert!((back.duration() - 2.0 * plain.duration()).abs() < 1e-9);
    let far = back.sample_at(plain.duration());
    assert!((far.positions[0] - 1.0).abs() < 1e-9 && far.velocities[0].abs() < 1e-9);
}

#[test]
fn degenerate_limits_and_inputs_are_typed_errors() {
    let zero = Limits::new(
        names(1),
        vec![JointLimit {
            velocity: 0.0,
            acceleration: 1.0,
        }],
    );
    assert!(zero.is_err());
    let l = limits(&[1.0], &[1.0]);
    let nan = parameterize(&[vec![0.0], vec![f64::NAN]], &l, &Options::default());
    assert!(matches!(
        nan,
        Err(TrajectoryError::NotFinite { index: 1, .. })
    ));
    let inf = parameterize(&[vec![f64::NEG_INFINITY]], &l, &Options::default());
    assert!(matches!(
        inf,
        Err(TrajectoryError::NotFinite { index: 0, .. })
    ));
}

#[test]
fn tiny_and_huge_paths_stay_finite() {
    let l = limits(&[1.0, 1.0], &[1.0, 1.0]);
    for scale in [1e-8, 1e-3, 1e3, 1e6] {
        let path = [vec![0.0, 0.0], vec![scale, 0.0], vec![scale, scale]];
        let t = parameterize(&path, &l, &Options::default()).unwrap();
        assert!(
            t.duration().is_finite() && t.duration() > 0.0,
            "{scale}: {}",
            t.duration()
        );
        check_limits(&t, &l, t.duration() / 100.0);
    }
}
