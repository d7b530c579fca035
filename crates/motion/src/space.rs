//! State spaces over flat `f64` states, with OMPL's metrics.
//!
//! * [`Se2Space`]: `(x, y, θ)`, θ in `[−π, π)`; distance `‖Δxy‖ + 0.5·|Δθ|` on the shortest arc
//!   (OMPL's `SE2StateSpace`: a compound of `RealVectorStateSpace(2)` with weight 1 and `SO2` with
//!   weight 0.5).
//! * [`RealVectorSpace`]: bounded joints, L2 distance, continuous joints wrapping over their bounds.
//! * [`CompoundSpace`]: components with weights; distance and extent are weighted sums.
//!
//! [`StateSpace::distances_below`] measures many states to one (a nearest-neighbour scan's
//! points); these spaces, and compounds of them ([`KnownSpace`]), do it four at a time in f64
//! SIMD lanes (module `lanes`), to the same bits as one by one.

use std::f64::consts::{PI, TAU};
use std::fmt::Debug;
use std::sync::Arc;

use rand::{Rng, RngExt};

mod lanes;

/// A closed interval `[low, high]` bounding one state dimension.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower bound.
    pub low: f64,
    /// Upper bound.
    pub high: f64,
}

impl Interval {
    /// The interval `[low, high]` (not validated; spaces validate on construction).
    pub const fn new(low: f64, high: f64) -> Self {
        Interval { low, high }
    }

    /// `high − low`.
    pub fn width(&self) -> f64 {
        self.high - self.low
    }
}

/// What was wrong with a space's definition.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpaceError {
    /// A bound was NaN or infinite.
    #[error("dimension {index}: bounds [{low}, {high}] are not finite")]
    NonFiniteBounds {
        /// Dimension index within the space.
        index: usize,
        /// Lower bound given.
        low: f64,
        /// Upper bound given.
        high: f64,
    },
    /// The lower bound exceeded the upper bound (or equalled it on a continuous joint).
    #[error("dimension {index}: lower bound {low} is above upper bound {high}")]
    InvertedBounds {
        /// Dimension index within the space.
        index: usize,
        /// Lower bound given.
        low: f64,
        /// Upper bound given.
        high: f64,
    },
    /// A compound component's weight was not positive and finite.
    #[error("component {component}: weight {weight} must be positive and finite")]
    InvalidWeight {
        /// Component index.
        component: usize,
        /// The weight given.
        weight: f64,
    },
    /// The space has no dimensions.
    #[error("a state space needs at least one dimension")]
    Empty,
}

/// What was wrong with a state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StateError {
    /// The state has the wrong number of components.
    #[error("state has {got} components, expected {expected}")]
    WrongLength {
        /// Dimension of the space.
        expected: usize,
        /// Length of the state given.
        got: usize,
    },
    /// A component is NaN or infinite.
    #[error("state component {index} is {value}, not a finite number")]
    NotFinite {
        /// Component index.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// A component lies outside its bounds.
    #[error("state component {index} = {value} lies outside [{low}, {high}]")]
    OutOfBounds {
        /// Component index.
        index: usize,
        /// The value found.
        value: f64,
        /// Lower bound.
        low: f64,
        /// Upper bound.
        high: f64,
    },
}

