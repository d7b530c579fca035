//! Problem files (TOML, `format = 1`, documented in `docs/problem-format.md`) and the resolved
//! [`Problem`] they describe: world, robot, uncertainty map, task graph and parameters.
//!
//! Errors name the file, the line and the key at fault.

use crate::feasibility::{FeasibilityInputs, FeasibilityModel};
use crate::region::{
    BaseRegion, GroupConstraint, GroupLayout, JointTarget, RegionShape, TaskRegion,
};
use crate::select::SelectorKind;
pub use crate::select::{DijkstraParameters, MdpParameters};
use motion::scene::{CollisionScene, Obstacle, ObstacleShape};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use pr2_model::{LoadOptions, MissingMesh, RobotModel};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use tmm_graph::{GroupCatalog, PlanningOption, TaskGraph};
use toml::Spanned;
use uncertainty::{FeasibilityMap, MapSpec, Priors, Wall2d};

/// The problem-file format version this crate reads.
pub const FORMAT_VERSION: u32 = 1;

/// Default per-joint tolerance of an arm target (radians or metres).
pub const DEFAULT_TOLERANCE: f64 = 0.05;

/// What is wrong with a problem file.
#[derive(Debug, thiserror::Error)]
pub enum ProblemError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// TOML syntax, a wrong type, a missing or unknown key.
    #[error("{}: {message}", at(path, *line))]
    Syntax {
        /// The file.
        path: String,
        /// 1-based line; 0 when the parser gives no position (e.g. a missing key).
        line: usize,
        /// The parser's message.
        message: String,
    },
    /// A value that parses but makes no sense.
    #[error("{}: {key}: {message}", at(path, *line))]
    Invalid {
        /// The file.
        path: String,
        /// 1-based line (0 if unknown).
        line: usize,
        /// Dotted key of the offending value.
        key: String,
        /// What is wrong.
        message: String,
    },
}

/// `FILE:LINE`, or `FILE` when the line is unknown (0).
fn at(path: &str, line: usize) -> String {
    if line == 0 {
        path.to_string()
    } else {
        format!("{path}:{line}")
    }
}

/// A resolved problem, ready for Algorithm 1.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The file it came from (for messages); `<memory>` for strings.
    pub path: PathBuf,
    /// Short name.
    pub name: String,
    /// What it models.
    pub description: String,
    /// Ground-plane bounds of the world: [[x_min, x_max], [y_min, y_max]].
    pub bounds: [[f64; 2]; 2],
    /// The static obstacles.
    pub obstacles: Vec<Obstacle>,
    /// The obstacles as a collision scene.
    pub scene: Arc<CollisionScene>,
    /// Ground-plane footprints of the obstacles (for maps and figures).
    pub footprints: Vec<Wall2d>,
    /// The robot.
    pub robot: Arc<RobotModel>,
    /// The planning groups (TMM joint groups), in catalog order.
    pub catalog: GroupCatalog,
    /// Where each planning group lives in the full state.
    pub layouts: Vec<GroupLayout>,
    /// The planning options of the TMM.
    pub options: Vec<PlanningOption>,
    /// The robot's initial full state.
    pub initial_state: Vec<f64>,
    /// The probability-of-feasibility map.
    pub map: Arc<FeasibilityMap>,
    /// The model that rates recorded plans' probability of feasibility.
    pub feasibility: Arc<dyn FeasibilityModel>,
    /// Priors m(e) per kind of option.
    pub priors: Priors,
    /// The task graph; each vertex carries its Q(v).
    pub task: TaskGraph<TaskRegion>,
    /// Algorithm parameters.
    pub parameters: Parameters,
}

/// How each slice of motion planning is bounded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BudgetMode {
    /// Δt seconds of wall-clock time per slice, as in the paper.
    WallClock,
    /// A fixed number of planner iterations per slice: a seed reproduces a run exactly. Time in
    /// Eq. 1, the Dijkstra cost and MaxT then count nominal Δt per slice.
    Iterations(u64),
}

/// Which records of planning the task-path selectors read, and how a chain of plans crosses a
/// vertex pair. Plans are found per (TMM edge, start state); the two differ in what a TMM edge's
/// record means when it was planned from several start states.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RecordsMode {
    /// Each TMM edge shows its record from the state where the chain of plans from the initial
    /// state currently stands at the edge's source vertex (fresh if never planned from there),
    /// and a chain crosses a vertex pair by the proposed option's plan or, failing that, by
    /// another option's plan from that state. The selectors never see a plan they cannot chain
    /// as "solved", so time spent failing from the chain's state always counts in Eq. 1.
    #[default]
    Chain,
    /// The paper's letter: one record per TMM edge, aggregated over every start state, and a
    /// chain follows the proposed TMM edges exactly. A plan found from one start makes the edge
    /// solved for every start, which can stall the MDP on an edge whose plan does not start
    /// where the chain arrives.
    Aggregate,
}

