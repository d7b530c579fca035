//! The feasibility map: a grid of probabilities over the ground plane.

use serde::{Deserialize, Serialize};

use crate::error::MapError;
use crate::geometry::Bounds2;
use crate::plan::floor_to_i64;
use crate::probability::{Probability, ValueRange};

/// The most cells a map may have (25 million, 200 MB of `f64`), so a typo in a resolution
/// fails with [`MapError::TooLarge`] instead of exhausting memory.
pub const MAX_CELLS: usize = 25_000_000;

/// The farthest a point may lie from a map's origin, in cells (2⁴⁰), for the map to rate it:
/// cell coordinates then keep a fraction of a cell's precision and stay far inside the `i64`
/// cell indices the plan walk uses. A map placed or scaled so that the world's bounds lie
/// farther is refused ([`Grid::check_reach`]).
pub const MAX_CELL_DISTANCE: f64 = 1_099_511_627_776.0;

/// The placement of a grid on the ground plane.
///
/// Cell `(column, row)` covers `[x0 + column·r, x0 + (column+1)·r) × [y0 + row·r, y0 + (row+1)·r)`
/// where `(x0, y0)` is the origin (lower-left corner of cell (0, 0)) and `r` the resolution. Row 0
/// is the bottom row (smallest y); values are stored row-major, `index = row·width + column`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    origin: [f64; 2],
    resolution: f64,
    width: usize,
    height: usize,
}

impl Grid {
    /// Validates a grid: finite origin, positive finite resolution, non-empty, at most
    /// [`MAX_CELLS`] cells.
    pub fn new(
        origin: [f64; 2],
        resolution: f64,
        width: usize,
        height: usize,
    ) -> Result<Self, MapError> {
        if !origin.iter().all(|c| c.is_finite()) {
            return Err(MapError::InvalidOrigin { origin });
        }
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(MapError::InvalidResolution { value: resolution });
        }
        if width == 0 || height == 0 {
            return Err(MapError::Empty { width, height });
        }
        if width.checked_mul(height).is_none_or(|n| n > MAX_CELLS) {
            return Err(MapError::TooLarge {
                width,
                height,
                limit: MAX_CELLS,
            });
        }
        Ok(Self {
            origin,
            resolution,
            width,
            height,
        })
    }

    /// The smallest grid at `resolution` whose lower-left corner is `bounds.min` and which covers
    /// `bounds` (the last row and column may stick out by less than one cell).
    pub fn covering(bounds: Bounds2, resolution: f64) -> Result<Self, MapError> {
        if !bounds.is_valid() {
            return Err(MapError::InvalidBounds {
                min: bounds.min,
                max: bounds.max,
            });
        }
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(MapError::InvalidResolution { value: resolution });
        }
        let cells = |extent: f64| -> Result<usize, MapError> {
            // The small slack keeps 10 m / 0.1 m at 100 cells despite rounding.
            let n = (extent / resolution - 1e-9).ceil().max(1.0);
            if n > MAX_CELLS as f64 {
                Err(MapError::TooLarge {
                    width: usize::MAX,
                    height: usize::MAX,
                    limit: MAX_CELLS,
                })
            } else {
                Ok(n as usize)
            }
        };
        let size = bounds.size();
        let (width, height) = (cells(size[0])?, cells(size[1])?);
        Self::new(bounds.min, resolution, width, height)
    }

    /// Lower-left corner of cell (0, 0).
    pub fn origin(&self) -> [f64; 2] {
        self.origin
    }

    /// Metres per cell (cells are square).
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// Cells along x.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Cells along y.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.width * self.height
    }

    /// Always false: a grid has at least one cell.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The rectangle the grid covers.
    pub fn bounds(&self) -> Bounds2 {
        Bounds2::new(
            self.origin,
            [
                self.origin[0] + self.width as f64 * self.resolution,
                self.origin[1] + self.height as f64 * self.resolution,
            ],
        )
    }

    /// Row-major index of a cell.
    pub fn index(&self, column: usize, row: usize) -> usize {
        row * self.width + column
    }

    /// Centre of a cell.
    pub fn cell_center(&self, column: usize, row: usize) -> [f64; 2] {
        [
            self.origin[0] + (column as f64 + 0.5) * self.resolution,
            self.origin[1] + (row as f64 + 0.5) * self.resolution,
        ]
    }

    /// Continuous cell coordinates of a point: cell (c, r) spans `[c, c+1) × [r, r+1)`.
    pub fn to_cell_coordinates(&self, x: f64, y: f64) -> [f64; 2] {
        [
            (x - self.origin[0]) / self.resolution,
            (y - self.origin[1]) / self.resolution,
        ]
    }

    /// Whether every point of `bounds` lies within [`MAX_CELL_DISTANCE`] cells of the origin
    /// (and `bounds` is valid), else [`MapError::OutOfReach`].
    pub fn check_reach(&self, bounds: Bounds2) -> Result<(), MapError> {
        let corners = [bounds.min, bounds.max];
        let within = bounds.is_valid()
            && corners.iter().all(|&[x, y]| {
                let [cx, cy] = self.to_cell_coordinates(x, y);
                cx.abs() <= MAX_CELL_DISTANCE && cy.abs() <= MAX_CELL_DISTANCE
            });
        if within {
            Ok(())
        } else {
            Err(MapError::OutOfReach {
                min: bounds.min,
                max: bounds.max,
                origin: self.origin,
                resolution: self.resolution,
            })
        }
    }

    /// The cell holding a point, or `None` outside the grid (or for NaN).
    pub fn cell_of(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let [cx, cy] = self.to_cell_coordinates(x, y);
        let column = cx.floor();
        let row = cy.floor();
        // Negated comparisons also reject NaN.
        if !(column >= 0.0 && row >= 0.0)
            || column >= self.width as f64
            || row >= self.height as f64
        {
            return None;
        }
        Some((column as usize, row as usize))
    }
}