/// A space of flat `f64` states, in the sense of OMPL's `StateSpace`.
pub trait StateSpace: Send + Sync + Debug {
    /// Number of components of a state.
    fn dimension(&self) -> usize;
    /// Bounds of every component (for wrapping components: the wrapping period).
    fn bounds(&self) -> &[Interval];
    /// Writes a uniformly random state into `out`.
    fn sample_uniform(&self, rng: &mut dyn Rng, out: &mut [f64]);
    /// The metric between two states.
    fn distance(&self, a: &[f64], b: &[f64]) -> f64;
    /// [`StateSpace::distance`] where it is below `bound`, to the bit; where it is not, some
    /// value at least `bound`. A nearest-neighbour scan passes the best distance so far, so a
    /// compound space stops adding components once their weighted sum reaches it. The default
    /// is the distance itself.
    fn distance_below(&self, a: &[f64], b: &[f64], bound: f64) -> f64 {
        let _ = bound;
        self.distance(a, b)
    }
    /// [`StateSpace::distance_below`] from each of `points` to `b`, all under `bound`, into
    /// `out`, one per point (as many as the shorter of the two holds; the rest of `out` is left
    /// as it was). A nearest-neighbour scan measures its points in such runs.
    /// The default measures them one by one; this crate's spaces (and a [`CompoundSpace`] of
    /// them, [`KnownSpace`]) measure four at a time in SIMD lanes, to the same bits.
    fn distances_below(&self, points: &[&[f64]], b: &[f64], bound: f64, out: &mut [f64]) {
        for (p, o) in points.iter().zip(out.iter_mut()) {
            *o = self.distance_below(p, b, bound);
        }
    }
    /// Writes the state a fraction `t ∈ [0, 1]` of the way from `a` to `b` into `out`.
    fn interpolate(&self, a: &[f64], b: &[f64], t: f64, out: &mut [f64]);
    /// Brings `state` into bounds (clamping, or wrapping for continuous components).
    fn enforce_bounds(&self, state: &mut [f64]);
    /// Whether every component is within bounds.
    fn satisfies_bounds(&self, state: &[f64]) -> bool {
        state.len() == self.dimension()
            && state
                .iter()
                .zip(self.bounds())
                .all(|(v, b)| *v >= b.low && *v <= b.high)
    }
    /// The largest distance between two states of the space.
    fn maximum_extent(&self) -> f64;
    /// Into how many segments OMPL's `validSegmentCount` divides the motion `a → b` when the
    /// longest valid segment is `fraction` of each space's own maximum extent (at least 1).
    ///
    /// A plain space divides its distance by `fraction × maximum_extent`; compound spaces (and
    /// SE(2), OMPL's compound of a translation and a rotation) take the largest of their
    /// components' counts, so no component steps further than its own longest valid segment.
    fn valid_segment_count(&self, a: &[f64], b: &[f64], fraction: f64) -> usize {
        segments_of(self.distance(a, b), fraction * self.maximum_extent())
    }
    /// How many components have their own longest valid segment: a compound's top-level
    /// components, 1 for any other space.
    fn component_count(&self) -> usize {
        1
    }
    /// [`StateSpace::valid_segment_count`] with a fraction per component
    /// (`fractions.len() == component_count()`), as OMPL's spaces each keep their own longest
    /// valid segment fraction.
    fn valid_segment_count_per(&self, a: &[f64], b: &[f64], fractions: &[f64]) -> usize {
        self.valid_segment_count(a, b, fractions[0])
    }
    /// This space by value, if it is one of this crate's own: a [`CompoundSpace`] of such
    /// components measures distances without a virtual call per component (the nearest-neighbour
    /// search's inner loop). Other spaces keep the default, `None`.
    fn known_space(&self) -> Option<KnownSpace> {
        None
    }
    /// Checks length, finiteness and bounds of a state.
    fn validate_state(&self, state: &[f64]) -> Result<(), StateError> {
        if state.len() != self.dimension() {
            return Err(StateError::WrongLength {
                expected: self.dimension(),
                got: state.len(),
            });
        }
        for (index, (&value, b)) in state.iter().zip(self.bounds()).enumerate() {
            if !value.is_finite() {
                return Err(StateError::NotFinite { index, value });
            }
            if value < b.low || value > b.high {
                return Err(StateError::OutOfBounds {
                    index,
                    value,
                    low: b.low,
                    high: b.high,
                });
            }
        }
        Ok(())
    }
}

macro_rules! forward_state_space {
    ($ptr:ident) => {
        impl<T: StateSpace + ?Sized> StateSpace for $ptr<T> {
            fn dimension(&self) -> usize {
                (**self).dimension()
            }
            fn bounds(&self) -> &[Interval] {
                (**self).bounds()
            }
            fn sample_uniform(&self, rng: &mut dyn Rng, out: &mut [f64]) {
                (**self).sample_uniform(rng, out)
            }
            fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
                (**self).distance(a, b)
            }
            fn distance_below(&self, a: &[f64], b: &[f64], bound: f64) -> f64 {
                (**self).distance_below(a, b, bound)
            }
            fn distances_below(&self, points: &[&[f64]], b: &[f64], bound: f64, out: &mut [f64]) {
                (**self).distances_below(points, b, bound, out)
            }
            fn interpolate(&self, a: &[f64], b: &[f64], t: f64, out: &mut [f64]) {
                (**self).interpolate(a, b, t, out)
            }
            fn enforce_bounds(&self, state: &mut [f64]) {
                (**self).enforce_bounds(state)
            }
            fn satisfies_bounds(&self, state: &[f64]) -> bool {
                (**self).satisfies_bounds(state)
            }
            fn maximum_extent(&self) -> f64 {
                (**self).maximum_extent()
            }
            fn valid_segment_count(&self, a: &[f64], b: &[f64], fraction: f64) -> usize {
                (**self).valid_segment_count(a, b, fraction)
            }
            fn component_count(&self) -> usize {
                (**self).component_count()
            }
            fn valid_segment_count_per(&self, a: &[f64], b: &[f64], fractions: &[f64]) -> usize {
                (**self).valid_segment_count_per(a, b, fractions)
            }
            fn validate_state(&self, state: &[f64]) -> Result<(), StateError> {
                (**self).validate_state(state)
            }
            fn known_space(&self) -> Option<KnownSpace> {
                (**self).known_space()
            }
        }
    };
}

