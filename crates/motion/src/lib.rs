//! Sampling-based motion planning: state spaces, motion validation, resumable RRT-Connect, path
//! simplification and a static collision scene.
//!
//! This crate deliberately knows no PR2 and no task graph.