/// How [`FeasibilityMap::value_at`] turns cells into a value at a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Lookup {
    /// The value of the cell holding the point. The default: the paper reads the probability off
    /// the gray level under the robot, and with cells as the unit the plan probability is exactly
    /// the darkest cell the projected plan touches.
    #[default]
    Nearest,
    /// Bilinear interpolation between the four nearest cell centres (clamped to the edge cells
    /// within half a cell of the border). Smooth, never darker than the darkest of the four.
    Bilinear,
}

/// The value of a point outside the map.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutsideValue {
    /// The range minimum. The default: ground the map says nothing about is trusted least, so a
    /// planner is never rewarded for leaving the map.
    #[default]
    RangeMinimum,
    /// The value of the nearest cell on the map's border (the map extends outward).
    NearestEdge,
    /// A fixed value (clamped into the map's range). Written `outside = { value = 0.5 }`.
    Value(Probability),
}

/// A grid of probabilities of feasibility over the ground plane.
///
/// Every value the map stores or returns lies in its [`ValueRange`]. Non-finite query points get
/// the range minimum.
#[derive(Debug, Clone, PartialEq)]
pub struct FeasibilityMap {
    grid: Grid,
    values: Vec<f64>,
    range: ValueRange,
    lookup: Lookup,
    outside: OutsideValue,
}

impl FeasibilityMap {
    /// A map from row-major values (row 0 at the bottom). Each value must be a probability
    /// (finite, in [0, 1]); values outside `range` are clamped into it. Lookup and outside value
    /// start at their defaults, [`Lookup::Nearest`] and [`OutsideValue::RangeMinimum`].
    pub fn new(grid: Grid, values: Vec<f64>, range: ValueRange) -> Result<Self, MapError> {
        if values.len() != grid.len() {
            return Err(MapError::ValueCount {
                width: grid.width,
                height: grid.height,
                expected: grid.len(),
                found: values.len(),
            });
        }
        let mut values = values;
        for (index, value) in values.iter_mut().enumerate() {
            let p = Probability::new(*value).map_err(|_| MapError::InvalidCellValue {
                column: index % grid.width,
                row: index / grid.width,
                value: *value,
            })?;
            *value = range.clamp(p).get();
        }
        Ok(Self {
            grid,
            values,
            range,
            lookup: Lookup::default(),
            outside: OutsideValue::default(),
        })
    }

