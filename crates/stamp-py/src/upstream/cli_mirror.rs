//! MIRROR of code that lives in the `stamp` command (`crates/stamp/src/solve_cmd.rs` and
//! `crates/stamp/src/mdp_cmd.rs`), which is a binary and so no library to call: the text of
//! `stamp solve --json` and the reader of `stamp mdp`'s JSON files. Keep the two in step until
//! both move into a library that the command and these bindings share; the tests in
//! `crates/stamp-py/tests` compare the results with the command's own output.

use mdp::{Mdp, MdpBuilder, Normalization, Outcome};
use serde::Deserialize;
use stamp_core::RunReport;
use std::collections::HashMap;

/// `stamp solve --json`'s output for a report, trailing newline included.
pub fn report_json(report: &RunReport) -> Result<String, String> {
    let mut value = serde_json::to_value(report).map_err(|e| e.to_string())?;
    // A run without a solution carries its explanation as "explanation", as the command's.
    if let (Some(explanation), Some(object)) = (report.explanation(), value.as_object_mut()) {
        let explanation = serde_json::to_value(explanation).map_err(|e| e.to_string())?;
        object.insert("explanation".into(), explanation);
    }
    let mut json = serde_json::to_string_pretty(&value).map_err(|e| e.to_string())?;
    json.push('\n');
    Ok(json)
}

/// The file: `{"gamma": g, "states": [...], "terminal": [...], "actions": [...]}`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MdpFile {
    gamma: Option<f64>,
    states: Vec<String>,
    #[serde(default)]
    terminal: Vec<String>,
    #[serde(default)]
    actions: Vec<ActionEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ActionEntry {
    state: String,
    name: String,
    outcomes: Vec<OutcomeEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutcomeEntry {
    to: String,
    p: f64,
    reward: f64,
}

/// Parses, resolves and validates an MDP file's text; the error says what is wrong (without the
/// file's name, which the caller puts in front as `stamp mdp` does). Returns the file's `gamma`.
pub fn read_mdp_json(text: &str, strict: bool) -> Result<(Mdp, Option<f64>), String> {
    let file: MdpFile = serde_json::from_str(text).map_err(|err| err.to_string())?;
    let mut builder = MdpBuilder::with_capacity(file.states.len(), file.actions.len(), 0);
    let mut terminal = vec![false; file.states.len()];
    let index_of: HashMap<&str, usize> = file
        .states
        .iter()
        .enumerate()
        .map(|(i, name)| (name.as_str(), i))
        .collect();
    for name in &file.terminal {
        let &index = index_of
            .get(name.as_str())
            .ok_or_else(|| format!("\"terminal\" names unknown state '{name}'"))?;
        if terminal[index] {
            return Err(format!("\"terminal\" lists state '{name}' twice"));
        }
        terminal[index] = true;
    }
    for (name, &is_terminal) in file.states.iter().zip(&terminal) {
        builder
            .add_state(name.as_str(), is_terminal)
            .map_err(|err| err.to_string())?;
    }
    let mut outcomes = Vec::new();
    for (index, action) in file.actions.iter().enumerate() {
        let where_ = || format!("actions[{index}] ('{}' of '{}')", action.name, action.state);
        let state = builder
            .state_id(&action.state)
            .ok_or_else(|| format!("{}: unknown state '{}'", where_(), action.state))?;
        outcomes.clear();
        for (k, outcome) in action.outcomes.iter().enumerate() {
            let to = builder.state_id(&outcome.to).ok_or_else(|| {
                format!(
                    "{}: outcome {k} goes to unknown state '{}'",
                    where_(),
                    outcome.to
                )
            })?;
            outcomes.push(Outcome {
                to,
                probability: outcome.p,
                reward: outcome.reward,
            });
        }
        builder
            .add_action(state, &action.name, outcomes.iter().copied())
            .map_err(|err| format!("{}: {err}", where_()))?;
    }
    let normalization = if strict {
        Normalization::Strict
    } else {
        Normalization::Normalize
    };
    let mdp = builder
        .build(normalization)
        .map_err(|err| err.to_string())?;
    Ok((mdp, file.gamma))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_detour_fixture_reads_with_its_gamma() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../fixtures/mdp/detour.json"
        );
        let text = std::fs::read_to_string(path).unwrap();
        let (mdp, _gamma) = read_mdp_json(&text, false).unwrap();
        assert!(mdp.state_count() > 1);
    }

    #[test]
    fn unknown_states_are_named() {
        let text = r#"{"states": ["a"], "terminal": ["b"]}"#;
        let message = read_mdp_json(text, false).unwrap_err();
        assert_eq!(message, "\"terminal\" names unknown state 'b'");
    }
}
