//! Paths of full states: length, densification, re-validation and OMPL-style simplification.
//!
//! Simplification works on the moving components and writes the start's fixed components back,
//! so simplified paths keep the planner's guarantee that non-moving components never change.

use rand::{Rng, RngExt};

use crate::space::StateSpace;
use crate::space_information::SpaceInformation;
use crate::subspace::Subspace;
use crate::validity::{MotionValidator, Resolution, StateValidityChecker};

/// Where a path failed re-validation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "path segment {segment} (state {segment} to the next) is invalid at fraction {fraction:.4}"
)]
pub struct InvalidSegment {
    /// Index of the segment's first state (a single-state path fails at segment 0).
    pub segment: usize,
    /// Fraction along the segment of the first invalid state (0 = its first state).
    pub fraction: f64,
}

/// Extra passes of vertex reduction and of shortcutting in one [`SpaceInformation::simplify`]
/// round while they keep succeeding (OMPL: 5).
pub const SIMPLIFY_REPEATS: usize = 5;

/// OMPL `PathSimplifier` parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimplifySettings {
    /// Attempts per pass (0: the number of states, as in OMPL).
    pub max_steps: usize,
    /// Attempts without improvement before a pass stops (0: the number of states).
    pub max_empty_steps: usize,
    /// How far apart (as a fraction of the path) two picked points may be.
    pub range_ratio: f64,
    /// Shortcut end points within this fraction of the path length snap to a vertex.
    pub snap_to_vertex: f64,
}

impl Default for SimplifySettings {
    fn default() -> Self {
        SimplifySettings {
            max_steps: 0,
            max_empty_steps: 0,
            range_ratio: 0.33,
            snap_to_vertex: 0.005,
        }
    }
}

impl SimplifySettings {
    /// Attempts per pass and attempts in a row without improvement for a path of `states`
    /// states (a 0 setting stands for the number of states, as in OMPL).
    fn attempt_limits(&self, states: usize) -> (usize, usize) {
        let or_states = |limit: usize| if limit == 0 { states } else { limit };
        (or_states(self.max_steps), or_states(self.max_empty_steps))
    }
}

/// What one attempt of a simplification pass did.
enum Attempt {
    /// The path lost states or got shorter.
    Improved,
    /// Nothing changed; the pass goes on.
    Failed,
    /// Nothing can change (the path has no length); the pass stops.
    Exhausted,
}

/// One attempt of a simplification pass on a path's moving components.
type AttemptFn<S, V> =
    fn(&mut SpaceInformation<S, V>, &mut Vec<Vec<f64>>, &mut dyn Rng, &SimplifySettings) -> Attempt;

/// Length of a full-state path in the subspace metric.
pub fn path_length<S: StateSpace>(subspace: &Subspace<S>, path: &[Vec<f64>]) -> f64 {
    path.windows(2)
        .map(|w| subspace.full_distance(&w[0], &w[1]))
        .sum()
}

/// The path with interior states inserted where a [`MotionValidator`] at `resolution` checks
/// them (non-moving components copied from each segment's start).
pub fn interpolate_path<S: StateSpace>(
    subspace: &Subspace<S>,
    path: &[Vec<f64>],
    resolution: impl Into<Resolution>,
) -> Vec<Vec<f64>> {
    let space = subspace.space();
    let validator = MotionValidator::from_resolution(space, resolution.into());
    let mut out = Vec::with_capacity(path.len());
    let mut sub = vec![0.0; space.dimension()];
    for w in path.windows(2) {
        let (a, b) = (subspace.projected(&w[0]), subspace.projected(&w[1]));
        let n = validator.segment_count(space, &a, &b);
        for j in 0..n {
            let mut full = w[0].clone();
            space.interpolate(&a, &b, j as f64 / n as f64, &mut sub);
            subspace.embed(&sub, &mut full);
            out.push(full);
        }
    }
    out.extend(path.last().cloned());
    out
}