/// One of this crate's spaces, by value ([`StateSpace::known_space`]).
#[derive(Debug, Clone, PartialEq)]
pub enum KnownSpace {
    /// An SE(2) space.
    Se2(Se2Space),
    /// A box of joints.
    RealVector(RealVectorSpace),
}

impl KnownSpace {
    /// The space's distance, as its own [`StateSpace::distance`] computes it (the same call,
    /// made statically).
    #[inline]
    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        match self {
            KnownSpace::Se2(s) => s.distance(a, b),
            KnownSpace::RealVector(s) => s.distance(a, b),
        }
    }
}
forward_state_space!(Box);
forward_state_space!(Arc);

/// `⌈distance / longest⌉`, at least 1: the number of segments of at most `longest` that cover
/// `distance` (OMPL's `validSegmentCount` for a plain space). A component of zero extent never
/// moves (0 / 0 counts as 1).
pub fn segments_of(distance: f64, longest: f64) -> usize {
    ((distance / longest).ceil() as usize).max(1)
}

/// Wraps an angle into `[−π, π)`.
pub fn wrap_angle(angle: f64) -> f64 {
    wrap_into(angle, -PI, TAU)
}

/// Wraps `value` into `[low, low + period)`.
#[inline]
fn wrap_into(value: f64, low: f64, period: f64) -> f64 {
    let wrapped = rem_euclid(value - low, period) + low;
    // rem_euclid can round up to exactly `period`.
    if wrapped >= low + period {
        low
    } else {
        wrapped
    }
}

/// `x.rem_euclid(period)` bit for bit (`period > 0`), without the `fmod` call when `|x| < 2·period`,
/// the usual case of two angles within one period: `fmod` is then `x` or `x ∓ period`, exact by
/// Sterbenz's lemma. `fmod` was a fifth of an SE(2) plan's instructions.
#[inline]
fn rem_euclid(x: f64, period: f64) -> f64 {
    let magnitude = x.abs();
    // NaN and far-away values take the general path.
    if magnitude.is_nan() || magnitude >= 2.0 * period {
        return x.rem_euclid(period);
    }
    let r = if magnitude >= period {
        let r = x - period.copysign(x);
        // fmod's zero keeps the dividend's sign.
        if r == 0.0 { 0.0f64.copysign(x) } else { r }
    } else {
        x
    };
    if r < 0.0 { r + period } else { r }
}

/// Signed shortest difference `b − a` on a circle of the given period, in `[−period/2, period/2]`.
#[inline]
fn circular_difference(a: f64, b: f64, period: f64) -> f64 {
    let d = rem_euclid(b - a, period);
    if d > period / 2.0 { d - period } else { d }
}

fn check_interval(index: usize, b: Interval, continuous: bool) -> Result<(), SpaceError> {
    let (low, high) = (b.low, b.high);
    if !low.is_finite() || !high.is_finite() {
        return Err(SpaceError::NonFiniteBounds { index, low, high });
    }
    if low > high || (continuous && low == high) {
        return Err(SpaceError::InvertedBounds { index, low, high });
    }
    Ok(())
}

/// The planar rigid-body space SE(2): `(x, y, θ)` with θ in `[−π, π)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Se2Space {
    bounds: [Interval; 3],
}

impl Se2Space {
    /// Weight of the rotational part in the metric (OMPL's SE2 uses 0.5).
    pub const ROTATION_WEIGHT: f64 = 0.5;

    /// SE(2) over the rectangle `x ∈ [x_low, x_high]`, `y ∈ [y_low, y_high]`.
    pub fn new(x: Interval, y: Interval) -> Result<Self, SpaceError> {
        check_interval(0, x, false)?;
        check_interval(1, y, false)?;
        Ok(Se2Space {
            bounds: [x, y, Interval::new(-PI, PI)],
        })
    }
}

