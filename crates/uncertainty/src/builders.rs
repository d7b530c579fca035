//! Ways to make a feasibility map: distance to walls, explicit areas, a grayscale PNG.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::distance::squared_distance_transform;
use crate::error::MapError;
use crate::geometry::{Bounds2, Shape, Wall2d};
use crate::map::{FeasibilityMap, Grid, MAX_CELLS};
use crate::probability::{Probability, ValueRange};

/// The shape of the distance-to-probability curve between the bright and the dark distance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FalloffProfile {
    /// Straight line from bright to dark (the default; easiest to reason about).
    #[default]
    Linear,
    /// Smoothstep `3t² − 2t³`: same end points, no kinks at the bright and dark distances.
    Smoothstep,
}

/// How distance to the nearest wall becomes a probability of feasibility.
///
/// With `t = clamp((d − bright_distance) / (dark_distance − bright_distance), 0, 1)` and the map's
/// range `[p_min, p_max]`:
///
/// `p(d) = p_max − (p_max − p_min) · s(t)`, where `s(t) = t` ([`FalloffProfile::Linear`]) or
/// `3t² − 2t³` ([`FalloffProfile::Smoothstep`]).
///
/// So `p` is `p_max` (white) within `bright_distance` of a wall, `p_min` (dark) beyond
/// `dark_distance`, and never increases with distance: walls are what a localiser sees, open
/// space localises poorly. The defaults (0.5 m, 2.5 m) suit PR2-scale offices: a band about one
/// robot footprint wide along walls is fully trusted and the middle of a 5 m room is dark.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DistanceFalloff {
    /// Distance (metres) up to which a cell is fully bright.
    pub bright_distance: f64,
    /// Distance (metres) from which a cell is fully dark.
    pub dark_distance: f64,
    /// Curve between the two.
    pub profile: FalloffProfile,
}

impl Default for DistanceFalloff {
    fn default() -> Self {
        Self {
            bright_distance: 0.5,
            dark_distance: 2.5,
            profile: FalloffProfile::Linear,
        }
    }
}

impl DistanceFalloff {
    /// Checks `0 <= bright_distance < dark_distance`, both finite.
    pub fn validate(&self) -> Result<(), MapError> {
        let (bright, dark) = (self.bright_distance, self.dark_distance);
        if bright.is_finite() && dark.is_finite() && bright >= 0.0 && bright < dark {
            Ok(())
        } else {
            Err(MapError::InvalidFalloff { bright, dark })
        }
    }

    /// The probability at distance `distance` (metres; infinity means no wall at all).
    pub fn probability(&self, distance: f64, range: ValueRange) -> Probability {
        let span = self.dark_distance - self.bright_distance;
        let t = ((distance - self.bright_distance) / span).clamp(0.0, 1.0);
        let t = if t.is_nan() { 1.0 } else { t };
        let s = match self.profile {
            FalloffProfile::Linear => t,
            FalloffProfile::Smoothstep => t * t * (3.0 - 2.0 * t),
        };
        range.lerp(1.0 - s)
    }
}

/// Input of [`distance_to_walls`].
#[derive(Debug, Clone, PartialEq)]
pub struct WallSpec {
    /// The rectangle the map covers.
    pub bounds: Bounds2,
    /// Metres per cell.
    pub resolution: f64,
    /// Wall footprints; walls outside `bounds` still count if within `dark_distance` of it.
    pub walls: Vec<Wall2d>,
    /// Distance-to-probability curve.
    pub falloff: DistanceFalloff,
    /// Range of the map's values.
    pub range: ValueRange,
}

/// A map whose values fall with distance to the nearest wall (the paper's Figs. 2, 3 and 5).
///
/// Every cell overlapped by a wall (touching counts, so walls thinner than a cell are never
/// lost) is a site; an exact Euclidean distance transform (see
/// [`squared_distance_transform`]) gives each cell centre's distance to the nearest site's
/// centre, which differs from the distance to the wall geometry by at most half a cell diagonal.
/// The raster extends `dark_distance` beyond the bounds so walls just outside the map are seen.
pub fn distance_to_walls(spec: &WallSpec) -> Result<FeasibilityMap, MapError> {
    spec.falloff.validate()?;
    let grid = Grid::covering(spec.bounds, spec.resolution)?;
    for (index, wall) in spec.walls.iter().enumerate() {
        wall.validate()
            .map_err(|reason| MapError::InvalidWall { index, reason })?;
    }
    let resolution = grid.resolution();
    let margin_cells = (spec.falloff.dark_distance / resolution).ceil();
    // The raster is at least 2·margin cells wide; a margin that alone passes the limit would
    // overflow the sizes below.
    if margin_cells >= MAX_CELLS as f64 {
        return Err(MapError::FalloffTooWide {
            dark: spec.falloff.dark_distance,
            resolution,
            limit: MAX_CELLS,
        });
    }
    let margin = margin_cells as usize + 1;
    let raster = Grid::new(
        [
            grid.origin()[0] - margin as f64 * resolution,
            grid.origin()[1] - margin as f64 * resolution,
        ],
        resolution,
        grid.width() + 2 * margin,
        grid.height() + 2 * margin,
    )?;
    let sites = rasterise_walls(&raster, &spec.walls);
    let squared = squared_distance_transform(&sites, raster.width(), raster.height())?;
    let mut values = Vec::with_capacity(grid.len());
    for row in 0..grid.height() {
        let start = raster.index(margin, row + margin);
        for &d2 in &squared[start..start + grid.width()] {
            let distance = d2.sqrt() * resolution;
            values.push(spec.falloff.probability(distance, spec.range).get());
        }
    }
    FeasibilityMap::new(grid, values, spec.range)
}

