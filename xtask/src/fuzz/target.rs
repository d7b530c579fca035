//! The fuzzed inputs and how each is run: the seed corpus (the fixtures), the case directory a
//! mutated input is written into with the files it refers to, the `stamp` command that loads it,
//! and the verdict on how that command ended.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use wait_timeout::ChildExt as _;

use super::mutate::InputFormat;

/// What a seed input is and which command loads it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Kind {
    /// A problem file, run with `stamp solve`.
    Problem,
    /// An MDP file, run with `stamp mdp`.
    Mdp,
    /// A URDF, run with `stamp robot` (or `stamp solve` of a problem naming it).
    Urdf,
    /// An SRDF beside the project's URDF, run like a URDF.
    Srdf,
    /// The PNG map of `fixtures/tests/png-map/png-map.toml`, run with `stamp solve`.
    Png,
}

impl Kind {
    /// The mutations that fit the input.
    pub fn format(self) -> InputFormat {
        match self {
            Kind::Problem => InputFormat::Toml,
            Kind::Mdp => InputFormat::Json,
            Kind::Urdf | Kind::Srdf => InputFormat::Xml,
            Kind::Png => InputFormat::Png,
        }
    }

    /// The name the mutated input is written under in its case directory (and the extension
    /// of its regression file).
    pub fn file_name(self) -> &'static str {
        match self {
            Kind::Problem => "problem.toml",
            Kind::Mdp => "mdp.json",
            Kind::Urdf => "robot.urdf",
            Kind::Srdf => "robot.srdf",
            Kind::Png => "png-map.png",
        }
    }

    /// The kind of a regression file, from its extension.
    #[cfg(test)]
    pub fn of_file(path: &Path) -> Option<Kind> {
        match path.extension()?.to_str()? {
            "toml" => Some(Kind::Problem),
            "json" => Some(Kind::Mdp),
            "urdf" => Some(Kind::Urdf),
            "srdf" => Some(Kind::Srdf),
            "png" => Some(Kind::Png),
            _ => None,
        }
    }
}

/// One input of the seed corpus.
#[derive(Debug, Clone)]
pub struct Seed {
    /// Path relative to the workspace, for reports.
    pub name: String,
    /// What it is.
    pub kind: Kind,
    /// Its bytes.
    pub bytes: Vec<u8>,
}

/// The files every case may need beside the mutated input, read once.
#[derive(Debug, Clone)]
pub struct Companions {
    /// The project's PR2 URDF and SRDF.
    pub urdf: Vec<u8>,
    /// The SRDF.
    pub srdf: Vec<u8>,
    /// The problem the PNG map belongs to.
    pub png_problem: Vec<u8>,
    /// Its map.
    pub png: Vec<u8>,
    /// The ROS map of `fixtures/tests/ros-map.toml`: its YAML and its PGM, by file name.
    pub ros_map: Vec<(&'static str, Vec<u8>)>,
    /// The problem a mutated URDF or SRDF is solved in.
    pub robot_problem: String,
}

/// Where `fixtures/tests/ros-map.toml` finds its map, relative to itself, and the map's files.
const ROS_MAP_DIR: &str = "tests/ros-map";
const ROS_MAP_FILES: [&str; 2] = ["office.yaml", "office.pgm"];

/// Reads the fixtures: every problem file, MDP, the PR2's URDF and SRDF, the PNG map and the
/// ROS map.
pub fn corpus(workspace: &Path) -> Result<(Vec<Seed>, Companions), String> {
    let fixtures = workspace.join("fixtures");
    let read = |path: &Path| {
        std::fs::read(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))
    };
    let mut seeds = Vec::new();
    let mut add = |path: PathBuf, kind: Kind| -> Result<(), String> {
        let name = path
            .strip_prefix(workspace)
            .unwrap_or(&path)
            .display()
            .to_string();
        seeds.push(Seed {
            name,
            kind,
            bytes: read(&path)?,
        });
        Ok(())
    };
    for env in ["motivating", "office1", "office1-star", "office2"] {
        add(fixtures.join(env).join("problem.toml"), Kind::Problem)?;
    }
    for (dir, ext, kind) in [("tests", "toml", Kind::Problem), ("mdp", "json", Kind::Mdp)] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(fixtures.join(dir))
            .map_err(|e| format!("{}: {e}", fixtures.join(dir).display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == ext))
            .collect();
        files.sort();
        for file in files {
            add(file, kind)?;
        }
    }
    add(fixtures.join("pr2/pr2.urdf"), Kind::Urdf)?;
    add(fixtures.join("pr2/pr2.srdf"), Kind::Srdf)?;
    add(fixtures.join("tests/png-map/png-map.toml"), Kind::Problem)?;
    add(fixtures.join("tests/png-map/png-map.png"), Kind::Png)?;
    let minimal = String::from_utf8(read(&fixtures.join("tests/minimal.toml"))?)
        .map_err(|_| "fixtures/tests/minimal.toml is not UTF-8".to_string())?;
    let companions = Companions {
        urdf: read(&fixtures.join("pr2/pr2.urdf"))?,
        srdf: read(&fixtures.join("pr2/pr2.srdf"))?,
        png_problem: read(&fixtures.join("tests/png-map/png-map.toml"))?,
        png: read(&fixtures.join("tests/png-map/png-map.png"))?,
        ros_map: ROS_MAP_FILES
            .into_iter()
            .map(|name| Ok((name, read(&fixtures.join(ROS_MAP_DIR).join(name))?)))
            .collect::<Result<_, String>>()?,
        robot_problem: minimal.replace(
            "[robot]\n",
            "[robot]\nurdf = \"robot.urdf\"\nsrdf = \"robot.srdf\"\n",
        ),
    };
    Ok((seeds, companions))
}

