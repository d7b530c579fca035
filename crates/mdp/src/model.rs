//! The MDP itself: identifiers, the builder that validates and normalises, and the compressed
//! sparse storage the solvers read.

use crate::row_split::RowSplit;
use faer::sparse::{SparseRowMat, SparseRowMatRef, SymbolicSparseRowMat};
use std::collections::HashMap;
use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};

/// Source of [`Mdp`] instance ids, so a [`crate::SolverWorkspace`] knows which MDP it solved.
static NEXT_MDP_ID: AtomicU64 = AtomicU64::new(0);

fn next_mdp_id() -> u64 {
    NEXT_MDP_ID.fetch_add(1, Ordering::Relaxed)
}

/// Largest distance from 1 a row sum may have under [`Normalization::Strict`].
pub const STRICT_ROW_SUM_TOLERANCE: f64 = 1e-12;

/// A state of one [`Mdp`] (or of the [`MdpBuilder`] that made it): its index in insertion order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct StateId(usize);

impl StateId {
    pub(crate) fn new(index: usize) -> Self {
        Self(index)
    }

    /// The state's index, in the order states were added (0-based).
    pub fn index(self) -> usize {
        self.0
    }
}

/// An action of one [`Mdp`]: the state it belongs to and its index among that state's actions, in
/// the order they were added. Greedy policies break ties towards the lowest such index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ActionId {
    state: StateId,
    index_in_state: usize,
}

impl ActionId {
    pub(crate) fn new(state: StateId, index_in_state: usize) -> Self {
        Self {
            state,
            index_in_state,
        }
    }

    /// The state this action is taken in.
    pub fn state(self) -> StateId {
        self.state
    }

    /// The action's index among its state's actions (0-based, insertion order).
    pub fn index_in_state(self) -> usize {
        self.index_in_state
    }
}

/// One possible result of an action: the next state, its probability and the reward received
/// for the transition (s, a, s').
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// The next state.
    pub to: StateId,
    /// Probability (before normalisation any finite value >= 0).
    pub probability: f64,
    /// Reward of the transition; any finite value.
    pub reward: f64,
}

/// What [`MdpBuilder::build`] does with a row of probabilities that does not sum to 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Normalization {
    /// Divide the row by its sum (the paper relies on this); a zero sum is an error.
    #[default]
    Normalize,
    /// Refuse any row whose sum differs from 1 by more than [`STRICT_ROW_SUM_TOLERANCE`].
    Strict,
}

/// Why an MDP could not be built. Every variant names the state (and action, outcome) at fault.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MdpError {
    /// [`Mdp::set_outcomes`] was given next states other than the action's.
    #[error("action '{action}' of state '{state}': new outcomes must go to the same next states")]
    OutcomePattern {
        /// The state.
        state: String,
        /// The action's name.
        action: String,
    },
    /// [`Mdp::set_outcome_values`] was given a number of values other than the action's
    /// number of next states.
    #[error(
        "action '{action}' of state '{state}' has {expected} next states, but {probabilities} probabilities and {rewards} rewards were given"
    )]
    OutcomeCount {
        /// The state.
        state: String,
        /// The action's name.
        action: String,
        /// The action's number of next states.
        expected: usize,
        /// Probabilities given.
        probabilities: usize,
        /// Rewards given.
        rewards: usize,
    },
    /// The MDP has no states at all.
    #[error("the MDP has no states")]
    NoStates,
    /// Two states share a name.
    #[error("duplicate state name '{name}' (states {first} and {second})")]
    DuplicateState {
        /// The repeated name.
        name: String,
        /// Index of the first state with that name.
        first: usize,
        /// Index of the repeated one.
        second: usize,
    },
    /// A [`StateId`] that this builder did not hand out.
    #[error("unknown state index {index} (the MDP has {count} states){context}")]
    UnknownState {
        /// The offending index.
        index: usize,
        /// How many states exist.
        count: usize,
        /// Where it was used, e.g. " in outcome 2 of action 'base' of state 'ROOT'".
        context: String,
    },
    /// An action was added to a terminal (absorbing) state.
    #[error("action '{action}' on terminal state '{state}': terminal states have no actions")]
    ActionOnTerminal {
        /// The terminal state.
        state: String,
        /// The action's name.
        action: String,
    },
    /// A state has two actions with the same name.
    #[error("state '{state}' has two actions named '{action}'")]
    DuplicateAction {
        /// The state.
        state: String,
        /// The repeated action name.
        action: String,
    },
    /// A non-terminal state has no action.
    #[error("non-terminal state '{state}' (index {index}) has no actions")]
    NoActions {
        /// The state.
        state: String,
        /// Its index.
        index: usize,
    },
    /// A probability is negative, NaN or infinite.
    #[error(
        "probability {value} of outcome {outcome} of action '{action}' of state '{state}' is not a finite number >= 0"
    )]
    BadProbability {
        /// The state.
        state: String,
        /// The action.
        action: String,
        /// Index of the outcome within the action, in the order given.
        outcome: usize,
        /// The value given.
        value: f64,
    },
    /// A reward is NaN or infinite.
    #[error(
        "reward {value} of outcome {outcome} of action '{action}' of state '{state}' is not finite"
    )]
    BadReward {
        /// The state.
        state: String,
        /// The action.
        action: String,
        /// Index of the outcome within the action, in the order given.
        outcome: usize,
        /// The value given.
        value: f64,
    },
    /// The probabilities of an action sum to 0 (or it has no outcomes), so it cannot be normalised.
    #[error("the probabilities of action '{action}' of state '{state}' sum to 0")]
    ZeroSumRow {
        /// The state.
        state: String,
        /// The action.
        action: String,
    },
    /// The probabilities of an action sum to more than `f64::MAX`.
    #[error("the probabilities of action '{action}' of state '{state}' overflow when summed")]
    RowSumOverflow {
        /// The state.
        state: String,
        /// The action.
        action: String,
    },
    /// Strict mode: the probabilities of an action do not sum to 1.
    #[error(
        "the probabilities of action '{action}' of state '{state}' sum to {sum}, not 1 (strict mode allows {STRICT_ROW_SUM_TOLERANCE:e})"
    )]
    RowSumNotOne {
        /// The state.
        state: String,
        /// The action.
        action: String,
        /// The sum found.
        sum: f64,
    },
}

/// An action waiting in the builder: its state, interned name and slice of `outcomes`.
#[derive(Clone, Copy, Debug)]
struct PendingAction {
    state: usize,
    name: usize,
    outcomes: (usize, usize),
}

/// Collects states and actions, validates them as they come, and builds an [`Mdp`].
///
/// Actions may be added in any state order; each state's actions keep the order they were added
/// in, which is their [`ActionId::index_in_state`].
#[derive(Clone, Debug, Default)]
pub struct MdpBuilder {
    state_names: Vec<String>,
    state_index: HashMap<String, StateId>,
    terminal: Vec<bool>,
    actions_per_state: Vec<usize>,
    action_names: Vec<String>,
    action_name_index: HashMap<String, usize>,
    pending: Vec<PendingAction>,
    outcomes: Vec<Outcome>,
}

impl MdpBuilder {
    /// An empty builder.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty builder with room for the given numbers of states, actions and outcomes.
    pub fn with_capacity(states: usize, actions: usize, outcomes: usize) -> Self {
        Self {
            state_names: Vec::with_capacity(states),
            state_index: HashMap::with_capacity(states),
            terminal: Vec::with_capacity(states),
            actions_per_state: Vec::with_capacity(states),
            pending: Vec::with_capacity(actions),
            outcomes: Vec::with_capacity(outcomes),
            ..Self::default()
        }
    }

