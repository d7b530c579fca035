//! `runs.csv`: one line per finished run, written by a sweep and read back by merge.
//!
//! Numbers are written with Rust's shortest round-trip formatting, so reading a file back gives
//! the very same `f64`s, and a merge of shards computes exactly what the unsharded sweep did.

use stamp_core::{RunReport, SelectorKind};

use super::shard::JobKey;
use crate::outputs::csv_field;
use crate::outputs::optional;

/// The columns of `runs.csv`, in order.
pub const HEADER: &str = "problem,selector,run,seed,solved,prob,length,time,slices,pct,mem,edges_tried,plans_found,selections,fallback";

/// One finished run (a run that ended in an error has no row).
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// Problem name.
    pub problem: String,
    /// Selector.
    pub selector: SelectorKind,
    /// Run number, from 0.
    pub run: u32,
    /// Seed used.
    pub seed: u64,
    /// Whether a solution was found within MaxT.
    pub solved: bool,
    /// The solution's probability of feasibility (`None` when unsolved).
    pub prob: Option<f64>,
    /// The solution's length (`None` when unsolved).
    pub length: Option<f64>,
    /// Motion-planning time, s.
    pub time: f64,
    /// Motion-planning slices.
    pub slices: u64,
    /// Time in SelectPossibleTaskPath, ms.
    pub pct: f64,
    /// Exploration memory, MB.
    pub mem: f64,
    /// Distinct TMM edges tried.
    pub edges_tried: u64,
    /// Motion plans found.
    pub plans_found: u64,
    /// Task-path selections.
    pub selections: u64,
    /// Whether the solution is the run's fallback (the best complete chain at MaxT), not an
    /// accepted proposal.
    pub fallback: bool,
}

impl RunRow {
    /// The row of a finished run; prob and length count only with a solution.
    pub fn from_report(problem: &str, run: u32, seed: u64, report: &RunReport) -> RunRow {
        let m = &report.metrics;
        let solved = report.solution.is_some();
        RunRow {
            problem: problem.to_string(),
            selector: report.selector,
            run,
            seed,
            solved,
            prob: m.prob.filter(|_| solved),
            length: m.length.filter(|_| solved),
            time: m.time,
            slices: m.slices,
            pct: m.pct,
            mem: m.mem,
            edges_tried: m.edges_tried,
            plans_found: m.plans_found,
            selections: m.selections,
            fallback: m.fallback && solved,
        }
    }

    /// The run's place in the sweep's work list.
    pub fn job(&self) -> JobKey<'_> {
        JobKey {
            problem: &self.problem,
            selector: self.selector,
            run: self.run,
        }
    }
}

/// The whole file: the header, then one line per row in the given order.
pub fn to_csv(rows: &[RunRow]) -> String {
    let mut out = String::from(HEADER);
    out.push('\n');
    for r in rows {
        out.push_str(&to_line(r));
        out.push('\n');
    }
    out
}

/// One row as a line of the file, without its line break.
pub fn to_line(r: &RunRow) -> String {
    format!(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
        csv_field(&r.problem),
        r.selector.name(),
        r.run,
        r.seed,
        r.solved,
        optional(r.prob),
        optional(r.length),
        r.time,
        r.slices,
        r.pct,
        r.mem,
        r.edges_tried,
        r.plans_found,
        r.selections,
        r.fallback,
    )
}

/// Splits one CSV line into fields, undoing RFC 4180 quoting.
fn split_fields(line: &str) -> Result<Vec<String>, String> {
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (false, ',') => fields.push(std::mem::take(&mut field)),
            (false, '"') if field.is_empty() => quoted = true,
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                field.push('"');
            }
            (true, '"') => {
                quoted = false;
                if chars.peek().is_some_and(|&next| next != ',') {
                    return Err("text after a closing quote".into());
                }
            }
            (_, c) => field.push(c),
        }
    }
    if quoted {
        return Err("unterminated quote".into());
    }
    fields.push(field);
    Ok(fields)
}

fn number<T: std::str::FromStr>(text: &str, column: &str) -> Result<T, String> {
    text.parse()
        .map_err(|_| format!("{column} {text:?} is not a valid number"))
}

fn finite(text: &str, column: &str) -> Result<f64, String> {
    let value: f64 = number(text, column)?;
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(format!("{column} {text:?} must be a finite number ≥ 0"))
    }
}

fn optional_finite(text: &str, column: &str) -> Result<Option<f64>, String> {
    if text.is_empty() {
        Ok(None)
    } else {
        finite(text, column).map(Some)
    }
}

