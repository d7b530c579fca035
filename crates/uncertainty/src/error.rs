//! Typed errors, one enum per kind of operation.

use std::path::PathBuf;

use crate::probability::ProbabilityError;

/// Why a feasibility map could not be made, built from a spec, loaded or rendered.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    /// Resolution (metres per cell) was zero, negative or not finite.
    #[error("map resolution must be a positive finite number of metres per cell, got {value}")]
    InvalidResolution {
        /// The rejected resolution.
        value: f64,
    },
    /// The map origin was not finite.
    #[error("map origin must be finite, got {origin:?}")]
    InvalidOrigin {
        /// The rejected origin.
        origin: [f64; 2],
    },
    /// A rectangle the map must rate lies farther than [`crate::MAX_CELL_DISTANCE`] cells from
    /// the map's origin (or overflows to infinity in cell units).
    #[error(
        "the area {min:?}-{max:?} lies more than 2^40 cells of {resolution} m from the map origin \
         {origin:?}: place the map nearer or use coarser cells"
    )]
    OutOfReach {
        /// Lower-left corner of the area.
        min: [f64; 2],
        /// Upper-right corner of the area.
        max: [f64; 2],
        /// The map's origin.
        origin: [f64; 2],
        /// The map's resolution.
        resolution: f64,
    },
    /// The raster of a distance-to-walls map, which reaches `dark_distance` beyond the map to
    /// see walls just outside it, would have more than [`crate::MAX_CELLS`] cells.
    #[error(
        "dark_distance {dark:?} m spans more than {limit} cells of {resolution} m: the raster that \
         sees walls up to dark_distance beyond the map would exceed the limit of {limit} cells"
    )]
    FalloffTooWide {
        /// The falloff's dark distance.
        dark: f64,
        /// The map's resolution.
        resolution: f64,
        /// The limit on cells.
        limit: usize,
    },
    /// The areas of an areas map cover more than [`crate::MAX_PAINTED_CELLS`] cells in all.
    #[error(
        "the areas cover {cells} cells in all (a cell counted once per area covering it), more \
         than the limit of {limit}: use fewer or smaller areas, or coarser cells"
    )]
    TooMuchPainting {
        /// Cells the areas' boxes cover, summed over the areas.
        cells: usize,
        /// The limit.
        limit: usize,
    },
    /// Width or height was zero.
    #[error("map must have at least one cell, got {width} x {height}")]
    Empty {
        /// Cells along x.
        width: usize,
        /// Cells along y.
        height: usize,
    },
    /// More cells than [`crate::MAX_CELLS`].
    #[error("map of {width} x {height} cells exceeds the limit of {limit} cells")]
    TooLarge {
        /// Cells along x.
        width: usize,
        /// Cells along y.
        height: usize,
        /// The limit.
        limit: usize,
    },
    /// Bounds with a non-finite coordinate or no area.
    #[error("map bounds must be finite with min < max on both axes, got min {min:?} max {max:?}")]
    InvalidBounds {
        /// Lower-left corner given.
        min: [f64; 2],
        /// Upper-right corner given.
        max: [f64; 2],
    },
    /// The number of values does not match width × height.
    #[error("map of {width} x {height} cells needs {expected} values, got {found}")]
    ValueCount {
        /// Cells along x.
        width: usize,
        /// Cells along y.
        height: usize,
        /// width × height.
        expected: usize,
        /// Values given.
        found: usize,
    },
    /// A cell value that is NaN, infinite or outside [0, 1].
    #[error("map cell (column {column}, row {row}) has value {value}, not a probability")]
    InvalidCellValue {
        /// Column (x index) of the cell.
        column: usize,
        /// Row (y index, 0 at the bottom) of the cell.
        row: usize,
        /// The rejected value.
        value: f64,
    },
    /// A probability parameter (range, background, area value, outside value) was invalid.
    #[error("{what}: {source}")]
    InvalidProbability {
        /// Which parameter.
        what: String,
        /// What was wrong with it.
        source: ProbabilityError,
    },
    /// Distance-to-walls parameters that are not finite or not ordered `0 <= bright < dark`.
    #[error(
        "distance falloff needs 0 <= bright_distance < dark_distance (finite), got bright {bright} dark {dark}"
    )]
    InvalidFalloff {
        /// Distance of full brightness.
        bright: f64,
        /// Distance of full darkness.
        dark: f64,
    },
    /// A wall with bad numbers.
    #[error("wall {index}: {reason}")]
    InvalidWall {
        /// Position of the wall in the list given to the builder (for a
        /// [`crate::MapSpec`]: the world's walls first, then the spec's own).
        index: usize,
        /// What was wrong.
        reason: String,
    },
    /// An area with bad numbers.
    #[error("area {index}: {reason}")]
    InvalidArea {
        /// Position of the area in the list given to the builder.
        index: usize,
        /// What was wrong.
        reason: String,
    },
    /// A soft-edge width that is negative or not finite.
    #[error("soft edge width must be finite and >= 0, got {value}")]
    InvalidSoftEdge {
        /// The rejected width.
        value: f64,
    },
    /// The distance builder was given no bounds and no walls to take bounds from.
    #[error("distance-to-walls map has no bounds and no walls to derive them from")]
    NoBounds,
    /// An image or map file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A map_server YAML file that does not parse, or lacks a key map_server requires.
    #[error("ROS map {path}: {reason}")]
    RosMapYaml {
        /// The YAML file.
        path: PathBuf,
        /// What the YAML reader said (it names the key and its line).
        reason: String,
    },
    /// A map_server YAML key with a value out of its domain.
    #[error("ROS map {path}: {key}: {reason}")]
    RosMapKey {
        /// The YAML file.
        path: PathBuf,
        /// The key.
        key: &'static str,
        /// What is wrong with its value.
        reason: String,
    },
    /// The height given to obstacles made from a map's occupied cells is not positive and finite.
    #[error("obstacle_height must be a positive finite number of metres, got {value}")]
    InvalidObstacleHeight {
        /// The rejected height.
        value: f64,
    },
    /// Image data (PNG, or a ROS map's PGM) that does not decode, or decodes to something not
    /// convertible to gray.
    #[error("image {origin}: {reason}")]
    Image {
        /// The file, or `<memory>` for bytes.
        origin: String,
        /// What the decoder said.
        reason: String,
    },
}

