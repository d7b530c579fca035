//! What one run of Algorithm 1 reports: the paper's metrics and the validated solution.

use crate::explain::{Explanation, RunActivity};
use crate::runlog::SliceRecord;
use serde::Serialize;

pub use crate::select::SelectorKind;

/// The paper's per-run measurements (Tables I–IV) and a few more.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// Seconds spent planning motions (measured wall-clock, in every budget mode).
    pub time: f64,
    /// Megabytes held by exploration data structures (trees and their indices) at the end.
    pub mem: f64,
    /// Milliseconds spent in `SelectPossibleTaskPath` over the whole run.
    pub pct: f64,
    /// Length of the solution: the sum of its plans' lengths, each in its own space's metric.
    /// `None` when there is no solution.
    pub length: Option<f64>,
    /// Length-weighted probability of feasibility of the solution; `None` without a solution.
    /// The paper's metric: a mean of the plans' probabilities, not a chance of success.
    pub prob: Option<f64>,
    /// The product of the solution's plans' probabilities of feasibility: the chance that every
    /// plan executes if their failures are independent. `None` without a solution. A different
    /// quantity from `prob` (for plans of 0.5 and 0.5, `prob` is 0.5 and this 0.25).
    pub success_probability: Option<f64>,
    /// `success_probability` with each plan's probability multiplied by its option's prior
    /// m(e) (arm-only, base-only or mixed), the T of Eq. 1 along the solution; `None` without a
    /// solution.
    pub success_probability_with_priors: Option<f64>,
    /// Motion-planning slices run (calls of TMM-MotionPlan, including SelectEdge retries).
    pub slices: u64,
    /// Whether the solution is the best complete chain of plans found, returned at MaxT
    /// because the selector accepted no proposal, rather than an accepted proposal.
    pub fallback: bool,
    /// Distinct TMM edges that were planned at least once (or found infeasible).
    pub edges_tried: u64,
    /// Motion plans found and recorded.
    pub plans_found: u64,
    /// Calls of `SelectPossibleTaskPath`.
    pub selections: u64,
    /// `prob` with each plan's probability multiplied by its option's prior m(e) (arm-only,
    /// base-only or mixed): Σ m(e)·Prob(u)·Length(u) / Σ Length(u), the same length weighting
    /// as `prob`; `None` without a solution.
    pub prob_with_priors: Option<f64>,
    /// Calls of `SelectPossibleTaskPath` that proposed a different task path (sequence of TMM
    /// edges) from the previous call's proposal; the first proposal does not count.
    pub reroutes: u64,
    /// Milliseconds `SelectPossibleTaskPath` would have spent over the whole run had every call
    /// of an MDP selector built its MDP afresh and solved it by value iteration from scratch,
    /// as the paper did (measured beside the run's own incremental solve, whose decisions the
    /// run keeps). `None` unless asked for (`RunOverrides::value_iteration_pct`), and for a
    /// selector without an MDP.
    pub pct_value_iteration: Option<f64>,
}

/// One motion plan of a solution, for one TMM edge.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolutionEdge {
    /// Task vertex the plan starts in.
    pub from: String,
    /// Task vertex the plan ends in.
    pub to: String,
    /// The joint groups planned in (Space(e)).
    pub space: Vec<String>,
    /// The full-state joints those groups move.
    pub moved_joints: Vec<String>,
    /// Full robot states, in the solution's `joint_names` order.
    pub states: Vec<Vec<f64>>,
    /// The plan's probability of feasibility (darkest map value touched).
    pub probability: f64,
    /// The plan's length in its space's metric.
    pub length: f64,
}

/// A validated solution: plans that execute in sequence from the initial state to a goal.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Solution {
    /// Names of the full-state coordinates, in state order.
    pub joint_names: Vec<String>,
    /// The robot's initial state.
    pub initial_state: Vec<f64>,
    /// The plans, in execution order.
    pub edges: Vec<SolutionEdge>,
}

