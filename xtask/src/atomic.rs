//! Atomic output for every chore that writes files: each file is first written in full to a
//! temporary file beside it, and only when all of them are written are they renamed over the old
//! ones. An interrupted sweep, merge or generation therefore never leaves a truncated file, nor
//! half its new files beside the old ones' others (short of dying between two renames).
//!
//! Long chores also keep a [`Journal`]: one line per finished run, appended and flushed to disk
//! as each run ends, so that the runs finished before an interrupt survive it and `--resume`
//! can skip them.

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

/// An append-only file of lines, each on disk (flushed and synced) before `append` returns.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: std::sync::Mutex<File>,
}

impl Journal {
    /// Opens `path` for appending (`fresh`: emptied first), creating it if absent.
    pub fn open(path: &Path, fresh: bool) -> std::io::Result<Journal> {
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(!fresh)
            .write(true)
            .truncate(fresh)
            .open(path)?;
        Ok(Journal {
            path: path.to_path_buf(),
            file: std::sync::Mutex::new(file),
        })
    }

    /// Appends one line (a newline is added) and syncs it; a line is written whole or, if the
    /// process dies inside the write, left without its newline (readers drop such a tail).
    pub fn append(&self, line: &str) -> Result<(), (PathBuf, std::io::Error)> {
        let mut file = self.file.lock().unwrap_or_else(|e| e.into_inner());
        let mut bytes = Vec::with_capacity(line.len() + 1);
        bytes.extend_from_slice(line.as_bytes());
        bytes.push(b'\n');
        file.write_all(&bytes)
            .and_then(|()| file.sync_data())
            .map_err(|e| (self.path.clone(), e))
    }

    /// The complete lines of a journal (a last line without its newline was cut by an interrupt
    /// and is dropped); none when the file does not exist.
    pub fn read_lines(path: &Path) -> std::io::Result<Vec<String>> {
        let text = match std::fs::read_to_string(path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
            Err(e) => return Err(e),
        };
        let complete = text.rfind('\n').map_or("", |end| &text[..end]);
        Ok(complete.lines().map(String::from).collect())
    }

    /// Reopens a journal to continue it: its complete lines, and the journal with any cut tail
    /// removed (so the next line does not run into it).
    pub fn resume(path: &Path) -> std::io::Result<(Journal, Vec<String>)> {
        let lines = Journal::read_lines(path)?;
        let journal = Journal::open(path, true)?;
        for line in &lines {
            journal.append(line).map_err(|(_, e)| e)?;
        }
        Ok((journal, lines))
    }

    /// Removes the journal once its runs are in the final outputs.
    pub fn remove(self) -> std::io::Result<()> {
        drop(self.file);
        std::fs::remove_file(&self.path)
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

    #[test]
    fn a_journal_keeps_whole_lines_across_reopening() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("j");
        assert!(Journal::read_lines(&path).unwrap().is_empty());
        let journal = Journal::open(&path, true).unwrap();
        journal.append("one").unwrap();
        journal.append("two").unwrap();
        drop(journal);
        // A write cut short by an interrupt.
        std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap()
            .write_all(b"thr")
            .unwrap();
        assert_eq!(Journal::read_lines(&path).unwrap(), ["one", "two"]);
        let (journal, lines) = Journal::resume(&path).unwrap();
        assert_eq!(lines, ["one", "two"]);
        journal.append("four").unwrap();
        assert_eq!(Journal::read_lines(&path).unwrap(), ["one", "two", "four"]);
        let journal = Journal::open(&path, true).unwrap();
        journal.append("fresh").unwrap();
        assert_eq!(Journal::read_lines(&path).unwrap(), ["fresh"]);
        journal.remove().unwrap();
        assert!(!path.exists());
    }
}
