//! The problem file as written: serde's view of the TOML, before any value is checked.

use super::{DijkstraParameters, MdpParameters};
use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Spanned;
use uncertainty::{MapSpec, Priors};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawProblem {
    pub(super) format: Spanned<u32>,
    pub(super) name: Option<String>,
    pub(super) description: Option<String>,
    pub(super) world: RawWorld,
    #[serde(default)]
    pub(super) robot: RawRobot,
    pub(super) uncertainty: RawUncertainty,
    pub(super) task: RawTask,
    #[serde(default)]
    pub(super) parameters: RawParameters,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawWorld {
    pub(super) bounds: Spanned<RawBounds>,
    #[serde(default)]
    pub(super) walls: Vec<Spanned<RawWall>>,
    #[serde(default)]
    pub(super) obstacles: Vec<Spanned<RawObstacle>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBounds {
    pub(super) x: [f64; 2],
    pub(super) y: [f64; 2],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawWall {
    pub(super) name: Option<String>,
    pub(super) from: [f64; 2],
    pub(super) to: [f64; 2],
    #[serde(default = "default_wall_thickness")]
    pub(super) thickness: f64,
    #[serde(default = "default_wall_height")]
    pub(super) height: f64,
}

fn default_wall_thickness() -> f64 {
    0.1
}

fn default_wall_height() -> f64 {
    1.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawObstacle {
    pub(super) name: String,
    #[serde(rename = "box")]
    pub(super) box_size: Option<[f64; 3]>,
    pub(super) cylinder: Option<RawCylinder>,
    pub(super) center: Vec<f64>,
    #[serde(default)]
    pub(super) yaw: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCylinder {
    pub(super) radius: f64,
    pub(super) height: f64,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRobot {
    pub(super) urdf: Option<Spanned<String>>,
    pub(super) srdf: Option<Spanned<String>>,
    #[serde(default)]
    pub(super) package_path: Vec<String>,
    #[serde(default)]
    pub(super) allow_missing_meshes: bool,
    pub(super) groups: Option<Spanned<Vec<String>>>,
    pub(super) options: Option<Spanned<Vec<Spanned<String>>>>,
    pub(super) initial: Option<Spanned<BTreeMap<String, Spanned<RawValue>>>>,
    pub(super) limits: Option<Spanned<RawLimits>>,
}

/// `[robot.limits]`: MoveIt's `joint_limits.yaml` content, plus the planar base's limits.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLimits {
    #[serde(default)]
    pub(super) joint_limits: BTreeMap<String, Spanned<trajectory::MoveItEntry>>,
    pub(super) base_linear_velocity: Option<Spanned<f64>>,
    pub(super) base_angular_velocity: Option<Spanned<f64>>,
    // MoveIt's scaling factors, accepted so a joint_limits.yaml's content can be pasted; they
    // scale nothing here, as they scale nothing for `--limits`.
    #[expect(dead_code, reason = "accepted and ignored")]
    pub(super) default_velocity_scaling_factor: Option<f64>,
    #[expect(dead_code, reason = "accepted and ignored")]
    pub(super) default_acceleration_scaling_factor: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub(super) enum RawValue {
    Number(f64),
    Named(String),
    Values(Vec<f64>),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawUncertainty {
    #[serde(default)]
    pub(super) model: Option<Spanned<String>>,
    pub(super) map: Spanned<MapSpec>,
    #[serde(default)]
    pub(super) priors: Option<Priors>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawTask {
    pub(super) root: Spanned<String>,
    pub(super) goals: Vec<Spanned<String>>,
    pub(super) edges: Vec<Spanned<[String; 2]>>,
    #[serde(default)]
    pub(super) vertices: Vec<Spanned<RawVertex>>,
}

#[derive(Debug, Deserialize)]
pub(super) struct RawVertex {
    pub(super) name: Spanned<String>,
    /// Every other key names a planning group.
    #[serde(flatten)]
    pub(super) groups: BTreeMap<String, toml::Value>,
}

/// A vertex's constraint on one group, as written: a pose name, a list of values, or a table.
#[derive(Debug, Clone)]
pub(super) enum RawTarget {
    Named(String),
    Values(Vec<f64>),
    Table(RawTargetTable),
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawTargetTable {
    // Base regions.
    pub(super) min: Option<[f64; 2]>,
    pub(super) max: Option<[f64; 2]>,
    pub(super) polygon: Option<Vec<[f64; 2]>>,
    pub(super) theta: Option<[f64; 2]>,
    // Joint targets.
    pub(super) pose: Option<String>,
    pub(super) values: Option<Vec<f64>>,
    pub(super) tolerance: Option<f64>,
}

impl RawTarget {
    /// Reads a target from the TOML value; the message names what is wrong.
    pub(super) fn from_value(value: &toml::Value) -> Result<Self, String> {
        match value {
            toml::Value::String(name) => Ok(Self::Named(name.clone())),
            toml::Value::Array(items) => items
                .iter()
                .map(|v| match v {
                    toml::Value::Float(x) => Ok(*x),
                    toml::Value::Integer(i) => Ok(*i as f64),
                    other => Err(format!("expected a number, found {}", other.type_str())),
                })
                .collect::<Result<Vec<f64>, String>>()
                .map(Self::Values),
            toml::Value::Table(table) => {
                const KEYS: [&str; 7] = [
                    "min",
                    "max",
                    "polygon",
                    "theta",
                    "pose",
                    "values",
                    "tolerance",
                ];
                if let Some(unknown) = table.keys().find(|k| !KEYS.contains(&k.as_str())) {
                    return Err(format!(
                        "unknown key `{unknown}` (expected one of {})",
                        KEYS.join(", ")
                    ));
                }
                toml::Value::Table(table.clone())
                    .try_into::<RawTargetTable>()
                    .map(Self::Table)
                    .map_err(|e| e.message().trim().to_string())
            }
            other => Err(format!(
                "expected a pose name, a list of joint values or a table, found {}",
                other.type_str()
            )),
        }
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawParameters {
    pub(super) selector: Option<Spanned<String>>,
    pub(super) records: Option<Spanned<String>>,
    pub(super) have_solution: Option<Spanned<String>>,
    pub(super) dt: Option<Spanned<f64>>,
    pub(super) max_time: Option<Spanned<f64>>,
    pub(super) seed: Option<u64>,
    pub(super) iterations: Option<Spanned<u64>>,
    pub(super) resolution: Option<Spanned<f64>>,
    pub(super) segment_counting: Option<Spanned<String>>,
    pub(super) collision_checker: Option<Spanned<String>>,
    pub(super) range: Option<Spanned<f64>>,
    pub(super) simplify: Option<bool>,
    pub(super) swept_check: Option<bool>,
    #[serde(default)]
    pub(super) mdp: Option<Spanned<MdpParameters>>,
    #[serde(default)]
    pub(super) dijkstra: Option<Spanned<DijkstraParameters>>,
}