impl RecordsMode {
    /// Every mode, in documentation order.
    pub const ALL: [RecordsMode; 2] = [Self::Chain, Self::Aggregate];

    /// The name used in problem files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Chain => "chain",
            Self::Aggregate => "aggregate",
        }
    }

    /// The mode of a name, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Parses a name, or says which names there are.
    pub fn parse(name: &str) -> Result<Self, String> {
        Self::from_name(name).ok_or_else(|| {
            let names: Vec<&str> = Self::ALL.iter().map(|m| m.name()).collect();
            format!(
                "unknown records mode '{name}' (expected one of {})",
                names.join(", ")
            )
        })
    }
}

impl std::fmt::Display for RecordsMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Parameters of Algorithm 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameters {
    /// Task-path selector.
    pub selector: SelectorKind,
    /// Δt: the length of one motion-planning slice, seconds.
    pub dt: f64,
    /// MaxT: the time limit of the whole run, seconds (nominal in iteration mode).
    pub max_time: f64,
    /// Random seed.
    pub seed: u64,
    /// Slice budget mode.
    pub budget: BudgetMode,
    /// Which records the selectors read.
    pub records: RecordsMode,
    /// Motion-validation resolution, as a fraction of each space's maximum extent.
    pub resolution: f64,
    /// RRT-Connect range as a fraction of each space's maximum extent.
    pub range_fraction: f64,
    /// Shortcut found plans before recording them.
    pub simplify: bool,
    /// MDP constants.
    pub mdp: MdpParameters,
    /// Dijkstra costs.
    pub dijkstra: DijkstraParameters,
}

