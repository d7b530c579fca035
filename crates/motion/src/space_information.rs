//! A planning problem's space, validity checker and start state, with counted validity and motion
//! checks (OMPL's `SpaceInformation`).

use crate::space::{StateError, StateSpace};
use crate::subspace::Subspace;
use crate::validity::{
    Motion, MotionCheck, MotionValidator, Resolution, SegmentCounting, StateValidityChecker,
};

/// Default motion-validation resolution: a fraction of the space's maximum extent (OMPL: 0.01).
pub const DEFAULT_RESOLUTION: f64 = 0.01;

/// What was wrong with a planning problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The start state is malformed (length, NaN, bounds); indices are full-state indices.
    #[error("invalid start state: {0}")]
    InvalidStart(#[source] StateError),
    /// The start state is rejected by the validity checker.
    #[error("the start state is invalid (in collision or violating a constraint)")]
    StartInCollision,
    /// The motion-validation resolution is not positive and finite.
    #[error("resolution {value} must be positive and finite")]
    InvalidResolution {
        /// The value given.
        value: f64,
    },
    /// The RRT-Connect range is not positive and finite.
    #[error("range {value} must be positive and finite")]
    InvalidRange {
        /// The value given (or the computed default when the space has no extent).
        value: f64,
    },
    /// A per-component resolution named a component the space does not have.
    #[error("the space has {count} components, there is no component {component}")]
    NoSuchComponent {
        /// The component asked for.
        component: usize,
        /// How many the space has.
        count: usize,
    },
    /// The goal region produced no valid sample to root the goal tree.
    #[error("the goal region yielded no valid state after {attempts} sample attempts")]
    GoalSamplingFailed {
        /// Samples drawn so far in total.
        attempts: u64,
    },
}

/// The space, checker and start state of one planning problem, with check counters.
#[derive(Debug, Clone)]
pub struct SpaceInformation<S, V> {
    subspace: Subspace<S>,
    checker: V,
    start: Vec<f64>,
    resolution: f64,
    validator: MotionValidator,
    /// A user's motion validator, used instead of `validator` when set.
    custom: Option<Box<dyn MotionCheck>>,
    full_scratch: Vec<f64>,
    validity_checks: u64,
    motion_checks: u64,
}