/// How a case is run.
#[derive(Debug, Clone)]
pub struct Runner {
    /// The `stamp` binary.
    pub stamp: PathBuf,
    /// Planner iterations per slice of a solve.
    pub iterations: u64,
    /// Longer than this is a hang.
    pub timeout: Duration,
}

/// Writes a case's files into `dir` (the mutated input and what it refers to) and returns the
/// arguments of the `stamp` command that loads it, relative to `dir`. `robot_via_problem`
/// chooses, for a URDF or SRDF, between `stamp robot` and `stamp solve`.
pub fn prepare(
    dir: &Path,
    kind: Kind,
    input: &[u8],
    companions: &Companions,
    robot_via_problem: bool,
    iterations: u64,
) -> std::io::Result<Vec<String>> {
    std::fs::create_dir_all(dir)?;
    let file = kind.file_name();
    std::fs::write(dir.join(file), input)?;
    // A short solve: few iterations, MaxT of ten nominal slices whatever the file says.
    let solve = |problem: &str| {
        [
            "solve",
            problem,
            "--iterations",
            &iterations.to_string(),
            "--dt",
            "0.5",
            "--max-time",
            "5",
        ]
        .map(String::from)
        .to_vec()
    };
    Ok(match kind {
        Kind::Problem => {
            // A problem on the PNG or the ROS map names its files relative to itself.
            std::fs::write(dir.join(Kind::Png.file_name()), &companions.png)?;
            let ros = dir.join("ros-map");
            std::fs::create_dir_all(&ros)?;
            for (name, bytes) in &companions.ros_map {
                std::fs::write(ros.join(name), bytes)?;
            }
            solve(file)
        }
        Kind::Mdp => ["mdp", file].map(String::from).to_vec(),
        Kind::Png => {
            std::fs::write(dir.join("problem.toml"), &companions.png_problem)?;
            solve("problem.toml")
        }
        Kind::Urdf | Kind::Srdf => {
            if kind == Kind::Urdf {
                std::fs::write(dir.join("robot.srdf"), &companions.srdf)?;
            } else {
                std::fs::write(dir.join("robot.urdf"), &companions.urdf)?;
            }
            if robot_via_problem {
                std::fs::write(dir.join("problem.toml"), &companions.robot_problem)?;
                solve("problem.toml")
            } else {
                ["robot", "robot.urdf", "--srdf", "robot.srdf"]
                    .map(String::from)
                    .to_vec()
            }
        }
    })
}

/// How a command ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Ending {
    /// Exit status 0, 1 or 2 as documented (2 with a message).
    Fine(i32),
    /// A Rust panic (exit status 101 or a "panicked at" message).
    Panic,
    /// An "internal error" reached from the input.
    Internal,
    /// Exit status 2 without a message.
    Silent,
    /// Another exit status.
    Status(i32),
    /// Killed by a signal (a stack overflow, an abort).
    Signal,
    /// Still running at the timeout, and killed.
    Hang,
}

impl Ending {
    /// Whether this ending is a finding.
    pub fn is_failure(&self) -> bool {
        !matches!(self, Ending::Fine(_))
    }

    /// A short name for reports.
    pub fn label(&self) -> String {
        match self {
            Ending::Fine(code) => format!("exit {code}"),
            Ending::Panic => "panic".into(),
            Ending::Internal => "internal error".into(),
            Ending::Silent => "exit 2 without a message".into(),
            Ending::Status(code) => format!("exit {code}"),
            Ending::Signal => "killed by a signal".into(),
            Ending::Hang => "hang".into(),
        }
    }
}

