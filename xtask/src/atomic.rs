//! Atomic output for every chore that writes files: each file is first written in full to a
//! temporary file beside it, and only when all of them are written are they renamed over the old
//! ones. An interrupted sweep, merge or generation therefore never leaves a truncated file, nor
//! half its new files beside the old ones' others (short of dying between two renames).

use std::fs::File;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Files written to temporary names, waiting to be renamed into place.
#[derive(Debug, Default)]
pub struct Staged {
    /// (final path, temporary path), in the order written.
    files: Vec<(PathBuf, PathBuf)>,
}

/// The temporary name of `path`: hidden, beside it (a rename within one directory is atomic),
/// and unique to this process.
fn temporary(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

impl Staged {
    /// Writes `bytes` to the temporary file of `path` and syncs it to disk.
    pub fn write(&mut self, path: &Path, bytes: &[u8]) -> Result<(), (PathBuf, std::io::Error)> {
        let temp = temporary(path);
        let result = File::create(&temp).and_then(|mut file| {
            file.write_all(bytes)?;
            file.sync_all()
        });
        // Registered even on failure, so that a partial temporary file is removed on drop.
        self.files.push((path.to_path_buf(), temp.clone()));
        result.map_err(|e| (temp, e))
    }

    /// Renames every file into place, in the order written; returns the final paths.
    pub fn commit(mut self) -> Result<Vec<PathBuf>, (PathBuf, std::io::Error)> {
        let mut done = Vec::with_capacity(self.files.len());
        for (path, temp) in std::mem::take(&mut self.files) {
            if let Err(e) = std::fs::rename(&temp, &path) {
                let _ = std::fs::remove_file(&temp);
                return Err((path, e));
            }
            done.push(path);
        }
        Ok(done)
    }
}

impl Drop for Staged {
    /// Removes the temporary files of an abandoned (failed) write.
    fn drop(&mut self) {
        for (_, temp) in &self.files {
            let _ = std::fs::remove_file(temp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn listing(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn nothing_changes_before_commit() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.csv");
        std::fs::write(&a, "old").unwrap();
        let mut staged = Staged::default();
        staged.write(&a, b"new").unwrap();
        staged.write(&dir.path().join("b.md"), b"fresh").unwrap();
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old");
        let written = staged.commit().unwrap();
        assert_eq!(written, [a.clone(), dir.path().join("b.md")]);
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "new");
        assert_eq!(listing(dir.path()), ["a.csv", "b.md"]);
    }

    #[test]
    fn an_abandoned_write_leaves_the_old_files_alone() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.csv");
        std::fs::write(&a, "old").unwrap();
        let mut staged = Staged::default();
        staged.write(&a, b"new").unwrap();
        let err = staged
            .write(&dir.path().join("missing/b.md"), b"x")
            .unwrap_err();
        assert_eq!(err.0, temporary(&dir.path().join("missing/b.md")));
        drop(staged);
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old");
        assert_eq!(listing(dir.path()), ["a.csv"]);
    }
}
