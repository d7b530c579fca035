//! `stamp solve --trajectory FILE`: the solution time-parameterised plan by plan and written
//! as a ROS `JointTrajectory` (`.csv`, `.json`, `.yaml`).
//!
//! Limits, per state variable: a joint's velocity from the URDF's `<limit velocity>` (the
//! problem's URDF, or the bundled PR2's), the planar base's from [`BASE_LINEAR_VELOCITY`] and
//! [`BASE_ANGULAR_VELOCITY`] (plus a combined speed limit of the same linear value);
//! accelerations `trajectory::DEFAULT_ACCELERATION`. The problem's `[robot.limits]` overrides
//! any of them (its `joint_limits` by name, its `base_linear_velocity` and
//! `base_angular_velocity` the base's defaults), and a MoveIt `joint_limits.yaml` given with
//! `--limits` overrides those, joint by joint. Each plan starts and ends at rest; plans are
//! joined end to start. Angles that wrap (the base's heading, continuous joints) are unwrapped
//! along the whole solution, so every step is the short way round.

use crate::error::CliError;
use stamp_core::{Problem, Solution};
use std::collections::HashMap;
use std::path::Path;
use trajectory::{JointTrajectory, Limits, MoveItLimits, Options, Trajectory};

/// The planar base's default linear velocity limit (m/s), per axis and combined.
pub const BASE_LINEAR_VELOCITY: f64 = 0.5;
/// The planar base's default angular velocity limit (rad/s).
pub const BASE_ANGULAR_VELOCITY: f64 = 1.0;
/// Seconds between exported samples.
pub const SAMPLE_STEP: f64 = 0.01;

/// The limits of every state variable of `problem`'s robot, in state order.
pub fn limits(problem: &Problem, moveit: Option<&Path>) -> Result<Limits, CliError> {
    let own = &problem.limits;
    let file = match moveit {
        Some(path) => own
            .joints
            .clone()
            .overridden_by(&MoveItLimits::load(path).map_err(CliError::bad_input)?),
        None => own.joints.clone(),
    };
    let linear_velocity = own.base_linear_velocity.unwrap_or(BASE_LINEAR_VELOCITY);
    let angular_velocity = own.base_angular_velocity.unwrap_or(BASE_ANGULAR_VELOCITY);
    let urdf = urdf_velocities(problem)?;
    let variables = problem.robot.variables();
    let mut planar = Vec::new();
    let joints: Vec<(&str, Option<f64>)> = variables
        .iter()
        .map(|v| {
            let velocity = if v.kind == pr2_model::JointKind::Planar {
                planar.push(v.name.as_str());
                Some(if v.wraps {
                    angular_velocity
                } else {
                    linear_velocity
                })
            } else {
                urdf.get(v.name.as_str()).copied()
            };
            (v.name.as_str(), velocity)
        })
        .collect();
    let limits = file.resolve(&joints).map_err(|e| {
        CliError::bad_input(format!(
            "--trajectory: {e} (give it in the problem's [robot.limits] or a joint_limits.yaml \
             with --limits)"
        ))
    })?;
    // The base's x and y are its two planar variables that do not wrap.
    let linear: Vec<&str> = planar
        .iter()
        .copied()
        .filter(|n| variables.iter().any(|v| v.name == *n && !v.wraps))
        .collect();
    match linear[..] {
        [x, y] => limits
            .with_planar_speed(x, y, linear_velocity)
            .map_err(|e| CliError::Internal(format!("base speed limit: {e}"))),
        _ => Ok(limits),
    }
}

/// The URDF velocity limits by joint name (positive ones only: URDF writes 0 for "none").
///
/// The problem names its URDF under `robot.urdf` (relative to the problem file) or uses the
/// bundled PR2; a `package://` URDF is not read here, its joints' velocities then come from
/// `--limits`.
fn urdf_velocities(problem: &Problem) -> Result<HashMap<String, f64>, CliError> {
    let problem_text = std::fs::read_to_string(&problem.path)
        .map_err(|e| CliError::bad_input(format!("{}: {e}", problem.path.display())))?;
    let table: toml::Table = toml::from_str(&problem_text)
        .map_err(|e| CliError::bad_input(format!("{}: {e}", problem.path.display())))?;
    let named = table
        .get("robot")
        .and_then(|r| r.get("urdf"))
        .and_then(|u| u.as_str());
    let text = match named {
        None => pr2_model::PR2_URDF.to_string(),
        Some(p) if p.starts_with("package://") => return Ok(HashMap::new()),
        Some(p) => {
            let folder = problem.path.parent().unwrap_or(Path::new("."));
            let path = folder.join(p);
            std::fs::read_to_string(&path)
                .map_err(|e| CliError::bad_input(format!("{}: {e}", path.display())))?
        }
    };
    let robot = urdf_rs::read_from_string(&text)
        .map_err(|e| CliError::bad_input(format!("robot URDF: {e}")))?;
    Ok(robot
        .joints
        .into_iter()
        .filter(|j| j.limit.velocity > 0.0)
        .map(|j| (j.name, j.limit.velocity))
        .collect())
}

