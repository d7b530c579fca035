//! The time-parameterised path: building it from waypoints and sampling it at any time.

use crate::export::JointTrajectory;
use crate::limits::Limits;
use crate::path::{self, Blend, Section};
use crate::topp::{self, Profile};

/// Grid stages over the whole path by default: a stage is at most 1/1000 of the path's length
/// (arcs are cut finer where they turn, see [`Options::stages`]).
pub const DEFAULT_STAGES: usize = 1000;

/// The most samples [`Trajectory::sample`] produces, so a tiny `dt` is an error, not an
/// exhausted memory.
pub const MAX_SAMPLES: usize = 10_000_000;

/// How a path is parameterised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Corner treatment; by default circular blends within 0.01 of the waypoints.
    pub blend: Blend,
    /// Number of grid stages of TOPP-RA over the whole path's length (each arc also gets at
    /// least one stage per 1/64 rad it turns). More stages come closer to the continuous
    /// optimum (the switch between accelerating and braking falls within a stage); the
    /// work is linear in the number. At least 1.
    pub stages: usize,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            blend: Blend::default(),
            stages: DEFAULT_STAGES,
        }
    }
}

/// Why a path or a sampling request is refused.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum TrajectoryError {
    /// No waypoints at all.
    #[error("the path has no waypoints")]
    NoWaypoints,
    /// A waypoint's length differs from the limits' number of joints.
    #[error("waypoint {index} has {found} coordinates, the limits have {expected}")]
    Dimension {
        /// The waypoint's index.
        index: usize,
        /// The limits' number of coordinates.
        expected: usize,
        /// The waypoint's.
        found: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("waypoint {index}, joint `{joint}`: {value} is not finite")]
    NotFinite {
        /// The waypoint's index.
        index: usize,
        /// The coordinate's name.
        joint: String,
        /// The value.
        value: f64,
    },
    /// The blend tolerance is negative or not finite.
    #[error("blend tolerance {0} is not a finite number ≥ 0")]
    Tolerance(f64),
    /// Zero grid stages.
    #[error("the grid needs at least one stage")]
    NoStages,
    /// The path's length overflows (coordinates near the largest finite numbers), or its scale
    /// against the limits makes the timing overflow.
    #[error("the path's length {0} is beyond what f64 arithmetic can time-parameterise")]
    Length(f64),
    /// The sampling step is not a finite positive number, or makes too many samples.
    #[error(
        "time step {dt} s: not a finite positive number, or more than {MAX_SAMPLES} samples over {duration} s"
    )]
    TimeStep {
        /// The step.
        dt: f64,
        /// The trajectory's duration.
        duration: f64,
    },
}

/// The state of the trajectory at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Seconds from the start.
    pub time: f64,
    /// Positions, in the limits' coordinate order.
    pub positions: Vec<f64>,
    /// Velocities.
    pub velocities: Vec<f64>,
    /// Accelerations.
    pub accelerations: Vec<f64>,
}

#[derive(Debug, Clone)]
struct TimedSection {
    section: Section,
    profile: Profile,
    start: f64,
}

/// A time-optimal trajectory along a path, starting and ending at rest.
#[derive(Debug, Clone)]
pub struct Trajectory {
    names: Vec<String>,
    /// The first waypoint: the whole trajectory when the path has no length.
    first: Vec<f64>,
    /// The last waypoint, where the trajectory ends at rest.
    last: Vec<f64>,
    sections: Vec<TimedSection>,
    duration: f64,
    tolerance: f64,
}

/// Time-optimal parameterisation of the path through `waypoints` (each with one coordinate per
/// joint of `limits`, in that order) under `limits`.
///
/// Continuous joints (and a base's heading) must be unwrapped by the caller: consecutive
/// waypoints are joined by straight lines in the coordinates as given, so a jump from π − ε to
/// −π + ε is a turn of almost 2π, not of 2ε.
///
/// One waypoint, or only repeats of one, gives a trajectory of duration zero that holds it.
pub fn parameterize<W: AsRef<[f64]>>(
    waypoints: &[W],
    limits: &Limits,
    options: &Options,
) -> Result<Trajectory, TrajectoryError> {
    let refs: Vec<&[f64]> = waypoints.iter().map(AsRef::as_ref).collect();
    validate(&refs, limits, options)?;
    let points = path::dedup(&refs);
    let tolerance = match options.blend {
        Blend::None => 0.0,
        Blend::Circular { tolerance } => tolerance,
    };
    let mut trajectory = Trajectory {
        names: limits.names().to_vec(),
        first: points[0].clone(),
        last: points[points.len() - 1].clone(),
        sections: Vec::new(),
        duration: 0.0,
        tolerance,
    };
    if points.len() < 2 {
        return Ok(trajectory);
    }
    let sections = path::sections(&points, options.blend);
    let total: f64 = sections.iter().map(Section::length).sum();
    if !total.is_finite() {
        return Err(TrajectoryError::Length(total));
    }
    let ds = total / options.stages as f64;
    for section in sections {
        let profile = topp::solve(&section, limits, ds);
        let start = trajectory.duration;
        trajectory.duration += profile.duration();
        trajectory.sections.push(TimedSection {
            section,
            profile,
            start,
        });
    }
    if !trajectory.duration.is_finite() {
        return Err(TrajectoryError::Length(total));
    }
    Ok(trajectory)
}

