//! Plan-time benchmarks on the fixture suite: SE(2) office, 7-joint chain between shelves,
//! 10-D mobile arm, and an arm-only plan in the office, each with a 3-D checker on the crate's
//! `CollisionScene` (the OMPL comparison in `benches/ompl/` gives it FCL twins) and (`_sat`) the
//! analytic 2-D checker shared with that comparison. Each measured plan uses a fresh seed. A
//! summary (median plan time, validity checks per second, memory, paths failing a re-check at 4×
//! the segment count) is printed to stderr; a filter that matches no benchmark (`-- nomatch`)
//! prints only the summary.

#[path = "fixtures/mod.rs"]
mod fixtures;

use std::sync::Arc;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use fixtures::*;
use motion::{
    Budget, GoalState, MotionValidator, RealVectorSpace, RrtConnect, RrtConnectSettings,
    StateSpace, StateValidityChecker, Subspace,
};

/// How much finer than planning a path's re-check steps (as `stamp-core` re-checks solutions).
const RECHECK_FACTOR: usize = 4;

struct Problem<S> {
    name: &'static str,
    subspace: Subspace<S>,
    checker: Arc<dyn StateValidityChecker>,
    start: Vec<f64>,
    goal: Vec<f64>,
    resolution: f64,
}

impl<S: StateSpace + Clone> Problem<S> {
    fn solve(&self, seed: u64) -> motion::PlanOutcome {
        let goal = GoalState::new(
            self.subspace.clone(),
            self.subspace.projected(&self.goal),
            1e-6,
        );
        let settings = RrtConnectSettings {
            seed,
            resolution: self.resolution,
            ..RrtConnectSettings::default()
        };
        let mut planner = RrtConnect::new(
            self.subspace.clone(),
            self.checker.clone(),
            goal,
            self.start.clone(),
            settings,
        )
        .expect("valid problem");
        let outcome = planner
            .solve(Budget::Iterations(1_000_000))
            .expect("goal valid");
        assert!(
            outcome.path.is_some(),
            "{} unsolved for seed {seed}",
            self.name
        );
        outcome
    }

    /// Whether `path` (full states) has a state the checker rejects when each segment is
    /// divided into `RECHECK_FACTOR` times the validator's segment count, as OMPL's
    /// `setValidSegmentCountFactor` does (the comparison in `benches/ompl/` re-checks the same
    /// way).
    fn fails_recheck(&self, path: &[Vec<f64>]) -> bool {
        let space = self.subspace.space();
        let validator = MotionValidator::new(space, self.resolution);
        let dimension = space.dimension();
        let (mut a, mut b, mut sub) = (
            vec![0.0; dimension],
            vec![0.0; dimension],
            vec![0.0; dimension],
        );
        let mut full = path[0].clone();
        path.windows(2).any(|pair| {
            self.subspace.project(&pair[0], &mut a);
            self.subspace.project(&pair[1], &mut b);
            let steps = validator.segment_count(space, &a, &b) * RECHECK_FACTOR;
            (1..steps).any(|j| {
                space.interpolate(&a, &b, j as f64 / steps as f64, &mut sub);
                self.subspace.embed(&sub, &mut full);
                !self.checker.is_valid(&full)
            })
        })
    }

    fn report(&self) {
        let runs = 30;
        let mut times = Vec::new();
        let (mut checks, mut spent, mut memory) = (0u64, Duration::ZERO, Vec::new());
        let mut plan_checks = Vec::new();
        let mut failing = 0;
        for seed in 0..runs {
            let started = Instant::now();
            let outcome = self.solve(1000 + seed);
            let t = started.elapsed();
            if outcome
                .path
                .as_deref()
                .is_some_and(|p| self.fails_recheck(p))
            {
                failing += 1;
            }
            times.push(t);
            spent += t;
            checks += outcome.statistics.validity_checks;
            plan_checks.push(outcome.statistics.validity_checks);
            memory.push(outcome.statistics.memory_bytes);
        }
        times.sort();
        memory.sort();
        plan_checks.sort();
        let mid = runs as usize / 2;
        eprintln!(
            "{:>20}: median {:>9.3} ms | {:>6.2} M validity checks/s | median {:>7} checks | median memory {:>6.1} KiB | {failing:>2} fail a {RECHECK_FACTOR}x re-check ({runs} seeds)",
            self.name,
            times[mid].as_secs_f64() * 1e3,
            checks as f64 / spent.as_secs_f64() / 1e6,
            plan_checks[mid],
            memory[mid] as f64 / 1024.0,
        );
    }
}

