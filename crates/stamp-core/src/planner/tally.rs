//! What each call of TMM-MotionPlan adds to the run's tallies per TMM edge (which every run
//! keeps, for its [`RunActivity`](crate::explain::RunActivity)) and, when kept, to its run log;
//! and how edges are named there.

use super::{Run, RunError};
use crate::runlog::{EdgeName, NoPlanReason, SelectorView, SliceOutcome, SliceRecord};
use std::collections::BTreeSet;
use tmm_graph::EdgeId;

/// What one call of TMM-MotionPlan came to.
#[derive(Debug, Clone, Copy)]
pub(super) enum Tried {
    /// A plan is recorded (found now, or earlier from the same start).
    Plan,
    /// No plan, for this reason.
    NoPlan(NoPlanReason),
    /// The edge is infeasible from the start: this group (a layout index) blocks it.
    Infeasible(usize),
}

/// A proposal as the run log shows it: its edges and what the selector read it from.
pub(super) struct Shown {
    pub(super) proposal: Vec<EdgeName>,
    pub(super) view: Option<SelectorView>,
}

/// What planning one TMM edge has cost and shown over a run, from every start state.
#[derive(Debug, Clone, Default)]
pub(super) struct EdgeTally {
    /// Planner slices run.
    pub(super) slices: u64,
    /// Budget charged.
    pub(super) time: f64,
    /// Plans found.
    pub(super) plans: u64,
    /// Slices in which no valid goal state was sampled.
    pub(super) goal_sampling: u64,
    /// Plans found and then rejected by the final check.
    pub(super) rejected: u64,
    /// Start states it was first tried from.
    pub(super) starts: u64,
    /// Groups (layout indices) that made it infeasible from some start.
    pub(super) infeasible: BTreeSet<usize>,
}

/// Why an edge is infeasible from a start, in words: `group` is held by the edge's option and
/// its value at the start violates the target vertex's constraint.
pub(super) fn infeasible_reason(group: &str) -> String {
    format!("{group} target unreachable without moving {group}")
}

impl Run<'_> {
    /// TMM-MotionPlan, tallied and logged: true when a plan is now recorded.
    pub(super) fn plan_logged(
        &mut self,
        edge: EdgeId,
        start: &[f64],
        retry: bool,
        shown: &Option<Shown>,
    ) -> Result<bool, RunError> {
        let (time, slices) = (self.time_spent, self.metrics.slices);
        let tried = self.motion_plan(edge, start)?;
        let spent = self.time_spent - time;
        let sliced = self.metrics.slices - slices;
        let tally = &mut self.tally[edge.index()];
        tally.time += spent;
        tally.slices += sliced;
        match tried {
            Tried::Plan if sliced > 0 => tally.plans += 1,
            Tried::Plan => {}
            Tried::NoPlan(NoPlanReason::GoalSampling) => tally.goal_sampling += 1,
            Tried::NoPlan(NoPlanReason::RejectedAtValidation) => tally.rejected += 1,
            Tried::NoPlan(NoPlanReason::Searching) => {}
            Tried::Infeasible(group) => {
                tally.infeasible.insert(group);
            }
        }
        if let Some(shown) = shown {
            let record = self.slice_record(edge, start, retry, tried, spent, shown);
            self.log.get_or_insert_with(Vec::new).push(record);
        }
        Ok(matches!(tried, Tried::Plan))
    }

    /// The run log's record of a call of TMM-MotionPlan that has just returned `tried`.
    fn slice_record(
        &self,
        edge: EdgeId,
        start: &[f64],
        retry: bool,
        tried: Tried,
        spent: f64,
        shown: &Shown,
    ) -> SliceRecord {
        let tally = &self.tally[edge.index()];
        SliceRecord {
            index: self.log.as_ref().map_or(0, Vec::len),
            slice: self.metrics.slices,
            selection: self.metrics.selections,
            proposal: shown.proposal.clone(),
            edge: self.edge_name(edge),
            retry,
            outcome: self.slice_outcome(edge, start, tried),
            spent,
            edge_time: tally.time,
            edge_attempts: tally.slices,
            run_time: self.time_spent,
            selector: shown.view.clone(),
        }
    }

    /// What the run log shows of `tried`: the plan recorded for `edge` from `start`, why there
    /// is none, or which group makes the edge infeasible from there.
    fn slice_outcome(&self, edge: EdgeId, start: &[f64], tried: Tried) -> SliceOutcome {
        match tried {
            Tried::Plan => {
                let plan = self.plan_of(edge, start);
                let states = plan.map(|p| p.states.clone()).unwrap_or_default();
                SliceOutcome::Plan {
                    probability: plan.map_or(0.0, |p| p.probability),
                    length: plan.map_or(0.0, |p| p.length),
                    base_path: states.iter().map(|s| [s[0], s[1], s[2]]).collect(),
                    states,
                }
            }
            Tried::NoPlan(reason) => SliceOutcome::NoPlan { reason },
            Tried::Infeasible(group) => {
                let group = self.layouts[group].name.clone();
                SliceOutcome::Infeasible {
                    reason: infeasible_reason(&group),
                    group,
                }
            }
        }
    }

    /// `edge` named by its task vertices and option.
    pub(super) fn edge_name(&self, edge: EdgeId) -> EdgeName {
        let graph = self.tmm.task_graph();
        let name = |v| graph.name(v).unwrap_or_default().to_string();
        match self.tmm.edge(edge) {
            Some(e) => EdgeName {
                from: name(e.from()),
                to: name(e.to()),
                option: e.option().name(self.tmm.catalog()),
            },
            None => EdgeName {
                from: String::new(),
                to: String::new(),
                option: format!("edge {edge:?}"),
            },
        }
    }

    /// `edge` in one line, for traces and error messages.
    pub(super) fn edge_label(&self, edge: EdgeId) -> String {
        self.tmm
            .edge_label(edge)
            .unwrap_or_else(|| format!("edge {edge:?}"))
    }
}
