//! The MDP file format `stamp mdp` reads (documented in `docs/mdp.md`):
//! `{"gamma": g, "states": [...], "terminal": [...], "actions": [{"state", "name", "outcomes":
//! [{"to", "p", "reward"}]}]}`, unknown keys refused.
//!
//! Reading is two steps, so a caller can build the same file twice (normalised and strict)
//! without parsing it again: [`MdpFile::parse`] (or [`MdpFile::read`]) checks the JSON and its
//! shape, [`MdpFile::build`] resolves the state names and validates the MDP through
//! [`MdpBuilder`]. Every [`JsonError`] says what is wrong and where (serde_json's line and column,
//! or the place in the file such as `actions[3] ('go' of 's1')`), but never names the file: a
//! caller that read one puts its name in front, as `stamp mdp` does.

use crate::model::{Mdp, MdpBuilder, MdpError, Normalization, Outcome};
use serde::Deserialize;
use std::collections::HashMap;
use std::fmt;
use std::path::Path;

/// An MDP file as written, its JSON and shape checked but its names not yet resolved.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MdpFile {
    /// The discount factor the file asks for, if any (not checked here: the caller decides
    /// whether its own value overrides it).
    pub gamma: Option<f64>,
    /// The state names, in state-index order.
    pub states: Vec<String>,
    /// Names of the terminal states (default none).
    #[serde(default)]
    pub terminal: Vec<String>,
    /// The actions, in the order they are added to their states (default none).
    #[serde(default)]
    pub actions: Vec<ActionEntry>,
}

/// One element of `"actions"`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionEntry {
    /// The name of the state it is taken in.
    pub state: String,
    /// Its name, unique within the state.
    pub name: String,
    /// Its possible results.
    pub outcomes: Vec<OutcomeEntry>,
}

/// One element of an action's `"outcomes"`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutcomeEntry {
    /// The name of the next state.
    pub to: String,
    /// Its probability (normalised or checked by [`MdpFile::build`]).
    pub p: f64,
    /// The reward of the transition.
    pub reward: f64,
}

/// Where an action is in the file: displayed as `actions[3] ('go' of 's1')`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ActionPath {
    /// Its index in `"actions"`.
    pub index: usize,
    /// Its `"state"`.
    pub state: String,
    /// Its `"name"`.
    pub name: String,
}

impl fmt::Display for ActionPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "actions[{}] ('{}' of '{}')",
            self.index, self.name, self.state
        )
    }
}

