//! `stamp solve`: run Algorithm 1 on a problem file.

use crate::error::CliError;
use crate::files::OutputFile;
use crate::trajectory_file;
use clap::Args;
use stamp_core::{Problem, RecordsMode, RunOverrides, RunReport, SelectorKind};
use std::path::{Path, PathBuf};

/// Arguments of `stamp solve`.
#[derive(Debug, Args)]
pub struct SolveArgs {
    /// The problem file (TOML, see docs/problem-format.md).
    problem: PathBuf,
    /// Task-path selector [default: the problem's, else mdp].
    #[arg(long, value_name = "NAME", value_parser = SelectorKind::parse, long_help = selector_help())]
    selector: Option<SelectorKind>,
    /// Δt: seconds of motion planning per slice (nominal with --iterations).
    #[arg(long, value_name = "S", value_parser = parse_positive)]
    dt: Option<f64>,
    /// MaxT: time limit of the run in seconds (nominal with --iterations).
    #[arg(long = "max-time", value_name = "S", value_parser = parse_positive)]
    max_time: Option<f64>,
    /// Random seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Deterministic budget: N planner iterations per slice instead of Δt of wall-clock time.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    iterations: Option<u64>,
    /// Records the selectors read: chain (each edge as planned from where the chain of plans
    /// stands; the default) or aggregate (one record per edge over all start states, the
    /// paper's letter).
    #[arg(long, value_name = "MODE", value_parser = RecordsMode::parse)]
    records: Option<RecordsMode>,
    /// Print the report as JSON; `--json=FILE` writes it to FILE instead and prints the
    /// readable summary (the `=` is required, so `--json` never takes the problem file).
    #[arg(long, value_name = "FILE", num_args = 0..=1, require_equals = true)]
    json: Option<Option<PathBuf>>,
    /// Trace the run on standard error: every proposed task path, rejected plans, the fallback
    /// (the planner's debug events; RUST_LOG=stamp_core=trace adds every edge's record). Without
    /// it, RUST_LOG selects what is traced.
    #[arg(long)]
    trace: bool,
    /// Draw the map, obstacles, task regions and the base path to this SVG file.
    #[arg(long, value_name = "OUT")]
    svg: Option<PathBuf>,
    /// Draw the same figure to this PNG file.
    #[arg(long, value_name = "OUT")]
    png: Option<PathBuf>,
    /// Write the HTML run report to this file: one self-contained page replaying the run slice
    /// by slice (map, task graph, proposals, outcomes, selector values, the solution).
    #[arg(long, value_name = "OUT")]
    report: Option<PathBuf>,
    /// Write the solution as a time-parameterised ROS JointTrajectory (.csv, .json or .yaml).
    #[arg(long, value_name = "OUT")]
    trajectory: Option<PathBuf>,
    /// MoveIt joint_limits.yaml overriding the trajectory's velocity and acceleration limits
    /// (the problem's [robot.limits], the URDF's and the defaults), joint by joint.
    #[arg(long, value_name = "FILE", requires = "trajectory")]
    limits: Option<PathBuf>,
}

impl SolveArgs {
    /// Every output file asked for, with its flag.
    fn output_files(&self) -> Vec<OutputFile> {
        let mut out = Vec::new();
        let flags = [
            ("--svg", &self.svg),
            ("--png", &self.png),
            ("--report", &self.report),
            ("--trajectory", &self.trajectory),
        ];
        for (flag, path) in flags {
            out.extend(path.as_deref().map(|p| OutputFile::new(flag, p)));
        }
        if let Some(Some(path)) = &self.json {
            out.push(OutputFile::new("--json", path));
        }
        out
    }
}

/// The long help of `--selector`, from the selector registry.
fn selector_help() -> String {
    format!(
        "Task-path selector [default: the problem's, else mdp], one of:\n{}",
        SelectorKind::descriptions()
    )
}

fn parse_positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("'{s}' is not a positive number")),
    }
}