fn bench_problem<S: StateSpace + Clone>(c: &mut Criterion, p: Problem<S>) {
    // MOTION_BENCH_ONLY=a,b runs only the problems whose names are listed.
    if let Ok(only) = std::env::var("MOTION_BENCH_ONLY")
        && !only.split(',').any(|n| n == p.name)
    {
        return;
    }
    p.report();
    let mut seed = 0;
    c.bench_function(p.name, |b| {
        b.iter(|| {
            seed += 1;
            p.solve(seed)
        })
    });
}

// reason: one literal per benchmarked problem; splitting the list would only scatter it.
fn planners(c: &mut Criterion) {
    let office = Arc::new(office_scene());
    bench_problem(
        c,
        Problem {
            name: "office_se2",
            subspace: Subspace::full(office_space()),
            checker: Arc::new(BaseChecker::new(office.clone())),
            start: OFFICE_START.to_vec(),
            goal: OFFICE_GOAL.to_vec(),
            resolution: OFFICE_RESOLUTION,
        },
    );
    bench_problem(
        c,
        Problem {
            name: "office_se2_sat",
            subspace: Subspace::full(office_space()),
            checker: Arc::new(SquareChecker {
                rectangles: office_rectangles(),
                half_side: BASE_HALF_SIDE,
            }),
            start: OFFICE_START.to_vec(),
            goal: OFFICE_GOAL.to_vec(),
            resolution: OFFICE_RESOLUTION,
        },
    );
    let joints = 7;
    bench_problem(
        c,
        Problem {
            name: "shelves_7dof",
            subspace: Subspace::full(chain_space(joints)),
            checker: Arc::new(ShelfChecker {
                scene: Arc::new(shelves_scene()),
                chain: PlanarChain::new(joints, 0.25, 0.03),
            }),
            start: shelves_start(joints),
            goal: shelves_goal(joints),
            resolution: SHELVES_RESOLUTION,
        },
    );
    bench_problem(
        c,
        Problem {
            name: "shelves_7dof_sat",
            subspace: Subspace::full(chain_space(joints)),
            checker: Arc::new(ShelfSatChecker::new(joints)),
            start: shelves_start(joints),
            goal: shelves_goal(joints),
            resolution: SHELVES_RESOLUTION,
        },
    );
    let arm_space = RealVectorSpace::bounded(&vec![(-2.6, 2.6); joints]).expect("valid");
    let full_dimension = 3 + joints;
    bench_problem(
        c,
        Problem {
            name: "office_arm_only",
            subspace: Subspace::new(
                arm_space.clone(),
                (3..full_dimension).collect(),
                full_dimension,
            )
            .expect("valid"),
            checker: Arc::new(MobileArmChecker::new(office.clone(), joints)),
            start: mobile_arm_start(joints),
            goal: arm_only_goal(joints),
            resolution: MOBILE_ARM_RESOLUTION,
        },
    );
    bench_problem(
        c,
        Problem {
            name: "office_arm_only_sat",
            subspace: Subspace::new(arm_space, (3..full_dimension).collect(), full_dimension)
                .expect("valid"),
            checker: Arc::new(MobileArmSatChecker::new(joints)),
            start: mobile_arm_start(joints),
            goal: arm_only_goal(joints),
            resolution: MOBILE_ARM_RESOLUTION,
        },
    );
    bench_problem(
        c,
        Problem {
            name: "mobile_arm_10d",
            subspace: Subspace::full(mobile_arm_space(joints)),
            checker: Arc::new(MobileArmChecker::new(office, joints)),
            start: mobile_arm_start(joints),
            goal: mobile_arm_goal(joints),
            resolution: MOBILE_ARM_RESOLUTION,
        },
    );
    bench_problem(
        c,
        Problem {
            name: "mobile_arm_10d_sat",
            subspace: Subspace::full(mobile_arm_space(joints)),
            checker: Arc::new(MobileArmSatChecker::new(joints)),
            start: mobile_arm_start(joints),
            goal: mobile_arm_goal(joints),
            resolution: MOBILE_ARM_RESOLUTION,
        },
    );
}

/// The arm-only problem's goal: the base where it starts, the arm stretched out.
fn arm_only_goal(joints: usize) -> Vec<f64> {
    let mut g = mobile_arm_start(joints);
    g[3..].fill(0.0);
    g
}

criterion_group!(benches, planners);
criterion_main!(benches);
