//! `cargo xtask sweep` and `cargo xtask merge`: Algorithm 1 on many problems at once.
//!
//! A sweep runs every problem × selector × run (run r with seed r + 1) on a rayon pool and
//! writes, into its output directory, `runs.csv` (every run), `sweep.json` (the settings, the
//! shard, the failed runs), `summary.csv`, `summary.md` and `prob-diff.svg`. `--shard I/N`
//! runs a deterministic share of the work list ([`shard`]); `merge` joins the shards' outputs
//! into exactly what the unsharded sweep writes ([`mod@merge`]). The statistics are in [`summary`];
//! the user-facing description is `docs/sweeps.md`.

mod execute;
mod histogram;
mod inputs;
mod manifest;
mod merge;
mod report;
mod rows;
mod shard;
mod summary;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use clap::Args;
use rayon::prelude::*;
use stamp_core::problem::BudgetMode;
use stamp_core::{Problem, RecordsMode, RunOverrides, RunReport, SelectorKind};

use self::inputs::ProblemFile;
use self::manifest::{FORMAT, Manifest, ProblemEntry, RunFailure, Settings, SliceBudget};
use self::rows::RunRow;
use self::shard::{JobKey, Shard, parse_shard, share};
use crate::atomic::{Journal, Staged};
use crate::ompl_log::{Experiment, Host, LogRun, experiment_name, stage_logs};
use crate::reports::{DEFAULT_REPORT_RUNS, REPORT_RUNS_HELP, ReportRuns, Reports};

pub(crate) use self::execute::in_pool;
pub(crate) use self::manifest::fingerprint;

/// The journal of finished runs in the output directory: one `runs.csv` line per run, after
/// the fingerprint of the sweep's settings and shard.
pub const JOURNAL: &str = "runs.journal";

/// Runs per problem and selector unless `--runs` is given.
pub const DEFAULT_RUNS: u32 = 10;

/// Options of `cargo xtask sweep`.
#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    /// Problem files (.toml), directories of them, or directories of DIR/problem.toml fixtures.
    #[arg(required = true, value_name = "DIR_OR_FILE")]
    pub inputs: Vec<PathBuf>,
    /// Task-path selector (repeatable) [default: every selector].
    #[arg(long = "selector", value_name = "NAME", value_parser = SelectorKind::parse,
          long_help = format!("Task-path selector (repeatable) [default: every selector], one of:\n{}",
                              SelectorKind::descriptions()))]
    pub selectors: Vec<SelectorKind>,
    /// Runs per problem and selector; run r uses seed r + 1 [default: 10].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub runs: Option<u32>,
    /// Deterministic budget: N planner iterations per slice (Δt from each problem, nominal).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..), conflicts_with = "dt")]
    pub iterations: Option<u64>,
    /// Wall-clock slices of S seconds [default: each problem's own budget and Δt].
    #[arg(long, value_name = "S", value_parser = parse_seconds)]
    pub dt: Option<f64>,
    /// MaxT: the time limit of each run, seconds [default: each problem's].
    #[arg(long, value_name = "S", value_parser = parse_seconds)]
    pub max_time: Option<f64>,
    /// Records the selectors read: chain or aggregate (the paper's letter) [default: each
    /// problem's].
    #[arg(long, value_name = "MODE", value_parser = RecordsMode::parse)]
    pub records: Option<RecordsMode>,
    /// Worker threads [default: the number of cores].
    #[arg(long, value_name = "J", value_parser = clap::value_parser!(u64).range(1..))]
    pub jobs: Option<u64>,
    /// Run only shard I of N of the work list (1 ≤ I ≤ N); join shards with `merge`.
    #[arg(long, value_name = "I/N", value_parser = parse_shard)]
    pub shard: Option<Shard>,
    /// Also write the per problem × selector means as JSON to FILE.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Exit with status 1 unless every finished run found a solution (for CI gates).
    #[arg(long)]
    pub require_solved: bool,
    /// Output directory, created if absent [default: WORKSPACE/target/sweep].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Keep the runs an interrupted sweep into the same --out finished (its journal) with the
    /// same settings and shard, and run only the others.
    #[arg(long)]
    pub resume: bool,
    /// Also write OMPL benchmark logs into DIR: one per problem, one planner per selector.
    #[arg(long, value_name = "DIR")]
    pub ompl_log: Option<PathBuf>,
    /// Also write the HTML run report of the runs --report-runs chooses into DIR, one
    /// `<problem>-<selector>-dt<dt>-seed<seed>.html` each, as each run ends (not with
    /// --resume: a journal keeps a run's numbers, not its log).
    #[arg(long, value_name = "DIR", conflicts_with = "resume")]
    pub reports: Option<PathBuf>,
    /// Which runs --reports writes: failed, first, all, comma-separated [default: failed,first].
    #[arg(long, value_name = "SPEC", requires = "reports", default_value = DEFAULT_REPORT_RUNS,
          hide_default_value = true, value_parser = ReportRuns::parse, long_help = REPORT_RUNS_HELP)]
    pub report_runs: ReportRuns,
}