impl StateSpace for Se2Space {
    fn dimension(&self) -> usize {
        3
    }
    fn known_space(&self) -> Option<KnownSpace> {
        Some(KnownSpace::Se2(self.clone()))
    }
    fn distances_below(&self, points: &[&[f64]], b: &[f64], _bound: f64, out: &mut [f64]) {
        lanes::in_lanes(
            points,
            out,
            |p| lanes::se2_space(p, b),
            |p| self.distance(p, b),
        );
    }
    fn bounds(&self) -> &[Interval] {
        &self.bounds
    }
    fn sample_uniform(&self, rng: &mut dyn Rng, out: &mut [f64]) {
        for (v, b) in out[..2].iter_mut().zip(&self.bounds) {
            *v = if b.width() > 0.0 {
                rng.random_range(b.low..=b.high)
            } else {
                b.low
            };
        }
        out[2] = rng.random_range(-PI..PI);
    }
    #[inline]
    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let dtheta = circular_difference(a[2], b[2], TAU).abs();
        (dx * dx + dy * dy).sqrt() + Self::ROTATION_WEIGHT * dtheta
    }
    fn interpolate(&self, a: &[f64], b: &[f64], t: f64, out: &mut [f64]) {
        out[0] = a[0] + (b[0] - a[0]) * t;
        out[1] = a[1] + (b[1] - a[1]) * t;
        out[2] = wrap_angle(a[2] + circular_difference(a[2], b[2], TAU) * t);
    }
    fn enforce_bounds(&self, state: &mut [f64]) {
        for (v, b) in state[..2].iter_mut().zip(&self.bounds) {
            *v = v.clamp(b.low, b.high);
        }
        state[2] = wrap_angle(state[2]);
    }
    fn satisfies_bounds(&self, state: &[f64]) -> bool {
        state.len() == 3
            && state[..2]
                .iter()
                .zip(&self.bounds)
                .all(|(v, b)| *v >= b.low && *v <= b.high)
            && (-PI..=PI).contains(&state[2])
    }
    fn maximum_extent(&self) -> f64 {
        self.translation_extent() + Self::ROTATION_WEIGHT * PI
    }
    fn valid_segment_count(&self, a: &[f64], b: &[f64], fraction: f64) -> usize {
        // OMPL's SE(2) is a compound of R² (extent: the bounds' diagonal) and SO(2) (extent π),
        // each counted by its own longest valid segment; weights play no part in counts.
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let translation = (dx * dx + dy * dy).sqrt();
        let rotation = circular_difference(a[2], b[2], TAU).abs();
        segments_of(translation, fraction * self.translation_extent())
            .max(segments_of(rotation, fraction * PI))
    }
}

impl Se2Space {
    /// The largest distance between two positions: the diagonal of the bounds.
    fn translation_extent(&self) -> f64 {
        self.bounds[0].width().hypot(self.bounds[1].width())
    }
}

/// The range one joint of a [`RealVectorSpace`] moves over: an interval, or one period of a joint
/// that wraps around.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointRange {
    /// Bounds; for a continuous joint, one period (usually `[−π, π]`).
    pub bounds: Interval,
    /// Whether the joint wraps around (a revolute joint without limits).
    pub continuous: bool,
}

impl JointRange {
    /// A joint limited to `[low, high]`.
    pub const fn bounded(low: f64, high: f64) -> Self {
        JointRange {
            bounds: Interval::new(low, high),
            continuous: false,
        }
    }

    /// A continuous joint wrapping over `[−π, π)`.
    pub const fn continuous() -> Self {
        JointRange {
            bounds: Interval::new(-PI, PI),
            continuous: true,
        }
    }
}

/// A box of joints with L2 distance; continuous joints use the shortest way around.
#[derive(Debug, Clone, PartialEq)]
pub struct RealVectorSpace {
    bounds: Vec<Interval>,
    continuous: Vec<bool>,
    any_continuous: bool,
    extent: f64,
}

impl RealVectorSpace {
    /// A space with the given joints (at least one).
    pub fn new(joints: &[JointRange]) -> Result<Self, SpaceError> {
        if joints.is_empty() {
            return Err(SpaceError::Empty);
        }
        for (index, joint) in joints.iter().enumerate() {
            check_interval(index, joint.bounds, joint.continuous)?;
        }
        let extent = joints
            .iter()
            .map(|j| {
                if j.continuous {
                    j.bounds.width() / 2.0
                } else {
                    j.bounds.width()
                }
            })
            .map(|w| w * w)
            .sum::<f64>()
            .sqrt();
        Ok(RealVectorSpace {
            bounds: joints.iter().map(|j| j.bounds).collect(),
            continuous: joints.iter().map(|j| j.continuous).collect(),
            any_continuous: joints.iter().any(|j| j.continuous),
            extent,
        })
    }

    /// A space of bounded (non-wrapping) dimensions.
    pub fn bounded(bounds: &[(f64, f64)]) -> Result<Self, SpaceError> {
        let joints: Vec<JointRange> = bounds
            .iter()
            .map(|&(l, h)| JointRange::bounded(l, h))
            .collect();
        Self::new(&joints)
    }

    /// Which dimensions wrap.
    pub fn continuous(&self) -> &[bool] {
        &self.continuous
    }

    #[inline]
    fn difference(&self, index: usize, a: f64, b: f64) -> f64 {
        if self.continuous[index] {
            circular_difference(a, b, self.bounds[index].width())
        } else {
            b - a
        }
    }
}

