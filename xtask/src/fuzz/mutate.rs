//! Mutations of the loaders' inputs: byte-level damage for every format, text-level edits
//! (numbers made extreme, lines duplicated or deleted, deep nesting, very long strings, blocks
//! repeated) for the text formats, structured edits of the parsed TOML or JSON document (keys
//! deleted, array entries duplicated, values of another type), and PNG images that are valid but
//! extreme, or whose header lies about their size.
//!
//! Every mutation draws only from the [`Rng`] it is given, so a case is repeated exactly from
//! its seed.

use rand::{Rng as _, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The format of a fuzzed input, which decides the mutations that make sense for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum InputFormat {
    /// A problem file.
    Toml,
    /// An MDP file.
    Json,
    /// URDF or SRDF.
    Xml,
    /// A PNG feasibility map.
    Png,
}

/// The random source of one case.
pub type Rng = ChaCha8Rng;

/// The random source of case `case` of a fuzz run seeded with `seed`: a stream of its own, so
/// cases are independent of the order they run in.
pub fn case_rng(seed: u64, case: u64) -> Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(case);
    rng
}

/// Numbers that loaders must refuse or survive: NaN, infinities, the largest and smallest
/// doubles, negative zero, integers past every width, negative counts.
const EXTREMES: &[&str] = &[
    "nan",
    "NaN",
    "inf",
    "-inf",
    "+inf",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e999",
    "5e-324",
    "-0",
    "-0.0",
    "0",
    "0.0",
    "-1",
    "1e-12",
    "4294967296",
    "18446744073709551615",
    "18446744073709551616",
    "9223372036854775807",
    "-9223372036854775808",
    "1000000000",
    "99999999999999999999999999",
];

/// Huge counts for numbers that size something (resolutions, counts, iterations).
const HUGE: &[&str] = &["1000000000", "4294967295", "9007199254740993", "1e15"];

/// One mutation applied to `input` (text formats also get byte-level mutations, PNG also gets
/// its own); `rounds` mutations are stacked.
pub fn mutate(format: InputFormat, input: &[u8], rng: &mut Rng) -> Vec<u8> {
    let rounds = 1 + usize::from(rng.random_bool(0.3)) + usize::from(rng.random_bool(0.1));
    let mut bytes = input.to_vec();
    for _ in 0..rounds {
        bytes =
            match (format, rng.random_range(0..10u32)) {
                (InputFormat::Png, 0..=4) => png_mutation(&bytes, rng),
                (_, 0..=2) => byte_mutation(&bytes, rng),
                (InputFormat::Toml, 3..=5) => structured_toml(&bytes, rng)
                    .unwrap_or_else(|| text_mutation(format, &bytes, rng)),
                (InputFormat::Json, 3..=5) => structured_json(&bytes, rng)
                    .unwrap_or_else(|| text_mutation(format, &bytes, rng)),
                (InputFormat::Png, _) => byte_mutation(&bytes, rng),
                _ => text_mutation(format, &bytes, rng),
            };
    }
    bytes
}

fn pick<'a>(items: &[&'a str], rng: &mut Rng) -> &'a str {
    items[rng.random_range(0..items.len())]
}

/// Bit flips, truncation, deleted, duplicated or random ranges.
pub fn byte_mutation(bytes: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut out = bytes.to_vec();
    if out.is_empty() {
        return vec![rng.random()];
    }
    let at = rng.random_range(0..out.len());
    match rng.random_range(0..6u32) {
        0 => {
            for _ in 0..rng.random_range(1..=8) {
                let i = rng.random_range(0..out.len());
                out[i] ^= 1 << rng.random_range(0..8);
            }
        }
        1 => out.truncate(at),
        2 => {
            let end = (at + rng.random_range(1..=64)).min(out.len());
            out.drain(at..end);
        }
        3 => {
            let end = (at + rng.random_range(1..=256)).min(out.len());
            let copy = out[at..end].to_vec();
            out.splice(at..at, copy);
        }
        4 => {
            let junk: Vec<u8> = (0..rng.random_range(1..=16))
                .map(|_| rng.random())
                .collect();
            out.splice(at..at, junk);
        }
        _ => {
            out[at] = pick(
                &[
                    "\0", "\"", "'", "[", "]", "{", "}", "<", ">", "=", "\n", "\u{ff}",
                ],
                rng,
            )
            .as_bytes()[0]
        }
    }
    out
}