impl<S: StateSpace, V: StateValidityChecker> SpaceInformation<S, V> {
    /// Validates the start (length, finiteness, bounds of the moving components, validity) and the
    /// resolution (fraction of the maximum extent).
    pub fn new(
        subspace: Subspace<S>,
        checker: V,
        start: Vec<f64>,
        resolution: f64,
    ) -> Result<Self, PlanError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(PlanError::InvalidResolution { value: resolution });
        }
        if start.len() != subspace.full_dimension() {
            return Err(PlanError::InvalidStart(StateError::WrongLength {
                expected: subspace.full_dimension(),
                got: start.len(),
            }));
        }
        if let Some((index, &value)) = start.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(PlanError::InvalidStart(StateError::NotFinite {
                index,
                value,
            }));
        }
        let projected = subspace.projected(&start);
        if let Err(e) = subspace.space().validate_state(&projected) {
            let full_index = |i: usize| subspace.moving()[i];
            let e = match e {
                StateError::NotFinite { index, value } => StateError::NotFinite {
                    index: full_index(index),
                    value,
                },
                StateError::OutOfBounds {
                    index,
                    value,
                    low,
                    high,
                } => StateError::OutOfBounds {
                    index: full_index(index),
                    value,
                    low,
                    high,
                },
                other => other,
            };
            return Err(PlanError::InvalidStart(e));
        }
        let validator = MotionValidator::new(subspace.space(), resolution);
        let mut si = SpaceInformation {
            full_scratch: start.clone(),
            subspace,
            checker,
            start,
            resolution,
            validator,
            custom: None,
            validity_checks: 0,
            motion_checks: 0,
        };
        let start = si.start.clone();
        if !si.is_valid_full(&start) {
            return Err(PlanError::StartInCollision);
        }
        Ok(si)
    }

    /// The subspace planned in.
    pub fn subspace(&self) -> &Subspace<S> {
        &self.subspace
    }

    /// The moving components' space.
    pub fn space(&self) -> &S {
        self.subspace.space()
    }

    /// The validity checker.
    pub fn checker(&self) -> &V {
        &self.checker
    }

    /// The full start state; non-moving components of every planned state equal it.
    pub fn start(&self) -> &[f64] {
        &self.start
    }

    /// Motion-validation resolution (fraction of the maximum extent).
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// Changes the motion-validation resolution (fraction of the maximum extent) of every
    /// component, as OMPL's compound `setLongestValidSegmentFraction` does (so it replaces any
    /// per-component resolution), for example to simplify a path at a finer resolution than it
    /// was planned at.
    pub fn set_resolution(&mut self, resolution: f64) -> Result<(), PlanError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(PlanError::InvalidResolution { value: resolution });
        }
        self.resolution = resolution;
        self.validator =
            MotionValidator::with_counting(self.subspace.space(), resolution, self.counting());
        Ok(())
    }

    /// Gives component `component` of the planning space (a compound's top-level component;
    /// 0 for any other space) its own resolution, as OMPL lets each subspace keep its own
    /// longest valid segment fraction. The other components keep theirs. Applies to
    /// per-component counting; the whole-space rule counts at [`Self::resolution`].
    pub fn set_component_resolution(
        &mut self,
        component: usize,
        fraction: f64,
    ) -> Result<(), PlanError> {
        if !(fraction.is_finite() && fraction > 0.0) {
            return Err(PlanError::InvalidResolution { value: fraction });
        }
        let count = self.subspace.space().component_count();
        if component >= count {
            return Err(PlanError::NoSuchComponent { component, count });
        }
        let mut fractions = self.component_resolutions();
        fractions[component] = fraction;
        let validator =
            MotionValidator::with_counting(self.subspace.space(), self.resolution, self.counting());
        self.validator = validator.with_component_fractions(fractions);
        Ok(())
    }

    /// Every component's resolution (all [`Self::resolution`] unless set one by one).
    pub fn component_resolutions(&self) -> Vec<f64> {
        match self.validator.component_fractions() {
            [] => vec![self.resolution; self.subspace.space().component_count()],
            own => own.to_vec(),
        }
    }

    /// Replaces the motion validator (OMPL's `setMotionValidator`): every motion the planner
    /// and the simplifier check goes to `validator` from now on. The discrete validator's
    /// resolution and counting stay set, and come back with
    /// [`Self::reset_motion_validator`].
    pub fn set_motion_validator(&mut self, validator: Box<dyn MotionCheck>) {
        self.custom = Some(validator);
    }

    /// Goes back to the discrete validator at this problem's resolution and counting.
    pub fn reset_motion_validator(&mut self) {
        self.custom = None;
    }

    /// Whether a user's motion validator replaces the discrete one.
    pub fn has_custom_motion_validator(&self) -> bool {
        self.custom.is_some()
    }

    /// How motions are divided into checked states (OMPL's per-component rule by default).
    pub fn counting(&self) -> SegmentCounting {
        self.validator.counting()
    }

    /// Changes how motions are divided into checked states, as OMPL lets a user replace the
    /// motion validator's segment counting.
    pub fn set_counting(&mut self, counting: SegmentCounting) {
        let fractions = self.validator.component_fractions().to_vec();
        self.validator =
            MotionValidator::with_counting(self.subspace.space(), self.resolution, counting)
                .with_component_fractions(fractions);
    }

    /// The resolution with this problem's counting, for [`crate::check_path`] and
    /// [`crate::interpolate_path`].
    pub fn validation_resolution(&self, fraction: f64) -> Resolution {
        Resolution {
            fraction,
            counting: self.counting(),
        }
    }

    /// Validity checks made so far.
    pub fn validity_checks(&self) -> u64 {
        self.validity_checks
    }

    /// Motion checks made so far.
    pub fn motion_checks(&self) -> u64 {
        self.motion_checks
    }

    /// Checks a full state (counted).
    pub fn is_valid_full(&mut self, full: &[f64]) -> bool {
        self.validity_checks += 1;
        self.checker.is_valid(full)
    }

    /// Checks a subspace state embedded in the start state (counted).
    pub fn is_valid(&mut self, sub: &[f64]) -> bool {
        self.validity_checks += 1;
        self.subspace.embed(sub, &mut self.full_scratch);
        self.checker.is_valid(&self.full_scratch)
    }

    /// Checks the motion between two subspace states at the planning resolution (counted).
    pub fn check_motion(&mut self, a: &[f64], b: &[f64]) -> bool {
        self.motion_checks += 1;
        let SpaceInformation {
            subspace,
            checker,
            start,
            validator,
            custom,
            full_scratch,
            validity_checks,
            ..
        } = self;
        let mut is_valid = |s: &[f64]| {
            *validity_checks += 1;
            subspace.embed(s, full_scratch);
            checker.is_valid(full_scratch)
        };
        match custom {
            // The discrete validator stays monomorphic: the planner's hot path.
            None => validator.check_motion(subspace.space(), a, b, is_valid),
            Some(custom) => {
                let motion = Motion {
                    space: subspace.space(),
                    from: a,
                    to: b,
                    moving: subspace.moving(),
                    held: start,
                };
                custom.check_motion(&motion, &mut is_valid)
            }
        }
    }

    /// The full state with the start's fixed components and `sub` as the moving ones.
    pub fn to_full(&self, sub: &[f64]) -> Vec<f64> {
        let mut full = self.start.clone();
        self.subspace.embed(sub, &mut full);
        full
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::RealVectorSpace;
    use crate::validity::ValidityFn;

    /// A wall 0.05 thick at x = 5.3 on the segment from x = 0 to x = 10.
    fn thin_wall(s: &[f64]) -> bool {
        !(5.3..=5.35).contains(&s[0])
    }

    #[test]
    fn a_finer_resolution_finds_what_a_coarse_one_steps_over() {
        let space = RealVectorSpace::bounded(&[(0.0, 10.0), (0.0, 1.0)]).expect("valid bounds");
        let mut si = SpaceInformation::new(
            Subspace::full(space),
            ValidityFn(thin_wall as fn(&[f64]) -> bool),
            vec![0.0, 0.5],
            0.1,
        )
        .expect("valid problem");
        let (a, b) = ([0.0, 0.5], [10.0, 0.5]);
        // Steps of about 1.0 (0.1 × extent) check x = 5 and 6, stepping over the wall.
        assert!(si.check_motion(&a, &b));
        si.set_resolution(0.001).expect("valid resolution");
        assert_eq!(si.resolution(), 0.001);
        assert!(!si.check_motion(&a, &b));
        for bad in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                si.set_resolution(bad),
                Err(PlanError::InvalidResolution { .. })
            ));
        }
        assert_eq!(si.resolution(), 0.001, "a rejected value changes nothing");
    }

    /// Exact for a straight 2-D motion: does it cross the slab 5.3 ≤ x ≤ 5.35 below y = 8?
    #[derive(Debug, Clone, Default)]
    struct ExactWall {
        calls: usize,
    }

    impl MotionCheck for ExactWall {
        fn check_motion(
            &mut self,
            motion: &Motion<'_>,
            _is_valid: &mut dyn FnMut(&[f64]) -> bool,
        ) -> bool {
            self.calls += 1;
            let (a, b) = (motion.full(motion.from), motion.full(motion.to));
            // The part of the motion with x in the slab, as fractions.
            let (lo, hi) = if a[0] == b[0] {
                if (5.3..=5.35).contains(&a[0]) {
                    (0.0, 1.0)
                } else {
                    return true;
                }
            } else {
                let t = |x: f64| (x - a[0]) / (b[0] - a[0]);
                let (t0, t1) = (t(5.3).min(t(5.35)), t(5.3).max(t(5.35)));
                (t0.max(0.0), t1.min(1.0))
            };
            let y = |t: f64| a[1] + (b[1] - a[1]) * t;
            lo > hi || (y(lo) >= 8.0 && y(hi) >= 8.0)
        }

        fn box_clone(&self) -> Box<dyn MotionCheck> {
            Box::new(self.clone())
        }
    }

    type WallProblem = SpaceInformation<RealVectorSpace, ValidityFn<fn(&[f64]) -> bool>>;

    fn wall_problem(resolution: f64) -> WallProblem {
        let space = RealVectorSpace::bounded(&[(0.0, 10.0), (0.0, 10.0)]).expect("valid bounds");
        fn wall(s: &[f64]) -> bool {
            !((5.3..=5.35).contains(&s[0]) && s[1] < 8.0)
        }
        SpaceInformation::new(
            Subspace::full(space),
            ValidityFn(wall as fn(&[f64]) -> bool),
            vec![1.0, 1.0],
            resolution,
        )
        .expect("valid problem")
    }

    #[test]
    fn a_users_motion_validator_replaces_the_discrete_one_until_reset() {
        let mut si = wall_problem(0.1);
        let (a, b) = ([1.0, 1.0], [9.0, 1.0]);
        assert!(si.check_motion(&a, &b), "steps of 1.4 jump the wall");
        let discrete_checks = si.validity_checks();
        si.set_motion_validator(Box::new(ExactWall::default()));
        assert!(si.has_custom_motion_validator());
        assert!(!si.check_motion(&a, &b));
        assert!(!si.check_motion(&a, &[9.0, 9.0]), "crosses below y = 8");
        assert!(
            si.check_motion(&[1.0, 9.0], &[9.0, 9.0]),
            "passes above the wall"
        );
        assert_eq!(
            si.validity_checks(),
            discrete_checks,
            "this validator checks no states"
        );
        assert_eq!(si.motion_checks(), 4);
        // A clone keeps the user's validator.
        let mut copy = si.clone();
        assert!(!copy.check_motion(&a, &b));
        si.reset_motion_validator();
        assert!(!si.has_custom_motion_validator());
        assert!(si.check_motion(&a, &b), "the discrete validator is back");
    }

    #[test]
    fn a_planner_with_an_exact_validator_never_crosses_what_the_discrete_one_jumps() {
        use crate::rrt::{Budget, RrtConnect, RrtConnectSettings};
        use crate::validity::GoalState;
        let space = RealVectorSpace::bounded(&[(0.0, 10.0), (0.0, 10.0)]).expect("valid bounds");
        fn wall(s: &[f64]) -> bool {
            !((5.3..=5.35).contains(&s[0]) && s[1] < 8.0)
        }
        let crossings = |exact: bool, seed: u64| {
            let goal = GoalState::new(Subspace::full(space.clone()), vec![9.0, 1.0], 1e-6);
            let settings = RrtConnectSettings {
                resolution: 0.1,
                seed,
                ..RrtConnectSettings::default()
            };
            let checker = ValidityFn(wall as fn(&[f64]) -> bool);
            let mut planner = RrtConnect::new(
                Subspace::full(space.clone()),
                checker,
                goal,
                vec![1.0, 1.0],
                settings,
            )
            .expect("valid problem");
            if exact {
                planner
                    .space_information_mut()
                    .set_motion_validator(Box::new(ExactWall::default()));
            }
            let path = planner
                .solve(Budget::Iterations(20_000))
                .expect("plans")
                .path
                .expect("solvable");
            let mut exact_check = ExactWall::default();
            let moving = [0, 1];
            path.windows(2)
                .filter(|w| {
                    let motion = Motion {
                        space: &space,
                        from: &w[0],
                        to: &w[1],
                        moving: &moving,
                        held: &w[0],
                    };
                    !exact_check.check_motion(&motion, &mut |_| true)
                })
                .count()
        };
        let discrete: usize = (0..5).map(|seed| crossings(false, seed)).sum();
        assert!(
            discrete > 0,
            "the coarse discrete validator lets paths through the wall"
        );
        for seed in 0..5 {
            assert_eq!(crossings(true, seed), 0, "seed {seed}");
        }
    }

    #[test]
    fn each_component_can_have_its_own_resolution() {
        use crate::space::{CompoundSpace, Interval, Se2Space};
        use std::sync::Arc;
        let floor =
            Se2Space::new(Interval::new(0.0, 20.0), Interval::new(0.0, 12.0)).expect("valid");
        let arm = RealVectorSpace::bounded(&[(-2.0, 2.0), (-2.0, 2.0)]).expect("valid");
        let arm_extent = arm.maximum_extent();
        let space = CompoundSpace::unweighted(vec![Arc::new(floor), Arc::new(arm)]).expect("valid");
        let accept = ValidityFn(|_: &[f64]| true);
        let start = vec![1.0, 1.0, 0.0, 0.0, 0.0];
        let mut si = SpaceInformation::new(Subspace::full(space), accept, start.clone(), 0.01)
            .expect("valid problem");
        assert_eq!(si.component_resolutions(), vec![0.01, 0.01]);
        // A pure arm motion of 1 rad: ⌈1 / (0.01 × extent)⌉ segments, then 10× as many.
        let moved = [1.0, 1.0, 0.0, 1.0, 0.0];
        let count = |si: &mut SpaceInformation<_, _>| {
            let before = si.validity_checks();
            assert!(si.check_motion(&start, &moved));
            si.validity_checks() - before
        };
        let coarse = (1.0 / (0.01 * arm_extent)).ceil() as u64;
        assert_eq!(count(&mut si), coarse);
        si.set_component_resolution(1, 0.001).expect("valid");
        assert_eq!(si.component_resolutions(), vec![0.01, 0.001]);
        assert_eq!(count(&mut si), (1.0 / (0.001 * arm_extent)).ceil() as u64);
        // The base keeps its own: a pure turn is counted at 0.01 π.
        let turned = [1.0, 1.0, 1.0, 0.0, 0.0];
        let before = si.validity_checks();
        assert!(si.check_motion(&start, &turned));
        assert_eq!(
            si.validity_checks() - before,
            (1.0 / (0.01 * std::f64::consts::PI)).ceil() as u64
        );
        // Changing the counting keeps the components' resolutions; the whole-space rule ignores
        // them; a new overall resolution replaces them.
        si.set_counting(SegmentCounting::WholeSpace);
        assert_eq!(si.component_resolutions(), vec![0.01, 0.001]);
        si.set_counting(SegmentCounting::PerComponent);
        si.set_resolution(0.01).expect("valid");
        assert_eq!(count(&mut si), coarse);
        assert_eq!(
            si.set_component_resolution(2, 0.01),
            Err(PlanError::NoSuchComponent {
                component: 2,
                count: 2
            })
        );
        assert!(matches!(
            si.set_component_resolution(0, f64::NAN),
            Err(PlanError::InvalidResolution { .. })
        ));
    }
}
