//! Simultaneous task and motion planning: problem files, Algorithm 1 over a task motion
//! multigraph with Dijkstra or MDP task-path selection, and run metrics.
//!
//! This crate composes the others; none of them may depend on it.

pub mod feasibility;
pub mod figure;
pub mod figures;
pub mod options;
pub mod planner;
pub mod problem;
pub mod region;
pub mod report;
pub mod select;
pub mod validate;

pub use planner::{RunOverrides, solve};
pub use problem::{Parameters, Problem, ProblemError, RecordsMode};
pub use report::{Metrics, RunReport, SelectorKind, Solution, SolutionEdge};
