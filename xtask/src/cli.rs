//! The command line: `cargo xtask repro [OPTIONS]`, and its resolution into a plan.

use std::path::{Path, PathBuf};

use clap::{Args, Parser, Subcommand};
use stamp_core::{RecordsMode, SelectorKind};

use crate::paper::DEFAULT_ENVS;
use crate::reports::{DEFAULT_REPORT_RUNS, REPORT_RUNS_HELP, ReportRuns, Reports};
use crate::repro::ReproError;
use crate::runner::Env;
use crate::variant::Variant;

/// Project chores.
#[derive(Debug, Parser)]
#[command(
    name = "cargo xtask",
    bin_name = "cargo xtask",
    about = "Project chores for the STAMP workspace"
)]
pub struct Cli {
    /// The chore to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The chores.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Runs the paper's experiment and writes Tables I–IV, a CSV of every run and the figures.
    #[command(
        long_about = "Runs the paper's experiment (4 environments × Δt 0.1, 0.5, 1, 2 s × \
Dij. and MDP × 30 runs) and writes into --out: tables.md (also printed) with Tables I–IV (time, \
mem, pct, pct VI, length, prob, prob·m, solved; the paper's value beside time, mem, pct, length \
and prob·m), the table of where Δt binds (slices, slices per plan found, reroutes), the fidelity \
table (ours / the paper's / the difference per cell; prob·m cells within 0.15) and the paper's \
statements S1–S6 marked holds, fails or not run; runs.csv (one line per run); the figures; and, \
when asked, the JSON summary, OMPL's logs and the variants (OUT/variants/NAME/, compared in \
OUT/variants.md). See docs/REPRODUCTION.md, \"Outputs, checks and variants\"."
    )]
    Repro(ReproArgs),
    /// Writes generated problem files of a family (office, layers), deterministic from a seed.
    Generate(crate::generate::GenerateArgs),
    /// Runs every problem × selector × run and summarises solved %, prob, length, time, slices.
    Sweep(crate::sweep::SweepArgs),
    /// Joins the outputs of sharded sweeps into one table.
    Merge(crate::sweep::MergeArgs),
    /// Mutates the fixtures and asserts that `stamp` refuses or survives every mutated input.
    Fuzz(crate::fuzz::FuzzArgs),
}

/// Runs used by `--quick` unless `--runs` is given.
pub const QUICK_RUNS: u32 = 3;
/// Runs per group by default, as in the paper.
pub const DEFAULT_RUNS: u32 = 30;
/// The paper's slice lengths Δt, in seconds.
pub const DEFAULT_DTS: [f64; 4] = [0.1, 0.5, 1.0, 2.0];
/// The slice length used by `--quick` unless `--dt` is given.
pub const QUICK_DT: f64 = 0.5;
/// Planner iterations per slice used by `--quick` unless `--iterations` is given, so that CI
/// runs are reproducible to the bit (measured times aside).
pub const QUICK_ITERATIONS: u64 = 1000;