    /// Adds a state. Terminal states are absorbing, have value 0 and take no actions.
    pub fn add_state(
        &mut self,
        name: impl Into<String>,
        terminal: bool,
    ) -> Result<StateId, MdpError> {
        let name = name.into();
        let id = StateId(self.state_names.len());
        if let Some(&first) = self.state_index.get(&name) {
            return Err(MdpError::DuplicateState {
                name,
                first: first.0,
                second: id.0,
            });
        }
        self.state_index.insert(name.clone(), id);
        self.state_names.push(name);
        self.terminal.push(terminal);
        self.actions_per_state.push(0);
        Ok(id)
    }

    /// The state with this name, if it was added.
    pub fn state_id(&self, name: &str) -> Option<StateId> {
        self.state_index.get(name).copied()
    }

    /// How many states have been added.
    pub fn state_count(&self) -> usize {
        self.state_names.len()
    }

    /// Adds an action to a non-terminal state. Probabilities must be finite and >= 0 and rewards
    /// finite; rows are normalised (or checked) by [`MdpBuilder::build`]. Outcomes that name the
    /// same next state twice are merged: probabilities add up and the reward becomes their
    /// probability-weighted mean, which keeps the expected reward of the action.
    ///
    /// On error the builder is unchanged.
    pub fn add_action(
        &mut self,
        state: StateId,
        name: &str,
        outcomes: impl IntoIterator<Item = Outcome>,
    ) -> Result<ActionId, MdpError> {
        let count = self.state_names.len();
        if state.0 >= count {
            return Err(MdpError::UnknownState {
                index: state.0,
                count,
                context: format!(" as the state of action '{name}'"),
            });
        }
        if self.terminal[state.0] {
            return Err(MdpError::ActionOnTerminal {
                state: self.state_names[state.0].clone(),
                action: name.to_owned(),
            });
        }
        let start = self.outcomes.len();
        self.outcomes.extend(outcomes);
        if let Err(err) = self.check_outcomes(state, name, start) {
            self.outcomes.truncate(start);
            return Err(err);
        }
        let name_index = match self.action_name_index.get(name) {
            Some(&index) => index,
            None => {
                let index = self.action_names.len();
                self.action_names.push(name.to_owned());
                self.action_name_index.insert(name.to_owned(), index);
                index
            }
        };
        self.pending.push(PendingAction {
            state: state.0,
            name: name_index,
            outcomes: (start, self.outcomes.len()),
        });
        let index_in_state = self.actions_per_state[state.0];
        self.actions_per_state[state.0] += 1;
        Ok(ActionId {
            state,
            index_in_state,
        })
    }

    fn check_outcomes(&self, state: StateId, action: &str, start: usize) -> Result<(), MdpError> {
        let count = self.state_names.len();
        let state_name = || self.state_names[state.0].clone();
        for (outcome, o) in self.outcomes[start..].iter().enumerate() {
            if o.to.0 >= count {
                return Err(MdpError::UnknownState {
                    index: o.to.0,
                    count,
                    context: format!(
                        " in outcome {outcome} of action '{action}' of state '{}'",
                        self.state_names[state.0]
                    ),
                });
            }
            if !(o.probability.is_finite() && o.probability >= 0.0) {
                return Err(MdpError::BadProbability {
                    state: state_name(),
                    action: action.to_owned(),
                    outcome,
                    value: o.probability,
                });
            }
            if !o.reward.is_finite() {
                return Err(MdpError::BadReward {
                    state: state_name(),
                    action: action.to_owned(),
                    outcome,
                    value: o.reward,
                });
            }
        }
        Ok(())
    }

    /// Validates what was added and builds the MDP: every non-terminal state needs an action,
    /// action names are unique per state, and each action's probabilities are normalised or
    /// checked according to `normalization`.
    pub fn build(self, normalization: Normalization) -> Result<Mdp, MdpError> {
        self.check_states()?;
        let (state_rows, row_order) = self.rows_by_state();
        self.check_action_names(&row_order)?;
        let Rows {
            row_ptr,
            col_idx,
            probabilities,
            rewards,
            expected_rewards,
            row_action_name,
        } = self.rows(&row_order, normalization)?;
        let (state_count, row_count) = (self.state_names.len(), row_order.len());
        let symbolic =
            SymbolicSparseRowMat::new_checked(row_count, state_count, row_ptr, None, col_idx);
        let transitions = SparseRowMat::new(symbolic, probabilities);
        let terminal = self.terminal;
        let (sweep_order, cycle) = sweep_order(&transitions, &state_rows);
        let (predecessor_ptr, predecessors) = predecessor_lists(&transitions, &state_rows);
        let enabled = vec![true; row_count];
        let row_split = RowSplit::new(
            &transitions,
            &state_rows,
            &terminal,
            &expected_rewards,
            &enabled,
        );
        Ok(Mdp {
            state_names: self.state_names,
            state_index: self.state_index,
            terminal,
            state_rows,
            action_names: self.action_names,
            row_action_name,
            transitions,
            rewards,
            expected_rewards,
            sweep_position: positions(&sweep_order),
            sweep_order,
            cycle,
            enabled,
            row_split,
            predecessor_ptr,
            predecessors,
            id: next_mdp_id(),
            revision: 0,
            state_changed: vec![0; state_count],
        })
    }

    /// At least one state, and an action in every non-terminal one.
    fn check_states(&self) -> Result<(), MdpError> {
        if self.state_names.is_empty() {
            return Err(MdpError::NoStates);
        }
        for (index, (&terminal, &actions)) in self
            .terminal
            .iter()
            .zip(&self.actions_per_state)
            .enumerate()
        {
            if !terminal && actions == 0 {
                return Err(MdpError::NoActions {
                    state: self.state_names[index].clone(),
                    index,
                });
            }
        }
        Ok(())
    }

    /// Each state's first row (and one past the last), and the pending actions in row order:
    /// grouped by state by a counting sort, stable within a state.
    fn rows_by_state(&self) -> (Vec<usize>, Vec<usize>) {
        let state_count = self.state_names.len();
        let mut state_rows = Vec::with_capacity(state_count + 1);
        state_rows.push(0);
        let mut total = 0;
        for &count in &self.actions_per_state {
            total += count;
            state_rows.push(total);
        }
        let mut next_slot = state_rows[..state_count].to_vec();
        let mut row_order = vec![0; self.pending.len()];
        for (pending_index, action) in self.pending.iter().enumerate() {
            row_order[next_slot[action.state]] = pending_index;
            next_slot[action.state] += 1;
        }
        (state_rows, row_order)
    }

    /// Action names are unique per state; `last_state_with_name` marks each name's latest user,
    /// which suffices because the rows come grouped by state.
    fn check_action_names(&self, row_order: &[usize]) -> Result<(), MdpError> {
        let mut last_state_with_name = vec![usize::MAX; self.action_names.len()];
        for &pending_index in row_order {
            let action = self.pending[pending_index];
            if last_state_with_name[action.name] == action.state {
                return Err(MdpError::DuplicateAction {
                    state: self.state_names[action.state].clone(),
                    action: self.action_names[action.name].clone(),
                });
            }
            last_state_with_name[action.name] = action.state;
        }
        Ok(())
    }

