//! `cargo xtask repro`: runs the grid of jobs (and again for each variant asked for), then
//! writes the tables, the CSV, the JSON summary, the figures and the comparison of variants,
//! and checks the paper's headline and statements when asked.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use stamp_core::SelectorKind;
use stamp_figures::{FigureError, PNG_SCALE};
use thiserror::Error;

use crate::atomic::{Journal, Staged};
use crate::cli::ReproPlan;
use crate::compare::Protocol;
use crate::fidelity::check_statements;
use crate::figures::{figure_dt, map_figure, representatives, task_graph_figure};
use crate::ompl_log::{Experiment, Host, LogRun, experiment_name, stage_logs};
use crate::outputs::{runs_csv, summary_json};
use crate::paper::paper_table;
use crate::reports::Reports;
use crate::resume::{JOURNAL, from_line, settings_key, to_line};
use crate::runner::{Backend, Job, JobFailure, RunRecord, plan_jobs, run_all_noting};
use crate::stats::{GroupStats, group_stats};
use crate::tables::{RunSettings, markdown};
use crate::variant::Variant;

/// The environment whose result the headline check is about.
pub const HEADLINE_ENV: &str = "motivating";

/// Why a reproduction stopped.
#[derive(Debug, Error)]
pub enum ReproError {
    /// The command line asks for something impossible (exit status 2).
    #[error("{0}")]
    Usage(String),
    /// A run failed.
    #[error("run {run} of {selector} on {env} with Δt = {dt} s failed: {message}", selector = failure.selector, env = failure.env, dt = failure.dt, run = failure.run, message = failure.message)]
    Run {
        /// Where and why.
        failure: JobFailure,
    },
    /// The figure data of an environment could not be loaded.
    #[error("figure data of {env}: {message}")]
    FigureData {
        /// Environment.
        env: String,
        /// The backend's message.
        message: String,
    },
    /// A run report could not be made or staged.
    #[error("run report of a run on {env}: {message}")]
    Report {
        /// Environment.
        env: String,
        /// What was wrong.
        message: String,
    },
    /// A figure could not be drawn.
    #[error("{file}: {source}")]
    Figure {
        /// The figure's file name.
        file: String,
        /// What was wrong.
        source: FigureError,
    },
    /// An output could not be written.
    #[error("cannot write {path}: {source}", path = path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The system's reason.
        source: std::io::Error,
    },
    /// The JSON summary could not be serialised.
    #[error("JSON summary: {0}")]
    Json(#[from] serde_json::Error),
    /// The paper's headline does not hold (or cannot be checked) on our runs.
    #[error("headline check failed: {0}")]
    Headline(String),
    /// Some of the paper's statements S1–S6 that were run do not hold on our runs.
    #[error("statement check failed: {0}")]
    Statements(String),
}

impl ReproError {
    /// The process exit status: 2 for usage errors, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            ReproError::Usage(_) => 2,
            _ => 1,
        }
    }
}

/// What a finished reproduction produced.
#[derive(Debug)]
pub struct ReproOutput {
    /// Per-group statistics, in table order.
    pub stats: Vec<GroupStats>,
    /// The markdown tables (also in `tables.md`).
    pub tables: String,
    /// Files written, in order.
    pub written: Vec<PathBuf>,
    /// The comparison of the variants with the paper's protocol (also in `variants.md`), when
    /// variants were run.
    pub comparison: Option<String>,
}

