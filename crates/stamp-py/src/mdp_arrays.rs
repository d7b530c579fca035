//! Array forms of an MDP turned into action lists: transition rows `(state, action, next, p,
//! reward)`, or a CSR transition matrix (one row per state-action pair) with a reward matrix.
//! Pure Rust, so the checks are unit-tested without an interpreter.

use crate::upstream::mdp::ActionSpec;
use std::collections::{BTreeMap, HashMap};

/// `(next state, probability, reward)`.
type OutcomeRow = (usize, f64, f64);

/// A non-negative integer stored in a float column (array rows are float64).
fn index(value: f64, what: &str, row: usize) -> Result<usize, String> {
    // 2^53: every integer up to it is exact in f64.
    if value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value <= 9_007_199_254_740_992.0
    {
        Ok(value as usize)
    } else {
        Err(format!(
            "transition row {row}: {what} {value} is not a non-negative integer"
        ))
    }
}

/// Actions from rows `(state, action, next, p, reward)`. Rows of one `(state, action)` form one
/// action named by the action number; a state's actions are ordered by number, which is the
/// order greedy ties are broken in.
pub fn actions_from_rows(num_states: usize, rows: &[[f64; 5]]) -> Result<Vec<ActionSpec>, String> {
    let mut actions: BTreeMap<(usize, usize), Vec<OutcomeRow>> = BTreeMap::new();
    for (i, row) in rows.iter().enumerate() {
        let state = index(row[0], "state", i)?;
        let action = index(row[1], "action", i)?;
        let next = index(row[2], "next state", i)?;
        for (what, s) in [("state", state), ("next state", next)] {
            if s >= num_states {
                return Err(format!(
                    "transition row {i}: {what} {s} is out of range (the MDP has {num_states} states)"
                ));
            }
        }
        actions
            .entry((state, action))
            .or_default()
            .push((next, row[3], row[4]));
    }
    Ok(actions
        .into_iter()
        .map(|((state, action), outcomes)| ActionSpec {
            state,
            name: action.to_string(),
            outcomes,
        })
        .collect())
}

/// A compressed sparse row matrix as SciPy stores it.
#[derive(Debug, Clone, PartialEq)]
pub struct Csr {
    /// `(rows, columns)`.
    pub shape: (usize, usize),
    /// Row offsets into `indices` and `data`, `rows + 1` of them.
    pub indptr: Vec<i64>,
    /// Column of each stored entry.
    pub indices: Vec<i64>,
    /// Value of each stored entry.
    pub data: Vec<f64>,
}

impl Csr {
    /// Checks the structure; `name` says which matrix in messages.
    fn check(&self, name: &str) -> Result<(), String> {
        let (rows, columns) = self.shape;
        let bad = |what: String| Err(format!("{name}: {what}"));
        if self.indptr.len() != rows + 1 {
            return bad(format!(
                "indptr has {} entries for {rows} rows",
                self.indptr.len()
            ));
        }
        if self.indices.len() != self.data.len() {
            return bad("indices and data differ in length".into());
        }
        let stored = self.data.len() as i64;
        if self.indptr[0] != 0
            || self.indptr[rows] != stored
            || self.indptr.windows(2).any(|w| w[0] > w[1])
        {
            return bad(
                "indptr is not a non-decreasing list from 0 to the number of entries".into(),
            );
        }
        if let Some(&c) = self
            .indices
            .iter()
            .find(|&&c| c < 0 || c as usize >= columns)
        {
            return bad(format!("column {c} is out of range for {columns} columns"));
        }
        Ok(())
    }

    /// `(column, value)` of the entries of row `r` (after [`Csr::check`]).
    fn row(&self, r: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let (a, b) = (self.indptr[r] as usize, self.indptr[r + 1] as usize);
        self.indices[a..b]
            .iter()
            .zip(&self.data[a..b])
            .map(|(&c, &v)| (c as usize, v))
    }
}

