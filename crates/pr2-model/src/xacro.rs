//! `.xacro` robot descriptions, expanded by the `xacro` program (ROS's, or the one on the
//! Python package index) into the URDF this crate reads.
//!
//! Xacro is a macro language over XML with its own evaluator (Python expressions, includes
//! through `$(find PACKAGE)`, arguments); writing another would be a second, diverging
//! implementation, so the installed tool does it, and its absence is a clear error.

use crate::error::ModelError;
use std::path::Path;
use std::process::Command;

/// Whether `path` names a xacro file (`.xacro`, as in `robot.urdf.xacro`).
pub(crate) fn is_xacro(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "xacro")
}

/// The URDF text `xacro PATH` prints.
pub(crate) fn expand(path: &Path) -> Result<String, ModelError> {
    let output = match Command::new("xacro").arg(path).output() {
        Ok(output) => output,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(ModelError::XacroMissing {
                path: path.to_path_buf(),
            });
        }
        Err(e) => {
            return Err(ModelError::Xacro {
                path: path.to_path_buf(),
                message: format!("cannot run xacro: {e}"),
            });
        }
    };
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        // xacro explains itself in its last lines; the rest is a traceback.
        let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
        let tail = lines[lines.len().saturating_sub(3)..].join(" | ");
        return Err(ModelError::Xacro {
            path: path.to_path_buf(),
            message: format!("{} ({tail})", output.status),
        });
    }
    String::from_utf8(output.stdout).map_err(|_| ModelError::Xacro {
        path: path.to_path_buf(),
        message: "its output is not UTF-8".to_owned(),
    })
}
