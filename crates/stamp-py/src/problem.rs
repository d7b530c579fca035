//! `stamp.Problem`, `stamp.Run`, `stamp.Solution` and `stamp.Edge`.

use crate::convert::{json_to_py, matrix, state_vec, vector};
use crate::errors::{problem_error, stamp_error};
use crate::robot::PyRobot;
use crate::upstream::stamp_core::{
    self as core, Problem, ProblemInfo, ReportState, RunReport, SolutionState, SolveFailure,
};
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyTuple;
use std::path::PathBuf;
use std::sync::Arc;

/// Where a problem came from: what pickling sends, so a worker rebuilds the same problem.
#[derive(Debug, Clone)]
enum Source {
    File(PathBuf),
    Toml {
        text: String,
        base_dir: Option<PathBuf>,
    },
}

/// A task and motion planning problem: world, robot, uncertainty map, task graph, parameters.
///
/// Load one with `Problem.load(path)` or `Problem.from_toml(text, base_dir=None)`. A problem is
/// immutable and may be solved from many threads at once; it pickles as its path or its text.
#[pyclass(frozen, name = "Problem", module = "stamp")]
pub struct PyProblem {
    problem: Arc<Problem>,
    info: ProblemInfo,
    source: Source,
}

impl PyProblem {
    fn new(problem: Problem, source: Source) -> Self {
        Self {
            info: core::problem_info(&problem),
            problem: Arc::new(problem),
            source,
        }
    }
}

#[pymethods]
impl PyProblem {
    /// Reads and resolves a problem file (TOML). Raises `ProblemError` with `path` and `line`.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let loaded = py.detach(|| core::load_problem(&path));
        let problem = loaded.map_err(|f| problem_error(py, f))?;
        Ok(Self::new(problem, Source::File(path)))
    }

    /// Resolves a problem from TOML text. Relative paths in it (maps, meshes) are taken from
    /// `base_dir`, else from the working directory. Raises `ProblemError`.
    #[staticmethod]
    #[pyo3(signature = (text, base_dir=None))]
    fn from_toml(py: Python<'_>, text: String, base_dir: Option<PathBuf>) -> PyResult<Self> {
        let loaded = py.detach(|| core::problem_from_toml(&text, base_dir.as_deref()));
        let problem = loaded.map_err(|f| problem_error(py, f))?;
        Ok(Self::new(problem, Source::Toml { text, base_dir }))
    }

    /// Runs Algorithm 1 once and returns its `Run`.
    ///
    /// `selector` and `seed` default to the problem file's (which default to "mdp" and 1);
    /// `iterations` plans that many RRT-Connect iterations per slice instead of `dt` seconds, so
    /// a seed reproduces a run exactly; `dt` and `max_time` override Δt and MaxT (seconds). The
    /// GIL is released while planning. A run that finds no solution within MaxT is returned with
    /// `solved` False; bad arguments raise `StampError`.
    #[pyo3(signature = (selector=None, seed=None, iterations=None, dt=None, max_time=None))]
    fn solve(
        &self,
        py: Python<'_>,
        selector: Option<String>,
        seed: Option<u64>,
        iterations: Option<u64>,
        dt: Option<f64>,
        max_time: Option<f64>,
    ) -> PyResult<PyRun> {
        let request = core::SolveRequest {
            selector,
            seed,
            iterations,
            dt,
            max_time,
        };
        let problem = &*self.problem;
        let report = py.detach(|| core::solve(problem, &request));
        match report {
            Ok(report) => Ok(PyRun::new(report)),
            Err(SolveFailure::BadRequest(message) | SolveFailure::Run(message)) => {
                Err(stamp_error(message))
            }
        }
    }

    /// Whether a full state (a 1-D array of `len(joint_names)` floats) is within the joint limits
    /// and free of collision with the problem's world and with the robot itself: the planner's
    /// validity test. Raises `RobotError` for a wrong length or a non-finite value.
    fn robot_valid(
        &self,
        py: Python<'_>,
        q: PyArrayLike1<'_, f64, AllowTypeChange>,
    ) -> PyResult<bool> {
        let state = state_vec(&q);
        let robot = core::problem_robot(&self.problem);
        crate::robot::check_shape(&robot, &state)?;
        let problem = &*self.problem;
        Ok(py.detach(|| core::robot_valid(problem, &state)))
    }

    /// The problem's short name.
    #[getter]
    fn name(&self) -> String {
        self.info.name.clone()
    }

    /// What the problem models.
    #[getter]
    fn description(&self) -> String {
        self.info.description.clone()
    }

    /// The file the problem came from (`<memory>` under `base_dir` for text).
    #[getter]
    fn path(&self) -> String {
        self.info.path.display().to_string()
    }

    /// The robot's initial full state (read-only float64 array).
    #[getter]
    fn initial_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        vector(py, &self.info.initial_state)
    }

    /// Names of the full state's coordinates, in state order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.info.joint_names.clone()
    }

    /// The problem's robot.
    #[getter]
    fn robot(&self) -> PyRobot {
        PyRobot::from_model(core::problem_robot(&self.problem))
    }

    /// The selector the problem file asks for (used when `solve` is given none).
    #[getter]
    fn selector(&self) -> &'static str {
        self.info.selector
    }

    /// The seed the problem file gives (used when `solve` is given none).
    #[getter]
    fn seed(&self) -> u64 {
        self.info.seed
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let restore = py.import("stamp")?.getattr("_restore_problem")?;
        let args = match &self.source {
            Source::File(path) => (path.clone(), None::<String>, None::<PathBuf>),
            Source::Toml { text, base_dir } => {
                (PathBuf::new(), Some(text.clone()), base_dir.clone())
            }
        };
        (restore, args).into_pyobject(py)
    }

    fn __repr__(&self) -> String {
        format!(
            "<stamp.Problem {:?} from {}>",
            self.info.name,
            self.info.path.display()
        )
    }
}