    /// The rows' outcomes in compressed sparse row form, each row normalised or checked.
    fn rows(&self, row_order: &[usize], normalization: Normalization) -> Result<Rows, MdpError> {
        let (row_count, entries) = (row_order.len(), self.outcomes.len());
        let mut rows = Rows {
            row_ptr: Vec::with_capacity(row_count + 1),
            col_idx: Vec::with_capacity(entries),
            probabilities: Vec::with_capacity(entries),
            rewards: Vec::with_capacity(entries),
            expected_rewards: Vec::with_capacity(row_count),
            row_action_name: Vec::with_capacity(row_count),
        };
        rows.row_ptr.push(0);
        let mut scratch: Vec<Outcome> = Vec::new();
        for &pending_index in row_order {
            let action = self.pending[pending_index];
            let errors = RowContext {
                state: &self.state_names[action.state],
                action: &self.action_names[action.name],
            };
            scratch.clear();
            scratch.extend_from_slice(&self.outcomes[action.outcomes.0..action.outcomes.1]);
            let expected = normalise_row(&mut scratch, normalization, &errors)?;
            for o in &scratch {
                rows.col_idx.push(o.to.0);
                rows.probabilities.push(o.probability);
                rows.rewards.push(o.reward);
            }
            rows.row_ptr.push(rows.col_idx.len());
            rows.expected_rewards.push(expected);
            rows.row_action_name.push(action.name);
        }
        Ok(rows)
    }
}

/// Per state, the states with an action that may lead to it (over the whole pattern, zero
/// probabilities included, so the lists hold however the numbers change), as CSR arrays.
fn predecessor_lists(
    transitions: &SparseRowMat<usize, f64>,
    state_rows: &[usize],
) -> (Vec<usize>, Vec<usize>) {
    let state_count = state_rows.len() - 1;
    let row_ptr = transitions.symbolic().row_ptr();
    let col_idx = transitions.symbolic().col_idx();
    let edges = |s: usize| &col_idx[row_ptr[state_rows[s]]..row_ptr[state_rows[s + 1]]];
    // `last[t] == s` once s is counted as a predecessor of t: a state's rows share next states.
    let mut last = vec![usize::MAX; state_count];
    let mut ptr = vec![0; state_count + 1];
    for s in 0..state_count {
        for &t in edges(s) {
            if last[t] != s {
                last[t] = s;
                ptr[t + 1] += 1;
            }
        }
    }
    for t in 0..state_count {
        ptr[t + 1] += ptr[t];
    }
    let mut next = ptr[..state_count].to_vec();
    let mut list = vec![0; ptr[state_count]];
    last.fill(usize::MAX);
    for s in 0..state_count {
        for &t in edges(s) {
            if last[t] != s {
                last[t] = s;
                list[next[t]] = s;
                next[t] += 1;
            }
        }
    }
    (ptr, list)
}

/// An MDP's rows in compressed sparse row form, as [`MdpBuilder::build`] assembles them.
struct Rows {
    row_ptr: Vec<usize>,
    col_idx: Vec<usize>,
    probabilities: Vec<f64>,
    rewards: Vec<f64>,
    expected_rewards: Vec<f64>,
    row_action_name: Vec<usize>,
}

/// Validates one action's new probabilities and rewards with the same arithmetic, in the same
/// order, as `normalise_row`; returns the probabilities' sum and whether they are to be divided
/// by it. `names` gives the state's and the action's names for an error.
fn check_row_values(
    probabilities: &[f64],
    rewards: &[f64],
    expected: usize,
    normalization: Normalization,
    names: impl Fn() -> (String, String),
) -> Result<(f64, bool), MdpError> {
    if probabilities.len() != expected || rewards.len() != expected {
        let (state, action) = names();
        return Err(MdpError::OutcomeCount {
            state,
            action,
            expected,
            probabilities: probabilities.len(),
            rewards: rewards.len(),
        });
    }
    for (outcome, (&p, &r)) in probabilities.iter().zip(rewards).enumerate() {
        if !(p.is_finite() && p >= 0.0) {
            let (state, action) = names();
            return Err(MdpError::BadProbability {
                state,
                action,
                outcome,
                value: p,
            });
        }
        if !r.is_finite() {
            let (state, action) = names();
            return Err(MdpError::BadReward {
                state,
                action,
                outcome,
                value: r,
            });
        }
    }
    let sum: f64 = probabilities.iter().sum();
    if !sum.is_finite() {
        let (state, action) = names();
        return Err(MdpError::RowSumOverflow { state, action });
    }
    if sum == 0.0 {
        let (state, action) = names();
        return Err(MdpError::ZeroSumRow { state, action });
    }
    let divide = match normalization {
        Normalization::Strict => {
            if (sum - 1.0).abs() > STRICT_ROW_SUM_TOLERANCE {
                let (state, action) = names();
                return Err(MdpError::RowSumNotOne { state, action, sum });
            }
            false
        }
        Normalization::Normalize => sum != 1.0,
    };
    Ok((sum, divide))
}

/// Names for the errors of one row.
struct RowContext<'a> {
    state: &'a str,
    action: &'a str,
}

impl RowContext<'_> {
    fn names(&self) -> (String, String) {
        (self.state.to_owned(), self.action.to_owned())
    }
}

/// Sorts a row by next state, merges repeated next states, normalises or checks the sum, and
/// returns the row's expected reward.
fn normalise_row(
    row: &mut Vec<Outcome>,
    normalization: Normalization,
    context: &RowContext<'_>,
) -> Result<f64, MdpError> {
    row.sort_by_key(|o| o.to);
    let mut merged = 0;
    for read in 0..row.len() {
        let o = row[read];
        if merged > 0 && row[merged - 1].to == o.to {
            let kept = &mut row[merged - 1];
            let total = kept.probability + o.probability;
            if total > 0.0 {
                kept.reward = (kept.probability * kept.reward + o.probability * o.reward) / total;
            }
            kept.probability = total;
        } else {
            row[merged] = o;
            merged += 1;
        }
    }
    row.truncate(merged);

    let sum: f64 = row.iter().map(|o| o.probability).sum();
    if !sum.is_finite() {
        let (state, action) = context.names();
        return Err(MdpError::RowSumOverflow { state, action });
    }
    if sum == 0.0 {
        let (state, action) = context.names();
        return Err(MdpError::ZeroSumRow { state, action });
    }
    match normalization {
        Normalization::Strict => {
            if (sum - 1.0).abs() > STRICT_ROW_SUM_TOLERANCE {
                let (state, action) = context.names();
                return Err(MdpError::RowSumNotOne { state, action, sum });
            }
        }
        Normalization::Normalize => {
            if sum != 1.0 {
                for o in row.iter_mut() {
                    o.probability /= sum;
                }
            }
        }
    }
    Ok(row.iter().map(|o| o.probability * o.reward).sum())
}

/// Per state, its index in `order` (a permutation of the states).
fn positions(order: &[usize]) -> Vec<usize> {
    let mut position = vec![0; order.len()];
    for (i, &s) in order.iter().enumerate() {
        position[s] = i;
    }
    position
}

