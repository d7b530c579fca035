//! Sampling-based motion planning: state spaces, motion validation, resumable RRT-Connect, path
//! simplification and a static collision scene.
//!
//! This crate deliberately knows no PR2 and no task graph: a robot enters only through a
//! state-validity checker and a goal region supplied by the caller, and the scene is a list of
//! posed primitive obstacles.

pub mod geometry;
pub mod nn;
pub mod path;
pub mod rrt;
pub mod scene;
pub mod space;
pub mod space_information;
pub mod subspace;
pub mod validity;

pub use path::{InvalidSegment, SimplifySettings, check_path, interpolate_path, path_length};
pub use rrt::{Budget, PlanOutcome, PlannerStatistics, RrtConnect, RrtConnectSettings};
pub use scene::{CollisionScene, Obstacle, ObstacleShape, SceneError};
pub use space::{
    CompoundSpace, Interval, Joint, RealVectorSpace, Se2Space, SpaceError, StateError, StateSpace,
};
pub use space_information::{PlanError, SpaceInformation};
pub use subspace::{Subspace, SubspaceError};
pub use validity::{
    GoalFn, GoalRegion, GoalState, MotionValidator, StateValidityChecker, ValidityFn,
};

/// The parry version this crate is built on, re-exported so dependants share it.
pub use parry3d;
