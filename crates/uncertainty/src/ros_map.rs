//! ROS map_server maps: a YAML description and its PGM or PNG image, read with map_server's
//! semantics into an occupancy grid, which becomes a feasibility map and, if asked, the boxes of
//! its occupied cells.
//!
//! The YAML keys are map_server's: `image`, `resolution`, `origin = [x, y, yaw]`, `negate`,
//! `occupied_thresh`, `free_thresh` (all required, as map_server requires them) and `mode`
//! (`trinary`, the default, `scale` or `raw`). Other keys are ignored, as map_server ignores them.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::MapError;
use crate::geometry::Bounds2;
use crate::map::{FeasibilityMap, Grid};
use crate::probability::ValueRange;

/// The occupancy of a cell the map says nothing about, as `nav_msgs/OccupancyGrid` writes it.
pub const UNKNOWN: i8 = -1;

/// The occupancy of an occupied cell (`nav_msgs/OccupancyGrid`'s 100).
pub const OCCUPIED: i8 = 100;

/// How map_server turns gray levels into occupancy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RosMapMode {
    /// Occupied (100), free (0) or unknown (−1) by the two thresholds.
    #[default]
    Trinary,
    /// As trinary, but levels between the thresholds scale to occupancy 0–99 instead of unknown
    /// (and fully transparent pixels are unknown).
    Scale,
    /// The gray level is the occupancy itself: 0–100, anything else unknown.
    Raw,
}

/// A map_server YAML file, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct RosMapYaml {
    /// The image, resolved against the YAML's directory.
    pub image: PathBuf,
    /// Metres per pixel.
    pub resolution: f64,
    /// World position of the image's lower-left pixel's lower-left corner.
    pub origin: [f64; 2],
    /// Whether white means occupied instead of free.
    pub negate: bool,
    /// Occupancy above which a pixel is occupied.
    pub occupied_thresh: f64,
    /// Occupancy below which a pixel is free.
    pub free_thresh: f64,
    /// Gray level to occupancy.
    pub mode: RosMapMode,
}