    /// A map from values the caller has already made probabilities clamped into `range` (as
    /// [`FeasibilityMap::new`] would), saving a builder a second pass over every cell.
    pub(crate) fn from_clamped(grid: Grid, values: Vec<f64>, range: ValueRange) -> Self {
        debug_assert_eq!(values.len(), grid.len());
        Self {
            grid,
            values,
            range,
            lookup: Lookup::default(),
            outside: OutsideValue::default(),
        }
    }

    /// A map with every cell at `value` (clamped into `range`).
    pub fn uniform(grid: Grid, value: Probability, range: ValueRange) -> Self {
        Self {
            grid,
            values: vec![range.clamp(value).get(); grid.len()],
            range,
            lookup: Lookup::default(),
            outside: OutsideValue::default(),
        }
    }

    /// The same map with another lookup.
    pub fn with_lookup(mut self, lookup: Lookup) -> Self {
        self.lookup = lookup;
        self
    }

    /// The same map with another value outside it.
    pub fn with_outside(mut self, outside: OutsideValue) -> Self {
        self.outside = outside;
        self
    }

    /// The grid placement.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Lower-left corner of cell (0, 0).
    pub fn origin(&self) -> [f64; 2] {
        self.grid.origin
    }

    /// Metres per cell.
    pub fn resolution(&self) -> f64 {
        self.grid.resolution
    }

    /// Cells along x.
    pub fn width(&self) -> usize {
        self.grid.width
    }

    /// Cells along y.
    pub fn height(&self) -> usize {
        self.grid.height
    }

    /// Row-major values, row 0 at the bottom.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The range values are clamped into.
    pub fn range(&self) -> ValueRange {
        self.range
    }

    /// The lookup in use.
    pub fn lookup(&self) -> Lookup {
        self.lookup
    }

    /// The outside-value rule in use.
    pub fn outside(&self) -> OutsideValue {
        self.outside
    }

    /// The value of one cell, or `None` if the cell does not exist.
    pub fn cell(&self, column: usize, row: usize) -> Option<Probability> {
        (column < self.grid.width && row < self.grid.height).then(|| self.raw(column, row))
    }

    /// The darkest cell value.
    pub fn darkest(&self) -> Probability {
        let min = self.values.iter().copied().fold(f64::INFINITY, f64::min);
        Probability::saturating(min)
    }

    /// The probability of feasibility at a ground-plane point, by the map's [`Lookup`] inside the
    /// half-open rectangle the grid covers and by its [`OutsideValue`] elsewhere.
    pub fn value_at(&self, x: f64, y: f64) -> Probability {
        let [cx, cy] = self.grid.to_cell_coordinates(x, y);
        self.value_at_cell_coordinates(cx, cy)
    }

    /// [`FeasibilityMap::value_at`] for a point in continuous cell coordinates.
    pub(crate) fn value_at_cell_coordinates(&self, cx: f64, cy: f64) -> Probability {
        if !(cx.is_finite() && cy.is_finite()) {
            return self.range.min();
        }
        let inside =
            cx >= 0.0 && cy >= 0.0 && cx < self.grid.width as f64 && cy < self.grid.height as f64;
        if !inside {
            return self.outside_value(cx, cy);
        }
        match self.lookup {
            Lookup::Nearest => self.raw(cx as usize, cy as usize),
            Lookup::Bilinear => self.bilinear(cx, cy),
        }
    }

    /// Bilinear interpolation of cell centres with edge clamping, at cell coordinates that need
    /// not be inside the grid.
    fn bilinear(&self, cx: f64, cy: f64) -> Probability {
        let (fx, fy) = (cx - 0.5, cy - 0.5);
        let (i, j) = (floor_to_i64(fx), floor_to_i64(fy));
        let (tx, ty) = (fx - i as f64, fy - j as f64);
        let v00 = self.clamped(i, j);
        let v10 = self.clamped(i + 1, j);
        let v01 = self.clamped(i, j + 1);
        let v11 = self.clamped(i + 1, j + 1);
        let value = (v00 * (1.0 - tx) + v10 * tx) * (1.0 - ty) + (v01 * (1.0 - tx) + v11 * tx) * ty;
        self.range.clamp(Probability::saturating(value))
    }

