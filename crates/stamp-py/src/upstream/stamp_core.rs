//! Every call into `stamp-core`: loading problems, running Algorithm 1, the selector names, and
//! the report's plain-data form (for pickling). The Python classes use only this module.

use std::path::{Path, PathBuf};
use std::sync::Arc;

pub use stamp_core::{Problem, RunReport};

/// What went wrong loading a problem: the message the CLI prints, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct ProblemFailure {
    /// The whole message, `FILE:LINE: ...` as `stamp solve` prints it (without `stamp: `).
    pub message: String,
    /// The file named in the message.
    pub path: String,
    /// 1-based line, `None` when the error has no position (unreadable file, missing key).
    pub line: Option<usize>,
}

impl From<stamp_core::ProblemError> for ProblemFailure {
    fn from(error: stamp_core::ProblemError) -> Self {
        use stamp_core::ProblemError as E;
        let (path, line) = match &error {
            E::Io { path, .. } | E::TooLarge { path, .. } => (path.clone(), 0),
            E::Syntax { path, line, .. } | E::Invalid { path, line, .. } => (path.clone(), *line),
        };
        Self {
            message: error.to_string(),
            path,
            line: (line > 0).then_some(line),
        }
    }
}

/// The name problems from text carry in messages when no base directory is given.
pub const TEXT_NAME: &str = "<memory>";

/// Reads and resolves a problem file.
pub fn load_problem(path: &Path) -> Result<Problem, ProblemFailure> {
    Ok(Problem::load(path)?)
}

/// Resolves a problem from TOML text, relative paths taken from `base_dir` (else the working
/// directory).
///
/// stamp-core anchors relative paths at the parent of the name it is given, so the text is named
/// `base_dir/<memory>`; a constructor taking the name and the base directory apart would let
/// messages say `<memory>:LINE` in both cases.
pub fn problem_from_toml(text: &str, base_dir: Option<&Path>) -> Result<Problem, ProblemFailure> {
    let name = match base_dir {
        Some(dir) => dir.join(TEXT_NAME),
        None => PathBuf::from(TEXT_NAME),
    };
    Ok(Problem::from_toml_str(text, &name)?)
}

/// What the Python class shows of a problem, read once.
#[derive(Debug, Clone, PartialEq)]
pub struct ProblemInfo {
    /// Short name.
    pub name: String,
    /// What it models.
    pub description: String,
    /// The file it came from (or the name text was given).
    pub path: PathBuf,
    /// The robot's initial full state.
    pub initial_state: Vec<f64>,
    /// The full state's coordinate names.
    pub joint_names: Vec<String>,
    /// The file's selector.
    pub selector: &'static str,
    /// The file's seed.
    pub seed: u64,
}

/// What the Python class shows of a problem.
pub fn problem_info(problem: &Problem) -> ProblemInfo {
    ProblemInfo {
        name: problem.name.clone(),
        description: problem.description.clone(),
        path: problem.path.clone(),
        initial_state: problem.initial_state.clone(),
        joint_names: problem
            .robot
            .variables()
            .iter()
            .map(|v| v.name.clone())
            .collect(),
        selector: problem.parameters.selector.name(),
        seed: problem.parameters.seed,
    }
}

/// The selector names, in stamp-core's order (the default, `mdp`, among them).
pub fn selector_names() -> Vec<&'static str> {
    stamp_core::SelectorKind::ALL
        .iter()
        .map(|kind| kind.name())
        .collect()
}

/// One run's settings; `None` keeps the problem file's value.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SolveRequest {
    /// Selector name.
    pub selector: Option<String>,
    /// Random seed.
    pub seed: Option<u64>,
    /// Deterministic budget: planner iterations per slice.
    pub iterations: Option<u64>,
    /// Δt, seconds.
    pub dt: Option<f64>,
    /// MaxT, seconds.
    pub max_time: Option<f64>,
}

/// Checks a request as `stamp solve` checks its flags, with the same messages (naming the
/// Python argument instead of the flag).
fn overrides(request: &SolveRequest) -> Result<stamp_core::RunOverrides, String> {
    let positive = |name: &str, value: Option<f64>| match value {
        Some(v) if !(v.is_finite() && v > 0.0) => {
            Err(format!("{name}: '{v}' is not a positive number"))
        }
        _ => Ok(value),
    };
    if request.iterations == Some(0) {
        return Err("iterations: 0 is not in 1..".to_string());
    }
    let selector = match &request.selector {
        Some(name) => Some(stamp_core::SelectorKind::parse(name)?),
        None => None,
    };
    Ok(stamp_core::RunOverrides {
        selector,
        dt: positive("dt", request.dt)?,
        max_time: positive("max_time", request.max_time)?,
        seed: request.seed,
        iterations: request.iterations,
        records: None,
        record_slices: false,
        value_iteration_pct: false,
    })
}

