//! Collision geometry shared by the planner's users: a static scene of posed primitive obstacles,
//! the one boundary between nalgebra's f64 and parry's f32 types, and the box–box
//! separating-axis test.
//!
//! - [`CollisionScene`] holds named boxes and z-axis cylinders behind a broad phase and answers
//!   "does this posed shape touch anything" and "how far is the nearest obstacle".
//! - [`convert`] is the only place where f64 poses, vectors and boxes become f32 parry types and
//!   back, so precision is lost in exactly one place.
//! - [`OrientedBox`] and [`oriented_boxes_separated`] are the 15-axis test that the scene's box
//!   fast path and a robot's link-box pre-test share.
//!
//! This crate deliberately knows no robot, no state space and no planner: it is handed shapes at
//! poses and says whether they collide. Which states to try, and which shapes a robot is made of,
//! belong to the crates above it. The `testing` module (tests, or the `testing` feature) holds
//! shared test fixtures only.

pub mod boxes;
pub mod convert;
pub mod scene;
#[cfg(any(test, feature = "testing"))]
pub mod testing;

pub use boxes::{
    OrientedBox, box_distance_lower_bound, cuboids_intersect, oriented_boxes_separated,
};
pub use scene::{CollisionScene, MAX_SCENE_EXTENT, Obstacle, ObstacleShape, SceneError};

/// The parry version this crate is built on, re-exported so dependants share it.
pub use parry3d;
