//! State validity, goal regions and OMPL's discrete motion validator.

use std::collections::VecDeque;
use std::sync::Arc;

use rand::Rng;

use crate::space::{StateSpace, segments_of};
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

/// A boxed or shared goal region is a goal region: planners hold goals behind either pointer.
macro_rules! forward_goal_region {
    ($($pointer:ident),+) => {$(
        impl<T: GoalRegion + ?Sized> GoalRegion for $pointer<T> {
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
    )+};
}

forward_goal_region!(Box, Arc);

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

/// How a motion is divided into the states a [`MotionValidator`] checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SegmentCounting {
    /// OMPL's `validSegmentCount` (the default): every component of a compound space, and the
    /// translation and rotation of SE(2), is divided by its own longest valid segment (the
    /// resolution times its own maximum extent), and the motion gets the largest of those
    /// counts, so no component steps further than its own longest valid segment.
    #[default]
    PerComponent,
    /// The whole space's distance divided by the resolution times the whole space's maximum
    /// extent. Cheaper, but a component can step much further than its own share: on an office
    /// floor a pure base rotation is checked only every few tenths of a radian.
    WholeSpace,
}

impl SegmentCounting {
    /// Every rule, in a stable order.
    pub const ALL: [SegmentCounting; 2] = [Self::PerComponent, Self::WholeSpace];

    /// The rule's name in files and on command lines.
    pub fn name(self) -> &'static str {
        match self {
            Self::PerComponent => "per-component",
            Self::WholeSpace => "whole-space",
        }
    }

    /// The rule named `name`, if any.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    /// Into how many segments (at least 1) the motion `a → b` in `space` is divided at
    /// `resolution` (a fraction of maximum extents).
    pub fn count(self, space: &dyn StateSpace, a: &[f64], b: &[f64], resolution: f64) -> usize {
        match self {
            Self::PerComponent => space.valid_segment_count(a, b, resolution),
            Self::WholeSpace => {
                segments_of(space.distance(a, b), resolution * space.maximum_extent())
            }
        }
    }
}

/// A motion-validation resolution: the fraction of maximum extents and how motions are counted.
/// A bare `f64` converts into the fraction with OMPL's per-component counting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolution {
    /// The longest valid segment as a fraction of each counted space's maximum extent.
    pub fraction: f64,
    /// How a motion is divided into segments.
    pub counting: SegmentCounting,
}

impl From<f64> for Resolution {
    fn from(fraction: f64) -> Self {
        Resolution {
            fraction,
            counting: SegmentCounting::default(),
        }
    }
}

/// OMPL's `DiscreteMotionValidator`: a motion is valid if the states along it, divided into
/// segments by [`SegmentCounting`] at a resolution (a fraction of maximum extents), are valid.
/// The end state is checked first, then interior states in bisection order; the start state is
/// assumed valid.
#[derive(Debug, Clone)]
pub struct MotionValidator {
    resolution: f64,
    counting: SegmentCounting,
    /// Per component of the space, its own fraction (empty: every component at `resolution`).
    components: Vec<f64>,
    queue: VecDeque<(usize, usize)>,
    scratch: Vec<f64>,
}

impl MotionValidator {
    /// A validator for `space` at `resolution` (a fraction of the maximum extent, > 0) with
    /// OMPL's per-component segment counting.
    pub fn new(space: &dyn StateSpace, resolution: f64) -> Self {
        Self::with_counting(space, resolution, SegmentCounting::default())
    }

    /// A validator for `space` at `resolution` with the given segment counting.
    pub fn with_counting(
        space: &dyn StateSpace,
        resolution: f64,
        counting: SegmentCounting,
    ) -> Self {
        Self::from_resolution(
            space,
            Resolution {
                fraction: resolution,
                counting,
            },
        )
    }

    /// A validator for `space` at `resolution` (its fraction and its segment counting).
    pub fn from_resolution(space: &dyn StateSpace, resolution: Resolution) -> Self {
        MotionValidator {
            resolution: resolution.fraction,
            counting: resolution.counting,
            components: Vec::new(),
            queue: VecDeque::new(),
            scratch: vec![0.0; space.dimension()],
        }
    }

