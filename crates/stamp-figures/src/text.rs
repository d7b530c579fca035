//! The one font of every figure: DejaVu Sans, embedded (licence in `fonts/LICENSE-DejaVu.txt`).
//!
//! The layouts measure labels with it, the PNG shapes them with it; an SVG viewer uses its own
//! copy of DejaVu Sans or a sans-serif fallback, so widths there may differ slightly.

use skrifa::instance::{LocationRef, Size};
use skrifa::{FontRef, MetadataProvider as _};

/// The embedded font file.
pub(crate) const FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// The family name of the embedded font (DejaVu Sans), as SVG names it.
pub const FONT_FAMILY: &str = "DejaVu Sans";

/// Advance of a character the font lacks, as a fraction of the font size (DejaVu Sans's
/// average).
const FALLBACK_ADVANCE: f64 = 0.62;

/// The width of `text` set at `size` pixels in the embedded font (advances only: the layouts
/// need room, not kerning-exact extents).
pub(crate) fn text_width(text: &str, size: f64) -> f64 {
    let Ok(font) = FontRef::new(FONT) else {
        return text.chars().count() as f64 * size * FALLBACK_ADVANCE;
    };
    let charmap = font.charmap();
    let metrics = font.glyph_metrics(Size::new(size as f32), LocationRef::default());
    text.chars()
        .map(|c| {
            charmap
                .map(c)
                .and_then(|g| metrics.advance_width(g))
                .map_or(size * FALLBACK_ADVANCE, f64::from)
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_font_parses_and_covers_the_labels_used() {
        let font = FontRef::new(FONT).expect("the embedded font parses");
        let charmap = font.charmap();
        for c in "Δt = 0.5 s − MDP-LA → ROOT r0 × Fig. 2 (prob 0.07) task graph µ".chars() {
            assert!(charmap.map(c).is_some(), "no glyph for {c:?}");
        }
    }

    #[test]
    fn widths_grow_with_text_and_size_and_wide_letters_are_wider() {
        let w = text_width("MDP", 12.0);
        assert!(w > 20.0 && w < 30.0, "{w}");
        assert!((text_width("MDP", 24.0) - 2.0 * w).abs() < 1e-3);
        assert!(text_width("WWW", 12.0) > text_width("iii", 12.0));
        assert_eq!(text_width("", 12.0), 0.0);
    }
}
