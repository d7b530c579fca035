//! Maps as gray-level images: PNG bytes and SVG for figures.
//!
//! Gray level is `round(255 · p)`, so 1.0 is white and the paper's 0.1 is almost black. Image
//! row 0 is the map's top row (largest y), as in a figure.

use std::fmt::Write as _;

use crate::error::MapError;
use crate::geometry::Bounds2;
use crate::map::FeasibilityMap;

/// The map as an 8-bit grayscale PNG, one pixel per cell.
pub fn to_png(map: &FeasibilityMap) -> Result<Vec<u8>, MapError> {
    let (width, height) = (map.width(), map.height());
    let encode_error = |reason: String| MapError::Encode { reason };
    let too_large = || encode_error(format!("{width} x {height} exceeds PNG limits"));
    let w = u32::try_from(width).map_err(|_| too_large())?;
    let h = u32::try_from(height).map_err(|_| too_large())?;
    let mut pixels = Vec::with_capacity(width * height);
    for row in (0..height).rev() {
        let start = map.grid().index(0, row);
        pixels.extend(
            map.values()[start..start + width]
                .iter()
                .map(|&v| gray_level(v)),
        );
    }
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, w, h);
    encoder.set_color(png::ColorType::Grayscale);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder
        .write_header()
        .map_err(|e| encode_error(e.to_string()))?;
    writer
        .write_image_data(&pixels)
        .map_err(|e| encode_error(e.to_string()))?;
    writer.finish().map_err(|e| encode_error(e.to_string()))?;
    Ok(out)
}