    /// The resolution: a fraction of the maximum extent of each space counted.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// How motions are divided into checked states.
    pub fn counting(&self) -> SegmentCounting {
        self.counting
    }

    /// This validator with a fraction of its own for each component of the space (one per
    /// [`StateSpace::component_count`], each positive and finite: the caller validates, as
    /// [`crate::SpaceInformation::set_component_resolution`] does). Per-component counting then
    /// divides each component by its own fraction; the whole-space rule keeps the one
    /// resolution.
    pub fn with_component_fractions(mut self, fractions: Vec<f64>) -> Self {
        self.components = fractions;
        self
    }

    /// Each component's own fraction, empty when every component uses [`Self::resolution`].
    pub fn component_fractions(&self) -> &[f64] {
        &self.components
    }

    /// Number of segments the motion `a → b` in `space` is divided into (at least 1).
    pub fn segment_count(&self, space: &dyn StateSpace, a: &[f64], b: &[f64]) -> usize {
        if self.components.is_empty() || self.counting == SegmentCounting::WholeSpace {
            return self.counting.count(space, a, b, self.resolution);
        }
        space.valid_segment_count_per(a, b, &self.components)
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
        let segments = self.segment_count(space, a, b);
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

/// One motion a [`MotionCheck`] is asked about: two states of the planning space and what
/// turns them into full states.
#[derive(Debug, Clone, Copy)]
pub struct Motion<'a> {
    /// The planning space (the moving components).
    pub space: &'a dyn StateSpace,
    /// Where the motion starts (moving components).
    pub from: &'a [f64],
    /// Where it ends (moving components).
    pub to: &'a [f64],
    /// The full-state index of each moving component.
    pub moving: &'a [usize],
    /// A full state holding the components that do not move (the problem's start).
    pub held: &'a [f64],
}

impl Motion<'_> {
    /// The full state with `sub` as the moving components.
    pub fn full(&self, sub: &[f64]) -> Vec<f64> {
        let mut full = self.held.to_vec();
        for (&index, &value) in self.moving.iter().zip(sub) {
            full[index] = value;
        }
        full
    }
}

/// Decides whether the motion between two states is valid: OMPL's `MotionValidator`, which
/// a user may replace. [`MotionValidator`] (OMPL's discrete one) is the default; a continuous
/// check of the robot's swept geometry is another.
pub trait MotionCheck: Send + Sync + std::fmt::Debug {
    /// Whether `motion` is valid. `is_valid` checks one state of the planning space with the
    /// problem's validity checker (and counts it); a validator that tests geometry its own way
    /// need not call it.
    fn check_motion(
        &mut self,
        motion: &Motion<'_>,
        is_valid: &mut dyn FnMut(&[f64]) -> bool,
    ) -> bool;

    /// A boxed copy: a planner is cloned with its validator.
    fn box_clone(&self) -> Box<dyn MotionCheck>;
}

impl Clone for Box<dyn MotionCheck> {
    fn clone(&self) -> Self {
        self.box_clone()
    }
}

impl MotionCheck for MotionValidator {
    fn check_motion(
        &mut self,
        motion: &Motion<'_>,
        is_valid: &mut dyn FnMut(&[f64]) -> bool,
    ) -> bool {
        MotionValidator::check_motion(self, motion.space, motion.from, motion.to, is_valid)
    }

