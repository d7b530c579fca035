//! The one error type every subcommand returns, and the exit status it maps to.

use std::fmt;

/// What went wrong in a subcommand. The message is printed on one line on stderr.
#[derive(Debug)]
pub enum CliError {
    /// The user's input (a file, a flag value) is unusable: exit status 2.
    BadInput(String),
    /// The input was fine but no answer was found (e.g. no solution within the time limit): exit 1.
    NoResult(String),
    /// Something failed that is not the user's input (a failed internal check): exit 1.
    Internal(String),
}

impl CliError {
    /// A bad-input error from anything that displays.
    pub fn bad_input(message: impl fmt::Display) -> Self {
        Self::BadInput(message.to_string())
    }

    /// The process exit status for this error.
    pub fn exit_status(&self) -> u8 {
        match self {
            Self::BadInput(_) => 2,
            Self::NoResult(_) | Self::Internal(_) => 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // One line, whatever the source said.
        let message = match self {
            Self::BadInput(m) | Self::NoResult(m) => m.clone(),
            Self::Internal(m) => format!("internal error: {m}"),
        };
        f.write_str(&message.replace('\n', " "))
    }
}

impl std::error::Error for CliError {}
