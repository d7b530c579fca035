//! The sphere fast path of planning's motion checks (`collision_checker = "spheres"`): most of a
//! motion's checked states go to the sphere model many at a time, and the states it rejects go
//! to the exact checker, so a motion is valid exactly when the exact checker would say so.

use collision::CollisionScene;
use motion::space::StateSpace;
use motion::{Motion, MotionCheck, MotionValidator, Resolution};
use pr2_model::{
    CollisionWorkspace, RobotModel, SphereBatch, SphereBatchWorkspace, SphereModel, SphereScene,
};
use std::collections::VecDeque;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// The first steps of a motion in check order (its end state and its midpoint) that go to the
/// exact checker alone while end states are often invalid: an extension's end is the state most
/// often in collision, and a motion that crosses an obstacle is mostly caught at its midpoint;
/// one exact check costs less than a batch's set-up, and a batch's states past the first
/// invalid one are work lost.
const EXACT_STEPS: usize = 2;

/// Below this share of invalid end states lately, a motion's end state and midpoint go to the
/// first batch with the rest: in open space (the office's arm plans) two exact checks a motion
/// cost more than the batch they would spare, in narrow passages (`office2`'s doors, where half
/// the ends collide) a batch wasted on an invalid end costs more. Measured on the office
/// fixtures, any value from 0.2 to 0.35 keeps the best of either (docs/stamp-core.md).
const BATCH_FIRST_BELOW: f64 = 0.3;

/// The motions the share of invalid end states is a running mean over (its weight 1/16 for
/// the latest): long enough not to switch on every motion, short enough to follow a planner
/// from open space into a passage.
const END_WINDOW: f64 = 16.0;

/// States in a motion's first batch: one SIMD chunk (fewer states cost the scene test about as
/// much). Later batches double: a motion valid so far is mostly valid to the end.
const FIRST_BATCH: usize = 8;

/// The most states in one batch: batches double up to this, so a long valid motion pays the
/// batch's set-up (held links, obstacles) a few times only.
const MAX_BATCH: usize = 64;

/// What every sphere check of a run shares: the robot, its sphere model and the scene prepared
/// for sphere tests. Built once per run; the planners' checks hold it by `Arc`.
#[derive(Debug)]
pub struct SphereGeometry {
    robot: Arc<RobotModel>,
    spheres: SphereModel,
    scene: SphereScene,
}

impl SphereGeometry {
    /// The sphere model of `robot` and `scene` prepared for it.
    pub fn new(robot: Arc<RobotModel>, scene: &CollisionScene) -> Self {
        Self {
            spheres: robot.sphere_model(),
            scene: SphereScene::new(scene),
            robot,
        }
    }
}

/// The states the sphere checks of one planning option decided, shared by every copy of its
/// [`SphereMotionCheck`]. The planner's own validity count counts only exact checks (samples,
/// motions' end states and midpoints when they go to it first, and the motion states the
/// spheres rejected), so these say what the spheres took over.
#[derive(Debug, Default)]
pub struct SphereCounts {
    states: AtomicU64,
    rejected: AtomicU64,
    overruled: AtomicU64,
}

impl SphereCounts {
    /// States given to the sphere check (a batch can run past a motion's first invalid state).
    pub fn states(&self) -> u64 {
        self.states.load(Ordering::Relaxed)
    }

    /// Of those, the states the sphere check rejected (those before a motion's first invalid
    /// state were then decided by the exact checker).
    pub fn rejected(&self) -> u64 {
        self.rejected.load(Ordering::Relaxed)
    }

    /// Of those, the states the exact checker then accepted: what the spheres' conservatism
    /// costs.
    pub fn overruled(&self) -> u64 {
        self.overruled.load(Ordering::Relaxed)
    }

    /// One batch's sphere verdicts, counted.
    fn batch(&self, verdicts: &[bool]) {
        let rejected = verdicts.iter().filter(|&&ok| !ok).count();
        self.states
            .fetch_add(verdicts.len() as u64, Ordering::Relaxed);
        self.rejected.fetch_add(rejected as u64, Ordering::Relaxed);
    }