/// Re-checks every state and every segment of a full-state path at `resolution` (a fraction of
/// maximum extents, or a [`Resolution`]), walking each segment from its start so the first
/// failure is reported.
pub fn check_path<S: StateSpace, V: StateValidityChecker>(
    subspace: &Subspace<S>,
    checker: &V,
    path: &[Vec<f64>],
    resolution: impl Into<Resolution>,
) -> Result<(), InvalidSegment> {
    let full_dimension = subspace.full_dimension();
    let bad_length = path.iter().position(|s| s.len() != full_dimension);
    if let Some(index) = bad_length {
        return Err(InvalidSegment {
            segment: index,
            fraction: 0.0,
        });
    }
    match path.first() {
        None => return Ok(()),
        Some(first) if !checker.is_valid(first) => {
            return Err(InvalidSegment {
                segment: 0,
                fraction: 0.0,
            });
        }
        Some(_) => {}
    }
    let space = subspace.space();
    let validator = MotionValidator::from_resolution(space, resolution.into());
    let mut sub = vec![0.0; space.dimension()];
    for (segment, w) in path.windows(2).enumerate() {
        let (a, b) = (subspace.projected(&w[0]), subspace.projected(&w[1]));
        let n = validator.segment_count(space, &a, &b);
        let mut full = w[0].clone();
        for j in 1..=n {
            let fraction = j as f64 / n as f64;
            space.interpolate(&a, &b, fraction, &mut sub);
            subspace.embed(&sub, &mut full);
            if !checker.is_valid(&full) {
                return Err(InvalidSegment { segment, fraction });
            }
        }
    }
    Ok(())
}

impl<S: StateSpace, V: StateValidityChecker> SpaceInformation<S, V> {
    /// [`path_length`] in this problem's subspace.
    pub fn path_length(&self, path: &[Vec<f64>]) -> f64 {
        path_length(self.subspace(), path)
    }

    /// [`check_path`] with this problem's checker and segment counting, at `resolution` (a
    /// fraction of maximum extents).
    pub fn check_path(&self, path: &[Vec<f64>], resolution: f64) -> Result<(), InvalidSegment> {
        let resolution = self.validation_resolution(resolution);
        check_path(self.subspace(), self.checker(), path, resolution)
    }

    fn project_path(&self, path: &[Vec<f64>]) -> Vec<Vec<f64>> {
        path.iter().map(|s| self.subspace().projected(s)).collect()
    }

    fn embed_path(&self, sub_path: &[Vec<f64>]) -> Vec<Vec<f64>> {
        sub_path.iter().map(|s| self.to_full(s)).collect()
    }

    /// OMPL's `reduceVertices`: repeatedly pick two states close along the path and drop the
    /// states between them if the direct motion is valid. Returns whether anything changed.
    pub fn reduce_vertices(
        &mut self,
        path: &mut Vec<Vec<f64>>,
        rng: &mut dyn Rng,
        settings: &SimplifySettings,
    ) -> bool {
        self.simplify_projected(path, rng, settings, Self::try_reduce_vertices)
    }

    /// One attempt of [`Self::reduce_vertices`] on `states` (moving components).
    fn try_reduce_vertices(
        &mut self,
        states: &mut Vec<Vec<f64>>,
        rng: &mut dyn Rng,
        settings: &SimplifySettings,
    ) -> Attempt {
        let max_index = states.len() - 1;
        let range = 1 + (states.len() as f64 * settings.range_ratio + 0.5).floor() as usize;
        let p1 = rng.random_range(0..=max_index);
        let mut p2 = rng.random_range(p1.saturating_sub(range)..=(p1 + range).min(max_index));
        // As OMPL: a pair too close to drop anything is widened to two apart, not wasted.
        if p1.abs_diff(p2) < 2 {
            if p1 + 1 < max_index {
                p2 = p1 + 2;
            } else if p1 > 1 {
                p2 = p1 - 2;
            } else {
                return Attempt::Failed;
            }
        }
        let (lo, hi) = (p1.min(p2), p1.max(p2));
        if !self.check_motion(&states[lo], &states[hi]) {
            return Attempt::Failed;
        }
        states.drain(lo + 1..hi);
        Attempt::Improved
    }