/// Options of `cargo xtask merge`.
#[derive(Debug, Clone, Args)]
pub struct MergeArgs {
    /// Output directories of the shards (each with sweep.json and runs.csv).
    #[arg(required = true, value_name = "OUT")]
    pub inputs: Vec<PathBuf>,
    /// Output directory, created if absent [default: WORKSPACE/target/sweep].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Also write the per problem × selector means as JSON to FILE.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

fn parse_seconds(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 => Ok(s),
        _ => Err(format!("{text:?} must be a positive number of seconds")),
    }
}

/// Why a sweep or merge failed.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The command line asks for something impossible.
    #[error("{0}")]
    Usage(String),
    /// A problem file could not be loaded (the message names the file and line).
    #[error("{0}")]
    Problem(String),
    /// Merge inputs that are unreadable or do not fit together.
    #[error("{0}")]
    Input(String),
    /// An output could not be written.
    #[error("cannot write {path}: {source}", path = path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The system's reason.
        source: std::io::Error,
    },
    /// An output could not be serialised.
    #[error("JSON output: {0}")]
    Json(#[from] serde_json::Error),
    /// `--require-solved` and some runs found no solution (their outputs are written).
    #[error("{unsolved} of {runs} runs found no solution")]
    Unsolved {
        /// Runs without a solution.
        unsolved: usize,
        /// Finished runs.
        runs: usize,
    },
    /// Some runs ended in an error; the outputs hold the others.
    #[error("{} failed; the first: {}", plural(failures.len(), "run"), failures.first().map_or_else(String::new, describe_failure))]
    Runs {
        /// The failed runs, in work-list order.
        failures: Vec<RunFailure>,
    },
}

impl SweepError {
    /// 2 for bad input, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            SweepError::Usage(_) | SweepError::Problem(_) | SweepError::Input(_) => 2,
            _ => 1,
        }
    }
}

fn plural(n: usize, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}

