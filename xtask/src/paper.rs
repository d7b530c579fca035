//! The published results: Tables I–IV of Şucan & Kavraki, "Accounting for Uncertainty in
//! Simultaneous Task and Motion Planning Using Task Motion Multigraphs", ICRA 2012. These are
//! the paper's numbers, transcribed as printed (means over 30 runs), shown beside ours.

use stamp_core::SelectorKind;

/// One row of the paper's tables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperRow {
    /// Our name of the environment.
    pub env: &'static str,
    /// Δt in seconds.
    pub dt: f64,
    /// Dij. or MDP.
    pub selector: SelectorKind,
    /// Motion-planning time, s.
    pub time: f64,
    /// Exploration memory, MB.
    pub mem: f64,
    /// Time in SelectPossibleTaskPath, ms.
    pub pct: f64,
    /// Solution length.
    pub length: f64,
    /// Probability of feasibility.
    pub prob: f64,
}

/// Which paper table (and figure) an environment reproduces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PaperTable {
    /// Our name of the environment.
    pub env: &'static str,
    /// The table's roman numeral.
    pub table: &'static str,
    /// The paper's figure of the environment.
    pub figure: u8,
    /// The paper's caption subject.
    pub caption: &'static str,
}

/// The four paper environments, in the paper's order.
pub const TABLES: [PaperTable; 4] = [
    PaperTable {
        env: "motivating",
        table: "I",
        figure: 2,
        caption: "the motivating example",
    },
    PaperTable {
        env: "office1",
        table: "II",
        figure: 3,
        caption: "the \"Office1\" problem",
    },
    PaperTable {
        env: "office1-star",
        table: "III",
        figure: 4,
        caption: "the \"Office1*\" problem",
    },
    PaperTable {
        env: "office2",
        table: "IV",
        figure: 5,
        caption: "the \"Office2\" problem",
    },
];

/// The environments run when none is named.
pub const DEFAULT_ENVS: [&str; 4] = ["motivating", "office1", "office1-star", "office2"];

const fn row(env: &'static str, dt: f64, selector: SelectorKind, v: [f64; 5]) -> PaperRow {
    PaperRow {
        env,
        dt,
        selector,
        time: v[0],
        mem: v[1],
        pct: v[2],
        length: v[3],
        prob: v[4],
    }
}

use SelectorKind::{Dijkstra as D, Mdp as M};

/// Tables I–IV: time (s), mem (MB), pct (ms), length, prob.
pub const PAPER_ROWS: [PaperRow; 32] = [
    // Table I, motivating example (Fig. 2).
    row("motivating", 0.1, D, [0.04, 0.00, 0.2, 12.66, 0.07]),
    row("motivating", 0.1, M, [0.10, 0.01, 77.2, 13.35, 0.58]),
    row("motivating", 0.5, D, [0.04, 0.00, 0.2, 12.52, 0.07]),
    row("motivating", 0.5, M, [0.10, 0.01, 84.5, 13.38, 0.57]),
    row("motivating", 1.0, D, [0.04, 0.00, 0.2, 12.53, 0.07]),
    row("motivating", 1.0, M, [0.10, 0.01, 81.0, 13.37, 0.56]),
    row("motivating", 2.0, D, [0.04, 0.00, 0.2, 12.72, 0.07]),
    row("motivating", 2.0, M, [0.11, 0.01, 62.9, 13.43, 0.56]),
    // Table II, Office1 (Fig. 3).
    row("office1", 0.1, D, [0.47, 0.04, 1.6, 51.36, 0.38]),
    row("office1", 0.1, M, [0.53, 0.04, 2011.1, 56.21, 0.46]),
    row("office1", 0.5, D, [0.47, 0.04, 2.0, 49.25, 0.34]),
    row("office1", 0.5, M, [0.55, 0.04, 2007.4, 56.18, 0.46]),
    row("office1", 1.0, D, [0.51, 0.04, 1.7, 47.72, 0.31]),
    row("office1", 1.0, M, [0.54, 0.04, 2022.7, 57.28, 0.47]),
    row("office1", 2.0, D, [0.49, 0.04, 1.8, 46.99, 0.32]),
    row("office1", 2.0, M, [0.55, 0.04, 2080.9, 55.20, 0.45]),
    // Table III, Office1* (Fig. 4).
    row("office1-star", 0.1, D, [0.46, 0.04, 2.0, 51.97, 0.50]),
    row("office1-star", 0.1, M, [0.58, 0.05, 1991.9, 57.99, 0.74]),
    row("office1-star", 0.5, D, [0.52, 0.04, 2.1, 49.82, 0.37]),
    row("office1-star", 0.5, M, [0.56, 0.04, 2057.8, 56.91, 0.75]),
    row("office1-star", 1.0, D, [0.53, 0.04, 1.9, 47.12, 0.26]),
    row("office1-star", 1.0, M, [0.62, 0.04, 2061.9, 58.04, 0.75]),
    row("office1-star", 2.0, D, [0.53, 0.04, 1.8, 49.50, 0.37]),
    row("office1-star", 2.0, M, [0.58, 0.04, 2083.4, 57.29, 0.74]),
    // Table IV, Office2 (Fig. 5).
    row("office2", 0.1, D, [4.88, 0.34, 1.9, 62.15, 0.39]),
    row("office2", 0.1, M, [7.72, 0.51, 1448.0, 79.50, 0.40]),
    row("office2", 0.5, D, [4.06, 0.27, 1.0, 50.92, 0.42]),
    row("office2", 0.5, M, [7.00, 0.46, 911.8, 71.62, 0.39]),
    row("office2", 1.0, D, [4.75, 0.32, 0.9, 52.83, 0.43]),
    row("office2", 1.0, M, [7.01, 0.44, 931.3, 59.32, 0.44]),
    row("office2", 2.0, D, [5.78, 0.37, 1.2, 56.69, 0.42]),
    row("office2", 2.0, M, [7.25, 0.45, 912.2, 61.16, 0.43]),
];

/// The paper's row for (env, Δt, selector), if it published one.
pub fn paper_row(env: &str, dt: f64, selector: SelectorKind) -> Option<&'static PaperRow> {
    PAPER_ROWS
        .iter()
        .find(|r| r.env == env && (r.dt - dt).abs() < 1e-9 && r.selector == selector)
}

/// The paper table an environment reproduces, if any.
pub fn paper_table(env: &str) -> Option<&'static PaperTable> {
    TABLES.iter().find(|t| t.env == env)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_table_has_both_selectors_at_the_four_slice_lengths() {
        for table in TABLES {
            for dt in [0.1, 0.5, 1.0, 2.0] {
                for selector in [D, M] {
                    assert!(
                        paper_row(table.env, dt, selector).is_some(),
                        "{} {dt} {selector}",
                        table.env
                    );
                }
            }
        }
        assert_eq!(paper_row("office1", 0.3, D), None);
        assert_eq!(
            paper_row("motivating", 0.5, SelectorKind::MdpLookahead),
            None
        );
    }

    #[test]
    fn transcription_keeps_the_papers_headline() {
        // MDP prob is far higher on the first three environments and about equal on Office2.
        for row in PAPER_ROWS.iter().filter(|r| r.selector == M) {
            let dij = paper_row(row.env, row.dt, D).unwrap();
            if row.env == "office2" {
                assert!((row.prob - dij.prob).abs() <= 0.03, "{row:?}");
            } else {
                assert!(row.prob > dij.prob + 0.05, "{row:?}");
            }
        }
        assert_eq!(paper_row("office2", 0.5, M).unwrap().pct, 911.8);
    }
}
