//! Simultaneous task and motion planning: problem files, Algorithm 1 over a task motion
//! multigraph with Dijkstra or MDP task-path selection, and run metrics.
//!
//! This crate composes the others; none of them may depend on it. It deliberately draws
//! nothing (figures are `stamp-figures`'), prints nothing (it traces through `tracing`) and
//! knows no file format but the problem file: selectors and feasibility models enter through
//! their registries (`select::registry`, `feasibility`).

pub mod explain;
pub mod feasibility;
pub mod options;
pub mod planner;
pub mod problem;
pub mod region;
pub mod report;
pub mod runlog;
pub mod select;
pub mod validate;

pub use explain::{Explanation, RunActivity, StopReason};
pub use planner::{RunOverrides, solve};
pub use problem::{CollisionChecker, HaveSolution, Parameters, Problem, ProblemError, RecordsMode};
pub use report::{Metrics, RunReport, SelectorKind, Solution, SolutionEdge};
