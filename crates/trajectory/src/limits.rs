//! Per-coordinate velocity and acceleration limits, an optional combined linear-speed limit for
//! a planar base's (x, y), and MoveIt's `joint_limits.yaml` format.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

/// The acceleration limit a joint gets when neither `joint_limits.yaml` nor the caller gives
/// one, in the joint's units per second squared. It is the value MoveIt's time-optimal
/// trajectory generation falls back to for a joint without an acceleration limit.
pub const DEFAULT_ACCELERATION: f64 = 1.0;

/// One coordinate's limits: magnitudes, both finite and positive (units per second and per
/// second squared: rad for revolute and continuous joints, m for prismatic joints and a base's
/// x and y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimit {
    /// Largest |velocity|.
    pub velocity: f64,
    /// Largest |acceleration|.
    pub acceleration: f64,
}

/// A combined speed limit on two coordinates (a planar base's x and y): `sqrt(ẋ² + ẏ²) ≤ max`,
/// in addition to each coordinate's own limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarSpeedLimit {
    /// Index of the x coordinate.
    pub x: usize,
    /// Index of the y coordinate.
    pub y: usize,
    /// Largest linear speed, m/s.
    pub max_speed: f64,
}

/// The limits of every coordinate of a path, in the path's coordinate order, with the
/// coordinates' names (the names a `JointTrajectory` carries).
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    names: Vec<String>,
    joints: Vec<JointLimit>,
    planar_speed: Option<PlanarSpeedLimit>,
}

/// Why limits are refused.
#[derive(Debug, thiserror::Error)]
pub enum LimitsError {
    /// Names and limits differ in number.
    #[error("{names} joint names but {limits} limits")]
    CountMismatch {
        /// Number of names.
        names: usize,
        /// Number of limits.
        limits: usize,
    },
    /// Two coordinates share a name.
    #[error("joint `{0}` is named twice")]
    DuplicateName(String),
    /// A limit is zero, negative or not finite.
    #[error("joint `{joint}`: {key} = {value} is not a finite positive number")]
    NotPositive {
        /// The joint.
        joint: String,
        /// `max_velocity`, `max_acceleration` or `max_speed`.
        key: &'static str,
        /// The refused value.
        value: f64,
    },
    /// A planar speed limit names a coordinate that is not there.
    #[error("planar speed limit: no joint named `{0}`")]
    UnknownJoint(String),
    /// A planar speed limit uses one coordinate as both x and y.
    #[error("planar speed limit: x and y are both `{0}`")]
    SameCoordinate(String),
    /// A joint has no velocity limit anywhere.
    #[error(
        "joint `{0}` has no velocity limit (none in joint_limits.yaml, none given by the robot)"
    )]
    NoVelocity(String),
    /// `joint_limits.yaml` could not be read.
    #[error("{}: {source}", file.display())]
    Read {
        /// The file.
        file: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// `joint_limits.yaml` is not YAML of the expected shape.
    #[error("{}: {source}", file.display())]
    Parse {
        /// The file.
        file: PathBuf,
        /// The YAML error (it names the key path and line).
        source: serde_yaml_ng::Error,
    },
    /// A `has_*_limits: true` entry lacks its value, or its value is not positive.
    #[error("{}: joint_limits.{joint}.{key}: {problem}", file.display())]
    Entry {
        /// The file.
        file: PathBuf,
        /// The joint.
        joint: String,
        /// The key.
        key: &'static str,
        /// What is wrong.
        problem: String,
    },
}

impl Limits {
    /// Limits for the named coordinates, validated: as many names as limits, unique names,
    /// every limit finite and positive.
    pub fn new(names: Vec<String>, joints: Vec<JointLimit>) -> Result<Self, LimitsError> {
        if names.len() != joints.len() {
            return Err(LimitsError::CountMismatch {
                names: names.len(),
                limits: joints.len(),
            });
        }
        for (i, name) in names.iter().enumerate() {
            if names[..i].contains(name) {
                return Err(LimitsError::DuplicateName(name.clone()));
            }
        }
        for (name, limit) in names.iter().zip(&joints) {
            positive(name, "max_velocity", limit.velocity)?;
            positive(name, "max_acceleration", limit.acceleration)?;
        }
        Ok(Self {
            names,
            joints,
            planar_speed: None,
        })
    }