/// Options of `cargo xtask repro`.
#[derive(Debug, Clone, PartialEq, Args)]
pub struct ReproArgs {
    /// Runs per (environment, Δt, selector) [default: 30; 3 with --quick].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub runs: Option<u32>,
    /// Slice lengths Δt in seconds, comma-separated [default: 0.1,0.5,1,2; 0.5 with --quick].
    #[arg(long, value_delimiter = ',', value_parser = parse_dt)]
    pub dt: Vec<f64>,
    /// Environment to run, a directory of the fixtures (repeatable)
    /// [default: motivating, office1, office1-star, office2].
    #[arg(long = "env", value_name = "NAME", value_parser = parse_env_name)]
    pub envs: Vec<String>,
    /// Task-path selector (repeatable) [default: dijkstra, mdp].
    #[arg(long = "selector", value_name = "NAME", value_parser = SelectorKind::parse,
          long_help = format!("Task-path selector (repeatable) [default: dijkstra, mdp], one of:\n{}",
                              SelectorKind::descriptions()))]
    pub selectors: Vec<SelectorKind>,
    /// Worker threads [default: the number of cores].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub jobs: Option<u64>,
    /// Deterministic budget: planner iterations per slice instead of Δt of wall-clock time
    /// [default: wall-clock; 1000 with --quick].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub iterations: Option<u64>,
    /// Few runs and one Δt, deterministic, for CI.
    #[arg(long)]
    pub quick: bool,
    /// Also write the group means, the fidelity cells and the paper's statements as JSON to
    /// FILE (overwritten if it exists).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Output directory, created if absent [default: WORKSPACE/target/repro].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Fail unless MDP's mean prob exceeds Dij.'s on `motivating` (the paper's headline).
    #[arg(long)]
    pub check_headline: bool,
    /// Fail unless every one of the paper's statements S1–S6 that was run holds (see the
    /// statements at the end of tables.md; statements about environments not run are skipped).
    #[arg(long)]
    pub check_statements: bool,
    /// Also re-run the experiment with one change to the paper's protocol (repeatable, or
    /// `all`), each into DIR/variants/NAME/ with its own tables.md and runs.csv, and compare
    /// them in DIR/variants.md.
    #[arg(long = "variant", value_name = "NAME", value_parser = parse_variant,
          long_help = format!("Also re-run the experiment with one change to the paper's protocol \
(repeatable, or `all` for every one), each into OUT/variants/NAME/ with its own tables.md and \
runs.csv (same seeds), and compare them with the paper's protocol in OUT/variants.md. One of:\n{}",
                              variant_descriptions()))]
    pub variants: Vec<String>,
    /// Records the selectors read: chain or aggregate (the paper's letter; with
    /// `--selector mdp-paper`, the paper's algorithm as written) [default: each problem's].
    #[arg(long, value_name = "MODE", value_parser = RecordsMode::parse)]
    pub records: Option<RecordsMode>,
    /// Directory holding ENV/problem.toml [default: WORKSPACE/fixtures].
    #[arg(long, value_name = "DIR")]
    pub fixtures: Option<PathBuf>,
    /// Keep the runs an interrupted reproduction into the same --out finished (its journal)
    /// with the same settings, and run only the others.
    #[arg(long)]
    pub resume: bool,
    /// Also write OMPL benchmark logs into DIR: one per environment × Δt, one planner per
    /// selector (for ompl_benchmark_statistics.py and Planner Arena).
    #[arg(long, value_name = "DIR")]
    pub ompl_log: Option<PathBuf>,
    /// Also write the HTML run report of the runs --report-runs chooses into DIR, one
    /// `<env>-<selector>-dt<dt>-seed<seed>.html` each (not with --resume: a journal keeps a
    /// run's numbers, not its log).
    #[arg(long, value_name = "DIR", conflicts_with = "resume")]
    pub reports: Option<PathBuf>,
    /// Which runs --reports writes: failed, first, all, comma-separated [default: failed,first].
    #[arg(long, value_name = "SPEC", requires = "reports", default_value = DEFAULT_REPORT_RUNS,
          hide_default_value = true, value_parser = ReportRuns::parse, long_help = REPORT_RUNS_HELP)]
    pub report_runs: ReportRuns,
}

fn parse_dt(text: &str) -> Result<f64, String> {
    let dt: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("Δt {text:?} is not a number"))?;
    if dt.is_finite() && dt > 0.0 {
        Ok(dt)
    } else {
        Err(format!(
            "Δt must be a positive number of seconds, got {text}"
        ))
    }
}

fn parse_variant(text: &str) -> Result<String, String> {
    Variant::parse_list(text).map(|_| text.to_string())
}

fn variant_descriptions() -> String {
    Variant::ALL
        .iter()
        .map(|v| format!("  {:<15} {}", v.name(), v.description()))
        .collect::<Vec<_>>()
        .join("\n")
}

fn parse_env_name(text: &str) -> Result<String, String> {
    let ok = !text.is_empty()
        && text != "."
        && text != ".."
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if ok {
        Ok(text.to_string())
    } else {
        Err(format!(
            "environment {text:?} must be a fixture directory name (letters, digits, - _ .)"
        ))
    }
}