    /// The exact checker's verdict `valid` on a state the spheres rejected, counted.
    fn exact(&self, valid: bool) -> bool {
        if valid {
            self.overruled.fetch_add(1, Ordering::Relaxed);
        }
        valid
    }
}

/// A [`MotionCheck`] that checks the states OMPL's discrete validator would check (same
/// resolution and segment counting, the end state first, then bisection order) with the sphere
/// model's batch check ([`SphereBatch::check`]), asking the exact checker (the planner's
/// `is_valid`) about every state the spheres reject; while end states are often invalid (in
/// 0.3 of the last motions or more, a running mean), a motion's end state and midpoint go to
/// the exact checker alone first. The spheres never accept a state the exact check rejects, so
/// the answer is the exact checker's, and planning gives the same plans.
#[derive(Debug, Clone)]
pub struct SphereMotionCheck {
    geometry: Arc<SphereGeometry>,
    batch: Arc<SphereBatch>,
    segments: MotionValidator,
    counts: Arc<SphereCounts>,
    /// Shared by the copies: a planner's copy then costs no workspaces of its own, and the
    /// batch workspace keeps the held links posed from one planner to the next (a run's
    /// planners of one option mostly hold the same values). A run's planners run one at a
    /// time, so the lock is never contended.
    scratch: Arc<Mutex<Scratch>>,
}

/// What one motion check builds, kept between checks so that they allocate nothing.
#[derive(Debug)]
struct Scratch {
    /// The motion's steps (1..=segments) in check order.
    order: Vec<usize>,
    queue: VecDeque<(usize, usize)>,
    /// One batch: the steps' planning-space states and full states, and the verdicts.
    subs: Vec<Vec<f64>>,
    fulls: Vec<Vec<f64>>,
    verdicts: Vec<bool>,
    workspace: SphereBatchWorkspace,
    exact: CollisionWorkspace,
    /// The share of motions whose end state was invalid, a running mean over about
    /// [`END_WINDOW`] motions; it starts at 1 (exact end states first) until it has seen some.
    end_invalid: f64,
}

impl Scratch {
    /// At least `count` state slots; slots are never dropped, so their buffers are reused.
    fn grow(&mut self, count: usize) {
        if self.subs.len() < count {
            self.subs.resize_with(count, Vec::new);
            self.fulls.resize_with(count, Vec::new);
        }
    }
}

impl SphereMotionCheck {
    /// A check of motions that move the state variables `moving` in `space`, at `resolution`.
    pub fn new(
        geometry: Arc<SphereGeometry>,
        space: &dyn StateSpace,
        moving: &[usize],
        resolution: Resolution,
    ) -> Self {
        let robot = &geometry.robot;
        let scratch = Scratch {
            order: Vec::new(),
            queue: VecDeque::new(),
            subs: Vec::new(),
            fulls: Vec::new(),
            verdicts: Vec::new(),
            workspace: SphereBatchWorkspace::new(robot),
            exact: robot.collision_workspace(),
            end_invalid: 1.0,
        };
        Self {
            batch: Arc::new(geometry.spheres.batch(robot, moving)),
            segments: MotionValidator::from_resolution(space, resolution),
            counts: Arc::default(),
            scratch: Arc::new(Mutex::new(scratch)),
            geometry,
        }
    }

    /// The same check at another resolution (sharing the batch and the counts), as the
    /// planner's resolution is changed to simplify a plan at the validation resolution.
    pub fn with_resolution(&self, space: &dyn StateSpace, resolution: Resolution) -> Self {
        Self {
            segments: MotionValidator::from_resolution(space, resolution),
            ..self.clone()
        }
    }

    /// What this check and its copies have decided.
    pub fn counts(&self) -> &SphereCounts {
        &self.counts
    }

