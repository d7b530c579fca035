//! `cargo xtask fuzz`: mutates the fixtures (problem TOML, MDP JSON, URDF, SRDF, PNG maps) and
//! runs the `stamp` command that loads each mutated input (a short `stamp solve` with few
//! iterations for problems and maps, `stamp mdp`, `stamp robot` or a solve naming the robot),
//! asserting that it ends with exit status 0, 1 or 2 (2 with a message), without a panic, an
//! internal error, a signal or a hang.
//!
//! Case `i` of a run with seed `s` draws from its own random stream ([`mutate::case_rng`]), so
//! any case is repeated alone with `--case i`, and a run is the same for any `--jobs`. Every
//! failing case is kept in `OUT/failures/case-<i>/` with its input, the files beside it, the
//! command line and the command's standard error. Regression inputs of fixed findings live in
//! `fixtures/tests/bad/` ([`regressions`]).

mod mutate;
mod regressions;
mod target;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use clap::Args;
use rand::RngExt;
use rayon::prelude::*;

use self::target::{CaseOutcome, Companions, Ending, Kind, Runner, Seed};
use crate::atomic::Staged;

/// Options of `cargo xtask fuzz`.
#[derive(Debug, Clone, Args)]
pub struct FuzzArgs {
    /// Cases to run.
    #[arg(long, default_value_t = 1000)]
    pub cases: u64,
    /// Seed of the run: the same seed gives the same cases.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Run only case I of the run (to repeat a failure).
    #[arg(long = "case", value_name = "I", conflicts_with = "cases")]
    pub case: Option<u64>,
    /// Worker threads (each runs one `stamp` process at a time) [default: the number of cores].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub jobs: Option<u64>,
    /// Planner iterations per slice of each solve.
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u64).range(1..))]
    pub iterations: u64,
    /// Seconds after which a case counts as a hang.
    #[arg(long, default_value_t = 10.0)]
    pub timeout: f64,
    /// The `stamp` binary [default: WORKSPACE/target/debug/stamp, built if absent].
    #[arg(long, value_name = "FILE")]
    pub stamp: Option<PathBuf>,
    /// Output directory: failures/ and summary.md [default: WORKSPACE/target/fuzz].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Why a fuzz run failed.
#[derive(Debug, thiserror::Error)]
pub enum FuzzError {
    /// The command line or the fixtures are unusable.
    #[error("{0}")]
    Usage(String),
    /// A file could not be written or a process not started.
    #[error("{path}: {source}", path = path.display())]
    Io {
        /// The file, directory or program.
        path: PathBuf,
        /// The system's reason.
        source: std::io::Error,
    },
    /// Some cases failed; they are kept under the output directory.
    #[error("{failed} of {cases} cases failed ({distinct} distinct findings); see {}", summary.display())]
    Findings {
        /// Failed cases.
        failed: usize,
        /// Cases run.
        cases: usize,
        /// Distinct findings.
        distinct: usize,
        /// The summary file.
        summary: PathBuf,
    },
}

impl FuzzError {
    /// 2 for bad usage, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            FuzzError::Usage(_) => 2,
            _ => 1,
        }
    }
}

/// The `stamp` binary: `--stamp`, or the workspace's debug build, built first if absent.
fn stamp_binary(given: Option<&PathBuf>, workspace: &Path) -> Result<PathBuf, FuzzError> {
    if let Some(path) = given {
        return if path.is_file() {
            Ok(path.clone())
        } else {
            Err(FuzzError::Usage(format!(
                "--stamp {}: no such file",
                path.display()
            )))
        };
    }
    regressions::build_stamp(workspace).map_err(FuzzError::Usage)
}

/// One case: which seed input, mutated how, run how.
struct Case {
    run_seed: u64,
    index: u64,
    seed: usize,
    input: Vec<u8>,
    robot_via_problem: bool,
}