/// The order backward induction and Gauss–Seidel sweep states in, and the first cycle met, if
/// any: descending state index when every possible transition leads to a higher-numbered state
/// (ascending when every one leads lower), else the depth-first post-order.
///
/// Any reverse topological order gives the same values to the bit (each state is computed once,
/// from its successors' final values), but not the same speed: a depth-first post-order jumps
/// about the CSR arrays, while a monotone one reads them as one stream, which on a 100 000-state
/// MDP makes the backward-induction pass several times faster. A planner numbering its
/// states along its task graph gets the monotone order.
fn sweep_order(
    transitions: &SparseRowMat<usize, f64>,
    state_rows: &[usize],
) -> (Vec<usize>, Option<Vec<StateId>>) {
    match monotone_order(transitions, state_rows) {
        Some(order) => (order, None),
        None => depth_first_order(transitions, state_rows),
    }
}

/// Descending indices if every positive-probability transition leads to a higher index,
/// ascending if every one leads to a lower index (descending if there is none), else `None`.
fn monotone_order(
    transitions: &SparseRowMat<usize, f64>,
    state_rows: &[usize],
) -> Option<Vec<usize>> {
    let state_count = state_rows.len() - 1;
    let row_ptr = transitions.symbolic().row_ptr();
    let col_idx = transitions.symbolic().col_idx();
    let probabilities = transitions.val();
    let (mut upward, mut downward) = (true, true);
    for state in 0..state_count {
        let edges = row_ptr[state_rows[state]]..row_ptr[state_rows[state + 1]];
        for (&next, &p) in col_idx[edges.clone()].iter().zip(&probabilities[edges]) {
            if p > 0.0 {
                upward &= next > state;
                downward &= next < state;
            }
        }
        if !(upward || downward) {
            return None;
        }
    }
    Some(if upward {
        (0..state_count).rev().collect()
    } else {
        (0..state_count).collect()
    })
}

/// Depth-first post-order of all states over positive-probability transitions (every state after
/// all states it can reach, unless a cycle intervenes), and the first cycle met, if any.
fn depth_first_order(
    transitions: &SparseRowMat<usize, f64>,
    state_rows: &[usize],
) -> (Vec<usize>, Option<Vec<StateId>>) {
    const WHITE: u8 = 0;
    const GREY: u8 = 1;
    const BLACK: u8 = 2;
    let state_count = state_rows.len() - 1;
    let row_ptr = transitions.symbolic().row_ptr();
    let col_idx = transitions.symbolic().col_idx();
    let probabilities = transitions.val();
    // A state's transitions are contiguous: rows state_rows[s]..state_rows[s + 1].
    let edges = |s: usize| row_ptr[state_rows[s]]..row_ptr[state_rows[s + 1]];

    let mut colour = vec![WHITE; state_count];
    let mut order = Vec::with_capacity(state_count);
    let mut cycle = None;
    let mut stack: Vec<(usize, Range<usize>)> = Vec::new();
    for root in 0..state_count {
        if colour[root] != WHITE {
            continue;
        }
        colour[root] = GREY;
        stack.push((root, edges(root)));
        while let Some((state, cursor)) = stack.last_mut() {
            let state = *state;
            let next = cursor.by_ref().find(|&k| probabilities[k] > 0.0);
            match next {
                Some(k) => {
                    let target = col_idx[k];
                    match colour[target] {
                        WHITE => {
                            colour[target] = GREY;
                            stack.push((target, edges(target)));
                        }
                        GREY if cycle.is_none() => {
                            let start = stack.iter().position(|&(s, _)| s == target).unwrap_or(0);
                            cycle = Some(stack[start..].iter().map(|&(s, _)| StateId(s)).collect());
                        }
                        _ => {}
                    }
                }
                None => {
                    colour[state] = BLACK;
                    order.push(state);
                    stack.pop();
                }
            }
        }
    }
    (order, cycle)
}

/// A validated finite MDP with normalised transition probabilities.
///
/// Storage: one row per (state, action) of a faer [`SparseRowMat`] over next states, with the
/// rewards aligned entry for entry; the rows of state `s` are `state_rows(s)`. Terminal states
/// have no rows.
///
/// Every in-place update ([`Mdp::set_outcomes`], [`Mdp::set_outcome_values`],
/// [`Mdp::set_action_enabled`]) is counted, per state, so that
/// [`crate::SolverWorkspace::resolve`] can re-solve only what it affects. A clone counts on its
/// own.
#[derive(Debug)]
pub struct Mdp {
    state_names: Vec<String>,
    state_index: HashMap<String, StateId>,
    terminal: Vec<bool>,
    state_rows: Vec<usize>,
    action_names: Vec<String>,
    row_action_name: Vec<usize>,
    transitions: SparseRowMat<usize, f64>,
    rewards: Vec<f64>,
    expected_rewards: Vec<f64>,
    sweep_order: Vec<usize>,
    /// Per state, its index in `sweep_order`.
    sweep_position: Vec<usize>,
    cycle: Option<Vec<StateId>>,
    enabled: Vec<bool>,
    /// Terminal rows apart from open ones, kept current by [`Mdp::touch`].
    row_split: RowSplit,
    predecessor_ptr: Vec<usize>,
    predecessors: Vec<usize>,
    /// Unique per instance: a solution of another MDP (or of a clone) is never taken for ours.
    id: u64,
    /// In-place updates so far.
    revision: u64,
    /// Per state, the revision of the last update of one of its rows (0: none).
    state_changed: Vec<u64>,
}

impl Clone for Mdp {
    fn clone(&self) -> Self {
        Self {
            state_names: self.state_names.clone(),
            state_index: self.state_index.clone(),
            terminal: self.terminal.clone(),
            state_rows: self.state_rows.clone(),
            action_names: self.action_names.clone(),
            row_action_name: self.row_action_name.clone(),
            transitions: self.transitions.clone(),
            rewards: self.rewards.clone(),
            expected_rewards: self.expected_rewards.clone(),
            sweep_order: self.sweep_order.clone(),
            sweep_position: self.sweep_position.clone(),
            cycle: self.cycle.clone(),
            enabled: self.enabled.clone(),
            row_split: self.row_split.clone(),
            predecessor_ptr: self.predecessor_ptr.clone(),
            predecessors: self.predecessors.clone(),
            id: next_mdp_id(),
            revision: self.revision,
            state_changed: self.state_changed.clone(),
        }
    }
}

impl Mdp {
    /// Counts one in-place update of a state's rows.
    fn touch(&mut self, state: usize) {
        self.row_split.refresh(
            state,
            &self.state_rows,
            &self.expected_rewards,
            &self.enabled,
        );
        self.revision += 1;
        self.state_changed[state] = self.revision;
    }

    pub(crate) fn id(&self) -> u64 {
        self.id
    }

    /// How many in-place updates the MDP has had since it was built.
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// The revision at which a row of `state` was last updated in place (0: never).
    pub(crate) fn state_changed(&self, state: usize) -> u64 {
        self.state_changed[state]
    }

    /// The states with an action whose pattern includes `state`, ascending, each once.
    pub(crate) fn predecessors(&self, state: usize) -> &[usize] {
        &self.predecessors[self.predecessor_ptr[state]..self.predecessor_ptr[state + 1]]
    }

    /// Enables or disables an action: solvers choose only among a state's enabled actions, and a
    /// state whose actions are all disabled is treated like a terminal one (value 0, no policy).
    /// Every action starts enabled. This lets a caller keep one MDP whose set of available
    /// actions changes over time.
    pub fn set_action_enabled(&mut self, action: ActionId, enabled: bool) -> Result<(), MdpError> {
        let row = self.checked_row(action)?;
        if self.enabled[row] != enabled {
            self.enabled[row] = enabled;
            self.touch(action.state.0);
        }
        Ok(())
    }