    /// The exact check of the state at step `order[index]` of `motion`.
    fn check_exactly(
        s: &mut Scratch,
        motion: &Motion<'_>,
        index: usize,
        is_valid: &mut dyn FnMut(&[f64]) -> bool,
    ) -> bool {
        let (step, segments) = (s.order[index], s.order[0]);
        s.grow(1);
        fill_step(motion, step, segments, &mut s.subs[0], &mut s.fulls[0]);
        is_valid(&s.subs[0])
    }

    /// The index in check order of the first invalid state of `motion`, if any: the first
    /// `exact` states by the exact checker alone, the rest in batches.
    fn first_invalid(
        &self,
        s: &mut Scratch,
        motion: &Motion<'_>,
        exact: usize,
        is_valid: &mut dyn FnMut(&[f64]) -> bool,
    ) -> Option<usize> {
        let steps = s.order.len();
        if let Some(index) =
            (0..exact).find(|&index| !Self::check_exactly(s, motion, index, is_valid))
        {
            return Some(index);
        }
        let (mut first, mut size) = (exact, FIRST_BATCH);
        while first < steps {
            let end = (first + size).min(steps);
            if let Some(slot) = self.check_batch(s, motion, first..end, is_valid) {
                return Some(first + slot);
            }
            (first, size) = (end, (size * 2).min(MAX_BATCH));
        }
        None
    }

    /// The checks of `motion` (the states at steps `order[range]`) as one batch: the slot (in
    /// `range`) of the first state the spheres reject that the exact checker rejects too.
    fn check_batch(
        &self,
        s: &mut Scratch,
        motion: &Motion<'_>,
        range: std::ops::Range<usize>,
        is_valid: &mut dyn FnMut(&[f64]) -> bool,
    ) -> Option<usize> {
        let count = range.len();
        let segments = s.order[0];
        s.grow(count);
        for (slot, &step) in s.order[range].iter().enumerate() {
            fill_step(
                motion,
                step,
                segments,
                &mut s.subs[slot],
                &mut s.fulls[slot],
            );
        }
        let g = &*self.geometry;
        self.batch.check(
            &g.robot,
            &g.spheres,
            &s.fulls[..count],
            &g.scene,
            &mut s.workspace,
            &mut s.exact,
            &mut s.verdicts,
        );
        let counts = &self.counts;
        counts.batch(&s.verdicts);
        // In check order, so a motion stops at its first state the exact checker rejects.
        (0..count).find(|&slot| !(s.verdicts[slot] || counts.exact(is_valid(&s.subs[slot]))))
    }
}

/// The planning-space state and full state of step `step` of `segments` along `motion`: the end
/// state itself at the last step, as the discrete validator checks it.
fn fill_step(
    motion: &Motion<'_>,
    step: usize,
    segments: usize,
    sub: &mut Vec<f64>,
    full: &mut Vec<f64>,
) {
    sub.resize(motion.from.len(), 0.0);
    if step == segments {
        sub.copy_from_slice(motion.to);
    } else {
        let t = step as f64 / segments as f64;
        motion.space.interpolate(motion.from, motion.to, t, sub);
    }
    full.clear();
    full.extend_from_slice(motion.held);
    for (&index, &value) in motion.moving.iter().zip(sub.iter()) {
        full[index] = value;
    }
}

/// The steps `1..=segments` of a motion in the discrete validator's order: the end state, then
/// the interior states in bisection order.
fn check_order(segments: usize, queue: &mut VecDeque<(usize, usize)>, order: &mut Vec<usize>) {
    order.clear();
    order.push(segments);
    if segments < 2 {
        return;
    }
    queue.clear();
    queue.push_back((1, segments - 1));
    while let Some((first, last)) = queue.pop_front() {
        let mid = (first + last) / 2;
        order.push(mid);
        if first < mid {
            queue.push_back((first, mid - 1));
        }
        if last > mid {
            queue.push_back((mid + 1, last));
        }
    }
}

