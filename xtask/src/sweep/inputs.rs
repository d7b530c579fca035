//! Finding the problem files of a sweep from its command-line arguments.
//!
//! * A file is taken as is (it must end in `.toml`).
//! * A directory holding `*.toml` files gives all of them.
//! * A directory without any gives the `problem.toml` of each of its subdirectories, so that
//!   `fixtures` means every fixture environment.
//!
//! A problem is named after its file stem, or after its directory for a `problem.toml`
//! (`fixtures/office1/problem.toml` is `office1`). Names identify problems in every output, so
//! two different files with one name are an error; the same file reached twice counts once.
//! The result is sorted by name, whatever the order of the arguments.

use std::path::{Path, PathBuf};

/// The file name that is named after its directory.
pub const FIXTURE_FILE: &str = "problem.toml";

/// A problem file and the name it goes by.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProblemFile {
    /// Name in the outputs.
    pub name: String,
    /// The file, as reached from the arguments.
    pub path: PathBuf,
}

fn is_toml(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "toml")
}

/// The name of a problem file; `None` when it has no usable one.
fn name_of(path: &Path) -> Option<String> {
    let name = if path.file_name().is_some_and(|n| n == FIXTURE_FILE) {
        // `fixtures/office1/problem.toml`, or `problem.toml` in the current directory.
        let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
        let dir = dir.map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        dir.canonicalize().ok()?.file_name()?.to_str()?.to_string()
    } else {
        path.file_stem()?.to_str()?.to_string()
    };
    // Names go into CSV lines and markdown tables; control characters would break them.
    (!name.is_empty() && !name.chars().any(char::is_control)).then_some(name)
}

fn sorted_entries(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let read =
        std::fs::read_dir(dir).map_err(|e| format!("{}: cannot read: {e}", dir.display()))?;
    let mut entries: Vec<PathBuf> = read.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    Ok(entries)
}

/// The problem files of one directory argument.
fn in_directory(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let entries = sorted_entries(dir)?;
    let files: Vec<PathBuf> = entries
        .iter()
        .filter(|p| p.is_file() && is_toml(p))
        .cloned()
        .collect();
    if !files.is_empty() {
        return Ok(files);
    }
    let fixtures: Vec<PathBuf> = entries
        .iter()
        .map(|p| p.join(FIXTURE_FILE))
        .filter(|p| p.is_file())
        .collect();
    if fixtures.is_empty() {
        return Err(format!(
            "{}: no *.toml problem files, nor subdirectories with a {FIXTURE_FILE}",
            dir.display()
        ));
    }
    Ok(fixtures)
}

/// The problem files of all arguments, sorted by name.
pub fn discover(inputs: &[PathBuf]) -> Result<Vec<ProblemFile>, String> {
    if inputs.is_empty() {
        return Err("no problem files or directories given".into());
    }
    let mut found: Vec<(ProblemFile, PathBuf)> = Vec::new();
    for input in inputs {
        let paths = if input.is_dir() {
            in_directory(input)?
        } else if input.is_file() {
            if !is_toml(input) {
                return Err(format!("{}: not a .toml problem file", input.display()));
            }
            vec![input.clone()]
        } else {
            return Err(format!("{}: no such file or directory", input.display()));
        };
        for path in paths {
            add(&mut found, path)?;
        }
    }
    let mut problems: Vec<ProblemFile> = found.into_iter().map(|(p, _)| p).collect();
    problems.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(problems)
}

/// Adds `path` unless the same file is there already; rejects a second file of the same name.
fn add(found: &mut Vec<(ProblemFile, PathBuf)>, path: PathBuf) -> Result<(), String> {
    let canonical = path
        .canonicalize()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let name = name_of(&path)
        .ok_or_else(|| format!("{}: cannot name a problem after this path", path.display()))?;
    match found.iter().find(|(p, _)| p.name == name) {
        Some((_, seen)) if *seen == canonical => Ok(()),
        Some((other, _)) => Err(format!(
            "two problems named {name:?}: {} and {}",
            other.path.display(),
            path.display()
        )),
        None => {
            found.push((ProblemFile { name, path }, canonical));
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn touch(path: &Path) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, "").unwrap();
    }

    fn names(problems: &[ProblemFile]) -> Vec<&str> {
        problems.iter().map(|p| p.name.as_str()).collect()
    }

    #[test]
    fn files_directories_and_fixture_directories() {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path();
        for file in [
            "gen/b.toml",
            "gen/a.toml",
            "gen/notes.md",
            "fix/office/problem.toml",
            "fix/motivating/problem.toml",
            "fix/pr2/pr2.urdf",
            "one/z.toml",
        ] {
            touch(&root.join(file));
        }
        let found =
            discover(&[root.join("one/z.toml"), root.join("gen"), root.join("fix")]).unwrap();
        assert_eq!(names(&found), ["a", "b", "motivating", "office", "z"]);
        assert_eq!(found[3].path, root.join("fix/office/problem.toml"));
        // A fixture directory itself, and its file given directly, are the same problem.
        let found = discover(&[
            root.join("fix/office"),
            root.join("fix/office/problem.toml"),
        ])
        .unwrap();
        assert_eq!(names(&found), ["office"]);
    }

    #[test]
    fn bad_inputs_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path();
        touch(&root.join("a/x.toml"));
        touch(&root.join("b/x.toml"));
        touch(&root.join("notes.md"));
        std::fs::create_dir_all(root.join("empty")).unwrap();
        let cases = [
            (
                vec![root.join("a"), root.join("b")],
                "two problems named \"x\"",
            ),
            (vec![root.join("empty")], "no *.toml problem files"),
            (vec![root.join("nowhere")], "no such file or directory"),
            (vec![root.join("notes.md")], "not a .toml problem file"),
            (vec![], "no problem files"),
        ];
        for (inputs, expected) in cases {
            let err = discover(&inputs).unwrap_err();
            assert!(err.contains(expected), "{err}");
        }
    }

    #[test]
    fn the_bundled_fixtures_are_found_by_name() {
        let fixtures = crate::cli::workspace_root().join("fixtures");
        let found = discover(&[fixtures.join("office1"), fixtures.join("motivating")]).unwrap();
        assert_eq!(names(&found), ["motivating", "office1"]);
        let all = discover(&[fixtures]).unwrap();
        for env in crate::paper::DEFAULT_ENVS {
            assert!(names(&all).contains(&env), "{env}");
        }
    }
}
