//! `--reports DIR` of `repro` and `sweep`: the HTML run report (`stamp_figures::run_report`)
//! of the runs `--report-runs` chooses, one file per run.

use std::path::{Path, PathBuf};

use stamp_core::SelectorKind;

use crate::atomic::Staged;

/// `--report-runs` when not given: every run without a solution and the first run of each
/// group.
pub const DEFAULT_REPORT_RUNS: &str = "failed,first";

/// The `--report-runs` help, shared by both chores.
pub const REPORT_RUNS_HELP: &str = "Which runs --reports writes, comma-separated: `failed` \
(every run without a solution), `first` (the first run of each environment × selector × Δt), \
`all`. With `failed` or `all` every run keeps its log (whether a run fails is known only at its \
end); the log changes nothing of a run [default: failed,first]";

/// Which runs get a report, parsed from `--report-runs`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ReportRuns {
    failed: bool,
    first: bool,
    all: bool,
}

impl ReportRuns {
    /// A comma-separated list of `failed`, `first` and `all`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut runs = ReportRuns::default();
        for item in text.split(',').map(str::trim) {
            match item {
                "failed" => runs.failed = true,
                "first" => runs.first = true,
                "all" => runs.all = true,
                _ => {
                    return Err(format!(
                        "--report-runs: {item:?} is not one of failed, first, all"
                    ));
                }
            }
        }
        Ok(runs)
    }

    /// Whether a run (`first` of its group or not) must keep its run log: one whose report
    /// may be wanted. A run's failure is known only at its end, so `failed` logs every run.
    pub fn logs(self, first: bool) -> bool {
        self.all || self.failed || (self.first && first)
    }

    /// Whether a finished run gets a report.
    pub fn wants(self, first: bool, solved: bool) -> bool {
        self.all || (self.failed && !solved) || (self.first && first)
    }
}

/// `--reports DIR` with its `--report-runs`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Reports {
    /// Where the reports go (created if absent).
    pub dir: PathBuf,
    /// Which runs.
    pub runs: ReportRuns,
}

impl Reports {
    /// `dir` and `runs` of the command line; `dir` may be missing but not a file.
    pub fn new(dir: Option<&Path>, runs: ReportRuns) -> Result<Option<Self>, String> {
        let Some(dir) = dir else { return Ok(None) };
        if dir.exists() && !dir.is_dir() {
            return Err(format!(
                "--reports {} exists and is not a directory",
                dir.display()
            ));
        }
        Ok(Some(Reports {
            dir: dir.to_path_buf(),
            runs,
        }))
    }

    /// The report file of one run: `<env>-<selector>-dt<dt>-seed<seed>.html`.
    pub fn path(&self, env: &str, selector: SelectorKind, dt: f64, seed: u64) -> PathBuf {
        self.dir
            .join(format!("{env}-{}-dt{dt}-seed{seed}.html", selector.name()))
    }

    /// Stages `html`, a run's report, at `path` (a [`Reports::path`]).
    pub fn stage(&self, staged: &mut Staged, path: &Path, html: &str) -> Result<(), String> {
        std::fs::create_dir_all(&self.dir)
            .map_err(|e| format!("cannot create {}: {e}", self.dir.display()))?;
        staged
            .write(path, html.as_bytes())
            .map_err(|(p, e)| format!("cannot write {}: {e}", p.display()))
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Asserts that an HTML page fetches nothing: no external script, style sheet or image, every
    /// `href` and `url(` within the page or a `data:` URL, and every `http://` or `https://` in it
    /// an XML namespace (`www.w3.org`, a name, never loaded).
    pub(crate) fn assert_self_contained(html: &str) {
        assert!(html.starts_with("<!DOCTYPE html>"), "not an HTML page");
        for fetch in ["<script src", "<link", "<img", "<iframe", "@import"] {
            assert!(!html.contains(fetch), "the page loads something: {fetch}");
        }
        for reference in ["href=\"", "url("] {
            for (at, _) in html.match_indices(reference) {
                let target = &html[at + reference.len()..];
                assert!(
                    target.starts_with('#') || target.starts_with("data:"),
                    "the page refers to {}",
                    &target[..target.len().min(60)]
                );
            }
        }
        for scheme in ["http://", "https://"] {
            for (at, _) in html.match_indices(scheme) {
                let rest = &html[at + scheme.len()..];
                assert!(
                    rest.starts_with("www.w3.org/"),
                    "the page names {}",
                    &html[at..(at + 60).min(html.len())]
                );
            }
        }
    }

    #[test]
    fn the_spec_chooses_failed_first_or_all_runs() {
        let default = ReportRuns::parse(DEFAULT_REPORT_RUNS).unwrap();
        assert!(default.wants(true, true) && default.wants(false, false));
        assert!(!default.wants(false, true));
        // Whether a run fails is known at its end: with `failed`, every run keeps its log.
        assert!(default.logs(false));
        let first = ReportRuns::parse("first").unwrap();
        assert!(first.logs(true) && !first.logs(false));
        assert!(!first.wants(false, false));
        let all = ReportRuns::parse(" all ").unwrap();
        assert!(all.wants(false, true) && all.logs(false));
        let bad = ReportRuns::parse("failed,last").unwrap_err();
        assert!(bad.contains("\"last\""), "{bad}");
        assert!(ReportRuns::parse("").is_err());
    }

    #[test]
    fn report_files_are_named_by_environment_selector_dt_and_seed() {
        let reports = Reports::new(Some(Path::new("out")), ReportRuns::default())
            .unwrap()
            .unwrap();
        assert_eq!(
            reports.path("office1", SelectorKind::MdpHalf, 0.5, 7),
            Path::new("out/office1-mdp-half-dt0.5-seed7.html")
        );
        assert_eq!(Reports::new(None, ReportRuns::default()), Ok(None));
        let file = std::env::current_exe().unwrap();
        assert!(Reports::new(Some(&file), ReportRuns::default()).is_err());
    }

    #[test]
    fn a_quick_repro_writes_the_reports_of_the_first_runs() {
        use clap::Parser as _;
        let dir = tempfile::tempdir().unwrap();
        let (out, reports) = (dir.path().join("out"), dir.path().join("reports"));
        let cli = crate::cli::Cli::try_parse_from([
            "xtask",
            "repro",
            "--quick",
            "--runs",
            "2",
            "--env",
            "motivating",
            "--out",
            out.to_str().unwrap(),
            "--reports",
            reports.to_str().unwrap(),
            "--report-runs",
            "first",
        ])
        .unwrap();
        let crate::cli::Command::Repro(args) = cli.command else {
            panic!("not a repro")
        };
        let plan = args.resolve(&crate::cli::workspace_root(), 2).unwrap();
        let output =
            crate::repro::execute(&plan, &crate::backend::StampCore::new(plan.records)).unwrap();
        for selector in [SelectorKind::Dijkstra, SelectorKind::Mdp] {
            let seed = crate::seed::derive_seed("motivating", 0.5, selector, 0);
            let path = reports.join(format!(
                "motivating-{}-dt0.5-seed{seed}.html",
                selector.name()
            ));
            assert!(output.written.contains(&path), "{}", path.display());
            let html = std::fs::read_to_string(&path).unwrap();
            assert_self_contained(&html);
            assert!(html.contains("\"slices\":[{"), "the run kept its log");
        }
        // Run 1 of each group is not a first run.
        assert_eq!(std::fs::read_dir(&reports).unwrap().count(), 2);
    }
}
