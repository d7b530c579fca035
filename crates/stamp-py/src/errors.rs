//! The module's exceptions, all subclasses of `StampError(ValueError)`, and how the upstream
//! failures become them. Messages are the ones `stamp` prints after `stamp: `.

use crate::upstream::stamp_core::ProblemFailure;
use pyo3::prelude::*;

pyo3::create_exception!(
    stamp,
    StampError,
    pyo3::exceptions::PyValueError,
    "Base class of every error the stamp module raises (a ValueError): bad input, not a bug."
);
pyo3::create_exception!(
    stamp,
    ProblemError,
    StampError,
    "A problem file or TOML text that cannot be used; `path` names it and `line` is the 1-based \
     line at fault (None when the error has no position)."
);
pyo3::create_exception!(
    stamp,
    MdpError,
    StampError,
    "An MDP that cannot be built or solved (bad file, probabilities, gamma, solver)."
);
pyo3::create_exception!(
    stamp,
    RobotError,
    StampError,
    "A robot description that cannot be loaded, or a state the robot model refuses."
);

/// A `ProblemError` carrying `path` and `line` attributes.
pub fn problem_error(py: Python<'_>, failure: ProblemFailure) -> PyErr {
    let err = ProblemError::new_err(failure.message);
    let value = err.value(py);
    // Setting attributes on a fresh exception instance cannot fail short of memory exhaustion,
    // in which case that error is the one worth raising.
    if let Err(e) = value
        .setattr("path", failure.path)
        .and_then(|()| value.setattr("line", failure.line))
    {
        return e;
    }
    err
}

/// A `StampError` with this message.
pub fn stamp_error(message: impl Into<String>) -> PyErr {
    StampError::new_err(message.into())
}

/// An `MdpError` with this message.
pub fn mdp_error(message: impl Into<String>) -> PyErr {
    MdpError::new_err(message.into())
}

/// A `RobotError` with this message.
pub fn robot_error(message: impl Into<String>) -> PyErr {
    RobotError::new_err(message.into())
}

/// Adds the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("StampError", py.get_type::<StampError>())?;
    m.add("ProblemError", py.get_type::<ProblemError>())?;
    m.add("MdpError", py.get_type::<MdpError>())?;
    m.add("RobotError", py.get_type::<RobotError>())?;
    Ok(())
}