    /// Adds a combined linear-speed limit on the coordinates named `x` and `y` (a planar base's
    /// position): the trajectory keeps `sqrt(ẋ² + ẏ²) ≤ max_speed` besides each one's own
    /// limit. The base's heading keeps its own (angular) limits.
    pub fn with_planar_speed(
        mut self,
        x: &str,
        y: &str,
        max_speed: f64,
    ) -> Result<Self, LimitsError> {
        if x == y {
            return Err(LimitsError::SameCoordinate(x.to_string()));
        }
        let index = |name: &str| {
            self.names
                .iter()
                .position(|n| n == name)
                .ok_or_else(|| LimitsError::UnknownJoint(name.to_string()))
        };
        let (xi, yi) = (index(x)?, index(y)?);
        positive(&format!("{x}, {y}"), "max_speed", max_speed)?;
        self.planar_speed = Some(PlanarSpeedLimit {
            x: xi,
            y: yi,
            max_speed,
        });
        Ok(self)
    }

    /// The same limits with every velocity limit multiplied by `velocity` and every
    /// acceleration limit by `acceleration` (the planar speed limit scales with velocity).
    pub fn scaled(&self, velocity: f64, acceleration: f64) -> Result<Self, LimitsError> {
        let joints = self
            .joints
            .iter()
            .map(|l| JointLimit {
                velocity: l.velocity * velocity,
                acceleration: l.acceleration * acceleration,
            })
            .collect();
        let mut out = Self::new(self.names.clone(), joints)?;
        if let Some(p) = self.planar_speed {
            let max_speed = p.max_speed * velocity;
            positive("planar", "max_speed", max_speed)?;
            out.planar_speed = Some(PlanarSpeedLimit { max_speed, ..p });
        }
        Ok(out)
    }

    /// The coordinates' names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The coordinates' limits, in the names' order.
    pub fn joints(&self) -> &[JointLimit] {
        &self.joints
    }

    /// The combined planar speed limit, if any.
    pub fn planar_speed(&self) -> Option<PlanarSpeedLimit> {
        self.planar_speed
    }

    /// Number of coordinates.
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    /// Whether there are no coordinates.
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }
}

fn positive(joint: &str, key: &'static str, value: f64) -> Result<(), LimitsError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(LimitsError::NotPositive {
            joint: joint.to_string(),
            key,
            value,
        })
    }
}

/// One joint's entry in `joint_limits.yaml` (or in any other table of the same keys).
/// Keys this crate does not use (position, jerk and effort limits) are accepted and ignored.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
pub struct MoveItEntry {
    /// Whether `max_velocity` counts.
    #[serde(default)]
    pub has_velocity_limits: bool,
    /// Largest |velocity|.
    pub max_velocity: Option<f64>,
    /// Whether `max_acceleration` counts.
    #[serde(default)]
    pub has_acceleration_limits: bool,
    /// Largest |acceleration|.
    pub max_acceleration: Option<f64>,
}

/// Why a joint's entry is refused: a `has_*_limits: true` without its value, or a value that is
/// not finite and positive.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("joint_limits.{joint}.{key}: {problem}")]
pub struct EntryError {
    /// The joint.
    pub joint: String,
    /// The key.
    pub key: &'static str,
    /// What is wrong.
    pub problem: String,
}

#[derive(Debug, Deserialize)]
struct MoveItFile {
    #[serde(default)]
    joint_limits: BTreeMap<String, MoveItEntry>,
}

/// MoveIt's `joint_limits.yaml`: `joint_limits: {joint: {has_velocity_limits, max_velocity,
/// has_acceleration_limits, max_acceleration}}`. A value counts only where its `has_*_limits`
/// flag is true, as in MoveIt; MoveIt's other keys (`default_velocity_scaling_factor`,
/// position, jerk and effort limits) are ignored.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MoveItLimits {
    velocity: BTreeMap<String, f64>,
    acceleration: BTreeMap<String, f64>,
}

impl MoveItLimits {
    /// Reads and validates `file`.
    pub fn load(file: &Path) -> Result<Self, LimitsError> {
        let text = std::fs::read_to_string(file).map_err(|source| LimitsError::Read {
            file: file.to_path_buf(),
            source,
        })?;
        Self::parse(&text, file)
    }

    /// Parses the text of a `joint_limits.yaml`; `file` names it in errors.
    pub fn parse(text: &str, file: &Path) -> Result<Self, LimitsError> {
        let parsed: MoveItFile =
            serde_yaml_ng::from_str(text).map_err(|source| LimitsError::Parse {
                file: file.to_path_buf(),
                source,
            })?;
        Self::from_entries(parsed.joint_limits).map_err(|e| LimitsError::Entry {
            file: file.to_path_buf(),
            joint: e.joint,
            key: e.key,
            problem: e.problem,
        })
    }