/// Draws case `index`: a kind (problems most often), one of its seeds, a mutation.
fn draw(seeds: &[Seed], run_seed: u64, index: u64) -> Case {
    let mut rng = mutate::case_rng(run_seed, index);
    let kind = match rng.random_range(0..20u32) {
        0..=7 => Kind::Problem,
        8..=11 => Kind::Mdp,
        12..=14 => Kind::Urdf,
        15..=16 => Kind::Srdf,
        _ => Kind::Png,
    };
    let of_kind: Vec<usize> = (0..seeds.len())
        .filter(|&i| seeds[i].kind == kind)
        .collect();
    let seed = of_kind[rng.random_range(0..of_kind.len())];
    let input = mutate::mutate(kind.format(), &seeds[seed].bytes, &mut rng);
    Case {
        run_seed,
        index,
        seed,
        input,
        robot_via_problem: rng.random_bool(0.5),
    }
}

/// A failed case, kept.
#[derive(Debug, Clone)]
struct Finding {
    case: u64,
    seed_name: String,
    kind: Kind,
    command: String,
    outcome: CaseOutcome,
}

/// What groups failures into distinct findings: the ending, the kind and the panic's location
/// or the message's first line with its numbers blanked.
fn signature(finding: &Finding) -> String {
    let stderr = &finding.outcome.stderr;
    let detail = match stderr.find("panicked at ") {
        Some(at) => stderr[at..].lines().next().unwrap_or_default().to_string(),
        None => stderr
            .lines()
            .find(|l| !l.trim().is_empty())
            .unwrap_or_default()
            .chars()
            .map(|c| if c.is_ascii_digit() { '#' } else { c })
            .take(160)
            .collect::<String>()
            // Numbers of any length (thread ids, values) look alike.
            .split('#')
            .filter(|part| !part.is_empty())
            .collect::<Vec<_>>()
            .join("#"),
    };
    format!(
        "{} of {:?} ({}): {detail}",
        finding.outcome.ending.label(),
        finding.kind,
        finding.command.split(' ').nth(1).unwrap_or_default()
    )
}

/// Runs one case in `work/case-<i>`; a failure is moved to `failures/case-<i>`.
fn run_case(
    case: &Case,
    seeds: &[Seed],
    companions: &Companions,
    runner: &Runner,
    out: &Path,
) -> Result<(Ending, f64, Option<Finding>), FuzzError> {
    let seed = &seeds[case.seed];
    let name = format!("case-{}", case.index);
    let work = out.join("work").join(&name);
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| FuzzError::Io { path, source }
    };
    let args = target::prepare(
        &work,
        seed.kind,
        &case.input,
        companions,
        case.robot_via_problem,
        runner.iterations,
    )
    .map_err(io(&work))?;
    let outcome = runner.run(&work, &args).map_err(io(&runner.stamp))?;
    let ending = outcome.ending.clone();
    if !ending.is_failure() {
        std::fs::remove_dir_all(&work).map_err(io(&work))?;
        return Ok((ending, outcome.seconds, None));
    }
    let failures = out.join("failures");
    std::fs::create_dir_all(&failures).map_err(io(&failures))?;
    let kept = failures.join(&name);
    let _ = std::fs::remove_dir_all(&kept);
    std::fs::rename(&work, &kept).map_err(io(&kept))?;
    let command = format!("stamp {}", args.join(" "));
    let note = format!(
        "# {} — mutated from {}\ncd {} && {} {}\n# {}\n",
        ending.label(),
        seed.name,
        kept.display(),
        runner.stamp.display(),
        args.join(" "),
        format_args!(
            "repeat with: cargo xtask fuzz --seed {} --case {}",
            case.run_seed, case.index
        ),
    );
    std::fs::write(kept.join("command.txt"), note).map_err(io(&kept))?;
    std::fs::write(kept.join("stderr.txt"), &outcome.stderr).map_err(io(&kept))?;
    Ok((
        ending,
        outcome.seconds,
        Some(Finding {
            case: case.index,
            seed_name: seed.name.clone(),
            kind: seed.kind,
            command,
            outcome,
        }),
    ))
}