/// Sends the library's tracing events to standard error: at debug level for `stamp_core` with
/// `--trace` (or the older `STAMP_TRACE=1`, trace level with `STAMP_TRACE_RECORDS=1`), else as
/// `RUST_LOG` says; with neither, nothing is installed and tracing costs nothing.
fn install_tracing(trace: bool) -> Result<(), CliError> {
    use tracing_subscriber::EnvFilter;
    let legacy = std::env::var_os("STAMP_TRACE").is_some();
    let filter = if trace || legacy {
        let level = if std::env::var_os("STAMP_TRACE_RECORDS").is_some() {
            "trace"
        } else {
            "debug"
        };
        EnvFilter::new(format!("stamp_core={level}"))
    } else if std::env::var_os(EnvFilter::DEFAULT_ENV).is_some() {
        EnvFilter::try_from_default_env()
            .map_err(|e| CliError::bad_input(format!("RUST_LOG: {e}")))?
    } else {
        return Ok(());
    };
    // A subscriber already installed (a test harness) keeps its place.
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .without_time()
        .with_target(false)
        .try_init();
    Ok(())
}

/// Runs `stamp solve`: checks every output before planning, plans, writes the outputs, prints
/// the result, and only then reports an output that could not be written (exit 2, naming it).
pub fn run(args: SolveArgs) -> Result<(), CliError> {
    install_tracing(args.trace)?;
    let problem = Problem::load(&args.problem).map_err(CliError::bad_input)?;
    // Load warnings (a mesh replaced under `allow_missing_meshes`) go to stderr, never into
    // the result, so `--json` on stdout stays one document.
    for warning in problem.robot.warnings() {
        eprintln!("stamp: warning: {}: {warning}", args.problem.display());
    }
    for out in args.output_files() {
        out.check()?;
    }
    let limits = match &args.trajectory {
        Some(path) => {
            trajectory_file::check_format(path)?;
            Some(trajectory_file::limits(&problem, args.limits.as_deref())?)
        }
        None => None,
    };
    let overrides = RunOverrides {
        selector: args.selector,
        dt: args.dt,
        max_time: args.max_time,
        seed: args.seed,
        iterations: args.iterations,
        records: args.records,
        record_slices: args.report.is_some(),
        value_iteration_pct: false,
    };
    let report = stamp_core::solve(&problem, &overrides)
        .map_err(|e| CliError::Internal(format!("{}: {e}", args.problem.display())))?;
    let json = || {
        report.to_json().map_err(|e| {
            CliError::Internal(format!("{}: the JSON report: {e}", args.problem.display()))
        })
    };
    let mut failures = Vec::new();
    if args.svg.is_some() || args.png.is_some() {
        failures.extend(draw(&problem, &report, &args).err());
    }
    if let Some(path) = &args.report {
        failures.extend(write_report(&problem, &report, path).err());
    }
    if let (Some(path), Some(limits)) = (&args.trajectory, &limits) {
        failures.extend(write_trajectory(&problem, &report, limits, path).err());
    }
    // The JSON goes to its file; if that fails, to stdout, so the result is not lost.
    let text = match &args.json {
        Some(None) => json()?,
        Some(Some(path)) => {
            let json = json()?;
            match OutputFile::new("--json", path).write(json.as_bytes()) {
                Ok(()) => readable(&problem, &report),
                Err(e) => {
                    failures.push(e);
                    json
                }
            }
        }
        None => readable(&problem, &report),
    };
    crate::output::write_stdout(&text)?;
    if let Some(first) = failures.into_iter().next() {
        return Err(first);
    }
    match report.solution {
        Some(_) => Ok(()),
        None => Err(CliError::NoResult(format!(
            "{}: no solution within MaxT ({} slices planned)",
            args.problem.display(),
            report.metrics.slices
        ))),
    }
}

/// Writes the map figure of the run to the SVG and PNG files asked for.
fn draw(problem: &Problem, report: &RunReport, args: &SolveArgs) -> Result<(), CliError> {
    let drawing_error = |e: stamp_figures::FigureError| {
        CliError::Internal(format!("drawing the figure of {}: {e}", problem.name))
    };
    let env = stamp_figures::Environment::from_problem(problem).map_err(drawing_error)?;
    let shown = stamp_figures::ShownRun::from_report(report, report.selector.name());
    let runs: Vec<_> = match (shown, &report.solution) {
        (Some(run), Some(solution)) => vec![stamp_figures::ShownRun {
            top_views: stamp_figures::top_views(problem, solution).map_err(drawing_error)?,
            ..run
        }],
        _ => Vec::new(),
    };
    let figure = stamp_figures::map_figure(&env, &problem.name, &runs).map_err(drawing_error)?;
    if let Some(path) = &args.svg {
        OutputFile::new("--svg", path).write(figure.svg().as_bytes())?;
    }
    if let Some(path) = &args.png {
        let bytes = figure
            .to_png(stamp_figures::PNG_SCALE)
            .map_err(drawing_error)?;
        OutputFile::new("--png", path).write(&bytes)?;
    }
    Ok(())
}

