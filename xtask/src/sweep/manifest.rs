//! `sweep.json`: the settings a sweep ran with, its shard, and the runs that failed, written
//! beside `runs.csv` so that merge can tell whether shards belong together and are complete.

use serde::{Deserialize, Serialize};
use stamp_core::{RecordsMode, SelectorKind};

use super::shard::{JobKey, Shard, work_list};

/// The version of the `sweep.json` layout.
pub const FORMAT: u32 = 1;

/// A problem of the sweep.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ProblemEntry {
    /// Its name (file stem, or directory name for `problem.toml`).
    pub name: String,
    /// The file, as found from the command line (informative; merge ignores it, since shards
    /// may run from different directories).
    pub path: String,
    /// FNV-1a 64 of the file's bytes, in hex, so that shards run on different versions of a
    /// problem are told apart.
    pub fingerprint: String,
}

/// How long each motion-planning slice is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "kebab-case")]
pub enum SliceBudget {
    /// Each problem's own parameters (`--iterations` and `--dt` absent).
    Problem,
    /// `--iterations N`: N planner iterations per slice, Δt from each problem (nominal).
    Iterations {
        /// Iterations per slice.
        iterations: u64,
    },
    /// `--dt S`: wall-clock slices of S seconds.
    WallClock {
        /// Slice length, s.
        dt: f64,
    },
}

/// Everything that decides what a sweep computes; shards of one sweep have equal settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Problems, sorted by name.
    pub problems: Vec<ProblemEntry>,
    /// Selectors, in `SelectorKind::ALL` order.
    pub selectors: Vec<SelectorKind>,
    /// Runs per problem and selector (seeds 1 to runs).
    pub runs: u32,
    /// The slice budget.
    pub budget: SliceBudget,
    /// `--max-time`, s; `None` for each problem's MaxT.
    pub max_time: Option<f64>,
    /// `--records`; `None` for each problem's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub records: Option<RecordsMode>,
}

impl Settings {
    /// The problems' names, in order.
    pub fn problem_names(&self) -> Vec<String> {
        self.problems.iter().map(|p| p.name.clone()).collect()
    }

    /// Calls `f` with the whole work list (borrowing the names needs a scope).
    pub fn with_work_list<T>(&self, f: impl FnOnce(&[JobKey<'_>]) -> T) -> T {
        let names = self.problem_names();
        f(&work_list(&names, &self.selectors, self.runs))
    }

    /// The first setting in which `other` differs from `self`, as "what: ours vs theirs";
    /// problem paths are ignored.
    pub fn difference(&self, other: &Settings) -> Option<String> {
        let (names, theirs) = (self.problem_names(), other.problem_names());
        if names != theirs {
            return Some(format!("problems: {} vs {}", json(&names), json(&theirs)));
        }
        if let Some((changed, _)) = self
            .problems
            .iter()
            .zip(&other.problems)
            .find(|(a, b)| a.fingerprint != b.fingerprint)
        {
            return Some(format!("problem {}: the files differ", changed.name));
        }
        // Comparing through the JSON text makes the message read like the files.
        let fields = [
            ("selectors", json(&self.selectors), json(&other.selectors)),
            ("runs", json(&self.runs), json(&other.runs)),
            ("budget", json(&self.budget), json(&other.budget)),
            ("max_time", json(&self.max_time), json(&other.max_time)),
            ("records", json(&self.records), json(&other.records)),
        ];
        fields
            .into_iter()
            .find(|(_, a, b)| a != b)
            .map(|(name, a, b)| format!("{name}: {a} vs {b}"))
    }
}

fn json<T: Serialize>(value: &T) -> String {
    serde_json::to_string(value).unwrap_or_else(|e| e.to_string())
}

/// A run that ended in an error instead of a report.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunFailure {
    /// Problem name.
    pub problem: String,
    /// Selector.
    pub selector: SelectorKind,
    /// Run number, from 0.
    pub run: u32,
    /// Seed.
    pub seed: u64,
    /// What went wrong.
    pub message: String,
}

impl RunFailure {
    /// The run's place in the sweep's work list.
    pub fn job(&self) -> JobKey<'_> {
        JobKey {
            problem: &self.problem,
            selector: self.selector,
            run: self.run,
        }
    }
}

