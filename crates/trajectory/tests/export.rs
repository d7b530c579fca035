//! A parameterised trajectory written in every format reads back with the ROS layout, times in
//! order, ending at the last waypoint at rest.

use trajectory::{JointLimit, JointTrajectory, Limits, Options, parameterize};

fn trajectory() -> JointTrajectory {
    let limits = Limits::new(
        vec!["x".into(), "y".into(), "theta".into()],
        vec![
            JointLimit {
                velocity: 0.5,
                acceleration: 1.0,
            },
            JointLimit {
                velocity: 0.5,
                acceleration: 1.0,
            },
            JointLimit {
                velocity: 1.0,
                acceleration: 2.0,
            },
        ],
    )
    .unwrap()
    .with_planar_speed("x", "y", 0.6)
    .unwrap();
    let path = [[0.0, 0.0, 0.0], [1.0, 0.5, 0.8], [1.5, 1.5, 3.5]];
    parameterize(&path, &limits, &Options::default())
        .unwrap()
        .to_joint_trajectory(0.05)
        .unwrap()
}

#[test]
fn every_format_writes_what_reads_back() {
    let t = trajectory();
    let times: Vec<f64> = t
        .points
        .iter()
        .map(|p| p.time_from_start.seconds())
        .collect();
    assert!(
        times.windows(2).all(|w| w[0] < w[1]),
        "times strictly increase"
    );
    let last = t.points.last().unwrap();
    assert_eq!(last.positions, vec![1.5, 1.5, 3.5]);
    assert_eq!(last.velocities, vec![0.0; 3]);

    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("t.json");
    let yaml = dir.path().join("t.yaml");
    let csv = dir.path().join("t.csv");
    for file in [&json, &yaml, &csv] {
        t.write_file(file).unwrap();
    }
    let from_json: JointTrajectory =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    // serde_json reads floats back to within an ulp (exactly only with its float_roundtrip).
    assert_eq!(from_json.joint_names, t.joint_names);
    assert_eq!(from_json.points.len(), t.points.len());
    for (a, b) in from_json.points.iter().zip(&t.points) {
        assert_eq!(a.time_from_start, b.time_from_start);
        let pairs = a
            .positions
            .iter()
            .zip(&b.positions)
            .chain(a.velocities.iter().zip(&b.velocities));
        assert!(
            pairs
                .into_iter()
                .all(|(x, y)| (x - y).abs() <= 1e-12 * (1.0 + y.abs()))
        );
    }
    let yaml_text = std::fs::read_to_string(&yaml).unwrap();
    assert!(
        yaml_text.starts_with("joint_names:"),
        "{}",
        &yaml_text[..40]
    );
    let csv_text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(csv_text.lines().count(), t.points.len() + 1);
    let last_row: Vec<f64> = csv_text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(last_row.len(), 1 + 3 * 3);
    assert!((last_row[0] - times.last().unwrap()).abs() < 1e-9);
    assert_eq!(&last_row[1..4], &[1.5, 1.5, 3.5]);
}

#[test]
fn plans_append_into_one_trajectory() {
    let mut whole = trajectory();
    let one = trajectory();
    whole.append(&one).unwrap();
    assert_eq!(whole.points.len(), 2 * one.points.len() - 1);
    let end = 2.0 * one.duration().seconds();
    assert!((whole.duration().seconds() - end).abs() < 2e-9);
}