/// Everything a reproduction needs, with defaults applied.
#[derive(Debug, Clone, PartialEq)]
pub struct ReproPlan {
    /// Runs per group.
    pub runs: u32,
    /// Slice lengths, in order, without duplicates.
    pub dts: Vec<f64>,
    /// Environments, in order, without duplicates.
    pub envs: Vec<Env>,
    /// Selectors, in order, without duplicates.
    pub selectors: Vec<SelectorKind>,
    /// Worker threads.
    pub jobs: usize,
    /// Planner iterations per slice, or `None` for wall-clock slices.
    pub iterations: Option<u64>,
    /// Where `--json` goes.
    pub json: Option<PathBuf>,
    /// Output directory.
    pub out: PathBuf,
    /// Whether to enforce the headline on `motivating`.
    pub check_headline: bool,
    /// Whether to enforce the paper's statements S1–S6 (those that were run).
    pub check_statements: bool,
    /// The variants to run beside the paper's protocol, in order, without duplicates.
    pub variants: Vec<Variant>,
    /// Records the selectors read, if not each problem's.
    pub records: Option<RecordsMode>,
    /// Whether to keep the journal's finished runs.
    pub resume: bool,
    /// Where OMPL's benchmark logs go.
    pub ompl_log: Option<PathBuf>,
    /// Where the chosen runs' HTML reports go.
    pub reports: Option<Reports>,
}

fn dedup<T: PartialEq + Clone>(items: &[T]) -> Vec<T> {
    let mut out: Vec<T> = Vec::new();
    for item in items {
        if !out.contains(item) {
            out.push(item.clone());
        }
    }
    out
}

/// The workspace root: the parent of this package's directory.
pub fn workspace_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().unwrap_or(manifest).to_path_buf()
}

impl ReproArgs {
    /// Applies the defaults (and `--quick`'s) and locates the problem files; `workspace` is
    /// where the default fixtures and output directory live.
    pub fn resolve(&self, workspace: &Path, cores: usize) -> Result<ReproPlan, ReproError> {
        let runs = self
            .runs
            .unwrap_or(if self.quick { QUICK_RUNS } else { DEFAULT_RUNS });
        let dts = match (self.dt.is_empty(), self.quick) {
            (false, _) => dedup(&self.dt),
            (true, true) => vec![QUICK_DT],
            (true, false) => DEFAULT_DTS.to_vec(),
        };
        let names = if self.envs.is_empty() {
            DEFAULT_ENVS.map(String::from).to_vec()
        } else {
            dedup(&self.envs)
        };
        let selectors = if self.selectors.is_empty() {
            vec![SelectorKind::Dijkstra, SelectorKind::Mdp]
        } else {
            dedup(&self.selectors)
        };
        let iterations = self.iterations.or(self.quick.then_some(QUICK_ITERATIONS));
        let jobs = self
            .jobs
            .map_or(cores.max(1), |j| usize::try_from(j).unwrap_or(usize::MAX));
        let envs = locate_envs(names, &self.fixtures_dir(workspace))?;
        let out = self
            .out
            .clone()
            .unwrap_or_else(|| workspace.join("target").join("repro"));
        check_out_dir(&out)?;
        if let Some(json) = &self.json {
            check_json_file(json)?;
        }
        Ok(ReproPlan {
            runs,
            dts,
            envs,
            selectors,
            jobs,
            iterations,
            json: self.json.clone(),
            out,
            check_headline: self.check_headline,
            check_statements: self.check_statements,
            variants: dedup(
                &self
                    .variants
                    .iter()
                    .flat_map(|v| Variant::parse_list(v).unwrap_or_default())
                    .collect::<Vec<_>>(),
            ),
            records: self.records,
            resume: self.resume,
            ompl_log: self.ompl_log.clone(),
            reports: Reports::new(self.reports.as_deref(), self.report_runs)
                .map_err(ReproError::Usage)?,
        })
    }

    /// The directory holding one `<env>/problem.toml` per environment.
    fn fixtures_dir(&self, workspace: &Path) -> PathBuf {
        self.fixtures
            .clone()
            .unwrap_or_else(|| workspace.join("fixtures"))
    }
}

/// Each environment's problem file under `fixtures`, which must exist.
fn locate_envs(names: Vec<String>, fixtures: &Path) -> Result<Vec<Env>, ReproError> {
    if !fixtures.is_dir() {
        return Err(ReproError::Usage(format!(
            "fixtures directory {} does not exist",
            fixtures.display()
        )));
    }
    names
        .into_iter()
        .map(|name| {
            let problem = fixtures.join(&name).join("problem.toml");
            if problem.is_file() {
                Ok(Env { name, problem })
            } else {
                Err(ReproError::Usage(format!(
                    "environment {name:?}: no problem file at {}",
                    problem.display()
                )))
            }
        })
        .collect()
}