/// Actions from a transition matrix `p` (rows: state-action pairs, columns: next states), a
/// reward matrix `r` of the same shape, and the state of each row. A row's stored entries are
/// its outcomes (an explicit 0 stays an outcome of probability 0); its reward for a next state
/// is `r`'s entry there (repeated entries add up), and `r` may store nothing where `p` does not.
/// A state's actions are its rows in order, named `"0"`, `"1"`, ….
///
/// Returns the number of states (`p`'s columns) with the actions.
pub fn actions_from_csr(
    p: &Csr,
    r: &Csr,
    row_state: &[i64],
) -> Result<(usize, Vec<ActionSpec>), String> {
    p.check("transitions")?;
    r.check("rewards")?;
    if r.shape != p.shape {
        return Err(format!(
            "rewards have shape {:?}, transitions {:?}",
            r.shape, p.shape
        ));
    }
    let (rows, num_states) = p.shape;
    if row_state.len() != rows {
        return Err(format!(
            "row_state has {} entries for {rows} transition rows",
            row_state.len()
        ));
    }
    let mut per_state: HashMap<usize, usize> = HashMap::new();
    let mut actions = Vec::with_capacity(rows);
    for (row, &state) in row_state.iter().enumerate() {
        if state < 0 || state as usize >= num_states {
            return Err(format!(
                "row_state[{row}] = {state} is out of range (the MDP has {num_states} states)"
            ));
        }
        let state = state as usize;
        let mut rewards: HashMap<usize, f64> = HashMap::new();
        for (column, value) in r.row(row) {
            *rewards.entry(column).or_insert(0.0) += value;
        }
        let outcomes: Vec<OutcomeRow> = p
            .row(row)
            .map(|(column, probability)| {
                (
                    column,
                    probability,
                    rewards.get(&column).copied().unwrap_or(0.0),
                )
            })
            .collect();
        if let Some(&column) = rewards
            .keys()
            .find(|c| !outcomes.iter().any(|o| o.0 == **c))
        {
            return Err(format!(
                "rewards: row {row} has a reward for next state {column}, which the transitions \
                 do not store"
            ));
        }
        let k = per_state.entry(state).or_insert(0);
        actions.push(ActionSpec {
            state,
            name: k.to_string(),
            outcomes,
        });
        *k += 1;
    }
    Ok((num_states, actions))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_group_into_actions_ordered_by_number() {
        let rows = [
            [0.0, 1.0, 2.0, 1.0, 5.0],
            [0.0, 0.0, 1.0, 0.5, 1.0],
            [0.0, 0.0, 2.0, 0.5, 0.0],
        ];
        let actions = actions_from_rows(3, &rows).unwrap();
        assert_eq!(actions.len(), 2);
        assert_eq!(actions[0].name, "0");
        assert_eq!(actions[0].outcomes, vec![(1, 0.5, 1.0), (2, 0.5, 0.0)]);
        assert_eq!(actions[1].name, "1");
    }

    #[test]
    fn bad_rows_name_the_row() {
        let e = actions_from_rows(3, &[[0.0, 0.5, 1.0, 1.0, 0.0]]).unwrap_err();
        assert_eq!(
            e,
            "transition row 0: action 0.5 is not a non-negative integer"
        );
        let e = actions_from_rows(3, &[[0.0, 0.0, 3.0, 1.0, 0.0]]).unwrap_err();
        assert!(e.contains("next state 3 is out of range"), "{e}");
        let e = actions_from_rows(3, &[[f64::NAN, 0.0, 1.0, 1.0, 0.0]]).unwrap_err();
        assert!(e.contains("state NaN"), "{e}");
    }

    fn csr(shape: (usize, usize), indptr: &[i64], indices: &[i64], data: &[f64]) -> Csr {
        Csr {
            shape,
            indptr: indptr.to_vec(),
            indices: indices.to_vec(),
            data: data.to_vec(),
        }
    }

    #[test]
    fn csr_rows_become_actions_with_their_rewards() {
        // Rows 0 and 1 belong to state 0, row 2 to state 1; state 2 is terminal.
        let p = csr((3, 3), &[0, 2, 3, 4], &[1, 2, 2, 2], &[0.5, 0.5, 1.0, 1.0]);
        let r = csr((3, 3), &[0, 1, 1, 2], &[1, 2], &[3.0, 4.0]);
        let (n, actions) = actions_from_csr(&p, &r, &[0, 0, 1]).unwrap();
        assert_eq!(n, 3);
        assert_eq!(actions[0].outcomes, vec![(1, 0.5, 3.0), (2, 0.5, 0.0)]);
        assert_eq!((actions[1].state, actions[1].name.as_str()), (0, "1"));
        assert_eq!((actions[2].state, actions[2].name.as_str()), (1, "0"));
        assert_eq!(actions[2].outcomes, vec![(2, 1.0, 4.0)]);
    }

    #[test]
    fn inconsistent_csr_input_is_refused() {
        let p = csr((1, 2), &[0, 1], &[1], &[1.0]);
        let stray = csr((1, 2), &[0, 1], &[0], &[1.0]);
        let e = actions_from_csr(&p, &stray, &[0]).unwrap_err();
        assert!(e.contains("do not store"), "{e}");
        let e = actions_from_csr(&p, &p, &[0, 0]).unwrap_err();
        assert!(e.contains("row_state has 2 entries"), "{e}");
        let broken = csr((1, 2), &[0, 2], &[1], &[1.0]);
        assert!(actions_from_csr(&broken, &p, &[0]).is_err());
        let wide = csr((1, 3), &[0, 0], &[], &[]);
        assert!(
            actions_from_csr(&p, &wide, &[0])
                .unwrap_err()
                .contains("shape")
        );
    }
}
