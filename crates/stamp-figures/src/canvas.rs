//! A laid-out figure: primitives in SVG user units (pixels, y down) and the one SVG writer.
//!
//! The map and task-graph layouts produce a [`Canvas`]; [`Canvas::to_svg`] writes it, and the
//! PNG is that SVG rasterised ([`crate::raster`]), so the two can never disagree.

use std::fmt::Write as _;

use base64::Engine as _;
use resvg::tiny_skia;

use crate::colour::Rgb;
use crate::error::FigureError;
use crate::text::FONT_FAMILY;

/// How a line is stroked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pen {
    pub colour: Rgb,
    pub width: f64,
    /// Dash and gap lengths; `None` for a solid line.
    pub dash: Option<[f64; 2]>,
}

impl Pen {
    pub fn solid(colour: Rgb, width: f64) -> Pen {
        Pen {
            colour,
            width,
            dash: None,
        }
    }
}

/// Where a text's `at` point lies horizontally; vertically it is always the text's middle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Anchor {
    Start,
    Middle,
}

/// One drawing primitive.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Primitive {
    /// A gray image stretched over `rect` (x, y, width, height), pixels top row first, drawn
    /// without smoothing.
    Image {
        rect: [f64; 4],
        columns: usize,
        rows: usize,
        gray: Vec<u8>,
    },
    Polygon {
        points: Vec<[f64; 2]>,
        fill: Option<Rgb>,
        stroke: Option<Pen>,
    },
    Polyline {
        points: Vec<[f64; 2]>,
        pen: Pen,
    },
    Ellipse {
        centre: [f64; 2],
        radii: [f64; 2],
        fill: Option<Rgb>,
        stroke: Option<Pen>,
    },
    Text {
        at: [f64; 2],
        text: String,
        size: f64,
        anchor: Anchor,
        colour: Rgb,
        /// A white outline behind the glyphs, so labels stay legible over dark ground.
        halo: bool,
    },
    /// Items drawn only inside `rect` (x, y, width, height).
    Clipped {
        rect: [f64; 4],
        items: Vec<Primitive>,
    },
}

impl Primitive {
    /// A circle.
    pub fn circle(
        centre: [f64; 2],
        radius: f64,
        fill: Option<Rgb>,
        stroke: Option<Pen>,
    ) -> Primitive {
        Primitive::Ellipse {
            centre,
            radii: [radius, radius],
            fill,
            stroke,
        }
    }

    /// Black label text, anchored at its start.
    pub fn label(at: [f64; 2], text: &str, size: f64) -> Primitive {
        Primitive::Text {
            at,
            text: text.to_string(),
            size,
            anchor: Anchor::Start,
            colour: Rgb::BLACK,
            halo: false,
        }
    }
}

/// A laid-out figure in SVG user units.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Canvas {
    pub width: f64,
    pub height: f64,
    pub title: Option<String>,
    pub items: Vec<Primitive>,
}

/// A number as SVG writes it: at most two decimals, no trailing zeros, no `-0`.
pub(crate) fn fmt_number(value: f64) -> String {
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
            c if (c as u32) < 0x20 => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

fn points_attr(points: &[[f64; 2]]) -> String {
    let pairs: Vec<String> = points
        .iter()
        .map(|p| format!("{},{}", fmt_number(p[0]), fmt_number(p[1])))
        .collect();
    pairs.join(" ")
}

fn paint_attrs(fill: Option<Rgb>, stroke: Option<Pen>) -> String {
    let mut s = match fill {
        Some(c) => format!("fill=\"{}\"", c.to_hex()),
        None => "fill=\"none\"".to_string(),
    };
    if let Some(pen) = stroke {
        let _ = write!(
            s,
            " stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\" stroke-linecap=\"round\"",
            pen.colour.to_hex(),
            fmt_number(pen.width)
        );
        if let Some([on, off]) = pen.dash {
            let _ = write!(
                s,
                " stroke-dasharray=\"{} {}\"",
                fmt_number(on),
                fmt_number(off)
            );
        }
    }
    s
}

/// The gray pixels as a PNG data URI (tiny-skia's encoder: the crate's only one).
fn gray_png_data_uri(columns: usize, rows: usize, gray: &[u8]) -> Result<String, FigureError> {
    let size_error = || FigureError::PngSize {
        width: columns as f64,
        height: rows as f64,
    };
    let w = u32::try_from(columns).map_err(|_| size_error())?;
    let h = u32::try_from(rows).map_err(|_| size_error())?;
    let mut image = tiny_skia::Pixmap::new(w, h).ok_or_else(size_error)?;
    for (pixel, &g) in image.data_mut().chunks_exact_mut(4).zip(gray) {
        pixel.copy_from_slice(&[g, g, g, 255]);
    }
    let png = image
        .encode_png()
        .map_err(|e| FigureError::PngEncode(e.to_string()))?;
    Ok(format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(png)
    ))
}