fn validate(
    waypoints: &[&[f64]],
    limits: &Limits,
    options: &Options,
) -> Result<(), TrajectoryError> {
    if waypoints.is_empty() {
        return Err(TrajectoryError::NoWaypoints);
    }
    for (index, w) in waypoints.iter().enumerate() {
        if w.len() != limits.len() {
            return Err(TrajectoryError::Dimension {
                index,
                expected: limits.len(),
                found: w.len(),
            });
        }
        if let Some((j, &value)) = w.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(TrajectoryError::NotFinite {
                index,
                joint: limits.names()[j].clone(),
                value,
            });
        }
    }
    if let Blend::Circular { tolerance } = options.blend
        && !(tolerance.is_finite() && tolerance >= 0.0)
    {
        return Err(TrajectoryError::Tolerance(tolerance));
    }
    if options.stages == 0 {
        return Err(TrajectoryError::NoStages);
    }
    Ok(())
}

impl Trajectory {
    /// Seconds from start to end.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The largest distance (Euclidean, in the coordinates' units) of the trajectory's positions
    /// from the polyline through the waypoints: the blend tolerance, 0 without blending.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The coordinates' names, from the limits.
    pub fn joint_names(&self) -> &[String] {
        &self.names
    }

    /// The state at `time` seconds: the former name of [`Trajectory::sample_at`].
    #[deprecated(since = "0.1.0", note = "renamed `sample_at`")]
    pub fn at(&self, time: f64) -> Sample {
        self.sample_at(time)
    }

    /// The state at `time` seconds (clamped to [0, duration]).
    pub fn sample_at(&self, time: f64) -> Sample {
        let time = time.clamp(0.0, self.duration);
        let n = self.first.len();
        // The end is exact (section start times are sums, so `time - start` could round short).
        let end = time >= self.duration;
        let mut sample = Sample {
            time,
            positions: if end {
                self.last.clone()
            } else {
                self.first.clone()
            },
            velocities: vec![0.0; n],
            accelerations: vec![0.0; n],
        };
        // The last section that has started; at a stop between two, the later one (at rest).
        let index = self.sections.partition_point(|s| s.start <= time);
        if let Some(timed) = index
            .checked_sub(1)
            .map(|i| &self.sections[i])
            .filter(|_| !end)
        {
            timed.state(time - timed.start, &mut sample);
        }
        sample
    }

    /// Samples every `dt` seconds from 0, and the end (duration) whatever `dt`.
    pub fn sample(&self, dt: f64) -> Result<Vec<Sample>, TrajectoryError> {
        let error = TrajectoryError::TimeStep {
            dt,
            duration: self.duration,
        };
        if !(dt.is_finite() && dt > 0.0) {
            return Err(error);
        }
        let steps = (self.duration / dt).floor();
        if steps >= MAX_SAMPLES as f64 {
            return Err(error);
        }
        // Steps that fall on the end within rounding are the end itself, sampled exactly.
        let before_end = |k: &usize| (*k as f64) * dt < self.duration - 1e-9 * dt;
        let mut out: Vec<Sample> = (0..=steps as usize)
            .take_while(before_end)
            .map(|k| self.sample_at(k as f64 * dt))
            .collect();
        out.push(self.sample_at(self.duration));
        Ok(out)
    }

    /// The samples every `dt` seconds as a ROS `trajectory_msgs/JointTrajectory`.
    pub fn to_joint_trajectory(&self, dt: f64) -> Result<JointTrajectory, TrajectoryError> {
        Ok(JointTrajectory::from_samples(
            self.names.clone(),
            &self.sample(dt)?,
        ))
    }
}