/// Marks every cell whose square the wall overlaps.
fn rasterise_walls(grid: &Grid, walls: &[Wall2d]) -> Vec<bool> {
    let mut sites = vec![false; grid.len()];
    let r = grid.resolution();
    let [x0, y0] = grid.origin();
    for wall in walls {
        let shape = wall.oriented_box();
        let aabb = shape.aabb();
        let [lo_x, lo_y] = grid.to_cell_coordinates(aabb.min[0], aabb.min[1]);
        let [hi_x, hi_y] = grid.to_cell_coordinates(aabb.max[0], aabb.max[1]);
        let clip = |v: f64, n: usize| v.floor().clamp(0.0, n as f64 - 1.0) as usize;
        if hi_x < 0.0 || hi_y < 0.0 || lo_x >= grid.width() as f64 || lo_y >= grid.height() as f64 {
            continue;
        }
        for row in clip(lo_y, grid.height())..=clip(hi_y, grid.height()) {
            for column in clip(lo_x, grid.width())..=clip(hi_x, grid.width()) {
                let lo = [x0 + column as f64 * r, y0 + row as f64 * r];
                let hi = [lo[0] + r, lo[1] + r];
                if shape.overlaps_aabb(lo, hi) {
                    sites[grid.index(column, row)] = true;
                }
            }
        }
    }
    sites
}

/// A shape with the feasibility value inside it.
///
/// In problem files the shape's fields and `value` sit side by side:
/// `{ shape = "circle", center = [3.0, 2.0], radius = 1.0, value = 0.1 }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "AreaRepr", into = "AreaRepr")]
pub struct Area {
    /// Where.
    pub shape: Shape,
    /// The probability of feasibility inside.
    pub value: Probability,
}

/// The flat file form of [`Area`]: one tagged variant per shape, each with `value`.
#[derive(Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
enum AreaRepr {
    Circle {
        center: [f64; 2],
        radius: f64,
        value: Probability,
    },
    Rectangle {
        min: [f64; 2],
        max: [f64; 2],
        value: Probability,
    },
    OrientedRectangle {
        center: [f64; 2],
        size: [f64; 2],
        #[serde(default)]
        angle: f64,
        value: Probability,
    },
    Polygon {
        vertices: Vec<[f64; 2]>,
        value: Probability,
    },
}

impl From<AreaRepr> for Area {
    fn from(repr: AreaRepr) -> Self {
        match repr {
            AreaRepr::Circle {
                center,
                radius,
                value,
            } => Area {
                shape: Shape::Circle { center, radius },
                value,
            },
            AreaRepr::Rectangle { min, max, value } => Area {
                shape: Shape::Rectangle { min, max },
                value,
            },
            AreaRepr::OrientedRectangle {
                center,
                size,
                angle,
                value,
            } => Area {
                shape: Shape::OrientedRectangle {
                    center,
                    size,
                    angle,
                },
                value,
            },
            AreaRepr::Polygon { vertices, value } => Area {
                shape: Shape::Polygon { vertices },
                value,
            },
        }
    }
}

impl From<Area> for AreaRepr {
    fn from(area: Area) -> Self {
        let value = area.value;
        match area.shape {
            Shape::Circle { center, radius } => AreaRepr::Circle {
                center,
                radius,
                value,
            },
            Shape::Rectangle { min, max } => AreaRepr::Rectangle { min, max, value },
            Shape::OrientedRectangle {
                center,
                size,
                angle,
            } => AreaRepr::OrientedRectangle {
                center,
                size,
                angle,
                value,
            },
            Shape::Polygon { vertices } => AreaRepr::Polygon { vertices, value },
        }
    }
}