/// The file as written; `negate` is map_server's integer 0 or 1, or a YAML boolean.
#[derive(Deserialize)]
struct RawYaml {
    image: PathBuf,
    resolution: f64,
    origin: [f64; 3],
    negate: Flag,
    occupied_thresh: f64,
    free_thresh: f64,
    #[serde(default)]
    mode: RosMapMode,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum Flag {
    Bool(bool),
    Int(i64),
}

impl RosMapYaml {
    /// Reads and validates a map_server YAML file.
    pub fn load(path: &Path) -> Result<Self, MapError> {
        let text = std::fs::read_to_string(path).map_err(|source| MapError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses and validates YAML text; `path` names it in errors and anchors the image.
    pub fn parse(text: &str, path: &Path) -> Result<Self, MapError> {
        let raw: RawYaml = serde_yaml_ng::from_str(text).map_err(|e| MapError::RosMapYaml {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        let invalid = |key: &'static str, reason: String| MapError::RosMapKey {
            path: path.to_path_buf(),
            key,
            reason,
        };
        if !(raw.resolution.is_finite() && raw.resolution > 0.0) {
            return Err(invalid(
                "resolution",
                format!(
                    "must be a positive number of metres per pixel, got {}",
                    raw.resolution
                ),
            ));
        }
        let [x, y, yaw] = raw.origin;
        if !(x.is_finite() && y.is_finite()) {
            return Err(invalid(
                "origin",
                format!("must be finite, got {:?}", raw.origin),
            ));
        }
        // Feasibility maps are axis-aligned grids; map_server itself publishes the yaw but most
        // of its consumers ignore it, so a turned map is refused rather than silently misplaced.
        if yaw != 0.0 {
            return Err(invalid(
                "origin",
                format!("yaw {yaw} is not supported: the map must be axis-aligned (yaw 0)"),
            ));
        }
        let negate = match raw.negate {
            Flag::Bool(b) => b,
            Flag::Int(0) => false,
            Flag::Int(1) => true,
            Flag::Int(other) => {
                return Err(invalid("negate", format!("must be 0 or 1, got {other}")));
            }
        };
        for (key, value) in [
            ("occupied_thresh", raw.occupied_thresh),
            ("free_thresh", raw.free_thresh),
        ] {
            if !(0.0..=1.0).contains(&value) {
                return Err(invalid(key, format!("must lie in [0, 1], got {value}")));
            }
        }
        if raw.free_thresh >= raw.occupied_thresh {
            return Err(invalid(
                "free_thresh",
                format!(
                    "must be below occupied_thresh {}, got {}",
                    raw.occupied_thresh, raw.free_thresh
                ),
            ));
        }
        let dir = path.parent().unwrap_or(Path::new("."));
        Ok(Self {
            image: dir.join(raw.image),
            resolution: raw.resolution,
            origin: [x, y],
            negate,
            occupied_thresh: raw.occupied_thresh,
            free_thresh: raw.free_thresh,
            mode: raw.mode,
        })
    }

    /// The occupancy map_server gives a pixel whose colour channels average `mean` (0–255),
    /// `transparent` if its alpha is 0.
    pub fn occupancy(&self, mean: f64, transparent: bool) -> i8 {
        let level = if self.negate { 255.0 - mean } else { mean };
        if self.mode == RosMapMode::Raw {
            let level = level.round();
            return if (0.0..=f64::from(OCCUPIED)).contains(&level) {
                level as i8
            } else {
                UNKNOWN
            };
        }
        let p = (255.0 - level) / 255.0;
        if p > self.occupied_thresh {
            OCCUPIED
        } else if p < self.free_thresh {
            0
        } else if self.mode == RosMapMode::Trinary || transparent {
            UNKNOWN
        } else {
            // map_server's `99 * ratio`, truncated as its assignment to an int8 truncates.
            (99.0 * (p - self.free_thresh) / (self.occupied_thresh - self.free_thresh)) as i8
        }
    }
}

/// An occupancy grid (`nav_msgs/OccupancyGrid` values: −1 unknown, 0 free to 100 occupied),
/// row 0 at the bottom like every [`Grid`].
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    grid: Grid,
    cells: Vec<i8>,
}

impl OccupancyGrid {
    /// Reads a map_server YAML file and its image.
    pub fn load(yaml_path: &Path) -> Result<Self, MapError> {
        let yaml = RosMapYaml::load(yaml_path)?;
        let bytes = std::fs::read(&yaml.image).map_err(|source| MapError::Io {
            path: yaml.image.clone(),
            source,
        })?;
        Self::from_image(&yaml, &bytes)
    }

    /// The occupancy of an image's bytes (PGM, P5 or P2, or PNG) placed as `yaml` says.
    pub fn from_image(yaml: &RosMapYaml, bytes: &[u8]) -> Result<Self, MapError> {
        let pixels = if bytes.starts_with(b"P5") || bytes.starts_with(b"P2") {
            parse_pgm(bytes)
        } else {
            decode_png(bytes, yaml.mode)
        }
        .map_err(|reason| MapError::Image {
            origin: yaml.image.display().to_string(),
            reason,
        })?;
        let grid = Grid::new(yaml.origin, yaml.resolution, pixels.width, pixels.height)?;
        let mut cells = vec![UNKNOWN; grid.len()];
        for image_row in 0..pixels.height {
            // Image row 0 is the top of the map, the map's row 0 its bottom.
            let map_row = pixels.height - 1 - image_row;
            for column in 0..pixels.width {
                let at = image_row * pixels.width + column;
                let transparent = pixels.transparent.get(at).copied().unwrap_or(false);
                cells[grid.index(column, map_row)] = yaml.occupancy(pixels.mean[at], transparent);
            }
        }
        Ok(Self { grid, cells })
    }

    /// Where the cells lie.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The occupancy of every cell, row-major, row 0 at the bottom.
    pub fn cells(&self) -> &[i8] {
        &self.cells
    }

    /// The feasibility map: occupancy 0–100 mapped linearly onto the range, free (0) at its
    /// maximum and occupied (100) at its minimum; unknown cells at the minimum, as ground a
    /// map says nothing about is trusted least.
    pub fn feasibility(&self, range: ValueRange) -> FeasibilityMap {
        let values = self
            .cells
            .iter()
            .map(|&occupancy| match occupancy {
                0..=OCCUPIED => range.lerp(1.0 - f64::from(occupancy) / 100.0).get(),
                _ => range.min().get(),
            })
            .collect();
        FeasibilityMap::from_clamped(self.grid, values, range)
    }

    /// The occupied cells (occupancy 100) as few axis-aligned rectangles covering exactly them,
    /// without overlap: runs of occupied cells along each row, a run merged into the rectangle
    /// just below it when that rectangle spans the same columns. A wall along a row or a column
    /// becomes one rectangle.
    pub fn occupied_boxes(&self) -> Vec<Bounds2> {
        let (width, height) = (self.grid.width(), self.grid.height());
        let occupied =
            |column: usize, row: usize| self.cells[self.grid.index(column, row)] == OCCUPIED;
        let r = self.grid.resolution();
        let [x0, y0] = self.grid.origin();
        merge_runs(width, height, occupied)
            .into_iter()
            .map(|c| {
                Bounds2::new(
                    [x0 + c.column as f64 * r, y0 + c.row as f64 * r],
                    [
                        x0 + (c.column + c.columns) as f64 * r,
                        y0 + (c.row + c.rows) as f64 * r,
                    ],
                )
            })
            .collect()
    }
}

/// A rectangle of cells.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct CellRect {
    column: usize,
    row: usize,
    columns: usize,
    rows: usize,
}

/// Row runs of `occupied` cells, each merged upward into the rectangle below it with the same
/// columns.
fn merge_runs(
    width: usize,
    height: usize,
    occupied: impl Fn(usize, usize) -> bool,
) -> Vec<CellRect> {
    let mut rects: Vec<CellRect> = Vec::new();
    // Rectangles that reach the previous row, by their columns.
    let mut open: std::collections::HashMap<(usize, usize), usize> = Default::default();
    for row in 0..height {
        let mut next = std::collections::HashMap::new();
        let mut column = 0;
        while column < width {
            if !occupied(column, row) {
                column += 1;
                continue;
            }
            let start = column;
            while column < width && occupied(column, row) {
                column += 1;
            }
            let span = (start, column - start);
            let index = match open.remove(&span) {
                Some(index) => {
                    rects[index].rows += 1;
                    index
                }
                None => {
                    rects.push(CellRect {
                        column: start,
                        row,
                        columns: span.1,
                        rows: 1,
                    });
                    rects.len() - 1
                }
            };
            next.insert(span, index);
        }
        open = next;
    }
    rects
}

/// An image as map_server reads it: per pixel the mean of its channels (0–255), row 0 at the
/// top, and which pixels are fully transparent (empty when the image has no alpha).
#[derive(Debug, Clone, PartialEq)]
struct Pixels {
    width: usize,
    height: usize,
    mean: Vec<f64>,
    transparent: Vec<bool>,
}

/// A PGM image, binary (P5) or plain (P2), up to 8 bits per sample; levels are scaled to 0–255
/// by the image's maximum. Written here rather than taken from a crate: the format is a short
/// text header and a block of samples, and no PGM reader is among the workspace's dependencies.
/// 16-bit images (maximum above 255) are refused: map_server reads 8-bit images, and a SLAM
/// map saved by map_saver is 8-bit.
fn parse_pgm(bytes: &[u8]) -> Result<Pixels, String> {
    let binary = bytes.starts_with(b"P5");
    let mut at = 2;
    let mut header = [0usize; 3];
    for (slot, name) in header
        .iter_mut()
        .zip(["width", "height", "maximum gray level"])
    {
        *slot = pgm_number(bytes, &mut at).ok_or_else(|| format!("PGM header lacks its {name}"))?;
    }
    let [width, height, maxval] = header;
    if !(1..=255).contains(&maxval) {
        return Err(format!(
            "PGM maximum gray level {maxval} is not supported (only 8-bit images, 1-255)"
        ));
    }
    let count = width
        .checked_mul(height)
        .filter(|&n| n > 0 && n <= crate::map::MAX_CELLS)
        .ok_or_else(|| format!("PGM of {width} x {height} pixels is empty or too large"))?;
    let samples: Vec<usize> = if binary {
        // One whitespace byte ends the header; the samples follow.
        let data = bytes.get(at + 1..).unwrap_or_default();
        if data.len() < count {
            return Err(format!("PGM holds {} of its {count} samples", data.len()));
        }
        data[..count].iter().map(|&b| usize::from(b)).collect()
    } else {
        let mut samples = Vec::with_capacity(count);
        for index in 0..count {
            samples.push(
                pgm_number(bytes, &mut at)
                    .ok_or_else(|| format!("PGM holds {index} of its {count} samples"))?,
            );
        }
        samples
    };
    if let Some(bad) = samples.iter().find(|&&v| v > maxval) {
        return Err(format!("PGM sample {bad} exceeds its maximum {maxval}"));
    }
    Ok(Pixels {
        width,
        height,
        mean: samples
            .into_iter()
            .map(|v| v as f64 * 255.0 / maxval as f64)
            .collect(),
        transparent: Vec::new(),
    })
}

/// The next decimal number of a PGM header or plain body from `at`, skipping whitespace and
/// `#` comments; `at` ends on the number's last digit's successor.
fn pgm_number(bytes: &[u8], at: &mut usize) -> Option<usize> {
    loop {
        match bytes.get(*at)? {
            b'#' => {
                while bytes.get(*at).is_some_and(|&b| b != b'\n') {
                    *at += 1;
                }
            }
            b if b.is_ascii_whitespace() => *at += 1,
            _ => break,
        }
    }
    let start = *at;
    while bytes.get(*at).is_some_and(u8::is_ascii_digit) {
        *at += 1;
    }
    std::str::from_utf8(&bytes[start..*at]).ok()?.parse().ok()
}

/// A PNG's pixels, 16-bit samples reduced to 8. map_server averages every channel, alpha
/// included, in trinary mode and the colour channels only in the others; the same is done here
/// so a map reads as map_server reads it.
fn decode_png(bytes: &[u8], mode: RosMapMode) -> Result<Pixels, String> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(|e| e.to_string())?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| "image too large to decode".to_string())?;
    let (width, height) = (reader.info().width as usize, reader.info().height as usize);
    if width
        .checked_mul(height)
        .is_none_or(|n| n > crate::map::MAX_CELLS)
    {
        return Err(format!("image of {width} x {height} pixels is too large"));
    }
    let mut buffer = vec![0; size];
    let frame = reader.next_frame(&mut buffer).map_err(|e| e.to_string())?;
    let (color, _) = reader.output_color_type();
    // Gray+alpha counts as the RGBA map_server's image library makes of it.
    let (colour_channels, has_alpha) = match color {
        png::ColorType::Grayscale => (1, false),
        png::ColorType::GrayscaleAlpha => (1, true),
        png::ColorType::Rgb => (3, false),
        png::ColorType::Rgba => (3, true),
        png::ColorType::Indexed => return Err("palette was not expanded to RGB".into()),
    };
    let stored = colour_channels + usize::from(has_alpha);
    if frame.line_size < width * stored || buffer.len() < frame.line_size * height {
        return Err("decoded image is shorter than its header says".into());
    }
    let mut pixels = Pixels {
        width,
        height,
        mean: Vec::with_capacity(width * height),
        transparent: Vec::with_capacity(if has_alpha { width * height } else { 0 }),
    };
    for row in 0..height {
        for column in 0..width {
            let at = row * frame.line_size + column * stored;
            let colour: f64 = buffer[at..at + colour_channels]
                .iter()
                .map(|&b| f64::from(b))
                .sum();
            let alpha = has_alpha.then(|| f64::from(buffer[at + colour_channels]));
            let mean = match alpha {
                Some(a) if mode == RosMapMode::Trinary => {
                    (3.0 * colour / colour_channels as f64 + a) / 4.0
                }
                _ => colour / colour_channels as f64,
            };
            pixels.mean.push(mean);
            if let Some(a) = alpha {
                pixels.transparent.push(a == 0.0);
            }
        }
    }
    Ok(pixels)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const YAML: &str = "image: office.pgm\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\n\
                        negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