impl TimedSection {
    /// Fills `sample` with the state `time` seconds into the section.
    fn state(&self, time: f64, sample: &mut Sample) {
        let p = &self.profile;
        let n = sample.positions.len();
        let stages = p.u.len();
        if time >= p.duration() {
            // At rest at the section's end.
            let last = &self.section.pieces[p.piece[stages - 1]];
            last.position(last.length(), &mut sample.positions);
            return;
        }
        let i = p.t.partition_point(|&t| t <= time).clamp(1, stages) - 1;
        let tau = time - p.t[i];
        let delta = p.delta[i];
        let ds = (p.x[i].sqrt() * tau + 0.5 * p.u[i] * tau * tau).clamp(0.0, delta);
        let sdot2 = (p.x[i] + 2.0 * p.u[i] * ds).max(0.0);
        let sdot = sdot2.sqrt();
        let piece = &self.section.pieces[p.piece[i]];
        let local = p.local[i] + ds;
        let mut tangent = vec![0.0; n];
        let mut curvature = vec![0.0; n];
        piece.position(local, &mut sample.positions);
        piece.tangent(local, &mut tangent);
        piece.curvature(local, &mut curvature);
        for j in 0..n {
            sample.velocities[j] = tangent[j] * sdot;
            sample.accelerations[j] = tangent[j] * p.u[i] + curvature[j] * sdot2;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::limits::JointLimit;

    fn limits(n: usize) -> Limits {
        Limits::new(
            (0..n).map(|j| format!("j{j}")).collect(),
            vec![
                JointLimit {
                    velocity: 1.0,
                    acceleration: 2.0
                };
                n
            ],
        )
        .unwrap()
    }

    #[test]
    fn one_waypoint_and_repeats_hold_still() {
        for path in [vec![vec![0.5, 1.0]], vec![vec![0.5, 1.0]; 4]] {
            let t = parameterize(&path, &limits(2), &Options::default()).unwrap();
            assert_eq!(t.duration(), 0.0);
            let s = t.sample(0.1).unwrap();
            assert_eq!(s.len(), 1);
            assert_eq!(s[0].positions, vec![0.5, 1.0]);
            assert_eq!(s[0].velocities, vec![0.0, 0.0]);
        }
    }

    #[test]
    #[allow(deprecated)]
    fn the_former_name_at_samples_as_sample_at_does() {
        let path = [vec![0.0, 1.0], vec![1.0, -1.0]];
        let t = parameterize(&path, &limits(2), &Options::default()).unwrap();
        for time in [0.0, 0.3 * t.duration(), t.duration(), 2.0 * t.duration()] {
            assert_eq!(t.at(time), t.sample_at(time));
        }
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        let l = limits(2);
        let o = Options::default();
        let none: [Vec<f64>; 0] = [];
        assert_eq!(
            parameterize(&none, &l, &o).unwrap_err(),
            TrajectoryError::NoWaypoints
        );
        assert!(matches!(
            parameterize(&[vec![0.0, 0.0], vec![1.0]], &l, &o),
            Err(TrajectoryError::Dimension {
                index: 1,
                expected: 2,
                found: 1
            })
        ));
        assert!(matches!(
            parameterize(&[vec![0.0, f64::NAN]], &l, &o),
            Err(TrajectoryError::NotFinite { index: 0, ref joint, .. }) if joint == "j1"
        ));
        let bad = Options {
            blend: Blend::Circular { tolerance: -1.0 },
            ..o
        };
        assert_eq!(
            parameterize(&[vec![0.0, 0.0]], &l, &bad).unwrap_err(),
            TrajectoryError::Tolerance(-1.0)
        );
        let huge = [vec![0.0, 0.0], vec![1e308, 0.0], vec![-1e308, 0.0]];
        assert!(matches!(
            parameterize(&huge, &l, &o),
            Err(TrajectoryError::Length(_))
        ));
        let zero = Options { stages: 0, ..o };
        assert_eq!(
            parameterize(&[vec![0.0, 0.0]], &l, &zero).unwrap_err(),
            TrajectoryError::NoStages
        );
        let t = parameterize(&[vec![0.0, 0.0], vec![1.0, 1.0]], &l, &o).unwrap();
        for dt in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-12] {
            assert!(
                matches!(t.sample(dt), Err(TrajectoryError::TimeStep { .. })),
                "{dt}"
            );
        }
    }

    #[test]
    fn samples_start_at_rest_end_at_rest_and_include_the_end() {
        let path = [vec![0.0, 0.0], vec![1.0, 0.0], vec![1.0, 1.0]];
        let t = parameterize(&path, &limits(2), &Options::default()).unwrap();
        let s = t.sample(0.1).unwrap();
        let (first, last) = (&s[0], s.last().unwrap());
        assert_eq!(first.positions, vec![0.0, 0.0]);
        assert_eq!(last.time, t.duration());
        assert!(
            last.positions
                .iter()
                .zip([1.0, 1.0])
                .all(|(a, b)| (a - b).abs() < 1e-12)
        );
        assert_eq!(last.velocities, vec![0.0, 0.0]);
        assert!(s.windows(2).all(|w| w[0].time < w[1].time));
    }

    #[test]
    fn blending_is_faster_than_stopping_at_the_corner() {
        let path = [vec![0.0, 0.0], vec![1.0, 0.0], vec![1.0, 1.0]];
        let l = limits(2);
        let stop = parameterize(
            &path,
            &l,
            &Options {
                blend: Blend::None,
                ..Options::default()
            },
        )
        .unwrap();
        let blend = parameterize(&path, &l, &Options::default()).unwrap();
        assert!(
            blend.duration() < stop.duration(),
            "{} vs {}",
            blend.duration(),
            stop.duration()
        );
    }
}