fn gray_level(value: f64) -> u8 {
    (value.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// The world → SVG user-unit transform of a figure: the `view` rectangle of the ground plane is
/// drawn `pixels_per_meter` units per metre, x to the right, y up (SVG's y axis points down, so
/// it is flipped).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SvgFrame {
    view: Bounds2,
    pixels_per_meter: f64,
}

impl SvgFrame {
    /// Validates the view (finite, non-empty) and scale (positive, finite).
    pub fn new(view: Bounds2, pixels_per_meter: f64) -> Result<Self, MapError> {
        if !view.is_valid() {
            return Err(MapError::InvalidBounds {
                min: view.min,
                max: view.max,
            });
        }
        if !(pixels_per_meter.is_finite() && pixels_per_meter > 0.0) {
            return Err(MapError::InvalidResolution {
                value: pixels_per_meter,
            });
        }
        Ok(Self {
            view,
            pixels_per_meter,
        })
    }

    /// A frame showing exactly the map.
    pub fn for_map(map: &FeasibilityMap, pixels_per_meter: f64) -> Result<Self, MapError> {
        Self::new(map.grid().bounds(), pixels_per_meter)
    }

    /// The ground-plane rectangle shown.
    pub fn view(&self) -> Bounds2 {
        self.view
    }

    /// SVG user units per metre.
    pub fn pixels_per_meter(&self) -> f64 {
        self.pixels_per_meter
    }

    /// Width and height of the drawing in SVG user units.
    pub fn size(&self) -> [f64; 2] {
        let s = self.view.size();
        [s[0] * self.pixels_per_meter, s[1] * self.pixels_per_meter]
    }

    /// SVG coordinates of a world point.
    pub fn to_svg(&self, [x, y]: [f64; 2]) -> [f64; 2] {
        [
            (x - self.view.min[0]) * self.pixels_per_meter,
            (self.view.max[1] - y) * self.pixels_per_meter,
        ]
    }

    /// An SVG length for a world length (metres).
    pub fn length(&self, metres: f64) -> f64 {
        metres * self.pixels_per_meter
    }
}

/// An SVG `<image>` element drawing the map in `frame`, as an embedded PNG (one pixel per cell,
/// scaled without smoothing). Meant to be the first layer of a figure that overlays obstacles,
/// regions and paths in the same frame.
pub fn svg_image(map: &FeasibilityMap, frame: &SvgFrame) -> Result<String, MapError> {
    let png = to_png(map)?;
    let bounds = map.grid().bounds();
    let [x, y] = frame.to_svg([bounds.min[0], bounds.max[1]]);
    let [w, h] = [
        frame.length(bounds.size()[0]),
        frame.length(bounds.size()[1]),
    ];
    let mut element = String::with_capacity(png.len() * 4 / 3 + 200);
    // Writing into a String cannot fail.
    let _ = write!(
        element,
        r#"<image x="{x}" y="{y}" width="{w}" height="{h}" preserveAspectRatio="none" style="image-rendering:pixelated" href="data:image/png;base64,"#
    );
    base64_into(&png, &mut element);
    element.push_str(r#""/>"#);
    Ok(element)
}

/// A complete SVG document showing the map in `frame`.
pub fn to_svg(map: &FeasibilityMap, frame: &SvgFrame) -> Result<String, MapError> {
    let image = svg_image(map, frame)?;
    let [w, h] = frame.size();
    Ok(format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n{image}\n</svg>\n"
    ))
}

/// Standard base64 with padding (RFC 4648), appended to `out`.
fn base64_into(bytes: &[u8], out: &mut String) {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        let symbols = chunk.len() + 1;
        for i in 0..4 {
            if i < symbols {
                out.push(ALPHABET[((n >> (18 - 6 * i)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::builders::{PngPlacement, from_png};
    use crate::map::Grid;
    use crate::probability::ValueRange;

    fn sample_map() -> FeasibilityMap {
        let grid = Grid::new([-1.0, 2.0], 0.5, 3, 2).expect("valid");
        FeasibilityMap::new(grid, vec![0.1, 0.5, 1.0, 0.2, 0.3, 0.4], ValueRange::PAPER)
            .expect("valid")
    }

    #[test]
    fn png_round_trips_to_gray_levels() {
        let map = sample_map();
        let bytes = to_png(&map).expect("encodes");
        let placement = PngPlacement {
            origin: map.origin(),
            resolution: map.resolution(),
            range: map.range(),
        };
        let back = from_png(&bytes, &placement).expect("decodes");
        assert_eq!((back.width(), back.height()), (3, 2));
        for (a, b) in map.values().iter().zip(back.values()) {
            assert!((a - b).abs() <= 0.5 / 255.0 + 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn frame_flips_y_and_scales() {
        let frame = SvgFrame::new(Bounds2::new([0.0, 0.0], [10.0, 5.0]), 20.0).expect("valid");
        assert_eq!(frame.size(), [200.0, 100.0]);
        assert_eq!(frame.to_svg([0.0, 5.0]), [0.0, 0.0]);
        assert_eq!(frame.to_svg([10.0, 0.0]), [200.0, 100.0]);
        assert_eq!(frame.length(0.5), 10.0);
        assert!(SvgFrame::new(Bounds2::new([0.0, 0.0], [10.0, 5.0]), 0.0).is_err());
        assert!(SvgFrame::new(Bounds2::new([0.0, 0.0], [0.0, 5.0]), 1.0).is_err());
    }

    #[test]
    fn svg_places_the_image_at_the_map_bounds() {
        let map = sample_map();
        let frame = SvgFrame::new(Bounds2::new([-2.0, 1.0], [2.0, 4.0]), 10.0).expect("valid");
        let image = svg_image(&map, &frame).expect("renders");
        // Map spans x [-1, 0.5], y [2, 3]: top-left at (10, 10), 15 × 10 units.
        assert!(
            image.starts_with(r#"<image x="10" y="10" width="15" height="10""#),
            "{image}"
        );
        assert!(image.contains("data:image/png;base64,iVBORw0KGgo"));
        let document = to_svg(&map, &frame).expect("renders");
        assert!(document.starts_with("<svg "));
        assert!(document.contains(r#"viewBox="0 0 40 30""#));
    }

    #[test]
    fn base64_matches_rfc_vectors() {
        for (input, expected) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            let mut out = String::new();
            base64_into(input.as_bytes(), &mut out);
            assert_eq!(out, expected);
        }
    }
}