/// Byte ranges of the number tokens of a text: a sign, digits, a point, an exponent.
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts = bytes[i].is_ascii_digit()
            && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_'));
        if !starts {
            i += 1;
            continue;
        }
        let start = if i > 0 && bytes[i - 1] == b'-' {
            i - 1
        } else {
            i
        };
        let mut end = i;
        while end < bytes.len()
            && (bytes[end].is_ascii_digit()
                || matches!(bytes[end], b'.' | b'e' | b'E')
                || (matches!(bytes[end], b'-' | b'+') && matches!(bytes[end - 1], b'e' | b'E')))
        {
            end += 1;
        }
        spans.push((start, end));
        i = end;
    }
    spans
}

/// Byte ranges of the contents of the double-quoted strings of a text (one line each).
fn string_spans(text: &str) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut open = None;
    for (i, c) in text.char_indices() {
        match (c, open) {
            ('"', None) => open = Some(i + 1),
            ('"', Some(start)) => {
                spans.push((start, i));
                open = None;
            }
            ('\n', Some(_)) => open = None,
            _ => {}
        }
    }
    spans
}

fn replace_span(text: &str, (start, end): (usize, usize), with: &str) -> String {
    format!("{}{with}{}", &text[..start], &text[end..])
}

/// Line-level and token-level edits of a text file.
pub fn text_mutation(format: InputFormat, bytes: &[u8], rng: &mut Rng) -> Vec<u8> {
    let Ok(text) = std::str::from_utf8(bytes) else {
        return byte_mutation(bytes, rng);
    };
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    if lines.is_empty() {
        return byte_mutation(bytes, rng);
    }
    let line = rng.random_range(0..lines.len());
    let out = match rng.random_range(0..8u32) {
        0 | 1 => {
            let spans = number_spans(text);
            if spans.is_empty() {
                return byte_mutation(bytes, rng);
            }
            let span = spans[rng.random_range(0..spans.len())];
            let with = if rng.random_bool(0.8) {
                pick(EXTREMES, rng)
            } else {
                pick(HUGE, rng)
            };
            replace_span(text, span, with)
        }
        2 => {
            // A duplicated line: a duplicated key, table entry or element.
            let mut out = lines.clone();
            out.insert(line, lines[line]);
            out.concat()
        }
        3 => {
            let mut out = lines.clone();
            out.remove(line);
            out.concat()
        }
        4 => {
            // A block of lines repeated many times: huge arrays of tables or elements.
            let end = (line + rng.random_range(1..=12)).min(lines.len());
            let times = *[2usize, 10, 100, 1000]
                .get(rng.random_range(0..4))
                .unwrap_or(&2);
            let mut out: Vec<&str> = lines[..end].to_vec();
            for _ in 0..times {
                out.extend_from_slice(&lines[line..end]);
            }
            out.extend_from_slice(&lines[end..]);
            out.concat()
        }
        5 => {
            let spans = string_spans(text);
            if spans.is_empty() {
                return byte_mutation(bytes, rng);
            }
            let span = spans[rng.random_range(0..spans.len())];
            let len = *[0usize, 1000, 100_000, 1_000_000]
                .get(rng.random_range(0..4))
                .unwrap_or(&0);
            let fill = pick(&["a", "/", ".", "é", "\\\\", "%", " "], rng);
            replace_span(text, span, &fill.repeat(len))
        }
        6 => deep_nesting(format, &lines, line, rng),
        _ => {
            // A line cut in half.
            let mut out = lines.clone();
            let cut = lines[line].len() / 2;
            let cut = (0..=cut)
                .rev()
                .find(|&c| lines[line].is_char_boundary(c))
                .unwrap_or(0);
            out[line] = &lines[line][..cut];
            out.concat()
        }
    };
    out.into_bytes()
}

/// A value (or element) nested thousands of levels deep, inserted at `line`.
fn deep_nesting(format: InputFormat, lines: &[&str], line: usize, rng: &mut Rng) -> String {
    let depth = *[64usize, 1000, 10_000, 100_000]
        .get(rng.random_range(0..4))
        .unwrap_or(&64);
    let nested = match format {
        InputFormat::Toml => format!("deep = {}1{}\n", "[".repeat(depth), "]".repeat(depth)),
        InputFormat::Json => format!("\"deep\": {}1{},\n", "[".repeat(depth), "]".repeat(depth)),
        _ => format!("{}{}\n", "<a>".repeat(depth), "</a>".repeat(depth)),
    };
    let mut out: Vec<&str> = lines.to_vec();
    out.insert(line, &nested);
    out.concat()
}

/// A scalar of another kind or an extreme one, for structured edits.
fn odd_toml_value(rng: &mut Rng) -> toml::Value {
    use toml::Value;
    match rng.random_range(0..9u32) {
        0 => Value::Float(f64::NAN),
        1 => Value::Float(f64::INFINITY),
        2 => Value::Float(f64::NEG_INFINITY),
        3 => Value::Float(1e308),
        4 => Value::Float(-0.0),
        5 => Value::Integer(i64::MAX),
        6 => Value::Integer(-1),
        7 => Value::String("x".repeat(rng.random_range(0..5000))),
        _ => Value::Array(Vec::new()),
    }
}

