//! Sampling-based motion planning: state spaces, motion validation, resumable RRT-Connect, path
//! simplification and a static collision scene.
//!
//! This crate deliberately knows no PR2 and no task graph: a robot enters only through a
//! state-validity checker and a goal region supplied by the caller, and the scene is a list of
//! posed primitive obstacles.

pub mod geometry;
pub mod scene;

/// The parry version this crate is built on, re-exported so dependants share it.
pub use parry3d;
