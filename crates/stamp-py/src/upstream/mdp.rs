//! Every call into the `mdp` crate: building an MDP from neutral action lists, reading the
//! command's JSON form (`mdp::json`), solving, and the model's queries.

pub use mdp::Mdp;
pub use mdp::json::MdpFile;
use std::path::Path;

/// One action of a state: its name and `(next state, probability, reward)` outcomes.
#[derive(Debug, Clone, PartialEq)]
pub struct ActionSpec {
    /// Index of the state it belongs to.
    pub state: usize,
    /// Its name (unique within the state).
    pub name: String,
    /// `(next state index, probability, reward)`.
    pub outcomes: Vec<(usize, f64, f64)>,
}

/// An MDP over states named `"0"`, `"1"`, …, with the given terminal states and actions (added
/// in the order given, which is each state's action order).
pub fn build(
    num_states: usize,
    terminal: &[bool],
    actions: &[ActionSpec],
    strict: bool,
) -> Result<Mdp, String> {
    let mut builder = mdp::MdpBuilder::with_capacity(num_states, actions.len(), 0);
    let mut ids = Vec::with_capacity(num_states);
    for index in 0..num_states {
        let is_terminal = terminal.get(index).copied().unwrap_or(false);
        let id = builder
            .add_state(index.to_string(), is_terminal)
            .map_err(|e| e.to_string())?;
        ids.push(id);
    }
    let state_id = |index: usize| {
        ids.get(index).copied().ok_or_else(|| {
            format!("state index {index} is out of range (the MDP has {num_states} states)")
        })
    };
    let mut outcomes = Vec::new();
    for action in actions {
        outcomes.clear();
        for &(to, probability, reward) in &action.outcomes {
            outcomes.push(mdp::Outcome {
                to: state_id(to)?,
                probability,
                reward,
            });
        }
        builder
            .add_action(
                state_id(action.state)?,
                &action.name,
                outcomes.iter().copied(),
            )
            .map_err(|e| e.to_string())?;
    }
    builder
        .build(normalization(strict))
        .map_err(|e| e.to_string())
}

fn normalization(strict: bool) -> mdp::Normalization {
    if strict {
        mdp::Normalization::Strict
    } else {
        mdp::Normalization::Normalize
    }
}

/// Parses text in the JSON form `stamp mdp` reads; the message names no file.
pub fn parse_json(text: &str) -> Result<MdpFile, String> {
    MdpFile::parse(text).map_err(|e| e.to_string())
}

/// Reads and parses a file in that form; the message names no file.
pub fn read_json(path: &Path) -> Result<MdpFile, String> {
    MdpFile::read(path).map_err(|e| e.to_string())
}

/// The MDP of a parsed file, with the file's `gamma`; the message names no file.
pub fn from_json(file: &MdpFile, strict: bool) -> Result<(Mdp, Option<f64>), String> {
    let mdp = file
        .build(normalization(strict))
        .map_err(|e| e.to_string())?;
    Ok((mdp, file.gamma))
}

/// The discount factor `stamp mdp` uses when neither the caller nor the file gives one.
pub fn default_gamma() -> f64 {
    mdp::SolveOptions::default().gamma
}

/// The default accuracy ε.
pub fn default_epsilon() -> f64 {
    mdp::SolveOptions::default().epsilon
}

/// The default iteration cap.
pub fn default_max_iterations() -> usize {
    mdp::SolveOptions::default().max_iterations
}

/// What a solve found, in plain data.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveResult {
    /// V(s) per state index.
    pub values: Vec<f64>,
    /// The greedy action's name per state; `None` for terminal states.
    pub policy: Vec<Option<String>>,
    /// Sweeps, policy evaluations, or 1 (backward induction).
    pub iterations: usize,
    /// Whether the stopping rule was met within the cap.
    pub converged: bool,
    /// The algorithm that ran: `vi`, `gs`, `pi` or `dag`.
    pub solver: &'static str,
    /// span(V_k − V_{k−1}) of the last iteration.
    pub last_span: f64,
}