impl MotionCheck for SphereMotionCheck {
    fn check_motion(
        &mut self,
        motion: &Motion<'_>,
        is_valid: &mut dyn FnMut(&[f64]) -> bool,
    ) -> bool {
        let segments = self
            .segments
            .segment_count(motion.space, motion.from, motion.to);
        let scratch = Arc::clone(&self.scratch);
        let mut guard = scratch.lock().unwrap_or_else(|e| e.into_inner());
        let s = &mut *guard;
        check_order(segments, &mut s.queue, &mut s.order);
        let exact = if s.end_invalid < BATCH_FIRST_BELOW {
            0
        } else {
            EXACT_STEPS.min(s.order.len())
        };
        let first_invalid = self.first_invalid(s, motion, exact, is_valid);
        let end_invalid = if first_invalid == Some(0) { 1.0 } else { 0.0 };
        s.end_invalid += (end_invalid - s.end_invalid) / END_WINDOW;
        first_invalid.is_none()
    }

    fn box_clone(&self) -> Box<dyn MotionCheck> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use motion::SegmentCounting;
    use motion::space::{CompoundSpace, Interval, JointRange, RealVectorSpace, Se2Space};

    /// The office floor and a two-joint arm, one of them continuous.
    fn base_and_arm() -> CompoundSpace {
        let floor = Se2Space::new(Interval::new(0.0, 20.0), Interval::new(0.0, 12.0));
        let arm = RealVectorSpace::new(&[JointRange::bounded(-2.0, 0.5), JointRange::continuous()]);
        CompoundSpace::new(vec![
            (Arc::new(floor.expect("valid")), 1.0),
            (Arc::new(arm.expect("valid")), 1.0),
        ])
        .expect("valid")
    }

    #[test]
    fn the_steps_are_the_discrete_validators_states_in_its_order() {
        let space = base_and_arm();
        let (from, to) = ([1.0, 2.0, 3.0, -1.5, 3.0], [4.0, 2.5, -2.9, 0.2, -3.0]);
        let (moving, held) = ([0, 1, 2, 4, 5], [9.0; 6]);
        let motion = Motion {
            space: &space,
            from: &from,
            to: &to,
            moving: &moving,
            held: &held,
        };
        for counting in SegmentCounting::ALL {
            let resolution = Resolution {
                fraction: 0.01,
                counting,
            };
            let mut validator = MotionValidator::from_resolution(&space, resolution);
            let mut seen: Vec<Vec<f64>> = Vec::new();
            validator.check_motion(&space, &from, &to, |s| {
                seen.push(s.to_vec());
                true
            });
            let segments = validator.segment_count(&space, &from, &to);
            let (mut queue, mut order) = (VecDeque::new(), Vec::new());
            check_order(segments, &mut queue, &mut order);
            let (mut sub, mut full) = (Vec::new(), Vec::new());
            let ours: Vec<Vec<f64>> = order
                .iter()
                .map(|&step| {
                    fill_step(&motion, step, segments, &mut sub, &mut full);
                    assert_eq!(full[3], 9.0, "a held variable keeps its value");
                    sub.clone()
                })
                .collect();
            assert!(segments > 2);
            let bits = |states: &[Vec<f64>]| -> Vec<Vec<u64>> {
                states
                    .iter()
                    .map(|s| s.iter().map(|v| v.to_bits()).collect())
                    .collect()
            };
            assert_eq!(bits(&ours), bits(&seen), "{counting:?}");
        }
    }

    #[test]
    fn the_check_order_is_the_discrete_validators() {
        let (mut queue, mut order) = (VecDeque::new(), Vec::new());
        check_order(8, &mut queue, &mut order);
        assert_eq!(order, [8, 4, 2, 6, 1, 3, 5, 7]);
        check_order(1, &mut queue, &mut order);
        assert_eq!(order, [1]);
        for segments in 1..40 {
            check_order(segments, &mut queue, &mut order);
            let mut sorted = order.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, (1..=segments).collect::<Vec<_>>());
        }
    }
}