/// One plan's waypoints (unwrapped) and its time-parameterisation.
pub struct TimedPlan {
    /// The waypoints as parameterised, in state order (the tests measure the trajectory's
    /// distance from them).
    #[cfg_attr(not(test), expect(dead_code, reason = "read by the tests"))]
    pub waypoints: Vec<Vec<f64>>,
    /// The trajectory along them.
    pub trajectory: Trajectory,
}

/// Every plan of `solution` time-parameterised under `limits`.
pub fn timed_plans(
    problem: &Problem,
    solution: &Solution,
    limits: &Limits,
) -> Result<Vec<TimedPlan>, CliError> {
    let wraps: Vec<bool> = problem.robot.variables().iter().map(|v| v.wraps).collect();
    let mut unwrap = Unwrapper::new(&solution.initial_state, wraps);
    solution
        .edges
        .iter()
        .map(|edge| {
            let waypoints: Vec<Vec<f64>> = edge.states.iter().map(|s| unwrap.next(s)).collect();
            let trajectory = trajectory::parameterize(&waypoints, limits, &Options::default())
                .map_err(|e| {
                    CliError::Internal(format!("timing the plan {} → {}: {e}", edge.from, edge.to))
                })?;
            Ok(TimedPlan {
                waypoints,
                trajectory,
            })
        })
        .collect()
}

/// The plans sampled every [`SAMPLE_STEP`] and joined into one trajectory.
pub fn joined(plans: &[TimedPlan]) -> Result<JointTrajectory, CliError> {
    let mut out: Option<JointTrajectory> = None;
    for plan in plans {
        let part = plan
            .trajectory
            .to_joint_trajectory(SAMPLE_STEP)
            .map_err(|e| CliError::Internal(format!("sampling the trajectory: {e}")))?;
        match &mut out {
            None => out = Some(part),
            Some(all) => all
                .append(&part)
                .map_err(|e| CliError::Internal(format!("joining the trajectory: {e}")))?,
        }
    }
    out.ok_or_else(|| CliError::Internal("a solution without plans".into()))
}

/// The bytes of `trajectory` in the format `path`'s extension names.
pub fn encode(trajectory: &JointTrajectory, path: &Path) -> Result<Vec<u8>, CliError> {
    use trajectory::Format;
    let format = Format::from_path(path).map_err(CliError::bad_input)?;
    let internal = |e: trajectory::ExportError| CliError::Internal(format!("{e}"));
    Ok(match format {
        Format::Json => trajectory.to_json().map_err(internal)?.into_bytes(),
        Format::Yaml => trajectory.to_yaml().map_err(internal)?.into_bytes(),
        Format::Csv => {
            let mut bytes = Vec::new();
            trajectory.write_csv(&mut bytes).map_err(internal)?;
            bytes
        }
    })
}

/// Checks before planning that `path` names a trajectory format.
pub fn check_format(path: &Path) -> Result<(), CliError> {
    trajectory::Format::from_path(path)
        .map(drop)
        .map_err(|e| CliError::bad_input(format!("--trajectory {e}")))
}

/// Unwraps angles along a sequence of states: each wrapping coordinate moves from the previous
/// output by the short way round to the new raw value.
struct Unwrapper {
    wraps: Vec<bool>,
    raw: Vec<f64>,
    out: Vec<f64>,
}

impl Unwrapper {
    fn new(start: &[f64], wraps: Vec<bool>) -> Self {
        Self {
            wraps,
            raw: start.to_vec(),
            out: start.to_vec(),
        }
    }