/// One case's kind, ending, seconds and finding.
type CaseResult = Result<(Kind, Ending, f64, Option<Finding>), FuzzError>;

/// The tallies of a run.
#[derive(Debug, Default)]
struct Tally {
    endings: BTreeMap<String, u64>,
    kinds: BTreeMap<String, u64>,
    findings: Vec<Finding>,
    /// The slowest case that did not hang: (seconds, case).
    slowest: (f64, u64),
}

/// The markdown summary: counts by ending and kind, then each distinct finding once with the
/// number of cases that hit it and one case to look at.
fn summary(args: &FuzzArgs, tally: &Tally, cases: u64, seconds: f64) -> (String, usize) {
    let mut text = format!(
        "# Fuzz run: seed {}, {cases} cases, {} iterations per slice, timeout {} s, {seconds:.0} s\n\n",
        args.seed, args.iterations, args.timeout
    );
    text.push_str("| ending | cases |\n|---|---:|\n");
    for (ending, n) in &tally.endings {
        let _ = writeln!(text, "| {ending} | {n} |");
    }
    let _ = writeln!(
        text,
        "\nSlowest case that ended by itself: case {} in {:.2} s.",
        tally.slowest.1, tally.slowest.0
    );
    text.push_str("\n| input | cases |\n|---|---:|\n");
    for (kind, n) in &tally.kinds {
        let _ = writeln!(text, "| {kind} | {n} |");
    }
    let mut distinct: BTreeMap<String, Vec<&Finding>> = BTreeMap::new();
    for f in &tally.findings {
        distinct.entry(signature(f)).or_default().push(f);
    }
    let _ = writeln!(text, "\n## {} distinct findings\n", distinct.len());
    for (sig, found) in &distinct {
        let first = found[0];
        let _ = writeln!(
            text,
            "- {sig}\n  {} cases; e.g. case {} (from {}): `{}` — {}",
            found.len(),
            first.case,
            first.seed_name,
            first.command,
            first
                .outcome
                .stderr
                .lines()
                .last()
                .unwrap_or_default()
                .trim()
        );
    }
    (text, distinct.len())
}

impl Tally {
    /// The tallies of `cases`' results, in case order; the first error ends the tally.
    fn of(cases: &[u64], results: Vec<CaseResult>) -> Result<Self, FuzzError> {
        let mut tally = Tally::default();
        for (&index, result) in cases.iter().zip(results) {
            let (kind, ending, seconds, finding) = result?;
            if ending != Ending::Hang && seconds > tally.slowest.0 {
                tally.slowest = (seconds, index);
            }
            *tally.endings.entry(ending.label()).or_default() += 1;
            *tally.kinds.entry(format!("{kind:?}")).or_default() += 1;
            tally.findings.extend(finding);
        }
        Ok(tally)
    }
}

/// Writes the summary whole or not at all.
fn write_summary(path: &Path, text: &str) -> Result<(), FuzzError> {
    let mut staged = Staged::default();
    staged
        .write(path, text.as_bytes())
        .map_err(|(path, source)| FuzzError::Io { path, source })?;
    staged
        .commit()
        .map(drop)
        .map_err(|(path, source)| FuzzError::Io { path, source })
}