    /// The value of a cell given by signed indices: the cell itself inside the grid, the
    /// outside value (evaluated at the cell centre) beyond it.
    pub(crate) fn cell_or_outside(&self, column: i64, row: i64) -> Probability {
        if column >= 0
            && row >= 0
            && (column as u64) < self.grid.width as u64
            && (row as u64) < self.grid.height as u64
        {
            self.raw(column as usize, row as usize)
        } else {
            self.outside_value(column as f64 + 0.5, row as f64 + 0.5)
        }
    }

    fn raw(&self, column: usize, row: usize) -> Probability {
        // Stored values were validated and clamped at construction.
        Probability(self.values[row * self.grid.width + column])
    }

    fn clamped(&self, column: i64, row: i64) -> f64 {
        let c = column.clamp(0, self.grid.width as i64 - 1) as usize;
        let r = row.clamp(0, self.grid.height as i64 - 1) as usize;
        self.values[r * self.grid.width + c]
    }

    /// The outside value at cell coordinates `(cx, cy)` beyond the grid.
    fn outside_value(&self, cx: f64, cy: f64) -> Probability {
        match self.outside {
            OutsideValue::RangeMinimum => self.range.min(),
            OutsideValue::Value(p) => self.range.clamp(p),
            OutsideValue::NearestEdge => {
                let (w, h) = (self.grid.width as f64, self.grid.height as f64);
                match self.lookup {
                    Lookup::Nearest => self.raw(
                        cx.floor().clamp(0.0, w - 1.0) as usize,
                        cy.floor().clamp(0.0, h - 1.0) as usize,
                    ),
                    Lookup::Bilinear => self.bilinear(cx.clamp(0.0, w), cy.clamp(0.0, h)),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_by_two(lookup: Lookup) -> FeasibilityMap {
        let grid = Grid::new([0.0, 0.0], 1.0, 2, 2).expect("valid grid");
        // Bottom row 0.2, 0.4; top row 0.6, 0.8.
        FeasibilityMap::new(grid, vec![0.2, 0.4, 0.6, 0.8], ValueRange::PAPER)
            .expect("valid values")
            .with_lookup(lookup)
    }

    #[test]
    fn reach_is_bounded_in_cells() {
        let grid = Grid::new([1e308, 0.0], 0.1, 50, 40).expect("valid grid");
        let world = Bounds2::new([0.0, 0.0], [5.0, 4.0]);
        assert!(matches!(
            grid.check_reach(world),
            Err(MapError::OutOfReach { .. })
        ));
        let near = Grid::new([0.0, 0.0], 0.1, 50, 40).expect("valid grid");
        assert!(near.check_reach(world).is_ok());
        let far = Bounds2::new([0.0, 0.0], [2.0 * MAX_CELL_DISTANCE * 0.1, 4.0]);
        assert!(near.check_reach(far).is_err());
        let tiny = Grid::new([0.0, 0.0], 1e-300, 50, 40).expect("valid grid");
        assert!(tiny.check_reach(world).is_err());
    }

    #[test]
    fn grid_rejects_bad_geometry() {
        assert!(matches!(
            Grid::new([0.0, 0.0], 0.0, 1, 1),
            Err(MapError::InvalidResolution { .. })
        ));
        assert!(matches!(
            Grid::new([0.0, 0.0], -1.0, 1, 1),
            Err(MapError::InvalidResolution { .. })
        ));
        assert!(matches!(
            Grid::new([0.0, 0.0], f64::NAN, 1, 1),
            Err(MapError::InvalidResolution { .. })
        ));
        assert!(matches!(
            Grid::new([f64::INFINITY, 0.0], 1.0, 1, 1),
            Err(MapError::InvalidOrigin { .. })
        ));
        assert!(matches!(
            Grid::new([0.0, 0.0], 1.0, 0, 3),
            Err(MapError::Empty { .. })
        ));
        assert!(matches!(
            Grid::new([0.0, 0.0], 1.0, 100_000, 100_000),
            Err(MapError::TooLarge { .. })
        ));
        assert!(matches!(
            Grid::covering(Bounds2::new([0.0, 0.0], [1e9, 1.0]), 1e-3),
            Err(MapError::TooLarge { .. })
        ));
    }

    #[test]
    fn covering_rounds_up_without_float_surprises() {
        let grid = Grid::covering(Bounds2::new([0.0, 0.0], [10.0, 8.05]), 0.1).expect("valid");
        assert_eq!((grid.width(), grid.height()), (100, 81));
        assert_eq!(grid.cell_of(9.99, 0.0), Some((99, 0)));
        assert_eq!(grid.cell_of(-0.01, 0.0), None);
        assert_eq!(grid.cell_of(f64::NAN, 0.0), None);
    }

    #[test]
    fn values_are_validated_and_clamped() {
        let grid = Grid::new([0.0, 0.0], 1.0, 2, 1).expect("valid grid");
        let err = FeasibilityMap::new(grid, vec![0.5, f64::NAN], ValueRange::PAPER).unwrap_err();
        assert!(matches!(
            err,
            MapError::InvalidCellValue {
                column: 1,
                row: 0,
                ..
            }
        ));
        assert!(matches!(
            FeasibilityMap::new(grid, vec![0.5, 1.5], ValueRange::PAPER),
            Err(MapError::InvalidCellValue { .. })
        ));
        assert!(matches!(
            FeasibilityMap::new(grid, vec![0.5], ValueRange::PAPER),
            Err(MapError::ValueCount {
                expected: 2,
                found: 1,
                ..
            })
        ));
        let map = FeasibilityMap::new(grid, vec![0.0, 1.0], ValueRange::PAPER).expect("valid");
        assert_eq!(map.values(), &[0.1, 1.0]);
        assert_eq!(map.darkest().get(), 0.1);
    }

    #[test]
    fn nearest_lookup_reads_cells_row_zero_at_the_bottom() {
        let map = two_by_two(Lookup::Nearest);
        assert_eq!(map.value_at(0.5, 0.5).get(), 0.2);
        assert_eq!(map.value_at(1.5, 0.5).get(), 0.4);
        assert_eq!(map.value_at(0.5, 1.5).get(), 0.6);
        assert_eq!(map.value_at(1.99, 1.99).get(), 0.8);
        assert_eq!(map.cell(1, 1).map(Probability::get), Some(0.8));
        assert_eq!(map.cell(2, 0), None);
    }

    #[test]
    fn outside_values_follow_the_rule() {
        let map = two_by_two(Lookup::Nearest);
        assert_eq!(map.value_at(-1.0, 0.5).get(), 0.1);
        assert_eq!(map.value_at(2.0, 0.5).get(), 0.1, "upper border is outside");
        assert_eq!(map.value_at(f64::NAN, 0.5).get(), 0.1);
        let edge = map.clone().with_outside(OutsideValue::NearestEdge);
        assert_eq!(edge.value_at(5.0, 5.0).get(), 0.8);
        assert_eq!(edge.value_at(-5.0, 0.5).get(), 0.2);
        let fixed = map.with_outside(OutsideValue::Value(Probability::ZERO));
        assert_eq!(fixed.value_at(5.0, 5.0).get(), 0.1, "clamped into range");
    }

    #[test]
    fn bilinear_interpolates_between_centres_and_clamps_at_edges() {
        let map = two_by_two(Lookup::Bilinear);
        assert!((map.value_at(0.5, 0.5).get() - 0.2).abs() < 1e-12);
        assert!((map.value_at(1.0, 0.5).get() - 0.3).abs() < 1e-12);
        assert!((map.value_at(1.0, 1.0).get() - 0.5).abs() < 1e-12);
        assert!((map.value_at(0.1, 0.1).get() - 0.2).abs() < 1e-12);
        assert_eq!(map.value_at(-0.1, 0.5).get(), 0.1);
    }
}
