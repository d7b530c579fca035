//! RecordSolution: a found plan's final check at the validation resolution, and its record
//! with its length and probability of feasibility.

use super::attempt::{Attempt, AttemptKey, EdgePlanner, Path, RecordedPlan};
use super::records::Note;
use super::sphere_check::SphereMotionCheck;
use super::validity::RobotValidity;
use super::{Run, RunError};
use motion::Resolution;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

impl Run<'_> {
    /// RecordSolution keeps only plans that survive the final check (full collision checks at
    /// the validation resolution): discrete motion checks can step over a thin collision.
    /// Shortcuts hug obstacles, so the plan is simplified at that resolution too, and the
    /// planner's own path is the fallback when the simplified one still fails. When neither
    /// passes, a fresh planner (new seed) takes over this (edge, start) on the next slice.
    pub(super) fn final_check(&mut self, attempt_key: &AttemptKey, path: Path) -> Option<Path> {
        let edge = attempt_key.0;
        let fine = crate::validate::validation_resolution(&self.problem.parameters);
        let full = RobotValidity::new(self.problem.robot.clone(), self.problem.scene.clone(), None);
        let swept = self.problem.parameters.swept_check;
        let passes = |path: &[Vec<f64>], planner: &EdgePlanner| {
            motion::check_path(planner.space_information().subspace(), &full, path, fine).is_ok()
                && (!swept || crate::validate::swept_free(self.problem, path).is_ok())
        };
        let option = self.tmm.edge(edge).map(|e| e.option_index());
        let sphere_check = option.and_then(|o| self.sphere_checks.get(o));
        let Some(Attempt::Planning(planner, _)) = self.attempts.get_mut(attempt_key) else {
            return None;
        };
        let mut candidates = Vec::with_capacity(2);
        if self.problem.parameters.simplify && path.len() > 2 {
            let started = Instant::now();
            let mut rng = ChaCha8Rng::seed_from_u64(self.seed ^ ((edge.index() as u64) << 32));
            let mut simplified = path.clone();
            simplify_at(planner, fine, sphere_check, &mut simplified, &mut rng);
            self.motion_time += started.elapsed();
            candidates.push(simplified);
        }
        candidates.push(path);
        let found = candidates.into_iter().find(|p| passes(p, planner));
        if found.is_none() {
            tracing::debug!(
                edge = %self.edge_label(edge),
                "plan rejected at the validation resolution"
            );
            self.attempts.remove(attempt_key);
        }
        found
    }

    /// RecordSolution: the plan with its length and its probability of feasibility, in the
    /// attempt and the records.
    pub(super) fn record_plan(
        &mut self,
        attempt_key: &AttemptKey,
        path: Path,
    ) -> Result<(), RunError> {
        let edge = attempt_key.0;
        let probability = self
            .problem
            .feasibility
            .plan_probability(&path)
            .map_err(|source| RunError::Feasibility {
                edge: self.edge_label(edge),
                source,
            })?
            .get();
        let Some(Attempt::Planning(planner, recorded)) = self.attempts.get_mut(attempt_key) else {
            return Ok(());
        };
        let length = planner.space_information().path_length(&path);
        *recorded = Some(RecordedPlan {
            states: path,
            probability,
            length,
        });
        self.metrics.plans_found += 1;
        self.book.note(
            &mut self.tmm,
            edge,
            &attempt_key.1,
            Note::Plan(probability, length),
        )?;
        Ok(())
    }
}

/// Simplifies `path` with `planner`'s checks at the validation resolution `fine`, then puts the
/// planning resolution back. A sphere check is replaced by one at `fine` meanwhile: a motion
/// validator set by the user does not follow the planner's resolution.
fn simplify_at(
    planner: &mut EdgePlanner,
    fine: Resolution,
    sphere_check: Option<&SphereMotionCheck>,
    path: &mut Path,
    rng: &mut ChaCha8Rng,
) {
    let si = planner.space_information_mut();
    let planning = si.resolution();
    let validated = "the problem's resolution was validated";
    si.set_resolution(fine.fraction).expect(validated);
    if let Some(check) = sphere_check {
        si.set_motion_validator(Box::new(check.with_resolution(si.space(), fine)));
    }
    si.simplify(path, rng, 5);
    si.set_resolution(planning).expect(validated);
    if let Some(check) = sphere_check {
        si.set_motion_validator(Box::new(check.clone()));
    }
}
