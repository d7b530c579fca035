//! Output files: checked before any planning, written atomically after it.
//!
//! A run can take minutes, so every output path is checked first (its folder exists and takes
//! a new file); a write that still fails later names the path and leaves the result printed.
//! Files are written to a temporary file in the same folder and renamed over the target, so an
//! interrupted or failed write never leaves a half-written file in place of a good one.

use crate::error::CliError;
use std::io::Write;
use std::path::{Path, PathBuf};

/// An output file asked for on the command line, with the flag that asked for it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputFile {
    /// The flag, e.g. `--svg`, for messages.
    pub flag: &'static str,
    /// The path given.
    pub path: PathBuf,
}

impl OutputFile {
    /// `path` as the output of `flag`.
    pub fn new(flag: &'static str, path: &Path) -> Self {
        Self {
            flag,
            path: path.to_path_buf(),
        }
    }

    /// Checks that the file can be written: it is not a folder, its folder exists, and a new
    /// file can be created there (tried with a temporary file, removed at once).
    pub fn check(&self) -> Result<(), CliError> {
        let shown = self.path.display();
        if self.path.is_dir() {
            return Err(CliError::bad_input(format!(
                "{} {shown}: is a directory",
                self.flag
            )));
        }
        let folder = folder_of(&self.path);
        if !folder.is_dir() {
            return Err(CliError::bad_input(format!(
                "{} {shown}: no such directory {}",
                self.flag,
                folder.display()
            )));
        }
        tempfile::Builder::new()
            .prefix(".stamp-check-")
            .tempfile_in(folder)
            .map(drop)
            .map_err(|e| {
                CliError::bad_input(format!(
                    "{} {shown}: cannot write in {}: {e}",
                    self.flag,
                    folder.display()
                ))
            })
    }

    /// Writes `bytes` to the file atomically: a temporary file in the same folder, then a
    /// rename over the target.
    pub fn write(&self, bytes: &[u8]) -> Result<(), CliError> {
        let fail = |e: std::io::Error| {
            CliError::bad_input(format!(
                "{} {}: cannot write: {e}",
                self.flag,
                self.path.display()
            ))
        };
        let mut builder = tempfile::Builder::new();
        builder.prefix(".stamp-");
        // A temporary file is private (0600); the output is an ordinary file.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o644));
        }
        let mut file = builder.tempfile_in(folder_of(&self.path)).map_err(fail)?;
        file.write_all(bytes)
            .and_then(|()| file.flush())
            .map_err(fail)?;
        file.persist(&self.path).map_err(|e| fail(e.error))?;
        Ok(())
    }
}

/// The folder a file is created in (`.` for a bare file name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_folder_is_refused_naming_the_flag_and_path() {
        let dir = tempfile::tempdir().unwrap();
        let out = OutputFile::new("--svg", &dir.path().join("nope/x.svg"));
        let message = out.check().unwrap_err().to_string();
        assert!(message.starts_with("--svg "), "{message}");
        assert!(message.contains("nope/x.svg"), "{message}");
        assert!(message.contains("no such directory"), "{message}");
    }

    #[test]
    fn a_folder_is_not_a_file() {
        let dir = tempfile::tempdir().unwrap();
        let out = OutputFile::new("--json", dir.path());
        assert!(
            out.check()
                .unwrap_err()
                .to_string()
                .contains("is a directory")
        );
    }

    #[test]
    fn writes_replace_the_file_and_leave_no_temporary_behind() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.txt");
        let out = OutputFile::new("--report", &path);
        out.check().unwrap();
        out.write(b"first").unwrap();
        out.write(b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("out.txt")]);
    }

    #[test]
    fn a_failed_write_names_the_flag_and_path() {
        let dir = tempfile::tempdir().unwrap();
        let out = OutputFile::new("--png", &dir.path().join("gone/x.png"));
        let message = out.write(b"x").unwrap_err().to_string();
        assert!(
            message.contains("--png") && message.contains("gone/x.png"),
            "{message}"
        );
        assert!(message.contains("cannot write"), "{message}");
    }

    #[test]
    fn a_bare_file_name_lives_in_the_current_folder() {
        assert_eq!(folder_of(Path::new("x.svg")), Path::new("."));
        assert_eq!(folder_of(Path::new("a/x.svg")), Path::new("a"));
    }
}