/// Writes the HTML run report to `path`.
fn write_report(problem: &Problem, report: &RunReport, path: &Path) -> Result<(), CliError> {
    let html = stamp_figures::run_report(problem, report).map_err(|e| {
        CliError::Internal(format!("building the run report of {}: {e}", problem.name))
    })?;
    OutputFile::new("--report", path).write(html.as_bytes())
}

/// Writes the solution's trajectory to `path`; without a solution there is none to write.
fn write_trajectory(
    problem: &Problem,
    report: &RunReport,
    limits: &trajectory::Limits,
    path: &Path,
) -> Result<(), CliError> {
    let Some(solution) = &report.solution else {
        eprintln!(
            "stamp: --trajectory {}: not written: no solution",
            path.display()
        );
        return Ok(());
    };
    let plans = trajectory_file::timed_plans(problem, solution, limits)?;
    let mut joined = trajectory_file::joined(&plans)?;
    // A fixed base's coordinates only place the robot: its controller does not know them.
    if !problem.robot.base().mobile {
        let base = &problem.robot.variables()[..pr2_model::BASE_DOF];
        joined.retain_joints(|name| base.iter().all(|v| v.name != name));
    }
    OutputFile::new("--trajectory", path).write(&trajectory_file::encode(&joined, path)?)
}

fn readable(problem: &Problem, report: &RunReport) -> String {
    use std::fmt::Write;
    // Writing to a String cannot fail.
    let mut out = String::new();
    let _ = writeln!(
        out,
        "problem   {} ({})",
        problem.name,
        problem.path.display()
    );
    let _ = writeln!(out, "selector  {}   seed {}", report.selector, report.seed);
    match &report.solution {
        Some(solution) => {
            let _ = writeln!(out, "task path {}", solution.task_path().join(" → "));
            for edge in &solution.edges {
                let _ = writeln!(
                    out,
                    "  {:>8} → {:<8} space {:<26} {:>4} states  length {:>7.3} {:<5}  prob {:.3}",
                    edge.from,
                    edge.to,
                    edge.space.join("+"),
                    edge.states.len(),
                    edge.length,
                    length_unit(problem, &edge.moved_joints),
                    edge.probability
                );
            }
        }
        None => match report.explanation() {
            Some(explanation) => {
                let _ = write!(out, "{explanation}");
                if !out.ends_with('\n') {
                    out.push('\n');
                }
            }
            None => out.push_str("no solution\n"),
        },
    }
    let m = &report.metrics;
    // Units: a solution's length adds each plan's length in its own space's metric (metres of
    // base travel and prismatic joints, radians of revolute joints and of the base's heading,
    // weighted), so it is "m+rad"; prob is the length-weighted mean of the plans' probabilities.
    let _ = writeln!(
        out,
        "time {:.3} s   mem {:.3} MB   pct {:.3} ms   length {}   prob {}",
        m.time,
        m.mem,
        m.pct,
        m.length.map_or("-".into(), |l| format!("{l:.3} m+rad")),
        m.prob
            .map_or("-".into(), |p| format!("{p:.3} (length-weighted)")),
    );
    let _ = writeln!(
        out,
        "slices {}   edges tried {}   plans found {}   selections {}",
        m.slices, m.edges_tried, m.plans_found, m.selections
    );
    if m.fallback {
        out.push_str("no proposal accepted by MaxT: the best complete chain of plans found\n");
    }
    out
}

/// The unit of a plan's length from the kinds of joints it moves: metres for the base's
/// position and prismatic joints, radians for revolute and continuous joints and the base's
/// heading (the base's metric adds both).
fn length_unit(problem: &Problem, moved: &[String]) -> &'static str {
    use pr2_model::JointKind;
    let (mut metres, mut radians) = (false, false);
    for v in problem.robot.variables() {
        if !moved.contains(&v.name) {
            continue;
        }
        match v.kind {
            JointKind::Prismatic => metres = true,
            JointKind::Planar if !v.wraps => metres = true,
            JointKind::Revolute | JointKind::Continuous | JointKind::Planar => radians = true,
            JointKind::Fixed => {}
        }
    }
    match (metres, radians) {
        (true, true) => "m+rad",
        (true, false) => "m",
        _ => "rad",
    }
}
