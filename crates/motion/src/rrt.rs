//! Resumable RRT-Connect with OMPL 1.5 semantics.
//!
//! Each iteration grows one tree toward a uniform sample by at most `range` (default
//! 0.2 × maximum extent), then tries to connect the other tree to the new state in repeated steps;
//! the trees alternate. The goal tree is rooted in goal-region samples, and a new goal sample is
//! drawn whenever the goal tree holds more than twice as many states as samples drawn so far
//! (OMPL: `getSampledGoalsCount() < tGoal_->size() / 2`). All state lives in the planner, so
//! [`RrtConnect::solve`] called again continues where the last call stopped.
//!
//! One deliberate difference from OMPL: a goal-tree extension checks the motion nearest → new
//! instead of `isValid(new) && checkMotion(new, nearest)`; the states checked are the same, but
//! OMPL checks the already-valid tree state once more.

use std::time::{Duration, Instant};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::nn::{NearestNeighbors, default_tree_crossover};
use crate::space::StateSpace;
use crate::space_information::{DEFAULT_RESOLUTION, PlanError, SpaceInformation};
use crate::subspace::Subspace;
use crate::validity::{GoalRegion, StateValidityChecker};

/// How much work one [`RrtConnect::solve`] call may do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Budget {
    /// A number of iterations (deterministic for a fixed seed).
    Iterations(u64),
    /// Wall-clock time.
    Time(Duration),
}

/// RRT-Connect parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RrtConnectSettings {
    /// Longest extension; `None` for OMPL's default of 0.2 × maximum extent.
    pub range: Option<f64>,
    /// Motion-validation resolution as a fraction of the maximum extent.
    pub resolution: f64,
    /// Seed of the planner's random stream.
    pub seed: u64,
    /// Goal samples tried in one call before an empty goal tree is reported as an error.
    pub goal_sample_attempts: u64,
    /// Tree size from which nearest-neighbour search uses a metric tree instead of a scan;
    /// `None` for the measured default of [`default_tree_crossover`].
    pub nearest_neighbor_crossover: Option<usize>,
}

impl Default for RrtConnectSettings {
    fn default() -> Self {
        RrtConnectSettings {
            range: None,
            resolution: DEFAULT_RESOLUTION,
            seed: 0,
            goal_sample_attempts: 100,
            nearest_neighbor_crossover: None,
        }
    }
}

/// Counters of the work done so far, over all `solve` calls.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PlannerStatistics {
    /// Iterations (one tree extension plus its connection attempt each).
    pub iterations: u64,
    /// States in the start tree.
    pub start_tree_size: usize,
    /// States in the goal tree.
    pub goal_tree_size: usize,
    /// Goal-region samples drawn.
    pub goal_samples: u64,
    /// State validity checks (including those inside motion checks).
    pub validity_checks: u64,
    /// Motion checks.
    pub motion_checks: u64,
    /// Heap bytes of the exploration data: tree states, parent links and nearest-neighbour index.
    pub memory_bytes: usize,
    /// Time spent inside `solve`.
    pub time: Duration,
}

/// The result of one `solve` call.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOutcome {
    /// A path of full states from the start into the goal region, if one has been found.
    pub path: Option<Vec<Vec<f64>>>,
    /// Counters after this call.
    pub statistics: PlannerStatistics,
}

const NO_PARENT: u32 = u32::MAX;

#[derive(Debug, Clone)]
struct Tree {
    states: NearestNeighbors,
    parent: Vec<u32>,
}

impl Tree {
    fn new(dimension: usize, crossover: usize) -> Self {
        Tree {
            states: NearestNeighbors::new(dimension, crossover),
            parent: Vec::new(),
        }
    }

    fn len(&self) -> usize {
        self.parent.len()
    }

    fn add<S: StateSpace>(&mut self, space: &S, state: &[f64], parent: u32) -> usize {
        self.parent.push(parent);
        self.states.add(space, state)
    }

    fn memory_bytes(&self) -> usize {
        self.states.memory_bytes() + self.parent.capacity() * size_of::<u32>()
    }

