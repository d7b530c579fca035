//! Figures as SVG and PNG from plain data: the environment map of the paper's Figs. 2–5 (gray
//! levels, obstacles, task regions, base paths, a scale bar and a dot of the robot's size) and
//! a layered drawing of a task graph.
//!
//! This module knows no planner, problem file or map type: callers hand it numbers and names.
//! Both figures are first laid out as one list of primitives in SVG user units (pixels), which
//! is then written as SVG text or rasterised with `tiny-skia`. Text in PNGs uses a built-in
//! 8×8 bitmap font, so no system font is ever needed.
//!
//! World coordinates have y up; SVG has y down. The map flips y: a point at the top of the
//! world is drawn at the top of the picture.

use std::fmt::Write as _;

use thiserror::Error;
use tiny_skia::{
    Color, FillRule, FilterQuality, LineCap, LineJoin, Mask, Paint, PathBuilder, Pixmap,
    PixmapPaint, Rect, Stroke, StrokeDash, Transform,
};

/// Diameter of the disc that shows the robot's scale: the PR2 base footprint's side, in metres.
pub const PR2_FOOTPRINT_DIAMETER: f64 = 0.668;

/// Largest side, in pixels, of a PNG this module will produce.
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
    /// The map's bounds are not finite or empty.
    #[error("map bounds [{min_x}, {max_x}] × [{min_y}, {max_y}] are not a finite, non-empty box")]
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
    /// Nothing gives the map an extent: no bounds, raster, polygon or path.
    #[error("map figure has nothing to draw: set bounds or add a raster, polygon or path")]
    EmptyMap,
    /// The task graph has no vertex.
    #[error("task graph figure has no vertex")]
    EmptyGraph,
    /// A vertex name is declared twice.
    #[error("task graph: vertex \"{0}\" is declared twice")]
    DuplicateVertex(String),
    /// An edge, root, goal or highlighted path names a vertex that was not declared.
    #[error("task graph: {context} names unknown vertex \"{name}\"")]
    UnknownVertex {
        /// Where the name appeared (e.g. `edge ROOT -> r9`).
        context: String,
        /// The unknown name.
        name: String,
    },
    /// The edges contain a cycle, so there is no left-to-right layering.
    #[error("task graph: the edges form a cycle through vertex \"{0}\"")]
    Cycle(String),
    /// A highlighted task path steps along a pair that is not an edge.
    #[error("task graph: highlighted path \"{label}\" uses {from} -> {to}, which is not an edge")]
    NotAnEdge {
        /// The highlight's label.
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
    /// The PNG encoder failed.
    #[error("PNG encoding failed: {0}")]
    PngEncode(String),
}

/// An opaque sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Colour {
    /// Red.
    pub r: u8,
    /// Green.
    pub g: u8,
    /// Blue.
    pub b: u8,
}

impl Colour {
    /// Black.
    pub const BLACK: Colour = Colour::rgb(0, 0, 0);
    /// White.
    pub const WHITE: Colour = Colour::rgb(255, 255, 255);
    /// The colour of Dijkstra ("Dij.") paths in every figure.
    pub const DIJKSTRA: Colour = Colour::rgb(0x1f, 0x6f, 0xd0);
    /// The colour of MDP paths in every figure.
    pub const MDP: Colour = Colour::rgb(0xe0, 0x40, 0x10);
    /// The colour of MDP-lookahead paths in every figure.
    pub const MDP_LOOKAHEAD: Colour = Colour::rgb(0x1a, 0x9a, 0x3a);
    /// The paper's MDP as written (purple).
    pub const MDP_PAPER: Colour = Colour::rgb(0x7b, 0x3f, 0xa0);
    /// The MDP with Fail dominant (amber).
    pub const MDP_DOMINANT: Colour = Colour::rgb(0xc8, 0x8a, 0x00);
    /// The outline colour of task regions.
    pub const REGION: Colour = Colour::rgb(0x00, 0x8a, 0x9a);

    /// A colour from its components.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Colour {
        Colour { r, g, b }
    }

    /// `#rrggbb`.
    pub fn to_hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.r, self.g, self.b)
    }

    fn to_skia(self) -> Color {
        Color::from_rgba8(self.r, self.g, self.b, 255)
    }
}

/// A gray-level grid over the ground plane, e.g. a probability-of-feasibility map
/// (0 = black, 1 = white).
#[derive(Debug, Clone, PartialEq)]
pub struct GrayRaster {
    width: usize,
    height: usize,
    origin: [f64; 2],
    resolution: f64,
    values: Vec<f64>,
}

impl GrayRaster {
    /// A raster of `width` × `height` cells of side `resolution` metres; `origin` is the world
    /// position of cell (0, 0)'s lower-left corner; `values` are row-major with row 0 at the
    /// bottom (smallest y), each in [0, 1].
    pub fn new(
        width: usize,
        height: usize,
        origin: [f64; 2],
        resolution: f64,
        values: Vec<f64>,
    ) -> Result<Self, FigureError> {
        let expected = width.saturating_mul(height);
        if width == 0 || height == 0 || values.len() != expected {
            return Err(FigureError::RasterSize {
                width,
                height,
                given: values.len(),
                expected,
            });
        }
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(FigureError::NotPositive {
                what: "raster resolution",
                value: resolution,
            });
        }
        if !(origin[0].is_finite() && origin[1].is_finite()) {
            return Err(FigureError::NonFinite {
                what: "raster origin".into(),
                index: 0,
                x: origin[0],
                y: origin[1],
            });
        }
        if let Some(i) = values.iter().position(|v| !(0.0..=1.0).contains(v)) {
            return Err(FigureError::RasterValue {
                column: i % width,
                row: i / width,
                value: values[i],
            });
        }
        Ok(GrayRaster {
            width,
            height,
            origin,
            resolution,
            values,
        })
    }

    /// Cells per row.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The value of cell (`column`, `row`), row 0 at the bottom; `None` outside the grid.
    pub fn value(&self, column: usize, row: usize) -> Option<f64> {
        (column < self.width && row < self.height).then(|| self.values[row * self.width + column])
    }

    /// World box covered: (lower-left, upper-right).
    pub fn extent(&self) -> ([f64; 2], [f64; 2]) {
        let max = [
            self.origin[0] + self.width as f64 * self.resolution,
            self.origin[1] + self.height as f64 * self.resolution,
        ];
        (self.origin, max)
    }

    /// 8-bit gray pixels, top row (largest y) first, as images store them.
    fn top_down_bytes(&self) -> Vec<u8> {
        let mut bytes = Vec::with_capacity(self.values.len());
        for row in (0..self.height).rev() {
            let start = row * self.width;
            bytes.extend(
                self.values[start..start + self.width]
                    .iter()
                    .map(|v| gray_byte(*v)),
            );
        }
        bytes
    }
}

fn gray_byte(value: f64) -> u8 {
    (value.clamp(0.0, 1.0) * 255.0).round() as u8
}

// ---------------------------------------------------------------------------------------------
// Primitives shared by both figures.

#[derive(Debug, Clone, Copy, PartialEq)]
struct Pen {
    colour: Colour,
    width: f64,
    dash: Option<[f64; 2]>,
}

