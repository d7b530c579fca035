//! TMM-MotionPlan: one slice of the planner of an (edge, start state), set up the first time
//! the edge is planned from there, charged to the run's budget.

use super::attempt::{Attempt, AttemptKey, Path, state_key};
use super::goal::EdgeGoal;
use super::records::Note;
use super::tally::Tried;
use super::validity::RobotValidity;
use super::{Run, RunError};
use crate::problem::BudgetMode;
use crate::runlog::NoPlanReason;
use motion::space::StateSpace;
use motion::{Budget, PlanError, RrtConnect, RrtConnectSettings};
use rand::RngExt;
use std::time::{Duration, Instant};
use tmm_graph::EdgeId;

impl Run<'_> {
    /// TMM-MotionPlan: one slice on `edge` from `start` (none if the edge is infeasible from
    /// there or already planned), and what came of it.
    pub(super) fn motion_plan(&mut self, edge: EdgeId, start: &[f64]) -> Result<Tried, RunError> {
        let attempt_key = (edge, state_key(start));
        if !self.attempts.contains_key(&attempt_key)
            && let Some(group) = self.start_attempt(&attempt_key, start)?
        {
            return Ok(Tried::Infeasible(group));
        }
        match self.attempts.get(&attempt_key) {
            Some(Attempt::Planning(_, None)) => {}
            Some(Attempt::Planning(_, Some(_))) => return Ok(Tried::Plan),
            Some(Attempt::Infeasible(group)) => return Ok(Tried::Infeasible(*group)),
            None => return Ok(Tried::NoPlan(NoPlanReason::Searching)),
        }
        let path = match self.plan_slice(&attempt_key)? {
            Ok(path) => path,
            Err(reason) => return Ok(Tried::NoPlan(reason)),
        };
        let Some(path) = self.final_check(&attempt_key, path) else {
            return Ok(Tried::NoPlan(NoPlanReason::RejectedAtValidation));
        };
        self.record_plan(&attempt_key, path)?;
        Ok(Tried::Plan)
    }

    /// The first time `edge` is planned from `start`: a planner for it, or, if the edge's goal
    /// set is empty from there, the note that it is infeasible, and the group that makes it so.
    fn start_attempt(
        &mut self,
        attempt_key: &AttemptKey,
        start: &[f64],
    ) -> Result<Option<usize>, RunError> {
        let edge = attempt_key.0;
        let e = self
            .tmm
            .edge(edge)
            .expect("selected edges belong to the TMM");
        let (to, option) = (e.to(), e.option_index());
        self.metrics.edges_tried += 1;
        self.tally[edge.index()].starts += 1;
        if let Some(group) = self.blocking_group(edge, start) {
            self.note_blocked(attempt_key.clone(), group)?;
            return Ok(Some(group));
        }
        let region = self
            .tmm
            .task_graph()
            .payload(to)
            .expect("vertex of the TMM")
            .clone();
        let moving = &self.moving_groups[option];
        let subspace = self.subspaces[option].clone();
        let checker = RobotValidity::new(
            self.problem.robot.clone(),
            self.problem.scene.clone(),
            Some(subspace.moving()),
        );
        let goal = EdgeGoal::new(region, self.layouts.clone(), moving.clone());
        let p = &self.problem.parameters;
        let settings = RrtConnectSettings {
            range: Some(p.range_fraction * subspace.space().maximum_extent()),
            resolution: p.resolution,
            seed: self.rng.random(),
            ..RrtConnectSettings::default()
        };
        let mut planner = RrtConnect::new(subspace, checker, goal, start.to_vec(), settings)
            .map_err(|source| RunError::Planner {
                edge: self.edge_label(edge),
                source,
            })?;
        let si = planner.space_information_mut();
        si.set_counting(p.segment_counting);
        if let Some(check) = self.sphere_checks.get(option) {
            si.set_motion_validator(Box::new(check.clone()));
        }
        self.attempts.insert(
            attempt_key.clone(),
            Attempt::Planning(Box::new(planner), None),
        );
        Ok(None)
    }

    /// The first group that `edge`'s option holds and that lies outside its target's
    /// constraint in `start`: if any, the edge is infeasible from there.
    pub(super) fn blocking_group(&self, edge: EdgeId, start: &[f64]) -> Option<usize> {
        let e = self.tmm.edge(edge).expect("edge of the TMM");
        let region = self
            .tmm
            .task_graph()
            .payload(e.to())
            .expect("vertex of the TMM");
        region.blocking_group(&self.layouts, &self.moving_groups[e.option_index()], start)
    }

    /// Notes the attempt's edge infeasible from its start, `group` lying outside the target.
    pub(super) fn note_blocked(
        &mut self,
        attempt_key: AttemptKey,
        group: usize,
    ) -> Result<(), RunError> {
        self.book.note(
            &mut self.tmm,
            attempt_key.0,
            &attempt_key.1,
            Note::Infeasible,
        )?;
        self.attempts
            .insert(attempt_key, Attempt::Infeasible(group));
        Ok(())
    }

    /// One slice of the attempt's planner, charged to the run and noted: the path it found, or
    /// why it found none.
    fn plan_slice(
        &mut self,
        attempt_key: &AttemptKey,
    ) -> Result<Result<Path, NoPlanReason>, RunError> {
        let edge = attempt_key.0;
        // The last slice is cut to what is left of MaxT: in iteration mode, to that fraction of
        // the iterations, so a run never charges more than MaxT.
        let slice = self.dt.min(self.max_time - self.time_spent).max(0.0);
        let budget = match self.budget {
            BudgetMode::WallClock => Budget::Time(Duration::from_secs_f64(slice)),
            BudgetMode::Iterations(n) => Budget::Iterations(sliced_iterations(n, slice / self.dt)),
        };
        let Some(Attempt::Planning(planner, _)) = self.attempts.get_mut(attempt_key) else {
            return Ok(Err(NoPlanReason::Searching));
        };
        let started = Instant::now();
        let outcome = planner.solve(budget);
        let elapsed = started.elapsed();
        self.motion_time += elapsed;
        self.metrics.slices += 1;
        let charged = match self.budget {
            BudgetMode::WallClock => elapsed.as_secs_f64(),
            BudgetMode::Iterations(_) => slice,
        };
        self.time_spent += charged;
        self.book
            .note(&mut self.tmm, edge, &attempt_key.1, Note::Attempt(charged))?;
        match outcome {
            Ok(outcome) => Ok(outcome.path.ok_or(NoPlanReason::Searching)),
            // No valid goal sample yet (e.g. most of the region is blocked): a failed slice; the
            // planner keeps drawing goal samples on the next one.
            Err(PlanError::GoalSamplingFailed { .. }) => Ok(Err(NoPlanReason::GoalSampling)),
            Err(source) => Err(RunError::Planner {
                edge: self.edge_label(edge),
                source,
            }),
        }
    }
}

/// The iterations of a slice cut to `fraction` of Δt: at least one, so every slice makes progress.
fn sliced_iterations(per_slice: u64, fraction: f64) -> u64 {
    if fraction >= 1.0 {
        per_slice
    } else {
        ((per_slice as f64 * fraction).ceil() as u64).clamp(1, per_slice)
    }
}