/// Input of [`areas`].
#[derive(Debug, Clone, PartialEq)]
pub struct AreasSpec {
    /// The rectangle the map covers.
    pub bounds: Bounds2,
    /// Metres per cell.
    pub resolution: f64,
    /// Value where no area lies.
    pub background: Probability,
    /// Areas in painting order: later areas override earlier ones where they overlap.
    pub areas: Vec<Area>,
    /// Width (metres) of a smooth blend across each area's border, centred on it; 0 gives hard
    /// edges.
    pub soft_edge: f64,
    /// Range of the map's values.
    pub range: ValueRange,
}

/// The most cell evaluations [`areas`] makes (each area counts the cells of its box): forty maps
/// of [`MAX_CELLS`], a few seconds of painting, so thousands of map-wide areas on a fine grid fail
/// with [`MapError::TooMuchPainting`] instead of running for minutes.
pub const MAX_PAINTED_CELLS: usize = 40 * MAX_CELLS;

/// A map painted from explicit areas over a background (the paper's Fig. 4).
///
/// Each cell is decided at its centre. Areas are painted in order, each over the result so far:
/// with hard edges a cell takes the value of the last area containing its centre; with a soft
/// edge of width `w`, an area's weight is smoothstep of `1/2 − sd/w` clamped to [0, 1] (`sd` the
/// signed distance to its border, negative inside) and the cell blends toward the area's value
/// by that weight.
///
/// An area is evaluated only over the cells whose centres lie within its bounding box widened by
/// `w/2` and one cell: everywhere else its weight is 0, so the cost grows with the cells the
/// areas cover, not with cells × areas, and every cell gets the value painting it with every
/// area would give, bit for bit.
pub fn areas(spec: &AreasSpec) -> Result<FeasibilityMap, MapError> {
    let grid = Grid::covering(spec.bounds, spec.resolution)?;
    if !(spec.soft_edge.is_finite() && spec.soft_edge >= 0.0) {
        return Err(MapError::InvalidSoftEdge {
            value: spec.soft_edge,
        });
    }
    for (index, area) in spec.areas.iter().enumerate() {
        area.shape
            .validate()
            .map_err(|reason| MapError::InvalidArea { index, reason })?;
    }
    let reach = area_reach(&grid, spec.soft_edge);
    let painted = spec.areas.iter().fold(0usize, |total, area| {
        let cells = cells_near(&grid, area.shape.aabb(), reach)
            .map_or(0, |(columns, rows)| columns.count() * rows.count());
        total.saturating_add(cells)
    });
    if painted > MAX_PAINTED_CELLS {
        return Err(MapError::TooMuchPainting {
            cells: painted,
            limit: MAX_PAINTED_CELLS,
        });
    }
    let mut values = vec![spec.background.get(); grid.len()];
    for area in &spec.areas {
        paint_area(&grid, area, spec.soft_edge, &mut values);
    }
    // Saturating and clamping into the range in one pass: what `FeasibilityMap::new` would check
    // and clamp, for values that are probabilities by construction.
    for value in &mut values {
        *value = spec.range.clamp(Probability::saturating(*value)).get();
    }
    Ok(FeasibilityMap::from_clamped(grid, values, spec.range))
}

/// The weight of an area at a cell centre `sd` from its border (negative inside): smoothstep of
/// `1/2 − sd/w` clamped to [0, 1] with a soft edge `w > 0`, else 1 inside (border included) and
/// 0 outside. It is 0 wherever `sd ≥ w/2`.
fn area_weight(sd: f64, soft_edge: f64) -> f64 {
    if soft_edge > 0.0 {
        let t = (0.5 - sd / soft_edge).clamp(0.0, 1.0);
        t * t * (3.0 - 2.0 * t)
    } else if sd <= 0.0 {
        1.0
    } else {
        0.0
    }
}

/// How far beyond its box an area's weight can be above 0: it is 0 from w/2 outside the border
/// on, and a further cell of margin keeps rounding in the distances (ulps) from ever leaving out
/// a cell whose weight is not 0.
fn area_reach(grid: &Grid, soft_edge: f64) -> f64 {
    soft_edge / 2.0 + grid.resolution()
}

