//! Colours: the one table of selector colours and the fixed colours of every figure.

use stamp_core::SelectorKind;

/// An opaque sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb {
    /// Red.
    pub r: u8,
    /// Green.
    pub g: u8,
    /// Blue.
    pub b: u8,
}

impl Rgb {
    /// Black: obstacles, frames, text.
    pub const BLACK: Rgb = Rgb::new(0, 0, 0);
    /// White: the background.
    pub const WHITE: Rgb = Rgb::new(255, 255, 255);
    /// The outline colour of task regions.
    pub const REGION: Rgb = Rgb::new(0x00, 0x8a, 0x9a);

    /// A colour from its components.
    pub const fn new(r: u8, g: u8, b: u8) -> Rgb {
        Rgb { r, g, b }
    }

    /// `#rrggbb`.
    pub fn to_hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.r, self.g, self.b)
    }
}

/// The colour that stands for `selector` in every figure and chart of the workspace: its entry
/// in stamp-core's selector registry, the one place a selector's colour is written down.
pub fn colour(selector: SelectorKind) -> Rgb {
    let [r, g, b] = selector.colour();
    Rgb::new(r, g, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_is_lower_case_with_two_digits_per_channel() {
        assert_eq!(Rgb::new(0, 0x8a, 255).to_hex(), "#008aff");
    }

    #[test]
    fn every_selector_has_its_own_colour_distinct_from_the_fixed_ones() {
        let mut seen = vec![Rgb::BLACK, Rgb::WHITE, Rgb::REGION];
        for selector in SelectorKind::ALL {
            let c = colour(selector);
            assert!(!seen.contains(&c), "{selector} shares {}", c.to_hex());
            seen.push(c);
        }
    }
}