/// Every path to a value of a TOML document (table keys and array indices).
#[derive(Debug, Clone)]
enum Step {
    Key(String),
    Index(usize),
}

fn toml_paths(value: &toml::Value, prefix: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
    match value {
        toml::Value::Table(table) => {
            for (k, v) in table {
                prefix.push(Step::Key(k.clone()));
                out.push(prefix.clone());
                toml_paths(v, prefix, out);
                prefix.pop();
            }
        }
        toml::Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                prefix.push(Step::Index(i));
                out.push(prefix.clone());
                toml_paths(v, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

/// The container holding the last step of `path`.
fn toml_parent<'a>(root: &'a mut toml::Value, path: &[Step]) -> Option<&'a mut toml::Value> {
    let mut at = root;
    for step in &path[..path.len().saturating_sub(1)] {
        at = match (step, at) {
            (Step::Key(k), toml::Value::Table(t)) => t.get_mut(k)?,
            (Step::Index(i), toml::Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(at)
}

/// A key deleted, an array entry duplicated (or repeated many times), or a value replaced by
/// an extreme one or one of another type, on the parsed document; `None` when it does not parse.
fn structured_toml(bytes: &[u8], rng: &mut Rng) -> Option<Vec<u8>> {
    let text = std::str::from_utf8(bytes).ok()?;
    let mut doc: toml::Value = toml::from_str(text).ok()?;
    let mut paths = Vec::new();
    toml_paths(&doc, &mut Vec::new(), &mut paths);
    if paths.is_empty() {
        return None;
    }
    let path = paths[rng.random_range(0..paths.len())].clone();
    let action = rng.random_range(0..3u32);
    let replacement = odd_toml_value(rng);
    let copies = *[1usize, 1, 50, 2000]
        .get(rng.random_range(0..4))
        .unwrap_or(&1);
    let parent = toml_parent(&mut doc, &path)?;
    match (parent, path.last()?) {
        (toml::Value::Table(t), Step::Key(k)) => match action {
            0 => {
                t.remove(k);
            }
            _ => {
                t.insert(k.clone(), replacement);
            }
        },
        (toml::Value::Array(a), Step::Index(i)) => match action {
            0 => {
                a.remove(*i);
            }
            1 => {
                let item = a[*i].clone();
                for _ in 0..copies {
                    a.insert(*i, item.clone());
                }
            }
            _ => a[*i] = replacement,
        },
        _ => return None,
    }
    toml::to_string(&doc).ok().map(String::into_bytes)
}

/// The JSON counterpart of [`structured_toml`] (JSON has no NaN: extremes are finite or
/// overflowing literals written as text by [`text_mutation`]).
fn structured_json(bytes: &[u8], rng: &mut Rng) -> Option<Vec<u8>> {
    use serde_json::Value;
    let mut doc: Value = serde_json::from_slice(bytes).ok()?;
    let mut pointers = Vec::new();
    json_pointers(&doc, String::new(), &mut pointers);
    if pointers.is_empty() {
        return None;
    }
    let pointer = pointers[rng.random_range(0..pointers.len())].clone();
    let (parent, last) = pointer.rsplit_once('/')?;
    let replacement = match rng.random_range(0..7u32) {
        0 => Value::from(1e308),
        1 => Value::from(-0.0),
        2 => Value::from(u64::MAX),
        3 => Value::from(-1),
        4 => Value::Null,
        5 => Value::String("x".repeat(rng.random_range(0..5000))),
        _ => Value::Array(Vec::new()),
    };
    let action = rng.random_range(0..3u32);
    let copies = *[1usize, 50, 2000].get(rng.random_range(0..3)).unwrap_or(&1);
    match doc.pointer_mut(parent)? {
        Value::Object(map) => {
            if action == 0 {
                map.remove(last);
            } else {
                map.insert(last.to_string(), replacement);
            }
        }
        Value::Array(items) => {
            let i: usize = last.parse().ok()?;
            match action {
                0 => {
                    items.remove(i);
                }
                1 => {
                    let item = items[i].clone();
                    for _ in 0..copies {
                        items.insert(i, item.clone());
                    }
                }
                _ => items[i] = replacement,
            }
        }
        _ => return None,
    }
    serde_json::to_vec(&doc).ok()
}

fn json_pointers(value: &serde_json::Value, prefix: String, out: &mut Vec<String>) {
    match value {
        serde_json::Value::Object(map) => {
            for (k, v) in map {
                let p = format!("{prefix}/{}", k.replace('~', "~0").replace('/', "~1"));
                out.push(p.clone());
                json_pointers(v, p, out);
            }
        }
        serde_json::Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                let p = format!("{prefix}/{i}");
                out.push(p.clone());
                json_pointers(v, p, out);
            }
        }
        _ => {}
    }
}

/// CRC-32 (IEEE) of PNG chunks, so a forged header passes the decoder's check.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xffff_ffffu32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ 0xedb8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// A valid image of an odd size, depth or colour type, or the input with a header that claims
/// a huge size (and a correct CRC).
pub fn png_mutation(bytes: &[u8], rng: &mut Rng) -> Vec<u8> {
    if rng.random_bool(0.4) && bytes.len() >= 33 && bytes[12..16] == *b"IHDR" {
        let mut out = bytes.to_vec();
        let side = |rng: &mut Rng| {
            *[0u32, 1, 65_535, 100_000, 0x7fff_ffff, u32::MAX]
                .get(rng.random_range(0..6))
                .unwrap_or(&1)
        };
        let (w, h) = (side(rng), side(rng));
        out[16..20].copy_from_slice(&w.to_be_bytes());
        out[20..24].copy_from_slice(&h.to_be_bytes());
        let crc = crc32(&out[12..29]);
        out[29..33].copy_from_slice(&crc.to_be_bytes());
        return out;
    }
    let (color, depth) = match rng.random_range(0..5u32) {
        0 => (png::ColorType::Grayscale, png::BitDepth::Sixteen),
        1 => (png::ColorType::Rgba, png::BitDepth::Eight),
        2 => (png::ColorType::Rgb, png::BitDepth::Eight),
        3 => (png::ColorType::GrayscaleAlpha, png::BitDepth::Eight),
        _ => (png::ColorType::Grayscale, png::BitDepth::One),
    };
    let dims = [(1u32, 1u32), (1, 2000), (2000, 1), (3, 3), (400, 300)];
    let (w, h) = dims[rng.random_range(0..dims.len())];
    let samples = color.samples()
        * if depth == png::BitDepth::Sixteen {
            2
        } else {
            1
        };
    let row = if depth == png::BitDepth::One {
        (w as usize).div_ceil(8)
    } else {
        w as usize * samples
    };
    let mut data = vec![0u8; row * h as usize];
    rng.fill_bytes(&mut data);
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, w, h);
        encoder.set_color(color);
        encoder.set_depth(depth);
        let written = encoder
            .write_header()
            .and_then(|mut writer| writer.write_image_data(&data));
        if written.is_err() {
            return byte_mutation(bytes, rng);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_case_mutates_the_same_way() {
        let input = std::fs::read(crate::cli::workspace_root().join("fixtures/tests/minimal.toml"))
            .unwrap();
        for case in 0..50 {
            let a = mutate(InputFormat::Toml, &input, &mut case_rng(7, case));
            let b = mutate(InputFormat::Toml, &input, &mut case_rng(7, case));
            assert_eq!(a, b, "case {case}");
        }
        let differ = (0..50)
            .filter(|&case| mutate(InputFormat::Toml, &input, &mut case_rng(7, case)) != input)
            .count();
        assert!(differ >= 45, "only {differ} of 50 cases changed the input");
    }

    #[test]
    fn number_and_string_spans_find_the_tokens() {
        let text = "x = [-1.5e-3, 2]\nname = \"ab\" # r2d2\n";
        let numbers: Vec<&str> = number_spans(text)
            .iter()
            .map(|&(a, b)| &text[a..b])
            .collect();
        assert_eq!(numbers, ["-1.5e-3", "2"]);
        let strings: Vec<&str> = string_spans(text)
            .iter()
            .map(|&(a, b)| &text[a..b])
            .collect();
        assert_eq!(strings, ["ab"]);
    }

    #[test]
    fn structured_edits_keep_toml_parseable() {
        let input = std::fs::read(crate::cli::workspace_root().join("fixtures/tests/minimal.toml"))
            .unwrap();
        let mut parsed = 0;
        for case in 0..100 {
            if let Some(out) = structured_toml(&input, &mut case_rng(1, case)) {
                assert!(toml::from_str::<toml::Value>(std::str::from_utf8(&out).unwrap()).is_ok());
                parsed += 1;
            }
        }
        assert!(parsed > 90, "{parsed}");
    }

    #[test]
    fn a_forged_png_header_has_a_valid_crc() {
        // The CRC of the empty IEND chunk is a constant of the format.
        assert_eq!(crc32(b"IEND"), 0xae42_6082);
        let mut rng = case_rng(3, 0);
        let image = png_mutation(&[], &mut rng);
        let decoded = png::Decoder::new(std::io::Cursor::new(image)).read_info();
        assert!(decoded.is_ok());
    }
}