/// Why [`solve`] failed.
#[derive(Debug, Clone, PartialEq)]
pub enum SolveFailure {
    /// The request is unusable (the CLI's exit status 2).
    BadRequest(String),
    /// The run could not be carried out (the CLI's internal error, exit status 1).
    Run(String),
}

/// Checks the request, then runs Algorithm 1 once. Never touches Python: callers release the GIL.
pub fn solve(problem: &Problem, request: &SolveRequest) -> Result<RunReport, SolveFailure> {
    let overrides = overrides(request).map_err(SolveFailure::BadRequest)?;
    stamp_core::solve(problem, &overrides)
        .map_err(|e| SolveFailure::Run(format!("{}: {e}", problem.path.display())))
}

/// The robot of a problem, shared.
pub fn problem_robot(problem: &Problem) -> Arc<pr2_model::RobotModel> {
    Arc::clone(&problem.robot)
}

/// Whether a full state is within limits, clear of the problem's world and of self-collision:
/// the planner's own validity test.
pub fn robot_valid(problem: &Problem, state: &[f64]) -> bool {
    problem.robot.is_state_valid(state, &problem.scene)
}

/// The solution's chance of success: the product of its plans' probabilities, and the same with
/// the priors m(e) (`None` without a solution).
pub fn success_probabilities(report: &RunReport) -> (Option<f64>, Option<f64>) {
    let m = &report.metrics;
    (m.success_probability, m.success_probability_with_priors)
}

/// `(selector, seed, solved, slices)` of a report.
pub fn report_summary(report: &RunReport) -> (&'static str, u64, bool, u64) {
    (
        report.selector.name(),
        report.seed,
        report.solution.is_some(),
        report.metrics.slices,
    )
}

/// The solution as plain data with its task path (root first), if the run found one.
pub fn solution_parts(report: &RunReport) -> Option<(SolutionState, Vec<String>)> {
    let solution = report.solution.as_ref()?;
    let task_path = solution
        .task_path()
        .into_iter()
        .map(str::to_owned)
        .collect();
    Some((report_state(report).3?, task_path))
}

/// The report as `stamp solve --json` prints it (pretty JSON with a trailing newline).
pub fn report_json(report: &RunReport) -> Result<String, String> {
    report.to_json().map_err(|e| e.to_string())
}

/// The report's metrics as JSON, keyed exactly as in `stamp solve --json`.
pub fn metrics_json(report: &RunReport) -> serde_json::Value {
    serde_json::to_value(&report.metrics).unwrap_or(serde_json::Value::Null)
}

/// One solution edge as plain data: `(from, to, space, moved_joints, states, probability, length)`.
pub type EdgeState = (
    String,
    String,
    Vec<String>,
    Vec<String>,
    Vec<Vec<f64>>,
    f64,
    f64,
);
/// A solution as plain data: `(joint_names, initial_state, edges)`.
pub type SolutionState = (Vec<String>, Vec<f64>, Vec<EdgeState>);
/// Metrics as plain data, in the order of [`stamp_core::Metrics`]'s fields.
pub type MetricsState = (
    f64,
    f64,
    f64,
    Option<f64>,
    Option<f64>,
    Option<f64>,
    Option<f64>,
    u64,
    bool,
    u64,
    u64,
    u64,
);
/// The metrics after the first twelve, as plain data: `(prob_with_priors, reroutes,
/// pct_value_iteration)`.
pub type MoreMetricsState = (Option<f64>, u64, Option<f64>);
/// A report as plain data: `(selector name, seed, metrics, solution, more metrics)`. Python's
/// pickle keeps every float exactly, which a JSON round trip through serde_json would not
/// promise.
pub type ReportState = (
    String,
    u64,
    MetricsState,
    Option<SolutionState>,
    MoreMetricsState,
);

