//! Problem files (TOML, `format = 1`, documented in `docs/problem-format.md`) and the resolved
//! [`Problem`] they describe: world, robot, uncertainty map, task graph and parameters.
//!
//! Errors name the file, the line and the key at fault. The file as written is the module `schema`,
//! where its parts are `spans`, and turning it into a [`Problem`] is `resolve`.

mod resolve;
mod schema;
mod spans;

use crate::feasibility::{FeasibilityInputs, FeasibilityModel};
use crate::region::{
    BaseRegion, GroupConstraint, GroupLayout, JointTarget, RegionShape, TaskRegion,
};
use crate::select::SelectorKind;
pub use crate::select::{DijkstraParameters, MdpParameters};
use collision::{CollisionScene, Obstacle, ObstacleShape};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use pr2_model::{LoadOptions, MissingMesh, RobotModel};
use std::f64::consts::PI;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use tmm_graph::{GroupCatalog, PlanningOption, TaskGraph};
use toml::Spanned;
use uncertainty::{Bounds2, FeasibilityMap, MapObstacles, OutsideValue, Priors, Wall2d};

/// The problem-file format version this crate reads.
pub const FORMAT_VERSION: u32 = 1;

/// Default per-joint tolerance of an arm target (radians or metres).
pub const DEFAULT_TOLERANCE: f64 = 0.05;

/// The largest problem file read (64 MiB): real problems are kilobytes, and parsing a
/// gigabyte of TOML took seconds only to refuse it.
pub const MAX_PROBLEM_BYTES: u64 = 64 << 20;

/// What is wrong with a problem file.
#[derive(Debug, thiserror::Error)]
pub enum ProblemError {
    /// The file is larger than [`MAX_PROBLEM_BYTES`].
    #[error("{path}: {bytes} bytes is more than a problem file may hold ({MAX_PROBLEM_BYTES})")]
    TooLarge {
        /// The file.
        path: String,
        /// Its size.
        bytes: u64,
    },
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Io {
        /// The file.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// TOML syntax, a wrong type, a missing or unknown key.
    #[error("{}: {message}", file_and_line(path, *line))]
    Syntax {
        /// The file.
        path: String,
        /// 1-based line; 0 when the parser gives no position (e.g. a missing key).
        line: usize,
        /// The parser's message.
        message: String,
    },
    /// A value that parses but makes no sense.
    #[error("{}: {key}: {message}", file_and_line(path, *line))]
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
fn file_and_line(path: &str, line: usize) -> String {
    if line == 0 {
        path.to_string()
    } else {
        format!("{path}:{line}")
    }
}

/// The velocity and acceleration limits a problem file gives its robot (`[robot.limits]`), for
/// time-parameterising its solutions; empty when the file gives none. Planning ignores them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RobotLimits {
    /// Per joint or base variable, as MoveIt's `joint_limits.yaml` gives them; every name is a
    /// variable of the robot's state.
    pub joints: trajectory::MoveItLimits,
    /// The planar base's linear velocity limit (m/s), on x and y each and combined.
    pub base_linear_velocity: Option<f64>,
    /// The planar base's angular velocity limit (rad/s).
    pub base_angular_velocity: Option<f64>,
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
    /// Ground-plane bounds of the world: its lower-left and upper-right corners (the file's
    /// `world.bounds`).
    pub bounds: Bounds2,
    /// The static obstacles: the world's walls and obstacles in file order, then those the map
    /// brings (a ROS map's occupied cells, `map<i>`).
    pub obstacles: Vec<Obstacle>,
    /// The obstacles as a collision scene.
    pub scene: Arc<CollisionScene>,
    /// Ground-plane footprints of the obstacles, in the same order (for maps and figures).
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
    /// The robot's velocity and acceleration limits, for timing solutions.
    pub limits: RobotLimits,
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
        parse_named(&Self::ALL, Self::name, "records mode", name)
    }
}

impl std::fmt::Display for RecordsMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Which checker decides the states of planning's motion checks. Either way a motion is valid
/// exactly when the exact checker accepts every one of its checked states, so plans are the same
/// bit for bit; only the time differs. Found plans are re-checked with the exact geometry either
/// way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CollisionChecker {
    /// The exact checker ([`crate::planner::RobotValidity`]) for every state.
    #[default]
    Exact,
    /// The sphere model for most states of a motion, many at once
    /// ([`crate::planner::SphereMotionCheck`]); a state it rejects (it rejects some valid ones)
    /// goes to the exact checker.
    Spheres,
}

impl CollisionChecker {
    /// Every checker, in documentation order.
    pub const ALL: [CollisionChecker; 2] = [Self::Exact, Self::Spheres];

    /// The name used in problem files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Spheres => "spheres",
        }
    }

    /// Parses a name, or says which names there are.
    pub fn parse(name: &str) -> Result<Self, String> {
        parse_named(&Self::ALL, Self::name, "collision checker", name)
    }
}

impl std::fmt::Display for CollisionChecker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How Algorithm 1 answers HaveSolution(G_M).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HaveSolution {
    /// By the proposal: the run ends when the task path SelectPossibleTaskPath proposes has a
    /// chain of recorded plans from the initial state, and returns that chain.
    #[default]
    Proposal,
    /// By any chain: after every slice that records a plan, a search over every recorded chain
    /// of plans from the initial state; if one reaches a goal, the run returns the most
    /// probable (by `prob`, then the shorter). A complete proposal still ends the run too.
    AnyChain,
}