    /// OMPL's `shortcutPath`: pick two points anywhere on the path (not only vertices) and replace
    /// the stretch between them by a straight motion when that is valid and shorter.
    pub fn shortcut_path(
        &mut self,
        path: &mut Vec<Vec<f64>>,
        rng: &mut dyn Rng,
        settings: &SimplifySettings,
    ) -> bool {
        self.simplify_projected(path, rng, settings, Self::try_shortcut)
    }

    /// One attempt of [`Self::shortcut_path`] on `states` (moving components).
    fn try_shortcut(
        &mut self,
        states: &mut Vec<Vec<f64>>,
        rng: &mut dyn Rng,
        settings: &SimplifySettings,
    ) -> Attempt {
        let arc = arc_lengths(self.space(), states);
        let total = *arc.last().unwrap_or(&0.0);
        if total <= 0.0 {
            return Attempt::Exhausted;
        }
        let reach = settings.range_ratio * total;
        let t1 = rng.random_range(0.0..=total);
        let t2 = rng.random_range((t1 - reach).max(0.0)..=(t1 + reach).min(total));
        let (t1, t2) = (t1.min(t2), t1.max(t2));
        let snap = settings.snap_to_vertex * total;
        let (i1, p1) = point_at(self.space(), states, &arc, snap, t1);
        let (i2, p2) = point_at(self.space(), states, &arc, snap, t2);
        // Vertices strictly between the two points; none means both lie on one segment.
        let first_interior = i1 + 1;
        let last_interior = if p2.is_some() {
            i2
        } else {
            i2.saturating_sub(1)
        };
        if i2 < i1 || first_interior > last_interior {
            return Attempt::Failed;
        }
        let position =
            |i: usize, p: &Option<Vec<f64>>, t: f64| if p.is_some() { t } else { arc[i] };
        let old_length = position(i2, &p2, t2) - position(i1, &p1, t1);
        let a = p1.clone().unwrap_or_else(|| states[i1].clone());
        let b = p2.clone().unwrap_or_else(|| states[i2].clone());
        if self.space().distance(&a, &b) >= old_length - 1e-9 * total || !self.check_motion(&a, &b)
        {
            return Attempt::Failed;
        }
        let mut rebuilt = Vec::with_capacity(states.len());
        rebuilt.extend_from_slice(&states[..=i1]);
        rebuilt.extend(p1);
        rebuilt.extend(p2);
        rebuilt.extend_from_slice(&states[last_interior + 1..]);
        *states = rebuilt;
        Attempt::Improved
    }

    /// Applies a pass of `attempt` to the moving components of `path` and writes the result
    /// back (with the start's fixed components) if it changed anything.
    fn simplify_projected(
        &mut self,
        path: &mut Vec<Vec<f64>>,
        rng: &mut dyn Rng,
        settings: &SimplifySettings,
        attempt: AttemptFn<S, V>,
    ) -> bool {
        let mut sub = self.project_path(path);
        let changed = self.run_pass(&mut sub, rng, settings, attempt);
        if changed {
            *path = self.embed_path(&sub);
        }
        changed
    }