impl Canvas {
    /// The figure as a standalone SVG document.
    pub fn to_svg(&self) -> Result<String, FigureError> {
        let mut svg = String::new();
        let _ = writeln!(
            svg,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
             viewBox=\"0 0 {w} {h}\" font-family=\"{FONT_FAMILY}, sans-serif\">",
            w = fmt_number(self.width),
            h = fmt_number(self.height)
        );
        if let Some(title) = &self.title {
            let _ = writeln!(svg, "<title>{}</title>", xml_escape(title));
        }
        let _ = writeln!(
            svg,
            "<rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>",
            fmt_number(self.width),
            fmt_number(self.height)
        );
        let mut clip_ids = 0;
        for item in &self.items {
            write_primitive(&mut svg, item, &mut clip_ids)?;
        }
        svg.push_str("</svg>\n");
        Ok(svg)
    }
}

/// Writes one primitive as its SVG element. One arm per primitive, each a few lines of SVG
/// syntax: kept as one match (over 80 lines) so the whole SVG vocabulary is read in one place.
fn write_primitive(
    svg: &mut String,
    item: &Primitive,
    clip_ids: &mut usize,
) -> Result<(), FigureError> {
    let n = |v: f64| fmt_number(v);
    match item {
        Primitive::Image {
            rect,
            columns,
            rows,
            gray,
        } => {
            let href = gray_png_data_uri(*columns, *rows, gray)?;
            let _ = writeln!(
                svg,
                "<image x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\" \
                 style=\"image-rendering:pixelated\" href=\"{href}\"/>",
                n(rect[0]),
                n(rect[1]),
                n(rect[2]),
                n(rect[3]),
            );
        }
        Primitive::Polygon {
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
        Primitive::Polyline { points, pen } => {
            let _ = writeln!(
                svg,
                "<polyline points=\"{}\" {}/>",
                points_attr(points),
                paint_attrs(None, Some(*pen))
            );
        }
        Primitive::Ellipse {
            centre,
            radii,
            fill,
            stroke,
        } => {
            let paint = paint_attrs(*fill, *stroke);
            let [cx, cy] = [n(centre[0]), n(centre[1])];
            let _ = if radii[0] == radii[1] {
                writeln!(
                    svg,
                    "<circle cx=\"{cx}\" cy=\"{cy}\" r=\"{}\" {paint}/>",
                    n(radii[0])
                )
            } else {
                writeln!(
                    svg,
                    "<ellipse cx=\"{cx}\" cy=\"{cy}\" rx=\"{}\" ry=\"{}\" {paint}/>",
                    n(radii[0]),
                    n(radii[1])
                )
            };
        }
        Primitive::Text {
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
                 dominant-baseline=\"central\" fill=\"{}\"{halo}>{}</text>",
                n(at[0]),
                n(at[1]),
                n(*size),
                colour.to_hex(),
                xml_escape(text)
            );
        }
        Primitive::Clipped { rect, items } => {
            *clip_ids += 1;
            let id = format!("clip{clip_ids}");
            let _ = writeln!(
                svg,
                "<clipPath id=\"{id}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>",
                n(rect[0]),
                n(rect[1]),
                n(rect[2]),
                n(rect[3])
            );
            let _ = writeln!(svg, "<g clip-path=\"url(#{id})\">");
            for inner in items {
                write_primitive(svg, inner, clip_ids)?;
            }
            svg.push_str("</g>\n");
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_at_most_two_decimals_and_no_negative_zero() {
        assert_eq!(fmt_number(1.0), "1");
        assert_eq!(fmt_number(1.256), "1.26");
        assert_eq!(fmt_number(-0.001), "0");
        assert_eq!(fmt_number(12.50), "12.5");
    }

    #[test]
    fn text_is_escaped() {
        let canvas = Canvas {
            width: 10.0,
            height: 10.0,
            title: Some("a < b & \"c\"".into()),
            items: vec![Primitive::label([1.0, 1.0], "x > y", 12.0)],
        };
        let svg = canvas.to_svg().unwrap();
        assert!(svg.contains("<title>a &lt; b &amp; &quot;c&quot;</title>"));
        assert!(svg.contains(">x &gt; y</text>"));
        resvg::usvg::roxmltree::Document::parse(&svg).expect("well-formed");
    }

    #[test]
    fn image_is_an_embedded_png_of_the_gray_levels() {
        let uri = gray_png_data_uri(2, 1, &[0, 200]).unwrap();
        let encoded = uri.strip_prefix("data:image/png;base64,").unwrap();
        let png = base64::engine::general_purpose::STANDARD
            .decode(encoded)
            .unwrap();
        let image = tiny_skia::Pixmap::decode_png(&png).unwrap();
        assert_eq!((image.width(), image.height()), (2, 1));
        assert_eq!(&image.data()[..8], &[0, 0, 0, 255, 200, 200, 200, 255]);
    }
}