/// The paper's headline on `motivating`: at every Δt run, MDP's mean prob exceeds Dij.'s.
/// `Ok` carries a one-line confirmation; `Err` says which comparison failed or was missing.
pub fn check_headline(stats: &[GroupStats]) -> Result<String, String> {
    let find = |dt: f64, selector: SelectorKind| {
        stats
            .iter()
            .find(|g| g.env == HEADLINE_ENV && g.dt == dt && g.selector == selector)
    };
    let mut dts: Vec<f64> = Vec::new();
    for g in stats.iter().filter(|g| g.env == HEADLINE_ENV) {
        if !dts.contains(&g.dt)
            && find(g.dt, SelectorKind::Dijkstra).is_some()
            && find(g.dt, SelectorKind::Mdp).is_some()
        {
            dts.push(g.dt);
        }
    }
    if dts.is_empty() {
        return Err(format!(
            "it needs runs of both the dijkstra and mdp selectors on {HEADLINE_ENV}"
        ));
    }
    let mut checked = Vec::new();
    for dt in dts {
        let (Some(dij), Some(mdp)) = (
            find(dt, SelectorKind::Dijkstra),
            find(dt, SelectorKind::Mdp),
        ) else {
            continue;
        };
        let (Some(d), Some(m)) = (dij.prob, mdp.prob) else {
            return Err(format!(
                "on {HEADLINE_ENV} at Δt = {dt} s, Dij. solved {}/{} and MDP {}/{} runs: no prob to compare",
                dij.solved, dij.runs, mdp.solved, mdp.runs
            ));
        };
        if m.mean <= d.mean {
            return Err(format!(
                "on {HEADLINE_ENV} at Δt = {dt} s, MDP mean prob {:.3} is not above Dij. mean prob {:.3}",
                m.mean, d.mean
            ));
        }
        checked.push(format!(
            "Δt = {dt} s: MDP {:.3} > Dij. {:.3}",
            m.mean, d.mean
        ));
    }
    Ok(format!(
        "headline holds on {HEADLINE_ENV}: {}",
        checked.join("; ")
    ))
}

/// Stages one output; nothing replaces the old outputs until every one is written.
fn write(staged: &mut Staged, path: &Path, bytes: &[u8]) -> Result<(), ReproError> {
    staged
        .write(path, bytes)
        .map_err(|(path, source)| ReproError::Io { path, source })
}

fn figure_title(env: &str, what: &str, dt: f64) -> String {
    match paper_table(env) {
        Some(t) => format!(
            "{env} {what} (cf. the paper's Fig. {}), runs at Δt = {dt} s",
            t.figure
        ),
        None => format!("{env} {what}, runs at Δt = {dt} s"),
    }
}

/// Writes `<env>-map.svg/.png` and `<env>-task-graph.svg/.png` for every environment.
fn write_figures(
    plan: &ReproPlan,
    backend: &dyn Backend,
    records: &[RunRecord],
    staged: &mut Staged,
) -> Result<(), ReproError> {
    let Some(dt) = figure_dt(&plan.dts) else {
        return Ok(());
    };
    for env in &plan.envs {
        let scene = backend
            .environment(env)
            .map_err(|message| ReproError::FigureData {
                env: env.name.clone(),
                message,
            })?;
        let shown = representatives(records, &env.name, dt, &plan.selectors);
        let figure_error = |file: &str| {
            let file = file.to_string();
            move |source| ReproError::Figure { file, source }
        };
        let map_file = format!("{}-map", env.name);
        let map = map_figure(&figure_title(&env.name, "map", dt), &scene, &shown)
            .map_err(figure_error(&map_file))?;
        write(
            staged,
            &plan.out.join(format!("{map_file}.svg")),
            map.svg().as_bytes(),
        )?;
        let png = map.to_png(PNG_SCALE).map_err(figure_error(&map_file))?;
        write(staged, &plan.out.join(format!("{map_file}.png")), &png)?;

        let graph_file = format!("{}-task-graph", env.name);
        let graph = task_graph_figure(&figure_title(&env.name, "task graph", dt), &scene, &shown)
            .map_err(figure_error(&graph_file))?;
        write(
            staged,
            &plan.out.join(format!("{graph_file}.svg")),
            graph.svg().as_bytes(),
        )?;
        let png = graph.to_png(PNG_SCALE).map_err(figure_error(&graph_file))?;
        write(staged, &plan.out.join(format!("{graph_file}.png")), &png)?;
    }
    Ok(())
}