    /// One OMPL pass over `states` (moving components): `attempt` is repeated until `settings`
    /// allow no more attempts, or no more in a row without improvement, or fewer than three
    /// states are left. Returns whether anything changed.
    fn run_pass(
        &mut self,
        states: &mut Vec<Vec<f64>>,
        rng: &mut dyn Rng,
        settings: &SimplifySettings,
        attempt: AttemptFn<S, V>,
    ) -> bool {
        if states.len() < 3 {
            return false;
        }
        let (max_steps, max_empty) = settings.attempt_limits(states.len());
        let mut changed = false;
        let (mut steps, mut empty) = (0, 0);
        while steps < max_steps && empty < max_empty && states.len() >= 3 {
            steps += 1;
            empty += 1;
            match attempt(self, states, rng, settings) {
                Attempt::Improved => {
                    changed = true;
                    empty = 0;
                }
                Attempt::Failed => {}
                Attempt::Exhausted => break,
            }
        }
        changed
    }

    /// OMPL's `PathSimplifier::simplify` order, repeated while the path changes (at most `rounds`
    /// times): vertex reduction, up to [`SIMPLIFY_REPEATS`] more reductions while they succeed,
    /// then shortcutting, repeated up to [`SIMPLIFY_REPEATS`] more times while it succeeds (each
    /// pass tries as many shortcuts as the path has states, so a long detour needs several
    /// passes). Every new segment is validated at the planning resolution.
    pub fn simplify(&mut self, path: &mut Vec<Vec<f64>>, rng: &mut dyn Rng, rounds: usize) {
        let settings = SimplifySettings::default();
        let mut sub = self.project_path(path);
        let mut changed_any = false;
        for _ in 0..rounds {
            let mut more = self.run_pass(&mut sub, rng, &settings, Self::try_reduce_vertices);
            let mut changed = more;
            for _ in 0..SIMPLIFY_REPEATS {
                if !more {
                    break;
                }
                more = self.run_pass(&mut sub, rng, &settings, Self::try_reduce_vertices);
                changed |= more;
            }
            for _ in 0..=SIMPLIFY_REPEATS {
                let shortened = self.run_pass(&mut sub, rng, &settings, Self::try_shortcut);
                changed |= shortened;
                if !shortened {
                    break;
                }
            }
            changed_any |= changed;
            if !changed {
                break;
            }
        }
        if changed_any {
            *path = self.embed_path(&sub);
        }
    }
}

/// Cumulative arc length at each vertex of `states` (0 at the first).
fn arc_lengths<S: StateSpace>(space: &S, states: &[Vec<f64>]) -> Vec<f64> {
    let mut arc = Vec::with_capacity(states.len());
    arc.push(0.0);
    for w in states.windows(2) {
        let last = *arc.last().unwrap_or(&0.0);
        arc.push(last + space.distance(&w[0], &w[1]));
    }
    arc
}

