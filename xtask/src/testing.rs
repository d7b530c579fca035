//! Test helpers shared by the unit tests (`crate::testing`) and the integration tests under
//! `tests/` (which include this file by path: a binary crate has no library to import from).
//! Compiled for tests only, so it must not use the rest of the crate.

/// The columns of a `runs.csv` (header line first) that do not depend on measured time (all but
/// `time`, `pct` and `pct_value_iteration`), line by line.
pub fn deterministic_columns(csv: &str) -> Vec<String> {
    let Some(header) = csv.lines().next() else {
        return Vec::new();
    };
    let header: Vec<&str> = header.split(',').collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| !matches!(header[i], "time" | "pct" | "pct_value_iteration"))
        .collect();
    csv.lines()
        .map(|line| {
            let fields: Vec<&str> = line.split(',').collect();
            keep.iter()
                .map(|&i| fields[i])
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect()
}