    /// The limits of entries by joint name, validated. A value counts only where its
    /// `has_*_limits` flag is true, as in MoveIt.
    pub fn from_entries(
        entries: impl IntoIterator<Item = (String, MoveItEntry)>,
    ) -> Result<Self, EntryError> {
        let mut out = Self::default();
        for (joint, entry) in entries {
            let take = |has: bool, value: Option<f64>, key: &'static str| {
                let entry_error = |problem: String| EntryError {
                    joint: joint.clone(),
                    key,
                    problem,
                };
                match (has, value) {
                    (false, _) => Ok(None),
                    (true, None) => {
                        Err(entry_error("missing while its has_*_limits is true".into()))
                    }
                    (true, Some(v)) if v.is_finite() && v > 0.0 => Ok(Some(v)),
                    (true, Some(v)) => {
                        Err(entry_error(format!("{v} is not a finite positive number")))
                    }
                }
            };
            if let Some(v) = take(
                entry.has_velocity_limits,
                entry.max_velocity,
                "max_velocity",
            )? {
                out.velocity.insert(joint.clone(), v);
            }
            let acceleration = take(
                entry.has_acceleration_limits,
                entry.max_acceleration,
                "max_acceleration",
            )?;
            if let Some(a) = acceleration {
                out.acceleration.insert(joint.clone(), a);
            }
        }
        Ok(out)
    }

    /// These limits with `over`'s in their place wherever `over` gives one (joint by joint,
    /// velocity and acceleration each): a `joint_limits.yaml` given on the command line over a
    /// problem's own limits, say.
    pub fn overridden_by(mut self, over: &MoveItLimits) -> MoveItLimits {
        self.velocity
            .extend(over.velocity.iter().map(|(k, &v)| (k.clone(), v)));
        self.acceleration
            .extend(over.acceleration.iter().map(|(k, &v)| (k.clone(), v)));
        self
    }

    /// The velocity limit the file gives `joint`, if any.
    pub fn velocity(&self, joint: &str) -> Option<f64> {
        self.velocity.get(joint).copied()
    }

    /// The acceleration limit the file gives `joint`, if any.
    pub fn acceleration(&self, joint: &str) -> Option<f64> {
        self.acceleration.get(joint).copied()
    }

    /// Limits for `joints`, each given with the velocity limit the robot model (the URDF's
    /// `<limit velocity>`) has for it, if any. A joint's velocity limit is the file's, else the
    /// robot's, else an error; its acceleration limit is the file's, else
    /// [`DEFAULT_ACCELERATION`].
    pub fn resolve(&self, joints: &[(&str, Option<f64>)]) -> Result<Limits, LimitsError> {
        let mut names = Vec::with_capacity(joints.len());
        let mut limits = Vec::with_capacity(joints.len());
        for &(name, robot_velocity) in joints {
            let velocity = self
                .velocity(name)
                .or(robot_velocity)
                .ok_or_else(|| LimitsError::NoVelocity(name.to_string()))?;
            let acceleration = self.acceleration(name).unwrap_or(DEFAULT_ACCELERATION);
            names.push(name.to_string());
            limits.push(JointLimit {
                velocity,
                acceleration,
            });
        }
        Limits::new(names, limits)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PANDA: &str = "
default_velocity_scaling_factor: 0.1
default_acceleration_scaling_factor: 0.1
joint_limits:
  panda_joint1:
    has_velocity_limits: true
    max_velocity: 2.175
    has_acceleration_limits: true
    max_acceleration: 3.75
  panda_joint2:
    has_velocity_limits: true
    max_velocity: 2
    has_acceleration_limits: false
    max_acceleration: 0
    has_position_limits: true
    max_position: 1.76
";

    fn file() -> &'static Path {
        Path::new("joint_limits.yaml")
    }

    #[test]
    fn moveit_file_gives_velocities_and_accelerations_where_flagged() {
        let m = MoveItLimits::parse(PANDA, file()).unwrap();
        assert_eq!(m.velocity("panda_joint1"), Some(2.175));
        assert_eq!(m.acceleration("panda_joint1"), Some(3.75));
        // An integer in YAML is a number too; an unflagged zero is no limit.
        assert_eq!(m.velocity("panda_joint2"), Some(2.0));
        assert_eq!(m.acceleration("panda_joint2"), None);
    }

    #[test]
    fn resolve_falls_back_to_robot_velocity_and_default_acceleration() {
        let m = MoveItLimits::parse(PANDA, file()).unwrap();
        let l = m
            .resolve(&[("panda_joint2", Some(9.0)), ("other", Some(0.5))])
            .unwrap();
        assert_eq!(
            l.joints(),
            &[
                JointLimit {
                    velocity: 2.0,
                    acceleration: DEFAULT_ACCELERATION
                },
                JointLimit {
                    velocity: 0.5,
                    acceleration: DEFAULT_ACCELERATION
                },
            ]
        );
        assert!(matches!(
            m.resolve(&[("nowhere", None)]),
            Err(LimitsError::NoVelocity(j)) if j == "nowhere"
        ));
    }

    #[test]
    fn an_override_replaces_only_the_values_it_gives() {
        let base = MoveItLimits::parse(PANDA, file()).unwrap();
        let over = MoveItLimits::parse(
            "joint_limits:\n  panda_joint1:\n    has_velocity_limits: true\n    max_velocity: 0.5\n",
            file(),
        )
        .unwrap();
        let both = base.overridden_by(&over);
        assert_eq!(both.velocity("panda_joint1"), Some(0.5));
        assert_eq!(both.acceleration("panda_joint1"), Some(3.75));
        assert_eq!(both.velocity("panda_joint2"), Some(2.0));
    }

    #[test]
    fn flagged_entry_without_value_names_file_joint_and_key() {
        let text = "joint_limits:\n  j:\n    has_acceleration_limits: true\n";
        let err = MoveItLimits::parse(text, file()).unwrap_err();
        assert!(
            matches!(&err, LimitsError::Entry { joint, key: "max_acceleration", .. } if joint == "j")
        );
        assert!(
            err.to_string()
                .contains("joint_limits.yaml: joint_limits.j.max_acceleration")
        );
        let text = "joint_limits:\n  j:\n    has_velocity_limits: true\n    max_velocity: -1\n";
        assert!(matches!(
            MoveItLimits::parse(text, file()),
            Err(LimitsError::Entry {
                key: "max_velocity",
                ..
            })
        ));
    }

    #[test]
    fn malformed_yaml_and_missing_file_are_typed_errors() {
        let err = MoveItLimits::parse("joint_limits:\n  j:\n    max_velocity: fast\n", file());
        assert!(matches!(err, Err(LimitsError::Parse { .. })));
        let err = MoveItLimits::load(Path::new("/nonexistent/joint_limits.yaml"));
        assert!(matches!(err, Err(LimitsError::Read { .. })));
    }

    #[test]
    fn zero_negative_nan_limits_and_bad_names_are_refused() {
        let one = |v: f64, a: f64| {
            Limits::new(
                vec!["j".into()],
                vec![JointLimit {
                    velocity: v,
                    acceleration: a,
                }],
            )
        };
        assert!(matches!(
            one(0.0, 1.0),
            Err(LimitsError::NotPositive {
                key: "max_velocity",
                ..
            })
        ));
        assert!(matches!(
            one(1.0, -1.0),
            Err(LimitsError::NotPositive {
                key: "max_acceleration",
                ..
            })
        ));
        assert!(matches!(
            one(f64::NAN, 1.0),
            Err(LimitsError::NotPositive { .. })
        ));
        assert!(matches!(
            one(f64::INFINITY, 1.0),
            Err(LimitsError::NotPositive { .. })
        ));
        let l = JointLimit {
            velocity: 1.0,
            acceleration: 1.0,
        };
        assert!(matches!(
            Limits::new(vec!["a".into(), "a".into()], vec![l, l]),
            Err(LimitsError::DuplicateName(_))
        ));
        assert!(matches!(
            Limits::new(vec!["a".into()], vec![l, l]),
            Err(LimitsError::CountMismatch { .. })
        ));
        let base = Limits::new(vec!["x".into(), "y".into()], vec![l, l]).unwrap();
        assert!(matches!(
            base.clone().with_planar_speed("x", "z", 1.0),
            Err(LimitsError::UnknownJoint(_))
        ));
        assert!(matches!(
            base.clone().with_planar_speed("x", "x", 1.0),
            Err(LimitsError::SameCoordinate(_))
        ));
        assert!(matches!(
            base.with_planar_speed("x", "y", 0.0),
            Err(LimitsError::NotPositive { .. })
        ));
    }
}
