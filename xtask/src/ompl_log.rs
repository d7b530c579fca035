//! OMPL's benchmark log format, so that OMPL's `ompl_benchmark_statistics.py` turns a repro's or
//! a sweep's runs into the SQLite database that Planner Arena plots.
//!
//! One log file is one *experiment* (here: one environment or problem at one Δt); each selector
//! is one *planner* of it, and each run one line of the planner's run table with the properties
//! `time REAL` (motion-planning seconds), `memory REAL` (MB), `solved BOOLEAN`, `prob REAL`,
//! `length REAL`, `pct REAL` (ms in SelectPossibleTaskPath) and `slices INTEGER`. A property
//! without a value (prob and length of an unsolved run) is an empty field, which the script
//! stores as NULL.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::atomic::Staged;
use crate::outputs::optional;

/// The properties of every run, in the order of their values on a run line.
pub const PROPERTIES: [&str; 7] = [
    "time REAL",
    "memory REAL",
    "solved BOOLEAN",
    "prob REAL",
    "length REAL",
    "pct REAL",
    "slices INTEGER",
];

/// One run's properties.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRun {
    /// Motion-planning time, s.
    pub time: f64,
    /// Exploration memory, MB.
    pub memory: f64,
    /// Whether a solution was found.
    pub solved: bool,
    /// The solution's probability of feasibility.
    pub prob: Option<f64>,
    /// The solution's length.
    pub length: Option<f64>,
    /// Time in SelectPossibleTaskPath, ms.
    pub pct: f64,
    /// Motion-planning slices.
    pub slices: u64,
}

/// One experiment: an environment at one Δt, its runs per selector.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// Name, one token (spaces would be cut by the reader): also the log's file name.
    pub name: String,
    /// Free text describing the set-up (problem file, budget, records).
    pub setup: String,
    /// MaxT, s.
    pub time_limit: f64,
    /// Runs per selector.
    pub runs_per_planner: u32,
    /// Seconds spent on the experiment's runs (their motion-planning times summed).
    pub total_time: f64,
    /// Per selector (its name), its runs in run order.
    pub planners: Vec<(String, Vec<LogRun>)>,
}

/// Where and when the logs were written, as their header says.
#[derive(Debug, Clone, PartialEq)]
pub struct Host {
    /// The machine's name, one token.
    pub hostname: String,
    /// The start date, free text.
    pub date: String,
}

impl Host {
    /// This machine now: the kernel's host name (or `HOSTNAME`), the UTC date.
    pub fn current() -> Host {
        let hostname = std::fs::read_to_string("/proc/sys/kernel/hostname")
            .ok()
            .or_else(|| std::env::var("HOSTNAME").ok())
            .map(|h| h.split_whitespace().collect::<Vec<_>>().join("-"))
            .filter(|h| !h.is_empty())
            .unwrap_or_else(|| "unknown".into());
        let seconds = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        Host {
            hostname,
            date: utc_date(seconds),
        }
    }
}

/// `YYYY-MM-DD HH:MM:SS UTC` of a Unix time (the civil-from-days conversion of the proleptic
/// Gregorian calendar).
fn utc_date(seconds: u64) -> String {
    let days = i64::try_from(seconds / 86_400).unwrap_or(0);
    let rem = seconds % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02} UTC",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// The log text of one experiment.
