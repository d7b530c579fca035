//! Sampling-based motion planning: state spaces, motion validation, resumable RRT-Connect and path
//! simplification.
//!
//! This crate deliberately knows no PR2, no task graph and no collision geometry: a robot and its
//! world enter only through a state-validity checker and a goal region supplied by the caller (the
//! `collision` crate's scene is what the workspace's checkers test against, but the planner never
//! sees it).

pub mod nn;
pub mod path;
pub mod rrt;
pub mod space;
pub mod space_information;
pub mod subspace;
pub mod validity;

pub use path::{InvalidSegment, SimplifySettings, check_path, interpolate_path, path_length};
pub use rrt::{Budget, PlanOutcome, PlannerStatistics, RrtConnect, RrtConnectSettings};
pub use space::{
    CompoundSpace, Interval, JointRange, KnownSpace, RealVectorSpace, Se2Space, SpaceError,
    StateError, StateSpace,
};
pub use space_information::{PlanError, SpaceInformation};
pub use subspace::{Subspace, SubspaceError};
pub use validity::{
    GoalFn, GoalRegion, GoalState, Motion, MotionCheck, MotionValidator, Resolution,
    SegmentCounting, StateValidityChecker, ValidityFn,
};