impl StateSpace for RealVectorSpace {
    fn dimension(&self) -> usize {
        self.bounds.len()
    }
    fn known_space(&self) -> Option<KnownSpace> {
        Some(KnownSpace::RealVector(self.clone()))
    }
    fn distances_below(&self, points: &[&[f64]], b: &[f64], _bound: f64, out: &mut [f64]) {
        lanes::in_lanes(
            points,
            out,
            |p| lanes::real_vector_space(self, p, b),
            |p| self.distance(p, b),
        );
    }
    fn bounds(&self) -> &[Interval] {
        &self.bounds
    }
    fn sample_uniform(&self, rng: &mut dyn Rng, out: &mut [f64]) {
        for (i, (v, b)) in out.iter_mut().zip(&self.bounds).enumerate() {
            *v = if self.continuous[i] {
                rng.random_range(b.low..b.high)
            } else if b.width() > 0.0 {
                rng.random_range(b.low..=b.high)
            } else {
                b.low
            };
        }
    }
    #[inline]
    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        if !self.any_continuous {
            return a
                .iter()
                .zip(b)
                .map(|(x, y)| (y - x) * (y - x))
                .sum::<f64>()
                .sqrt();
        }
        // Zipped rather than indexed: no bounds checks in the nearest-neighbour scan's hot loop.
        a.iter()
            .zip(b)
            .zip(self.bounds.iter().zip(&self.continuous))
            .map(|((&x, &y), (bounds, &continuous))| {
                let d = if continuous {
                    circular_difference(x, y, bounds.width())
                } else {
                    y - x
                };
                d * d
            })
            .sum::<f64>()
            .sqrt()
    }
    fn interpolate(&self, a: &[f64], b: &[f64], t: f64, out: &mut [f64]) {
        if !self.any_continuous {
            for ((o, &x), &y) in out.iter_mut().zip(a).zip(b) {
                *o = x + (y - x) * t;
            }
            return;
        }
        for (i, o) in out.iter_mut().enumerate().take(self.bounds.len()) {
            let v = a[i] + self.difference(i, a[i], b[i]) * t;
            *o = if self.continuous[i] {
                wrap_into(v, self.bounds[i].low, self.bounds[i].width())
            } else {
                v
            };
        }
    }
    fn enforce_bounds(&self, state: &mut [f64]) {
        for (i, (v, b)) in state.iter_mut().zip(&self.bounds).enumerate() {
            *v = if self.continuous[i] {
                wrap_into(*v, b.low, b.width())
            } else {
                v.clamp(b.low, b.high)
            };
        }
    }
    fn maximum_extent(&self) -> f64 {
        self.extent
    }
}

/// Weighted product of component spaces; a state is the concatenation of component states.
#[derive(Debug, Clone)]
pub struct CompoundSpace {
    components: Vec<(Arc<dyn StateSpace>, f64)>,
    offsets: Vec<usize>,
    bounds: Vec<Interval>,
    /// The components by value with their weights and ranges, when every one is a
    /// [`KnownSpace`]: distances then take no virtual call.
    known: Option<Vec<(KnownSpace, f64, std::ops::Range<usize>)>>,
}

impl CompoundSpace {
    /// A compound of `(space, weight)` components (OMPL's default weight is 1).
    pub fn new(components: Vec<(Arc<dyn StateSpace>, f64)>) -> Result<Self, SpaceError> {
        if components.is_empty() {
            return Err(SpaceError::Empty);
        }
        let mut offsets = Vec::with_capacity(components.len() + 1);
        let mut bounds = Vec::new();
        offsets.push(0);
        for (component, (space, weight)) in components.iter().enumerate() {
            if !(weight.is_finite() && *weight > 0.0) {
                return Err(SpaceError::InvalidWeight {
                    component,
                    weight: *weight,
                });
            }
            bounds.extend_from_slice(space.bounds());
            offsets.push(bounds.len());
        }
        let known = components
            .iter()
            .zip(offsets.windows(2))
            .map(|((space, w), o)| Some((space.known_space()?, *w, o[0]..o[1])))
            .collect();
        Ok(CompoundSpace {
            components,
            offsets,
            bounds,
            known,
        })
    }

    /// A compound with every weight 1.
    pub fn unweighted(spaces: Vec<Arc<dyn StateSpace>>) -> Result<Self, SpaceError> {
        Self::new(spaces.into_iter().map(|s| (s, 1.0)).collect())
    }

    /// The components and their weights.
    pub fn components(&self) -> &[(Arc<dyn StateSpace>, f64)] {
        &self.components
    }

    /// Index range of component `index` within a compound state.
    pub fn component_range(&self, index: usize) -> Option<std::ops::Range<usize>> {
        (index < self.components.len()).then(|| self.offsets[index]..self.offsets[index + 1])
    }

    fn parts(&self) -> impl Iterator<Item = (&dyn StateSpace, f64, std::ops::Range<usize>)> {
        self.components
            .iter()
            .zip(self.offsets.windows(2))
            .map(|((space, w), o)| (space.as_ref(), *w, o[0]..o[1]))
    }
}