impl Pen {
    fn solid(colour: Colour, width: f64) -> Pen {
        Pen {
            colour,
            width,
            dash: None,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Anchor {
    Start,
    Middle,
}

#[derive(Debug, Clone, PartialEq)]
enum Item {
    /// A gray image stretched over a box, pixels top row first.
    Image {
        rect: [f64; 4],
        columns: usize,
        rows: usize,
        pixels: Vec<u8>,
    },
    Polygon {
        points: Vec<[f64; 2]>,
        fill: Option<Colour>,
        stroke: Option<Pen>,
    },
    Polyline {
        points: Vec<[f64; 2]>,
        pen: Pen,
    },
    Circle {
        centre: [f64; 2],
        radius: f64,
        fill: Option<Colour>,
        stroke: Option<Pen>,
    },
    Text {
        at: [f64; 2],
        text: String,
        size: f64,
        anchor: Anchor,
        colour: Colour,
        halo: bool,
    },
    /// Items drawn only inside `rect` (x, y, width, height).
    Clipped {
        rect: [f64; 4],
        items: Vec<Item>,
    },
}

/// A laid-out figure in SVG user units.
#[derive(Debug, Clone, PartialEq)]
struct Scene {
    width: f64,
    height: f64,
    title: Option<String>,
    items: Vec<Item>,
}

/// Advance of one character, as a fraction of the font size (both for layout and the PNG font).
const CHAR_ADVANCE: f64 = 0.62;

fn text_width(text: &str, size: f64) -> f64 {
    text.chars().count() as f64 * size * CHAR_ADVANCE
}

fn num(value: f64) -> String {
    let s = format!("{value:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

fn xml_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

fn points_attr(points: &[[f64; 2]]) -> String {
    let mut s = String::new();
    for (i, p) in points.iter().enumerate() {
        if i > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{},{}", num(p[0]), num(p[1]));
    }
    s
}

fn paint_attrs(fill: Option<Colour>, stroke: Option<Pen>) -> String {
    let mut s = match fill {
        Some(c) => format!("fill=\"{}\"", c.to_hex()),
        None => "fill=\"none\"".to_string(),
    };
    if let Some(pen) = stroke {
        let _ = write!(
            s,
            " stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\" stroke-linecap=\"round\"",
            pen.colour.to_hex(),
            num(pen.width)
        );
        if let Some([on, off]) = pen.dash {
            let _ = write!(s, " stroke-dasharray=\"{} {}\"", num(on), num(off));
        }
    }
    s
}

/// Standard base64 (RFC 4648) with padding, for the raster's data URI.
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn encode_gray_png(columns: usize, rows: usize, pixels: &[u8]) -> Result<Vec<u8>, FigureError> {
    let mut out = Vec::new();
    let too_big = |_| FigureError::PngSize {
        width: columns as f64,
        height: rows as f64,
    };
    let mut encoder = png::Encoder::new(
        &mut out,
        u32::try_from(columns).map_err(too_big)?,
        u32::try_from(rows).map_err(too_big)?,
    );
    encoder.set_color(png::ColorType::Grayscale);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder
        .write_header()
        .map_err(|e| FigureError::PngEncode(e.to_string()))?;
    writer
        .write_image_data(pixels)
        .map_err(|e| FigureError::PngEncode(e.to_string()))?;
    writer
        .finish()
        .map_err(|e| FigureError::PngEncode(e.to_string()))?;
    Ok(out)
}

impl Scene {
    fn to_svg(&self) -> Result<String, FigureError> {
        let mut svg = String::new();
        let _ = writeln!(
            svg,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" \
             width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" \
             font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">",
            w = num(self.width),
            h = num(self.height)
        );
        if let Some(title) = &self.title {
            let _ = writeln!(svg, "<title>{}</title>", xml_escape(title));
        }
        let _ = writeln!(
            svg,
            "<rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>",
            num(self.width),
            num(self.height)
        );
        let mut clip_ids = 0usize;
        for item in &self.items {
            write_svg_item(&mut svg, item, &mut clip_ids)?;
        }
        svg.push_str("</svg>\n");
        Ok(svg)
    }

    fn to_png(&self, scale: f64) -> Result<Vec<u8>, FigureError> {
        if !(scale.is_finite() && scale > 0.0) {
            return Err(FigureError::NotPositive {
                what: "PNG scale",
                value: scale,
            });
        }
        let width = (self.width * scale).ceil();
        let height = (self.height * scale).ceil();
        let side = 1.0..=f64::from(MAX_PNG_SIDE);
        if !(side.contains(&width) && side.contains(&height)) {
            return Err(FigureError::PngSize { width, height });
        }
        let (w, h) = (width as u32, height as u32);
        let mut pixmap = Pixmap::new(w, h).ok_or(FigureError::PngSize { width, height })?;
        pixmap.fill(Color::WHITE);
        let transform = Transform::from_scale(scale as f32, scale as f32);
        for item in &self.items {
            draw_png_item(&mut pixmap, item, transform, None);
        }
        // Every drawn pixel is opaque over the white background, so premultiplied = straight.
        let rgba = pixmap.take_demultiplied();
        let mut out = Vec::new();
        let mut encoder = png::Encoder::new(&mut out, w, h);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder
            .write_header()
            .map_err(|e| FigureError::PngEncode(e.to_string()))?;
        writer
            .write_image_data(&rgba)
            .map_err(|e| FigureError::PngEncode(e.to_string()))?;
        writer
            .finish()
            .map_err(|e| FigureError::PngEncode(e.to_string()))?;
        Ok(out)
    }
}

fn write_svg_item(svg: &mut String, item: &Item, clip_ids: &mut usize) -> Result<(), FigureError> {
    match item {
        Item::Image {
            rect,
            columns,
            rows,
            pixels,
        } => {
            let data = base64(&encode_gray_png(*columns, *rows, pixels)?);
            let _ = writeln!(
                svg,
                "<image x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\" \
                 style=\"image-rendering:pixelated\" xlink:href=\"data:image/png;base64,{data}\"/>",
                num(rect[0]),
                num(rect[1]),
                num(rect[2]),
                num(rect[3]),
            );
        }
        Item::Polygon {
            points,
            fill,
            stroke,
        } => {
            let _ = writeln!(
                svg,
                "<polygon points=\"{}\" {}/>",
                points_attr(points),
                paint_attrs(*fill, *stroke)
            );
        }
        Item::Polyline { points, pen } => {
            let _ = writeln!(
                svg,
                "<polyline points=\"{}\" {}/>",
                points_attr(points),
                paint_attrs(None, Some(*pen))
            );
        }
        Item::Circle {
            centre,
            radius,
            fill,
            stroke,
        } => {
            let _ = writeln!(
                svg,
                "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" {}/>",
                num(centre[0]),
                num(centre[1]),
                num(*radius),
                paint_attrs(*fill, *stroke)
            );
        }
        Item::Text {
            at,
            text,
            size,
            anchor,
            colour,
            halo,
        } => {
            let anchor = match anchor {
                Anchor::Start => "start",
                Anchor::Middle => "middle",
            };
            let halo = if *halo {
                " stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\" stroke-linejoin=\"round\""
            } else {
                ""
            };
            let _ = writeln!(
                svg,
                "<text x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"{anchor}\" \
                 dominant-baseline=\"middle\" fill=\"{}\"{halo}>{}</text>",
                num(at[0]),
                num(at[1]),
                num(*size),
                colour.to_hex(),
                xml_escape(text)
            );
        }
        Item::Clipped { rect, items } => {
            *clip_ids += 1;
            let id = format!("clip{clip_ids}");
            let _ = writeln!(
                svg,
                "<clipPath id=\"{id}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>",
                num(rect[0]),
                num(rect[1]),
                num(rect[2]),
                num(rect[3])
            );
            let _ = writeln!(svg, "<g clip-path=\"url(#{id})\">");
            for inner in items {
                write_svg_item(svg, inner, clip_ids)?;
            }
            svg.push_str("</g>\n");
        }
    }
    Ok(())
}

fn solid_paint(colour: Colour) -> Paint<'static> {
    let mut paint = Paint::default();
    paint.set_color(colour.to_skia());
    paint.anti_alias = true;
    paint
}

fn skia_stroke(pen: &Pen) -> Stroke {
    Stroke {
        width: pen.width as f32,
        line_cap: LineCap::Round,
        line_join: LineJoin::Round,
        dash: pen
            .dash
            .and_then(|[on, off]| StrokeDash::new(vec![on as f32, off as f32], 0.0)),
        ..Stroke::default()
    }
}

fn poly_path(points: &[[f64; 2]], close: bool) -> Option<tiny_skia::Path> {
    let mut builder = PathBuilder::new();
    let (first, rest) = points.split_first()?;
    builder.move_to(first[0] as f32, first[1] as f32);
    for p in rest {
        builder.line_to(p[0] as f32, p[1] as f32);
    }
    if close {
        builder.close();
    }
    builder.finish()
}

fn draw_png_item(pixmap: &mut Pixmap, item: &Item, transform: Transform, mask: Option<&Mask>) {
    match item {
        Item::Image {
            rect,
            columns,
            rows,
            pixels,
        } => {
            let (Ok(w), Ok(h)) = (u32::try_from(*columns), u32::try_from(*rows)) else {
                return;
            };
            let Some(mut image) = Pixmap::new(w, h) else {
                return;
            };
            for (dst, gray) in image.data_mut().chunks_exact_mut(4).zip(pixels) {
                dst.copy_from_slice(&[*gray, *gray, *gray, 255]);
            }
            let placement = Transform::from_row(
                (rect[2] / *columns as f64) as f32,
                0.0,
                0.0,
                (rect[3] / *rows as f64) as f32,
                rect[0] as f32,
                rect[1] as f32,
            );
            let paint = PixmapPaint {
                quality: FilterQuality::Nearest,
                ..PixmapPaint::default()
            };
            pixmap.draw_pixmap(
                0,
                0,
                image.as_ref(),
                &paint,
                transform.pre_concat(placement),
                mask,
            );
        }
        Item::Polygon {
            points,
            fill,
            stroke,
        } => {
            let Some(path) = poly_path(points, true) else {
                return;
            };
            if let Some(fill) = fill {
                pixmap.fill_path(
                    &path,
                    &solid_paint(*fill),
                    FillRule::EvenOdd,
                    transform,
                    mask,
                );
            }
            if let Some(pen) = stroke {
                pixmap.stroke_path(
                    &path,
                    &solid_paint(pen.colour),
                    &skia_stroke(pen),
                    transform,
                    mask,
                );
            }
        }
        Item::Polyline { points, pen } => {
            if let Some(path) = poly_path(points, false) {
                pixmap.stroke_path(
                    &path,
                    &solid_paint(pen.colour),
                    &skia_stroke(pen),
                    transform,
                    mask,
                );
            }
        }
        Item::Circle {
            centre,
            radius,
            fill,
            stroke,
        } => {
            let Some(path) =
                PathBuilder::from_circle(centre[0] as f32, centre[1] as f32, *radius as f32)
            else {
                return;
            };
            if let Some(fill) = fill {
                pixmap.fill_path(
                    &path,
                    &solid_paint(*fill),
                    FillRule::Winding,
                    transform,
                    mask,
                );
            }
            if let Some(pen) = stroke {
                pixmap.stroke_path(
                    &path,
                    &solid_paint(pen.colour),
                    &skia_stroke(pen),
                    transform,
                    mask,
                );
            }
        }
        Item::Text {
            at,
            text,
            size,
            anchor,
            colour,
            halo,
        } => {
            draw_bitmap_text(
                pixmap, *at, text, *size, *anchor, *colour, *halo, transform, mask,
            );
        }
        Item::Clipped { rect, items } => {
            let Some(clip_rect) = Rect::from_xywh(
                rect[0] as f32,
                rect[1] as f32,
                rect[2] as f32,
                rect[3] as f32,
            ) else {
                return;
            };
            let Some(mut clip) = Mask::new(pixmap.width(), pixmap.height()) else {
                return;
            };
            clip.fill_path(
                &PathBuilder::from_rect(clip_rect),
                FillRule::Winding,
                true,
                transform,
            );
            for inner in items {
                draw_png_item(pixmap, inner, transform, Some(&clip));
            }
        }
    }
}

/// The 8×8 glyph of `c`: ASCII, Latin-1, Greek and dashes; `?` for anything else.
fn glyph(c: char) -> [u8; 8] {
    let code = c as u32;
    match code {
        0x20..=0x7f => font8x8::legacy::BASIC_LEGACY[code as usize],
        0xa0..=0xff => font8x8::legacy::LATIN_LEGACY[(code - 0xa0) as usize],
        0x390..=0x3c9 => font8x8::legacy::GREEK_LEGACY[(code - 0x390) as usize],
        0x2010..=0x2015 | 0x2212 => font8x8::legacy::BASIC_LEGACY[b'-' as usize],
        _ => font8x8::legacy::BASIC_LEGACY[b'?' as usize],
    }
}

/// Draws text with the 8×8 bitmap font, vertically centred on `at`.
#[allow(clippy::too_many_arguments)] // reason: mirrors the fields of `Item::Text` one to one.
fn draw_bitmap_text(
    pixmap: &mut Pixmap,
    at: [f64; 2],
    text: &str,
    size: f64,
    anchor: Anchor,
    colour: Colour,
    halo: bool,
    transform: Transform,
    mask: Option<&Mask>,
) {
    // Glyph cells are 8 dots wide but drawn at the layout advance, so widths agree with SVG.
    let dot_w = size * CHAR_ADVANCE / 8.0;
    let dot_h = size * 0.85 / 8.0;
    let width = text_width(text, size);
    let left = match anchor {
        Anchor::Start => at[0],
        Anchor::Middle => at[0] - width / 2.0,
    };
    let top = at[1] - 4.0 * dot_h;
    let mut builder = PathBuilder::new();
    for (i, c) in text.chars().enumerate() {
        let x0 = left + i as f64 * size * CHAR_ADVANCE;
        for (row, bits) in glyph(c).iter().enumerate() {
            for col in 0..8 {
                if bits & (1 << col) != 0
                    && let Some(r) = Rect::from_xywh(
                        (x0 + col as f64 * dot_w) as f32,
                        (top + row as f64 * dot_h) as f32,
                        dot_w as f32,
                        dot_h as f32,
                    )
                {
                    builder.push_rect(r);
                }
            }
        }
    }
    let Some(path) = builder.finish() else { return };
    if halo {
        let stroke = Stroke {
            width: 2.0,
            line_join: LineJoin::Round,
            ..Stroke::default()
        };
        pixmap.stroke_path(&path, &solid_paint(Colour::WHITE), &stroke, transform, mask);
    }
    let mut paint = solid_paint(colour);
    paint.anti_alias = false;
    pixmap.fill_path(&path, &paint, FillRule::Winding, transform, mask);
}

fn check_points(
    what: impl Fn() -> String,
    points: &[[f64; 2]],
    needed: usize,
) -> Result<(), FigureError> {
    if points.len() < needed {
        return Err(FigureError::TooFewPoints {
            what: what(),
            needed,
            got: points.len(),
        });
    }
    if let Some(index) = points
        .iter()
        .position(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        let [x, y] = points[index];
        return Err(FigureError::NonFinite {
            what: what(),
            index,
            x,
            y,
        });
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// The map figure.

#[derive(Debug, Clone, PartialEq)]
struct Region {
    label: String,
    polygon: Vec<[f64; 2]>,
}

#[derive(Debug, Clone, PartialEq)]
struct BasePath {
    label: String,
    colour: Colour,
    points: Vec<[f64; 2]>,
}

/// The environment as in the paper's Figs. 2–5: a gray-level map, obstacles, task regions and
/// base paths, with a scale bar and a black dot of the robot's size. Built with chained calls,
/// checked when drawn.
///
/// ```
/// use stamp_core::figure::{Colour, GrayRaster, MapFigure};
/// let raster = GrayRaster::new(2, 1, [0.0, 0.0], 1.0, vec![0.1, 1.0]).unwrap();
/// let svg = MapFigure::new()
///     .title("motivating")
///     .raster(raster)
///     .obstacle(vec![[0.0, 0.0], [0.5, 0.0], [0.5, 0.5]])
///     .region("r0", vec![[1.2, 0.2], [1.8, 0.2], [1.8, 0.8], [1.2, 0.8]])
///     .path("Dij.", Colour::DIJKSTRA, vec![[0.2, 0.5], [1.5, 0.5]])
///     .to_svg()
///     .unwrap();
/// assert!(svg.starts_with("<svg"));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MapFigure {
    title: Option<String>,
    bounds: Option<([f64; 2], [f64; 2])>,
    raster: Option<GrayRaster>,
    obstacles: Vec<Vec<[f64; 2]>>,
    regions: Vec<Region>,
    paths: Vec<BasePath>,
    robot_diameter: f64,
    pixels_per_metre: Option<f64>,
}

impl Default for MapFigure {
    fn default() -> Self {
        Self::new()
    }
}

/// Blank space around every figure, in pixels.
const MARGIN: f64 = 12.0;
/// Font size of labels.
const LABEL_SIZE: f64 = 12.0;
/// Font size of titles.
const TITLE_SIZE: f64 = 15.0;
/// Height of one legend or footer row.
const ROW_HEIGHT: f64 = 22.0;
/// The longer side of a map drawn without an explicit scale, in pixels.
const DEFAULT_MAP_SIDE: f64 = 640.0;

impl MapFigure {
    /// An empty map figure with the PR2's footprint as the robot dot.
    pub fn new() -> Self {
        MapFigure {
            title: None,
            bounds: None,
            raster: None,
            obstacles: Vec::new(),
            regions: Vec::new(),
            paths: Vec::new(),
            robot_diameter: PR2_FOOTPRINT_DIAMETER,
            pixels_per_metre: None,
        }
    }

    /// A title drawn above the map.
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// The world box to draw (lower-left, upper-right); without it, the union of the raster,
    /// polygons and paths.
    pub fn bounds(mut self, min: [f64; 2], max: [f64; 2]) -> Self {
        self.bounds = Some((min, max));
        self
    }

    /// The gray-level background.
    pub fn raster(mut self, raster: GrayRaster) -> Self {
        self.raster = Some(raster);
        self
    }

    /// A filled obstacle footprint (at least 3 points, world coordinates).
    pub fn obstacle(mut self, polygon: Vec<[f64; 2]>) -> Self {
        self.obstacles.push(polygon);
        self
    }

    /// An outlined, labelled task region (at least 3 points).
    pub fn region(mut self, label: impl Into<String>, polygon: Vec<[f64; 2]>) -> Self {
        self.regions.push(Region {
            label: label.into(),
            polygon,
        });
        self
    }

    /// A base path (at least 1 point) in `colour`, named `label` in the legend.
    pub fn path(mut self, label: impl Into<String>, colour: Colour, points: Vec<[f64; 2]>) -> Self {
        self.paths.push(BasePath {
            label: label.into(),
            colour,
            points,
        });
        self
    }

    /// Diameter of the robot-scale dot in metres (default [`PR2_FOOTPRINT_DIAMETER`]).
    pub fn robot_diameter(mut self, metres: f64) -> Self {
        self.robot_diameter = metres;
        self
    }

    /// Drawing scale; without it the longer side of the map is 640 pixels.
    pub fn pixels_per_metre(mut self, pixels: f64) -> Self {
        self.pixels_per_metre = Some(pixels);
        self
    }

    /// The figure as a standalone SVG document; the raster is embedded as a PNG data URI.
    pub fn to_svg(&self) -> Result<String, FigureError> {
        self.layout()?.to_svg()
    }

    /// The same figure rasterised; `scale` multiplies the SVG's pixel size.
    pub fn to_png(&self, scale: f64) -> Result<Vec<u8>, FigureError> {
        self.layout()?.to_png(scale)
    }

    fn world_bounds(&self) -> Result<([f64; 2], [f64; 2]), FigureError> {
        let (min, max) = match self.bounds {
            Some(b) => b,
            None => {
                let mut min = [f64::INFINITY; 2];
                let mut max = [f64::NEG_INFINITY; 2];
                let mut grow = |p: [f64; 2]| {
                    for k in 0..2 {
                        min[k] = min[k].min(p[k]);
                        max[k] = max[k].max(p[k]);
                    }
                };
                if let Some(raster) = &self.raster {
                    let (lo, hi) = raster.extent();
                    grow(lo);
                    grow(hi);
                }
                let polygons = self
                    .obstacles
                    .iter()
                    .chain(self.regions.iter().map(|r| &r.polygon));
                polygons
                    .chain(self.paths.iter().map(|p| &p.points))
                    .flatten()
                    .for_each(|p| grow(*p));
                if min[0] > max[0] {
                    return Err(FigureError::EmptyMap);
                }
                // A lone point or segment still gets an area of a metre.
                for k in 0..2 {
                    if max[k] - min[k] < 1e-9 {
                        min[k] -= 0.5;
                        max[k] += 0.5;
                    }
                }
                (min, max)
            }
        };
        let finite = min.iter().chain(max.iter()).all(|v| v.is_finite());
        if !finite || min[0] >= max[0] || min[1] >= max[1] {
            return Err(FigureError::InvalidBounds {
                min_x: min[0],
                min_y: min[1],
                max_x: max[0],
                max_y: max[1],
            });
        }
        Ok((min, max))
    }

    fn validate(&self) -> Result<(), FigureError> {
        for (i, polygon) in self.obstacles.iter().enumerate() {
            check_points(|| format!("obstacle {i}"), polygon, 3)?;
        }
        for region in &self.regions {
            check_points(
                || format!("region \"{}\"", region.label),
                &region.polygon,
                3,
            )?;
        }
        for path in &self.paths {
            check_points(|| format!("path \"{}\"", path.label), &path.points, 1)?;
        }
        if !(self.robot_diameter.is_finite() && self.robot_diameter > 0.0) {
            return Err(FigureError::NotPositive {
                what: "robot diameter",
                value: self.robot_diameter,
            });
        }
        if let Some(ppm) = self.pixels_per_metre
            && !(ppm.is_finite() && ppm > 0.0)
        {
            return Err(FigureError::NotPositive {
                what: "pixels per metre",
                value: ppm,
            });
        }
        Ok(())
    }

    fn layout(&self) -> Result<Scene, FigureError> {
        self.validate()?;
        let (min, max) = self.world_bounds()?;
        let world = [max[0] - min[0], max[1] - min[1]];
        let ppm = self
            .pixels_per_metre
            .unwrap_or(DEFAULT_MAP_SIDE / world[0].max(world[1]));
        let map_w = world[0] * ppm;
        let map_h = world[1] * ppm;
        let title_h = if self.title.is_some() {
            TITLE_SIZE + 12.0
        } else {
            0.0
        };
        let map_x = MARGIN;
        let map_y = MARGIN + title_h;
        // World → SVG: y flips, so larger world y is nearer the top of the picture.
        let to_px = |p: &[f64; 2]| [map_x + (p[0] - min[0]) * ppm, map_y + (max[1] - p[1]) * ppm];

        let mut map_items = Vec::new();
        if let Some(raster) = &self.raster {
            let (lo, hi) = raster.extent();
            let top_left = to_px(&[lo[0], hi[1]]);
            map_items.push(Item::Image {
                rect: [
                    top_left[0],
                    top_left[1],
                    (hi[0] - lo[0]) * ppm,
                    (hi[1] - lo[1]) * ppm,
                ],
                columns: raster.width,
                rows: raster.height,
                pixels: raster.top_down_bytes(),
            });
        }
        for polygon in &self.obstacles {
            map_items.push(Item::Polygon {
                points: polygon.iter().map(to_px).collect(),
                fill: Some(Colour::BLACK),
                stroke: Some(Pen::solid(Colour::BLACK, 0.5)),
            });
        }
        for region in &self.regions {
            map_items.push(Item::Polygon {
                points: region.polygon.iter().map(to_px).collect(),
                fill: None,
                stroke: Some(Pen {
                    colour: Colour::REGION,
                    width: 1.8,
                    dash: Some([5.0, 3.0]),
                }),
            });
        }
        for path in &self.paths {
            let points: Vec<[f64; 2]> = path.points.iter().map(to_px).collect();
            if points.len() > 1 {
                map_items.push(Item::Polyline {
                    points: points.clone(),
                    pen: Pen::solid(path.colour, 2.5),
                });
            }
            map_items.push(Item::Circle {
                centre: points[0],
                radius: 3.5,
                fill: Some(Colour::WHITE),
                stroke: Some(Pen::solid(path.colour, 2.0)),
            });
            map_items.push(Item::Circle {
                centre: points[points.len() - 1],
                radius: 3.5,
                fill: Some(path.colour),
                stroke: None,
            });
        }
        for region in &self.regions {
            map_items.push(Item::Text {
                at: to_px(&centroid(&region.polygon)),
                text: region.label.clone(),
                size: LABEL_SIZE,
                anchor: Anchor::Middle,
                colour: Colour::REGION,
                halo: true,
            });
        }

        let mut items = Vec::new();
        if let Some(title) = &self.title {
            items.push(Item::Text {
                at: [MARGIN, MARGIN + TITLE_SIZE / 2.0],
                text: title.clone(),
                size: TITLE_SIZE,
                anchor: Anchor::Start,
                colour: Colour::BLACK,
                halo: false,
            });
        }
        let map_rect = [map_x, map_y, map_w, map_h];
        items.push(Item::Clipped {
            rect: map_rect,
            items: map_items,
        });
        items.push(Item::Polygon {
            points: vec![
                [map_x, map_y],
                [map_x + map_w, map_y],
                [map_x + map_w, map_y + map_h],
                [map_x, map_y + map_h],
            ],
            fill: None,
            stroke: Some(Pen::solid(Colour::BLACK, 1.0)),
        });

        // Footer: robot dot, scale bar, then the legend, wrapping onto new rows.
        let mut footer = Footer::new(MARGIN, map_y + map_h + 8.0, (map_w).max(240.0));
        let radius = (self.robot_diameter * ppm / 2.0).max(1.0);
        let robot_label = format!("robot ({} m)", num(self.robot_diameter));
        let entry_w = 2.0 * radius + 6.0 + text_width(&robot_label, LABEL_SIZE);
        let [x, y] = footer.place(entry_w, 2.0 * radius + 4.0);
        items.push(Item::Circle {
            centre: [x + radius, y],
            radius,
            fill: Some(Colour::BLACK),
            stroke: None,
        });
        items.push(text_item([x + 2.0 * radius + 6.0, y], &robot_label));

        let bar_m = nice_length(world[0] / 4.0);
        let bar_px = bar_m * ppm;
        let bar_label = format!("{} m", num(bar_m));
        let [x, y] = footer.place(
            bar_px + 6.0 + text_width(&bar_label, LABEL_SIZE),
            ROW_HEIGHT,
        );
        items.push(Item::Polyline {
            points: vec![
                [x, y - 4.0],
                [x, y + 4.0],
                [x, y],
                [x + bar_px, y],
                [x + bar_px, y - 4.0],
                [x + bar_px, y + 4.0],
            ],
            pen: Pen::solid(Colour::BLACK, 2.0),
        });
        items.push(text_item([x + bar_px + 6.0, y], &bar_label));

        for path in &self.paths {
            let [x, y] = footer.place(30.0 + text_width(&path.label, LABEL_SIZE), ROW_HEIGHT);
            items.push(Item::Polyline {
                points: vec![[x, y], [x + 24.0, y]],
                pen: Pen::solid(path.colour, 2.5),
            });
            items.push(text_item([x + 30.0, y], &path.label));
        }
        if !self.regions.is_empty() {
            let label = "task region";
            let [x, y] = footer.place(30.0 + text_width(label, LABEL_SIZE), ROW_HEIGHT);
            items.push(Item::Polyline {
                points: vec![[x, y], [x + 24.0, y]],
                pen: Pen {
                    colour: Colour::REGION,
                    width: 1.8,
                    dash: Some([5.0, 3.0]),
                },
            });
            items.push(text_item([x + 30.0, y], label));
        }
        if !self.obstacles.is_empty() {
            let label = "obstacle";
            let [x, y] = footer.place(22.0 + text_width(label, LABEL_SIZE), ROW_HEIGHT);
            items.push(Item::Polygon {
                points: vec![
                    [x, y - 6.0],
                    [x + 14.0, y - 6.0],
                    [x + 14.0, y + 6.0],
                    [x, y + 6.0],
                ],
                fill: Some(Colour::BLACK),
                stroke: None,
            });
            items.push(text_item([x + 22.0, y], label));
        }
        let width = (map_x + map_w + MARGIN).max(footer.widest + MARGIN);
        let height = footer.bottom() + MARGIN;
        Ok(Scene {
            width,
            height,
            title: self.title.clone(),
            items,
        })
    }
}

fn text_item(at: [f64; 2], text: &str) -> Item {
    Item::Text {
        at,
        text: text.to_string(),
        size: LABEL_SIZE,
        anchor: Anchor::Start,
        colour: Colour::BLACK,
        halo: false,
    }
}

/// Left-to-right placement of legend entries in rows of a fixed width.
struct Footer {
    left: f64,
    width: f64,
    cursor: f64,
    row_top: f64,
    row_height: f64,
    widest: f64,
}

impl Footer {
    fn new(left: f64, top: f64, width: f64) -> Footer {
        Footer {
            left,
            width,
            cursor: left,
            row_top: top,
            row_height: 0.0,
            widest: left,
        }
    }

    /// Reserves `w` × `h` and returns the entry's left end at its row's vertical centre line.
    fn place(&mut self, w: f64, h: f64) -> [f64; 2] {
        if self.cursor > self.left && self.cursor + w > self.left + self.width {
            self.row_top += self.row_height + 4.0;
            self.cursor = self.left;
            self.row_height = 0.0;
        }
        self.row_height = self.row_height.max(h).max(ROW_HEIGHT);
        let at = [self.cursor, self.row_top + self.row_height / 2.0];
        self.cursor += w + 18.0;
        self.widest = self.widest.max(self.cursor - 18.0);
        at
    }

    fn bottom(&self) -> f64 {
        self.row_top + self.row_height
    }
}

/// The largest 1, 2 or 5 × 10^k not above `limit` (at least 10^k of the limit's decade).
fn nice_length(limit: f64) -> f64 {
    if !(limit.is_finite() && limit > 0.0) {
        return 1.0;
    }
    let decade = 10f64.powf(limit.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|l| *l <= limit * (1.0 + 1e-9))
        .unwrap_or(decade)
}

/// Area centroid of a simple polygon; the vertex mean when the area vanishes.
fn centroid(points: &[[f64; 2]]) -> [f64; 2] {
    let n = points.len();
    let mut area2 = 0.0;
    let mut c = [0.0, 0.0];
    for i in 0..n {
        let [x0, y0] = points[i];
        let [x1, y1] = points[(i + 1) % n];
        let cross = x0 * y1 - x1 * y0;
        area2 += cross;
        c[0] += (x0 + x1) * cross;
        c[1] += (y0 + y1) * cross;
    }
    if area2.abs() < 1e-12 {
        let k = n as f64;
        return [
            points.iter().map(|p| p[0]).sum::<f64>() / k,
            points.iter().map(|p| p[1]).sum::<f64>() / k,
        ];
    }
    [c[0] / (3.0 * area2), c[1] / (3.0 * area2)]
}

// ---------------------------------------------------------------------------------------------
// The task graph figure.

#[derive(Debug, Clone, PartialEq)]
struct Highlight {
    label: String,
    colour: Colour,
    path: Vec<String>,
}

/// A task graph (a DAG) drawn in layers from left to right: vertex names in ellipses, edges
/// with arrows, the root drawn bold, goals with a double ring, and optional task paths
/// highlighted in colour (e.g. the Dij. and MDP solutions).
///
/// ```
/// use stamp_core::figure::{Colour, TaskGraphFigure};
/// let svg = TaskGraphFigure::new()
///     .vertex("ROOT").vertex("r0").vertex("r2")
///     .edge("ROOT", "r0").edge("r0", "r2").edge("ROOT", "r2")
///     .root("ROOT").goal("r2")
///     .highlight("MDP", Colour::MDP, ["ROOT", "r0", "r2"])
///     .to_svg()
///     .unwrap();
/// assert!(svg.contains(">r0</text>"));
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TaskGraphFigure {
    title: Option<String>,
    vertices: Vec<String>,
    edges: Vec<(String, String)>,
    root: Option<String>,
    goals: Vec<String>,
    highlights: Vec<Highlight>,
}

/// Vertical distance between vertices of one layer.
const ROW_GAP: f64 = 58.0;
/// Vertical radius of a vertex ellipse.
const NODE_RY: f64 = 16.0;
/// Horizontal gap between the widest vertices of neighbouring layers.
const LAYER_GAP: f64 = 70.0;

struct NodeBox {
    centre: [f64; 2],
    rx: f64,
    ry: f64,
}

impl NodeBox {
    /// Where the ray from the centre towards `target` leaves the ellipse.
    fn boundary_towards(&self, target: [f64; 2]) -> [f64; 2] {
        let d = [target[0] - self.centre[0], target[1] - self.centre[1]];
        let k = ((d[0] / self.rx).powi(2) + (d[1] / self.ry).powi(2)).sqrt();
        if k < 1e-12 {
            return self.centre;
        }
        [self.centre[0] + d[0] / k, self.centre[1] + d[1] / k]
    }
}

impl TaskGraphFigure {
    /// An empty task graph figure.
    pub fn new() -> Self {
        Self::default()
    }

    /// A title drawn above the graph.
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// Declares a vertex; vertices are drawn in declaration order within a layer at first.
    pub fn vertex(mut self, name: impl Into<String>) -> Self {
        self.vertices.push(name.into());
        self
    }

    /// A directed edge between declared vertices.
    pub fn edge(mut self, from: impl Into<String>, to: impl Into<String>) -> Self {
        self.edges.push((from.into(), to.into()));
        self
    }

    /// Marks the root.
    pub fn root(mut self, name: impl Into<String>) -> Self {
        self.root = Some(name.into());
        self
    }

    /// Marks a goal.
    pub fn goal(mut self, name: impl Into<String>) -> Self {
        self.goals.push(name.into());
        self
    }

    /// Highlights a task path (vertex names, consecutive ones joined by edges) in `colour`.
    pub fn highlight<S: Into<String>>(
        mut self,
        label: impl Into<String>,
        colour: Colour,
        path: impl IntoIterator<Item = S>,
    ) -> Self {
        self.highlights.push(Highlight {
            label: label.into(),
            colour,
            path: path.into_iter().map(Into::into).collect(),
        });
        self
    }

    /// The figure as a standalone SVG document.
    pub fn to_svg(&self) -> Result<String, FigureError> {
        self.layout()?.to_svg()
    }

    /// The same figure rasterised; `scale` multiplies the SVG's pixel size.
    pub fn to_png(&self, scale: f64) -> Result<Vec<u8>, FigureError> {
        self.layout()?.to_png(scale)
    }

    /// Layer of each vertex: the longest edge count from a source.
    fn layers(&self, edges: &[(usize, usize)]) -> Result<Vec<usize>, FigureError> {
        let n = self.vertices.len();
        let mut indegree = vec![0usize; n];
        for &(_, to) in edges {
            indegree[to] += 1;
        }
        let mut layer = vec![0usize; n];
        let mut ready: Vec<usize> = (0..n).filter(|v| indegree[*v] == 0).collect();
        let mut done = 0;
        while let Some(v) = ready.pop() {
            done += 1;
            for &(from, to) in edges.iter().filter(|(from, _)| *from == v) {
                layer[to] = layer[to].max(layer[from] + 1);
                indegree[to] -= 1;
                if indegree[to] == 0 {
                    ready.push(to);
                }
            }
        }
        if done < n {
            let stuck = (0..n).find(|v| indegree[*v] > 0).unwrap_or(0);
            return Err(FigureError::Cycle(self.vertices[stuck].clone()));
        }
        Ok(layer)
    }

    fn index_of(&self, name: &str, context: impl Fn() -> String) -> Result<usize, FigureError> {
        self.vertices
            .iter()
            .position(|v| v == name)
            .ok_or_else(|| FigureError::UnknownVertex {
                context: context(),
                name: name.to_string(),
            })
    }

    fn layout(&self) -> Result<Scene, FigureError> {
        if self.vertices.is_empty() {
            return Err(FigureError::EmptyGraph);
        }
        for (i, v) in self.vertices.iter().enumerate() {
            if self.vertices[..i].contains(v) {
                return Err(FigureError::DuplicateVertex(v.clone()));
            }
        }
        let mut edges = Vec::with_capacity(self.edges.len());
        for (from, to) in &self.edges {
            let context = || format!("edge {from} -> {to}");
            edges.push((self.index_of(from, context)?, self.index_of(to, context)?));
        }
        let root = match &self.root {
            Some(r) => Some(self.index_of(r, || "the root".to_string())?),
            None => None,
        };
        let mut goals = Vec::new();
        for g in &self.goals {
            goals.push(self.index_of(g, || "a goal".to_string())?);
        }
        let mut highlight_steps = Vec::new();
        for h in &self.highlights {
            let mut steps = Vec::new();
            for pair in h.path.windows(2) {
                let context = || format!("highlighted path \"{}\"", h.label);
                let (a, b) = (
                    self.index_of(&pair[0], context)?,
                    self.index_of(&pair[1], context)?,
                );
                if !edges.contains(&(a, b)) {
                    return Err(FigureError::NotAnEdge {
                        label: h.label.clone(),
                        from: pair[0].clone(),
                        to: pair[1].clone(),
                    });
                }
                steps.push((a, b));
            }
            if let Some(only) = h.path.first().filter(|_| h.path.len() == 1) {
                self.index_of(only, || format!("highlighted path \"{}\"", h.label))?;
            }
            highlight_steps.push(steps);
        }

        let layer = self.layers(&edges)?;
        // Edges spanning several layers pass through one dummy slot per inner layer, so they
        // are routed around the vertices in between instead of through them.
        let real_count = self.vertices.len();
        let mut slot_layer = layer.clone();
        let mut slot_edges = Vec::new();
        let mut routes: Vec<Vec<usize>> = Vec::with_capacity(edges.len());
        for &(a, b) in &edges {
            let mut route = vec![a];
            for l in layer[a] + 1..layer[b] {
                slot_layer.push(l);
                route.push(slot_layer.len() - 1);
            }
            route.push(b);
            slot_edges.extend(route.windows(2).map(|w| (w[0], w[1])));
            routes.push(route);
        }
        let layer_count = layer.iter().max().map_or(1, |m| m + 1);
        let mut order: Vec<Vec<usize>> = vec![Vec::new(); layer_count];
        for (v, l) in slot_layer.iter().enumerate() {
            order[*l].push(v);
        }
        reduce_crossings(&mut order, &slot_edges, slot_layer.len());

        let rx: Vec<f64> = (0..slot_layer.len())
            .map(|v| match self.vertices.get(v) {
                Some(name) => (text_width(name, LABEL_SIZE) / 2.0 + 12.0).max(22.0),
                None => 0.0,
            })
            .collect();
        let tallest = order.iter().map(Vec::len).max().unwrap_or(1) as f64;
        let title_h = if self.title.is_some() {
            TITLE_SIZE + 12.0
        } else {
            0.0
        };
        let top = MARGIN + title_h + 8.0;
        let mut nodes: Vec<Option<NodeBox>> = (0..slot_layer.len()).map(|_| None).collect();
        let mut x = MARGIN + 8.0;
        for column in &order {
            let half = column.iter().map(|v| rx[*v]).fold(0.0, f64::max);
            let offset = (tallest - column.len() as f64) * ROW_GAP / 2.0;
            for (row, v) in column.iter().enumerate() {
                let y = top + offset + row as f64 * ROW_GAP + ROW_GAP / 2.0;
                nodes[*v] = Some(NodeBox {
                    centre: [x + half, y],
                    rx: rx[*v].max(1.0),
                    ry: NODE_RY,
                });
            }
            x += 2.0 * half + LAYER_GAP;
        }
        let nodes: Vec<NodeBox> = nodes.into_iter().flatten().collect();
        let graph_right = x - LAYER_GAP + 8.0;
        let graph_bottom = top + tallest * ROW_GAP;

        let mut items = Vec::new();
        if let Some(title) = &self.title {
            items.push(Item::Text {
                at: [MARGIN, MARGIN + TITLE_SIZE / 2.0],
                text: title.clone(),
                size: TITLE_SIZE,
                anchor: Anchor::Start,
                colour: Colour::BLACK,
                halo: false,
            });
        }
        // The drawn polyline of an edge: from the source's outline through its dummy slots to
        // the target's outline.
        let polyline = |route: &[usize]| -> Vec<[f64; 2]> {
            let n = route.len();
            let mut points: Vec<[f64; 2]> = route.iter().map(|v| nodes[*v].centre).collect();
            points[0] = nodes[route[0]].boundary_towards(points[1]);
            points[n - 1] = nodes[route[n - 1]].boundary_towards(nodes[route[n - 2]].centre);
            points
        };
        let route_of = |a: usize, b: usize| {
            edges
                .iter()
                .position(|e| *e == (a, b))
                .map(|i| routes[i].as_slice())
                .unwrap_or(&[])
        };
        // Highlights go underneath, side by side when several share an edge.
        let count = highlight_steps.len() as f64;
        for (k, (h, steps)) in self.highlights.iter().zip(&highlight_steps).enumerate() {
            let shift = (k as f64 - (count - 1.0) / 2.0) * 5.0;
            for &(a, b) in steps {
                let points = polyline(route_of(a, b));
                for pair in points.windows(2) {
                    let (p, q) = (pair[0], pair[1]);
                    let len = ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2))
                        .sqrt()
                        .max(1e-9);
                    let normal = [-(q[1] - p[1]) / len * shift, (q[0] - p[0]) / len * shift];
                    items.push(Item::Polyline {
                        points: vec![
                            [p[0] + normal[0], p[1] + normal[1]],
                            [q[0] + normal[0], q[1] + normal[1]],
                        ],
                        pen: Pen::solid(h.colour, 5.0),
                    });
                }
            }
        }
        for route in &routes {
            let mut points = polyline(route);
            let (Some(&q), Some(&p)) = (points.last(), points.get(points.len() - 2)) else {
                continue;
            };
            let len = ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt();
            if len < 1e-9 {
                continue;
            }
            let dir = [(q[0] - p[0]) / len, (q[1] - p[1]) / len];
            let head = 9.0_f64.min(len);
            let base = [q[0] - dir[0] * head, q[1] - dir[1] * head];
            if let Some(last) = points.last_mut() {
                *last = base;
            }
            items.push(Item::Polyline {
                points,
                pen: Pen::solid(Colour::BLACK, 1.3),
            });
            items.push(Item::Polygon {
                points: vec![
                    q,
                    [base[0] - dir[1] * 4.0, base[1] + dir[0] * 4.0],
                    [base[0] + dir[1] * 4.0, base[1] - dir[0] * 4.0],
                ],
                fill: Some(Colour::BLACK),
                stroke: None,
            });
        }
        for (v, node) in nodes.iter().enumerate().take(real_count) {
            let is_root = root == Some(v);
            if goals.contains(&v) {
                items.push(ellipse(
                    node.centre,
                    node.rx + 4.0,
                    node.ry + 4.0,
                    None,
                    Pen::solid(Colour::BLACK, 1.3),
                ));
            }
            let pen = Pen::solid(Colour::BLACK, if is_root { 3.0 } else { 1.3 });
            items.push(ellipse(
                node.centre,
                node.rx,
                node.ry,
                Some(Colour::WHITE),
                pen,
            ));
            items.push(Item::Text {
                at: node.centre,
                text: self.vertices[v].clone(),
                size: LABEL_SIZE,
                anchor: Anchor::Middle,
                colour: Colour::BLACK,
                halo: false,
            });
        }

        let mut footer = Footer::new(
            MARGIN,
            graph_bottom + 6.0,
            (graph_right - MARGIN).max(240.0),
        );
        if root.is_some() {
            let label = "root";
            let [x, y] = footer.place(30.0 + text_width(label, LABEL_SIZE), ROW_HEIGHT);
            items.push(ellipse(
                [x + 11.0, y],
                11.0,
                7.0,
                Some(Colour::WHITE),
                Pen::solid(Colour::BLACK, 3.0),
            ));
            items.push(text_item([x + 30.0, y], label));
        }
        if !goals.is_empty() {
            let label = "goal";
            let [x, y] = footer.place(30.0 + text_width(label, LABEL_SIZE), ROW_HEIGHT);
            items.push(ellipse(
                [x + 11.0, y],
                11.0,
                8.0,
                None,
                Pen::solid(Colour::BLACK, 1.3),
            ));
            items.push(ellipse(
                [x + 11.0, y],
                7.0,
                4.0,
                None,
                Pen::solid(Colour::BLACK, 1.3),
            ));
            items.push(text_item([x + 30.0, y], label));
        }
        for h in &self.highlights {
            let [x, y] = footer.place(30.0 + text_width(&h.label, LABEL_SIZE), ROW_HEIGHT);
            items.push(Item::Polyline {
                points: vec![[x, y], [x + 24.0, y]],
                pen: Pen::solid(h.colour, 5.0),
            });
            items.push(text_item([x + 30.0, y], &h.label));
        }
        let title_w = self
            .title
            .as_ref()
            .map_or(0.0, |t| MARGIN + text_width(t, TITLE_SIZE));
        let width = (graph_right + MARGIN)
            .max(footer.widest + MARGIN)
            .max(title_w + MARGIN);
        let height = footer.bottom().max(graph_bottom) + MARGIN;
        Ok(Scene {
            width,
            height,
            title: self.title.clone(),
            items,
        })
    }
}

/// An ellipse as a polygon, so SVG and PNG draw exactly the same outline.
fn ellipse(centre: [f64; 2], rx: f64, ry: f64, fill: Option<Colour>, pen: Pen) -> Item {
    const SEGMENTS: usize = 48;
    let points = (0..SEGMENTS)
        .map(|i| {
            let a = i as f64 / SEGMENTS as f64 * std::f64::consts::TAU;
            [centre[0] + rx * a.cos(), centre[1] + ry * a.sin()]
        })
        .collect();
    Item::Polygon {
        points,
        fill,
        stroke: Some(pen),
    }
}

/// Reorders each layer by the barycentre of its neighbours, sweeping down and up a few times
/// (the classic Sugiyama heuristic); ties keep their current order.
fn reduce_crossings(order: &mut [Vec<usize>], edges: &[(usize, usize)], vertex_count: usize) {
    let mut position = vec![0.0; vertex_count];
    let refresh = |order: &[Vec<usize>], position: &mut [f64]| {
        for column in order {
            for (i, v) in column.iter().enumerate() {
                position[*v] = i as f64;
            }
        }
    };
    refresh(order, &mut position);
    for _ in 0..4 {
        for downward in [true, false] {
            let layers: Vec<usize> = if downward {
                (1..order.len()).collect()
            } else {
                (0..order.len().saturating_sub(1)).rev().collect()
            };
            for l in layers {
                let mut keyed: Vec<(f64, usize)> = order[l]
                    .iter()
                    .map(|&v| {
                        let neighbours: Vec<f64> = edges
                            .iter()
                            .filter_map(|&(a, b)| match downward {
                                true if b == v => Some(position[a]),
                                false if a == v => Some(position[b]),
                                _ => None,
                            })
                            .collect();
                        let key = if neighbours.is_empty() {
                            position[v]
                        } else {
                            neighbours.iter().sum::<f64>() / neighbours.len() as f64
                        };
                        (key, v)
                    })
                    .collect();
                keyed.sort_by(|x, y| x.0.total_cmp(&y.0));
                order[l] = keyed.into_iter().map(|(_, v)| v).collect();
                refresh(order, &mut position);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(svg: &str) -> roxmltree::Document<'_> {
        roxmltree::Document::parse(svg).expect("well-formed SVG")
    }

    fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().expect("PNG header");
        let mut buf = vec![0; reader.output_buffer_size().expect("buffer size")];
        let info = reader.next_frame(&mut buf).expect("PNG frame");
        buf.truncate(info.buffer_size());
        assert_eq!(info.color_type, png::ColorType::Rgba);
        (info.width, info.height, buf)
    }

    fn pixel(rgba: &[u8], width: u32, x: u32, y: u32) -> [u8; 4] {
        let i = ((y * width + x) * 4) as usize;
        [rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]]
    }

    fn square(x: f64, y: f64, side: f64) -> Vec<[f64; 2]> {
        vec![[x, y], [x + side, y], [x + side, y + side], [x, y + side]]
    }

    /// A 10 m × 10 m world with an obstacle in the top-left corner only.
    fn top_obstacle_map() -> MapFigure {
        MapFigure::new()
            .bounds([0.0, 0.0], [10.0, 10.0])
            .pixels_per_metre(10.0)
            .obstacle(square(0.0, 8.0, 2.0))
    }

    #[test]
    fn map_svg_is_well_formed_and_has_every_layer() {
        let raster =
            GrayRaster::new(3, 2, [0.0, 0.0], 2.0, vec![0.1, 0.5, 1.0, 1.0, 0.5, 0.1]).unwrap();
        let svg = MapFigure::new()
            .title("office <1> & co")
            .raster(raster)
            .obstacle(square(1.0, 1.0, 1.0))
            .region("r0", square(3.0, 1.0, 1.0))
            .path("Dij.", Colour::DIJKSTRA, vec![[0.5, 0.5], [5.0, 3.0]])
            .path("MDP", Colour::MDP, vec![[0.5, 0.5], [2.0, 3.5], [5.0, 3.0]])
            .to_svg()
            .unwrap();
        let doc = parse(&svg);
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "svg");
        let count = |tag: &str| {
            doc.descendants()
                .filter(|n| n.tag_name().name() == tag)
                .count()
        };
        assert_eq!(count("image"), 1);
        assert!(count("polygon") >= 2, "obstacle and region");
        assert!(count("polyline") >= 2, "two paths");
        let texts: Vec<&str> = doc
            .descendants()
            .filter(|n| n.has_tag_name("text"))
            .filter_map(|n| n.text())
            .collect();
        for expected in ["office <1> & co", "r0", "Dij.", "MDP", "robot (0.67 m)"] {
            assert!(
                texts.contains(&expected),
                "missing text {expected:?} in {texts:?}"
            );
        }
    }

    #[test]
    fn svg_raster_is_a_decodable_png_flipped_to_top_row_first() {
        // Row 0 (bottom) is black, row 1 (top) white.
        let raster = GrayRaster::new(2, 2, [0.0, 0.0], 1.0, vec![0.0, 0.0, 1.0, 1.0]).unwrap();
        let svg = MapFigure::new().raster(raster).to_svg().unwrap();
        let doc = parse(&svg);
        let image = doc.descendants().find(|n| n.has_tag_name("image")).unwrap();
        let href = image
            .attribute(("http://www.w3.org/1999/xlink", "href"))
            .unwrap();
        let data = href.strip_prefix("data:image/png;base64,").unwrap();
        let bytes = decode_base64(data);
        let mut reader = png::Decoder::new(std::io::Cursor::new(bytes.as_slice()))
            .read_info()
            .unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        reader.next_frame(&mut buf).unwrap();
        assert_eq!(
            &buf[..4],
            &[255, 255, 0, 0],
            "top row white, bottom row black"
        );
    }

    fn decode_base64(text: &str) -> Vec<u8> {
        const ALPHABET: &[u8; 64] =
            b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        let mut bits = 0u32;
        let mut count = 0;
        let mut out = Vec::new();
        for c in text.bytes().filter(|c| *c != b'=') {
            bits = (bits << 6) | ALPHABET.iter().position(|a| *a == c).unwrap() as u32;
            count += 6;
            if count >= 8 {
                count -= 8;
                out.push((bits >> count) as u8);
            }
        }
        out
    }

    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (plain, encoded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), encoded);
        }
    }

    #[test]
    fn polygon_at_the_top_of_the_world_is_drawn_at_the_top_of_the_svg() {
        let svg = top_obstacle_map().to_svg().unwrap();
        let doc = parse(&svg);
        let obstacle = doc
            .descendants()
            .find(|n| n.has_tag_name("polygon") && n.attribute("fill") == Some("#000000"))
            .unwrap();
        let ys: Vec<f64> = obstacle
            .attribute("points")
            .unwrap()
            .split(' ')
            .map(|p| p.split(',').nth(1).unwrap().parse().unwrap())
            .collect();
        // The map starts at y = MARGIN; the world's top 2 m are its first 20 px.
        let min = ys.iter().cloned().fold(f64::INFINITY, f64::min);
        let max = ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!((min, max), (MARGIN, MARGIN + 20.0));
    }

    #[test]
    fn map_png_decodes_with_expected_size_and_flip() {
        let figure = top_obstacle_map();
        let scene = figure.layout().unwrap();
        let png = figure.to_png(2.0).unwrap();
        let (w, h, rgba) = decode_png(&png);
        assert_eq!(
            (w, h),
            (
                (scene.width * 2.0).ceil() as u32,
                (scene.height * 2.0).ceil() as u32
            )
        );
        // Inside the obstacle (world (1, 9)) is black; its mirror image (world (1, 1)) is white.
        let at = |x: f64, y: f64| {
            let px = ((MARGIN + x * 10.0) * 2.0) as u32;
            let py = ((MARGIN + (10.0 - y) * 10.0) * 2.0) as u32;
            pixel(&rgba, w, px, py)
        };
        assert_eq!(at(1.0, 9.0), [0, 0, 0, 255]);
        assert_eq!(at(1.0, 1.0), [255, 255, 255, 255]);
    }

    #[test]
    fn png_raster_cells_are_drawn_with_their_gray_level() {
        let raster = GrayRaster::new(2, 1, [0.0, 0.0], 5.0, vec![0.2, 0.8]).unwrap();
        let figure = MapFigure::new().raster(raster).pixels_per_metre(10.0);
        let (w, _, rgba) = decode_png(&figure.to_png(1.0).unwrap());
        let left = pixel(&rgba, w, (MARGIN + 25.0) as u32, (MARGIN + 25.0) as u32);
        let right = pixel(&rgba, w, (MARGIN + 75.0) as u32, (MARGIN + 25.0) as u32);
        assert_eq!(left, [51, 51, 51, 255]);
        assert_eq!(right, [204, 204, 204, 255]);
    }

    #[test]
    fn content_outside_explicit_bounds_is_clipped_in_png() {
        // An obstacle covering the whole 20 m square but bounds of only 10 m.
        let figure = MapFigure::new()
            .bounds([0.0, 0.0], [10.0, 10.0])
            .pixels_per_metre(10.0)
            .obstacle(square(-5.0, -5.0, 20.0));
        let (w, _, rgba) = decode_png(&figure.to_png(1.0).unwrap());
        assert_eq!(pixel(&rgba, w, 20, 20), [0, 0, 0, 255], "inside the map");
        assert_eq!(
            pixel(&rgba, w, 2, 2),
            [255, 255, 255, 255],
            "margin stays white"
        );
    }

    #[test]
    fn bad_map_input_is_an_error_not_a_panic() {
        assert!(matches!(
            GrayRaster::new(2, 2, [0.0, 0.0], 1.0, vec![0.0; 3]),
            Err(FigureError::RasterSize {
                given: 3,
                expected: 4,
                ..
            })
        ));
        assert!(matches!(
            GrayRaster::new(2, 1, [0.0, 0.0], 1.0, vec![0.0, 1.5]),
            Err(FigureError::RasterValue {
                column: 1,
                row: 0,
                ..
            })
        ));
        assert!(matches!(
            GrayRaster::new(1, 1, [0.0, 0.0], 0.0, vec![0.0]),
            Err(FigureError::NotPositive {
                what: "raster resolution",
                ..
            })
        ));
        assert!(matches!(
            GrayRaster::new(1, 1, [0.0, 0.0], 1.0, vec![f64::NAN]),
            Err(FigureError::RasterValue { .. })
        ));
        assert_eq!(MapFigure::new().to_svg(), Err(FigureError::EmptyMap));
        assert!(matches!(
            MapFigure::new()
                .obstacle(vec![[0.0, 0.0], [1.0, 1.0]])
                .to_svg(),
            Err(FigureError::TooFewPoints {
                needed: 3,
                got: 2,
                ..
            })
        ));
        assert!(matches!(
            MapFigure::new()
                .path("MDP", Colour::MDP, vec![[0.0, f64::NAN]])
                .to_svg(),
            Err(FigureError::NonFinite { index: 0, .. })
        ));
        assert!(matches!(
            MapFigure::new().bounds([0.0, 0.0], [0.0, 1.0]).to_svg(),
            Err(FigureError::InvalidBounds { .. })
        ));
        let ok = top_obstacle_map();
        assert!(matches!(
            ok.to_png(0.0),
            Err(FigureError::NotPositive {
                what: "PNG scale",
                ..
            })
        ));
        assert!(matches!(ok.to_png(1e6), Err(FigureError::PngSize { .. })));
        assert!(matches!(
            ok.clone().robot_diameter(-1.0).to_svg(),
            Err(FigureError::NotPositive { .. })
        ));
    }

    #[test]
    fn robot_dot_has_the_footprint_diameter() {
        let svg = top_obstacle_map().to_svg().unwrap();
        let doc = parse(&svg);
        let radius: f64 = doc
            .descendants()
            .filter(|n| n.has_tag_name("circle") && n.attribute("fill") == Some("#000000"))
            .map(|n| n.attribute("r").unwrap().parse().unwrap())
            .next()
            .unwrap();
        assert!((radius - PR2_FOOTPRINT_DIAMETER / 2.0 * 10.0).abs() < 0.01);
    }

    #[test]
    fn scale_bar_lengths_are_round() {
        assert_eq!(nice_length(2.5), 2.0);
        assert_eq!(nice_length(7.0), 5.0);
        assert_eq!(nice_length(1.0), 1.0);
        assert_eq!(nice_length(0.3), 0.2);
        assert_eq!(nice_length(40.0), 20.0);
    }

    #[test]
    fn centroid_of_a_square_is_its_centre() {
        assert_eq!(centroid(&square(2.0, 4.0, 2.0)), [3.0, 5.0]);
    }

    fn motivating_graph() -> TaskGraphFigure {
        TaskGraphFigure::new()
            .title("motivating")
            .vertex("ROOT")
            .vertex("r0")
            .vertex("r1")
            .vertex("r2")
            .edge("ROOT", "r0")
            .edge("r0", "r1")
            .edge("r1", "r2")
            .edge("ROOT", "r2")
            .root("ROOT")
            .goal("r2")
    }

    fn node_centres(svg: &str) -> Vec<(String, f64, f64)> {
        let doc = parse(svg);
        doc.descendants()
            .filter(|n| n.has_tag_name("text") && n.attribute("text-anchor") == Some("middle"))
            .map(|n| {
                (
                    n.text().unwrap().to_string(),
                    n.attribute("x").unwrap().parse().unwrap(),
                    n.attribute("y").unwrap().parse().unwrap(),
                )
            })
            .collect()
    }

    #[test]
    fn task_graph_is_layered_left_to_right() {
        let svg = motivating_graph().to_svg().unwrap();
        let centres = node_centres(&svg);
        let x = |name: &str| centres.iter().find(|c| c.0 == name).unwrap().1;
        assert!(
            x("ROOT") < x("r0") && x("r0") < x("r1") && x("r1") < x("r2"),
            "{centres:?}"
        );
        let doc = parse(&svg);
        // One arrowhead (a filled triangle) per edge.
        let triangles = doc
            .descendants()
            .filter(|n| n.has_tag_name("polygon"))
            .filter(|n| n.attribute("points").unwrap().split(' ').count() == 3)
            .count();
        assert_eq!(triangles, 4);
    }

    #[test]
    fn long_edges_bend_around_the_layers_they_skip() {
        let svg = motivating_graph().to_svg().unwrap();
        let doc = parse(&svg);
        let centres = node_centres(&svg);
        let y = |name: &str| centres.iter().find(|c| c.0 == name).unwrap().2;
        let edge_points: Vec<usize> = doc
            .descendants()
            .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke-width") == Some("1.3"))
            .map(|n| n.attribute("points").unwrap().split(' ').count())
            .collect();
        // ROOT -> r2 skips the layers of r0 and r1: two bends, four points; the rest are straight.
        let mut sorted = edge_points.clone();
        sorted.sort();
        assert_eq!(sorted, vec![2, 2, 2, 4], "{edge_points:?}");
        assert_ne!(
            y("r0"),
            y("ROOT"),
            "the chain leaves room for the long edge"
        );
    }

    #[test]
    fn vertices_of_one_layer_are_stacked() {
        let svg = TaskGraphFigure::new()
            .vertex("ROOT")
            .vertex("a")
            .vertex("b")
            .edge("ROOT", "a")
            .edge("ROOT", "b")
            .to_svg()
            .unwrap();
        let centres = node_centres(&svg);
        let a = centres.iter().find(|c| c.0 == "a").unwrap();
        let b = centres.iter().find(|c| c.0 == "b").unwrap();
        assert_eq!(a.1, b.1);
        assert!((a.2 - b.2).abs() >= ROW_GAP - 1e-9);
    }

    #[test]
    fn highlighted_paths_are_drawn_in_their_colours() {
        let svg = motivating_graph()
            .highlight("Dij.", Colour::DIJKSTRA, ["ROOT", "r2"])
            .highlight("MDP", Colour::MDP, ["ROOT", "r0", "r1", "r2"])
            .to_svg()
            .unwrap();
        let doc = parse(&svg);
        let strokes = |colour: Colour| {
            doc.descendants()
                .filter(|n| {
                    n.has_tag_name("polyline")
                        && n.attribute("stroke") == Some(colour.to_hex().as_str())
                })
                .count()
        };
        // One stroke per drawn segment plus one legend sample each; ROOT -> r2 bends twice.
        assert_eq!(strokes(Colour::DIJKSTRA), 3 + 1);
        assert_eq!(strokes(Colour::MDP), 3 + 1);
    }

    #[test]
    fn bad_task_graphs_are_errors() {
        assert_eq!(
            TaskGraphFigure::new().to_svg(),
            Err(FigureError::EmptyGraph)
        );
        assert_eq!(
            TaskGraphFigure::new().vertex("a").vertex("a").to_svg(),
            Err(FigureError::DuplicateVertex("a".into()))
        );
        assert!(matches!(
            TaskGraphFigure::new().vertex("a").edge("a", "b").to_svg(),
            Err(FigureError::UnknownVertex { name, .. }) if name == "b"
        ));
        assert!(matches!(
            TaskGraphFigure::new()
                .vertex("a")
                .vertex("b")
                .edge("a", "b")
                .edge("b", "a")
                .to_svg(),
            Err(FigureError::Cycle(_))
        ));
        assert!(matches!(
            motivating_graph()
                .highlight("x", Colour::MDP, ["ROOT", "r1"])
                .to_svg(),
            Err(FigureError::NotAnEdge { .. })
        ));
        assert!(matches!(
            motivating_graph().goal("nowhere").to_svg(),
            Err(FigureError::UnknownVertex { .. })
        ));
    }

    #[test]
    fn task_graph_png_decodes_with_expected_size() {
        let figure = motivating_graph().highlight("MDP", Colour::MDP, ["ROOT", "r0", "r1", "r2"]);
        let scene = figure.layout().unwrap();
        let (w, h, rgba) = decode_png(&figure.to_png(1.5).unwrap());
        assert_eq!(
            (w, h),
            (
                (scene.width * 1.5).ceil() as u32,
                (scene.height * 1.5).ceil() as u32
            )
        );
        assert!(
            rgba.chunks_exact(4).any(|p| p[..3] == [0xe0, 0x40, 0x10]),
            "highlight colour drawn"
        );
        assert!(
            rgba.chunks_exact(4).any(|p| p[..3] == [0, 0, 0]),
            "edges and text drawn"
        );
    }

    #[test]
    fn bitmap_font_covers_the_labels_used() {
        for c in "Δt ± ROOT r0 Dij. MDP (m)".chars() {
            let blank = c == ' ';
            assert_eq!(glyph(c) == [0; 8], blank, "glyph for {c:?}");
        }
        assert_eq!(glyph('€'), glyph('?'));
    }
}
