//! Rows whose next states are all terminal, kept apart from the rest for exact passes.
//!
//! A terminal state's value is 0 in every solve, so a row that leads only to terminal states
//! has Q = r + γ·0 whatever the other values are: its Q changes only when the row itself does.
//! Which rows those are depends on the rows' next states, fixed when the MDP is built; their
//! rewards and enabled flags change in place, so each state's best such row is kept current
//! as its rows change. A backward-induction pass then reads per state that one cached best and
//! its other ("open") rows alone: on a task graph's MDP, where most options lead only to
//! `Fail`, that is about one row in five.

use faer::sparse::SparseRowMat;

/// No enabled terminal row: the marker in [`RowSplit::terminal_best`].
pub(crate) const NO_ROW: usize = usize::MAX;

/// Per state, its open rows and the best of its enabled terminal rows.
#[derive(Clone, Debug, Default)]
pub(crate) struct RowSplit {
    /// Per state, where its open rows start in `open_rows` (one past the end for the last).
    open_ptr: Vec<usize>,
    /// The rows that may lead to a non-terminal state, by state, ascending.
    open_rows: Vec<usize>,
    /// Per row, whether it leads only to terminal states.
    terminal_row: Vec<bool>,
    /// Per state, the Q of its best enabled terminal row and that row's index within the state
    /// (first on ties), or [`NO_ROW`].
    terminal_best: Vec<(f64, usize)>,
}

impl RowSplit {
    /// Splits every state's rows and finds each state's best terminal row.
    pub(crate) fn new(
        transitions: &SparseRowMat<usize, f64>,
        state_rows: &[usize],
        terminal: &[bool],
        expected_rewards: &[f64],
        enabled: &[bool],
    ) -> Self {
        let symbolic = transitions.symbolic();
        let terminal_row: Vec<bool> = (0..symbolic.nrows())
            .map(|row| {
                symbolic.col_idx()[symbolic.row_range(row)]
                    .iter()
                    .all(|&to| terminal[to])
            })
            .collect();
        let state_count = state_rows.len() - 1;
        let mut open_ptr = Vec::with_capacity(state_count + 1);
        let mut open_rows = Vec::new();
        open_ptr.push(0);
        for state in 0..state_count {
            open_rows
                .extend((state_rows[state]..state_rows[state + 1]).filter(|&r| !terminal_row[r]));
            open_ptr.push(open_rows.len());
        }
        let mut split = Self {
            open_ptr,
            open_rows,
            terminal_row,
            terminal_best: vec![(0.0, NO_ROW); state_count],
        };
        for state in 0..state_count {
            split.refresh(state, state_rows, expected_rewards, enabled);
        }
        split
    }

    /// Recomputes `state`'s best terminal row after one of its rows changed.
    pub(crate) fn refresh(
        &mut self,
        state: usize,
        state_rows: &[usize],
        expected_rewards: &[f64],
        enabled: &[bool],
    ) {
        let first = state_rows[state];
        let mut best = (0.0, NO_ROW);
        for row in first..state_rows[state + 1] {
            if self.terminal_row[row] && enabled[row] {
                // Exactly the Q a full row computes: r + γ·(Σ p·0), whose sum is +0.
                let q = expected_rewards[row] + 0.0;
                if best.1 == NO_ROW || q > best.0 {
                    best = (q, row - first);
                }
            }
        }
        self.terminal_best[state] = best;
    }

    /// `state`'s open rows, ascending.
    #[inline(always)]
    pub(crate) fn open_rows(&self, state: usize) -> &[usize] {
        &self.open_rows[self.open_ptr[state]..self.open_ptr[state + 1]]
    }

    /// `state`'s best enabled terminal row: its Q and its index within the state, or [`NO_ROW`].
    #[inline(always)]
    pub(crate) fn terminal_best(&self, state: usize) -> (f64, usize) {
        self.terminal_best[state]
    }
}