    fn yaml(text: &str) -> Result<RosMapYaml, MapError> {
        RosMapYaml::parse(text, Path::new("/maps/office.yaml"))
    }

    fn with(key: &str, value: &str) -> String {
        YAML.lines()
            .map(|line| {
                if line.starts_with(&format!("{key}:")) {
                    format!("{key}: {value}\n")
                } else {
                    format!("{line}\n")
                }
            })
            .collect()
    }

    fn key_of(error: MapError) -> &'static str {
        match error {
            MapError::RosMapKey { key, .. } => key,
            other => panic!("not a key error: {other}"),
        }
    }

    #[test]
    fn yaml_resolves_the_image_beside_it_and_defaults_to_trinary() {
        let y = yaml(YAML).expect("valid");
        assert_eq!(y.image, Path::new("/maps/office.pgm"));
        assert_eq!(y.origin, [-1.0, 2.0]);
        assert_eq!(y.mode, RosMapMode::Trinary);
        assert!(!y.negate);
        assert!(yaml(&format!("{YAML}mode: scale\n")).is_ok_and(|y| y.mode == RosMapMode::Scale));
        assert!(yaml(&with("negate", "true")).is_ok_and(|y| y.negate));
        assert!(
            yaml(&with("image", "/abs/m.png")).is_ok_and(|y| y.image == Path::new("/abs/m.png"))
        );
    }

    #[test]
    fn yaml_errors_name_the_file_and_key() {
        let missing: String = YAML.lines().skip(1).map(|l| format!("{l}\n")).collect();
        let error = yaml(&missing).expect_err("no image");
        assert!(matches!(error, MapError::RosMapYaml { .. }));
        let message = error.to_string();
        assert!(
            message.contains("/maps/office.yaml") && message.contains("image"),
            "{message}"
        );
        assert_eq!(
            key_of(yaml(&with("resolution", "0.0")).unwrap_err()),
            "resolution"
        );
        assert_eq!(
            key_of(yaml(&with("resolution", "-1")).unwrap_err()),
            "resolution"
        );
        assert_eq!(
            key_of(yaml(&with("occupied_thresh", "1.5")).unwrap_err()),
            "occupied_thresh"
        );
        assert_eq!(
            key_of(yaml(&with("free_thresh", "-0.1")).unwrap_err()),
            "free_thresh"
        );
        assert_eq!(
            key_of(yaml(&with("free_thresh", "0.65")).unwrap_err()),
            "free_thresh"
        );
        assert_eq!(key_of(yaml(&with("negate", "2")).unwrap_err()), "negate");
        assert_eq!(
            key_of(yaml(&with("origin", "[0.0, 0.0, 0.5]")).unwrap_err()),
            "origin"
        );
        let message = yaml(&with("origin", "[0.0, 0.0, 0.5]"))
            .unwrap_err()
            .to_string();
        assert!(
            message.contains("/maps/office.yaml") && message.contains("origin"),
            "{message}"
        );
        assert!(matches!(
            yaml(&with("origin", "[0.0, 0.0]")),
            Err(MapError::RosMapYaml { .. })
        ));
        assert!(matches!(
            yaml(&format!("{YAML}mode: fuzzy\n")),
            Err(MapError::RosMapYaml { .. })
        ));
    }

    #[test]
    fn trinary_thresholds_and_negate_follow_map_server() {
        let y = yaml(YAML).expect("valid");
        // p = (255 - level) / 255: black is occupied, white free, the middle unknown.
        assert_eq!(y.occupancy(0.0, false), OCCUPIED);
        assert_eq!(y.occupancy(254.0, false), 0);
        assert_eq!(y.occupancy(205.0, false), UNKNOWN);
        // Exactly at a threshold is neither above it nor below it.
        let at = yaml(&with("occupied_thresh", "0.5")).expect("valid");
        assert_eq!(at.occupancy(127.5, false), UNKNOWN);
        assert_eq!(at.occupancy(127.0, false), OCCUPIED);
        let negated = yaml(&with("negate", "1")).expect("valid");
        assert_eq!(negated.occupancy(255.0, false), OCCUPIED);
        assert_eq!(negated.occupancy(0.0, false), 0);
    }

    #[test]
    fn scale_and_raw_modes_follow_map_server() {
        let scale = yaml(&format!("{YAML}mode: scale\n")).expect("valid");
        // p = 0.5: ratio (0.5 - 0.196) / (0.65 - 0.196) = 0.6696, 99 · that truncated.
        assert_eq!(scale.occupancy(127.5, false), 66);
        assert_eq!(scale.occupancy(127.5, true), UNKNOWN);
        assert_eq!(scale.occupancy(0.0, true), OCCUPIED);
        let raw = yaml(&format!("{YAML}mode: raw\n")).expect("valid");
        assert_eq!(raw.occupancy(37.0, false), 37);
        assert_eq!(raw.occupancy(100.0, false), OCCUPIED);
        assert_eq!(raw.occupancy(255.0, false), UNKNOWN);
    }

    #[test]
    fn pgm_binary_and_plain_read_alike_with_comments() {
        let binary = [
            b"P5\n# a SLAM map\n3 2\n255\n".as_slice(),
            &[0, 128, 255, 10, 20, 30],
        ]
        .concat();
        let plain = b"P2 # plain\n3 2 255\n0 128 255\n10 20\n# end\n30\n";
        let a = parse_pgm(&binary).expect("valid P5");
        let b = parse_pgm(plain).expect("valid P2");
        assert_eq!(a, b);
        assert_eq!((a.width, a.height), (3, 2));
        assert_eq!(a.mean, [0.0, 128.0, 255.0, 10.0, 20.0, 30.0]);
        let low = parse_pgm(b"P2 2 1 15 0 15").expect("4-bit plain");
        assert_eq!(low.mean, [0.0, 255.0]);
    }

    #[test]
    fn bad_pgms_are_refused() {
        for (bytes, says) in [
            (b"P5\n3 2\n255\n\x00\x01".as_slice(), "2 of its 6"),
            (b"P5\n3 2\n65535\n".as_slice(), "65535"),
            (b"P2\n2 1\n255\n0 256\n".as_slice(), "256"),
            (b"P2\n2\n".as_slice(), "height"),
            (b"P2\n0 5 255\n".as_slice(), "empty"),
        ] {
            let error = parse_pgm(bytes).expect_err("refused");
            assert!(error.contains(says), "{error}");
        }
    }

    #[test]
    fn origin_is_the_lower_left_pixel_and_row_zero_the_top() {
        let y = yaml(YAML).expect("valid");
        // Top row: black, white; bottom row: white, black.
        let pgm = [b"P5 2 2 255\n".as_slice(), &[0, 255, 255, 0]].concat();
        let map = OccupancyGrid::from_image(&y, &pgm).expect("valid");
        assert_eq!(map.grid().origin(), [-1.0, 2.0]);
        assert_eq!(map.grid().cell_center(0, 0), [-0.75, 2.25]);
        // Map row 0 (bottom) is the image's last row.
        assert_eq!(map.cells(), [0, OCCUPIED, OCCUPIED, 0]);
        let f = map.feasibility(ValueRange::PAPER);
        assert_eq!(f.value_at(-0.75, 2.25).get(), 1.0);
        assert!((f.value_at(-0.25, 2.25).get() - 0.1).abs() < 1e-12);
        assert!((f.value_at(-0.75, 2.75).get() - 0.1).abs() < 1e-12);
        assert_eq!(
            map.occupied_boxes(),
            [
                Bounds2::new([-0.5, 2.0], [0.0, 2.5]),
                Bounds2::new([-1.0, 2.5], [-0.5, 3.0])
            ]
        );
    }

    #[test]
    fn png_images_read_as_map_server_reads_them() {
        let scale = yaml(&format!("{YAML}mode: scale\n")).expect("valid");
        let rgba = crate::builders::tests::encode(
            2,
            1,
            png::ColorType::Rgba,
            png::BitDepth::Eight,
            &[0, 0, 0, 255, 255, 255, 255, 0],
        );
        let map = OccupancyGrid::from_image(&scale, &rgba).expect("valid png");
        assert_eq!(map.cells(), [OCCUPIED, 0]);
        let trinary = yaml(YAML).expect("valid");
        // Trinary mode averages alpha in: opaque black is (0 + 0 + 0 + 255) / 4, still occupied;
        // transparent white is (3 · 255 + 0) / 4, p = 0.25, unknown.
        let map = OccupancyGrid::from_image(&trinary, &rgba).expect("valid png");
        assert_eq!(map.cells(), [OCCUPIED, UNKNOWN]);
        let gray = crate::builders::tests::encode(
            1,
            1,
            png::ColorType::Grayscale,
            png::BitDepth::Eight,
            &[0],
        );
        let map = OccupancyGrid::from_image(&trinary, &gray).expect("valid png");
        assert_eq!(map.cells(), [OCCUPIED]);
        assert!(matches!(
            OccupancyGrid::from_image(&trinary, b"garbage"),
            Err(MapError::Image { .. })
        ));
    }

    #[test]
    fn scale_occupancy_maps_linearly_and_unknown_is_dark() {
        let scale = yaml(&format!("{YAML}mode: scale\n")).expect("valid");
        let pgm = [b"P5 3 1 255\n".as_slice(), &[255, 127, 205]].concat();
        let map = OccupancyGrid::from_image(&scale, &pgm).expect("valid");
        let range = ValueRange::new(0.2, 0.8).expect("valid");
        let f = map.feasibility(range);
        let q = f64::from(map.cells()[1]) / 100.0;
        assert_eq!(f.values()[0], 0.8);
        assert!((f.values()[1] - (0.8 - 0.6 * q)).abs() < 1e-12);
        let trinary = OccupancyGrid::from_image(&yaml(YAML).expect("valid"), &pgm).expect("valid");
        assert_eq!(trinary.cells()[2], UNKNOWN);
        assert_eq!(trinary.feasibility(range).values()[2], 0.2);
    }

    #[test]
    fn a_wall_along_a_row_or_column_is_one_box() {
        let row = merge_runs(5, 3, |c, r| r == 1 && c >= 1);
        assert_eq!(
            row,
            [CellRect {
                column: 1,
                row: 1,
                columns: 4,
                rows: 1
            }]
        );
        let column = merge_runs(5, 3, |c, _| c == 2);
        assert_eq!(
            column,
            [CellRect {
                column: 2,
                row: 0,
                columns: 1,
                rows: 3
            }]
        );
    }

    proptest! {
        /// The boxes cover every occupied cell once and no other cell.
        #[test]
        fn boxes_cover_exactly_the_occupied_cells(
            width in 1usize..12,
            height in 1usize..12,
            bits in proptest::collection::vec(any::<bool>(), 144),
        ) {
            let occupied = |c: usize, r: usize| bits[r * 12 + c];
            let mut covered = vec![0u32; width * height];
            for rect in merge_runs(width, height, occupied) {
                for r in rect.row..rect.row + rect.rows {
                    for c in rect.column..rect.column + rect.columns {
                        covered[r * width + c] += 1;
                    }
                }
            }
            for r in 0..height {
                for c in 0..width {
                    prop_assert_eq!(covered[r * width + c], u32::from(occupied(c, r)), "cell {} {}", c, r);
                }
            }
        }
    }
}