/// Rebuilds a pickled problem: from its file, or from its text when `text` is given.
#[pyfunction]
#[pyo3(signature = (path, text=None, base_dir=None))]
pub fn _restore_problem(
    py: Python<'_>,
    path: PathBuf,
    text: Option<String>,
    base_dir: Option<PathBuf>,
) -> PyResult<PyProblem> {
    match text {
        Some(text) => PyProblem::from_toml(py, text, base_dir),
        None => PyProblem::load(py, path),
    }
}

/// One run of Algorithm 1: whether it solved the problem, its metrics and its solution.
///
/// `to_json()` gives exactly what `stamp solve --json` prints for the same run. Runs pickle
/// exactly (every float bit for bit), so they come back whole from worker processes.
#[pyclass(frozen, name = "Run", module = "stamp")]
pub struct PyRun {
    report: RunReport,
    solution: PyOnceLock<Option<Py<PySolution>>>,
}

impl PyRun {
    fn new(report: RunReport) -> Self {
        Self {
            report,
            solution: PyOnceLock::new(),
        }
    }
}

#[pymethods]
impl PyRun {
    /// Whether a solution was found within MaxT.
    #[getter]
    fn solved(&self) -> bool {
        core::report_summary(&self.report).2
    }

    /// The selector that ran.
    #[getter]
    fn selector(&self) -> &'static str {
        core::report_summary(&self.report).0
    }

    /// The run's random seed.
    #[getter]
    fn seed(&self) -> u64 {
        core::report_summary(&self.report).1
    }

    /// The product of the solution's plans' probabilities of feasibility (None without a
    /// solution); not the paper's length-weighted `metrics["prob"]`.
    #[getter]
    fn success_probability(&self) -> Option<f64> {
        core::success_probabilities(&self.report).0
    }

    /// `success_probability` with each plan's probability times its option's prior m(e).
    #[getter]
    fn success_probability_with_priors(&self) -> Option<f64> {
        core::success_probabilities(&self.report).1
    }

    /// The metrics, keyed as in `stamp solve --json` (a new dict on every access).
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &core::metrics_json(&self.report))
    }

    /// The solution, or None when the run found none.
    #[getter]
    fn solution(&self, py: Python<'_>) -> PyResult<Option<Py<PySolution>>> {
        let cached = self.solution.get_or_try_init(py, || {
            core::solution_parts(&self.report)
                .map(|(state, task_path)| Py::new(py, PySolution::new(py, state, task_path)?))
                .transpose()
        })?;
        Ok(cached.as_ref().map(|s| s.clone_ref(py)))
    }

    /// The report as `stamp solve --json` prints it (pretty JSON with a trailing newline).
    fn to_json(&self) -> PyResult<String> {
        core::report_json(&self.report).map_err(stamp_error)
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let restore = py.import("stamp")?.getattr("_restore_run")?;
        (restore, (core::report_state(&self.report),)).into_pyobject(py)
    }

    fn __repr__(&self) -> String {
        let (selector, seed, solved, slices) = core::report_summary(&self.report);
        let solved = if solved { "True" } else { "False" };
        format!("<stamp.Run selector={selector} seed={seed} solved={solved} slices={slices}>")
    }
}