/// `--out` may be missing (it is created) or a directory, never a file.
fn check_out_dir(out: &Path) -> Result<(), ReproError> {
    if out.exists() && !out.is_dir() {
        return Err(ReproError::Usage(format!(
            "--out {} exists and is not a directory",
            out.display()
        )));
    }
    Ok(())
}

/// `--json` names a file (new or not) in a directory that exists.
fn check_json_file(json: &Path) -> Result<(), ReproError> {
    if json.is_dir() {
        return Err(ReproError::Usage(format!(
            "--json {} is a directory, not a file",
            json.display()
        )));
    }
    let parent = json.parent().filter(|p| !p.as_os_str().is_empty());
    if let Some(parent) = parent.filter(|p| !p.is_dir()) {
        return Err(ReproError::Usage(format!(
            "--json {}: directory {} does not exist",
            json.display(),
            parent.display()
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<ReproArgs, clap::Error> {
        let full: Vec<&str> = ["xtask", "repro"]
            .into_iter()
            .chain(args.iter().copied())
            .collect();
        Cli::try_parse_from(full).map(|cli| match cli.command {
            Command::Repro(args) => args,
            other => panic!("`xtask repro` parsed as {other:?}"),
        })
    }

    /// A workspace with fixtures for the four default environments and `extra`.
    fn workspace(extra: &[&str]) -> tempfile::TempDir {
        let dir = tempfile::tempdir().unwrap();
        for env in DEFAULT_ENVS.iter().chain(extra) {
            let env_dir = dir.path().join("fixtures").join(env);
            std::fs::create_dir_all(&env_dir).unwrap();
            std::fs::write(env_dir.join("problem.toml"), "").unwrap();
        }
        dir
    }

    #[test]
    fn defaults_are_the_papers_experiment() {
        let ws = workspace(&[]);
        let plan = parse(&[]).unwrap().resolve(ws.path(), 2).unwrap();
        assert_eq!(plan.runs, 30);
        assert_eq!(plan.dts, vec![0.1, 0.5, 1.0, 2.0]);
        let names: Vec<&str> = plan.envs.iter().map(|e| e.name.as_str()).collect();
        assert_eq!(names, DEFAULT_ENVS);
        assert_eq!(
            plan.envs[1].problem,
            ws.path().join("fixtures/office1/problem.toml")
        );
        assert_eq!(
            plan.selectors,
            vec![SelectorKind::Dijkstra, SelectorKind::Mdp]
        );
        assert_eq!(
            (plan.jobs, plan.iterations, plan.check_headline),
            (2, None, false)
        );
        assert_eq!(plan.out, ws.path().join("target/repro"));
        assert_eq!(plan.json, None);
        assert!(!plan.check_statements);
        assert!(plan.variants.is_empty(), "the paper's protocol alone");
    }

    #[test]
    fn quick_means_three_deterministic_runs_at_half_a_second() {
        let ws = workspace(&[]);
        let plan = parse(&["--quick", "--check-headline"])
            .unwrap()
            .resolve(ws.path(), 2)
            .unwrap();
        assert_eq!(
            (plan.runs, plan.dts.as_slice(), plan.iterations),
            (3, &[0.5][..], Some(QUICK_ITERATIONS))
        );
        assert!(plan.check_headline);
        let plan = parse(&[
            "--quick",
            "--dt",
            "1,2",
            "--runs",
            "5",
            "--iterations",
            "50",
        ])
        .unwrap()
        .resolve(ws.path(), 2)
        .unwrap();
        assert_eq!(
            (plan.runs, plan.dts.as_slice(), plan.iterations),
            (5, &[1.0, 2.0][..], Some(50))
        );
    }

    #[test]
    fn every_option_is_parsed() {
        let ws = workspace(&["custom"]);
        let out = ws.path().join("out");
        let json = ws.path().join("means.json");
        let args = parse(&[
            "--runs",
            "7",
            "--dt",
            "0.1,0.5",
            "--dt",
            "0.5",
            "--env",
            "custom",
            "--env",
            "motivating",
            "--selector",
            "mdp",
            "--selector",
            "mdp-lookahead",
            "--selector",
            "mdp",
            "--jobs",
            "3",
            "--iterations",
            "200",
            "--json",
            json.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .unwrap();
        let plan = args.resolve(ws.path(), 8).unwrap();
        assert_eq!(plan.runs, 7);
        assert_eq!(plan.dts, vec![0.1, 0.5]);
        assert_eq!(
            plan.envs
                .iter()
                .map(|e| e.name.as_str())
                .collect::<Vec<_>>(),
            ["custom", "motivating"]
        );
        assert_eq!(
            plan.selectors,
            vec![SelectorKind::Mdp, SelectorKind::MdpLookahead]
        );
        assert_eq!((plan.jobs, plan.iterations), (3, Some(200)));
        assert_eq!((plan.json, plan.out), (Some(json), out));
        let fixtures = ws.path().join("fixtures");
        let plan = parse(&["--fixtures", fixtures.to_str().unwrap(), "--env", "custom"])
            .unwrap()
            .resolve(Path::new("/nonexistent"), 1)
            .unwrap();
        assert_eq!(plan.envs[0].problem, fixtures.join("custom/problem.toml"));
    }

    #[test]
    fn variants_and_the_statement_check_are_parsed() {
        let ws = workspace(&[]);
        let plan = parse(&[
            "--variant",
            "no-shortcut",
            "--variant",
            "reversed-edges",
            "--variant",
            "no-shortcut",
            "--check-statements",
        ])
        .unwrap()
        .resolve(ws.path(), 1)
        .unwrap();
        assert_eq!(
            plan.variants,
            vec![Variant::NoShortcut, Variant::ReversedEdges]
        );
        assert!(plan.check_statements);
        let all = parse(&["--variant", "range-0.05", "--variant", "all"])
            .unwrap()
            .resolve(ws.path(), 1)
            .unwrap();
        assert_eq!(
            all.variants,
            vec![
                Variant::Range005,
                Variant::AnyChain,
                Variant::NoShortcut,
                Variant::Range02,
                Variant::ReversedEdges
            ]
        );
        assert!(parse(&["--variant", "range-1"]).is_err());
    }

    #[test]
    fn bad_values_are_rejected_by_the_parser() {
        for bad in [
            &["--runs", "0"][..],
            &["--dt", "0"],
            &["--dt", "-1"],
            &["--dt", "abc"],
            &["--dt", "inf"],
            &["--selector", "astar"],
            &["--env", "../etc"],
            &["--env", ""],
            &["--jobs", "0"],
            &["--iterations", "0"],
            &["--bogus"],
        ] {
            assert!(parse(bad).is_err(), "{bad:?} should be rejected");
        }
    }

    #[test]
    fn unusable_paths_are_usage_errors() {
        let ws = workspace(&[]);
        let missing = parse(&["--env", "nowhere"])
            .unwrap()
            .resolve(ws.path(), 1)
            .unwrap_err();
        assert!(
            missing.to_string().contains("nowhere") && missing.to_string().contains("problem.toml"),
            "{missing}"
        );
        assert_eq!(missing.exit_code(), 2);

        let json_dir = parse(&["--json", ws.path().to_str().unwrap()])
            .unwrap()
            .resolve(ws.path(), 1)
            .unwrap_err();
        assert!(
            json_dir.to_string().contains("is a directory"),
            "{json_dir}"
        );
        assert_eq!(json_dir.exit_code(), 2);

        let json_orphan = ws.path().join("no/such/dir/x.json");
        let err = parse(&["--json", json_orphan.to_str().unwrap()])
            .unwrap()
            .resolve(ws.path(), 1)
            .unwrap_err();
        assert!(err.to_string().contains("does not exist"), "{err}");

        let file = ws.path().join("a-file");
        std::fs::write(&file, "mine").unwrap();
        let err = parse(&["--out", file.to_str().unwrap()])
            .unwrap()
            .resolve(ws.path(), 1)
            .unwrap_err();
        assert!(err.to_string().contains("not a directory"), "{err}");
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
    }
}
