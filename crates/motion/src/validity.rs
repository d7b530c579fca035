//! State validity, goal regions and OMPL's discrete motion validator.

use std::collections::VecDeque;
use std::sync::Arc;

use rand::Rng;

use crate::space::StateSpace;
use crate::subspace::Subspace;

/// Decides whether a full robot state is valid (collision-free, within constraints).
pub trait StateValidityChecker: Send + Sync {
    /// Whether `full_state` is valid.
    fn is_valid(&self, full_state: &[f64]) -> bool;
}

/// A validity checker given by a closure.
#[derive(Debug, Clone, Copy)]
pub struct ValidityFn<F>(pub F);

impl<F: Fn(&[f64]) -> bool + Send + Sync> StateValidityChecker for ValidityFn<F> {
    fn is_valid(&self, full_state: &[f64]) -> bool {
        (self.0)(full_state)
    }
}

impl<T: StateValidityChecker + ?Sized> StateValidityChecker for Box<T> {
    fn is_valid(&self, full_state: &[f64]) -> bool {
        (**self).is_valid(full_state)
    }
}

impl<T: StateValidityChecker + ?Sized> StateValidityChecker for Arc<T> {
    fn is_valid(&self, full_state: &[f64]) -> bool {
        (**self).is_valid(full_state)
    }
}

/// A set of goal states over full robot states that can be sampled (OMPL's
/// `GoalSampleableRegion`).
pub trait GoalRegion: Send + Sync {
    /// Whether `full_state` is in the goal region.
    fn is_satisfied(&self, full_state: &[f64]) -> bool;
    /// Draws a goal state. `full_state_out` arrives filled with the start state; the sampler
    /// overwrites the moving components. Returns `false` if it could not produce a sample.
    fn sample(&self, rng: &mut dyn Rng, full_state_out: &mut [f64]) -> bool;
    /// Distance from `full_state` to the region, if the region can tell.
    fn distance_to_goal(&self, _full_state: &[f64]) -> Option<f64> {
        None
    }
    /// How many samples are worth drawing in total (OMPL's `maxSampleCount`): 1 for a single
    /// state, unbounded for a region.
    fn max_sample_count(&self) -> u64 {
        u64::MAX
    }
}

impl<T: GoalRegion + ?Sized> GoalRegion for Box<T> {
    fn is_satisfied(&self, full_state: &[f64]) -> bool {
        (**self).is_satisfied(full_state)
    }
    fn sample(&self, rng: &mut dyn Rng, full_state_out: &mut [f64]) -> bool {
        (**self).sample(rng, full_state_out)
    }
    fn distance_to_goal(&self, full_state: &[f64]) -> Option<f64> {
        (**self).distance_to_goal(full_state)
    }
    fn max_sample_count(&self) -> u64 {
        (**self).max_sample_count()
    }
}

impl<T: GoalRegion + ?Sized> GoalRegion for Arc<T> {
    fn is_satisfied(&self, full_state: &[f64]) -> bool {
        (**self).is_satisfied(full_state)
    }
    fn sample(&self, rng: &mut dyn Rng, full_state_out: &mut [f64]) -> bool {
        (**self).sample(rng, full_state_out)
    }
    fn distance_to_goal(&self, full_state: &[f64]) -> Option<f64> {
        (**self).distance_to_goal(full_state)
    }
    fn max_sample_count(&self) -> u64 {
        (**self).max_sample_count()
    }
}

/// A single goal state with a tolerance, measured on the moving components (OMPL's `GoalState`).
#[derive(Debug, Clone)]
pub struct GoalState<S> {
    subspace: Subspace<S>,
    target: Vec<f64>,
    tolerance: f64,
}

impl<S: StateSpace> GoalState<S> {
    /// The goal `target` (moving components only, subspace order) reached within `tolerance`.
    pub fn new(subspace: Subspace<S>, target: Vec<f64>, tolerance: f64) -> Self {
        GoalState {
            subspace,
            target,
            tolerance,
        }
    }

    /// The target's moving components.
    pub fn target(&self) -> &[f64] {
        &self.target
    }
}

impl<S: StateSpace> GoalRegion for GoalState<S> {
    fn is_satisfied(&self, full_state: &[f64]) -> bool {
        self.distance_to_goal(full_state)
            .is_some_and(|d| d <= self.tolerance)
    }
    fn sample(&self, _rng: &mut dyn Rng, full_state_out: &mut [f64]) -> bool {
        if self.target.len() != self.subspace.moving().len()
            || full_state_out.len() != self.subspace.full_dimension()
        {
            return false;
        }
        self.subspace.embed(&self.target, full_state_out);
        true
    }
    fn distance_to_goal(&self, full_state: &[f64]) -> Option<f64> {
        if full_state.len() != self.subspace.full_dimension()
            || self.target.len() != self.subspace.moving().len()
        {
            return None;
        }
        let projected = self.subspace.projected(full_state);
        Some(self.subspace.space().distance(&projected, &self.target))
    }
    fn max_sample_count(&self) -> u64 {
        1
    }
}

/// A goal region given by two closures: membership and sampling.
pub struct GoalFn<Sat, Samp> {
    satisfied: Sat,
    sampler: Samp,
}

impl<Sat, Samp> GoalFn<Sat, Samp>
where
    Sat: Fn(&[f64]) -> bool + Send + Sync,
    Samp: Fn(&mut dyn Rng, &mut [f64]) -> bool + Send + Sync,
{
    /// A region that contains `satisfied` states and is sampled by `sampler` (same contract as
    /// [`GoalRegion::sample`]).
    pub fn new(satisfied: Sat, sampler: Samp) -> Self {
        GoalFn { satisfied, sampler }
    }
}

