//! Task graphs and task motion multigraphs (TMMs): the task vertices a robot must pass through,
//! expanded into one edge per task edge per planning option, with per-edge planning records and
//! the Dijkstra task-path selection of the earlier TMM work.
//!
//! This crate deliberately knows no MDP, no geometry and no robot: a planning option is a set of
//! named joint groups and a vertex goal is an opaque payload.