/// The point at arc length `t` along `states` (with `arc` from [`arc_lengths`]): its segment's
/// index and the interior point, or the vertex itself (and `None`) when `t` lies within `snap`
/// of it.
fn point_at<S: StateSpace>(
    space: &S,
    states: &[Vec<f64>],
    arc: &[f64],
    snap: f64,
    t: f64,
) -> (usize, Option<Vec<f64>>) {
    let seg = arc
        .partition_point(|&a| a <= t)
        .saturating_sub(1)
        .min(states.len() - 2);
    if t - arc[seg] <= snap {
        return (seg, None);
    }
    if arc[seg + 1] - t <= snap {
        return (seg + 1, None);
    }
    let mut p = vec![0.0; space.dimension()];
    let len = arc[seg + 1] - arc[seg];
    space.interpolate(&states[seg], &states[seg + 1], (t - arc[seg]) / len, &mut p);
    (seg, Some(p))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::RealVectorSpace;
    use crate::validity::ValidityFn;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    type Free = ValidityFn<fn(&[f64]) -> bool>;

    fn plane(valid: fn(&[f64]) -> bool) -> SpaceInformation<RealVectorSpace, Free> {
        let space = RealVectorSpace::bounded(&[(-10.0, 10.0), (-10.0, 10.0)]).expect("valid");
        SpaceInformation::new(
            Subspace::full(space),
            ValidityFn(valid),
            vec![0.0, 0.0],
            0.001,
        )
        .expect("valid problem")
    }

    /// The wall of the obstacle tests, shrunk by `margin`.
    fn outside_wall(s: &[f64], margin: f64) -> bool {
        !((3.0 + margin..=5.0 - margin).contains(&s[0]) && s[1] < 4.0 - margin)
    }

    /// A shortcut may start at an unchecked point between two checked ones (as in OMPL), so a
    /// simplified path can graze the wall by up to about one validation step (0.028 here); it
    /// must clear the wall shrunk by two steps.
    fn clears_the_wall(si: &SpaceInformation<RealVectorSpace, Free>, path: &[Vec<f64>]) -> bool {
        let shrunk: Free = ValidityFn(|s| outside_wall(s, 0.06));
        check_path(
            si.subspace(),
            &shrunk,
            path,
            si.validation_resolution(si.resolution() / 4.0),
        )
        .is_ok()
    }

    /// A detour: out along a zig-zag far from the straight line and back.
    fn detour() -> Vec<Vec<f64>> {
        let mut path = vec![vec![0.0, 0.0]];
        for i in 1..40 {
            let x = 8.0 * f64::from(i) / 40.0;
            let y = if i % 2 == 0 { 6.0 } else { 5.0 };
            path.push(vec![x, y]);
        }
        path.push(vec![8.0, 0.0]);
        path
    }

    #[test]
    fn adjacent_picks_are_widened_so_one_step_always_reduces_four_states() {
        let mut si = plane(|_| true);
        let settings = SimplifySettings {
            max_steps: 1,
            ..SimplifySettings::default()
        };
        // Every first pick of four states has a partner two apart, so one attempt always drops a
        // state (OMPL wastes only the middle pick of three states).
        for seed in 0..20 {
            let mut path = vec![
                vec![0.0, 0.0],
                vec![1.0, 1.0],
                vec![2.0, 0.0],
                vec![3.0, 1.0],
            ];
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            assert!(
                si.reduce_vertices(&mut path, &mut rng, &settings),
                "seed {seed}"
            );
            assert!(path.len() < 4, "seed {seed}");
        }
    }

    #[test]
    fn simplify_straightens_a_long_detour_in_free_space() {
        let mut si = plane(|_| true);
        for seed in 0..5 {
            let mut path = detour();
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            si.simplify(&mut path, &mut rng, 5);
            let length = si.path_length(&path);
            assert!(length < 8.0 + 1e-6, "seed {seed}: length {length}");
            assert_eq!(path.first(), Some(&vec![0.0, 0.0]));
            assert_eq!(path.last(), Some(&vec![8.0, 0.0]));
        }
    }

    #[test]
    fn simplify_keeps_paths_valid_around_an_obstacle() {
        // A wall x ∈ [3, 5], y < 4: the detour must stay above it.
        let mut si = plane(|s| outside_wall(s, 0.0));
        for seed in 0..5 {
            let mut path = detour();
            let before = si.path_length(&path);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            si.simplify(&mut path, &mut rng, 5);
            let after = si.path_length(&path);
            assert!(after < 0.7 * before, "seed {seed}: {before} -> {after}");
            assert!(clears_the_wall(&si, &path), "seed {seed}");
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(16))]
        #[test]
        fn simplify_never_lengthens_and_keeps_end_points(seed in 0u64..1000) {
            let mut si = plane(|s| outside_wall(s, 0.0));
            let mut path = detour();
            let before = si.path_length(&path);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            si.simplify(&mut path, &mut rng, 5);
            proptest::prop_assert!(si.path_length(&path) <= before + 1e-9);
            proptest::prop_assert_eq!(path.first(), Some(&vec![0.0, 0.0]));
            proptest::prop_assert_eq!(path.last(), Some(&vec![8.0, 0.0]));
            proptest::prop_assert!(clears_the_wall(&si, &path));
        }
    }
}
