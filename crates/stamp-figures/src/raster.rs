//! PNG from the SVG: resvg renders the written SVG with the embedded font only, so a PNG looks
//! the same on every machine and needs no system font.

use std::sync::{Arc, OnceLock};

use resvg::tiny_skia;
use resvg::usvg;

use crate::error::{FigureError, MAX_PNG_SIDE};
use crate::text::{FONT, FONT_FAMILY};

/// A font database holding the embedded font alone, loaded once.
fn fonts() -> Arc<usvg::fontdb::Database> {
    static FONTS: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    FONTS
        .get_or_init(|| {
            let mut db = usvg::fontdb::Database::new();
            db.load_font_data(FONT.to_vec());
            db.set_sans_serif_family(FONT_FAMILY);
            Arc::new(db)
        })
        .clone()
}

/// Rasterises `svg` at `scale` pixels per SVG unit into an RGBA PNG.
pub(crate) fn svg_to_png(svg: &str, scale: f64) -> Result<Vec<u8>, FigureError> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(FigureError::NotPositive {
            what: "PNG scale",
            value: scale,
        });
    }
    let options = usvg::Options {
        font_family: FONT_FAMILY.to_string(),
        fontdb: fonts(),
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(svg, &options).map_err(|e| FigureError::Svg(e.to_string()))?;
    let size = tree.size();
    let (width, height) = (
        (f64::from(size.width()) * scale).ceil(),
        (f64::from(size.height()) * scale).ceil(),
    );
    let side = 1.0..=f64::from(MAX_PNG_SIDE);
    if !(side.contains(&width) && side.contains(&height)) {
        return Err(FigureError::PngSize { width, height });
    }
    let mut pixmap = tiny_skia::Pixmap::new(width as u32, height as u32)
        .ok_or(FigureError::PngSize { width, height })?;
    pixmap.fill(tiny_skia::Color::WHITE);
    let s = scale as f32;
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(s, s),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| FigureError::PngEncode(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE: &str = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"20\" height=\"10\">\
        <rect x=\"10\" y=\"0\" width=\"10\" height=\"10\" fill=\"#000000\"/>\
        <text x=\"1\" y=\"8\" font-size=\"8\" font-family=\"DejaVu Sans\">A</text></svg>";

    #[test]
    fn png_has_the_scaled_size_and_the_drawing() {
        let png = svg_to_png(SQUARE, 2.0).unwrap();
        let image = tiny_skia::Pixmap::decode_png(&png).unwrap();
        assert_eq!((image.width(), image.height()), (40, 20));
        let pixel = |x: u32, y: u32| image.pixel(x, y).unwrap();
        assert_eq!(pixel(30, 10).red(), 0, "inside the black square");
        // The glyph "A" lies in the left half: some pixel there is dark.
        let dark = (0..20)
            .flat_map(|x| (0..20).map(move |y| (x, y)))
            .any(|(x, y)| pixel(x, y).red() < 128);
        assert!(dark, "the text was drawn with the embedded font");
    }

    #[test]
    fn bad_scales_and_sizes_are_errors() {
        assert!(matches!(
            svg_to_png(SQUARE, 0.0),
            Err(FigureError::NotPositive { .. })
        ));
        assert!(matches!(
            svg_to_png(SQUARE, 1e4),
            Err(FigureError::PngSize { .. })
        ));
        assert!(matches!(svg_to_png("<svg", 1.0), Err(FigureError::Svg(_))));
    }
}
