//! Layout shared by both figures: sizes, the title and the footer's rows of legend entries.

use crate::canvas::{Anchor, Primitive};
use crate::colour::Rgb;
use crate::text::text_width;

/// Blank space around every figure, in pixels.
pub(crate) const MARGIN: f64 = 12.0;
/// Font size of labels.
pub(crate) const LABEL_SIZE: f64 = 12.0;
/// Font size of titles.
pub(crate) const TITLE_SIZE: f64 = 15.0;
/// Height of one legend or footer row.
pub(crate) const ROW_HEIGHT: f64 = 22.0;

/// The height the title takes above the drawing (none for an empty title).
pub(crate) fn title_height(title: &str) -> f64 {
    if title.is_empty() {
        0.0
    } else {
        TITLE_SIZE + 12.0
    }
}

/// The width a figure needs for its title, margins included.
pub(crate) fn title_width(title: &str) -> f64 {
    2.0 * MARGIN + text_width(title, TITLE_SIZE)
}

/// The title's text item, if there is a title.
pub(crate) fn title_item(title: &str) -> Option<Primitive> {
    (!title.is_empty()).then(|| Primitive::Text {
        at: [MARGIN, MARGIN + TITLE_SIZE / 2.0],
        text: title.to_string(),
        size: TITLE_SIZE,
        anchor: Anchor::Start,
        colour: Rgb::BLACK,
        halo: false,
    })
}

/// Gap between two entries of a row.
const ENTRY_GAP: f64 = 18.0;

/// Left-to-right placement of legend entries in rows of a fixed width.
pub(crate) struct Footer {
    left: f64,
    width: f64,
    cursor: f64,
    row_top: f64,
    row_height: f64,
    widest: f64,
}

impl Footer {
    /// Rows from `top`, starting at `left`, wrapping past `width`.
    pub fn new(left: f64, top: f64, width: f64) -> Footer {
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
    pub fn place(&mut self, w: f64, h: f64) -> [f64; 2] {
        if self.cursor > self.left && self.cursor + w > self.left + self.width {
            self.row_top += self.row_height + 4.0;
            self.cursor = self.left;
            self.row_height = 0.0;
        }
        self.row_height = self.row_height.max(h).max(ROW_HEIGHT);
        let at = [self.cursor, self.row_top + self.row_height / 2.0];
        self.cursor += w + ENTRY_GAP;
        self.widest = self.widest.max(self.cursor - ENTRY_GAP);
        at
    }

    /// The right end of the widest row.
    pub fn widest(&self) -> f64 {
        self.widest
    }

    /// The bottom of the last row.
    pub fn bottom(&self) -> f64 {
        self.row_top + self.row_height
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn footer_wraps_entries_that_do_not_fit() {
        let mut footer = Footer::new(10.0, 100.0, 200.0);
        let a = footer.place(150.0, ROW_HEIGHT);
        let b = footer.place(100.0, ROW_HEIGHT);
        assert_eq!(a, [10.0, 100.0 + ROW_HEIGHT / 2.0]);
        assert_eq!(b[0], 10.0, "the second entry starts a new row");
        assert!(b[1] > a[1]);
        assert_eq!(footer.widest(), 160.0);
        assert_eq!(footer.bottom(), 100.0 + 2.0 * ROW_HEIGHT + 4.0);
    }

    #[test]
    fn an_empty_title_takes_no_room() {
        assert_eq!(title_height(""), 0.0);
        assert!(title_item("").is_none());
        assert!(title_height("m") > 0.0 && title_width("mm") > title_width("m"));
    }
}