    fn box_clone(&self) -> Box<dyn MotionCheck> {
        Box::new(self.clone())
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

    /// A 0.67 m square footprint whose centre is 0.47 m from a wall touches it only while
    /// turned 38°–52°: a window of 0.25 rad.
    fn square_clears_wall(theta: f64) -> bool {
        let half = 0.335;
        half * (theta.cos().abs() + theta.sin().abs()) < 0.47
    }

    fn office_floor() -> crate::space::Se2Space {
        use crate::space::{Interval, Se2Space};
        Se2Space::new(Interval::new(0.0, 20.0), Interval::new(0.0, 12.0)).expect("valid")
    }

    #[test]
    fn a_pure_base_rotation_next_to_a_wall_is_caught_per_component_and_missed_whole_space() {
        let space = office_floor();
        let (a, b) = ([5.0, 5.0, 0.0], [5.0, 5.0, 1.4]);
        assert!(square_clears_wall(a[2]) && square_clears_wall(b[2]));
        let valid = |s: &[f64]| square_clears_wall(s[2]);
        let mut ompl = MotionValidator::new(&space, 0.01);
        assert!(!ompl.check_motion(&space, &a, &b, valid));
        assert_eq!(ompl.segment_count(&space, &a, &b), 45, "⌈1.4 / (0.01 π)⌉");
        let mut whole = MotionValidator::with_counting(&space, 0.01, SegmentCounting::WholeSpace);
        assert_eq!(whole.segment_count(&space, &a, &b), 3);
        assert!(
            whole.check_motion(&space, &a, &b, valid),
            "steps of 0.47 rad jump the window"
        );
    }

    #[test]
    fn segment_counting_names_round_trip() {
        for c in SegmentCounting::ALL {
            assert_eq!(SegmentCounting::parse(c.name()), Some(c));
        }
        assert_eq!(SegmentCounting::parse("ompl"), None);
        assert_eq!(SegmentCounting::default(), SegmentCounting::PerComponent);
    }

    mod steps {
        use super::*;
        use crate::space::{CompoundSpace, JointRange, RealVectorSpace, StateSpace};
        use proptest::prelude::*;
        use std::f64::consts::PI;

        fn base_and_arm() -> (CompoundSpace, f64, f64) {
            let arm = RealVectorSpace::new(&[
                JointRange::bounded(-2.0, 0.5),
                JointRange::continuous(),
                JointRange::bounded(-1.0, 1.0),
            ])
            .expect("valid");
            let arm_extent = arm.maximum_extent();
            let floor = office_floor();
            let diagonal = 20.0f64.hypot(12.0);
            let space = CompoundSpace::new(vec![(Arc::new(floor), 1.0), (Arc::new(arm), 2.0)])
                .expect("valid");
            (space, diagonal, arm_extent)
        }

        fn state() -> impl Strategy<Value = Vec<f64>> {
            (
                0.0..20.0f64,
                0.0..12.0f64,
                -PI..PI,
                -2.0..0.5f64,
                -PI..PI,
                -1.0..1.0f64,
            )
                .prop_map(|(x, y, t, j0, j1, j2)| vec![x, y, t, j0, j1, j2])
        }

        proptest! {
            #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(15), ..ProptestConfig::default() })]

            /// Per-component counting: between consecutive checked states no component moves
            /// further than its own longest valid segment (resolution × its own extent).
            #[test]
            fn no_component_steps_further_than_its_longest_valid_segment(
                a in state(),
                b in state(),
                resolution in 0.001..0.2f64,
            ) {
                let (space, diagonal, arm_extent) = base_and_arm();
                let v = MotionValidator::new(&space, resolution);
                let n = v.segment_count(&space, &a, &b);
                let floor = office_floor();
                let arm = &space.components()[1].0;
                let mut previous = a.clone();
                let mut next = vec![0.0; 6];
                let slack = 1e-9;
                for j in 1..=n {
                    space.interpolate(&a, &b, j as f64 / n as f64, &mut next);
                    let (dx, dy) = (next[0] - previous[0], next[1] - previous[1]);
                    prop_assert!((dx * dx + dy * dy).sqrt() <= resolution * diagonal + slack);
                    let turn = floor.distance(&[0.0, 0.0, previous[2]], &[0.0, 0.0, next[2]]) / 0.5;
                    prop_assert!(turn <= resolution * PI + slack, "turn {turn}");
                    prop_assert!(arm.distance(&previous[3..], &next[3..]) <= resolution * arm_extent + slack);
                    previous.copy_from_slice(&next);
                }
            }
        }
    }
}