    /// Whether an action may be chosen (see [`Mdp::set_action_enabled`]).
    pub fn is_action_enabled(&self, action: ActionId) -> bool {
        self.checked_row(action).is_ok_and(|row| self.enabled[row])
    }

    /// Per row, whether its action is enabled.
    pub fn enabled_rows(&self) -> &[bool] {
        &self.enabled
    }

    /// Each state's terminal rows apart from its open ones (see [`RowSplit`]).
    pub(crate) fn row_split(&self) -> &RowSplit {
        &self.row_split
    }

    fn checked_row(&self, action: ActionId) -> Result<usize, MdpError> {
        let state = action.state.0;
        let count = self.state_names.len();
        if state >= count
            || action.index_in_state >= self.state_rows[state + 1] - self.state_rows[state]
        {
            return Err(MdpError::UnknownState {
                index: state,
                count,
                context: format!(" as the state of action {}", action.index_in_state),
            });
        }
        Ok(self.state_rows[state] + action.index_in_state)
    }

    /// Replaces the probabilities and rewards of one action in place, keeping its next states:
    /// `outcomes` must name exactly the action's next states (in any order; repeats are merged as
    /// in [`MdpBuilder::add_action`]) and are validated and normalised as by
    /// [`MdpBuilder::build`]. Solving the updated MDP costs no rebuild, which is how a planner
    /// whose MDP keeps its shape but changes its numbers re-solves it every iteration. On error the
    /// MDP is unchanged.
    pub fn set_outcomes(
        &mut self,
        action: ActionId,
        outcomes: &mut Vec<Outcome>,
        normalization: Normalization,
    ) -> Result<(), MdpError> {
        let row = self.checked_row(action)?;
        let state = action.state.0;
        let names = || {
            (
                self.state_names[state].clone(),
                self.action_names[self.row_action_name[row]].clone(),
            )
        };
        for (index, o) in outcomes.iter().enumerate() {
            if !(o.probability.is_finite() && o.probability >= 0.0) {
                let (state, action) = names();
                return Err(MdpError::BadProbability {
                    state,
                    action,
                    outcome: index,
                    value: o.probability,
                });
            }
            if !o.reward.is_finite() {
                let (state, action) = names();
                return Err(MdpError::BadReward {
                    state,
                    action,
                    outcome: index,
                    value: o.reward,
                });
            }
        }
        let context = (
            self.state_names[state].as_str(),
            self.action_names[self.row_action_name[row]].as_str(),
        );
        let expected = normalise_row(
            outcomes,
            normalization,
            &RowContext {
                state: context.0,
                action: context.1,
            },
        )?;
        let range = self.transitions.symbolic().row_range(row);
        let col_idx = &self.transitions.symbolic().col_idx()[range.clone()];
        if col_idx.len() != outcomes.len()
            || col_idx
                .iter()
                .zip(outcomes.iter())
                .any(|(&c, o)| c != o.to.0)
        {
            let (state, action) = names();
            return Err(MdpError::OutcomePattern { state, action });
        }
        let values = &mut self.transitions.val_mut()[range.clone()];
        // A transition that was impossible may now be possible: the sweep order must see it.
        let new_transition = values
            .iter()
            .zip(outcomes.iter())
            .any(|(&old, o)| old <= 0.0 && o.probability > 0.0);
        for (value, o) in values.iter_mut().zip(outcomes.iter()) {
            *value = o.probability;
        }
        for (reward, o) in self.rewards[range].iter_mut().zip(outcomes.iter()) {
            *reward = o.reward;
        }
        self.expected_rewards[row] = expected;
        self.touch(state);
        if new_transition && !self.order_holds_for(row, state) {
            self.redo_order();
        }
        Ok(())
    }

    fn redo_order(&mut self) {
        let (order, cycle) = sweep_order(&self.transitions, &self.state_rows);
        self.sweep_position = positions(&order);
        self.sweep_order = order;
        self.cycle = cycle;
    }

    /// Whether the sweep order stays a reverse topological order with row `row` of `state` as it
    /// now is: the MDP was acyclic and every possible next state already comes before `state`.
    /// Then the new transitions add no cycle and the order need not be redone (a TMM's MDP, a
    /// DAG by construction, always passes: redoing the depth-first order on every newly possible
    /// transition was most of a selection's cost on large layered graphs).
    fn order_holds_for(&self, row: usize, state: usize) -> bool {
        if self.cycle.is_some() {
            return false;
        }
        let range = self.transitions.symbolic().row_range(row);
        let col_idx = &self.transitions.symbolic().col_idx()[range.clone()];
        let values = &self.transitions.val()[range];
        let here = self.sweep_position[state];
        col_idx
            .iter()
            .zip(values)
            .all(|(&next, &p)| p <= 0.0 || self.sweep_position[next] < here)
    }

    /// Replaces the probabilities and rewards of one action in place, entry for entry in the
    /// order of [`Mdp::outcomes`] (ascending next state), keeping its next states: the fast form
    /// of [`Mdp::set_outcomes`] for a caller that knows the pattern. Values are validated and the
    /// probabilities normalised (or checked) exactly as by [`MdpBuilder::build`], so the row is
    /// bit for bit the one a fresh build would store. Nothing is allocated unless a transition
    /// that had probability 0 becomes possible (then the sweep order is redone). On error the MDP
    /// is unchanged.
    pub fn set_outcome_values(
        &mut self,
        action: ActionId,
        probabilities: &[f64],
        rewards: &[f64],
        normalization: Normalization,
    ) -> Result<(), MdpError> {
        let row = self.checked_row(action)?;
        let state = action.state.0;
        let range = self.transitions.symbolic().row_range(row);
        let names = || {
            (
                self.state_names[state].clone(),
                self.action_names[self.row_action_name[row]].clone(),
            )
        };
        let (sum, divide) =
            check_row_values(probabilities, rewards, range.len(), normalization, names)?;
        let values = &mut self.transitions.val_mut()[range.clone()];
        let mut new_transition = false;
        for (value, &p) in values.iter_mut().zip(probabilities) {
            let p = if divide { p / sum } else { p };
            new_transition |= *value <= 0.0 && p > 0.0;
            *value = p;
        }
        self.rewards[range.clone()].copy_from_slice(rewards);
        let values = &self.transitions.val()[range.clone()];
        self.expected_rewards[row] = values
            .iter()
            .zip(&self.rewards[range])
            .map(|(p, r)| p * r)
            .sum();
        self.touch(state);
        if new_transition && !self.order_holds_for(row, state) {
            self.redo_order();
        }
        Ok(())
    }

    /// Number of states.
    pub fn state_count(&self) -> usize {
        self.state_names.len()
    }

    /// Number of (state, action) pairs, i.e. rows.
    pub fn action_count(&self) -> usize {
        self.row_action_name.len()
    }

    /// Number of stored transitions (non-zero pattern entries), after merging repeats.
    pub fn transition_count(&self) -> usize {
        self.rewards.len()
    }

    /// All states, in index order.
    pub fn states(&self) -> impl ExactSizeIterator<Item = StateId> + use<> {
        (0..self.state_count()).map(StateId)
    }

    /// The state with this index, if there is one.
    pub fn state(&self, index: usize) -> Option<StateId> {
        (index < self.state_count()).then_some(StateId(index))
    }

    /// The state with this name.
    pub fn state_id(&self, name: &str) -> Option<StateId> {
        self.state_index.get(name).copied()
    }

    /// The name of a state.
    ///
    /// # Panics
    /// If `state` belongs to a different MDP with more states (as slice indexing does).
    pub fn state_name(&self, state: StateId) -> &str {
        &self.state_names[state.0]
    }

