//! Simultaneous task and motion planning: problem files, Algorithm 1 over a task motion
//! multigraph with Dijkstra or MDP task-path selection, and run metrics.
//!
//! This crate composes the others; none of them may depend on it.

pub mod report;

pub use report::{Metrics, RunReport, SelectorKind, Solution, SolutionEdge};