impl HaveSolution {
    /// Every mode, in documentation order.
    pub const ALL: [HaveSolution; 2] = [Self::Proposal, Self::AnyChain];

    /// The name used in problem files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Proposal => "proposal",
            Self::AnyChain => "any_chain",
        }
    }

    /// Parses a name, or says which names there are.
    pub fn parse(name: &str) -> Result<Self, String> {
        parse_named(&Self::ALL, Self::name, "have_solution", name)
    }
}

impl std::fmt::Display for HaveSolution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The one of `all` whose name (by `name_of`) is `name`, or the message every choice among
/// named values gives: `unknown WHAT 'NAME' (expected one of …)`, listing every name.
fn parse_named<T: Copy>(
    all: &[T],
    name_of: fn(T) -> &'static str,
    what: &str,
    name: &str,
) -> Result<T, String> {
    all.iter()
        .copied()
        .find(|&value| name_of(value) == name)
        .ok_or_else(|| {
            let names: Vec<&str> = all.iter().map(|&value| name_of(value)).collect();
            format!(
                "unknown {what} '{name}' (expected one of {})",
                names.join(", ")
            )
        })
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
    /// How HaveSolution is answered.
    pub have_solution: HaveSolution,
    /// Motion-validation resolution, as a fraction of each space's maximum extent.
    pub resolution: f64,
    /// How a motion is divided into checked states (OMPL's per-component rule by default).
    pub segment_counting: SegmentCounting,
    /// Which checker decides the states of planning's motion checks (the plans are the same).
    pub collision_checker: CollisionChecker,
    /// RRT-Connect range as a fraction of each space's maximum extent.
    pub range_fraction: f64,
    /// Shortcut found plans before recording them.
    pub simplify: bool,
    /// Prove each plan collision-free between its checked states too (a swept check of every
    /// segment, `RobotModel::check_path_swept`) before recording it and before reporting it.
    pub swept_check: bool,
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
            have_solution: HaveSolution::Proposal,
            resolution: 0.01,
            segment_counting: SegmentCounting::PerComponent,
            collision_checker: CollisionChecker::Exact,
            range_fraction: 0.2,
            simplify: true,
            swept_check: true,
            mdp: MdpParameters::default(),
            dijkstra: DijkstraParameters::default(),
        }
    }
}

pub use motion::SegmentCounting;
use resolve::*;
use schema::RawProblem;
use spans::Source;

impl Problem {
    /// The same problem with its task edges declared in the reverse order (vertices, root and
    /// goals unchanged). The task graph is the same; what changes is every tie that goes to
    /// the task edge declared first (Dijkstra's, the MDP's path extraction, the walk's
    /// crossings), so runs of the two show how much a result rests on declaration order.
    pub fn with_task_edges_reversed(&self) -> Problem {
        let graph = &self.task;
        let mut builder = TaskGraph::builder();
        for v in graph.vertex_ids() {
            let payload = graph.payload(v).cloned().unwrap_or_default();
            builder.add_vertex(graph.name(v).unwrap_or_default(), payload);
        }
        for e in graph.edges().iter().rev() {
            builder.add_edge(
                graph.name(e.from).unwrap_or_default(),
                graph.name(e.to).unwrap_or_default(),
            );
        }
        builder.root(graph.name(graph.root()).unwrap_or_default());
        for &g in graph.goals() {
            builder.goal(graph.name(g).unwrap_or_default());
        }
        let task = builder
            .build()
            .expect("the same vertices and edges as a valid task graph, in another order");
        Problem {
            task,
            ..self.clone()
        }
    }

    /// Reads and resolves a problem file.
    pub fn load(path: &Path) -> Result<Self, ProblemError> {
        let io = |source| ProblemError::Io {
            path: path.display().to_string(),
            source,
        };
        let bytes = std::fs::metadata(path).map_err(io)?.len();
        if bytes > MAX_PROBLEM_BYTES {
            return Err(ProblemError::TooLarge {
                path: path.display().to_string(),
                bytes,
            });
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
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

        let (bounds, mut obstacles, mut footprints) = resolve_world(&src, &raw.world)?;
        let (map, brought) = resolve_map(&src, &raw, &footprints, bounds)?;
        // A map's obstacles (a ROS map's occupied cells) join the world after its own.
        for (obstacle, footprint) in map_obstacles(brought) {
            obstacles.push(obstacle);
            footprints.push(footprint);
        }
        let scene = resolve_scene(&src, &raw, &obstacles)?;
        let robot = resolve_robot(&src, &raw.robot)?;
        let (catalog, layouts) = resolve_groups(&src, &robot, bounds, &raw.robot)?;
        let options = resolve_options(&src, &catalog, &raw.robot)?;
        let initial_state = resolve_initial(&src, &robot, &raw.robot)?;
        let limits = resolve_limits(&src, &robot, &raw.robot)?;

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

        let task = resolve_task(&src, (&robot, bounds), &catalog, &layouts, &raw.task)?;
        let parameters = resolve_parameters(&src, &raw.parameters)?;

        check_regions(
            &src,
            &raw.task,
            (&robot, &layouts, &scene),
            &task,
            &initial_state,
        )?;
        check_regions_on_map(&src, &raw.task, &layouts, &task, &map)?;
        check_initial(
            &src,
            &raw.robot,
            (&robot, &layouts, bounds),
            &scene,
            &initial_state,
        )?;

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
            limits,
            map,
            feasibility,
            priors,
            task,
            parameters,
        })
    }
}