/// The settings key of every environment's runs (see [`settings_key`]) under `variant`.
fn settings_of(
    plan: &ReproPlan,
    variant: Option<Variant>,
) -> Result<HashMap<String, String>, ReproError> {
    plan.envs
        .iter()
        .map(|env| {
            let text = std::fs::read(&env.problem).map_err(|source| ReproError::Io {
                path: env.problem.clone(),
                source,
            })?;
            Ok((
                env.name.clone(),
                settings_key(plan.iterations, plan.records, variant, &text),
            ))
        })
        .collect()
}

/// The runs of `journal` that belong to `jobs` and were run with the same settings.
fn finished_runs(
    lines: &[String],
    jobs: &[Job<'_>],
    settings: &HashMap<String, String>,
) -> Vec<RunRecord> {
    let mut done: Vec<RunRecord> = Vec::new();
    for (key, record) in lines.iter().filter_map(|l| from_line(l)) {
        let wanted = jobs.iter().any(|j| job_matches(j, &record))
            && settings.get(&record.env) == Some(&key)
            && !done.iter().any(|d| same_run(d, &record));
        if wanted {
            done.push(record);
        }
    }
    done
}

fn job_matches(job: &Job<'_>, r: &RunRecord) -> bool {
    job.env.name == r.env
        && job.dt == r.dt
        && job.selector == r.selector
        && job.run == r.run
        && job.seed == r.seed
}

fn same_run(a: &RunRecord, b: &RunRecord) -> bool {
    (a.env.as_str(), a.dt, a.selector, a.run) == (b.env.as_str(), b.dt, b.selector, b.run)
}

/// Runs every job not yet in the journal of `dir` (all of them unless `--resume`), journaling
/// each run as it ends; returns all the runs in job order and the journal. The jobs' variant
/// (all the same) is part of the journal's settings.
fn run_or_resume(
    plan: &ReproPlan,
    backend: &dyn Backend,
    jobs: &[Job<'_>],
    dir: &Path,
) -> Result<(Vec<RunRecord>, Journal), ReproError> {
    let variant = jobs.first().and_then(|j| j.variant);
    let settings = settings_of(plan, variant)?;
    let path = dir.join(JOURNAL);
    let io = |source| ReproError::Io {
        path: path.clone(),
        source,
    };
    let (journal, lines) = if plan.resume {
        Journal::resume(&path).map_err(io)?
    } else {
        (Journal::open(&path, true).map_err(io)?, Vec::new())
    };
    let done = finished_runs(&lines, jobs, &settings);
    if plan.resume {
        let of = variant.map_or(String::new(), |v| format!(" of variant {v}"));
        eprintln!(
            "repro: resuming{of}: {} of {} runs already finished",
            done.len(),
            jobs.len()
        );
    }
    let todo: Vec<Job<'_>> = jobs
        .iter()
        .filter(|j| !done.iter().any(|d| job_matches(j, d)))
        .cloned()
        .collect();
    let note = |record: &RunRecord| {
        let line = to_line(record, settings.get(&record.env).map_or("", String::as_str));
        journal
            .append(&line)
            .map_err(|(path, e)| format!("cannot append to {}: {e}", path.display()))
    };
    let fresh = run_all_noting(backend, &todo, plan.jobs, &note)
        .map_err(|failure| ReproError::Run { failure })?;
    let mut all: Vec<RunRecord> = done.into_iter().chain(fresh).collect();
    let order = |r: &RunRecord| jobs.iter().position(|j| job_matches(j, r));
    all.sort_by_key(|r| order(r));
    Ok((all, journal))
}

/// Stages the HTML report of every run `reports` chooses (the first of a group is run 0).
fn stage_reports(
    plan: &ReproPlan,
    backend: &dyn Backend,
    reports: &Reports,
    records: &[RunRecord],
    staged: &mut Staged,
) -> Result<(), ReproError> {
    let chosen = records
        .iter()
        .filter(|r| reports.runs.wants(r.run == 0, r.report.solution.is_some()));
    for record in chosen {
        let report_error = |message| ReproError::Report {
            env: record.env.clone(),
            message,
        };
        let env = plan
            .envs
            .iter()
            .find(|e| e.name == record.env)
            .ok_or_else(|| report_error("not an environment of the plan".into()))?;
        let html = backend
            .run_report(env, &record.report)
            .map_err(report_error)?;
        let path = reports.path(&record.env, record.selector, record.dt, record.seed);
        reports.stage(staged, &path, &html).map_err(report_error)?;
    }
    Ok(())
}

/// OMPL's benchmark logs: one experiment per environment × Δt, one planner per selector.
fn ompl_experiments(
    plan: &ReproPlan,
    backend: &dyn Backend,
    records: &[RunRecord],
) -> Result<Vec<Experiment>, ReproError> {
    let mut experiments = Vec::new();
    for env in &plan.envs {
        let time_limit = backend
            .time_limit(env)
            .map_err(|message| ReproError::FigureData {
                env: env.name.clone(),
                message,
            })?;
        for &dt in &plan.dts {
            let planners: Vec<(String, Vec<LogRun>)> = plan
                .selectors
                .iter()
                .map(|&selector| {
                    let runs = records
                        .iter()
                        .filter(|r| r.env == env.name && r.dt == dt && r.selector == selector)
                        .map(log_run)
                        .collect();
                    (selector.name().to_string(), runs)
                })
                .collect();
            let budget = plan.iterations.map_or_else(
                || format!("wall-clock slices of {dt} s"),
                |n| format!("{n} planner iterations per slice (Δt = {dt} s nominal)"),
            );
            experiments.push(Experiment {
                name: experiment_name(&env.name, dt),
                setup: format!("cargo xtask repro: problem {}\nbudget: {budget}\nrecords: {}\nper-run seeds in runs.csv", env.problem.display(), plan.records.map_or("each problem's".to_string(), |r| format!("{r:?}"))),
                time_limit,
                runs_per_planner: plan.runs,
                total_time: planners.iter().flat_map(|(_, runs)| runs.iter().map(|r| r.time)).sum(),
                planners,
            });
        }
    }
    Ok(experiments)
}

fn log_run(r: &RunRecord) -> LogRun {
    let m = &r.report.metrics;
    LogRun {
        time: m.time,
        memory: m.mem,
        solved: r.report.solution.is_some(),
        prob: r.solved_metric(m.prob),
        length: r.solved_metric(m.length),
        pct: m.pct,
        slices: m.slices,
    }
}

/// The runs of one variant of the protocol, with where they go.
struct VariantRuns {
    variant: Variant,
    dir: PathBuf,
    records: Vec<RunRecord>,
    stats: Vec<GroupStats>,
    journal: Journal,
}

/// Runs `jobs` again under each variant of the plan, each journaled in and staged into
/// `OUT/variants/NAME/` (`tables.md`, `runs.csv`); the seeds are the paper protocol's.
fn run_variants(
    plan: &ReproPlan,
    backend: &dyn Backend,
    jobs: &[Job<'_>],
    settings: &RunSettings,
    staged: &mut Staged,
) -> Result<Vec<VariantRuns>, ReproError> {
    let mut out = Vec::with_capacity(plan.variants.len());
    for &variant in &plan.variants {
        let dir = plan.out.join("variants").join(variant.name());
        std::fs::create_dir_all(&dir).map_err(|source| ReproError::Io {
            path: dir.clone(),
            source,
        })?;
        let changed: Vec<Job<'_>> = jobs
            .iter()
            .map(|j| Job {
                variant: Some(variant),
                // Reports are of the paper protocol's runs only.
                record_slices: false,
                ..j.clone()
            })
            .collect();
        eprintln!("repro: variant {variant}: {} runs", changed.len());
        let (records, journal) = run_or_resume(plan, backend, &changed, &dir)?;
        let stats = group_stats(&records);
        let mut tables = format!(
            "Variant `{}` of the paper's protocol: {}.\n\n",
            variant.name(),
            variant.description()
        );
        tables.push_str(&markdown(&stats, settings));
        write(staged, &dir.join("tables.md"), tables.as_bytes())?;
        write(staged, &dir.join("runs.csv"), runs_csv(&records).as_bytes())?;
        out.push(VariantRuns {
            variant,
            dir,
            records,
            stats,
            journal,
        });
    }
    Ok(out)
}

/// Runs the plan against `backend` and writes every output. The headline check, when asked
/// for, runs last, so the outputs are there to look at when it fails. Every run is journaled
/// as it ends (`runs.journal`, removed once the outputs are in place), and the outputs are
/// staged and renamed into place together, so an interrupt leaves the old outputs whole and
/// the finished runs for `--resume`.
pub fn execute(plan: &ReproPlan, backend: &dyn Backend) -> Result<ReproOutput, ReproError> {
    std::fs::create_dir_all(&plan.out).map_err(|source| ReproError::Io {
        path: plan.out.clone(),
        source,
    })?;
    let mut jobs = plan_jobs(
        &plan.envs,
        &plan.dts,
        &plan.selectors,
        plan.runs,
        plan.iterations,
    );
    if let Some(reports) = &plan.reports {
        for job in &mut jobs {
            job.record_slices = reports.runs.logs(job.run == 0);
        }
    }
    let (records, journal) = run_or_resume(plan, backend, &jobs, &plan.out)?;
    let stats = group_stats(&records);
    let settings = RunSettings {
        runs: plan.runs,
        iterations: plan.iterations,
        jobs: plan.jobs,
    };
    let tables = markdown(&stats, &settings);

    let mut staged = Staged::default();
    write(&mut staged, &plan.out.join("tables.md"), tables.as_bytes())?;
    write(
        &mut staged,
        &plan.out.join("runs.csv"),
        runs_csv(&records).as_bytes(),
    )?;
    if let Some(json) = &plan.json {
        write(&mut staged, json, summary_json(&stats)?.as_bytes())?;
    }
    write_figures(plan, backend, &records, &mut staged)?;
    if let Some(reports) = &plan.reports {
        stage_reports(plan, backend, reports, &records, &mut staged)?;
    }
    if let Some(dir) = &plan.ompl_log {
        let experiments = ompl_experiments(plan, backend, &records)?;
        stage_logs(&mut staged, dir, &experiments, &Host::current())
            .map_err(|(path, source)| ReproError::Io { path, source })?;
    }
    let variants = run_variants(plan, backend, &jobs, &settings, &mut staged)?;
    let comparison = (!variants.is_empty()).then(|| {
        let mut protocols = vec![Protocol {
            variant: None,
            records: &records,
            stats: &stats,
        }];
        protocols.extend(variants.iter().map(|v| Protocol {
            variant: Some(v.variant),
            records: &v.records,
            stats: &v.stats,
        }));
        crate::compare::markdown(&protocols)
    });
    if let Some(text) = &comparison {
        write(&mut staged, &plan.out.join("variants.md"), text.as_bytes())?;
    }
    let written = staged
        .commit()
        .map_err(|(path, source)| ReproError::Io { path, source })?;
    let journal_path = plan.out.join(JOURNAL);
    journal.remove().map_err(|source| ReproError::Io {
        path: journal_path,
        source,
    })?;
    for v in variants {
        let path = v.dir.join(JOURNAL);
        v.journal
            .remove()
            .map_err(|source| ReproError::Io { path, source })?;
    }
    Ok(ReproOutput {
        stats,
        tables,
        written,
        comparison,
    })
}

/// The whole command: execute, print the tables and what was written, check the headline.
pub fn run(plan: &ReproPlan, backend: &dyn Backend) -> Result<(), ReproError> {
    let groups = plan.envs.len() * plan.dts.len() * plan.selectors.len();
    eprintln!(
        "repro: {} environments × {} Δt × {} selectors ({}) × {} runs = {} runs on {} threads",
        plan.envs.len(),
        plan.dts.len(),
        plan.selectors.len(),
        plan.selectors
            .iter()
            .map(|s| s.label())
            .collect::<Vec<_>>()
            .join(", "),
        plan.runs,
        groups * plan.runs as usize,
        plan.jobs
    );
    let outcome = execute(plan, backend)?;
    println!("{}", outcome.tables);
    for path in &outcome.written {
        println!("wrote {}", path.display());
    }
    if let Some(comparison) = &outcome.comparison {
        println!("{comparison}");
    }
    if plan.check_headline {
        let message = check_headline(&outcome.stats).map_err(ReproError::Headline)?;
        println!("{message}");
    }
    if plan.check_statements {
        let message = check_statements(&outcome.stats).map_err(ReproError::Statements)?;
        println!("{message}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::tests::motivating_env;
    use crate::runner::Env;
    use crate::runner::tests::{record, report};
    use stamp_core::RunReport;
    use stamp_figures::Environment;

    fn stats_with(dij: &[Option<f64>], mdp: &[Option<f64>]) -> Vec<GroupStats> {
        let mut records = Vec::new();
        for (run, p) in dij.iter().enumerate() {
            records.push(record(
                HEADLINE_ENV,
                0.5,
                SelectorKind::Dijkstra,
                run as u32,
                p.map(|p| (10.0, p)),
                0.1,
            ));
        }
        for (run, p) in mdp.iter().enumerate() {
            records.push(record(
                HEADLINE_ENV,
                0.5,
                SelectorKind::Mdp,
                run as u32,
                p.map(|p| (12.0, p)),
                0.1,
            ));
        }
        group_stats(&records)
    }

    #[test]
    fn headline_holds_when_mdp_prob_is_higher() {
        let ok =
            check_headline(&stats_with(&[Some(0.07), Some(0.07)], &[Some(0.6), None])).unwrap();
        assert!(ok.contains("MDP 0.600 > Dij. 0.070"), "{ok}");
    }

    #[test]
    fn headline_fails_when_mdp_prob_is_not_higher() {
        let err = check_headline(&stats_with(&[Some(0.5)], &[Some(0.5)])).unwrap_err();
        assert!(
            err.contains("MDP mean prob 0.500 is not above Dij. mean prob 0.500"),
            "{err}"
        );
        let err = check_headline(&stats_with(&[Some(0.5)], &[None])).unwrap_err();
        assert!(err.contains("MDP 0/1"), "{err}");
    }

    #[test]
    fn headline_cannot_be_checked_without_both_selectors_on_motivating() {
        assert!(check_headline(&stats_with(&[Some(0.1)], &[])).is_err());
        let other = group_stats(&[
            record(
                "office1",
                0.5,
                SelectorKind::Dijkstra,
                0,
                Some((1.0, 0.1)),
                0.1,
            ),
            record("office1", 0.5, SelectorKind::Mdp, 0, Some((1.0, 0.9)), 0.1),
        ]);
        assert!(check_headline(&other).unwrap_err().contains("motivating"));
    }

    /// Dij. goes straight across (prob 0.07), MDP around (0.5 + run/100).
    struct Synthetic;

    impl Backend for Synthetic {
        fn run(&self, job: &Job<'_>) -> Result<RunReport, String> {
            Ok(match job.selector {
                SelectorKind::Dijkstra => {
                    report(job.selector, Some((12.5, 0.07)), 0.04, &["ROOT", "r2"])
                }
                _ => report(
                    job.selector,
                    Some((13.4, 0.5 + f64::from(job.run) / 100.0)),
                    0.1,
                    &["ROOT", "r0", "r1", "r2"],
                ),
            })
        }

        fn environment(&self, _env: &Env) -> Result<Environment, String> {
            Ok(motivating_env())
        }

        fn time_limit(&self, _env: &Env) -> Result<f64, String> {
            Ok(60.0)
        }
    }

    fn plan(out: PathBuf, json: Option<PathBuf>) -> ReproPlan {
        ReproPlan {
            runs: 3,
            dts: vec![0.5],
            envs: vec![Env {
                name: HEADLINE_ENV.into(),
                // Any file: only its bytes' fingerprint is read, into the journal's settings.
                problem: Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml"),
            }],
            selectors: vec![SelectorKind::Dijkstra, SelectorKind::Mdp],
            jobs: 2,
            iterations: Some(100),
            json,
            out,
            check_headline: true,
            check_statements: false,
            variants: Vec::new(),
            records: None,
            resume: false,
            ompl_log: None,
            reports: None,
        }
    }

    #[test]
    fn execute_writes_every_output_into_a_new_directory() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("fresh/repro");
        let json = dir.path().join("means.json");
        std::fs::write(&json, "old").unwrap();
        let outcome = execute(&plan(out.clone(), Some(json.clone())), &Synthetic).unwrap();
        let names: Vec<String> = outcome
            .written
            .iter()
            .map(|p| p.strip_prefix(dir.path()).unwrap().display().to_string())
            .collect();
        assert_eq!(
            names,
            [
                "fresh/repro/tables.md",
                "fresh/repro/runs.csv",
                "means.json",
                "fresh/repro/motivating-map.svg",
                "fresh/repro/motivating-map.png",
                "fresh/repro/motivating-task-graph.svg",
                "fresh/repro/motivating-task-graph.png",
            ]
        );
        for path in &outcome.written {
            assert!(
                std::fs::metadata(path).unwrap().len() > 0,
                "{}",
                path.display()
            );
        }
        let means: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert_eq!(means["rows"].as_array().unwrap().len(), 2);
        assert_eq!(
            std::fs::read_to_string(out.join("runs.csv"))
                .unwrap()
                .lines()
                .count(),
            1 + 6
        );
        // The map shows MDP's median run (prob 0.51 of 0.50, 0.51, 0.52).
        let map = std::fs::read_to_string(out.join("motivating-map.svg")).unwrap();
        assert!(map.contains("MDP, run 1 (prob 0.51)"), "{map}");
        assert!(check_headline(&outcome.stats).is_ok());
    }

    /// Like [`Synthetic`], but MDP's runs under `any-chain` stop at the dark direct chain.
    struct Varied;

    impl Backend for Varied {
        fn run(&self, job: &Job<'_>) -> Result<RunReport, String> {
            let mut report = Synthetic.run(job)?;
            if job.variant == Some(Variant::AnyChain) && job.selector == SelectorKind::Mdp {
                report = report_like_dijkstra(job.selector);
            }
            // Every run knows its variant through its seed, which must be the protocol's.
            assert_eq!(
                job.seed,
                crate::seed::derive_seed(&job.env.name, job.dt, job.selector, job.run)
            );
            Ok(report)
        }

        fn environment(&self, env: &Env) -> Result<Environment, String> {
            Synthetic.environment(env)
        }

        fn time_limit(&self, env: &Env) -> Result<f64, String> {
            Synthetic.time_limit(env)
        }
    }

    fn report_like_dijkstra(selector: SelectorKind) -> RunReport {
        report(selector, Some((12.5, 0.07)), 0.04, &["ROOT", "r2"])
    }

    #[test]
    fn variants_run_into_their_own_directories_and_leave_the_main_outputs_alone() {
        let dir = tempfile::tempdir().unwrap();
        let alone = dir.path().join("alone");
        let with = dir.path().join("with");
        let plain = execute(&plan(alone.clone(), None), &Varied).unwrap();
        let mut asked = plan(with.clone(), None);
        asked.variants = vec![Variant::AnyChain, Variant::ReversedEdges];
        let outcome = execute(&asked, &Varied).unwrap();
        for file in ["tables.md", "runs.csv"] {
            assert_eq!(
                std::fs::read_to_string(alone.join(file)).unwrap(),
                std::fs::read_to_string(with.join(file)).unwrap(),
                "{file}"
            );
        }
        assert_eq!(plain.comparison, None);
        let names: Vec<String> = outcome
            .written
            .iter()
            .map(|p| p.strip_prefix(&with).unwrap().display().to_string())
            .filter(|n| n.contains("variant"))
            .collect();
        assert_eq!(
            names,
            [
                "variants/any-chain/tables.md",
                "variants/any-chain/runs.csv",
                "variants/reversed-edges/tables.md",
                "variants/reversed-edges/runs.csv",
                "variants.md",
            ]
        );
        let tables = std::fs::read_to_string(with.join("variants/any-chain/tables.md")).unwrap();
        assert!(tables.starts_with("Variant `any-chain` of the paper's protocol"));
        assert_eq!(
            std::fs::read_to_string(with.join("variants/any-chain/runs.csv"))
                .unwrap()
                .lines()
                .count(),
            1 + 6
        );
        let comparison = std::fs::read_to_string(with.join("variants.md")).unwrap();
        assert_eq!(Some(&comparison), outcome.comparison.as_ref());
        assert!(
            comparison.contains("| any-chain | fails | not run | fails | holds | not run |"),
            "{comparison}"
        );
        assert!(comparison.contains("broken by any-chain."), "{comparison}");
        // No journal is left behind, in the output directory or a variant's.
        for d in [with.clone(), with.join("variants/any-chain")] {
            assert!(!d.join(JOURNAL).exists(), "{}", d.display());
        }
    }

    #[test]
    fn the_statement_check_fails_the_command_when_a_statement_fails() {
        let dir = tempfile::tempdir().unwrap();
        let mut asked = plan(dir.path().join("out"), None);
        asked.check_headline = false;
        asked.check_statements = true;
        asked.selectors = vec![SelectorKind::Dijkstra, SelectorKind::Mdp];
        // Synthetic: MDP brighter (S1) and longer (S3) on motivating; its memory equals
        // Dij.'s (S4 holds); S6 holds (value iteration 20 ms against Dij.'s 0.5 ms).
        run(&asked, &Synthetic).unwrap();
        // Under Varied's any-chain rule MDP is Dij.: S1 fails, and the command with it.
        struct Dark;
        impl Backend for Dark {
            fn run(&self, job: &Job<'_>) -> Result<RunReport, String> {
                Ok(report_like_dijkstra(job.selector))
            }
            fn environment(&self, env: &Env) -> Result<Environment, String> {
                Synthetic.environment(env)
            }
            fn time_limit(&self, env: &Env) -> Result<f64, String> {
                Synthetic.time_limit(env)
            }
        }
        let err = run(&asked, &Dark).unwrap_err();
        assert!(matches!(err, ReproError::Statements(_)), "{err}");
        assert_eq!(err.exit_code(), 1);
        assert!(
            err.to_string().starts_with("statement check failed: S1 ("),
            "{err}"
        );
    }

    #[test]
    fn a_failed_run_stops_the_reproduction_with_its_coordinates() {
        struct Broken;
        impl Backend for Broken {
            fn run(&self, job: &Job<'_>) -> Result<RunReport, String> {
                Err(format!("{}: cannot parse", job.env.problem.display()))
            }
            fn environment(&self, env: &Env) -> Result<Environment, String> {
                Err(format!("{}: never asked, the runs fail first", env.name))
            }

            fn time_limit(&self, _env: &Env) -> Result<f64, String> {
                Ok(60.0)
            }
        }
        let dir = tempfile::tempdir().unwrap();
        let err = execute(&plan(dir.path().join("out"), None), &Broken).unwrap_err();
        assert_eq!(err.exit_code(), 1);
        assert_eq!(
            err.to_string(),
            format!(
                "run 0 of dijkstra on motivating with Δt = 0.5 s failed: {}: cannot parse",
                Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join("Cargo.toml")
                    .display()
            )
        );
    }
}