impl Solution {
    /// The base (x, y) positions along the whole solution, for drawing.
    pub fn base_path(&self) -> Vec<[f64; 2]> {
        self.edges
            .iter()
            .flat_map(|e| e.states.iter().map(|s| [s[0], s[1]]))
            .collect()
    }

    /// The names of the task vertices the solution passes, root first.
    pub fn task_path(&self) -> Vec<&str> {
        let mut names: Vec<&str> = self
            .edges
            .first()
            .map(|e| e.from.as_str())
            .into_iter()
            .collect();
        names.extend(self.edges.iter().map(|e| e.to.as_str()));
        names
    }
}

/// Everything one run of Algorithm 1 reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunReport {
    /// The selector used.
    pub selector: SelectorKind,
    /// The random seed of the run.
    pub seed: u64,
    /// The measurements.
    pub metrics: Metrics,
    /// The solution, or `None` when MaxT ran out first.
    pub solution: Option<Solution>,
    /// The run log, one record per call of TMM-MotionPlan, when the run was asked to keep it
    /// (`RunOverrides::record_slices`); empty otherwise, and then left out of the JSON.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub slices: Vec<SliceRecord>,
    /// What planning each task edge and option cost and showed, for [`RunReport::explanation`];
    /// not part of the JSON (the explanation is).
    #[serde(skip)]
    pub activity: RunActivity,
}

impl RunReport {
    /// Why the run found no solution: the most promising partial route, and per task edge the
    /// options tried with their slices, time, plans, infeasible marks and goal-sampling
    /// failures. `None` for a run with a solution.
    pub fn explanation(&self) -> Option<Explanation> {
        self.solution.is_none().then(|| self.activity.explanation())
    }

    /// The report as `stamp solve --json` prints it: serde_json's pretty form with a trailing
    /// newline, and for a run without a solution its [`RunReport::explanation`] as
    /// `"explanation"`. The report goes through a `serde_json::Value` first, whose maps keep
    /// their keys sorted, so every object's keys come out in alphabetical order.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        let mut value = serde_json::to_value(self)?;
        if let (Some(explanation), Some(object)) = (self.explanation(), value.as_object_mut()) {
            object.insert("explanation".into(), serde_json::to_value(explanation)?);
        }
        let mut json = serde_json::to_string_pretty(&value)?;
        json.push('\n');
        Ok(json)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(solution: Option<Solution>) -> RunReport {
        RunReport {
            selector: SelectorKind::Mdp,
            seed: 7,
            metrics: Metrics {
                time: 0.5,
                mem: 0.25,
                pct: 1.0,
                length: None,
                prob: None,
                success_probability: None,
                success_probability_with_priors: None,
                slices: 3,
                fallback: false,
                edges_tried: 1,
                plans_found: 0,
                selections: 2,
                prob_with_priors: None,
                reroutes: 0,
                pct_value_iteration: None,
            },
            solution,
            slices: Vec::new(),
            activity: RunActivity::default(),
        }
    }

    #[test]
    fn a_run_without_a_solution_carries_its_explanation() {
        let json = report(None).to_json().unwrap();
        assert!(json.ends_with("}\n"), "{json}");
        let value: serde_json::Value = serde_json::from_str(&json).unwrap();
        assert_eq!(value["solution"], serde_json::Value::Null);
        assert_eq!(value["explanation"]["slices"], 0);
        let keys: Vec<&String> = value.as_object().unwrap().keys().collect();
        assert_eq!(
            keys,
            ["explanation", "metrics", "seed", "selector", "solution"]
        );
    }

    #[test]
    fn a_run_with_a_solution_has_no_explanation() {
        let solution = Solution {
            joint_names: vec!["x".into()],
            initial_state: vec![0.0],
            edges: Vec::new(),
        };
        let json = report(Some(solution)).to_json().unwrap();
        let value: serde_json::Value = serde_json::from_str(&json).unwrap();
        assert!(value.get("explanation").is_none(), "{json}");
        assert_eq!(value["solution"]["joint_names"][0], "x");
    }
}
