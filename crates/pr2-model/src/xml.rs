//! Reading XML text with roxmltree, after a bound on element nesting.
//!
//! roxmltree builds and drops its tree recursively, so a few tens of thousands of nested elements
//! overflow the stack. A URDF or SRDF nests a handful of levels, so a streaming pre-scan
//! (quick-xml, which keeps no tree) refuses anything deeper than [`MAX_XML_DEPTH`] first.

use crate::error::ModelError;

/// The deepest element nesting read (the root element is depth 1). URDF and SRDF files nest
/// fewer than ten levels; this bound stays far below what the readers' recursion can take.
pub const MAX_XML_DEPTH: usize = 256;

/// Parses XML, refusing nesting deeper than [`MAX_XML_DEPTH`] ([`ModelError::XmlTooDeep`]) and
/// turning roxmltree's error into [`ModelError::Xml`] with its position.
pub(crate) fn parse_xml<'a>(
    text: &'a str,
    file: &str,
) -> Result<roxmltree::Document<'a>, ModelError> {
    if let Some(offset) = too_deep_at(text, MAX_XML_DEPTH) {
        return Err(ModelError::XmlTooDeep {
            file: file.to_owned(),
            line: line_at(text, offset),
            limit: MAX_XML_DEPTH,
        });
    }
    roxmltree::Document::parse(text).map_err(|err| {
        let pos = err.pos();
        ModelError::Xml {
            file: file.to_owned(),
            line: pos.row,
            column: pos.col,
            message: err.to_string(),
        }
    })
}

/// The byte offset of the first element nested deeper than `limit`, if any.
///
/// Malformed text ends the scan without a verdict: roxmltree, which is stricter than quick-xml,
/// then reports the fault, and what it reads before the fault has been scanned.
pub(crate) fn too_deep_at(text: &str, limit: usize) -> Option<usize> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    // Mismatched end tags are roxmltree's to report; the depth count needs only start and end.
    reader.config_mut().check_end_names = false;
    let mut depth = 0usize;
    loop {
        let start = reader.buffer_position();
        match reader.read_event() {
            Ok(Event::Start(_)) => {
                depth += 1;
                if depth > limit {
                    return usize::try_from(start).ok();
                }
            }
            Ok(Event::End(_)) => depth = depth.saturating_sub(1),
            Ok(Event::Eof) | Err(_) => return None,
            Ok(_) => {}
        }
    }
}

/// The 1-based line holding byte `offset` of `text`.
fn line_at(text: &str, offset: usize) -> u32 {
    Lines::new(text).line_at(offset)
}

/// Where a text's lines start, for the line numbers of many nodes: roxmltree's own
/// `text_pos_at` scans the text from its start on every call, quadratic over a file's elements.
pub(crate) struct Lines {
    /// Byte offsets of the text's newlines, ascending.
    newlines: Vec<usize>,
}

impl Lines {
    /// Indexes `text`'s newlines.
    pub fn new(text: &str) -> Self {
        let newlines = (text.as_bytes().iter().enumerate())
            .filter_map(|(i, &b)| (b == b'\n').then_some(i))
            .collect();
        Self { newlines }
    }

    /// The 1-based line holding byte `offset` (as roxmltree counts: one more than the newlines
    /// before it).
    pub fn line_at(&self, offset: usize) -> u32 {
        let before = self.newlines.partition_point(|&n| n < offset);
        u32::try_from(before + 1).unwrap_or(u32::MAX)
    }

    /// The 1-based line on which `node` starts.
    pub fn line_of(&self, node: roxmltree::Node<'_, '_>) -> u32 {
        self.line_at(node.range().start)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nested(depth: usize) -> String {
        format!(
            "<robot name=\"r\">\n{}{}</robot>",
            "<a>".repeat(depth - 1),
            "</a>".repeat(depth - 1)
        )
    }

    #[test]
    fn nesting_up_to_the_limit_is_read() {
        let text = nested(MAX_XML_DEPTH);
        assert_eq!(too_deep_at(&text, MAX_XML_DEPTH), None);
        assert!(parse_xml(&text, "t.xml").is_ok());
    }

    #[test]
    fn nesting_past_the_limit_is_refused_with_its_line() {
        let text = nested(MAX_XML_DEPTH + 1);
        let offset = too_deep_at(&text, MAX_XML_DEPTH).expect("too deep");
        assert!(text[offset..].starts_with("<a>"), "{}", &text[offset..]);
        match parse_xml(&text, "t.xml") {
            Err(ModelError::XmlTooDeep { file, line, limit }) => {
                assert_eq!((file.as_str(), line, limit), ("t.xml", 2, MAX_XML_DEPTH));
            }
            Err(other) => panic!("unexpected error {other}"),
            Ok(_) => panic!("nesting past the limit must be refused"),
        }
    }

    #[test]
    fn very_deep_nesting_is_refused_without_overflowing() {
        // Deep enough to overflow roxmltree's recursion on a main thread's stack.
        let text = nested(100_000);
        assert!(matches!(
            parse_xml(&text, "t.xml"),
            Err(ModelError::XmlTooDeep { .. })
        ));
    }

    #[test]
    fn self_closing_elements_comments_and_cdata_do_not_nest() {
        let text = format!(
            "<robot>{}<!-- <a><a><a> --><![CDATA[<a><a>]]><b attr=\"a>b\"/></robot>",
            "<link/>".repeat(1000)
        );
        assert_eq!(too_deep_at(&text, 2), None);
    }

    #[test]
    fn malformed_text_is_left_to_roxmltree() {
        let text = "<robot>\n<a></b>\n</robot";
        assert_eq!(too_deep_at(text, 2), None);
        assert!(matches!(
            parse_xml(text, "t.xml"),
            Err(ModelError::Xml { .. })
        ));
    }

    #[test]
    fn line_numbers_match_roxmltree() {
        let text = "<robot>\n<a/>\n\n  <b>\n<c/></b>\n</robot>";
        let doc = roxmltree::Document::parse(text).expect("valid XML");
        let lines = Lines::new(text);
        for node in doc.descendants() {
            let start = node.range().start;
            assert_eq!(
                lines.line_of(node),
                doc.text_pos_at(start).row,
                "node at {start}"
            );
        }
    }

    #[test]
    fn lines_count_from_one() {
        assert_eq!(line_at("a\nb\nc", 0), 1);
        assert_eq!(line_at("a\nb\nc", 2), 2);
        assert_eq!(line_at("a\nb\nc", 99), 3);
    }
}