    /// Whether a state is terminal (absorbing, value 0, no actions).
    pub fn is_terminal(&self, state: StateId) -> bool {
        self.terminal[state.0]
    }

    /// The actions of a state, lowest index first; empty for terminal states.
    pub fn actions_of(&self, state: StateId) -> impl ExactSizeIterator<Item = ActionId> + use<> {
        let count = self.state_rows[state.0 + 1] - self.state_rows[state.0];
        (0..count).map(move |index_in_state| ActionId {
            state,
            index_in_state,
        })
    }

    /// The action of `state` with this name.
    pub fn action_id(&self, state: StateId, name: &str) -> Option<ActionId> {
        self.actions_of(state)
            .find(|&action| self.action_name(action) == name)
    }

    /// The name of an action.
    pub fn action_name(&self, action: ActionId) -> &str {
        &self.action_names[self.row_action_name[self.row_of(action)]]
    }

    /// The matrix row of an action.
    pub fn row_of(&self, action: ActionId) -> usize {
        let row = self.state_rows[action.state.0] + action.index_in_state;
        assert!(
            row < self.state_rows[action.state.0 + 1],
            "action {action:?} does not belong to this MDP"
        );
        row
    }

    /// The matrix rows of a state's actions.
    pub fn state_rows(&self, state: StateId) -> Range<usize> {
        self.state_rows[state.0]..self.state_rows[state.0 + 1]
    }