pub fn render(experiment: &Experiment, host: &Host) -> String {
    let mut out = String::new();
    let e = experiment;
    let _ = writeln!(out, "stamp version {}", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(out, "Experiment {}", e.name);
    let _ = writeln!(out, "Running on {}", host.hostname);
    let _ = writeln!(out, "Starting at {}", host.date);
    // The set-up block ends at a line starting with `|>>>`: no set-up line may.
    let _ = writeln!(
        out,
        "<<<|\n{}\n|>>>",
        e.setup.trim_end().replace("\n|>>>", "\n |>>>")
    );
    // Every run has its own seed (recorded in runs.csv); the experiment has none.
    let _ = writeln!(out, "0 is the random seed");
    let _ = writeln!(out, "{} seconds per run", e.time_limit);
    let _ = writeln!(out, "0 MB per run");
    let _ = writeln!(out, "{} runs per planner", e.runs_per_planner);
    let _ = writeln!(out, "{} seconds spent to collect the data", e.total_time);
    let _ = writeln!(out, "0 enum types");
    let _ = writeln!(out, "{} planners", e.planners.len());
    for (planner, runs) in &e.planners {
        let _ = writeln!(out, "{planner}\n0 common properties");
        let _ = writeln!(out, "{} properties for each run", PROPERTIES.len());
        for property in PROPERTIES {
            let _ = writeln!(out, "{property}");
        }
        let _ = writeln!(out, "{} runs", runs.len());
        for r in runs {
            let _ = writeln!(
                out,
                "{}; {}; {}; {}; {}; {}; {}; ",
                r.time,
                r.memory,
                u8::from(r.solved),
                optional(r.prob),
                optional(r.length),
                r.pct,
                r.slices
            );
        }
        out.push_str(".\n");
    }
    out
}

/// An experiment's name from its environment and Δt: one token, safe as a file name.
pub fn experiment_name(env: &str, dt: f64) -> String {
    let clean: String = env
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("{clean}-dt{dt}")
}

/// Stages `DIR/<experiment>.log` for every experiment (written when `staged` is committed),
/// creating `dir`.
pub fn stage_logs(
    staged: &mut Staged,
    dir: &Path,
    experiments: &[Experiment],
    host: &Host,
) -> Result<(), (PathBuf, std::io::Error)> {
    std::fs::create_dir_all(dir).map_err(|e| (dir.to_path_buf(), e))?;
    for e in experiments {
        staged.write(
            &dir.join(format!("{}.log", e.name)),
            render(e, host).as_bytes(),
        )?;
    }
    Ok(())
}

/// The tests that OMPL's own script reads the logs (it is not part of this repository: it is
/// found through `OMPL_BENCHMARK_STATISTICS`, or as `ompl_benchmark_statistics.py` on `PATH`).
#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn run(solved: bool, time: f64) -> LogRun {
        LogRun {
            time,
            memory: 0.5,
            solved,
            prob: solved.then_some(0.46),
            length: solved.then_some(56.5),
            pct: 0.25,
            slices: 12,
        }
    }

    fn experiment() -> Experiment {
        Experiment {
            name: experiment_name("office 1", 0.5),
            setup: "problem fixtures/office1/problem.toml\n|>>> tricky".into(),
            time_limit: 120.0,
            runs_per_planner: 2,
            total_time: 3.5,
            planners: vec![
                ("dijkstra".into(), vec![run(true, 1.0), run(false, 2.0)]),
                ("mdp".into(), vec![run(true, 0.25), run(true, 0.25)]),
            ],
        }
    }

    fn host() -> Host {
        Host {
            hostname: "h".into(),
            date: utc_date(1_781_510_400),
        }
    }

    #[test]
    fn dates_are_civil_utc() {
        assert_eq!(utc_date(0), "1970-01-01 00:00:00 UTC");
        assert_eq!(utc_date(951_782_400 + 3661), "2000-02-29 01:01:01 UTC");
        assert_eq!(utc_date(1_781_510_400), "2026-06-15 08:00:00 UTC");
    }

    #[test]
    fn the_log_has_ompl_s_layout() {
        let text = render(&experiment(), &host());
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            format!("stamp version {}", env!("CARGO_PKG_VERSION"))
        );
        assert_eq!(lines[1], "Experiment office_1-dt0.5");
        assert_eq!(
            lines[2..4],
            ["Running on h", "Starting at 2026-06-15 08:00:00 UTC"]
        );
        assert_eq!(
            lines[4..8],
            [
                "<<<|",
                "problem fixtures/office1/problem.toml",
                " |>>> tricky",
                "|>>>"
            ]
        );
        assert_eq!(
            lines[8..15],
            [
                "0 is the random seed",
                "120 seconds per run",
                "0 MB per run",
                "2 runs per planner",
                "3.5 seconds spent to collect the data",
                "0 enum types",
                "2 planners",
            ]
        );
        assert_eq!(
            lines[15..18],
            [
                "dijkstra",
                "0 common properties",
                "7 properties for each run"
            ]
        );
        assert_eq!(lines[18..25], PROPERTIES);
        assert_eq!(
            lines[25..28],
            [
                "2 runs",
                "1; 0.5; 1; 0.46; 56.5; 0.25; 12; ",
                "2; 0.5; 0; ; ; 0.25; 12; "
            ]
        );
        assert_eq!(lines[28], ".");
        assert_eq!(lines[29], "mdp");
        assert_eq!(*lines.last().unwrap(), ".");
    }

    /// OMPL's `ompl_benchmark_statistics.py`, if this machine has it.
    pub(crate) fn ompl_script() -> Option<PathBuf> {
        if let Some(path) = std::env::var_os("OMPL_BENCHMARK_STATISTICS").map(PathBuf::from) {
            return path.is_file().then_some(path);
        }
        std::env::split_paths(&std::env::var_os("PATH")?)
            .map(|dir| dir.join("ompl_benchmark_statistics.py"))
            .find(|p| p.is_file())
    }

    /// Runs OMPL's script on `logs` into `db` and returns `SELECT COUNT(*)` of its runs table per
    /// planner name, or `None` (after printing SKIPPED) without python3 or the script.
    pub(crate) fn ompl_rows(logs: &[PathBuf], db: &Path) -> Option<Vec<(String, i64)>> {
        let python = std::process::Command::new("python3")
            .arg("--version")
            .output();
        let Some(script) = ompl_script().filter(|_| python.is_ok_and(|o| o.status.success()))
        else {
            println!(
                "SKIPPED: python3 or OMPL's ompl_benchmark_statistics.py (set OMPL_BENCHMARK_STATISTICS) is missing"
            );
            return None;
        };
        let out = std::process::Command::new("python3")
            .arg(&script)
            .arg("-d")
            .arg(db)
            .args(logs)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}: {}",
            script.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        let query = "import sqlite3, sys\n\
            c = sqlite3.connect(sys.argv[1])\n\
            for name, n in c.execute('SELECT p.name, COUNT(*) FROM runs r JOIN plannerConfigs p ON r.plannerid = p.id GROUP BY p.name ORDER BY p.name'):\n    print(name, n)\n";
        let out = std::process::Command::new("python3")
            .args(["-c", query])
            .arg(db)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        Some(
            String::from_utf8_lossy(&out.stdout)
                .lines()
                .filter_map(|l| {
                    l.split_once(' ')
                        .map(|(a, b)| (a.to_string(), b.parse().unwrap()))
                })
                .collect(),
        )
    }

    #[test]
    fn ompl_s_script_reads_the_logs_into_one_row_per_run() {
        let dir = tempfile::tempdir().unwrap();
        let mut staged = Staged::default();
        stage_logs(
            &mut staged,
            &dir.path().join("logs"),
            &[experiment()],
            &host(),
        )
        .unwrap();
        let written = staged.commit().unwrap();
        let Some(rows) = ompl_rows(&written, &dir.path().join("b.db")) else {
            return;
        };
        assert_eq!(rows, [("dijkstra".to_string(), 2), ("mdp".to_string(), 2)]);
    }

    #[test]
    fn a_quick_repro_s_logs_give_one_row_per_run_in_ompl_s_database() {
        use clap::Parser as _;
        let dir = tempfile::tempdir().unwrap();
        let (out, logs) = (dir.path().join("out"), dir.path().join("logs"));
        let cli = crate::cli::Cli::try_parse_from([
            "xtask",
            "repro",
            "--quick",
            "--env",
            "motivating",
            "--out",
            out.to_str().unwrap(),
            "--ompl-log",
            logs.to_str().unwrap(),
        ])
        .unwrap();
        let crate::cli::Command::Repro(args) = cli.command else {
            panic!("not a repro")
        };
        let plan = args.resolve(&crate::cli::workspace_root(), 2).unwrap();
        crate::repro::execute(&plan, &crate::backend::StampCore::new(plan.records)).unwrap();
        let log = logs.join("motivating-dt0.5.log");
        let text = std::fs::read_to_string(&log).unwrap();
        assert_eq!(text.matches(" runs\n").count(), 2, "{text}");
        let Some(rows) = ompl_rows(&[log], &dir.path().join("b.db")) else {
            return;
        };
        assert_eq!(rows, [("dijkstra".to_string(), 3), ("mdp".to_string(), 3)]);
    }
}