    /// States from `index` back to the root.
    fn chain(&self, mut index: usize) -> Vec<Vec<f64>> {
        let mut out = vec![self.states.point(index).to_vec()];
        while self.parent[index] != NO_PARENT {
            index = self.parent[index] as usize;
            out.push(self.states.point(index).to_vec());
        }
        out
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Grow {
    Trapped,
    /// The new state's index and the distance from the tree to the target before it was added.
    Advanced(usize, f64),
    Reached(usize),
}

/// A resumable RRT-Connect planner owning its problem (space, checker, goal, start).
///
/// It is `Send` whenever its parts are, so paused planners can be kept in a map and resumed on any
/// thread.
#[derive(Debug, Clone)]
pub struct RrtConnect<S, V, G> {
    si: SpaceInformation<S, V>,
    goal: G,
    range: f64,
    goal_sample_attempts: u64,
    rng: ChaCha8Rng,
    start_tree: Tree,
    goal_tree: Tree,
    grow_start_next: bool,
    goal_samples: u64,
    iterations: u64,
    time: Duration,
    solution: Option<Vec<Vec<f64>>>,
    sample: Vec<f64>,
    scratch: Vec<f64>,
    near: Vec<f64>,
    connect_target: Vec<f64>,
}

impl<S: StateSpace, V: StateValidityChecker, G: GoalRegion> RrtConnect<S, V, G> {
    /// A planner for moving `subspace` from the full state `start` into `goal`.
    ///
    /// Fails on a malformed or invalid start, a bad resolution or a bad range.
    pub fn new(
        subspace: Subspace<S>,
        checker: V,
        goal: G,
        start: Vec<f64>,
        settings: RrtConnectSettings,
    ) -> Result<Self, PlanError> {
        let range = settings
            .range
            .unwrap_or(0.2 * subspace.space().maximum_extent());
        if !(range.is_finite() && range > 0.0) {
            return Err(PlanError::InvalidRange { value: range });
        }
        let si = SpaceInformation::new(subspace, checker, start, settings.resolution)?;
        let dimension = si.space().dimension();
        let crossover = settings
            .nearest_neighbor_crossover
            .unwrap_or_else(|| default_tree_crossover(dimension));
        let mut start_tree = Tree::new(dimension, crossover);
        let start_sub = si.subspace().projected(si.start());
        start_tree.add(si.space(), &start_sub, NO_PARENT);
        Ok(RrtConnect {
            si,
            goal,
            range,
            goal_sample_attempts: settings.goal_sample_attempts.max(1),
            rng: ChaCha8Rng::seed_from_u64(settings.seed),
            start_tree,
            goal_tree: Tree::new(dimension, crossover),
            grow_start_next: true,
            goal_samples: 0,
            iterations: 0,
            time: Duration::ZERO,
            solution: None,
            sample: vec![0.0; dimension],
            scratch: vec![0.0; dimension],
            near: vec![0.0; dimension],
            connect_target: vec![0.0; dimension],
        })
    }

    /// The extension range in use.
    pub fn range(&self) -> f64 {
        self.range
    }

    /// The problem: space, checker, start and check counters.
    pub fn space_information(&self) -> &SpaceInformation<S, V> {
        &self.si
    }

    /// Mutable access to the problem, e.g. to simplify a path with its counters.
    pub fn space_information_mut(&mut self) -> &mut SpaceInformation<S, V> {
        &mut self.si
    }

    /// The goal region.
    pub fn goal(&self) -> &G {
        &self.goal
    }

    /// The path found so far, if any.
    pub fn solution(&self) -> Option<&[Vec<f64>]> {
        self.solution.as_deref()
    }

    /// Counters over all `solve` calls so far.
    pub fn statistics(&self) -> PlannerStatistics {
        PlannerStatistics {
            iterations: self.iterations,
            start_tree_size: self.start_tree.len(),
            goal_tree_size: self.goal_tree.len(),
            goal_samples: self.goal_samples,
            validity_checks: self.si.validity_checks(),
            motion_checks: self.si.motion_checks(),
            memory_bytes: self.start_tree.memory_bytes() + self.goal_tree.memory_bytes(),
            time: self.time,
        }
    }

    fn outcome(&self) -> PlanOutcome {
        PlanOutcome {
            path: self.solution.clone(),
            statistics: self.statistics(),
        }
    }

    /// Plans within `budget`, continuing from the trees of earlier calls. Once a path is found,
    /// later calls return it at once.
    ///
    /// Fails only when the goal tree is empty and no valid goal state was drawn: with an
    /// iteration budget after `goal_sample_attempts` samples, with a time budget once the time is
    /// up (it keeps drawing until then), and at once when the region's sample count is exhausted.
    pub fn solve(&mut self, budget: Budget) -> Result<PlanOutcome, PlanError> {
        if self.solution.is_some() {
            return Ok(self.outcome());
        }
        let started = Instant::now();
        let result = self.run(budget, started);
        self.time += started.elapsed();
        result.map(|()| self.outcome())
    }

    fn run(&mut self, budget: Budget, started: Instant) -> Result<(), PlanError> {
        if self.iterations == 0 && self.goal.is_satisfied(self.si.start()) {
            self.solution = Some(vec![self.si.start().to_vec()]);
            return Ok(());
        }
        let mut done = 0u64;
        loop {
            let exhausted = match budget {
                Budget::Iterations(n) => done >= n,
                Budget::Time(limit) => started.elapsed() >= limit,
            };
            if exhausted {
                return Ok(());
            }
            done += 1;
            self.iterations += 1;
            if self.goal_tree.len() == 0 || self.goal_samples < (self.goal_tree.len() / 2) as u64 {
                let attempts = if self.goal_tree.len() == 0 {
                    self.goal_sample_attempts
                } else {
                    1
                };
                self.add_goal_sample(attempts);
                if self.goal_tree.len() == 0 {
                    // Under a time budget keep drawing, as OMPL's planners wait on the goal
                    // sampler until the termination condition: ending the slice at once would
                    // charge a few microseconds for a slice of Δt and keep a caller that
                    // weighs edges by time spent coming back to this one.
                    let exhausted = self.goal_samples >= self.goal.max_sample_count();
                    let out_of_budget = match budget {
                        Budget::Iterations(_) => true,
                        Budget::Time(limit) => started.elapsed() >= limit,
                    };
                    if exhausted || out_of_budget {
                        return Err(PlanError::GoalSamplingFailed {
                            attempts: self.goal_samples,
                        });
                    }
                    continue;
                }
            }
            if self.iterate() {
                return Ok(());
            }
        }
    }

    /// Draws up to `attempts` goal samples and roots the goal tree in the first valid one.
    fn add_goal_sample(&mut self, attempts: u64) {
        let mut full = self.si.start().to_vec();
        for _ in 0..attempts {
            if self.goal_samples >= self.goal.max_sample_count() {
                return;
            }
            self.goal_samples += 1;
            full.copy_from_slice(self.si.start());
            if !self.goal.sample(&mut self.rng, &mut full) {
                continue;
            }
            self.si.subspace().project(&full, &mut self.scratch);
            if !self.si.space().satisfies_bounds(&self.scratch)
                || self.scratch.iter().any(|v| !v.is_finite())
            {
                continue;
            }
            let candidate = self.scratch.clone();
            if self.si.is_valid(&candidate) {
                self.goal_tree.add(self.si.space(), &candidate, NO_PARENT);
                return;
            }
        }
    }

    /// One RRT-Connect iteration; returns whether the trees connected.
    fn iterate(&mut self) -> bool {
        let grow_start = self.grow_start_next;
        self.grow_start_next = !grow_start;
        self.si
            .space()
            .sample_uniform(&mut self.rng, &mut self.sample);
        let target = std::mem::take(&mut self.sample);
        let grown = self.grow(grow_start, &target, None);
        self.sample = target;
        let added = match grown {
            Grow::Trapped => return false,
            Grow::Advanced(i, _) | Grow::Reached(i) => i,
        };
        // Connect the other tree to the state just added.
        let mut target = std::mem::take(&mut self.connect_target);
        target.copy_from_slice(self.tree(grow_start).states.point(added));
        let mut known_nearest = None;
        let reached = loop {
            match self.grow(!grow_start, &target, known_nearest) {
                Grow::Advanced(i, before) => {
                    // Every older state is at least `before` from the target, so a new state
                    // strictly closer is the unique nearest: the query it would answer is skipped.
                    let d = self
                        .si
                        .space()
                        .distance(self.tree(!grow_start).states.point(i), &target);
                    known_nearest = (d < before).then_some((i, d));
                }
                Grow::Reached(i) => break Some(i),
                Grow::Trapped => break None,
            }
        };
        self.connect_target = target;
        let Some(other) = reached else { return false };
        let (mut start_end, mut goal_end) = if grow_start {
            (added, other)
        } else {
            (other, added)
        };
        // Both ends hold the same state; drop one copy.
        if self.start_tree.parent[start_end] != NO_PARENT {
            start_end = self.start_tree.parent[start_end] as usize;
        } else if self.goal_tree.parent[goal_end] != NO_PARENT {
            goal_end = self.goal_tree.parent[goal_end] as usize;
        }
        let mut sub_path = self.start_tree.chain(start_end);
        sub_path.reverse();
        sub_path.extend(self.goal_tree.chain(goal_end));
        self.solution = Some(sub_path.iter().map(|s| self.si.to_full(s)).collect());
        true
    }

    fn tree(&self, start: bool) -> &Tree {
        if start {
            &self.start_tree
        } else {
            &self.goal_tree
        }
    }

    /// Extends the start (or goal) tree from its nearest state toward `target` by at most `range`.
    /// `known_nearest` is the tree's nearest state to `target` and its distance, when the caller
    /// already knows them.
    fn grow(&mut self, start: bool, target: &[f64], known_nearest: Option<(usize, f64)>) -> Grow {
        let RrtConnect {
            si,
            start_tree,
            goal_tree,
            scratch,
            near,
            range,
            ..
        } = self;
        let tree = if start { start_tree } else { goal_tree };
        let space = si.space();
        let Some((nearest, d)) =
            known_nearest.or_else(|| tree.states.nearest_with_distance(space, target))
        else {
            return Grow::Trapped;
        };
        near.copy_from_slice(tree.states.point(nearest));
        let reach = d <= *range;
        let new_state: &[f64] = if reach {
            target
        } else {
            space.interpolate(near, target, *range / d, scratch);
            if space.distance(near, scratch) == 0.0 {
                return Grow::Trapped;
            }
            scratch
        };
        if !si.check_motion(near, new_state) {
            return Grow::Trapped;
        }
        let index = tree.add(si.space(), new_state, nearest as u32);
        if reach {
            Grow::Reached(index)
        } else {
            Grow::Advanced(index, d)
        }
    }
}
