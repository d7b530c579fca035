//! Samples in the layout of a ROS `trajectory_msgs/JointTrajectory`, written as JSON, YAML or
//! CSV.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::timed::Sample;

/// `builtin_interfaces/Duration`: whole seconds and nanoseconds (0 ≤ nanosec < 10⁹).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct RosDuration {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds past `sec`.
    pub nanosec: u32,
}

impl RosDuration {
    /// `seconds` (≥ 0) rounded to the nanosecond; saturates at `i32::MAX` seconds.
    pub fn from_seconds(seconds: f64) -> Self {
        let nanos = (seconds.max(0.0) * 1e9).round();
        let sec = (nanos / 1e9).floor();
        let nanosec = (nanos - sec * 1e9).clamp(0.0, 999_999_999.0);
        Self {
            sec: sec.min(f64::from(i32::MAX)) as i32,
            nanosec: nanosec as u32,
        }
    }

    /// The duration in seconds.
    pub fn seconds(self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
}

/// `trajectory_msgs/JointTrajectoryPoint` (without `effort`, which this crate does not know).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectoryPoint {
    /// Positions, in `joint_names` order.
    pub positions: Vec<f64>,
    /// Velocities.
    pub velocities: Vec<f64>,
    /// Accelerations.
    pub accelerations: Vec<f64>,
    /// Time from the trajectory's start.
    pub time_from_start: RosDuration,
}

/// `trajectory_msgs/JointTrajectory` without its `header`: joint names and timed points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointTrajectory {
    /// The coordinates' names.
    pub joint_names: Vec<String>,
    /// The points, in time order.
    pub points: Vec<JointTrajectoryPoint>,
}

/// A file format, chosen by a file's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// `.csv`: a header `time_from_start,<joint>/position…,<joint>/velocity…,<joint>/acceleration…`
    /// and one row per point, time in seconds.
    Csv,
    /// `.json`.
    Json,
    /// `.yaml` or `.yml`.
    Yaml,
}

/// Why a trajectory could not be written or joined.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The file's extension is none of `.csv`, `.json`, `.yaml`, `.yml`.
    #[error("{}: unknown trajectory format (use .csv, .json, .yaml or .yml)", .0.display())]
    UnknownFormat(PathBuf),
    /// Writing failed.
    #[error("{}: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// CSV writing failed.
    #[error("CSV: {0}")]
    Csv(#[from] csv::Error),
    /// JSON serialisation failed.
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// YAML serialisation failed.
    #[error("YAML: {0}")]
    Yaml(#[from] serde_yaml_ng::Error),
    /// Two trajectories of different joints cannot be joined.
    #[error("cannot append a trajectory of joints {found:?} to one of {expected:?}")]
    Joints {
        /// This trajectory's joints.
        expected: Vec<String>,
        /// The other's.
        found: Vec<String>,
    },
}

impl Format {
    /// The format a file's extension names (case-insensitive).
    pub fn from_path(file: &Path) -> Result<Self, ExportError> {
        let ext = file
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("csv") => Ok(Format::Csv),
            Some("json") => Ok(Format::Json),
            Some("yaml" | "yml") => Ok(Format::Yaml),
            _ => Err(ExportError::UnknownFormat(file.to_path_buf())),
        }
    }
}

impl JointTrajectory {
    /// The samples as points of the named joints.
    pub fn from_samples(joint_names: Vec<String>, samples: &[Sample]) -> Self {
        let points = samples
            .iter()
            .map(|s| JointTrajectoryPoint {
                positions: s.positions.clone(),
                velocities: s.velocities.clone(),
                accelerations: s.accelerations.clone(),
                time_from_start: RosDuration::from_seconds(s.time),
            })
            .collect();
        Self {
            joint_names,
            points,
        }
    }

    /// The time of the last point (0 when there is none).
    pub fn duration(&self) -> RosDuration {
        self.points
            .last()
            .map_or(RosDuration { sec: 0, nanosec: 0 }, |p| p.time_from_start)
    }

    /// Keeps only the joints `keep` accepts, in their order, in the names and every point (a
    /// robot's controller takes the joints it drives, not coordinates that never move).
    pub fn retain_joints(&mut self, keep: impl Fn(&str) -> bool) {
        let kept: Vec<usize> = (0..self.joint_names.len())
            .filter(|&i| keep(&self.joint_names[i]))
            .collect();
        let pick = |values: &[f64]| -> Vec<f64> {
            kept.iter()
                .filter_map(|&i| values.get(i).copied())
                .collect()
        };
        self.joint_names = kept.iter().map(|&i| self.joint_names[i].clone()).collect();
        for point in &mut self.points {
            point.positions = pick(&point.positions);
            point.velocities = pick(&point.velocities);
            point.accelerations = pick(&point.accelerations);
        }
    }

    /// Appends `next` after this trajectory's end: its times are shifted by this trajectory's
    /// duration and its first point, which falls on this one's last, is dropped when both
    /// exist (consecutive plans of a solution meet at rest at the same state).
    pub fn append(&mut self, next: &JointTrajectory) -> Result<(), ExportError> {
        if next.joint_names != self.joint_names {
            return Err(ExportError::Joints {
                expected: self.joint_names.clone(),
                found: next.joint_names.clone(),
            });
        }
        let offset = self.duration().seconds();
        let skip = usize::from(!self.points.is_empty());
        for p in next.points.iter().skip(skip) {
            let mut p = p.clone();
            p.time_from_start = RosDuration::from_seconds(offset + p.time_from_start.seconds());
            self.points.push(p);
        }
        Ok(())
    }