/// What running one case gave.
#[derive(Debug, Clone)]
pub struct CaseOutcome {
    /// The verdict.
    pub ending: Ending,
    /// The command's standard error (its last 4 kB).
    pub stderr: String,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// The verdict on an exit status (`None`: killed by a signal) and standard error.
pub fn judge(code: Option<i32>, stderr: &str) -> Ending {
    if stderr.contains("panicked at") || code == Some(101) {
        return Ending::Panic;
    }
    match code {
        None => Ending::Signal,
        Some(_) if stderr.contains("internal error") => Ending::Internal,
        Some(2) if stderr.trim().is_empty() => Ending::Silent,
        Some(code @ 0..=2) => Ending::Fine(code),
        Some(code) => Ending::Status(code),
    }
}

/// The tail of a text, at a character boundary.
fn tail(text: &str, bytes: usize) -> &str {
    let mut start = text.len().saturating_sub(bytes);
    while !text.is_char_boundary(start) {
        start += 1;
    }
    &text[start..]
}

impl Runner {
    /// Runs `stamp ARGS` in `dir` with the timeout; standard output is discarded (a solve can
    /// print a lot), standard error kept.
    pub fn run(&self, dir: &Path, args: &[String]) -> std::io::Result<CaseOutcome> {
        let started = Instant::now();
        let mut child = Command::new(&self.stamp)
            .args(args)
            .current_dir(dir)
            .env("RUST_BACKTRACE", "0")
            .env_remove("RUST_LOG")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()?;
        // Standard error is drained on a thread so a chatty child never blocks on a full pipe.
        let mut pipe = child.stderr.take();
        let reader = std::thread::spawn(move || {
            let mut text = Vec::new();
            if let Some(pipe) = pipe.as_mut() {
                let _ = std::io::Read::read_to_end(pipe, &mut text);
            }
            String::from_utf8_lossy(&text).into_owned()
        });
        let status = child.wait_timeout(self.timeout)?;
        let hung = status.is_none();
        let status = match status {
            Some(status) => status,
            None => {
                let _ = child.kill();
                child.wait()?
            }
        };
        let stderr = reader.join().unwrap_or_default();
        let ending = if hung {
            Ending::Hang
        } else {
            judge(status.code(), &stderr)
        };
        Ok(CaseOutcome {
            ending,
            stderr: tail(&stderr, 4096).to_string(),
            seconds: started.elapsed().as_secs_f64(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endings_are_judged_by_status_and_message() {
        assert_eq!(judge(Some(0), ""), Ending::Fine(0));
        assert_eq!(judge(Some(1), "no solution within MaxT"), Ending::Fine(1));
        assert_eq!(judge(Some(2), "p.toml:3: dt: must be > 0"), Ending::Fine(2));
        assert_eq!(judge(Some(2), "  \n"), Ending::Silent);
        assert_eq!(judge(Some(101), ""), Ending::Panic);
        assert_eq!(
            judge(Some(1), "thread 'main' panicked at src/x.rs:1:1"),
            Ending::Panic
        );
        assert_eq!(
            judge(Some(1), "internal error: invalid start"),
            Ending::Internal
        );
        assert_eq!(judge(Some(3), "odd"), Ending::Status(3));
        assert_eq!(judge(None, ""), Ending::Signal);
        assert!(!Ending::Fine(2).is_failure() && Ending::Hang.is_failure());
    }

    #[test]
    fn the_corpus_holds_every_loader_s_fixtures() {
        let (seeds, companions) = corpus(&crate::cli::workspace_root()).unwrap();
        for kind in [Kind::Problem, Kind::Mdp, Kind::Urdf, Kind::Srdf, Kind::Png] {
            assert!(seeds.iter().any(|s| s.kind == kind), "{kind:?}");
        }
        assert!(companions.robot_problem.contains("urdf = \"robot.urdf\""));
        assert!(seeds.iter().all(|s| !s.bytes.is_empty()));
    }

    #[test]
    fn a_case_directory_holds_the_input_and_what_it_refers_to() {
        let (_, companions) = corpus(&crate::cli::workspace_root()).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let args = prepare(dir.path(), Kind::Srdf, b"<robot/>", &companions, true, 50).unwrap();
        assert_eq!(args[..2], ["solve", "problem.toml"]);
        assert_eq!(
            std::fs::read(dir.path().join("robot.srdf")).unwrap(),
            b"<robot/>"
        );
        assert!(dir.path().join("robot.urdf").is_file());
        prepare(
            dir.path(),
            Kind::Problem,
            b"format = 1",
            &companions,
            false,
            50,
        )
        .unwrap();
        assert!(dir.path().join("ros-map/office.yaml").is_file());
        assert!(dir.path().join("ros-map/office.pgm").is_file());
        let args = prepare(dir.path(), Kind::Mdp, b"{}", &companions, false, 50).unwrap();
        assert_eq!(args, ["mdp", "mdp.json"]);
    }
}