    /// The normalised outcomes of an action, sorted by next state, repeats merged.
    pub fn outcomes(&self, action: ActionId) -> impl ExactSizeIterator<Item = Outcome> + '_ {
        let row = self.row_of(action);
        let range = self.transitions.symbolic().row_range(row);
        let col_idx = &self.transitions.symbolic().col_idx()[range.clone()];
        let probabilities = &self.transitions.val()[range.clone()];
        let rewards = &self.rewards[range];
        col_idx
            .iter()
            .zip(probabilities)
            .zip(rewards)
            .map(|((&to, &probability), &reward)| Outcome {
                to: StateId(to),
                probability,
                reward,
            })
    }

    /// The normalised probability of reaching `to` by `action` (0 if it is not an outcome).
    pub fn probability(&self, action: ActionId, to: StateId) -> f64 {
        self.outcomes(action)
            .find(|o| o.to == to)
            .map_or(0.0, |o| o.probability)
    }

    /// Σ_s' T(s, a, s')·R(s, a, s') for an action.
    pub fn expected_reward(&self, action: ActionId) -> f64 {
        self.expected_rewards[self.row_of(action)]
    }

    /// Q(s, a) = Σ_s' T(s, a, s')·(R(s, a, s') + γ·V(s')) for given state values.
    ///
    /// # Panics
    /// If `values` is shorter than the number of states.
    pub fn q_value(&self, action: ActionId, values: &[f64], gamma: f64) -> f64 {
        let row = self.row_of(action);
        self.expected_rewards[row] + gamma * self.row_dot(row, values)
    }

    /// Σ_s' T(row, s')·values(s') for one matrix row.
    pub(crate) fn row_dot(&self, row: usize, values: &[f64]) -> f64 {
        let range = self.transitions.symbolic().row_range(row);
        let col_idx = &self.transitions.symbolic().col_idx()[range.clone()];
        let probabilities = &self.transitions.val()[range];
        col_idx
            .iter()
            .zip(probabilities)
            .map(|(&to, &p)| p * values[to])
            .sum()
    }

    /// Transition probabilities: one row per (state, action), one column per next state.
    pub fn transition_matrix(&self) -> SparseRowMatRef<'_, usize, f64> {
        self.transitions.as_ref()
    }

    /// Rewards with the sparsity pattern of [`Mdp::transition_matrix`], entry for entry.
    pub fn reward_matrix(&self) -> SparseRowMatRef<'_, usize, f64> {
        SparseRowMatRef::new(self.transitions.symbolic(), &self.rewards)
    }

    /// Expected immediate reward per matrix row.
    pub fn expected_rewards(&self) -> &[f64] {
        &self.expected_rewards
    }

    /// Row offsets per state: the rows of state `s` are `offsets[s]..offsets[s + 1]`.
    pub fn state_row_offsets(&self) -> &[usize] {
        &self.state_rows
    }

    /// Whether the graph of positive-probability transitions has no cycle.
    pub fn is_acyclic(&self) -> bool {
        self.cycle.is_none()
    }

    /// A cycle of positive-probability transitions (each state reaches the next, the last the
    /// first), if the MDP has one.
    pub fn cycle(&self) -> Option<&[StateId]> {
        self.cycle.as_deref()
    }

    /// States in a reverse topological order on an acyclic MDP (every state after all states it
    /// can reach), as of the last build or of the last update that broke the order (updates
    /// that keep it valid keep it): descending state index when every possible transition leads
    /// to a higher-numbered state, ascending when every one leads lower, else the depth-first
    /// post-order.
    pub fn reverse_topological_order(&self) -> &[usize] {
        &self.sweep_order
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::outcome;

    /// `action` of `mdp` has the outcomes and expected reward of `s`'s "go" in `fresh`.
    fn assert_row_as_built(mdp: &Mdp, action: ActionId, fresh: Mdp) {
        let built = fresh.action_id(fresh.state_id("s").unwrap(), "go").unwrap();
        assert_eq!(
            mdp.outcomes(action).collect::<Vec<_>>(),
            fresh.outcomes(built).collect::<Vec<_>>()
        );
        assert_eq!(mdp.expected_reward(action), fresh.expected_reward(built));
    }

    fn two_step(p_goal: f64, p_mid: f64) -> Result<Mdp, MdpError> {
        let mut b = MdpBuilder::new();
        let s = b.add_state("s", false)?;
        let m = b.add_state("m", false)?;
        let g = b.add_state("g", true)?;
        let f = b.add_state("f", true)?;
        b.add_action(
            s,
            "go",
            [
                outcome(g, p_goal, 5.0),
                outcome(m, p_mid, -1.0),
                outcome(f, 0.5, -10.0),
            ],
        )?;
        b.add_action(m, "go", [outcome(g, 1.0, 3.0)])?;
        b.build(Normalization::Normalize)
    }

    #[test]
    fn set_outcomes_equals_a_fresh_build() {
        let mut mdp = two_step(0.25, 0.25).unwrap();
        let s = mdp.state_id("s").unwrap();
        let action = mdp.action_id(s, "go").unwrap();
        let (g, m, f) = (
            mdp.state_id("g").unwrap(),
            mdp.state_id("m").unwrap(),
            mdp.state_id("f").unwrap(),
        );
        // Different order, unnormalised: normalised and sorted like the builder does.
        let mut new = vec![
            outcome(f, 0.5, -10.0),
            outcome(m, 0.0, -1.0),
            outcome(g, 1.5, 5.0),
        ];
        mdp.set_outcomes(action, &mut new, Normalization::Normalize)
            .unwrap();
        assert_row_as_built(&mdp, action, two_step(1.5, 0.0).unwrap());
        // The transition to m was impossible and becomes possible again: order and values follow.
        let mut back = vec![
            outcome(g, 0.25, 5.0),
            outcome(m, 0.25, -1.0),
            outcome(f, 0.5, -10.0),
        ];
        mdp.set_outcomes(action, &mut back, Normalization::Normalize)
            .unwrap();
        assert!(mdp.is_acyclic());
        let original = two_step(0.25, 0.25).unwrap();
        assert_eq!(
            mdp.reverse_topological_order(),
            original.reverse_topological_order()
        );
    }

    #[test]
    fn set_outcome_values_checks_counts_and_numbers_and_counts_updates() {
        let mut mdp = two_step(0.25, 0.25).unwrap();
        let s = mdp.state_id("s").unwrap();
        let action = mdp.action_id(s, "go").unwrap();
        let before: Vec<_> = mdp.outcomes(action).collect();
        assert!(matches!(
            mdp.set_outcome_values(action, &[1.0, 1.0], &[0.0; 3], Normalization::Normalize),
            Err(MdpError::OutcomeCount {
                expected: 3,
                probabilities: 2,
                rewards: 3,
                ..
            })
        ));
        assert!(matches!(
            mdp.set_outcome_values(
                action,
                &[1.0, -1.0, 1.0],
                &[0.0; 3],
                Normalization::Normalize
            ),
            Err(MdpError::BadProbability { outcome: 1, .. })
        ));
        assert!(matches!(
            mdp.set_outcome_values(
                action,
                &[1.0; 3],
                &[0.0, 0.0, f64::NAN],
                Normalization::Normalize
            ),
            Err(MdpError::BadReward { outcome: 2, .. })
        ));
        assert!(matches!(
            mdp.set_outcome_values(action, &[0.0; 3], &[0.0; 3], Normalization::Normalize),
            Err(MdpError::ZeroSumRow { .. })
        ));
        assert!(matches!(
            mdp.set_outcome_values(action, &[0.5; 3], &[0.0; 3], Normalization::Strict),
            Err(MdpError::RowSumNotOne { .. })
        ));
        assert_eq!(mdp.outcomes(action).collect::<Vec<_>>(), before);
        assert_eq!(mdp.revision(), 0);
        // Columns are m, g, f (ascending state index): the same row as a fresh build.
        mdp.set_outcome_values(
            action,
            &[0.0, 1.5, 0.5],
            &[-1.0, 5.0, -10.0],
            Normalization::Normalize,
        )
        .unwrap();
        assert_row_as_built(&mdp, action, two_step(1.5, 0.0).unwrap());
        assert_eq!(mdp.revision(), 1);
        // Enabling an enabled action changes nothing and is not counted.
        mdp.set_action_enabled(action, true).unwrap();
        assert_eq!(mdp.revision(), 1);
        mdp.set_action_enabled(action, false).unwrap();
        assert_eq!(mdp.revision(), 2);
    }

    #[test]
    fn disabled_actions_are_never_chosen() {
        let mut b = MdpBuilder::new();
        let s = b.add_state("s", false).unwrap();
        let g = b.add_state("g", true).unwrap();
        let good = b.add_action(s, "good", [outcome(g, 1.0, 10.0)]).unwrap();
        let poor = b.add_action(s, "poor", [outcome(g, 1.0, 1.0)]).unwrap();
        let mut mdp = b.build(Normalization::Normalize).unwrap();
        let options = crate::SolveOptions::default();
        assert_eq!(crate::solve(&mdp, &options).unwrap().action(s), Some(good));
        mdp.set_action_enabled(good, false).unwrap();
        assert!(!mdp.is_action_enabled(good));
        let solution = crate::solve(&mdp, &options).unwrap();
        assert_eq!(solution.action(s), Some(poor));
        assert_eq!(solution.value(s), 1.0);
        mdp.set_action_enabled(poor, false).unwrap();
        // Nothing left to do: like a terminal state.
        let solution = crate::solve(&mdp, &options).unwrap();
        assert_eq!((solution.action(s), solution.value(s)), (None, 0.0));
    }

    #[test]
    fn set_outcomes_refuses_other_next_states_and_bad_numbers() {
        let mut mdp = two_step(0.25, 0.25).unwrap();
        let s = mdp.state_id("s").unwrap();
        let action = mdp.action_id(s, "go").unwrap();
        let g = mdp.state_id("g").unwrap();
        let before: Vec<_> = mdp.outcomes(action).collect();
        let mut fewer = vec![outcome(g, 1.0, 5.0)];
        assert!(matches!(
            mdp.set_outcomes(action, &mut fewer, Normalization::Normalize),
            Err(MdpError::OutcomePattern { .. })
        ));
        let mut nan = vec![outcome(g, f64::NAN, 5.0)];
        assert!(matches!(
            mdp.set_outcomes(action, &mut nan, Normalization::Normalize),
            Err(MdpError::BadProbability { .. })
        ));
        assert_eq!(mdp.outcomes(action).collect::<Vec<_>>(), before);
    }

    #[test]
    fn rows_are_normalised_and_grouped_by_state() {
        let mut b = MdpBuilder::new();
        let root = b.add_state("ROOT", false).unwrap();
        let mid = b.add_state("mid", false).unwrap();
        let goal = b.add_state("goal", true).unwrap();
        // Added out of state order on purpose.
        b.add_action(mid, "x", [outcome(goal, 2.0, 1.0)]).unwrap();
        let a = b
            .add_action(root, "a", [outcome(mid, 1.0, 0.0), outcome(goal, 3.0, 4.0)])
            .unwrap();
        let c = b.add_action(root, "c", [outcome(goal, 0.5, 2.0)]).unwrap();
        let mdp = b.build(Normalization::Normalize).unwrap();
        assert_eq!(mdp.action_count(), 3);
        assert_eq!(mdp.actions_of(root).collect::<Vec<_>>(), vec![a, c]);
        assert_eq!(mdp.action_name(c), "c");
        assert_eq!(mdp.row_of(a), 0);
        assert_eq!(mdp.state_rows(mid), 2..3);
        let outcomes: Vec<_> = mdp.outcomes(a).collect();
        assert_eq!(
            outcomes,
            vec![outcome(mid, 0.25, 0.0), outcome(goal, 0.75, 4.0)]
        );
        assert_eq!(mdp.expected_reward(a), 3.0);
        assert_eq!(mdp.probability(c, goal), 1.0);
        assert!(mdp.is_acyclic());
        assert_eq!(mdp.reverse_topological_order(), &[2, 1, 0]);
    }

    #[test]
    fn repeated_next_states_merge_keeping_expected_reward() {
        let mut b = MdpBuilder::new();
        let s = b.add_state("s", false).unwrap();
        let t = b.add_state("t", true).unwrap();
        let a = b
            .add_action(s, "a", [outcome(t, 1.0, 0.0), outcome(t, 3.0, 4.0)])
            .unwrap();
        let mdp = b.build(Normalization::Strict);
        assert!(matches!(mdp, Err(MdpError::RowSumNotOne { sum, .. }) if sum == 4.0));
        let mut b = MdpBuilder::new();
        let s = b.add_state("s", false).unwrap();
        let t = b.add_state("t", true).unwrap();
        b.add_action(s, "a", [outcome(t, 1.0, 0.0), outcome(t, 3.0, 4.0)])
            .unwrap();
        let mdp = b.build(Normalization::Normalize).unwrap();
        assert_eq!(
            mdp.outcomes(a).collect::<Vec<_>>(),
            vec![outcome(t, 1.0, 3.0)]
        );
        assert_eq!(mdp.transition_count(), 1);
    }

    #[test]
    fn every_validation_error_names_its_place() {
        let mut b = MdpBuilder::new();
        assert_eq!(
            b.clone().build(Normalization::Normalize).unwrap_err(),
            MdpError::NoStates
        );
        let s = b.add_state("s", false).unwrap();
        let t = b.add_state("t", true).unwrap();
        assert!(matches!(
            b.add_state("s", true),
            Err(MdpError::DuplicateState {
                first: 0,
                second: 2,
                ..
            })
        ));
        assert!(matches!(
            b.add_action(t, "a", [outcome(s, 1.0, 0.0)]),
            Err(MdpError::ActionOnTerminal { .. })
        ));
        let err = b.add_action(s, "a", [outcome(t, -0.1, 0.0)]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "probability -0.1 of outcome 0 of action 'a' of state 's' is not a finite number >= 0"
        );
        assert!(matches!(
            b.add_action(s, "a", [outcome(t, 1.0, 0.0), outcome(t, f64::NAN, 0.0)]),
            Err(MdpError::BadProbability { outcome: 1, .. })
        ));
        assert!(matches!(
            b.add_action(s, "a", [outcome(t, 1.0, f64::INFINITY)]),
            Err(MdpError::BadReward { .. })
        ));
        assert!(matches!(
            b.add_action(s, "a", [outcome(StateId(7), 1.0, 0.0)]),
            Err(MdpError::UnknownState {
                index: 7,
                count: 2,
                ..
            })
        ));
        assert!(matches!(
            b.add_action(StateId(9), "a", []),
            Err(MdpError::UnknownState { index: 9, .. })
        ));
        assert_eq!(
            b.clone().build(Normalization::Normalize).unwrap_err(),
            MdpError::NoActions {
                state: "s".into(),
                index: 0
            }
        );
        let mut zero = b.clone();
        zero.add_action(s, "a", [outcome(t, 0.0, 0.0)]).unwrap();
        assert!(matches!(
            zero.build(Normalization::Normalize),
            Err(MdpError::ZeroSumRow { .. })
        ));
        let mut empty = b.clone();
        empty.add_action(s, "a", []).unwrap();
        assert!(matches!(
            empty.build(Normalization::Normalize),
            Err(MdpError::ZeroSumRow { .. })
        ));
        let mut overflow = b.clone();
        overflow
            .add_action(
                s,
                "a",
                [outcome(s, f64::MAX, 0.0), outcome(t, f64::MAX, 0.0)],
            )
            .unwrap();
        assert!(matches!(
            overflow.build(Normalization::Normalize),
            Err(MdpError::RowSumOverflow { .. })
        ));
        b.add_action(s, "a", [outcome(t, 1.0, 0.0)]).unwrap();
        b.add_action(s, "a", [outcome(t, 1.0, 0.0)]).unwrap();
        assert_eq!(
            b.build(Normalization::Normalize).unwrap_err(),
            MdpError::DuplicateAction {
                state: "s".into(),
                action: "a".into()
            }
        );
    }

    #[test]
    fn strict_mode_accepts_rows_within_tolerance() {
        let mut b = MdpBuilder::new();
        let s = b.add_state("s", false).unwrap();
        let t = b.add_state("t", true).unwrap();
        let a = b
            .add_action(s, "a", [outcome(t, 0.3, 0.0), outcome(s, 0.7 + 5e-13, 0.0)])
            .unwrap();
        let mdp = b.build(Normalization::Strict).unwrap();
        assert_eq!(mdp.probability(a, s), 0.7 + 5e-13);
    }

    #[test]
    fn cycles_are_found_over_positive_probabilities_only() {
        let mut b = MdpBuilder::new();
        let x = b.add_state("x", false).unwrap();
        let y = b.add_state("y", false).unwrap();
        let z = b.add_state("z", true).unwrap();
        b.add_action(x, "go", [outcome(y, 1.0, 0.0)]).unwrap();
        b.add_action(y, "back", [outcome(x, 0.0, 0.0), outcome(z, 1.0, 0.0)])
            .unwrap();
        let acyclic = b.clone().build(Normalization::Normalize).unwrap();
        assert!(acyclic.is_acyclic());
        b.add_action(y, "loop", [outcome(x, 0.5, 0.0), outcome(z, 0.5, 0.0)])
            .unwrap();
        let cyclic = b.build(Normalization::Normalize).unwrap();
        assert_eq!(cyclic.cycle(), Some(&[x, y][..]));
    }

    #[test]
    fn updates_keep_a_valid_order_and_find_a_cycle_they_close() {
        // x → y → z and x → w → z, with w's "back" to x impossible at first and y → w made
        // possible.
        let mut b = MdpBuilder::new();
        let x = b.add_state("x", false).unwrap();
        let y = b.add_state("y", false).unwrap();
        let w = b.add_state("w", false).unwrap();
        let z = b.add_state("z", true).unwrap();
        b.add_action(x, "go", [outcome(y, 0.5, 0.0), outcome(w, 0.5, 0.0)])
            .unwrap();
        let on = b
            .add_action(y, "on", [outcome(w, 0.0, 0.0), outcome(z, 1.0, 0.0)])
            .unwrap();
        let back = b
            .add_action(w, "back", [outcome(x, 0.0, 0.0), outcome(z, 1.0, 0.0)])
            .unwrap();
        let mut mdp = b.build(Normalization::Normalize).unwrap();
        // Every possible transition leads to a higher index: the order is descending.
        assert_eq!(mdp.reverse_topological_order(), &[3, 2, 1, 0]);
        let before = mdp.reverse_topological_order().to_vec();
        // y → w respects the order (w comes before y): kept as it is, still acyclic.
        mdp.set_outcome_values(on, &[0.5, 0.5], &[0.0, 0.0], Normalization::Normalize)
            .unwrap();
        assert_eq!(mdp.reverse_topological_order(), &before[..]);
        assert!(mdp.is_acyclic());
        // w → x closes a cycle: the order is redone and the cycle found.
        mdp.set_outcome_values(back, &[0.5, 0.5], &[0.0, 0.0], Normalization::Normalize)
            .unwrap();
        assert!(!mdp.is_acyclic());
    }

    #[test]
    fn the_sweep_order_is_monotone_when_the_numbering_allows_it() {
        // Downward: b → a, c → b; then a numbering that needs the depth-first order.
        let mut b = MdpBuilder::new();
        let a = b.add_state("a", true).unwrap();
        let s1 = b.add_state("b", false).unwrap();
        let s2 = b.add_state("c", false).unwrap();
        b.add_action(s1, "go", [outcome(a, 1.0, 0.0)]).unwrap();
        b.add_action(s2, "go", [outcome(s1, 1.0, 0.0), outcome(s2, 0.0, 0.0)])
            .unwrap();
        let downward = b.build(Normalization::Normalize).unwrap();
        assert_eq!(downward.reverse_topological_order(), &[0, 1, 2]);
        let mut b = MdpBuilder::new();
        let p = b.add_state("p", false).unwrap();
        let q = b.add_state("q", true).unwrap();
        let r = b.add_state("r", false).unwrap();
        b.add_action(p, "go", [outcome(q, 1.0, 0.0)]).unwrap();
        b.add_action(r, "go", [outcome(p, 1.0, 0.0)]).unwrap();
        let mixed = b.build(Normalization::Normalize).unwrap();
        let order = mixed.reverse_topological_order();
        let position = |s: StateId| order.iter().position(|&t| t == s.0).unwrap();
        assert_eq!(order.len(), 3);
        assert!(position(q) < position(p) && position(p) < position(r));
        assert!(mixed.is_acyclic());
    }
}