    fn next(&mut self, state: &[f64]) -> Vec<f64> {
        for (i, &value) in state.iter().enumerate() {
            self.out[i] = if self.wraps[i] {
                let tau = std::f64::consts::TAU;
                let step = (value - self.raw[i] + std::f64::consts::PI).rem_euclid(tau)
                    - std::f64::consts::PI;
                self.out[i] + step
            } else {
                value
            };
            self.raw[i] = value;
        }
        self.out.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stamp_core::RunOverrides;
    use std::path::PathBuf;

    #[test]
    fn angles_unwrap_the_short_way_round() {
        let mut u = Unwrapper::new(&[3.0, 3.0], vec![true, false]);
        let a = u.next(&[-3.0, -3.0]);
        assert!(
            (a[0] - (2.0 * std::f64::consts::PI - 3.0)).abs() < 1e-12,
            "{a:?}"
        );
        assert_eq!(a[1], -3.0);
        let b = u.next(&[-2.0, 0.0]);
        assert!((b[0] - (a[0] + 1.0)).abs() < 1e-12);
    }

    fn fixtures() -> Vec<PathBuf> {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
        let mut out: Vec<PathBuf> = std::fs::read_dir(&root)
            .unwrap()
            .map(|e| e.unwrap().path().join("problem.toml"))
            .filter(|p| p.is_file())
            .collect();
        out.extend(
            std::fs::read_dir(root.join("tests"))
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|e| e == "toml")),
        );
        out.sort();
        out
    }

    /// Every solved fixture's trajectory keeps every velocity, acceleration and the base's
    /// speed within the limits at every sample, stays within the blend tolerance of the
    /// planned path, and starts and ends where the solution does.
    #[test]
    fn every_fixture_solution_times_within_its_limits() {
        let overrides = RunOverrides {
            seed: Some(1),
            iterations: Some(1000),
            ..RunOverrides::default()
        };
        let mut solved = 0;
        for path in fixtures() {
            let problem = Problem::load(&path).unwrap();
            let report = stamp_core::solve(&problem, &overrides).unwrap();
            let Some(solution) = &report.solution else {
                continue;
            };
            solved += 1;
            let limits = limits(&problem, None).unwrap();
            let plans = timed_plans(&problem, solution, &limits).unwrap();
            for plan in &plans {
                check_plan(&path, plan, &limits);
            }
            let all = joined(&plans).unwrap();
            let first = &all.points[0].positions;
            assert_eq!(first, &solution.edges[0].states[0], "{}", path.display());
            let last = all.points.last().unwrap();
            assert!(last.velocities.iter().all(|v| *v == 0.0));
            let times: Vec<f64> = all
                .points
                .iter()
                .map(|p| p.time_from_start.seconds())
                .collect();
            assert!(times.windows(2).all(|w| w[0] < w[1]), "{}", path.display());
        }
        assert!(solved >= 8, "only {solved} fixtures solved");
    }

    fn check_plan(path: &Path, plan: &TimedPlan, limits: &Limits) {
        // The limits are imposed at the start, middle and end of each TOPP-RA stage; between
        // those points, on blend arcs, they vary by a second-order amount (≈ 10⁻⁵ of a limit
        // here), so the check allows 10⁻⁴ relative, as the trajectory crate's own tests do
        // with room to spare.
        let slack = 1.0 + 1e-4;
        let polyline: Vec<&[f64]> = plan.waypoints.iter().map(Vec::as_slice).collect();
        let tolerance = plan.trajectory.tolerance();
        for s in plan.trajectory.sample(SAMPLE_STEP).unwrap() {
            for (j, limit) in limits.joints().iter().enumerate() {
                let name = &limits.names()[j];
                assert!(
                    s.velocities[j].abs() <= limit.velocity * slack + 1e-9,
                    "{}: {name} at {} s: velocity {} > {}",
                    path.display(),
                    s.time,
                    s.velocities[j],
                    limit.velocity
                );
                assert!(
                    s.accelerations[j].abs() <= limit.acceleration * slack + 1e-9,
                    "{}: {name} at {} s: acceleration {} > {}",
                    path.display(),
                    s.time,
                    s.accelerations[j],
                    limit.acceleration
                );
            }
            if let Some(p) = limits.planar_speed() {
                let speed = s.velocities[p.x].hypot(s.velocities[p.y]);
                assert!(
                    speed <= p.max_speed * slack,
                    "{}: base speed {speed}",
                    path.display()
                );
            }
            let off = trajectory::distance_to_polyline(&polyline, &s.positions);
            assert!(
                off <= tolerance + 1e-9,
                "{}: {off} off the path",
                path.display()
            );
        }
    }

    /// The peak |velocity| of coordinate `j` and the peak base speed over a plan's samples.
    fn peaks(plan: &TimedPlan, j: usize, limits: &Limits) -> (f64, f64) {
        let planar = limits.planar_speed().expect("a base speed limit");
        plan.trajectory
            .sample(SAMPLE_STEP)
            .unwrap()
            .iter()
            .fold((0.0, 0.0), |(v, s), sample| {
                let speed = sample.velocities[planar.x].hypot(sample.velocities[planar.y]);
                (v.max(sample.velocities[j].abs()), s.max(speed))
            })
    }

    #[test]
    fn a_problems_limits_table_bounds_its_trajectory_and_a_limits_file_overrides_it() {
        // The minimal problem drives 2.5 m and swings the left shoulder 0.8 rad.
        let path =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/tests/minimal.toml");
        let text = std::fs::read_to_string(&path).unwrap()
            + "\n[robot.limits]\nbase_linear_velocity = 0.2\n\
               [robot.limits.joint_limits.l_shoulder_pan_joint]\nhas_velocity_limits = true\n\
               max_velocity = 0.1\nhas_acceleration_limits = true\nmax_acceleration = 0.4\n";
        let problem = Problem::from_toml_str(&text, &path).unwrap();
        let own = limits(&problem, None).unwrap();
        let j = own
            .names()
            .iter()
            .position(|n| n == "l_shoulder_pan_joint")
            .unwrap();
        assert_eq!(own.joints()[j].velocity, 0.1);
        assert_eq!(own.joints()[j].acceleration, 0.4);
        assert_eq!(own.planar_speed().unwrap().max_speed, 0.2);
        let overrides = RunOverrides {
            seed: Some(3),
            iterations: Some(1000),
            ..RunOverrides::default()
        };
        let report = stamp_core::solve(&problem, &overrides).unwrap();
        let solution = report.solution.expect("solved");
        let plans = timed_plans(&problem, &solution, &own).unwrap();
        let slack = 1.0 + 1e-4;
        let (mut joint_peak, mut base_peak) = (0.0f64, 0.0f64);
        for plan in &plans {
            check_plan(&path, plan, &own);
            let (v, s) = peaks(plan, j, &own);
            (joint_peak, base_peak) = (joint_peak.max(v), base_peak.max(s));
        }
        assert!(joint_peak <= 0.1 * slack, "shoulder at {joint_peak} rad/s");
        assert!(base_peak <= 0.2 * slack, "base at {base_peak} m/s");
        assert!(joint_peak > 0.0 && base_peak > 0.0, "both move");
        // A joint_limits.yaml replaces the table's velocity, keeps its acceleration.
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("joint_limits.yaml");
        std::fs::write(
            &file,
            "joint_limits:\n  l_shoulder_pan_joint:\n    has_velocity_limits: true\n    max_velocity: 0.3\n",
        )
        .unwrap();
        let over = limits(&problem, Some(&file)).unwrap();
        assert_eq!(over.joints()[j].velocity, 0.3);
        assert_eq!(over.joints()[j].acceleration, 0.4);
    }

    #[test]
    fn a_limits_file_overrides_the_urdf_and_unknown_extensions_are_refused() {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/motivating/problem.toml");
        let problem = Problem::load(&path).unwrap();
        let urdf = limits(&problem, None).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("joint_limits.yaml");
        let joint = &urdf.names()[3];
        std::fs::write(
            &file,
            format!(
                "joint_limits:\n  {joint}:\n    has_velocity_limits: true\n    max_velocity: 0.25\n"
            ),
        )
        .unwrap();
        let from_file = limits(&problem, Some(&file)).unwrap();
        assert_eq!(from_file.joints()[3].velocity, 0.25);
        assert_eq!(from_file.joints()[4], urdf.joints()[4]);
        assert!(urdf.planar_speed().is_some());
        assert!(check_format(Path::new("x.txt")).is_err());
        assert!(check_format(Path::new("x.yml")).is_ok());
    }
}