/// A report as plain data.
pub fn report_state(report: &RunReport) -> ReportState {
    let m = &report.metrics;
    let metrics = (
        m.time,
        m.mem,
        m.pct,
        m.length,
        m.prob,
        m.success_probability,
        m.success_probability_with_priors,
        m.slices,
        m.fallback,
        m.edges_tried,
        m.plans_found,
        m.selections,
    );
    let solution = report.solution.as_ref().map(|s| {
        let edges = s
            .edges
            .iter()
            .map(|e| {
                (
                    e.from.clone(),
                    e.to.clone(),
                    e.space.clone(),
                    e.moved_joints.clone(),
                    e.states.clone(),
                    e.probability,
                    e.length,
                )
            })
            .collect();
        (s.joint_names.clone(), s.initial_state.clone(), edges)
    });
    (
        report.selector.name().to_string(),
        report.seed,
        metrics,
        solution,
        (m.prob_with_priors, m.reroutes, m.pct_value_iteration),
    )
}

/// The report [`report_state`] was made from.
pub fn report_from_state(state: ReportState) -> Result<RunReport, String> {
    let (selector, seed, m, solution, more) = state;
    let metrics = stamp_core::Metrics {
        time: m.0,
        mem: m.1,
        pct: m.2,
        length: m.3,
        prob: m.4,
        success_probability: m.5,
        success_probability_with_priors: m.6,
        slices: m.7,
        fallback: m.8,
        edges_tried: m.9,
        plans_found: m.10,
        selections: m.11,
        prob_with_priors: more.0,
        reroutes: more.1,
        pct_value_iteration: more.2,
    };
    let solution = solution.map(|(joint_names, initial_state, edges)| stamp_core::Solution {
        joint_names,
        initial_state,
        edges: edges
            .into_iter()
            .map(|e| stamp_core::SolutionEdge {
                from: e.0,
                to: e.1,
                space: e.2,
                moved_joints: e.3,
                states: e.4,
                probability: e.5,
                length: e.6,
            })
            .collect(),
    });
    Ok(RunReport {
        selector: stamp_core::SelectorKind::parse(&selector)?,
        seed,
        metrics,
        solution,
        slices: Vec::new(),
        activity: Default::default(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixture(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures")
            .join(name)
    }

    #[test]
    fn a_bad_line_is_reported_with_its_line() {
        let text = "format = 1\n[world]\nbounds = \"nope\"\n";
        let failure = problem_from_toml(text, None).unwrap_err();
        assert_eq!(failure.path, TEXT_NAME);
        assert_eq!(failure.line, Some(3), "{failure:?}");
        assert!(failure.message.starts_with("<memory>:3: "), "{failure:?}");
    }

    #[test]
    fn a_missing_file_has_no_line() {
        let failure = load_problem(Path::new("/nonexistent/problem.toml")).unwrap_err();
        assert_eq!(failure.line, None);
        assert!(failure.message.contains("cannot read"), "{failure:?}");
    }

    #[test]
    fn requests_are_checked_like_the_command_line_flags() {
        let problem = load_problem(&fixture("tests/minimal.toml")).unwrap();
        let bad = |request: SolveRequest| match solve(&problem, &request) {
            Err(SolveFailure::BadRequest(message)) => message,
            other => panic!("{other:?}"),
        };
        let unknown = bad(SolveRequest {
            selector: Some("astar".into()),
            ..SolveRequest::default()
        });
        assert!(unknown.contains("unknown selector 'astar'"), "{unknown}");
        for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let message = bad(SolveRequest {
                dt: Some(dt),
                ..SolveRequest::default()
            });
            assert!(message.starts_with("dt: "), "{message}");
        }
        assert!(
            bad(SolveRequest {
                iterations: Some(0),
                ..SolveRequest::default()
            })
            .starts_with("iterations")
        );
    }

    #[test]
    fn a_report_survives_its_plain_data_form_bit_for_bit() {
        let problem = load_problem(&fixture("tests/minimal.toml")).unwrap();
        let request = SolveRequest {
            seed: Some(3),
            iterations: Some(1000),
            ..SolveRequest::default()
        };
        let report = solve(&problem, &request).unwrap();
        assert!(report.solution.is_some());
        let back = report_from_state(report_state(&report)).unwrap();
        // The per-edge tallies behind the explanation stay with the run that made them.
        let travelling = RunReport {
            activity: Default::default(),
            ..report.clone()
        };
        assert_eq!(back, travelling);
    }
}
