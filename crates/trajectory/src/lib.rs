//! Time-parameterisation of joint-space paths: a list of waypoints (as a sampling planner
//! returns them after simplification) becomes a time-optimal trajectory along the path under
//! per-coordinate velocity and acceleration limits, sampled at a fixed time step and written in
//! the layout of a ROS `trajectory_msgs/JointTrajectory` (CSV, JSON or YAML).
//!
//! The path is the polyline through the waypoints with its corners replaced by circular blends
//! within a stated tolerance (Kunz & Stilman's construction, as in TOTG), or the exact polyline
//! with a stop at every waypoint ([`Blend::None`]). Along it, TOPP-RA (Pham & Pham 2018)
//! finds the fastest speed profile: reachability analysis over a discretised path parameter,
//! controllable sets backward and a greedy forward pass, each stage's two-variable linear
//! program solved exactly. Limits come from the caller, from MoveIt's `joint_limits.yaml`, or
//! both; a planar base's x and y may share a combined linear-speed limit.
//!
//! The crate deliberately knows no robot model, no URDF and no planner: coordinates are
//! anonymous numbers with names and limits, continuous joints arrive already unwrapped, and
//! collision-freedom of the blended path is the caller's to ensure (it stays within the blend
//! tolerance of the planned polyline).
//!
//! ```
//! use trajectory::{JointLimit, Limits, Options, parameterize};
//! let limits = Limits::new(
//!     vec!["shoulder".into(), "elbow".into()],
//!     vec![JointLimit { velocity: 2.0, acceleration: 3.0 }; 2],
//! )?;
//! let path = [[0.0, 0.0], [1.0, 0.5], [1.5, -0.5]];
//! let timed = parameterize(&path, &limits, &Options::default())?;
//! let ros = timed.to_joint_trajectory(0.01)?;
//! assert_eq!(ros.points.last().unwrap().positions, vec![1.5, -0.5]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod export;
mod limits;
mod path;
mod timed;
mod topp;

pub use export::{ExportError, Format, JointTrajectory, JointTrajectoryPoint, RosDuration};
pub use limits::{
    DEFAULT_ACCELERATION, EntryError, JointLimit, Limits, LimitsError, MoveItEntry, MoveItLimits,
    PlanarSpeedLimit,
};
pub use path::{Blend, MIN_SEGMENT, distance_to_polyline};
pub use timed::{
    DEFAULT_STAGES, MAX_SAMPLES, Options, Sample, Trajectory, TrajectoryError, parameterize,
};
