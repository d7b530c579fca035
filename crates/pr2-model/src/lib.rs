//! Robot descriptions (URDF + SRDF) turned into joint groups, forward kinematics and collision
//! geometry; ships the project's own PR2 model.
//!
//! This crate deliberately knows no planner and no task graph.
