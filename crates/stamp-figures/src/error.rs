//! What can go wrong while building or drawing a figure.

use thiserror::Error;

/// Largest side, in pixels, of a PNG this crate will produce.
pub const MAX_PNG_SIDE: u32 = 16_384;

/// What went wrong while building or drawing a figure.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FigureError {
    /// The raster's value count does not match its width × height.
    #[error("raster: {given} values for a {width}×{height} grid (expected {expected})")]
    RasterSize {
        /// Cells per row.
        width: usize,
        /// Rows.
        height: usize,
        /// Values given.
        given: usize,
        /// width × height.
        expected: usize,
    },
    /// A raster value lies outside [0, 1] or is not a number.
    #[error("raster: value {value} at column {column}, row {row} is outside [0, 1]")]
    RasterValue {
        /// Column of the cell.
        column: usize,
        /// Row of the cell (row 0 at the bottom).
        row: usize,
        /// The offending value.
        value: f64,
    },
    /// A size, scale or resolution that must be positive and finite is not.
    #[error("{what} must be positive and finite, got {value}")]
    NotPositive {
        /// Which parameter.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A coordinate is NaN or infinite.
    #[error("{what}: point {index} ({x}, {y}) is not finite")]
    NonFinite {
        /// Which element (e.g. `obstacle 2`, `path "MDP"`).
        what: String,
        /// Index of the point within it.
        index: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
    },
    /// A polygon or path has too few points.
    #[error("{what}: needs at least {needed} points, has {got}")]
    TooFewPoints {
        /// Which element.
        what: String,
        /// Minimum number of points.
        needed: usize,
        /// Points given.
        got: usize,
    },
    /// The environment's bounds are not a finite, non-empty box.
    #[error("bounds [{min_x}, {max_x}] × [{min_y}, {max_y}] are not a finite, non-empty box")]
    InvalidBounds {
        /// Lower x.
        min_x: f64,
        /// Lower y.
        min_y: f64,
        /// Upper x.
        max_x: f64,
        /// Upper y.
        max_y: f64,
    },
    /// A run's task path names a vertex the task graph does not have.
    #[error("task path of \"{label}\" names unknown vertex \"{name}\"")]
    UnknownVertex {
        /// The run's label.
        label: String,
        /// The unknown name.
        name: String,
    },
    /// A run's task path steps along a pair that is not a task edge.
    #[error("task path of \"{label}\" uses {from} -> {to}, which is not a task edge")]
    NotAnEdge {
        /// The run's label.
        label: String,
        /// Step start.
        from: String,
        /// Step end.
        to: String,
    },
    /// The requested PNG would be empty or larger than [`MAX_PNG_SIDE`].
    #[error("PNG of {width}×{height} pixels is out of range (1..={max} per side)", max = MAX_PNG_SIDE)]
    PngSize {
        /// Requested width in pixels.
        width: f64,
        /// Requested height in pixels.
        height: f64,
    },
    /// The written SVG could not be read back for rasterising (a bug of this crate).
    #[error("SVG could not be parsed for rasterising: {0}")]
    Svg(String),
    /// A PNG could not be encoded.
    #[error("PNG encoding failed: {0}")]
    PngEncode(String),
    /// The run report's data could not be written as JSON.
    #[error("run report: {0}")]
    Report(String),
    /// The robot could not be posed at a task vertex for its top view.
    #[error("top view of the robot at task vertex \"{vertex}\": {message}")]
    TopView {
        /// The task vertex.
        vertex: String,
        /// What was wrong with the state there.
        message: String,
    },
}