/// Solves `mdp` with the named solver. Never touches Python: callers release the GIL.
pub fn solve(
    mdp: &Mdp,
    solver: &str,
    gamma: f64,
    epsilon: f64,
    max_iterations: usize,
) -> Result<SolveResult, String> {
    let solver: mdp::Solver = solver
        .parse()
        .map_err(|e: mdp::UnknownSolver| e.to_string())?;
    let options = mdp::SolveOptions {
        gamma,
        epsilon,
        max_iterations,
        solver,
    };
    let solution = mdp::solve(mdp, &options).map_err(|e| e.to_string())?;
    let policy = mdp
        .states()
        .map(|s| solution.action(s).map(|a| mdp.action_name(a).to_owned()))
        .collect();
    Ok(SolveResult {
        values: mdp.states().map(|s| solution.value(s)).collect(),
        policy,
        iterations: solution.iterations,
        converged: solution.converged,
        solver: solution.solver.name(),
        last_span: solution.last_span,
    })
}

/// The solver names, `auto` first.
pub fn solver_names() -> Vec<&'static str> {
    mdp::Solver::ALL.iter().map(|s| s.name()).collect()
}

/// State names in index order.
pub fn state_names(mdp: &Mdp) -> Vec<String> {
    mdp.states().map(|s| mdp.state_name(s).to_owned()).collect()
}

/// Whether each state is terminal, in index order.
pub fn terminal_flags(mdp: &Mdp) -> Vec<bool> {
    mdp.states().map(|s| mdp.is_terminal(s)).collect()
}

/// `(states, actions, transitions)`.
pub fn counts(mdp: &Mdp) -> (usize, usize, usize) {
    (
        mdp.state_count(),
        mdp.action_count(),
        mdp.transition_count(),
    )
}

/// Whether the MDP has no cycle (backward induction applies).
pub fn is_acyclic(mdp: &Mdp) -> bool {
    mdp.is_acyclic()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chain() -> Vec<ActionSpec> {
        vec![
            ActionSpec {
                state: 0,
                name: "go".into(),
                outcomes: vec![(1, 0.5, 1.0), (2, 0.5, 0.0)],
            },
            ActionSpec {
                state: 1,
                name: "go".into(),
                outcomes: vec![(2, 1.0, 2.0)],
            },
        ]
    }

    #[test]
    fn a_chain_solves_exactly() {
        let mdp = build(3, &[false, false, true], &chain(), false).unwrap();
        let result = solve(&mdp, "auto", 1.0, 0.01, 100).unwrap();
        assert_eq!(result.solver, "dag");
        assert_eq!(result.values, vec![1.5, 2.0, 0.0]);
        assert_eq!(result.policy[2], None);
        assert_eq!(result.policy[0].as_deref(), Some("go"));
    }

    #[test]
    fn json_text_builds_with_its_gamma_and_strictness() {
        let text = r#"{"gamma": 0.5, "states": ["a", "b"], "terminal": ["b"],
            "actions": [{"state": "a", "name": "go", "outcomes": [{"to": "b", "p": 2, "reward": 1}]}]}"#;
        let file = parse_json(text).unwrap();
        let (mdp, gamma) = from_json(&file, false).unwrap();
        assert_eq!((mdp.state_count(), gamma), (2, Some(0.5)));
        let message = from_json(&file, true).unwrap_err();
        assert!(message.contains("sum to 2"), "{message}");
        let message = parse_json(r#"{"states": ["a"], "terminal": ["b"]}"#)
            .and_then(|file| from_json(&file, false))
            .unwrap_err();
        assert_eq!(message, "\"terminal\" names unknown state 'b'");
    }

    #[test]
    fn out_of_range_states_and_unknown_solvers_are_errors() {
        let mut actions = chain();
        actions[1].outcomes[0].0 = 7;
        let message = build(3, &[false, false, true], &actions, false).unwrap_err();
        assert!(message.contains("state index 7"), "{message}");
        let mdp = build(3, &[false, false, true], &chain(), false).unwrap();
        let message = solve(&mdp, "simplex", 0.9, 0.01, 10).unwrap_err();
        assert!(message.contains("unknown solver 'simplex'"), "{message}");
    }
}