    /// Pretty-printed JSON.
    pub fn to_json(&self) -> Result<String, ExportError> {
        Ok(serde_json::to_string_pretty(self)?)
    }

    /// YAML.
    pub fn to_yaml(&self) -> Result<String, ExportError> {
        Ok(serde_yaml_ng::to_string(self)?)
    }

    /// CSV as [`Format::Csv`] describes it.
    pub fn write_csv<W: Write>(&self, out: W) -> Result<(), ExportError> {
        let mut w = csv::Writer::from_writer(out);
        let mut header = vec!["time_from_start".to_string()];
        for quantity in ["position", "velocity", "acceleration"] {
            header.extend(self.joint_names.iter().map(|j| format!("{j}/{quantity}")));
        }
        w.write_record(&header)?;
        for p in &self.points {
            let mut row = vec![p.time_from_start.seconds().to_string()];
            for values in [&p.positions, &p.velocities, &p.accelerations] {
                row.extend(values.iter().map(f64::to_string));
            }
            w.write_record(&row)?;
        }
        w.flush().map_err(csv::Error::from)?;
        Ok(())
    }

    /// Writes `file` in the format its extension names.
    pub fn write_file(&self, file: &Path) -> Result<(), ExportError> {
        let io = |source| ExportError::Io {
            file: file.to_path_buf(),
            source,
        };
        let format = Format::from_path(file)?;
        let bytes = match format {
            Format::Json => self.to_json()?.into_bytes(),
            Format::Yaml => self.to_yaml()?.into_bytes(),
            Format::Csv => {
                let mut bytes = Vec::new();
                self.write_csv(&mut bytes)?;
                bytes
            }
        };
        std::fs::write(file, bytes).map_err(io)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(time: f64, q: f64) -> Sample {
        Sample {
            time,
            positions: vec![q, -q],
            velocities: vec![0.5, -0.5],
            accelerations: vec![0.0, 0.0],
        }
    }

    fn traj() -> JointTrajectory {
        JointTrajectory::from_samples(
            vec!["a".into(), "b".into()],
            &[sample(0.0, 0.0), sample(1.25, 1.0)],
        )
    }

    #[test]
    fn retained_joints_keep_their_columns_in_order() {
        let mut t = traj();
        t.retain_joints(|name| name == "b");
        assert_eq!(t.joint_names, ["b"]);
        assert_eq!(t.points[1].positions, [-1.0]);
        assert_eq!(t.points[1].velocities, [-0.5]);
        assert_eq!(t.points[1].accelerations, [0.0]);
    }

    #[test]
    fn durations_round_to_nanoseconds() {
        assert_eq!(
            RosDuration::from_seconds(1.25),
            RosDuration {
                sec: 1,
                nanosec: 250_000_000
            }
        );
        assert_eq!(
            RosDuration::from_seconds(1.999_999_999_9),
            RosDuration { sec: 2, nanosec: 0 }
        );
        assert_eq!(
            RosDuration::from_seconds(-3.0),
            RosDuration { sec: 0, nanosec: 0 }
        );
    }

    #[test]
    fn json_and_yaml_have_the_ros_layout_and_read_back() {
        let t = traj();
        let json: serde_json::Value = serde_json::from_str(&t.to_json().unwrap()).unwrap();
        assert_eq!(json["joint_names"][1], "b");
        assert_eq!(json["points"][1]["time_from_start"]["sec"], 1);
        assert_eq!(json["points"][1]["time_from_start"]["nanosec"], 250_000_000);
        assert_eq!(json["points"][1]["positions"][1], -1.0);
        let yaml = t.to_yaml().unwrap();
        assert!(yaml.contains("time_from_start:"), "{yaml}");
        let back: JointTrajectory = serde_yaml_ng::from_str(&yaml).unwrap();
        assert_eq!(back, t);
    }

    #[test]
    fn csv_has_a_header_and_one_row_per_point() {
        let mut out = Vec::new();
        traj().write_csv(&mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            "time_from_start,a/position,b/position,a/velocity,b/velocity,a/acceleration,b/acceleration"
        );
        assert_eq!(lines[2], "1.25,1,-1,0.5,-0.5,0,0");
        assert_eq!(lines.len(), 3);
    }

    #[test]
    fn append_shifts_times_and_drops_the_shared_point() {
        let mut t = traj();
        t.append(&traj()).unwrap();
        let times: Vec<f64> = t
            .points
            .iter()
            .map(|p| p.time_from_start.seconds())
            .collect();
        assert_eq!(times, vec![0.0, 1.25, 2.5]);
        let other = JointTrajectory::from_samples(vec!["c".into()], &[]);
        assert!(matches!(t.append(&other), Err(ExportError::Joints { .. })));
    }

    #[test]
    fn files_by_extension() {
        let dir = tempfile::tempdir().unwrap();
        for name in ["t.csv", "t.json", "t.yaml", "t.YML"] {
            let file = dir.path().join(name);
            traj().write_file(&file).unwrap();
            assert!(std::fs::metadata(&file).unwrap().len() > 0);
        }
        assert!(matches!(
            traj().write_file(&dir.path().join("t.txt")),
            Err(ExportError::UnknownFormat(_))
        ));
        assert!(matches!(
            traj().write_file(&dir.path().join("missing/t.json")),
            Err(ExportError::Io { .. })
        ));
    }
}