/// Blends one area into `values` over the cells it can reach.
fn paint_area(grid: &Grid, area: &Area, soft_edge: f64, values: &mut [f64]) {
    let reach = area_reach(grid, soft_edge);
    let Some((columns, rows)) = cells_near(grid, area.shape.aabb(), reach) else {
        return;
    };
    let target = area.value.get();
    let circle = match area.shape {
        Shape::Circle { center, radius } => Some(CircleBands::new(center, radius, soft_edge)),
        _ => None,
    };
    for row in rows {
        for column in columns.clone() {
            let centre = grid.cell_center(column, row);
            let weight = match circle.as_ref().and_then(|c| c.certain_weight(centre)) {
                Some(weight) => weight,
                None => area_weight(area.shape.signed_distance(centre), soft_edge),
            };
            let value = &mut values[grid.index(column, row)];
            // Full weight assigns exactly, so hard-edged areas keep their literal value.
            if weight >= 1.0 {
                *value = target;
            } else if weight > 0.0 {
                *value += (target - *value) * weight;
            }
        }
    }
}

/// The column and row ranges of the cells whose centres lie within `reach` of `aabb` (a superset
/// by up to one cell per side); `None` if no cell does.
fn cells_near(
    grid: &Grid,
    aabb: Bounds2,
    reach: f64,
) -> Option<(
    std::ops::RangeInclusive<usize>,
    std::ops::RangeInclusive<usize>,
)> {
    let [x0, y0] = grid.origin();
    let r = grid.resolution();
    // Cell c's centre is origin + (c + 1/2)·r; the bounds are floats (possibly huge), so they are
    // clamped before becoming indices.
    let range = |lo: f64, hi: f64, origin: f64, count: usize| {
        let first = ((lo - reach - origin) / r - 0.5).floor();
        let last = ((hi + reach - origin) / r - 0.5).ceil();
        let top = (count - 1) as f64;
        (last >= 0.0 && first <= top).then(|| first.max(0.0) as usize..=last.min(top) as usize)
    };
    let columns = range(aabb.min[0], aabb.max[0], x0, grid.width())?;
    let rows = range(aabb.min[1], aabb.max[1], y0, grid.height())?;
    Some((columns, rows))
}

/// A circle's weight decided from the squared distance to its centre where that is beyond doubt:
/// 0 well outside `radius + w/2`, 1 well inside `radius − w/2`; in the band between (relative
/// width 1e-9 on each side, far above the ulps of the exact test) the exact signed distance
/// decides. Saves a `hypot` on almost every cell of a circle's box.
struct CircleBands {
    center: [f64; 2],
    /// Squared distances beyond which the weight is 0.
    outside: f64,
    /// Squared distances below which the weight is 1 (negative when no such disc exists).
    inside: f64,
}

impl CircleBands {
    const SLACK: f64 = 1e-9;

    fn new(center: [f64; 2], radius: f64, soft_edge: f64) -> Self {
        let outer = radius + soft_edge / 2.0;
        let inner = radius - soft_edge / 2.0;
        Self {
            center,
            outside: outer * outer * (1.0 + Self::SLACK),
            inside: if inner > 0.0 {
                inner * inner * (1.0 - Self::SLACK)
            } else {
                -1.0
            },
        }
    }

    fn certain_weight(&self, p: [f64; 2]) -> Option<f64> {
        let (dx, dy) = (p[0] - self.center[0], p[1] - self.center[1]);
        let d2 = dx * dx + dy * dy;
        if d2 > self.outside {
            Some(0.0)
        } else if d2 < self.inside {
            Some(1.0)
        } else {
            None
        }
    }
}

/// Where a PNG image lies on the ground plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PngPlacement {
    /// World position of the image's lower-left corner.
    pub origin: [f64; 2],
    /// Metres per pixel.
    pub resolution: f64,
    /// Range the gray levels are clamped into.
    pub range: ValueRange,
}

/// A map from PNG bytes: gray level / maximum level is the probability (white = 1.0), clamped
/// into the range. The top image row is the highest y, as in a figure.
///
/// Grayscale (1–16 bit), gray+alpha, RGB, RGBA and palette images are accepted; colour is turned
/// into gray by Rec. 601 luma `0.299 R + 0.587 G + 0.114 B`; alpha is ignored (the map has no
/// transparency).
pub fn from_png(bytes: &[u8], placement: &PngPlacement) -> Result<FeasibilityMap, MapError> {
    decode_png(bytes, placement, "<memory>")
}