impl StateSpace for CompoundSpace {
    fn dimension(&self) -> usize {
        self.bounds.len()
    }
    fn bounds(&self) -> &[Interval] {
        &self.bounds
    }
    fn sample_uniform(&self, rng: &mut dyn Rng, out: &mut [f64]) {
        for (space, _, r) in self.parts() {
            space.sample_uniform(rng, &mut out[r]);
        }
    }
    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        self.distance_below(a, b, f64::INFINITY)
    }
    /// The weighted sum of the components' distances, in order, stopped once it reaches
    /// `bound`: every later term is ≥ 0, so the whole sum would be at least as large.
    fn distance_below(&self, a: &[f64], b: &[f64], bound: f64) -> f64 {
        // Left to right from +0, as a plain sum; the first term is never −0, so the start's
        // sign changes nothing.
        let mut total = 0.0;
        if let Some(known) = &self.known {
            for (space, w, r) in known {
                total += w * space.distance(&a[r.clone()], &b[r.clone()]);
                if total >= bound {
                    break;
                }
            }
            return total;
        }
        for (space, w, r) in self.parts() {
            total += w * space.distance(&a[r.clone()], &b[r]);
            if total >= bound {
                break;
            }
        }
        total
    }
    fn distances_below(&self, points: &[&[f64]], b: &[f64], bound: f64, out: &mut [f64]) {
        let scalar = |p: &[f64]| self.distance_below(p, b, bound);
        match &self.known {
            Some(known) => {
                lanes::in_lanes(points, out, |p| lanes::compound(known, p, b, bound), scalar)
            }
            None => points.iter().zip(out).for_each(|(p, o)| *o = scalar(p)),
        }
    }
    fn interpolate(&self, a: &[f64], b: &[f64], t: f64, out: &mut [f64]) {
        for (space, _, r) in self.parts() {
            space.interpolate(&a[r.clone()], &b[r.clone()], t, &mut out[r]);
        }
    }
    fn enforce_bounds(&self, state: &mut [f64]) {
        for (space, _, r) in self.parts() {
            space.enforce_bounds(&mut state[r]);
        }
    }
    fn satisfies_bounds(&self, state: &[f64]) -> bool {
        state.len() == self.dimension()
            && self
                .parts()
                .all(|(space, _, r)| space.satisfies_bounds(&state[r]))
    }
    fn maximum_extent(&self) -> f64 {
        self.parts()
            .map(|(space, w, _)| w * space.maximum_extent())
            .sum()
    }
    fn valid_segment_count(&self, a: &[f64], b: &[f64], fraction: f64) -> usize {
        // OMPL's CompoundStateSpace: the largest of the components' own counts.
        self.parts()
            .map(|(space, _, r)| space.valid_segment_count(&a[r.clone()], &b[r], fraction))
            .max()
            .unwrap_or(1)
    }
    fn component_count(&self) -> usize {
        self.components.len()
    }
    fn valid_segment_count_per(&self, a: &[f64], b: &[f64], fractions: &[f64]) -> usize {
        // Each component at its own fraction; the motion gets the largest count.
        self.parts()
            .zip(fractions)
            .map(|((space, _, r), &f)| space.valid_segment_count(&a[r.clone()], &b[r], f))
            .max()
            .unwrap_or(1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn se2() -> Se2Space {
        Se2Space::new(Interval::new(-5.0, 5.0), Interval::new(-3.0, 3.0)).expect("valid")
    }

    fn arm() -> RealVectorSpace {
        RealVectorSpace::new(&[
            JointRange::bounded(-2.0, 1.0),
            JointRange::continuous(),
            JointRange::bounded(0.0, 0.5),
        ])
        .expect("valid")
    }

    fn compound() -> CompoundSpace {
        CompoundSpace::new(vec![(Arc::new(se2()), 1.0), (Arc::new(arm()), 2.0)]).expect("valid")
    }

    fn all_spaces() -> Vec<Box<dyn StateSpace>> {
        vec![Box::new(se2()), Box::new(arm()), Box::new(compound())]
    }

    #[test]
    fn se2_distance_uses_shortest_arc_and_half_weight() {
        let s = se2();
        let d = s.distance(&[0.0, 0.0, 3.0], &[3.0, 4.0, -3.0]);
        let arc = TAU - 6.0;
        assert!((d - (5.0 + 0.5 * arc)).abs() < 1e-12);
    }

    #[test]
    fn se2_interpolation_crosses_the_seam() {
        let s = se2();
        let mut out = [0.0; 3];
        s.interpolate(&[0.0, 0.0, 3.0], &[2.0, 0.0, -3.0], 0.5, &mut out);
        assert!((out[0] - 1.0).abs() < 1e-12);
        assert!(
            (out[2].abs() - PI).abs() < 1e-9,
            "midpoint of the short arc is ±π, got {}",
            out[2]
        );
        assert!(s.satisfies_bounds(&out));
    }

    #[test]
    fn extents_follow_ompl() {
        assert!((se2().maximum_extent() - (10.0f64.hypot(6.0) + 0.5 * PI)).abs() < 1e-12);
        let expected_arm = (9.0 + PI * PI + 0.25f64).sqrt();
        assert!((arm().maximum_extent() - expected_arm).abs() < 1e-12);
        let c = compound();
        assert!((c.maximum_extent() - (se2().maximum_extent() + 2.0 * expected_arm)).abs() < 1e-12);
        assert_eq!(c.dimension(), 6);
        assert_eq!(c.component_range(1), Some(3..6));
        assert_eq!(c.component_range(2), None);
    }

    #[test]
    fn bad_definitions_are_typed_errors() {
        assert_eq!(
            Se2Space::new(Interval::new(1.0, -1.0), Interval::new(0.0, 1.0)),
            Err(SpaceError::InvertedBounds {
                index: 0,
                low: 1.0,
                high: -1.0
            })
        );
        assert!(matches!(
            RealVectorSpace::bounded(&[(0.0, 1.0), (f64::NAN, 1.0)]),
            Err(SpaceError::NonFiniteBounds { index: 1, .. })
        ));
        assert_eq!(RealVectorSpace::bounded(&[]), Err(SpaceError::Empty));
        assert!(matches!(
            CompoundSpace::new(vec![(Arc::new(arm()), 0.0)]),
            Err(SpaceError::InvalidWeight { component: 0, .. })
        ));
    }

    #[test]
    fn validate_state_reports_length_nan_and_bounds() {
        let s = se2();
        assert_eq!(
            s.validate_state(&[0.0, 0.0]),
            Err(StateError::WrongLength {
                expected: 3,
                got: 2
            })
        );
        assert!(matches!(
            s.validate_state(&[0.0, f64::NAN, 0.0]),
            Err(StateError::NotFinite { index: 1, .. })
        ));
        assert!(matches!(
            s.validate_state(&[6.0, 0.0, 0.0]),
            Err(StateError::OutOfBounds { index: 0, .. })
        ));
        assert_eq!(s.validate_state(&[1.0, 1.0, 1.0]), Ok(()));
    }

    #[test]
    fn samples_lie_within_bounds() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for space in all_spaces() {
            let mut out = vec![0.0; space.dimension()];
            for _ in 0..200 {
                space.sample_uniform(&mut rng, &mut out);
                assert!(space.satisfies_bounds(&out), "{space:?}: {out:?}");
            }
        }
    }

    fn state_in(space: &dyn StateSpace, raw: &[f64]) -> Vec<f64> {
        // Map raw values in [0, 1) onto the bounds, then enforce bounds.
        let mut s: Vec<f64> = space
            .bounds()
            .iter()
            .zip(raw)
            .map(|(b, u)| b.low + u * b.width())
            .collect();
        space.enforce_bounds(&mut s);
        s
    }

    proptest! {
        #[test]
        fn metric_axioms(raw in proptest::collection::vec(0.0f64..1.0, 18)) {
            for space in all_spaces() {
                let n = space.dimension();
                let a = state_in(space.as_ref(), &raw[0..n]);
                let b = state_in(space.as_ref(), &raw[6..6 + n]);
                let c = state_in(space.as_ref(), &raw[12..12 + n]);
                let dab = space.distance(&a, &b);
                prop_assert!(dab >= 0.0);
                prop_assert_eq!(space.distance(&a, &a), 0.0);
                prop_assert!((dab - space.distance(&b, &a)).abs() < 1e-12);
                let detour = space.distance(&a, &c) + space.distance(&c, &b);
                prop_assert!(dab <= detour + 1e-9, "{:?}: {} > {}", space, dab, detour);
                prop_assert!(dab <= space.maximum_extent() + 1e-9);
            }
        }

        #[test]
        fn distances_in_lanes_are_the_distances_one_by_one(
            raw in proptest::collection::vec(0.0f64..1.0, 6 * 11),
            far in proptest::collection::vec(prop_oneof![
                6 => Just(0.0),
                1 => Just(1e3),
                1 => Just(f64::NAN),
            ], 11),
            fraction in prop_oneof![1 => Just(f64::INFINITY), 3 => 0.0f64..=1.2],
            count in 0usize..=10,
        ) {
            // A mobile arm whose second joint wraps, with a weight, the SE(2)-only compound and
            // the plain spaces; states in bounds, but now and then a coordinate turned far
            // outside its period (the lanes' fallback) or NaN.
            let mobile = CompoundSpace::new(vec![(Arc::new(se2()), 1.0), (Arc::new(arm()), 0.7)])
                .expect("valid");
            let base = CompoundSpace::unweighted(vec![Arc::new(se2())]).expect("valid");
            let (plane, joints) = (se2(), arm());
            let spaces: [&dyn StateSpace; 4] = [&mobile, &base, &plane, &joints];
            for space in spaces {
                let n = space.dimension();
                let states: Vec<Vec<f64>> = (0..11)
                    .map(|k| {
                        let mut s = state_in(space, &raw[6 * k..6 * k + n]);
                        s[k % n] += far[k];
                        s
                    })
                    .collect();
                let (query, points) = states.split_last().expect("states");
                let points: Vec<&[f64]> = points[..count].iter().map(|p| p.as_slice()).collect();
                let bound = fraction * space.maximum_extent();
                // One more slot than points: it stays as it was, as the default leaves it.
                let mut out = vec![-1.0; count + 1];
                space.distances_below(&points, query, bound, &mut out);
                prop_assert_eq!(out.pop(), Some(-1.0));
                for (p, d) in points.iter().zip(&out) {
                    let exact = space.distance(p, query);
                    if exact < bound {
                        prop_assert_eq!(d.to_bits(), exact.to_bits(), "{:?} to {:?}", p, query);
                    } else if !exact.is_nan() {
                        prop_assert!(*d >= bound, "{} for {} past {}", d, exact, bound);
                    } else {
                        prop_assert!(d.is_nan() || *d >= bound, "{} for NaN", d);
                    }
                }
            }
        }

        #[test]
        fn distance_below_is_the_distance_below_its_bound(
            raw in proptest::collection::vec(0.0f64..1.0, 12),
            fraction in 0.0f64..=1.2,
        ) {
            for space in all_spaces() {
                let n = space.dimension();
                let a = state_in(space.as_ref(), &raw[0..n]);
                let b = state_in(space.as_ref(), &raw[6..6 + n]);
                let d = space.distance(&a, &b);
                let bound = fraction * space.maximum_extent();
                let below = space.distance_below(&a, &b, bound);
                if below < bound {
                    prop_assert_eq!(below.to_bits(), d.to_bits());
                } else {
                    prop_assert!(d >= bound, "{:?}: {} < {} but {} returned", space, d, bound, below);
                }
                prop_assert_eq!(space.distance_below(&a, &b, f64::INFINITY).to_bits(), d.to_bits());
            }
            // The compound's distance is the plain weighted sum, to the bit.
            let space = compound();
            let n = space.dimension();
            let (a, b) = (state_in(&space, &raw[0..n]), state_in(&space, &raw[6..6 + n]));
            let sum: f64 = space
                .parts()
                .map(|(part, w, r)| w * part.distance(&a[r.clone()], &b[r]))
                .sum();
            prop_assert_eq!(space.distance(&a, &b).to_bits(), sum.to_bits());
        }

        #[test]
        fn interpolation_end_points_and_progress(raw in proptest::collection::vec(0.0f64..1.0, 12), t in 0.0f64..=1.0) {
            for space in all_spaces() {
                let n = space.dimension();
                let a = state_in(space.as_ref(), &raw[0..n]);
                let b = state_in(space.as_ref(), &raw[6..6 + n]);
                let mut out = vec![0.0; n];
                space.interpolate(&a, &b, 0.0, &mut out);
                prop_assert!(space.distance(&out, &a) < 1e-9);
                space.interpolate(&a, &b, 1.0, &mut out);
                prop_assert!(space.distance(&out, &b) < 1e-9);
                space.interpolate(&a, &b, t, &mut out);
                prop_assert!(space.satisfies_bounds(&out));
                let d = space.distance(&a, &b);
                prop_assert!((space.distance(&a, &out) - t * d).abs() < 1e-9 * (1.0 + d));
            }
        }

        #[test]
        fn rem_euclid_is_bit_identical_to_std(x in -20.0f64..20.0, k in 0usize..6) {
            let periods = [TAU, 5.2, 1.0, 0.1, PI, 2.6];
            let p = periods[k];
            for v in [x, p, -p, 2.0 * p, -2.0 * p, p.next_up(), (-p).next_down(), (2.0 * p).next_down(), -0.0, 0.0, f64::NAN] {
                prop_assert_eq!(rem_euclid(v, p).to_bits(), v.rem_euclid(p).to_bits(), "{} mod {}", v, p);
            }
        }

        #[test]
        fn se2_wraps_angles(theta in -100.0f64..100.0, x in -5.0f64..5.0) {
            let s = se2();
            let mut st = [x, 0.0, theta];
            s.enforce_bounds(&mut st);
            prop_assert!((-PI..PI).contains(&st[2]));
            // Same orientation: zero rotational distance.
            prop_assert!(s.distance(&st, &[x, 0.0, theta]) < 1e-9);
        }

        #[test]
        fn enforce_bounds_lands_in_bounds(raw in proptest::collection::vec(-50.0f64..50.0, 6)) {
            for space in all_spaces() {
                let mut s = raw[..space.dimension()].to_vec();
                space.enforce_bounds(&mut s);
                prop_assert!(space.satisfies_bounds(&s), "{:?}: {:?}", space, s);
                let before = s.clone();
                space.enforce_bounds(&mut s);
                prop_assert_eq!(before, s);
            }
        }
    }
}