fn describe_failure(f: &RunFailure) -> String {
    format!(
        "problem {}, selector {}, seed {}: {}",
        f.problem, f.selector, f.seed, f.message
    )
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// `--out`, or `WORKSPACE/target/sweep`; an existing non-directory is refused.
fn out_dir(out: Option<&PathBuf>) -> Result<PathBuf, SweepError> {
    let out = out
        .cloned()
        .unwrap_or_else(|| crate::cli::workspace_root().join("target").join("sweep"));
    if out.exists() && !out.is_dir() {
        return Err(SweepError::Usage(format!(
            "--out {} exists and is not a directory",
            out.display()
        )));
    }
    Ok(out)
}

/// Refuses a `--json` path that cannot be written, before any run starts; its directory must
/// exist, or be the output directory (which is created).
fn check_json(json: Option<&PathBuf>, out: &Path) -> Result<(), SweepError> {
    let Some(json) = json else { return Ok(()) };
    if json.is_dir() {
        return Err(SweepError::Usage(format!(
            "--json {} is a directory, not a file",
            json.display()
        )));
    }
    let parent = json.parent().filter(|p| !p.as_os_str().is_empty());
    match parent.filter(|p| !p.is_dir() && *p != out) {
        Some(parent) => Err(SweepError::Usage(format!(
            "--json {}: directory {} does not exist",
            json.display(),
            parent.display()
        ))),
        None => Ok(()),
    }
}

/// A sweep with its defaults applied and its problem files read (not yet parsed).
#[derive(Debug)]
struct Plan {
    /// Problem files, sorted by name, with their text.
    files: Vec<(ProblemFile, String)>,
    manifest: Manifest,
    threads: usize,
    out: PathBuf,
    json: Option<PathBuf>,
    reports: Option<Reports>,
}

fn budget(args: &SweepArgs) -> SliceBudget {
    match (args.iterations, args.dt) {
        (Some(iterations), _) => SliceBudget::Iterations { iterations },
        (None, Some(dt)) => SliceBudget::WallClock { dt },
        (None, None) => SliceBudget::Problem,
    }
}

fn resolve(args: &SweepArgs, cores: usize) -> Result<Plan, SweepError> {
    let found = inputs::discover(&args.inputs).map_err(SweepError::Usage)?;
    let mut files = Vec::with_capacity(found.len());
    for file in found {
        let text = std::fs::read_to_string(&file.path).map_err(|e| {
            SweepError::Problem(format!("{}: cannot read: {e}", file.path.display()))
        })?;
        files.push((file, text));
    }
    // A canonical order (that of `SelectorKind::ALL`) keeps the work list, and so every
    // shard's share, independent of how the options were written.
    let selectors: Vec<SelectorKind> = SelectorKind::ALL
        .into_iter()
        .filter(|s| args.selectors.is_empty() || args.selectors.contains(s))
        .collect();
    let settings = Settings {
        problems: files
            .iter()
            .map(|(f, text)| ProblemEntry {
                name: f.name.clone(),
                path: f.path.display().to_string(),
                fingerprint: manifest::fingerprint(text.as_bytes()),
            })
            .collect(),
        selectors,
        runs: args.runs.unwrap_or(DEFAULT_RUNS),
        budget: budget(args),
        max_time: args.max_time,
        records: args.records,
    };
    let out = out_dir(args.out.as_ref())?;
    check_json(args.json.as_ref(), &out)?;
    Ok(Plan {
        files,
        manifest: Manifest {
            format: FORMAT,
            settings,
            shard: args.shard,
            failures: Vec::new(),
        },
        threads: args
            .jobs
            .map_or(cores.max(1), |j| usize::try_from(j).unwrap_or(usize::MAX)),
        out,
        json: args.json.clone(),
        reports: Reports::new(args.reports.as_deref(), args.report_runs)
            .map_err(SweepError::Usage)?,
    })
}

/// Resolves every problem once, in parallel; the first failure in name order is reported.
fn load_problems(plan: &Plan) -> Result<HashMap<String, Arc<Problem>>, SweepError> {
    let wall_clock = matches!(plan.manifest.settings.budget, SliceBudget::WallClock { .. });
    let loaded: Vec<Result<Problem, String>> = plan
        .files
        .par_iter()
        .map(|(file, text)| {
            let mut problem =
                Problem::from_toml_str(text, &file.path).map_err(|e| e.to_string())?;
            if wall_clock {
                // `--dt` means wall-clock slices even for a problem that asks for iterations.
                problem.parameters.budget = BudgetMode::WallClock;
            }
            Ok(problem)
        })
        .collect();
    plan.files
        .iter()
        .zip(loaded)
        .map(|((file, _), problem)| {
            problem
                .map(|p| (file.name.clone(), Arc::new(p)))
                .map_err(SweepError::Problem)
        })
        .collect()
}

/// The overrides of one run; fields stamp-core may add keep their defaults.
#[allow(clippy::needless_update)] // reason: today every field is set; new ones must default.
fn overrides(settings: &Settings, job: &JobKey<'_>, record_slices: bool) -> RunOverrides {
    let (iterations, dt) = match settings.budget {
        SliceBudget::Problem => (None, None),
        SliceBudget::Iterations { iterations } => (Some(iterations), None),
        SliceBudget::WallClock { dt } => (None, Some(dt)),
    };
    RunOverrides {
        selector: Some(job.selector),
        seed: Some(job.seed()),
        iterations,
        dt,
        max_time: settings.max_time,
        records: settings.records,
        record_slices,
        ..Default::default()
    }
}

/// Runs this shard's jobs but those in `done`, calling `finished` with each row as its run
/// ends; returns the rows (those of `done` first) and the failures, in work-list order.
fn run_plan(
    plan: &Plan,
    solve: &(dyn Fn(&JobKey<'_>) -> Result<RunReport, String> + Sync),
    done: Vec<RunRow>,
    finished: &(dyn Fn(&RunRow) -> Result<(), String> + Sync),
) -> (Vec<RunRow>, Vec<RunFailure>) {
    let settings = &plan.manifest.settings;
    settings.with_work_list(|all| {
        let mut jobs = share(all, plan.manifest.shard);
        let before = jobs.len();
        jobs.retain(|j| !done.iter().any(|r| r.job() == *j));
        if before > jobs.len() {
            eprintln!(
                "sweep: resuming: {} of {before} runs already finished",
                before - jobs.len()
            );
        }
        let shard = plan.manifest.shard.map_or(String::new(), |s| {
            format!(", shard {s}: {} runs", jobs.len())
        });
        eprintln!(
            "sweep: {} problems × {} selectors × {} runs = {} runs{shard}, on {} threads",
            settings.problems.len(),
            settings.selectors.len(),
            settings.runs,
            all.len(),
            plan.threads
        );
        let started = std::time::Instant::now();
        let outcomes = execute::run_jobs(&jobs, solve, finished);
        let mut rows = done;
        let mut failures = Vec::new();
        for outcome in outcomes {
            match outcome {
                Ok(row) => rows.push(row),
                Err(failure) => failures.push(failure),
            }
        }
        eprintln!(
            "sweep: {} runs in {:.1} s, {} failed",
            jobs.len(),
            started.elapsed().as_secs_f64(),
            failures.len()
        );
        (rows, failures)
    })
}

/// What identifies a sweep's runs in its journal: the settings and the shard.
fn journal_key(manifest: &Manifest) -> Result<String, SweepError> {
    let text = serde_json::to_string(&(&manifest.settings, manifest.shard.map(|s| s.to_string())))?;
    Ok(fingerprint(text.as_bytes()))
}

/// Opens the journal (continued with `--resume`, emptied otherwise) and returns the rows it
/// holds for this sweep's settings, once each.
fn open_journal(
    plan: &Plan,
    resume: bool,
    key: &str,
) -> Result<(Journal, Vec<RunRow>), SweepError> {
    std::fs::create_dir_all(&plan.out).map_err(io_error(&plan.out))?;
    let path = plan.out.join(JOURNAL);
    if !resume {
        return Ok((
            Journal::open(&path, true).map_err(io_error(&path))?,
            Vec::new(),
        ));
    }
    let (journal, lines) = Journal::resume(&path).map_err(io_error(&path))?;
    let mut done: Vec<RunRow> = Vec::new();
    for line in &lines {
        let Some((ours, row)) = line.split_once(',') else {
            continue;
        };
        if ours != key {
            continue;
        }
        if let Ok(row) = rows::parse_row(row)
            && !done.iter().any(|d| d.job() == row.job())
        {
            done.push(row);
        }
    }
    Ok((journal, done))
}

/// Runs `cargo xtask sweep`.
pub fn run(args: &SweepArgs) -> Result<(), SweepError> {
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let mut plan = resolve(args, cores)?;
    let key = journal_key(&plan.manifest)?;
    let (journal, done) = open_journal(&plan, args.resume, &key)?;
    let note = |row: &RunRow| {
        journal
            .append(&format!("{key},{}", rows::to_line(row)))
            .map_err(|(path, e)| format!("cannot append to {}: {e}", path.display()))
    };
    let (rows, failures, budgets) = execute::in_pool(plan.threads, || {
        let problems = load_problems(&plan)?;
        let settings = &plan.manifest.settings;
        let budgets = problem_budgets(settings, &problems);
        let solve = |job: &JobKey<'_>| -> Result<RunReport, String> {
            let problem = problems
                .get(job.problem)
                .ok_or_else(|| format!("problem {} was not loaded", job.problem))?;
            let first = job.run == 0;
            let logs = plan.reports.as_ref().is_some_and(|r| r.runs.logs(first));
            let report = stamp_core::solve(problem, &overrides(settings, job, logs))
                .map_err(|e| e.to_string())?;
            if let Some(reports) = &plan.reports {
                let dt = budgets
                    .get(job.problem)
                    .map_or(problem.parameters.dt, |b| b.0);
                write_report(reports, job, dt, problem, &report)?;
            }
            Ok(report)
        };
        let (rows, failures) = run_plan(&plan, &solve, done, &note);
        Ok::<_, SweepError>((rows, failures, budgets))
    })?;
    plan.manifest.failures = failures;
    let (runs, unsolved) = (rows.len(), rows.iter().filter(|r| !r.solved).count());
    if let Some(dir) = &args.ompl_log {
        let experiments = ompl_experiments(&plan.manifest, &rows, &budgets);
        let mut staged = Staged::default();
        stage_logs(&mut staged, dir, &experiments, &Host::current())
            .map_err(|(path, source)| SweepError::Io { path, source })?;
        for path in staged
            .commit()
            .map_err(|(path, source)| SweepError::Io { path, source })?
        {
            println!("wrote {}", path.display());
        }
    }
    let finished = finish(&plan.out, plan.json.as_deref(), &plan.manifest, rows);
    // The outputs hold every finished run now (even when some failed): the journal is done.
    let path = plan.out.join(JOURNAL);
    journal.remove().map_err(io_error(&path))?;
    finished?;
    if args.require_solved && unsolved > 0 {
        return Err(SweepError::Unsolved { unsolved, runs });
    }
    Ok(())
}

/// Writes the HTML report of a finished run if `reports` chooses it (the first run of a
/// problem × selector is run 0), as the run ends, so a long sweep's reports appear as it goes.
fn write_report(
    reports: &Reports,
    job: &JobKey<'_>,
    dt: f64,
    problem: &Problem,
    report: &RunReport,
) -> Result<(), String> {
    if !reports.runs.wants(job.run == 0, report.solution.is_some()) {
        return Ok(());
    }
    let path = reports.path(job.problem, job.selector, dt, job.seed());
    let html = stamp_figures::run_report(problem, report)
        .map_err(|e| format!("the run report {}: {e}", path.display()))?;
    let mut staged = Staged::default();
    reports.stage(&mut staged, &path, &html)?;
    staged
        .commit()
        .map_err(|(p, e)| format!("cannot write {}: {e}", p.display()))?;
    Ok(())
}

/// Each problem's (Δt, MaxT) as its runs use them.
fn problem_budgets(
    settings: &Settings,
    problems: &HashMap<String, Arc<Problem>>,
) -> HashMap<String, (f64, f64)> {
    problems
        .iter()
        .map(|(name, p)| {
            let dt = match settings.budget {
                SliceBudget::WallClock { dt } => dt,
                _ => p.parameters.dt,
            };
            (
                name.clone(),
                (dt, settings.max_time.unwrap_or(p.parameters.max_time)),
            )
        })
        .collect()
}

/// OMPL's benchmark logs of a sweep: one experiment per problem, one planner per selector.
fn ompl_experiments(
    manifest: &Manifest,
    rows: &[RunRow],
    budgets: &HashMap<String, (f64, f64)>,
) -> Vec<Experiment> {
    let settings = &manifest.settings;
    settings
        .problems
        .iter()
        .map(|problem| {
            let (dt, time_limit) = budgets.get(&problem.name).copied().unwrap_or((0.0, 0.0));
            let planners: Vec<(String, Vec<LogRun>)> = settings
                .selectors
                .iter()
                .map(|&selector| {
                    let runs = rows
                        .iter()
                        .filter(|r| r.problem == problem.name && r.selector == selector)
                        .map(|r| LogRun {
                            time: r.time,
                            memory: r.mem,
                            solved: r.solved,
                            prob: r.prob,
                            length: r.length,
                            pct: r.pct,
                            slices: r.slices,
                        })
                        .collect();
                    (selector.name().to_string(), runs)
                })
                .collect();
            Experiment {
                name: experiment_name(&problem.name, dt),
                setup: format!(
                    "cargo xtask sweep: problem {}\nbudget: {:?}\nseeds 1 to {}",
                    problem.path, settings.budget, settings.runs
                ),
                time_limit,
                runs_per_planner: settings.runs,
                total_time: planners
                    .iter()
                    .flat_map(|(_, r)| r.iter().map(|r| r.time))
                    .sum(),
                planners,
            }
        })
        .collect()
}

/// Runs `cargo xtask merge`.
pub fn merge(args: &MergeArgs) -> Result<(), SweepError> {
    let out = out_dir(args.out.as_ref())?;
    check_json(args.json.as_ref(), &out)?;
    // Merging into one of the shards would replace its runs.csv with the merged one.
    let same = |input: &&PathBuf| {
        let canonical = |p: &Path| p.canonicalize().ok();
        canonical(&out).is_some() && canonical(input) == canonical(&out)
    };
    if let Some(input) = args.inputs.iter().find(same) {
        return Err(SweepError::Usage(format!(
            "--out {} is one of the inputs; merge into another directory",
            input.display()
        )));
    }
    let parts = args
        .inputs
        .iter()
        .map(|dir| merge::read_part(dir))
        .collect::<Result<Vec<_>, _>>()
        .map_err(SweepError::Input)?;
    let (manifest, rows) = merge::combine(&parts).map_err(SweepError::Input)?;
    eprintln!(
        "merge: {} inputs, {} runs",
        parts.len(),
        rows.len() + manifest.failures.len()
    );
    finish(&out, args.json.as_deref(), &manifest, rows)
}

/// Writes the outputs, prints the summary and what was written, then reports failed runs.
fn finish(
    out: &Path,
    json: Option<&Path>,
    manifest: &Manifest,
    rows: Vec<RunRow>,
) -> Result<(), SweepError> {
    let (markdown, written) = write_outputs(out, json, manifest, rows)?;
    println!("{markdown}");
    for path in &written {
        println!("wrote {}", path.display());
    }
    if manifest.failures.is_empty() {
        return Ok(());
    }
    for failure in &manifest.failures {
        eprintln!("failed: {}", describe_failure(failure));
    }
    Err(SweepError::Runs {
        failures: manifest.failures.clone(),
    })
}

/// Sorts `rows` into work-list order and writes every output atomically; returns the
/// markdown summary and the files written.
fn write_outputs(
    out: &Path,
    json: Option<&Path>,
    manifest: &Manifest,
    mut rows: Vec<RunRow>,
) -> Result<(String, Vec<PathBuf>), SweepError> {
    let settings = &manifest.settings;
    sort_rows(settings, &mut rows);
    let summary = summary::summarise(settings, &rows);
    let markdown = report::markdown(manifest, &summary);
    std::fs::create_dir_all(out).map_err(io_error(out))?;
    let mut staged = Staged::default();
    let files: Vec<(PathBuf, Vec<u8>)> = vec![
        (out.join("runs.csv"), rows::to_csv(&rows).into_bytes()),
        (out.join("sweep.json"), manifest.to_json()?.into_bytes()),
        (
            out.join("summary.csv"),
            report::summary_csv(&summary).into_bytes(),
        ),
        (out.join("summary.md"), markdown.clone().into_bytes()),
        (
            out.join("prob-diff.svg"),
            histogram::prob_diff_svg(&summary).into_bytes(),
        ),
    ];
    let json_file = json
        .map(|path| {
            Ok::<_, SweepError>((
                path.to_path_buf(),
                report::summary_json(&summary)?.into_bytes(),
            ))
        })
        .transpose()?;
    for (path, bytes) in files.iter().chain(json_file.iter()) {
        staged
            .write(path, bytes)
            .map_err(|(temp, source)| SweepError::Io { path: temp, source })?;
    }
    let written = staged
        .commit()
        .map_err(|(path, source)| SweepError::Io { path, source })?;
    Ok((markdown, written))
}

/// Work-list order: problems and selectors as in the settings, then runs.
fn sort_rows(settings: &Settings, rows: &mut [RunRow]) {
    let problem_rank: HashMap<&str, usize> = settings
        .problems
        .iter()
        .enumerate()
        .map(|(i, p)| (p.name.as_str(), i))
        .collect();
    rows.sort_by_key(|r| {
        (
            problem_rank
                .get(r.problem.as_str())
                .copied()
                .unwrap_or(usize::MAX),
            settings.selectors.iter().position(|&s| s == r.selector),
            r.run,
        )
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::manifest::tests::settings;
    use crate::sweep::rows::tests::row;
    use crate::testing::deterministic_columns;
    use clap::Parser;
    use stamp_core::SelectorKind::{Dijkstra, Mdp, MdpLookahead};

    #[derive(Debug, Parser)]
    struct Wrapper {
        #[command(flatten)]
        args: SweepArgs,
    }

    fn parse(args: &[&str]) -> Result<SweepArgs, clap::Error> {
        Wrapper::try_parse_from(std::iter::once("sweep").chain(args.iter().copied()))
            .map(|w| w.args)
    }

    const OUTPUTS: [&str; 5] = [
        "runs.csv",
        "sweep.json",
        "summary.csv",
        "summary.md",
        "prob-diff.svg",
    ];

    fn read(path: &Path) -> String {
        std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    }

    #[test]
    fn options_parse_and_resolve() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("b.toml"), "x").unwrap();
        std::fs::write(dir.path().join("a.toml"), "y").unwrap();
        let input = dir.path().to_str().unwrap();
        let plan = resolve(&parse(&[input]).unwrap(), 3).unwrap();
        let s = &plan.manifest.settings;
        assert_eq!(s.problem_names(), ["a", "b"]);
        assert_eq!(s.selectors, SelectorKind::ALL);
        assert_eq!(
            (s.runs, s.budget, s.max_time),
            (DEFAULT_RUNS, SliceBudget::Problem, None)
        );
        assert_eq!(s.problems[0].fingerprint, manifest::fingerprint(b"y"));
        assert_eq!((plan.threads, plan.manifest.shard), (3, None));
        assert_eq!(plan.out, crate::cli::workspace_root().join("target/sweep"));

        let args = parse(&[
            input,
            "--selector",
            "mdp-lookahead",
            "--selector",
            "dijkstra",
            "--runs",
            "4",
            "--dt",
            "0.25",
            "--max-time",
            "9",
            "--jobs",
            "5",
            "--shard",
            "2/3",
            "--out",
            input,
        ])
        .unwrap();
        let plan = resolve(&args, 1).unwrap();
        let s = &plan.manifest.settings;
        // Canonical selector order, whatever the command line's.
        assert_eq!(s.selectors, [Dijkstra, MdpLookahead]);
        assert_eq!(
            (s.runs, s.budget, s.max_time),
            (4, SliceBudget::WallClock { dt: 0.25 }, Some(9.0))
        );
        assert_eq!(plan.manifest.shard, Some(Shard { index: 2, count: 3 }));
        assert_eq!((plan.threads, plan.out.as_path()), (5, dir.path()));
        let s = resolve(&parse(&[input, "--iterations", "50"]).unwrap(), 1).unwrap();
        assert_eq!(
            s.manifest.settings.budget,
            SliceBudget::Iterations { iterations: 50 }
        );
    }

    #[test]
    fn bad_options_are_rejected() {
        for bad in [
            &[][..],
            &["p.toml", "--shard", "0/2"],
            &["p.toml", "--shard", "3/2"],
            &["p.toml", "--shard", "x"],
            &["p.toml", "--selector", "astar"],
            &["p.toml", "--runs", "0"],
            &["p.toml", "--iterations", "10", "--dt", "0.5"],
            &["p.toml", "--dt", "-1"],
            &["p.toml", "--max-time", "inf"],
            &["p.toml", "--jobs", "0"],
            &["p.toml", "--report-runs", "first"],
            &["p.toml", "--reports", "r", "--report-runs", "last"],
            &["p.toml", "--reports", "r", "--resume"],
        ] {
            let err = parse(bad).unwrap_err();
            // clap exits with status 2 for these, like our own usage errors.
            assert_eq!(err.exit_code(), 2, "{bad:?}");
        }
        let err = parse(&["p.toml", "--shard", "5/4"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("I/N"), "{err}");
        let err = parse(&["p.toml", "--selector", "astar"])
            .unwrap_err()
            .to_string();
        assert!(err.contains("expected one of dijkstra, mdp"), "{err}");
    }

    #[test]
    fn unusable_inputs_are_usage_errors() {
        let dir = tempfile::tempdir().unwrap();
        let empty = dir.path().join("empty");
        std::fs::create_dir(&empty).unwrap();
        let err = resolve(&parse(&[empty.to_str().unwrap()]).unwrap(), 1).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert!(err.to_string().contains("no *.toml problem files"), "{err}");
        let problem = dir.path().join("p.toml");
        std::fs::write(&problem, "").unwrap();
        let p = problem.to_str().unwrap();
        for (extra, expected) in [
            (["--json", dir.path().to_str().unwrap()], "is a directory"),
            (["--out", p], "is not a directory"),
        ] {
            let args = parse(&[&[p][..], &extra[..]].concat()).unwrap();
            let err = resolve(&args, 1).unwrap_err();
            assert!(err.to_string().contains(expected), "{err}");
            assert_eq!(err.exit_code(), 2);
        }
    }

    #[test]
    fn a_problem_that_fails_to_load_is_named_with_its_line() {
        let dir = tempfile::tempdir().unwrap();
        let bad = dir.path().join("broken.toml");
        std::fs::write(&bad, "format = 1\nname = [\n").unwrap();
        let args = parse(&[bad.to_str().unwrap(), "--out", dir.path().to_str().unwrap()]).unwrap();
        let err = run(&args).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        let message = err.to_string();
        assert!(message.contains("broken.toml:"), "{message}");
        assert!(!dir.path().join("runs.csv").exists());
    }

    /// Rows of a fake sweep: varied probs, some runs unsolved, one run failed.
    fn fake_sweep() -> (Manifest, Vec<RunRow>) {
        let settings = settings(
            &["alpha", "beta", "gamma"],
            &[Dijkstra, Mdp, MdpLookahead],
            4,
        );
        let mut rows = Vec::new();
        let mut failures = Vec::new();
        settings.with_work_list(|jobs| {
            for (k, job) in jobs.iter().enumerate() {
                let prob = ((k * 37) % 100) as f64 / 100.0;
                let solution = (k % 7 != 3).then_some((prob, 10.0 + k as f64 / 3.0));
                if k == 17 {
                    failures.push(RunFailure {
                        problem: job.problem.to_string(),
                        selector: job.selector,
                        run: job.run,
                        seed: job.seed(),
                        message: "planner set-up failed".into(),
                    });
                } else {
                    rows.push(row(job.problem, job.selector, job.run, solution));
                }
            }
        });
        let manifest = Manifest {
            format: FORMAT,
            settings,
            shard: None,
            failures,
        };
        (manifest, rows)
    }

    #[test]
    fn merge_of_shards_writes_what_the_unsharded_sweep_writes() {
        let dir = tempfile::tempdir().unwrap();
        let (whole, rows) = fake_sweep();
        let unsharded = dir.path().join("whole");
        write_outputs(
            &unsharded,
            Some(&unsharded.join("means.json")),
            &whole,
            rows.clone(),
        )
        .unwrap();
        for count in [1, 2, 5] {
            let mut inputs = Vec::new();
            for index in 1..=count {
                let shard = Some(Shard { index, count });
                let (mine, failures) = whole.settings.with_work_list(|jobs| {
                    let owned = share(jobs, shard);
                    let rows: Vec<RunRow> = rows
                        .iter()
                        .filter(|r| owned.contains(&r.job()))
                        .cloned()
                        .collect();
                    let failures: Vec<RunFailure> = whole
                        .failures
                        .iter()
                        .filter(|f| owned.contains(&f.job()))
                        .cloned()
                        .collect();
                    (rows, failures)
                });
                let manifest = Manifest {
                    shard,
                    failures,
                    ..whole.clone()
                };
                let out = dir.path().join(format!("n{count}/shards/{index}"));
                write_outputs(&out, None, &manifest, mine).unwrap();
                inputs.push(out);
            }
            // Order of the inputs must not matter.
            inputs.reverse();
            let merged = dir.path().join(format!("n{count}/merged"));
            let err = merge(&MergeArgs {
                inputs,
                out: Some(merged.clone()),
                json: Some(merged.join("means.json")),
            })
            .unwrap_err();
            // The failed run is reported by the merge as by the sweep.
            assert_eq!(err.exit_code(), 1, "{err}");
            assert!(
                err.to_string().contains("seed 2: planner set-up failed"),
                "{err}"
            );
            for file in OUTPUTS.iter().chain(&["means.json"]) {
                assert_eq!(
                    read(&merged.join(file)),
                    read(&unsharded.join(file)),
                    "{file} with {count} shards"
                );
            }
        }
    }

    #[test]
    fn merge_refuses_to_overwrite_an_input() {
        let dir = tempfile::tempdir().unwrap();
        let (whole, rows) = fake_sweep();
        write_outputs(dir.path(), None, &whole, rows).unwrap();
        let err = merge(&MergeArgs {
            inputs: vec![dir.path().to_path_buf()],
            out: Some(dir.path().to_path_buf()),
            json: None,
        })
        .unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert!(err.to_string().contains("is one of the inputs"), "{err}");
        let err = merge(&MergeArgs {
            inputs: vec![dir.path().join("nowhere")],
            out: Some(dir.path().join("merged")),
            json: None,
        })
        .unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert!(err.to_string().contains("sweep.json: cannot read"), "{err}");
    }

    #[test]
    fn a_failing_run_is_reported_and_the_rest_written() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("p.toml"), "").unwrap();
        let args = parse(&[
            dir.path().join("p.toml").to_str().unwrap(),
            "--selector",
            "mdp",
            "--runs",
            "3",
            "--out",
            dir.path().to_str().unwrap(),
        ])
        .unwrap();
        let mut plan = resolve(&args, 2).unwrap();
        let solve = |job: &JobKey<'_>| match job.seed() {
            2 => Err("exploded".to_string()),
            _ => Ok(crate::runner::tests::report(
                job.selector,
                Some((5.0, 0.5)),
                0.1,
                &["ROOT", "r1"],
            )),
        };
        let (rows, failures) =
            execute::in_pool(2, || run_plan(&plan, &solve, Vec::new(), &|_| Ok(())));
        assert_eq!((rows.len(), failures.len()), (2, 1));
        plan.manifest.failures = failures;
        let err = finish(&plan.out, None, &plan.manifest, rows).unwrap_err();
        assert_eq!(err.exit_code(), 1);
        assert_eq!(
            err.to_string(),
            "1 run failed; the first: problem p, selector mdp, seed 2: exploded"
        );
        assert_eq!(read(&dir.path().join("runs.csv")).lines().count(), 1 + 2);
        assert!(read(&dir.path().join("sweep.json")).contains("exploded"));
    }

    #[test]
    fn a_sweep_writes_the_reports_of_its_failed_and_first_runs() {
        let dir = tempfile::tempdir().unwrap();
        let fixtures = crate::cli::workspace_root().join("fixtures");
        let walled = fixtures.join("tests/walled-off.toml");
        let motivating = fixtures.join("motivating/problem.toml");
        let reports = dir.path().join("reports");
        let out = dir.path().join("out");
        let args = parse(&[
            walled.to_str().unwrap(),
            motivating.to_str().unwrap(),
            "--selector",
            "dijkstra",
            "--iterations",
            "300",
            "--runs",
            "2",
            "--out",
            out.to_str().unwrap(),
            "--reports",
            reports.to_str().unwrap(),
        ])
        .unwrap();
        run(&args).unwrap();
        let runs = read(&out.join("runs.csv"));
        let solved = |problem: &str, seed: u64| {
            let prefix = format!("{problem},dijkstra,{},{seed},", seed - 1);
            let line = runs.lines().find(|l| l.starts_with(&prefix)).unwrap();
            rows::parse_row(line).unwrap().solved
        };
        // Default `failed,first`: both walled-off runs (never solved) and each problem's first.
        let mut expected = vec![
            "motivating-dijkstra-dt0.5-seed1.html".to_string(),
            "walled-off-dijkstra-dt0.5-seed1.html".to_string(),
            "walled-off-dijkstra-dt0.5-seed2.html".to_string(),
        ];
        if !solved("motivating", 2) {
            expected.push("motivating-dijkstra-dt0.5-seed2.html".into());
        }
        expected.sort();
        let mut written: Vec<String> = std::fs::read_dir(&reports)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        written.sort();
        assert_eq!(written, expected);
        for name in &written {
            let html = read(&reports.join(name));
            crate::reports::tests::assert_self_contained(&html);
            assert!(html.contains("\"slices\":[{"), "{name} has its run log");
            let failed = name.starts_with("walled-off");
            assert_eq!(html.contains("<div id=\"explanation\">"), failed, "{name}");
        }
    }

    #[test]
    fn a_small_real_sweep_and_its_merged_shards_agree() {
        let dir = tempfile::tempdir().unwrap();
        let problem = crate::cli::workspace_root().join("fixtures/motivating/problem.toml");
        let problem = problem.to_str().unwrap();
        let sweep = |out: &Path, shard: Option<&str>| {
            let out = out.to_str().unwrap().to_string();
            let json = format!("{out}.json");
            let mut args = vec![
                problem,
                "--iterations",
                "1000",
                "--runs",
                "2",
                "--out",
                &out,
                "--json",
                &json,
            ];
            if let Some(shard) = shard {
                args.extend(["--shard", shard]);
            }
            run(&parse(&args).unwrap()).unwrap();
        };
        let whole = dir.path().join("whole");
        sweep(&whole, None);
        for file in OUTPUTS {
            assert!(whole.join(file).is_file(), "{file}");
        }
        let runs = read(&whole.join("runs.csv"));
        assert_eq!(runs.lines().count(), 1 + 2 * SelectorKind::ALL.len());
        assert!(
            runs.lines()
                .nth(1)
                .unwrap()
                .starts_with("motivating,dijkstra,0,1,"),
            "{runs}"
        );
        let json: serde_json::Value =
            serde_json::from_str(&read(&dir.path().join("whole.json"))).unwrap();
        let rows = json["rows"].as_array().unwrap();
        assert_eq!(rows.len(), SelectorKind::ALL.len());
        assert_eq!(
            (rows[0]["problem"].as_str(), rows[0]["runs"].as_u64()),
            (Some("motivating"), Some(2))
        );

        let shards = [dir.path().join("s1"), dir.path().join("s2")];
        sweep(&shards[0], Some("1/2"));
        sweep(&shards[1], Some("2/2"));
        let merged = dir.path().join("merged");
        merge(&MergeArgs {
            inputs: shards.to_vec(),
            out: Some(merged.clone()),
            json: None,
        })
        .unwrap();
        assert_eq!(
            deterministic_columns(&read(&merged.join("runs.csv"))),
            deterministic_columns(&runs)
        );
        assert_eq!(
            read(&merged.join("sweep.json")),
            read(&whole.join("sweep.json"))
        );
    }
}