impl<Sat, Samp> GoalRegion for GoalFn<Sat, Samp>
where
    Sat: Fn(&[f64]) -> bool + Send + Sync,
    Samp: Fn(&mut dyn Rng, &mut [f64]) -> bool + Send + Sync,
{
    fn is_satisfied(&self, full_state: &[f64]) -> bool {
        (self.satisfied)(full_state)
    }
    fn sample(&self, rng: &mut dyn Rng, full_state_out: &mut [f64]) -> bool {
        (self.sampler)(rng, full_state_out)
    }
}

/// OMPL's `DiscreteMotionValidator`: a motion is valid if the states along it, spaced at most
/// `resolution × maximum_extent` apart, are valid. The end state is checked first, then interior
/// states in bisection order; the start state is assumed valid.
#[derive(Debug, Clone)]
pub struct MotionValidator {
    longest_valid_segment: f64,
    queue: VecDeque<(usize, usize)>,
    scratch: Vec<f64>,
}

impl MotionValidator {
    /// A validator for `space` at `resolution` (a fraction of the maximum extent, > 0).
    pub fn new(space: &dyn StateSpace, resolution: f64) -> Self {
        MotionValidator {
            longest_valid_segment: resolution * space.maximum_extent(),
            queue: VecDeque::new(),
            scratch: vec![0.0; space.dimension()],
        }
    }

    /// Longest segment length checked without an interior state.
    pub fn longest_valid_segment(&self) -> f64 {
        self.longest_valid_segment
    }

    /// Number of segments a motion of length `distance` is divided into (at least 1).
    pub fn segment_count(&self, distance: f64) -> usize {
        ((distance / self.longest_valid_segment).ceil() as usize).max(1)
    }

    /// Checks the motion `a → b` with `is_valid` on the interpolated states.
    pub fn check_motion(
        &mut self,
        space: &dyn StateSpace,
        a: &[f64],
        b: &[f64],
        mut is_valid: impl FnMut(&[f64]) -> bool,
    ) -> bool {
        if !is_valid(b) {
            return false;
        }
        let segments = self.segment_count(space.distance(a, b));
        if segments < 2 {
            return true;
        }
        self.queue.clear();
        self.queue.push_back((1, segments - 1));
        while let Some((first, last)) = self.queue.pop_front() {
            let mid = (first + last) / 2;
            space.interpolate(a, b, mid as f64 / segments as f64, &mut self.scratch);
            if !is_valid(&self.scratch) {
                return false;
            }
            if first < mid {
                self.queue.push_back((first, mid - 1));
            }
            if last > mid {
                self.queue.push_back((mid + 1, last));
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::RealVectorSpace;
    use rand::SeedableRng;

    #[test]
    fn motion_validator_checks_end_first_then_bisects_every_interior_state() {
        let space = RealVectorSpace::bounded(&[(0.0, 1.0)]).expect("valid");
        let mut v = MotionValidator::new(&space, 0.125);
        let mut seen = Vec::new();
        assert!(v.check_motion(&space, &[0.0], &[1.0], |s| {
            seen.push(s[0]);
            true
        }));
        assert_eq!(seen[0], 1.0);
        assert_eq!(seen[1], 0.5);
        let mut sorted = seen.clone();
        sorted.sort_by(f64::total_cmp);
        let expected: Vec<f64> = (1..=8).map(|i| i as f64 / 8.0).collect();
        assert_eq!(sorted, expected);
    }

    #[test]
    fn motion_validator_rejects_an_interior_obstacle() {
        let space = RealVectorSpace::bounded(&[(0.0, 1.0)]).expect("valid");
        let mut v = MotionValidator::new(&space, 0.01);
        assert!(!v.check_motion(&space, &[0.0], &[1.0], |s| {
            !(0.3005..0.3105).contains(&s[0])
        }));
        // A coarse validator steps over the thin obstacle: resolution matters.
        let mut coarse = MotionValidator::new(&space, 0.5);
        assert!(coarse.check_motion(&space, &[0.0], &[1.0], |s| {
            !(0.3005..0.3105).contains(&s[0])
        }));
    }

    #[test]
    fn goal_state_samples_its_target_into_the_moving_components() {
        let space = RealVectorSpace::bounded(&[(-1.0, 1.0)]).expect("valid");
        let sub = Subspace::new(space, vec![1], 3).expect("valid");
        let goal = GoalState::new(sub, vec![0.5], 0.1);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut s = [7.0, 0.0, 9.0];
        assert!(goal.sample(&mut rng, &mut s));
        assert_eq!(s, [7.0, 0.5, 9.0]);
        assert!(goal.is_satisfied(&[0.0, 0.45, 0.0]));
        assert!(!goal.is_satisfied(&[0.0, 0.3, 0.0]));
        assert!(!goal.is_satisfied(&[0.0, 0.5]));
        assert_eq!(goal.max_sample_count(), 1);
        let f = GoalFn::new(
            |s: &[f64]| s[0] > 0.0,
            |_: &mut dyn Rng, s: &mut [f64]| {
                s[0] = 1.0;
                true
            },
        );
        let mut t = [0.0];
        assert!(f.sample(&mut rng, &mut t) && f.is_satisfied(&t));
    }
}
