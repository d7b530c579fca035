//! Ground-plane feasibility maps, the probability of feasibility of a plan, and priors m(e).
//!
//! This is the paper's source of uncertainty (Şucan & Kavraki, ICRA 2012, Section IV-A): every
//! robot state has a probability of feasibility given by where its base stands on the ground
//! plane, drawn as gray levels from 0.1 (almost black) to 1.0 (white); a motion plan's
//! probability is the darkest spot its projection touches; a solution's is the length-weighted
//! mean of its plans'. The crate provides
//!
//! * [`Probability`] and [`ValueRange`], validated numbers;
//! * [`FeasibilityMap`] on a [`Grid`], with a documented [`Lookup`] and [`OutsideValue`];
//! * builders: [`distance_to_walls`] (an exact linear-time Euclidean distance transform of
//!   rasterised walls, mapped by a [`DistanceFalloff`]), [`areas`] (circles, rectangles and
//!   polygons over a background), [`from_png`] (gray levels of an image) and
//!   [`OccupancyGrid`] (a ROS map_server map, YAML and PGM or PNG, read with map_server's
//!   thresholds), whose occupied cells can also be had as boxes;
//! * [`MapSpec`], the serde form problem files use, and the [`MapObstacles`] a map may bring;
//! * [`plan_probability`] (an exact walk of every segment, no cell skipped) and
//!   [`solution_probability`];
//! * [`Priors`], the paper's m(e) per planning option.
//!
//! This crate deliberately knows no planner and no MDP: it sees base positions as `[x, y]`
//! points, plan lengths as numbers and planning options as "moves the base / moves an arm". It
//! knows no robot, no state space and no collision geometry beyond 2-D footprints (a ROS map's
//! occupied cells leave it as plain rectangles; making obstacles of them is the caller's), and
//! draws nothing: figures of maps are the `stamp-figures` crate's.

mod builders;
mod distance;
mod error;
mod geometry;
mod map;
mod plan;
mod priors;
mod probability;
mod ros_map;
mod spec;

pub use builders::{
    Area, AreasSpec, DistanceFalloff, FalloffProfile, MAX_PAINTED_CELLS, PngPlacement, WallSpec,
    areas, distance_to_walls, from_png, from_png_file,
};
pub use distance::squared_distance_transform;
pub use error::{MapError, PlanProbabilityError, PriorError, SolutionProbabilityError};
pub use geometry::{Bounds2, Shape, Wall2d};
pub use map::{FeasibilityMap, Grid, Lookup, MAX_CELL_DISTANCE, MAX_CELLS, OutsideValue};
pub use plan::{plan_probability, solution_probability};
pub use priors::Priors;
pub use probability::{Probability, ProbabilityError, ValueRange};
pub use ros_map::{OCCUPIED, OccupancyGrid, RosMapMode, RosMapYaml, UNKNOWN};
pub use spec::{MapObstacles, MapSpec};
