//! Writing results to stdout without panicking when the reader goes away (`stamp … | head`).

use crate::error::CliError;
use std::io::{ErrorKind, Write};

/// Writes `text` to stdout. A closed pipe is not an error: the reader has what it wanted.
pub fn write_stdout(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::Internal(format!("writing to stdout: {e}"))),
    }
}
