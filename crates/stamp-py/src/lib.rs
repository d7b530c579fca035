//! Python bindings of the workspace: the `stamp` extension module (PyO3, abi3 for CPython ≥ 3.9),
//! built into a wheel by maturin (`pip install ./crates/stamp-py`).
//!
//! - `stamp.Problem` (problem files and TOML text) → `Problem.solve` → `stamp.Run` (metrics,
//!   `Solution` with NumPy states, `to_json()` as `stamp solve --json` prints it; picklable);
//! - `stamp.Mdp` from the JSON form of `stamp mdp`, transition rows or SciPy CSR matrices;
//! - `stamp.Robot`: groups, limits, named poses, forward kinematics, self-collision;
//! - `stamp.StampError(ValueError)` and its subclasses `ProblemError`, `MdpError`, `RobotError`.
//!
//! The GIL is released while problems load, plans are made and MDPs are solved, so threads run
//! solves in parallel. Every call into the other crates goes through [`upstream`].
//!
//! This crate deliberately knows no planning and no MDP algorithm: it converts arguments and
//! results, and checks that arguments are usable before the crates below see them.

mod convert;
mod errors;
mod mdp;
mod mdp_arrays;
mod problem;
mod robot;
pub mod upstream;

use pyo3::prelude::*;

/// Uncertainty-aware simultaneous task and motion planning (task motion multigraphs with an MDP
/// over plans' probability of feasibility) for the PR2, from Python.
#[pymodule]
#[pyo3(name = "stamp")]
fn stamp_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    problem::register(m)?;
    mdp::register(m)?;
    robot::register(m)?;
    Ok(())
}