/// Why the probability of a plan could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanProbabilityError {
    /// The plan had no states.
    #[error("plan has no states")]
    EmptyPlan,
    /// A state's ground-plane position was NaN or infinite.
    #[error("plan state {index} has non-finite position {position:?}")]
    NonFiniteState {
        /// Position of the state in the plan.
        index: usize,
        /// The position given.
        position: [f64; 2],
    },
    /// A state's ground-plane position lies farther than [`crate::MAX_CELL_DISTANCE`] cells
    /// from the map's origin.
    #[error("plan state {index} at {position:?} lies more than 2^40 cells from the map")]
    FarFromMap {
        /// Position of the state in the plan.
        index: usize,
        /// The position given.
        position: [f64; 2],
    },
}

/// Why the probability of a solution could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolutionProbabilityError {
    /// The solution had no plans.
    #[error("solution has no motion plans")]
    NoPlans,
    /// A plan length that is negative, NaN or infinite.
    #[error("motion plan {index} has length {length}; lengths must be finite and >= 0")]
    InvalidLength {
        /// Position of the plan in the solution.
        index: usize,
        /// The rejected length.
        length: f64,
    },
    /// Every plan had length zero, so the length-weighted mean is undefined.
    #[error("all {plans} motion plans have length 0; the length-weighted mean is undefined")]
    ZeroTotalLength {
        /// Number of plans.
        plans: usize,
    },
}

/// Why a prior m(e) could not be given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum PriorError {
    /// A planning option that moves nothing; options are non-empty sets of joint groups.
    #[error("a planning option must move the base, an arm or both; this one moves nothing")]
    EmptyOption,
}