/// The contents of `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Layout version, [`FORMAT`].
    pub format: u32,
    /// What the sweep computes.
    pub settings: Settings,
    /// The shard these outputs hold; `None` for a whole (or merged) sweep.
    pub shard: Option<Shard>,
    /// Runs that failed, in work-list order.
    pub failures: Vec<RunFailure>,
}

impl Manifest {
    /// The file's text.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        let mut text = serde_json::to_string_pretty(self)?;
        text.push('\n');
        Ok(text)
    }

    /// Reads a `sweep.json`; `file` names it in messages.
    pub fn parse(text: &str, file: &str) -> Result<Manifest, String> {
        let manifest: Manifest =
            serde_json::from_str(text).map_err(|e| format!("{file}:{}: {e}", e.line()))?;
        if manifest.format != FORMAT {
            return Err(format!(
                "{file}: format {} is not the {FORMAT} this program reads",
                manifest.format
            ));
        }
        Ok(manifest)
    }
}

/// FNV-1a 64 of `bytes`, as 16 hex digits.
pub fn fingerprint(bytes: &[u8]) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        hash ^= u64::from(*b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{hash:016x}")
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Settings over problems `names` with fake fingerprints.
    pub(crate) fn settings(names: &[&str], selectors: &[SelectorKind], runs: u32) -> Settings {
        Settings {
            problems: names
                .iter()
                .map(|n| ProblemEntry {
                    name: n.to_string(),
                    path: format!("problems/{n}.toml"),
                    fingerprint: fingerprint(n.as_bytes()),
                })
                .collect(),
            selectors: selectors.to_vec(),
            runs,
            budget: SliceBudget::Iterations { iterations: 1000 },
            max_time: None,
            records: None,
        }
    }

    #[test]
    fn fingerprint_is_fnv1a() {
        assert_eq!(fingerprint(b"a"), "af63dc4c8601ec8c");
        assert_eq!(fingerprint(b""), "cbf29ce484222325");
    }

    #[test]
    fn manifest_round_trips() {
        let manifest = Manifest {
            format: FORMAT,
            settings: Settings {
                budget: SliceBudget::WallClock { dt: 0.1 },
                max_time: Some(30.0),
                ..settings(&["a", "b"], &SelectorKind::ALL, 3)
            },
            shard: Some(Shard { index: 2, count: 3 }),
            failures: vec![RunFailure {
                problem: "a".into(),
                selector: SelectorKind::Mdp,
                run: 1,
                seed: 2,
                message: "boom".into(),
            }],
        };
        let text = manifest.to_json().unwrap();
        assert!(text.contains("\"mode\": \"wall-clock\""), "{text}");
        assert!(text.contains("\"mdp-lookahead\""), "{text}");
        assert_eq!(Manifest::parse(&text, "sweep.json").unwrap(), manifest);
        let err =
            Manifest::parse(&text.replace("\"format\": 1", "\"format\": 9"), "s.json").unwrap_err();
        assert!(err.contains("format 9"), "{err}");
        let err = Manifest::parse("{\n\"format\": 1,\n", "s.json").unwrap_err();
        assert!(err.starts_with("s.json:3:"), "{err}");
    }

    #[test]
    fn differences_name_the_setting() {
        let base = settings(&["a", "b"], &SelectorKind::ALL, 3);
        let mut moved = base.clone();
        moved.problems[0].path = "elsewhere/a.toml".into();
        assert_eq!(base.difference(&moved), None);
        let runs = Settings {
            runs: 5,
            ..base.clone()
        };
        assert_eq!(base.difference(&runs).unwrap(), "runs: 3 vs 5");
        let budget = Settings {
            budget: SliceBudget::Problem,
            ..base.clone()
        };
        assert!(base.difference(&budget).unwrap().starts_with("budget: "));
        let fewer = settings(&["a"], &SelectorKind::ALL, 3);
        assert_eq!(
            base.difference(&fewer).unwrap(),
            "problems: [\"a\",\"b\"] vs [\"a\"]"
        );
        let mut edited = base.clone();
        edited.problems[1].fingerprint = fingerprint(b"changed");
        assert_eq!(
            base.difference(&edited).unwrap(),
            "problem b: the files differ"
        );
    }
}
