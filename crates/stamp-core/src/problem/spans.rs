//! Where things are in a problem file: lines of serde's spans, spans of keys serde reads
//! without positions, and errors that name the file, line and key.

use super::ProblemError;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// A problem file's text, for positions in messages and paths relative to it.
pub(super) struct Source<'a> {
    pub(super) path: &'a Path,
    pub(super) text: &'a str,
}

impl Source<'_> {
    /// The 1-based line of a span; 0 for the empty span that stands for "no position".
    pub(super) fn line(&self, span: Range<usize>) -> usize {
        if span == (0..0) {
            return 0;
        }
        let end = span.start.min(self.text.len());
        self.text[..end].bytes().filter(|&b| b == b'\n').count() + 1
    }

    /// The span of `key = …` in the table that `table` points into (its header for an
    /// `[[array]]` entry, the value itself for an inline table), or `table` when it is not found.
    /// For keys that serde's flattening reads without positions.
    pub(super) fn key_span(&self, table: Range<usize>, key: &str) -> Range<usize> {
        // The table runs to the end of its inline text or to the next header.
        let end = match self.text.get(table.end..) {
            Some(rest) if !rest.is_empty() => {
                let body = self.text[table.start..table.end].trim_end();
                if body.ends_with('}') {
                    table.end
                } else {
                    table.end + rest.find("\n[").unwrap_or(rest.len())
                }
            }
            _ => table.end,
        };
        let within = table.start..end;
        let Some(text) = self.text.get(within.clone()) else {
            return table;
        };
        let is_key_char = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
        for (offset, _) in text.match_indices(key) {
            let before = text[..offset].chars().next_back();
            let after = text[offset + key.len()..].trim_start();
            if before.is_none_or(|c| !is_key_char(c) && c != '"' && c != '\'')
                && after.starts_with('=')
            {
                let start = within.start + offset;
                return start..start + key.len();
            }
        }
        table
    }

    pub(super) fn invalid(
        &self,
        span: Range<usize>,
        key: &str,
        message: impl Into<String>,
    ) -> ProblemError {
        ProblemError::Invalid {
            path: self.path.display().to_string(),
            line: self.line(span),
            key: key.to_string(),
            message: message.into(),
        }
    }

    pub(super) fn resolve(&self, relative: &str) -> PathBuf {
        let p = Path::new(relative);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.path.parent().unwrap_or(Path::new(".")).join(p)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line_of_key(text: &str, table_start: &str, table_end: usize, key: &str) -> usize {
        let src = Source {
            path: Path::new("p.toml"),
            text,
        };
        let start = text.find(table_start).expect("table in text");
        src.line(src.key_span(start..start + table_end, key))
    }

    #[test]
    fn keys_of_array_tables_are_found_below_their_header_and_not_past_the_next() {
        let text = "[[v]]\nname = \"left_arm\"\nbase = 1\nleft_arm = 2\n\n[[v]]\nname = \"b\"\nright_arm = 3\n";
        // The header `[[v]]` is what the parser's span covers.
        assert_eq!(line_of_key(text, "[[v]]", 5, "left_arm"), 4);
        assert_eq!(line_of_key(text, "[[v]]", 5, "base"), 3);
        // Not in this table: the header's own line.
        assert_eq!(line_of_key(text, "[[v]]", 5, "right_arm"), 1);
    }

    #[test]
    fn keys_of_inline_tables_stay_inside_the_braces() {
        let text =
            "v = [\n  { name = \"a\", left_arm = 1 },\n  { name = \"b\",\n    base = 2 },\n]\n";
        let first = text.find('{').expect("brace");
        let close = text[first..].find('}').expect("brace") + 1;
        assert_eq!(line_of_key(text, "{ name = \"a\"", close, "left_arm"), 2);
        assert_eq!(line_of_key(text, "{ name = \"a\"", close, "base"), 2);
        let second = text.rfind("{ name").expect("second");
        let close = text[second..].find('}').expect("brace") + 1;
        assert_eq!(line_of_key(text, "{ name = \"b\"", close, "base"), 4);
    }
}
