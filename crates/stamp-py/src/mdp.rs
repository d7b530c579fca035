//! `stamp.Mdp` and `stamp.MdpSolution`.

use crate::convert::vector;
use crate::errors::mdp_error;
use crate::mdp_arrays::{self, Csr};
use crate::upstream::mdp::{self as upstream, Mdp, SolveResult};
use numpy::{AllowTypeChange, PyArray1, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;
use std::path::PathBuf;

/// A finite Markov decision process: named states (some terminal), named actions, sparse
/// transitions with a reward per transition.
///
/// Build one with `Mdp.from_json` (the form `stamp mdp` reads), `Mdp.from_transitions` (rows
/// `(state, action, next, p, reward)`) or `Mdp.from_csr` (SciPy CSR matrices). Probabilities of
/// an action are normalised to sum to 1 unless `strict=True`, which refuses rows that do not.
#[pyclass(frozen, name = "Mdp", module = "stamp")]
pub struct PyMdp {
    mdp: Mdp,
    /// Why the MDP would be refused without normalisation, if it would: what `solve(strict=True)`
    /// raises.
    not_strict: Option<String>,
    gamma: Option<f64>,
    /// Named in front of messages (`stamp mdp` names the file); empty for arrays.
    origin: String,
}

impl PyMdp {
    /// An MDP from action lists, remembering whether it would pass strict mode.
    fn built(
        num_states: usize,
        terminal: &[bool],
        actions: &[upstream::ActionSpec],
        strict: bool,
    ) -> PyResult<Self> {
        let build = |strict| upstream::build(num_states, terminal, actions, strict);
        Ok(Self {
            mdp: build(strict).map_err(mdp_error)?,
            not_strict: build(true).err(),
            gamma: None,
            origin: String::new(),
        })
    }

    fn prefixed(&self, message: String) -> PyErr {
        if self.origin.is_empty() {
            mdp_error(message)
        } else {
            mdp_error(format!("{}: {message}", self.origin))
        }
    }
}

/// The name JSON text (not a file) carries in messages.
const TEXT_NAME: &str = "<json>";

/// Terminal state indices as flags.
fn terminal_flags(num_states: usize, terminal: &[i64]) -> PyResult<Vec<bool>> {
    let mut flags = vec![false; num_states];
    for &t in terminal {
        match usize::try_from(t).ok().filter(|&t| t < num_states) {
            Some(t) => flags[t] = true,
            None => {
                return Err(mdp_error(format!(
                    "terminal state {t} is out of range (the MDP has {num_states} states)"
                )));
            }
        }
    }
    Ok(flags)
}

/// A SciPy CSR matrix (anything with `format == "csr"`, `shape`, `indptr`, `indices`, `data`).
fn csr_from(matrix: &Bound<'_, PyAny>, name: &str) -> PyResult<Csr> {
    let format: Option<String> = matrix.getattr("format").ok().and_then(|f| f.extract().ok());
    if format.as_deref() != Some("csr") {
        return Err(mdp_error(format!(
            "{name}: expected a SciPy CSR matrix (scipy.sparse.csr_matrix or csr_array; \
             convert others with .tocsr())"
        )));
    }
    let shape: (usize, usize) = matrix.getattr("shape")?.extract()?;
    let indptr: PyArrayLike1<'_, i64, AllowTypeChange> = matrix.getattr("indptr")?.extract()?;
    let indices: PyArrayLike1<'_, i64, AllowTypeChange> = matrix.getattr("indices")?.extract()?;
    let data: PyArrayLike1<'_, f64, AllowTypeChange> = matrix.getattr("data")?.extract()?;
    Ok(Csr {
        shape,
        indptr: indptr.as_array().to_vec(),
        indices: indices.as_array().to_vec(),
        data: data.as_array().to_vec(),
    })
}

#[pymethods]
impl PyMdp {
    /// An MDP from the JSON form `stamp mdp` reads: a path (str or os.PathLike) to a file, or the
    /// JSON text itself (a str starting with `{`). Raises `MdpError` with the command's message.
    #[staticmethod]
    #[pyo3(signature = (path_or_text, strict=false))]
    fn from_json(path_or_text: &Bound<'_, PyAny>, strict: bool) -> PyResult<Self> {
        let text_given: Option<String> = path_or_text
            .extract::<String>()
            .ok()
            .filter(|s| s.trim_start().starts_with('{'));
        let (origin, file) = match text_given {
            Some(text) => (TEXT_NAME.to_string(), upstream::parse_json(&text)),
            None => {
                let path: PathBuf = path_or_text.extract()?;
                (path.display().to_string(), upstream::read_json(&path))
            }
        };
        let in_origin = |message: String| format!("{origin}: {message}");
        let file = file.map_err(|e| mdp_error(in_origin(e)))?;
        let (mdp, gamma) =
            upstream::from_json(&file, strict).map_err(|e| mdp_error(in_origin(e)))?;
        Ok(Self {
            mdp,
            not_strict: upstream::from_json(&file, true).err().map(in_origin),
            gamma,
            origin,
        })
    }

    /// An MDP over states 0 … num_states-1 from transition rows `(state, action, next, p,
    /// reward)`: an (n, 5) array-like. The rows of one (state, action) pair form that action
    /// (named by its number); `terminal` lists the terminal states, which take no actions.
    #[staticmethod]
    #[pyo3(signature = (num_states, transitions, terminal=Vec::new(), strict=false))]
    fn from_transitions(
        num_states: usize,
        transitions: PyArrayLike2<'_, f64, AllowTypeChange>,
        terminal: Vec<i64>,
        strict: bool,
    ) -> PyResult<Self> {
        let array = transitions.as_array();
        if array.ncols() != 5 && array.nrows() > 0 {
            return Err(mdp_error(format!(
                "transitions must have 5 columns (state, action, next, p, reward), not {}",
                array.ncols()
            )));
        }
        let rows: Vec<[f64; 5]> = array
            .rows()
            .into_iter()
            .map(|r| std::array::from_fn(|k| r[k]))
            .collect();
        let actions = mdp_arrays::actions_from_rows(num_states, &rows).map_err(mdp_error)?;
        let flags = terminal_flags(num_states, &terminal)?;
        Self::built(num_states, &flags, &actions, strict)
    }

    /// An MDP from SciPy CSR matrices: `transitions` of shape (rows, num_states), one row per
    /// state-action pair, `rewards` of the same shape (reward per stored transition; none stored
    /// means 0), and `row_state[i]`, the state row i belongs to. A state's actions are its rows
    /// in order, named "0", "1", …; `terminal` lists the terminal states.
    #[staticmethod]
    #[pyo3(signature = (transitions, rewards, row_state, terminal=Vec::new(), strict=false))]
    fn from_csr(
        transitions: &Bound<'_, PyAny>,
        rewards: &Bound<'_, PyAny>,
        row_state: PyArrayLike1<'_, i64, AllowTypeChange>,
        terminal: Vec<i64>,
        strict: bool,
    ) -> PyResult<Self> {
        let p = csr_from(transitions, "transitions")?;
        let r = csr_from(rewards, "rewards")?;
        let row_state = row_state.as_array().to_vec();
        let (num_states, actions) =
            mdp_arrays::actions_from_csr(&p, &r, &row_state).map_err(mdp_error)?;
        let flags = terminal_flags(num_states, &terminal)?;
        Self::built(num_states, &flags, &actions, strict)
    }

    /// Solves the MDP, maximising expected discounted reward; the GIL is released meanwhile.
    ///
    /// `solver`: "auto" (backward induction if acyclic, else value iteration), "vi", "gs",
    /// "pi" or "dag". `gamma` defaults to the file's, else 0.95. A solve that reaches
    /// `max_iterations` is returned with `converged` False; a bad gamma, epsilon or solver, or
    /// "dag" on a cyclic MDP, raises `MdpError`, and so does `strict=True` when an action's
    /// probabilities do not sum to 1 (which are otherwise normalised).
    #[pyo3(signature = (solver="auto", gamma=None, epsilon=None, max_iterations=None, strict=false))]
    fn solve(
        &self,
        py: Python<'_>,
        solver: &str,
        gamma: Option<f64>,
        epsilon: Option<f64>,
        max_iterations: Option<usize>,
        strict: bool,
    ) -> PyResult<PyMdpSolution> {
        if let (true, Some(message)) = (strict, &self.not_strict) {
            return Err(mdp_error(message.clone()));
        }
        let gamma = gamma.or(self.gamma).unwrap_or_else(upstream::default_gamma);
        let epsilon = epsilon.unwrap_or_else(upstream::default_epsilon);
        let max_iterations = max_iterations.unwrap_or_else(upstream::default_max_iterations);
        let mdp = &self.mdp;
        let solver = solver.to_owned();
        let result = py.detach(|| upstream::solve(mdp, &solver, gamma, epsilon, max_iterations));
        Ok(PyMdpSolution {
            result: result.map_err(|e| self.prefixed(e))?,
            states: upstream::state_names(&self.mdp),
        })
    }

    /// State names in index order (for arrays: "0", "1", …).
    #[getter]
    fn state_names(&self) -> Vec<String> {
        upstream::state_names(&self.mdp)
    }

    /// Whether each state is terminal, in index order.
    #[getter]
    fn terminal(&self) -> Vec<bool> {
        upstream::terminal_flags(&self.mdp)
    }

    /// Number of states.
    #[getter]
    fn num_states(&self) -> usize {
        upstream::counts(&self.mdp).0
    }

    /// Number of actions over all states.
    #[getter]
    fn num_actions(&self) -> usize {
        upstream::counts(&self.mdp).1
    }

    /// Number of stored transitions.
    #[getter]
    fn num_transitions(&self) -> usize {
        upstream::counts(&self.mdp).2
    }

    /// Whether the MDP has no cycle (so "dag" applies, for any gamma in (0, 1]).
    #[getter]
    fn is_acyclic(&self) -> bool {
        upstream::is_acyclic(&self.mdp)
    }

    /// The discount factor the JSON file gives, if any.
    #[getter]
    fn gamma(&self) -> Option<f64> {
        self.gamma
    }

    fn __repr__(&self) -> String {
        let (states, actions, transitions) = upstream::counts(&self.mdp);
        format!("<stamp.Mdp {states} states, {actions} actions, {transitions} transitions>")
    }
}

/// What `Mdp.solve` found: values, the greedy policy, and how the solver stopped.
#[pyclass(frozen, name = "MdpSolution", module = "stamp")]
pub struct PyMdpSolution {
    result: SolveResult,
    states: Vec<String>,
}

#[pymethods]
impl PyMdpSolution {
    /// V(s) per state index (float64 array; 0 for terminal states).
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        vector(py, &self.result.values)
    }

    /// The greedy action's name per state index; None for terminal states.
    #[getter]
    fn policy(&self) -> Vec<Option<String>> {
        self.result.policy.clone()
    }

    /// Sweeps (value iteration), policy evaluations (policy iteration) or 1 (backward induction).
    #[getter]
    fn iterations(&self) -> usize {
        self.result.iterations
    }

    /// Whether the stopping rule was met within `max_iterations`.
    #[getter]
    fn converged(&self) -> bool {
        self.result.converged
    }

    /// The algorithm that ran: "vi", "gs", "pi" or "dag" (never "auto").
    #[getter]
    fn solver(&self) -> &'static str {
        self.result.solver
    }

    /// span(V_k − V_{k−1}) of the last iteration (0 for backward induction).
    #[getter]
    fn last_span(&self) -> f64 {
        self.result.last_span
    }

    /// State names in index order, as in the MDP.
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.states.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "<stamp.MdpSolution solver={} iterations={} converged={}>",
            self.result.solver,
            self.result.iterations,
            if self.result.converged {
                "True"
            } else {
                "False"
            }
        )
    }
}

/// The solver names `Mdp.solve` accepts, "auto" first.
#[pyfunction]
pub fn solvers() -> Vec<&'static str> {
    upstream::solver_names()
}

/// Adds this file's classes and functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyMdp>()?;
    m.add_class::<PyMdpSolution>()?;
    m.add_function(pyo3::wrap_pyfunction!(solvers, m)?)?;
    Ok(())
}
