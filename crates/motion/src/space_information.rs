//! A planning problem's space, validity checker and start state, with counted validity and motion
//! checks (OMPL's `SpaceInformation`).

use crate::space::{StateError, StateSpace};
use crate::subspace::Subspace;
use crate::validity::{MotionValidator, Resolution, SegmentCounting, StateValidityChecker};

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

    /// Changes the motion-validation resolution (fraction of the maximum extent), for example to
    /// simplify a path at a finer resolution than it was planned at.
    pub fn set_resolution(&mut self, resolution: f64) -> Result<(), PlanError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(PlanError::InvalidResolution { value: resolution });
        }
        self.resolution = resolution;
        self.validator =
            MotionValidator::with_counting(self.subspace.space(), resolution, self.counting());
        Ok(())
    }

    /// How motions are divided into checked states (OMPL's per-component rule by default).
    pub fn counting(&self) -> SegmentCounting {
        self.validator.counting()
    }

    /// Changes how motions are divided into checked states, as OMPL lets a user replace the
    /// motion validator's segment counting.
    pub fn set_counting(&mut self, counting: SegmentCounting) {
        self.validator =
            MotionValidator::with_counting(self.subspace.space(), self.resolution, counting);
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
            validator,
            full_scratch,
            validity_checks,
            ..
        } = self;
        validator.check_motion(subspace.space(), a, b, |s| {
            *validity_checks += 1;
            subspace.embed(s, full_scratch);
            checker.is_valid(full_scratch)
        })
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
}