/// Runs `cargo xtask fuzz`.
pub fn run(args: &FuzzArgs) -> Result<(), FuzzError> {
    let workspace = crate::cli::workspace_root();
    if !(args.timeout.is_finite() && args.timeout > 0.0) {
        return Err(FuzzError::Usage(format!(
            "--timeout {} must be a positive number of seconds",
            args.timeout
        )));
    }
    let (seeds, companions) = target::corpus(&workspace).map_err(FuzzError::Usage)?;
    let runner = Runner {
        stamp: stamp_binary(args.stamp.as_ref(), &workspace)?,
        iterations: args.iterations,
        timeout: Duration::from_secs_f64(args.timeout),
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| workspace.join("target/fuzz"));
    let cases: Vec<u64> = match args.case {
        Some(i) => vec![i],
        None => (0..args.cases).collect(),
    };
    let threads = args.jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, usize::from),
        |j| usize::try_from(j).unwrap_or(usize::MAX),
    );
    eprintln!(
        "fuzz: {} cases from {} fixtures, seed {}, on {threads} threads, with {}",
        cases.len(),
        seeds.len(),
        args.seed,
        runner.stamp.display()
    );
    let started = Instant::now();
    let done = AtomicU64::new(0);
    let results: Vec<CaseResult> = crate::sweep::in_pool(threads, || {
        cases
            .par_iter()
            .map(|&index| {
                let case = draw(&seeds, args.seed, index);
                let kind = seeds[case.seed].kind;
                let (ending, seconds, finding) =
                    run_case(&case, &seeds, &companions, &runner, &out)?;
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                if n.is_multiple_of(1000) {
                    eprintln!("fuzz: {n} cases, {:.0} s", started.elapsed().as_secs_f64());
                }
                if let Some(f) = &finding {
                    eprintln!("fuzz: case {index}: {}", signature(f));
                }
                Ok((kind, ending, seconds, finding))
            })
            .collect()
    });
    let tally = Tally::of(&cases, results)?;
    let _ = std::fs::remove_dir(out.join("work"));
    let (text, distinct) = summary(
        args,
        &tally,
        cases.len() as u64,
        started.elapsed().as_secs_f64(),
    );
    let summary_path = out.join("summary.md");
    write_summary(&summary_path, &text)?;
    println!("{text}");
    if tally.findings.is_empty() {
        Ok(())
    } else {
        Err(FuzzError::Findings {
            failed: tally.findings.len(),
            cases: cases.len(),
            distinct,
            summary: summary_path,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_are_drawn_the_same_whatever_the_order() {
        let (seeds, _) = target::corpus(&crate::cli::workspace_root()).unwrap();
        let forward: Vec<(usize, Vec<u8>)> = (0..40)
            .map(|i| draw(&seeds, 9, i))
            .map(|c| (c.seed, c.input))
            .collect();
        let backward: Vec<(usize, Vec<u8>)> = (0..40)
            .rev()
            .map(|i| draw(&seeds, 9, i))
            .map(|c| (c.seed, c.input))
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect();
        assert_eq!(forward, backward);
        let kinds: std::collections::HashSet<Kind> = (0..200)
            .map(|i| seeds[draw(&seeds, 9, i).seed].kind)
            .collect();
        assert_eq!(kinds.len(), 5, "{kinds:?}");
    }

    #[test]
    fn findings_are_grouped_by_panic_location_or_message_shape() {
        let finding = |stderr: &str, ending: Ending| Finding {
            case: 0,
            seed_name: "s".into(),
            kind: Kind::Problem,
            command: "stamp solve problem.toml".into(),
            outcome: CaseOutcome {
                ending,
                stderr: stderr.into(),
                seconds: 0.0,
            },
        };
        let [a, b] = [
            "thread 'main' panicked at crates/a.rs:3:5:\nindex out of bounds",
            "note\nthread 'main' panicked at crates/a.rs:3:5:\nother",
        ]
        .map(|stderr| finding(stderr, Ending::Panic));
        assert_eq!(signature(&a), signature(&b));
        assert!(
            signature(&a).contains("crates/a.rs:3:5"),
            "{}",
            signature(&a)
        );
        let [c, d] = [
            "internal error: component 0 = -5 outside [0, 8]",
            "internal error: component 2 = -17 outside [0, 9]",
        ]
        .map(|stderr| finding(stderr, Ending::Internal));
        assert_eq!(signature(&c), signature(&d));
        assert_ne!(signature(&a), signature(&c));
    }
}