impl Default for Parameters {
    fn default() -> Self {
        Self {
            selector: SelectorKind::Mdp,
            dt: 0.5,
            max_time: 60.0,
            seed: 1,
            budget: BudgetMode::WallClock,
            records: RecordsMode::Chain,
            resolution: 0.01,
            range_fraction: 0.2,
            simplify: true,
            mdp: MdpParameters::default(),
            dijkstra: DijkstraParameters::default(),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The file, as written.

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProblem {
    format: Spanned<u32>,
    name: Option<String>,
    description: Option<String>,
    world: RawWorld,
    #[serde(default)]
    robot: RawRobot,
    uncertainty: RawUncertainty,
    task: RawTask,
    #[serde(default)]
    parameters: RawParameters,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWorld {
    bounds: Spanned<RawBounds>,
    #[serde(default)]
    walls: Vec<Spanned<RawWall>>,
    #[serde(default)]
    obstacles: Vec<Spanned<RawObstacle>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBounds {
    x: [f64; 2],
    y: [f64; 2],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWall {
    name: Option<String>,
    from: [f64; 2],
    to: [f64; 2],
    #[serde(default = "default_wall_thickness")]
    thickness: f64,
    #[serde(default = "default_wall_height")]
    height: f64,
}

fn default_wall_thickness() -> f64 {
    0.1
}

fn default_wall_height() -> f64 {
    1.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObstacle {
    name: String,
    #[serde(rename = "box")]
    box_size: Option<[f64; 3]>,
    cylinder: Option<RawCylinder>,
    center: Vec<f64>,
    #[serde(default)]
    yaw: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCylinder {
    radius: f64,
    height: f64,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRobot {
    urdf: Option<Spanned<String>>,
    srdf: Option<Spanned<String>>,
    #[serde(default)]
    package_path: Vec<String>,
    #[serde(default)]
    allow_missing_meshes: bool,
    groups: Option<Spanned<Vec<String>>>,
    options: Option<Spanned<Vec<Spanned<String>>>>,
    initial: Option<Spanned<BTreeMap<String, Spanned<RawValue>>>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum RawValue {
    Number(f64),
    Named(String),
    Values(Vec<f64>),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawUncertainty {
    #[serde(default)]
    model: Option<Spanned<String>>,
    map: Spanned<MapSpec>,
    #[serde(default)]
    priors: Option<Priors>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTask {
    root: Spanned<String>,
    goals: Vec<Spanned<String>>,
    edges: Vec<Spanned<[String; 2]>>,
    #[serde(default)]
    vertices: Vec<Spanned<RawVertex>>,
}

#[derive(Debug, Deserialize)]
struct RawVertex {
    name: Spanned<String>,
    /// Every other key names a planning group.
    #[serde(flatten)]
    groups: BTreeMap<String, toml::Value>,
}

/// A vertex's constraint on one group, as written: a pose name, a list of values, or a table.
#[derive(Debug, Clone)]
enum RawTarget {
    Named(String),
    Values(Vec<f64>),
    Table(RawTargetTable),
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTargetTable {
    // Base regions.
    min: Option<[f64; 2]>,
    max: Option<[f64; 2]>,
    polygon: Option<Vec<[f64; 2]>>,
    theta: Option<[f64; 2]>,
    // Joint targets.
    pose: Option<String>,
    values: Option<Vec<f64>>,
    tolerance: Option<f64>,
}

impl RawTarget {
    /// Reads a target from the TOML value; the message names what is wrong.
    fn from_value(value: &toml::Value) -> Result<Self, String> {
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
struct RawParameters {
    selector: Option<Spanned<String>>,
    records: Option<Spanned<String>>,
    dt: Option<Spanned<f64>>,
    max_time: Option<Spanned<f64>>,
    seed: Option<u64>,
    iterations: Option<Spanned<u64>>,
    resolution: Option<Spanned<f64>>,
    range: Option<Spanned<f64>>,
    simplify: Option<bool>,
    #[serde(default)]
    mdp: Option<Spanned<MdpParameters>>,
    #[serde(default)]
    dijkstra: Option<Spanned<DijkstraParameters>>,
}

// ---------------------------------------------------------------------------------------------
// Resolution.

struct Source<'a> {
    path: &'a Path,
    text: &'a str,
}

impl Source<'_> {
    /// The 1-based line of a span; 0 for the empty span that stands for "no position".
    fn line(&self, span: Range<usize>) -> usize {
        if span == (0..0) {
            return 0;
        }
        let end = span.start.min(self.text.len());
        self.text[..end].bytes().filter(|&b| b == b'\n').count() + 1
    }

    /// The span of `key = …` in the table that `table` points into (its header for an
    /// `[[array]]` entry, the value itself for an inline table), or `table` when it is not found.
    /// For keys that serde's flattening reads without positions.
    fn key_span(&self, table: Range<usize>, key: &str) -> Range<usize> {
        // The table runs to the end of its inline text or to the next header.
        let end = match self.text.get(table.end..) {
            Some(rest) if !rest.is_empty() => {
                let body = self.text[table.start..table.end].trim_end();
                if body.ends_with('}') {
                    table.end
                } else {
                    table.end + rest.find("\n[").unwrap_or(rest.len())
                }
            }
            _ => table.end,
        };
        let within = table.start..end;
        let Some(text) = self.text.get(within.clone()) else {
            return table;
        };
        let is_key_char = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
        for (offset, _) in text.match_indices(key) {
            let before = text[..offset].chars().next_back();
            let after = text[offset + key.len()..].trim_start();
            if before.is_none_or(|c| !is_key_char(c) && c != '"' && c != '\'')
                && after.starts_with('=')
            {
                let start = within.start + offset;
                return start..start + key.len();
            }
        }
        table
    }

    fn invalid(&self, span: Range<usize>, key: &str, message: impl Into<String>) -> ProblemError {
        ProblemError::Invalid {
            path: self.path.display().to_string(),
            line: self.line(span),
            key: key.to_string(),
            message: message.into(),
        }
    }

    fn resolve(&self, relative: &str) -> PathBuf {
        let p = Path::new(relative);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.path.parent().unwrap_or(Path::new(".")).join(p)
        }
    }
}

impl Problem {
    /// Reads and resolves a problem file.
    pub fn load(path: &Path) -> Result<Self, ProblemError> {
        let text = std::fs::read_to_string(path).map_err(|source| ProblemError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_toml_str(&text, path)
    }

    /// Resolves a problem from TOML text; `path` names it in messages and anchors relative paths.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, ProblemError> {
        let src = Source { path, text };
        let raw: RawProblem = toml::from_str(text).map_err(|e| ProblemError::Syntax {
            path: path.display().to_string(),
            line: e.span().map(|s| src.line(s)).unwrap_or(0),
            message: e.message().trim().to_string(),
        })?;
        if *raw.format.get_ref() != FORMAT_VERSION {
            return Err(src.invalid(
                raw.format.span(),
                "format",
                format!(
                    "unsupported format version {} (this program reads {FORMAT_VERSION})",
                    raw.format.get_ref()
                ),
            ));
        }

        let (bounds, obstacles, footprints) = resolve_world(&src, &raw.world)?;
        let scene = CollisionScene::new(obstacles.clone()).map_err(|e| {
            // Scene obstacles are the walls, then the obstacles, in file order.
            let index = match &e {
                motion::SceneError::InvalidSize { index, .. }
                | motion::SceneError::NonFinitePose { index, .. } => *index,
            };
            let spans = raw.world.walls.iter().map(|w| w.span());
            let span = spans
                .chain(raw.world.obstacles.iter().map(|o| o.span()))
                .nth(index);
            src.invalid(span.unwrap_or(0..0), "world", e.to_string())
        })?;
        let robot = resolve_robot(&src, &raw.robot)?;
        let (catalog, layouts) = resolve_groups(&src, &robot, bounds, &raw.robot)?;
        let options = resolve_options(&src, &catalog, &raw.robot)?;
        let initial_state = resolve_initial(&src, &robot, &raw.robot)?;

        let map_span = raw.uncertainty.map.span();
        let map = raw
            .uncertainty
            .map
            .get_ref()
            .build(path.parent().unwrap_or(Path::new(".")), &footprints)
            .map_err(|e| src.invalid(map_span, "uncertainty.map", e.to_string()))?;
        let priors = raw.uncertainty.priors.unwrap_or(Priors::PAPER);
        let (robot, scene, map) = (Arc::new(robot), Arc::new(scene), Arc::new(map));
        let feasibility = resolve_feasibility(
            &src,
            raw.uncertainty.model.as_ref(),
            &FeasibilityInputs {
                robot: &robot,
                layouts: &layouts,
                scene: &scene,
                map: &map,
            },
        )?;

        let task = resolve_task(&src, &robot, &catalog, &layouts, &raw.task)?;
        let parameters = resolve_parameters(&src, &raw.parameters)?;

        if !robot.is_state_valid(&initial_state, &scene) {
            let reason = robot
                .first_self_collision(&initial_state)
                .map(|(a, b)| format!("links '{a}' and '{b}' collide"))
                .unwrap_or_else(|| "the robot touches an obstacle".to_string());
            let span = raw.robot.initial.as_ref().map(|i| i.span()).unwrap_or(0..0);
            return Err(src.invalid(
                span,
                "robot.initial",
                format!("initial state is invalid: {reason}"),
            ));
        }

        Ok(Problem {
            path: path.to_path_buf(),
            name: raw.name.unwrap_or_else(|| {
                path.file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default()
            }),
            description: raw.description.unwrap_or_default(),
            bounds,
            obstacles,
            scene,
            footprints,
            robot,
            catalog,
            layouts,
            options,
            initial_state,
            map,
            feasibility,
            priors,
            task,
            parameters,
        })
    }
}

/// The feasibility model the file names (`uncertainty.model`), built from the problem.
fn resolve_feasibility(
    src: &Source<'_>,
    name: Option<&Spanned<String>>,
    inputs: &FeasibilityInputs<'_>,
) -> Result<Arc<dyn FeasibilityModel>, ProblemError> {
    let (name, span) = match name {
        Some(n) => (n.get_ref().as_str(), n.span()),
        None => (crate::feasibility::DEFAULT_MODEL, 0..0),
    };
    let entry = crate::feasibility::feasibility_model(name)
        .map_err(|message| src.invalid(span.clone(), "uncertainty.model", message))?;
    (entry.new)(inputs).map_err(|e| src.invalid(span, "uncertainty.model", e.to_string()))
}

type World = ([[f64; 2]; 2], Vec<Obstacle>, Vec<Wall2d>);

fn finite_all(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

/// Why `values` cannot set group `group` (whose variable `k` is named `name(k)`), if they cannot:
/// a wrong count, or the first value that is not a finite number.
fn group_values_problem(
    group: &str,
    expected: usize,
    values: &[f64],
    name: impl Fn(usize) -> String,
) -> Option<String> {
    if values.len() != expected {
        return Some(format!(
            "group '{group}' needs {expected} finite values, got {}",
            values.len()
        ));
    }
    let (k, v) = values.iter().enumerate().find(|(_, v)| !v.is_finite())?;
    Some(format!(
        "group '{group}' needs {expected} finite values, but {} is {v}",
        name(k)
    ))
}

/// A user's number for a message: plain notation, scientific when plain would be unreadable.
fn readable(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-6..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn resolve_world(src: &Source<'_>, raw: &RawWorld) -> Result<World, ProblemError> {
    let b = raw.bounds.get_ref();
    if !finite_all(&[b.x[0], b.x[1], b.y[0], b.y[1]]) || b.x[0] >= b.x[1] || b.y[0] >= b.y[1] {
        return Err(src.invalid(
            raw.bounds.span(),
            "world.bounds",
            "needs finite x = [min, max] and y = [min, max] with min < max",
        ));
    }
    let bounds = [b.x, b.y];
    let mut obstacles = Vec::new();
    let mut footprints = Vec::new();
    for (i, wall) in raw.walls.iter().enumerate() {
        let w = wall.get_ref();
        let key = format!("world.walls[{i}]");
        let dx = w.to[0] - w.from[0];
        let dy = w.to[1] - w.from[1];
        let length = dx.hypot(dy);
        if !finite_all(&[
            w.from[0],
            w.from[1],
            w.to[0],
            w.to[1],
            w.thickness,
            w.height,
        ]) || length <= 0.0
            || w.thickness <= 0.0
            || w.height <= 0.0
        {
            return Err(src.invalid(
                wall.span(),
                &key,
                "a wall needs distinct finite ends and positive thickness and height",
            ));
        }
        let yaw = dy.atan2(dx);
        let center = [(w.from[0] + w.to[0]) / 2.0, (w.from[1] + w.to[1]) / 2.0];
        obstacles.push(Obstacle {
            name: w.name.clone().unwrap_or_else(|| format!("wall{i}")),
            shape: ObstacleShape::Box {
                half_extents: [length / 2.0, w.thickness / 2.0, w.height / 2.0],
            },
            pose: pose(center[0], center[1], w.height / 2.0, yaw),
        });
        footprints.push(Wall2d::Rectangle {
            center,
            size: [length, w.thickness],
            angle: yaw,
        });
    }
    for (i, obstacle) in raw.obstacles.iter().enumerate() {
        let o = obstacle.get_ref();
        let key = format!("world.obstacles[{i}] ({})", o.name);
        let invalid = |message: &str| src.invalid(obstacle.span(), &key, message);
        if !finite_all(&o.center) || !(2..=3).contains(&o.center.len()) || !o.yaw.is_finite() {
            return Err(invalid("center must be [x, y] or [x, y, z], finite"));
        }
        let (shape, height, footprint_size) = match (&o.box_size, &o.cylinder) {
            (Some(size), None) => {
                if !finite_all(size) || size.iter().any(|&s| s <= 0.0) {
                    return Err(invalid("box sizes must be positive"));
                }
                (
                    ObstacleShape::Box {
                        half_extents: [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0],
                    },
                    size[2],
                    [size[0], size[1]],
                )
            }
            (None, Some(c)) => {
                if !(c.radius > 0.0
                    && c.height > 0.0
                    && c.radius.is_finite()
                    && c.height.is_finite())
                {
                    return Err(invalid("cylinder radius and height must be positive"));
                }
                (
                    ObstacleShape::Cylinder {
                        radius: c.radius,
                        half_height: c.height / 2.0,
                    },
                    c.height,
                    [2.0 * c.radius, 2.0 * c.radius],
                )
            }
            _ => {
                return Err(invalid(
                    "give exactly one of `box = [sx, sy, sz]` or `cylinder = { radius, height }`",
                ));
            }
        };
        let z = o.center.get(2).copied().unwrap_or(height / 2.0);
        obstacles.push(Obstacle {
            name: o.name.clone(),
            shape,
            pose: pose(o.center[0], o.center[1], z, o.yaw),
        });
        footprints.push(Wall2d::Rectangle {
            center: [o.center[0], o.center[1]],
            size: footprint_size,
            angle: o.yaw,
        });
    }
    Ok((bounds, obstacles, footprints))
}

fn pose(x: f64, y: f64, z: f64, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
    )
}

fn resolve_robot(src: &Source<'_>, raw: &RawRobot) -> Result<RobotModel, ProblemError> {
    let options = LoadOptions {
        package_paths: raw.package_path.iter().map(|p| src.resolve(p)).collect(),
        missing_mesh: if raw.allow_missing_meshes {
            MissingMesh::WarnAndUsePrimitive
        } else {
            MissingMesh::Error
        },
        planning_groups: raw.groups.as_ref().map(|g| g.get_ref().clone()),
        ..LoadOptions::default()
    };
    match &raw.urdf {
        None => {
            if let Some(srdf) = &raw.srdf {
                return Err(src.invalid(srdf.span(), "robot.srdf", "an SRDF needs `urdf` too"));
            }
            RobotModel::from_urdf_str(pr2_model::PR2_URDF, Some(pr2_model::PR2_SRDF), &options)
                .map_err(|e| src.invalid(0..0, "robot", e.to_string()))
        }
        Some(urdf) => {
            let srdf = raw.srdf.as_ref().map(|s| src.resolve(s.get_ref()));
            RobotModel::from_urdf_file(&src.resolve(urdf.get_ref()), srdf.as_deref(), &options)
                .map_err(|e| src.invalid(urdf.span(), "robot.urdf", e.to_string()))
        }
    }
}

fn resolve_groups(
    src: &Source<'_>,
    robot: &RobotModel,
    bounds: [[f64; 2]; 2],
    raw: &RawRobot,
) -> Result<(GroupCatalog, Vec<GroupLayout>), ProblemError> {
    let span = raw.groups.as_ref().map(|g| g.span()).unwrap_or(0..0);
    let variables = robot.variables();
    let mut layouts = Vec::new();
    for group in robot.planning_groups() {
        let is_base = group.variables.len() == 3 && group.variables == [0, 1, 2];
        let mut wraps = Vec::new();
        let mut var_bounds = Vec::new();
        for (k, &i) in group.variables.iter().enumerate() {
            let v = &variables[i];
            wraps.push(v.wraps);
            var_bounds.push(if is_base && k < 2 {
                bounds[k]
            } else if v.wraps {
                [-PI, PI]
            } else {
                match v.bounds {
                    Some(b) => [b.lower, b.upper],
                    None => {
                        return Err(src.invalid(
                            span.clone(),
                            "robot.groups",
                            format!(
                                "group '{}': variable '{}' has no bounds",
                                group.name, v.name
                            ),
                        ));
                    }
                }
            });
        }
        layouts.push(GroupLayout {
            name: group.name.clone(),
            variables: group.variables.clone(),
            wraps,
            bounds: var_bounds,
            is_base,
        });
    }
    if layouts.is_empty() {
        return Err(src.invalid(span, "robot.groups", "the robot has no planning groups"));
    }
    let catalog = GroupCatalog::new(layouts.iter().map(|l| (l.name.clone(), l.variables.len())))
        .map_err(|e| src.invalid(span, "robot.groups", e.to_string()))?;
    Ok((catalog, layouts))
}

fn resolve_options(
    src: &Source<'_>,
    catalog: &GroupCatalog,
    raw: &RawRobot,
) -> Result<Vec<PlanningOption>, ProblemError> {
    match &raw.options {
        None => tmm_graph::all_nonempty_options(catalog)
            .map_err(|e| src.invalid(0..0, "robot.options", e.to_string())),
        Some(list) => {
            if list.get_ref().is_empty() {
                return Err(src.invalid(list.span(), "robot.options", "needs at least one option"));
            }
            list.get_ref()
                .iter()
                .map(|o| {
                    PlanningOption::parse(o.get_ref(), catalog)
                        .map_err(|e| src.invalid(o.span(), "robot.options", e.to_string()))
                })
                .collect()
        }
    }
}

fn resolve_initial(
    src: &Source<'_>,
    robot: &RobotModel,
    raw: &RawRobot,
) -> Result<Vec<f64>, ProblemError> {
    let mut state = robot.default_state();
    let span = raw.initial.as_ref().map(|i| i.span()).unwrap_or(0..0);
    let entries = raw.initial.as_ref().map(|i| i.get_ref());
    for (name, value) in entries.into_iter().flatten() {
        let key = format!("robot.initial.{name}");
        let span = value.span();
        if let Some(group) = robot.group(name) {
            let values = match value.get_ref() {
                RawValue::Named(pose) => robot.named_pose(name, pose).ok_or_else(|| {
                    src.invalid(
                        span.clone(),
                        &key,
                        format!("group '{name}' has no named pose '{pose}'"),
                    )
                })?,
                RawValue::Values(v) => v.clone(),
                RawValue::Number(_) => {
                    return Err(src.invalid(
                        span,
                        &key,
                        "a group needs a list of values or a pose name",
                    ));
                }
            };
            let variable = |k: usize| robot.variables()[group.variables[k]].name.clone();
            if let Some(problem) =
                group_values_problem(name, group.variables.len(), &values, variable)
            {
                return Err(src.invalid(span, &key, problem));
            }
            for (&i, v) in group.variables.iter().zip(values) {
                state[i] = v;
            }
        } else if let Some(i) = robot.joint_index(name) {
            match value.get_ref() {
                RawValue::Number(v) if v.is_finite() => state[i] = *v,
                _ => return Err(src.invalid(span, &key, "a joint needs one finite number")),
            }
        } else {
            return Err(src.invalid(span, &key, format!("no group or joint named '{name}'")));
        }
    }
    robot
        .check_state(&state)
        .map_err(|e| src.invalid(span, "robot.initial", e.to_string()))?;
    Ok(state)
}

fn resolve_task(
    src: &Source<'_>,
    robot: &RobotModel,
    catalog: &GroupCatalog,
    layouts: &[GroupLayout],
    raw: &RawTask,
) -> Result<TaskGraph<TaskRegion>, ProblemError> {
    let mut builder = TaskGraph::builder();
    let mut declared: Vec<&str> = Vec::new();
    for (i, vertex) in raw.vertices.iter().enumerate() {
        let v = vertex.get_ref();
        let name = v.name.get_ref();
        let mut region = TaskRegion::unconstrained(catalog.len());
        for (group_name, target) in &v.groups {
            let key = format!("task.vertices[{i}] ({name}).{group_name}");
            let span = src.key_span(vertex.span(), group_name);
            let g = catalog.index_of(group_name).ok_or_else(|| {
                src.invalid(
                    span.clone(),
                    &key,
                    format!(
                        "'{group_name}' is not a planning group (groups: {})",
                        layouts
                            .iter()
                            .map(|l| l.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })?;
            let target = RawTarget::from_value(target)
                .map_err(|message| src.invalid(span.clone(), &key, message))?;
            region.constraints[g] = Some(resolve_constraint(
                src,
                robot,
                &layouts[g],
                &target,
                span,
                &key,
            )?);
        }
        declared.push(name);
        builder.add_vertex(name.clone(), region);
    }
    // The root needs no declaration: its state is the initial state.
    let root = raw.root.get_ref();
    if !declared.contains(&root.as_str()) {
        builder.add_vertex(root.clone(), TaskRegion::unconstrained(catalog.len()));
    }
    builder.root(root.clone());
    for goal in &raw.goals {
        builder.goal(goal.get_ref().clone());
    }
    for edge in &raw.edges {
        let [from, to] = edge.get_ref();
        builder.add_edge(from.clone(), to.clone());
    }
    builder.build().map_err(|e| {
        // Point at the most specific place we can: the edges list for edge errors.
        let span = raw
            .edges
            .first()
            .map(|e| e.span())
            .unwrap_or_else(|| raw.root.span());
        src.invalid(span, "task", e.to_string())
    })
}

fn resolve_constraint(
    src: &Source<'_>,
    robot: &RobotModel,
    layout: &GroupLayout,
    target: &RawTarget,
    span: Range<usize>,
    key: &str,
) -> Result<GroupConstraint, ProblemError> {
    let invalid = |message: String| src.invalid(span.clone(), key, message);
    if layout.is_base {
        let RawTarget::Table(t) = target else {
            return Err(invalid(
                "a base region is a table: { min = [x, y], max = [x, y] } or { polygon = [[x, y], ...] }, optional theta = [lo, hi]".into(),
            ));
        };
        if t.pose.is_some() || t.values.is_some() || t.tolerance.is_some() {
            return Err(invalid(
                "base regions take min/max or polygon, and theta".into(),
            ));
        }
        let shape = match (&t.min, &t.max, &t.polygon) {
            (Some(min), Some(max), None) => {
                if !finite_all(&[min[0], min[1], max[0], max[1]])
                    || min[0] >= max[0]
                    || min[1] >= max[1]
                {
                    return Err(invalid("min must be below and left of max".into()));
                }
                RegionShape::Rectangle {
                    min: *min,
                    max: *max,
                }
            }
            (None, None, Some(polygon)) => {
                if polygon.len() < 3 || !polygon.iter().all(|p| finite_all(p)) {
                    return Err(invalid("a polygon needs at least 3 finite vertices".into()));
                }
                RegionShape::Polygon(polygon.clone())
            }
            _ => return Err(invalid("give either min and max, or polygon".into())),
        };
        if let Some([lo, hi]) = t.theta
            && !(lo.is_finite() && hi.is_finite() && lo <= hi && hi - lo <= 2.0 * PI)
        {
            return Err(invalid("theta = [lo, hi] needs lo <= hi within 2π".into()));
        }
        return Ok(GroupConstraint::Base(BaseRegion {
            shape,
            theta: t.theta,
        }));
    }
    let (label, values, tolerance) = match target {
        RawTarget::Named(pose) => (Some(pose.clone()), None, None),
        RawTarget::Values(v) => (None, Some(v.clone()), None),
        RawTarget::Table(t) => {
            if t.min.is_some() || t.max.is_some() || t.polygon.is_some() || t.theta.is_some() {
                return Err(invalid(format!(
                    "'{}' is a joint group: give pose or values, and tolerance",
                    layout.name
                )));
            }
            (t.pose.clone(), t.values.clone(), t.tolerance)
        }
    };
    let values = match (label.as_deref(), values) {
        (Some(pose), None) => robot.named_pose(&layout.name, pose).ok_or_else(|| {
            invalid(format!(
                "group '{}' has no named pose '{pose}'",
                layout.name
            ))
        })?,
        (None, Some(values)) => values,
        _ => return Err(invalid("give exactly one of pose or values".into())),
    };
    let variable = |k: usize| robot.variables()[layout.variables[k]].name.clone();
    if let Some(problem) =
        group_values_problem(&layout.name, layout.variables.len(), &values, variable)
    {
        return Err(invalid(problem));
    }
    for (k, &v) in values.iter().enumerate() {
        let [lo, hi] = layout.bounds[k];
        if !layout.wraps[k] && (v < lo - 1e-9 || v > hi + 1e-9) {
            let name = &robot.variables()[layout.variables[k]].name;
            return Err(invalid(format!(
                "{name} = {} is outside its limits [{lo}, {hi}]",
                readable(v)
            )));
        }
    }
    let tolerance = tolerance.unwrap_or(DEFAULT_TOLERANCE);
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(invalid("tolerance must be positive".into()));
    }
    Ok(GroupConstraint::Joints(JointTarget {
        label,
        values,
        tolerance,
    }))
}

fn resolve_parameters(src: &Source<'_>, raw: &RawParameters) -> Result<Parameters, ProblemError> {
    let mut p = Parameters::default();
    if let Some(s) = &raw.selector {
        p.selector = SelectorKind::parse(s.get_ref())
            .map_err(|message| src.invalid(s.span(), "parameters.selector", message))?;
    }
    if let Some(r) = &raw.records {
        p.records = RecordsMode::parse(r.get_ref())
            .map_err(|message| src.invalid(r.span(), "parameters.records", message))?;
    }
    let positive =
        |v: &Option<Spanned<f64>>, key: &str, target: &mut f64| -> Result<(), ProblemError> {
            if let Some(v) = v {
                let x = *v.get_ref();
                if !(x.is_finite() && x > 0.0) {
                    return Err(src.invalid(
                        v.span(),
                        key,
                        format!("must be a positive number, got {x}"),
                    ));
                }
                *target = x;
            }
            Ok(())
        };
    positive(&raw.dt, "parameters.dt", &mut p.dt)?;
    positive(&raw.max_time, "parameters.max_time", &mut p.max_time)?;
    positive(&raw.resolution, "parameters.resolution", &mut p.resolution)?;
    positive(&raw.range, "parameters.range", &mut p.range_fraction)?;
    if let Some(seed) = raw.seed {
        p.seed = seed;
    }
    if let Some(n) = &raw.iterations {
        if *n.get_ref() == 0 {
            return Err(src.invalid(n.span(), "parameters.iterations", "must be at least 1"));
        }
        p.budget = BudgetMode::Iterations(*n.get_ref());
    }
    if let Some(s) = raw.simplify {
        p.simplify = s;
    }
    if let Some(mdp) = &raw.mdp {
        p.mdp = *mdp.get_ref();
        p.mdp
            .check()
            .map_err(|m| src.invalid(mdp.span(), "parameters.mdp", m))?;
    }
    if let Some(d) = &raw.dijkstra {
        p.dijkstra = *d.get_ref();
        p.dijkstra
            .costs()
            .map_err(|e| src.invalid(d.span(), "parameters.dijkstra", e.to_string()))?;
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line_of_key(text: &str, table_start: &str, table_end: usize, key: &str) -> usize {
        let src = Source {
            path: Path::new("p.toml"),
            text,
        };
        let start = text.find(table_start).expect("table in text");
        src.line(src.key_span(start..start + table_end, key))
    }

    #[test]
    fn keys_of_array_tables_are_found_below_their_header_and_not_past_the_next() {
        let text = "[[v]]\nname = \"left_arm\"\nbase = 1\nleft_arm = 2\n\n[[v]]\nname = \"b\"\nright_arm = 3\n";
        // The header `[[v]]` is what the parser's span covers.
        assert_eq!(line_of_key(text, "[[v]]", 5, "left_arm"), 4);
        assert_eq!(line_of_key(text, "[[v]]", 5, "base"), 3);
        // Not in this table: the header's own line.
        assert_eq!(line_of_key(text, "[[v]]", 5, "right_arm"), 1);
    }

    #[test]
    fn keys_of_inline_tables_stay_inside_the_braces() {
        let text =
            "v = [\n  { name = \"a\", left_arm = 1 },\n  { name = \"b\",\n    base = 2 },\n]\n";
        let first = text.find('{').expect("brace");
        let close = text[first..].find('}').expect("brace") + 1;
        assert_eq!(line_of_key(text, "{ name = \"a\"", close, "left_arm"), 2);
        assert_eq!(line_of_key(text, "{ name = \"a\"", close, "base"), 2);
        let second = text.rfind("{ name").expect("second");
        let close = text[second..].find('}').expect("brace") + 1;
        assert_eq!(line_of_key(text, "{ name = \"b\"", close, "base"), 4);
    }
}