/// One data line as a row, checked for consistency (a solved run has prob and length).
pub fn parse_row(line: &str) -> Result<RunRow, String> {
    let f = split_fields(line)?;
    let columns = HEADER.split(',').count();
    if f.len() != columns {
        return Err(format!("{} fields, expected {columns}", f.len()));
    }
    let selector =
        SelectorKind::from_name(&f[1]).ok_or_else(|| format!("unknown selector {:?}", f[1]))?;
    let solved = match f[4].as_str() {
        "true" => true,
        "false" => false,
        other => return Err(format!("solved {other:?} must be true or false")),
    };
    let row = RunRow {
        problem: f[0].clone(),
        selector,
        run: number(&f[2], "run")?,
        seed: number(&f[3], "seed")?,
        solved,
        prob: optional_finite(&f[5], "prob")?,
        length: optional_finite(&f[6], "length")?,
        time: finite(&f[7], "time")?,
        slices: number(&f[8], "slices")?,
        pct: finite(&f[9], "pct")?,
        mem: finite(&f[10], "mem")?,
        edges_tried: number(&f[11], "edges_tried")?,
        plans_found: number(&f[12], "plans_found")?,
        selections: number(&f[13], "selections")?,
        fallback: match f[14].as_str() {
            "true" => true,
            "false" => false,
            other => return Err(format!("fallback {other:?} must be true or false")),
        },
    };
    if row.solved != row.prob.is_some() || row.solved != row.length.is_some() {
        return Err("prob and length must be given exactly when solved is true".into());
    }
    if row.prob.is_some_and(|p| p > 1.0) {
        return Err("prob must be at most 1".into());
    }
    Ok(row)
}

/// Reads a `runs.csv`; errors say `FILE:LINE: what`.
pub fn parse_csv(text: &str, file: &str) -> Result<Vec<RunRow>, String> {
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, header)) if header == HEADER => {}
        _ => return Err(format!("{file}:1: the header must be {HEADER}")),
    }
    lines
        .filter(|(_, line)| !line.is_empty())
        .map(|(i, line)| parse_row(line).map_err(|e| format!("{file}:{}: {e}", i + 1)))
        .collect()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A synthetic row: `solution` is (prob, length), or `None` for an unsolved run.
    pub(crate) fn row(
        problem: &str,
        selector: SelectorKind,
        run: u32,
        solution: Option<(f64, f64)>,
    ) -> RunRow {
        RunRow {
            problem: problem.to_string(),
            selector,
            run,
            seed: u64::from(run) + 1,
            solved: solution.is_some(),
            prob: solution.map(|s| s.0),
            length: solution.map(|s| s.1),
            time: 0.001 * f64::from(run + 1),
            slices: 4 + u64::from(run),
            pct: 0.05,
            mem: 0.002,
            edges_tried: 7,
            plans_found: 3,
            selections: 5,
            fallback: false,
        }
    }

    #[test]
    fn csv_round_trips_exactly() {
        let rows = vec![
            row(
                "office,1 \"big\"",
                SelectorKind::Mdp,
                0,
                Some((0.1 + 0.2, 37.051)),
            ),
            row("motivating", SelectorKind::Dijkstra, 2, None),
            row(
                "m",
                SelectorKind::MdpLookahead,
                1,
                Some((1.0 / 3.0, 1e-300)),
            ),
        ];
        let text = to_csv(&rows);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], HEADER);
        assert!(
            lines[1]
                .starts_with("\"office,1 \"\"big\"\"\",mdp,0,1,true,0.30000000000000004,37.051,")
        );
        assert_eq!(
            lines[2],
            "motivating,dijkstra,2,3,false,,,0.003,6,0.05,0.002,7,3,5,false"
        );
        assert_eq!(parse_csv(&text, "runs.csv").unwrap(), rows);
    }

    #[test]
    fn bad_lines_are_named_by_file_and_line() {
        let good = to_csv(&[row("a", SelectorKind::Mdp, 0, Some((0.5, 1.0)))]);
        let cases = [
            ("nope\n", "runs.csv:1: the header"),
            (
                &*good.replace(",mdp,", ",astar,"),
                "runs.csv:2: unknown selector",
            ),
            (
                &*good.replace(",true,", ",false,"),
                "runs.csv:2: prob and length",
            ),
            (
                &*good.replace(",0.5,", ",1.5,"),
                "runs.csv:2: prob must be at most 1",
            ),
            (
                &*good.replace(",0.5,", ",NaN,"),
                "runs.csv:2: prob \"NaN\" must be",
            ),
            (
                &*format!("{good}a,mdp,1\n"),
                "runs.csv:3: 3 fields, expected 15",
            ),
            (
                &*format!("{good}\"a,mdp\n"),
                "runs.csv:3: unterminated quote",
            ),
        ];
        for (text, expected) in cases {
            let err = parse_csv(text, "runs.csv").unwrap_err();
            assert!(err.starts_with(expected), "{err}");
        }
    }
}