/// [`from_png`] reading from a file.
pub fn from_png_file(path: &Path, placement: &PngPlacement) -> Result<FeasibilityMap, MapError> {
    let bytes = std::fs::read(path).map_err(|source| MapError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    decode_png(&bytes, placement, &path.display().to_string())
}

fn decode_png(
    bytes: &[u8],
    placement: &PngPlacement,
    origin: &str,
) -> Result<FeasibilityMap, MapError> {
    let image_error = |reason: String| MapError::Image {
        origin: origin.to_string(),
        reason,
    };
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    // Expand palettes to RGB and low bit depths to 8 bits; 16-bit samples stay 16-bit.
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder
        .read_info()
        .map_err(|e| image_error(e.to_string()))?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| image_error("image too large to decode".into()))?;
    let (width, height) = (reader.info().width as usize, reader.info().height as usize);
    let grid = Grid::new(placement.origin, placement.resolution, width, height)?;
    let mut buffer = vec![0; size];
    let frame = reader
        .next_frame(&mut buffer)
        .map_err(|e| image_error(e.to_string()))?;
    let (color, depth) = reader.output_color_type();
    let channels = match color {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::Indexed => {
            return Err(image_error("palette was not expanded to RGB".into()));
        }
    };
    let bytes_per_sample = match depth {
        png::BitDepth::Eight => 1,
        png::BitDepth::Sixteen => 2,
        other => {
            return Err(image_error(format!(
                "unexpected bit depth {other:?} after expansion"
            )));
        }
    };
    let stride = frame.line_size;
    let pixel_bytes = channels * bytes_per_sample;
    if stride < width * pixel_bytes || buffer.len() < stride * height {
        return Err(image_error(
            "decoded image is shorter than its header says".into(),
        ));
    }
    let sample = |at: usize| -> f64 {
        if bytes_per_sample == 1 {
            f64::from(buffer[at]) / 255.0
        } else {
            f64::from(u16::from_be_bytes([buffer[at], buffer[at + 1]])) / 65535.0
        }
    };
    let mut values = vec![0.0; width * height];
    for image_row in 0..height {
        let map_row = height - 1 - image_row;
        for column in 0..width {
            let at = image_row * stride + column * pixel_bytes;
            let gray = if channels >= 3 {
                0.299 * sample(at)
                    + 0.587 * sample(at + bytes_per_sample)
                    + 0.114 * sample(at + 2 * bytes_per_sample)
            } else {
                sample(at)
            };
            values[grid.index(column, map_row)] = gray.clamp(0.0, 1.0);
        }
    }
    FeasibilityMap::new(grid, values, placement.range)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use proptest::prelude::*;

    fn room(falloff: DistanceFalloff) -> WallSpec {
        // A 10 m × 6 m room, 0.1 m walls along all four sides.
        let t = 0.1;
        WallSpec {
            bounds: Bounds2::new([0.0, 0.0], [10.0, 6.0]),
            resolution: 0.1,
            walls: vec![
                Wall2d::Segment {
                    from: [0.0, 0.0],
                    to: [10.0, 0.0],
                    thickness: t,
                },
                Wall2d::Segment {
                    from: [0.0, 6.0],
                    to: [10.0, 6.0],
                    thickness: t,
                },
                Wall2d::Segment {
                    from: [0.0, 0.0],
                    to: [0.0, 6.0],
                    thickness: t,
                },
                Wall2d::Segment {
                    from: [10.0, 0.0],
                    to: [10.0, 6.0],
                    thickness: t,
                },
            ],
            falloff,
            range: ValueRange::PAPER,
        }
    }

    #[test]
    fn falloff_is_bright_near_dark_far_and_monotone() {
        for profile in [FalloffProfile::Linear, FalloffProfile::Smoothstep] {
            let f = DistanceFalloff {
                profile,
                ..DistanceFalloff::default()
            };
            let r = ValueRange::PAPER;
            assert_eq!(f.probability(0.0, r).get(), 1.0);
            assert_eq!(f.probability(0.5, r).get(), 1.0);
            assert!((f.probability(1.5, r).get() - 0.55).abs() < 1e-12);
            assert!((f.probability(2.5, r).get() - 0.1).abs() < 1e-12);
            assert!((f.probability(f64::INFINITY, r).get() - 0.1).abs() < 1e-12);
            let mut previous = 1.0;
            for step in 0..=60 {
                let p = f.probability(step as f64 * 0.05, r).get();
                assert!(p <= previous + 1e-15, "{profile:?} rises at step {step}");
                previous = p;
            }
        }
    }

    #[test]
    fn falloff_rejects_unordered_distances() {
        let f = DistanceFalloff {
            bright_distance: 2.0,
            dark_distance: 1.0,
            ..DistanceFalloff::default()
        };
        assert!(matches!(f.validate(), Err(MapError::InvalidFalloff { .. })));
        let f = DistanceFalloff {
            bright_distance: f64::NAN,
            ..DistanceFalloff::default()
        };
        assert!(f.validate().is_err());
    }

    #[test]
    fn thousands_of_map_wide_areas_on_a_fine_grid_are_refused() {
        let wide = Area {
            shape: Shape::Circle {
                center: [5.0, 5.0],
                radius: 100.0,
            },
            value: Probability::new(0.5).expect("probability"),
        };
        let spec = |count: usize| AreasSpec {
            bounds: Bounds2::new([0.0, 0.0], [10.0, 10.0]),
            resolution: 0.002,
            background: Probability::ONE,
            areas: vec![wide.clone(); count],
            soft_edge: 0.0,
            range: ValueRange::PAPER,
        };
        // 25 million cells per area.
        assert!(matches!(
            areas(&spec(41)),
            Err(MapError::TooMuchPainting { cells, limit })
                if cells == 41 * 25_000_000 && limit == MAX_PAINTED_CELLS
        ));
    }

    #[test]
    fn a_dark_distance_past_the_cell_limit_is_refused() {
        for dark in [1e300, 1e7] {
            let falloff = DistanceFalloff {
                dark_distance: dark,
                ..DistanceFalloff::default()
            };
            assert!(
                matches!(
                    distance_to_walls(&room(falloff)),
                    Err(MapError::FalloffTooWide { .. } | MapError::TooLarge { .. })
                ),
                "dark_distance {dark}"
            );
        }
    }

    #[test]
    fn room_is_bright_along_walls_and_dark_in_the_middle() {
        let map = distance_to_walls(&room(DistanceFalloff::default())).expect("valid room");
        assert_eq!((map.width(), map.height()), (100, 60));
        assert_eq!(map.value_at(0.3, 3.0).get(), 1.0);
        assert_eq!(map.value_at(9.75, 3.0).get(), 1.0);
        assert!((map.value_at(5.0, 3.0).get() - 0.1).abs() < 1e-12);
        // 1.55 m from the left wall's cell centres: halfway down the ramp.
        let mid = map.value_at(1.55, 3.0).get();
        assert!((mid - 0.55).abs() < 0.05, "got {mid}");
    }

    #[test]
    fn walls_outside_the_bounds_still_light_the_edge() {
        let spec = WallSpec {
            bounds: Bounds2::new([0.0, 0.0], [4.0, 4.0]),
            resolution: 0.1,
            walls: vec![Wall2d::Rectangle {
                center: [-0.3, 2.0],
                size: [0.2, 4.0],
                angle: 0.0,
            }],
            falloff: DistanceFalloff::default(),
            range: ValueRange::PAPER,
        };
        let map = distance_to_walls(&spec).expect("valid");
        assert_eq!(map.value_at(0.05, 2.0).get(), 1.0);
        assert!((map.value_at(3.95, 2.0).get() - 0.1).abs() < 1e-12);
    }

    #[test]
    fn no_walls_is_dark_everywhere() {
        let mut spec = room(DistanceFalloff::default());
        spec.walls.clear();
        let map = distance_to_walls(&spec).expect("valid");
        assert!(map.values().iter().all(|&v| (v - 0.1).abs() < 1e-12));
    }

    #[test]
    fn bad_wall_is_reported_by_index() {
        let mut spec = room(DistanceFalloff::default());
        spec.walls.push(Wall2d::Rectangle {
            center: [f64::NAN, 0.0],
            size: [1.0, 1.0],
            angle: 0.0,
        });
        assert!(matches!(
            distance_to_walls(&spec),
            Err(MapError::InvalidWall { index: 4, .. })
        ));
    }

    #[test]
    fn thin_diagonal_wall_is_never_lost() {
        let spec = WallSpec {
            bounds: Bounds2::new([0.0, 0.0], [5.0, 5.0]),
            resolution: 0.1,
            walls: vec![Wall2d::Segment {
                from: [0.0, 0.0],
                to: [5.0, 5.0],
                thickness: 0.0,
            }],
            falloff: DistanceFalloff::default(),
            range: ValueRange::PAPER,
        };
        let map = distance_to_walls(&spec).expect("valid");
        for i in 0..50 {
            let p = 0.05 + i as f64 * 0.1;
            assert_eq!(map.value_at(p, p).get(), 1.0, "at {p}");
        }
    }

    fn area_spec(areas: Vec<Area>, soft_edge: f64) -> AreasSpec {
        AreasSpec {
            bounds: Bounds2::new([0.0, 0.0], [10.0, 10.0]),
            resolution: 0.1,
            background: Probability::ONE,
            areas,
            soft_edge,
            range: ValueRange::PAPER,
        }
    }

    fn p(v: f64) -> Probability {
        Probability::new(v).expect("valid probability")
    }

    #[test]
    fn later_areas_override_earlier_ones() {
        let map = areas(&area_spec(
            vec![
                Area {
                    shape: Shape::Rectangle {
                        min: [2.0, 2.0],
                        max: [8.0, 8.0],
                    },
                    value: p(0.3),
                },
                Area {
                    shape: Shape::Circle {
                        center: [5.0, 5.0],
                        radius: 1.0,
                    },
                    value: p(0.7),
                },
                Area {
                    shape: Shape::Polygon {
                        vertices: vec![[0.0, 9.0], [1.0, 9.0], [0.5, 10.0]],
                    },
                    value: p(0.0),
                },
            ],
            0.0,
        ))
        .expect("valid");
        assert_eq!(map.value_at(1.0, 1.0).get(), 1.0);
        assert_eq!(map.value_at(3.0, 3.0).get(), 0.3);
        assert_eq!(map.value_at(5.0, 5.0).get(), 0.7);
        assert_eq!(map.value_at(0.5, 9.3).get(), 0.1, "clamped to range");
    }

    #[test]
    fn soft_edges_blend_monotonically_across_the_border() {
        let map = areas(&area_spec(
            vec![Area {
                shape: Shape::Rectangle {
                    min: [5.0, 0.0],
                    max: [10.0, 10.0],
                },
                value: p(0.2),
            }],
            1.0,
        ))
        .expect("valid");
        assert_eq!(map.value_at(4.0, 5.0).get(), 1.0);
        assert_eq!(map.value_at(6.0, 5.0).get(), 0.2);
        let border = map.value_at(5.01, 5.0).get();
        assert!(border > 0.2 && border < 1.0);
        let mut previous = 1.0;
        for i in 0..30 {
            let v = map.value_at(3.55 + i as f64 * 0.1, 5.0).get();
            assert!(v <= previous + 1e-12);
            previous = v;
        }
    }

    #[test]
    fn bad_area_and_soft_edge_are_reported() {
        let bad = Area {
            shape: Shape::Circle {
                center: [0.0, 0.0],
                radius: -1.0,
            },
            value: p(0.5),
        };
        assert!(matches!(
            areas(&area_spec(vec![bad], 0.0)),
            Err(MapError::InvalidArea { index: 0, .. })
        ));
        assert!(matches!(
            areas(&area_spec(Vec::new(), -1.0)),
            Err(MapError::InvalidSoftEdge { .. })
        ));
    }

    /// The definition `areas` implements: every area evaluated at every cell centre.
    fn areas_everywhere(spec: &AreasSpec) -> FeasibilityMap {
        let grid = Grid::covering(spec.bounds, spec.resolution).expect("valid grid");
        let mut values = Vec::with_capacity(grid.len());
        for row in 0..grid.height() {
            for column in 0..grid.width() {
                let centre = grid.cell_center(column, row);
                let mut value = spec.background.get();
                for area in &spec.areas {
                    let weight = area_weight(area.shape.signed_distance(centre), spec.soft_edge);
                    if weight >= 1.0 {
                        value = area.value.get();
                    } else if weight > 0.0 {
                        value += (area.value.get() - value) * weight;
                    }
                }
                values.push(Probability::saturating(value).get());
            }
        }
        FeasibilityMap::new(grid, values, spec.range).expect("probabilities")
    }

    fn any_shape() -> impl Strategy<Value = Shape> {
        let point = || [-3.0..13.0f64, -3.0..13.0f64];
        prop_oneof![
            (point(), 0.0..4.0f64).prop_map(|(center, radius)| Shape::Circle { center, radius }),
            (point(), [0.0..5.0f64, 0.0..5.0f64]).prop_map(|(min, size)| Shape::Rectangle {
                min,
                max: [min[0] + size[0], min[1] + size[1]],
            }),
            (point(), [0.0..5.0f64, 0.0..5.0f64], -4.0..4.0f64).prop_map(
                |(center, size, angle)| Shape::OrientedRectangle {
                    center,
                    size,
                    angle
                }
            ),
            proptest::collection::vec(point(), 3..7)
                .prop_map(|vertices| Shape::Polygon { vertices }),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Painting each area over its box only changes no cell's bits: the soft edge, areas
        /// partly or wholly off the map and circles decided by squared distance included.
        #[test]
        fn painting_boxes_only_is_bit_identical_to_painting_everywhere(
            shapes in proptest::collection::vec(any_shape(), 0..6),
            levels in proptest::collection::vec(0.0..=1.0f64, 6),
            soft_edge in prop_oneof![Just(0.0), 0.0..3.0f64],
            resolution in prop_oneof![Just(0.1), 0.05..0.7f64],
        ) {
            let areas_list = shapes
                .into_iter()
                .zip(levels)
                .map(|(shape, level)| Area { shape, value: p(level) })
                .collect();
            let spec = AreasSpec {
                resolution,
                background: p(0.9),
                ..area_spec(areas_list, soft_edge)
            };
            let map = areas(&spec).expect("valid spec");
            let expected = areas_everywhere(&spec);
            prop_assert_eq!(map.values().len(), expected.values().len());
            for (i, (got, want)) in map.values().iter().zip(expected.values()).enumerate() {
                prop_assert_eq!(got.to_bits(), want.to_bits(), "cell {}", i);
            }
        }
    }

    #[test]
    fn an_area_off_the_map_paints_nothing_and_a_huge_one_everything() {
        let far = Area {
            shape: Shape::Circle {
                center: [1e300, -1e300],
                radius: 1.0,
            },
            value: p(0.2),
        };
        let map = areas(&area_spec(vec![far], 0.5)).expect("valid");
        assert!(map.values().iter().all(|&v| v == 1.0));
        let huge = Area {
            shape: Shape::Rectangle {
                min: [-1e300, -1e300],
                max: [1e300, 1e300],
            },
            value: p(0.4),
        };
        let map = areas(&area_spec(vec![huge], 0.0)).expect("valid");
        assert!(map.values().iter().all(|&v| v == 0.4));
    }

    /// Test PNGs, encoded with the same crate that decodes them.
    pub(crate) fn encode(
        width: u32,
        height: u32,
        color: png::ColorType,
        depth: png::BitDepth,
        data: &[u8],
    ) -> Vec<u8> {
        let mut out = Vec::new();
        let mut encoder = png::Encoder::new(&mut out, width, height);
        encoder.set_color(color);
        encoder.set_depth(depth);
        let mut writer = encoder.write_header().expect("header");
        writer.write_image_data(data).expect("data");
        writer.finish().expect("finish");
        out
    }

    fn placement() -> PngPlacement {
        PngPlacement {
            origin: [1.0, 2.0],
            resolution: 0.5,
            range: ValueRange::PAPER,
        }
    }

    #[test]
    fn png_gray_top_row_is_highest_y() {
        // 2 × 2: top row white, black; bottom row gray 128, white.
        let bytes = encode(
            2,
            2,
            png::ColorType::Grayscale,
            png::BitDepth::Eight,
            &[255, 0, 128, 255],
        );
        let map = from_png(&bytes, &placement()).expect("valid png");
        assert_eq!(map.origin(), [1.0, 2.0]);
        assert_eq!(map.value_at(1.25, 2.75).get(), 1.0);
        assert_eq!(map.value_at(1.75, 2.75).get(), 0.1);
        assert!((map.value_at(1.25, 2.25).get() - 128.0 / 255.0).abs() < 1e-12);
    }

    #[test]
    fn png_colour_alpha_and_sixteen_bit_convert_to_gray() {
        let rgba = encode(
            1,
            1,
            png::ColorType::Rgba,
            png::BitDepth::Eight,
            &[255, 0, 0, 7],
        );
        let map = from_png(&rgba, &placement()).expect("valid png");
        assert!((map.values()[0] - 0.299).abs() < 1e-12);
        let gray16 = encode(
            1,
            1,
            png::ColorType::Grayscale,
            png::BitDepth::Sixteen,
            &[0x80, 0x00],
        );
        let map = from_png(&gray16, &placement()).expect("valid png");
        assert!((map.values()[0] - 32768.0 / 65535.0).abs() < 1e-12);
        let gray_alpha = encode(
            1,
            1,
            png::ColorType::GrayscaleAlpha,
            png::BitDepth::Eight,
            &[51, 0],
        );
        let map = from_png(&gray_alpha, &placement()).expect("valid png");
        assert!((map.values()[0] - 0.2).abs() < 1e-12);
        let one_bit = encode(
            8,
            1,
            png::ColorType::Grayscale,
            png::BitDepth::One,
            &[0b1010_0000],
        );
        let map = from_png(&one_bit, &placement()).expect("valid png");
        assert_eq!(&map.values()[..3], &[1.0, 0.1, 1.0]);
    }

    #[test]
    fn png_garbage_and_missing_files_are_errors() {
        assert!(matches!(
            from_png(b"not a png", &placement()),
            Err(MapError::Image { .. })
        ));
        let mut truncated = encode(
            4,
            4,
            png::ColorType::Grayscale,
            png::BitDepth::Eight,
            &[9; 16],
        );
        truncated.truncate(truncated.len() - 20);
        assert!(from_png(&truncated, &placement()).is_err());
        assert!(matches!(
            from_png_file(Path::new("/nonexistent/map.png"), &placement()),
            Err(MapError::Io { .. })
        ));
        let bytes = encode(1, 1, png::ColorType::Grayscale, png::BitDepth::Eight, &[9]);
        let bad = PngPlacement {
            resolution: 0.0,
            ..placement()
        };
        assert!(matches!(
            from_png(&bytes, &bad),
            Err(MapError::InvalidResolution { .. })
        ));
    }
}