/// Why an MDP file could not be read or built. Messages do not name the file.
#[derive(Debug, thiserror::Error)]
pub enum JsonError {
    /// The file could not be read.
    #[error("cannot read: {0}")]
    Read(#[source] std::io::Error),
    /// The text is not JSON, or not of the file's shape (a wrong type, an unknown or missing
    /// key, a number out of range); the message is serde_json's, which ends with the place.
    #[error("{error}")]
    Parse {
        /// 1-based line of the fault (0 if serde_json gives none).
        line: usize,
        /// 1-based column of the fault (0 if serde_json gives none).
        column: usize,
        /// serde_json's error.
        #[source]
        error: serde_json::Error,
    },
    /// `"terminal"` names a state that `"states"` does not.
    #[error("\"terminal\" names unknown state '{0}'")]
    UnknownTerminal(String),
    /// `"terminal"` names a state more than once.
    #[error("\"terminal\" lists state '{0}' twice")]
    RepeatedTerminal(String),
    /// An action's `"state"` is not one of `"states"`.
    #[error("{at}: unknown state '{}'", at.state)]
    UnknownActionState {
        /// The action.
        at: ActionPath,
    },
    /// An outcome's `"to"` is not one of `"states"`.
    #[error("{at}: outcome {outcome} goes to unknown state '{to}'")]
    UnknownOutcomeState {
        /// The action.
        at: ActionPath,
        /// The outcome's index in the action's `"outcomes"`.
        outcome: usize,
        /// The name it gives.
        to: String,
    },
    /// The builder refused an action (a bad probability or reward, a repeated name, an action
    /// on a terminal state).
    #[error("{at}: {error}")]
    Action {
        /// The action.
        at: ActionPath,
        /// What the builder said (boxed to keep the error small).
        #[source]
        error: Box<MdpError>,
    },
    /// The builder refused the states or the whole MDP (a duplicate or missing state, a
    /// non-terminal state without actions, a row sum under strict normalisation); its message
    /// names the states and actions at fault.
    #[error(transparent)]
    Mdp(#[from] MdpError),
}

impl From<serde_json::Error> for JsonError {
    fn from(error: serde_json::Error) -> Self {
        Self::Parse {
            line: error.line(),
            column: error.column(),
            error,
        }
    }
}

impl MdpFile {
    /// Parses a file's text, checking its JSON and shape only.
    pub fn parse(text: &str) -> Result<Self, JsonError> {
        Ok(serde_json::from_str(text)?)
    }

    /// Reads and parses the file at `path`.
    pub fn read(path: &Path) -> Result<Self, JsonError> {
        let text = std::fs::read_to_string(path).map_err(JsonError::Read)?;
        Self::parse(&text)
    }

    /// Resolves the names and builds the MDP, validated and normalised as `normalization`
    /// says. The first fault found is the one reported: the terminal list, then the states,
    /// then each action in file order, then what [`MdpBuilder::build`] checks.
    pub fn build(&self, normalization: Normalization) -> Result<Mdp, JsonError> {
        let mut builder = MdpBuilder::with_capacity(self.states.len(), self.actions.len(), 0);
        for (name, is_terminal) in self.states.iter().zip(self.terminal_flags()?) {
            builder.add_state(name.as_str(), is_terminal)?;
        }
        let mut outcomes = Vec::new();
        for (index, action) in self.actions.iter().enumerate() {
            let at = || ActionPath {
                index,
                state: action.state.clone(),
                name: action.name.clone(),
            };
            let state = builder
                .state_id(&action.state)
                .ok_or_else(|| JsonError::UnknownActionState { at: at() })?;
            outcomes.clear();
            for (k, outcome) in action.outcomes.iter().enumerate() {
                let to = builder.state_id(&outcome.to).ok_or_else(|| {
                    JsonError::UnknownOutcomeState {
                        at: at(),
                        outcome: k,
                        to: outcome.to.clone(),
                    }
                })?;
                outcomes.push(Outcome {
                    to,
                    probability: outcome.p,
                    reward: outcome.reward,
                });
            }
            builder
                .add_action(state, &action.name, outcomes.iter().copied())
                .map_err(|error| JsonError::Action {
                    at: at(),
                    error: Box::new(error),
                })?;
        }
        Ok(builder.build(normalization)?)
    }

    /// Whether each state is terminal, in state order, from `"terminal"`.
    fn terminal_flags(&self) -> Result<Vec<bool>, JsonError> {
        let mut terminal = vec![false; self.states.len()];
        // With a repeated state name the last index wins; the builder refuses the repeat
        // before it matters.
        let index_of: HashMap<&str, usize> = self
            .states
            .iter()
            .enumerate()
            .map(|(i, name)| (name.as_str(), i))
            .collect();
        for name in &self.terminal {
            let &index = index_of
                .get(name.as_str())
                .ok_or_else(|| JsonError::UnknownTerminal(name.clone()))?;
            if terminal[index] {
                return Err(JsonError::RepeatedTerminal(name.clone()));
            }
            terminal[index] = true;
        }
        Ok(terminal)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"{"gamma": 0.9, "states": ["s", "t"], "terminal": ["t"],
        "actions": [{"state": "s", "name": "go", "outcomes": [{"to": "t", "p": 1, "reward": 1}]}]}"#;

    fn built(text: &str) -> Result<Mdp, JsonError> {
        MdpFile::parse(text)?.build(Normalization::Normalize)
    }

    fn message(text: &str) -> String {
        built(text).unwrap_err().to_string()
    }

    #[test]
    fn a_good_file_builds_with_its_gamma() {
        let file = MdpFile::parse(GOOD).unwrap();
        assert_eq!(file.gamma, Some(0.9));
        let mdp = file.build(Normalization::Strict).unwrap();
        assert_eq!(mdp.state_count(), 2);
        assert!(mdp.is_terminal(mdp.state_id("t").unwrap()));
        let go = mdp.action_id(mdp.state_id("s").unwrap(), "go").unwrap();
        assert_eq!(mdp.expected_reward(go), 1.0);
    }

    #[test]
    fn the_bundled_fixtures_build() {
        for name in ["one-step", "detour", "retry-loop"] {
            let path = format!(
                "{}/../../fixtures/mdp/{name}.json",
                env!("CARGO_MANIFEST_DIR")
            );
            let mdp = MdpFile::read(Path::new(&path))
                .and_then(|file| file.build(Normalization::Normalize))
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(mdp.state_count() > 1, "{name}");
        }
    }

    #[test]
    fn syntax_errors_carry_serde_json_s_place() {
        let error = built("{\"states\": [").unwrap_err();
        let JsonError::Parse { line, column, .. } = &error else {
            panic!("{error:?}");
        };
        assert_eq!((*line, *column), (1, 12));
        assert_eq!(
            error.to_string(),
            "EOF while parsing a list at line 1 column 12"
        );
        let misspelt = GOOD.replacen("\"name\"", "\"nam\"", 1);
        assert!(message(&misspelt).starts_with("unknown field `nam`"));
    }

    #[test]
    fn name_errors_say_where() {
        let with = |from: &str, to: &str| GOOD.replacen(from, to, 1);
        let cases = [
            (
                with("[\"t\"],", "[\"x\"],"),
                "\"terminal\" names unknown state 'x'",
            ),
            (
                with("[\"t\"],", "[\"t\", \"t\"],"),
                "\"terminal\" lists state 't' twice",
            ),
            (
                with("\"state\": \"s\"", "\"state\": \"q\""),
                "actions[0] ('go' of 'q'): unknown state 'q'",
            ),
            (
                with("\"to\": \"t\"", "\"to\": \"x\""),
                "actions[0] ('go' of 's'): outcome 0 goes to unknown state 'x'",
            ),
            (
                with("\"state\": \"s\"", "\"state\": \"t\""),
                "actions[0] ('go' of 't'): action 'go' on terminal state 't': terminal states \
                 have no actions",
            ),
            (
                with("[\"s\", \"t\"]", "[\"s\", \"t\", \"s\"]"),
                "duplicate state name 's' (states 0 and 2)",
            ),
        ];
        for (text, expected) in &cases {
            assert_eq!(&message(text), expected, "{text}");
        }
    }

    #[test]
    fn strict_building_refuses_what_normalising_accepts() {
        let half = GOOD.replacen("\"p\": 1", "\"p\": 0.5", 1);
        let file = MdpFile::parse(&half).unwrap();
        assert!(file.build(Normalization::Normalize).is_ok());
        let error = file.build(Normalization::Strict).unwrap_err();
        assert!(matches!(error, JsonError::Mdp(_)), "{error:?}");
        assert!(error.to_string().contains("sum to 0.5"), "{error}");
    }

    #[test]
    fn an_unreadable_file_is_a_read_error() {
        let error = MdpFile::read(Path::new("/nonexistent/mdp.json")).unwrap_err();
        assert!(matches!(error, JsonError::Read(_)), "{error:?}");
        assert!(error.to_string().starts_with("cannot read: "), "{error}");
    }
}