/// Rebuilds a pickled run.
#[pyfunction]
pub fn _restore_run(state: ReportState) -> PyResult<PyRun> {
    core::report_from_state(state)
        .map(PyRun::new)
        .map_err(stamp_error)
}

/// A validated solution: motion plans that execute in sequence from the initial state to a goal.
#[pyclass(frozen, name = "Solution", module = "stamp")]
pub struct PySolution {
    joint_names: Vec<String>,
    initial_state: Py<PyArray1<f64>>,
    edges: Vec<Py<PyEdge>>,
    task_path: Vec<String>,
}

impl PySolution {
    fn new(py: Python<'_>, solution: SolutionState, task_path: Vec<String>) -> PyResult<Self> {
        let (joint_names, initial_state, edges) = solution;
        let dim = joint_names.len();
        let edges = edges
            .into_iter()
            .map(
                |(source, target, groups, moved_joints, states, probability, length)| {
                    let edge = PyEdge {
                        source,
                        target,
                        groups,
                        moved_joints,
                        states: matrix(py, &states, dim)?.unbind(),
                        probability,
                        length,
                    };
                    Py::new(py, edge)
                },
            )
            .collect::<PyResult<_>>()?;
        Ok(Self {
            joint_names,
            initial_state: vector(py, &initial_state)?.unbind(),
            edges,
            task_path,
        })
    }
}

#[pymethods]
impl PySolution {
    /// Names of the full state's coordinates: the columns of every edge's `states`.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.joint_names.clone()
    }

    /// The robot's initial full state.
    #[getter]
    fn initial_state(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.initial_state.clone_ref(py)
    }

    /// The motion plans, in execution order.
    #[getter]
    fn edges(&self, py: Python<'_>) -> Vec<Py<PyEdge>> {
        self.edges.iter().map(|e| e.clone_ref(py)).collect()
    }

    /// The task vertices the solution passes, root first.
    #[getter]
    fn task_path(&self) -> Vec<String> {
        self.task_path.clone()
    }

    fn __len__(&self) -> usize {
        self.edges.len()
    }

    fn __repr__(&self) -> String {
        format!("<stamp.Solution {}>", self.task_path.join(" -> "))
    }
}

/// One motion plan of a solution, for one edge of the task motion multigraph.
#[pyclass(frozen, name = "Edge", module = "stamp")]
pub struct PyEdge {
    source: String,
    target: String,
    groups: Vec<String>,
    moved_joints: Vec<String>,
    states: Py<PyArray2<f64>>,
    probability: f64,
    length: f64,
}

#[pymethods]
impl PyEdge {
    /// The task vertex the plan starts in.
    #[getter]
    fn source(&self) -> String {
        self.source.clone()
    }

    /// The task vertex the plan ends in.
    #[getter]
    fn target(&self) -> String {
        self.target.clone()
    }

    /// The joint groups planned in (the edge's space).
    #[getter]
    fn groups(&self) -> Vec<String> {
        self.groups.clone()
    }

    /// The full-state coordinates those groups move.
    #[getter]
    fn moved_joints(&self) -> Vec<String> {
        self.moved_joints.clone()
    }

    /// The plan's full robot states: a read-only float64 array of shape (n, len(joint_names)).
    #[getter]
    fn states(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.states.clone_ref(py)
    }

    /// The plan's probability of feasibility.
    #[getter]
    fn probability(&self) -> f64 {
        self.probability
    }

    /// The plan's length in its space's metric.
    #[getter]
    fn length(&self) -> f64 {
        self.length
    }

    fn __repr__(&self) -> String {
        format!(
            "<stamp.Edge {} -> {} in {} length={:.3} probability={:.3}>",
            self.source,
            self.target,
            self.groups.join("+"),
            self.length,
            self.probability
        )
    }
}

/// The selector names `Problem.solve` accepts.
#[pyfunction]
pub fn selectors() -> Vec<&'static str> {
    core::selector_names()
}

/// Adds this file's classes and functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyProblem>()?;
    m.add_class::<PyRun>()?;
    m.add_class::<PySolution>()?;
    m.add_class::<PyEdge>()?;
    m.add_function(pyo3::wrap_pyfunction!(selectors, m)?)?;
    m.add_function(pyo3::wrap_pyfunction!(_restore_problem, m)?)?;
    m.add_function(pyo3::wrap_pyfunction!(_restore_run, m)?)?;
    Ok(())
}
