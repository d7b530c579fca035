//! `stamp solve`: run Algorithm 1 on a problem file.

use crate::error::CliError;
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
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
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

/// Runs `stamp solve`.
pub fn run(args: SolveArgs) -> Result<(), CliError> {
    install_tracing(args.trace)?;
    let problem = Problem::load(&args.problem).map_err(CliError::bad_input)?;
    for out in args.svg.iter().chain(&args.png) {
        if out.is_dir() {
            return Err(CliError::bad_input(format!(
                "{}: is a directory",
                out.display()
            )));
        }
    }
    let overrides = RunOverrides {
        selector: args.selector,
        dt: args.dt,
        max_time: args.max_time,
        seed: args.seed,
        iterations: args.iterations,
        records: args.records,
        ..RunOverrides::default()
    };
    let report = stamp_core::solve(&problem, &overrides)
        .map_err(|e| CliError::Internal(format!("{}: {e}", args.problem.display())))?;
    if args.svg.is_some() || args.png.is_some() {
        draw(&problem, &report, args.svg.as_deref(), args.png.as_deref())?;
    }
    let text = if args.json {
        let mut json = serde_json::to_string_pretty(&report).expect("reports serialise");
        json.push('\n');
        json
    } else {
        readable(&problem, &report)
    };
    crate::output::write_stdout(&text)?;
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
fn draw(
    problem: &Problem,
    report: &RunReport,
    svg: Option<&Path>,
    png: Option<&Path>,
) -> Result<(), CliError> {
    let drawing_error = |e: stamp_figures::FigureError| {
        CliError::Internal(format!("drawing the figure of {}: {e}", problem.name))
    };
    let env = stamp_figures::Environment::from_problem(problem).map_err(drawing_error)?;
    let runs: Vec<_> = stamp_figures::ShownRun::from_report(report, report.selector.name())
        .into_iter()
        .collect();
    let figure = stamp_figures::map_figure(&env, &problem.name, &runs).map_err(drawing_error)?;
    let write = |path: &Path, bytes: &[u8]| {
        std::fs::write(path, bytes)
            .map_err(|e| CliError::bad_input(format!("{}: cannot write: {e}", path.display())))
    };
    if let Some(path) = svg {
        write(path, figure.svg().as_bytes())?;
    }
    if let Some(path) = png {
        let bytes = figure
            .to_png(stamp_figures::PNG_SCALE)
            .map_err(drawing_error)?;
        write(path, &bytes)?;
    }
    Ok(())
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
                    "  {:>8} → {:<8} space {:<26} {:>4} states  length {:>7.3}  prob {:.3}",
                    edge.from,
                    edge.to,
                    edge.space.join("+"),
                    edge.states.len(),
                    edge.length,
                    edge.probability
                );
            }
        }
        None => out.push_str("no solution\n"),
    }
    let m = &report.metrics;
    let _ = writeln!(
        out,
        "time {:.3} s   mem {:.3} MB   pct {:.3} ms   length {}   prob {}",
        m.time,
        m.mem,
        m.pct,
        m.length.map_or("-".into(), |l| format!("{l:.3}")),
        m.prob.map_or("-".into(), |p| format!("{p:.3}")),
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
