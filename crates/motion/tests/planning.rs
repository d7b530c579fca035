//! End-to-end planning on the office, shelf and mobile-arm fixtures, plus bad-input handling.

#[path = "../benches/fixtures/mod.rs"]
mod fixtures;

use std::sync::Arc;

use fixtures::*;
use motion::{
    Budget, GoalFn, GoalRegion, GoalState, PlanError, RrtConnect, RrtConnectSettings, Se2Space,
    StateError, StateSpace, StateValidityChecker, Subspace, ValidityFn, check_path,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn settings(seed: u64) -> RrtConnectSettings {
    RrtConnectSettings {
        seed,
        resolution: OFFICE_RESOLUTION,
        ..RrtConnectSettings::default()
    }
}

fn with_resolution(seed: u64, resolution: f64) -> RrtConnectSettings {
    RrtConnectSettings {
        resolution,
        ..settings(seed)
    }
}

/// Start at the start, end in the goal, non-moving components untouched, valid at 4× resolution.
fn assert_sound_path<S: StateSpace, V: StateValidityChecker, G: GoalRegion>(
    planner: &RrtConnect<S, V, G>,
    path: &[Vec<f64>],
) {
    let si = planner.space_information();
    assert_eq!(path.first().map(Vec::as_slice), Some(si.start()));
    assert!(planner.goal().is_satisfied(path.last().expect("non-empty")));
    let moving = si.subspace().moving();
    for state in path {
        for (i, (v, s)) in state.iter().zip(si.start()).enumerate() {
            if !moving.contains(&i) {
                assert_eq!(v.to_bits(), s.to_bits(), "fixed component {i} changed");
            }
        }
    }
    check_path(si.subspace(), si.checker(), path, si.resolution() / 4.0)
        .expect("valid at 4x resolution");
}

fn office_planner(seed: u64) -> RrtConnect<Se2Space, BaseChecker, GoalState<Se2Space>> {
    let scene = Arc::new(office_scene());
    let goal = GoalState::new(Subspace::full(office_space()), OFFICE_GOAL.to_vec(), 1e-6);
    RrtConnect::new(
        Subspace::full(office_space()),
        BaseChecker::new(scene),
        goal,
        OFFICE_START.to_vec(),
        settings(seed),
    )
    .expect("valid problem")
}

#[test]
fn office_base_plans_through_both_doors() {
    for seed in 0..3 {
        let mut planner = office_planner(seed);
        let outcome = planner
            .solve(Budget::Iterations(20_000))
            .expect("goal is sampleable");
        let path = outcome.path.expect("office is solvable");
        assert_sound_path(&planner, &path);
        let stats = outcome.statistics;
        assert!(stats.validity_checks > 0 && stats.memory_bytes > 0 && stats.goal_samples == 1);
        let mut simplified = path.clone();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let before = planner.space_information().path_length(&simplified);
        planner
            .space_information_mut()
            .simplify(&mut simplified, &mut rng, 5);
        let after = planner.space_information().path_length(&simplified);
        assert!(
            after <= before + 1e-9,
            "simplification lengthened {before} -> {after}"
        );
        assert_sound_path(&planner, &simplified);
    }
}

#[test]
fn shelf_chain_reaches_between_shelves() {
    let joints = 7;
    let checker = ShelfChecker {
        scene: Arc::new(shelves_scene()),
        chain: PlanarChain::new(joints, 0.25, 0.03),
    };
    let space = chain_space(joints);
    let goal = GoalState::new(Subspace::full(space.clone()), shelves_goal(joints), 1e-6);
    let mut planner = RrtConnect::new(
        Subspace::full(space),
        checker,
        goal,
        shelves_start(joints),
        with_resolution(3, SHELVES_RESOLUTION),
    )
    .expect("valid");
    let outcome = planner
        .solve(Budget::Iterations(50_000))
        .expect("goal valid");
    let path = outcome.path.expect("shelf problem is solvable");
    assert_sound_path(&planner, &path);
}

#[test]
fn arm_only_plan_keeps_the_base_exactly_still() {
    let joints = 7;
    let full_space = mobile_arm_space(joints);
    let arm_space = motion::RealVectorSpace::bounded(&vec![(-2.6, 2.6); joints]).expect("valid");
    let moving: Vec<usize> = (3..3 + joints).collect();
    let sub = Subspace::new(arm_space, moving, full_space.dimension()).expect("valid subspace");
    let checker = MobileArmChecker::new(Arc::new(office_scene()), joints);
    let target = vec![0.0; joints];
    let goal = GoalState::new(sub.clone(), target, 1e-6);
    let mut planner = RrtConnect::new(
        sub,
        checker,
        goal,
        mobile_arm_start(joints),
        with_resolution(5, MOBILE_ARM_RESOLUTION),
    )
    .expect("valid");
    let path = planner
        .solve(Budget::Iterations(20_000))
        .expect("goal valid")
        .path
        .expect("solvable");
    assert_sound_path(&planner, &path);
}

#[test]
fn mobile_arm_plans_in_ten_dimensions() {
    let joints = 7;
    let space = mobile_arm_space(joints);
    let checker = MobileArmChecker::new(Arc::new(office_scene()), joints);
    let goal = GoalState::new(Subspace::full(space.clone()), mobile_arm_goal(joints), 1e-6);
    let mut planner = RrtConnect::new(
        Subspace::full(space),
        checker,
        goal,
        mobile_arm_start(joints),
        with_resolution(1, MOBILE_ARM_RESOLUTION),
    )
    .expect("valid");
    let path = planner
        .solve(Budget::Iterations(50_000))
        .expect("goal valid")
        .path
        .expect("solvable");
    assert_sound_path(&planner, &path);
}

#[test]
fn same_seed_same_result() {
    let run = || {
        let mut p = office_planner(11);
        let o = p.solve(Budget::Iterations(20_000)).expect("ok");
        (
            o.path,
            o.statistics.iterations,
            o.statistics.validity_checks,
            o.statistics.start_tree_size,
        )
    };
    assert_eq!(run(), run());
}

#[test]
fn resuming_equals_one_long_call_and_trees_never_shrink() {
    let mut long = office_planner(7);
    let long_outcome = long.solve(Budget::Iterations(20_000)).expect("ok");
    let mut sliced = office_planner(7);
    let mut previous = sliced.statistics();
    let mut outcome = None;
    for _ in 0..2_000 {
        let o = sliced.solve(Budget::Iterations(10)).expect("ok");
        let s = o.statistics;
        assert!(
            s.start_tree_size >= previous.start_tree_size
                && s.goal_tree_size >= previous.goal_tree_size
        );
        assert!(
            s.iterations >= previous.iterations && s.validity_checks >= previous.validity_checks
        );
        previous = s;
        if o.path.is_some() {
            outcome = Some(o);
            break;
        }
    }
    let outcome = outcome.expect("sliced planning solves within the same total budget");
    assert_eq!(outcome.path, long_outcome.path);
    assert_eq!(
        outcome.statistics.iterations,
        long_outcome.statistics.iterations
    );
    // A solved planner answers again without more work.
    let again = sliced.solve(Budget::Iterations(100)).expect("ok");
    assert_eq!(again.statistics.iterations, outcome.statistics.iterations);
    assert_eq!(again.path, outcome.path);
}

#[test]
fn walled_off_goal_returns_nothing_within_budget() {
    // A wall across the whole floor: the east side cannot be reached.
    let scene = collision::CollisionScene::new(vec![collision::Obstacle::axis_aligned_box(
        "blocking-wall",
        [6.0, 3.0, 1.0],
        [0.1, 3.5, 1.0],
    )])
    .expect("valid");
    let goal = GoalState::new(Subspace::full(office_space()), OFFICE_GOAL.to_vec(), 1e-6);
    let mut planner = RrtConnect::new(
        Subspace::full(office_space()),
        BaseChecker::new(Arc::new(scene)),
        goal,
        OFFICE_START.to_vec(),
        settings(2),
    )
    .expect("valid");
    let outcome = planner.solve(Budget::Iterations(3_000)).expect("ok");
    assert!(outcome.path.is_none());
    assert_eq!(outcome.statistics.iterations, 3_000);
    assert!(outcome.statistics.start_tree_size > 1 && outcome.statistics.goal_tree_size > 1);
}

#[test]
fn goal_region_sampler_feeds_the_goal_tree() {
    // Any pose in the east room facing any way.
    let goal = GoalFn::new(
        |s: &[f64]| s[0] >= 9.0 && s[1] >= 4.5,
        |rng: &mut dyn rand::Rng, s: &mut [f64]| {
            use rand::RngExt;
            s[0] = rng.random_range(9.0..11.5);
            s[1] = rng.random_range(4.5..5.5);
            s[2] = rng.random_range(-3.0..3.0);
            true
        },
    );
    let mut planner = RrtConnect::new(
        Subspace::full(office_space()),
        BaseChecker::new(Arc::new(office_scene())),
        goal,
        OFFICE_START.to_vec(),
        settings(4),
    )
    .expect("valid");
    let outcome = planner.solve(Budget::Iterations(20_000)).expect("ok");
    let path = outcome.path.clone().expect("solvable");
    assert_sound_path(&planner, &path);
    assert!(outcome.statistics.goal_samples >= 1);
}

fn free() -> ValidityFn<fn(&[f64]) -> bool> {
    ValidityFn(|_| true)
}

#[test]
fn bad_input_is_a_typed_error() {
    let sub = || Subspace::full(office_space());
    let goal = || GoalState::new(sub(), OFFICE_GOAL.to_vec(), 1e-6);
    let make = |start: Vec<f64>, s: RrtConnectSettings| {
        RrtConnect::new(sub(), free(), goal(), start, s).err()
    };
    let ok = OFFICE_START.to_vec();
    assert_eq!(
        make(vec![1.0, 1.0], settings(0)),
        Some(PlanError::InvalidStart(StateError::WrongLength {
            expected: 3,
            got: 2
        }))
    );
    assert!(matches!(
        make(vec![1.0, f64::NAN, 0.0], settings(0)),
        Some(PlanError::InvalidStart(StateError::NotFinite {
            index: 1,
            ..
        }))
    ));
    assert!(matches!(
        make(vec![13.0, 1.0, 0.0], settings(0)),
        Some(PlanError::InvalidStart(StateError::OutOfBounds {
            index: 0,
            ..
        }))
    ));
    for resolution in [0.0, -0.01, f64::NAN] {
        assert!(matches!(
            make(
                ok.clone(),
                RrtConnectSettings {
                    resolution,
                    ..settings(0)
                }
            ),
            Some(PlanError::InvalidResolution { .. })
        ));
    }
    for range in [0.0, -1.0, f64::INFINITY] {
        assert!(matches!(
            make(
                ok.clone(),
                RrtConnectSettings {
                    range: Some(range),
                    ..settings(0)
                }
            ),
            Some(PlanError::InvalidRange { .. })
        ));
    }
    // Start inside the desk.
    let in_desk = RrtConnect::new(
        sub(),
        BaseChecker::new(Arc::new(office_scene())),
        goal(),
        vec![2.0, 3.0, 0.0],
        settings(0),
    )
    .err();
    assert_eq!(in_desk, Some(PlanError::StartInCollision));
    assert!(matches!(
        motion::Se2Space::new(
            motion::Interval::new(2.0, 1.0),
            motion::Interval::new(0.0, 1.0)
        ),
        Err(motion::SpaceError::InvertedBounds { .. })
    ));
}

#[test]
fn empty_or_invalid_goal_regions_are_reported() {
    let empty = GoalFn::new(
        |_: &[f64]| false,
        |_: &mut dyn rand::Rng, _: &mut [f64]| false,
    );
    let mut planner = RrtConnect::new(
        Subspace::full(office_space()),
        free(),
        empty,
        OFFICE_START.to_vec(),
        settings(0),
    )
    .expect("valid");
    assert_eq!(
        planner.solve(Budget::Iterations(10)),
        Err(PlanError::GoalSamplingFailed { attempts: 100 })
    );
    // A goal state inside a desk can never root the goal tree.
    let in_desk = GoalState::new(Subspace::full(office_space()), vec![2.0, 3.0, 0.0], 1e-6);
    let mut planner = RrtConnect::new(
        Subspace::full(office_space()),
        BaseChecker::new(Arc::new(office_scene())),
        in_desk,
        OFFICE_START.to_vec(),
        settings(0),
    )
    .expect("valid");
    assert_eq!(
        planner.solve(Budget::Iterations(10)),
        Err(PlanError::GoalSamplingFailed { attempts: 1 })
    );
    // NaN goal samples are skipped, not planned to.
    let nan = GoalFn::new(
        |_: &[f64]| false,
        |_: &mut dyn rand::Rng, s: &mut [f64]| {
            s[0] = f64::NAN;
            true
        },
    );
    let mut planner = RrtConnect::new(
        Subspace::full(office_space()),
        free(),
        nan,
        OFFICE_START.to_vec(),
        settings(0),
    )
    .expect("valid");
    assert!(matches!(
        planner.solve(Budget::Iterations(10)),
        Err(PlanError::GoalSamplingFailed { .. })
    ));
}

#[test]
fn start_already_in_goal_gives_a_one_state_path() {
    let goal = GoalState::new(Subspace::full(office_space()), OFFICE_START.to_vec(), 1e-6);
    let mut planner = RrtConnect::new(
        Subspace::full(office_space()),
        free(),
        goal,
        OFFICE_START.to_vec(),
        settings(0),
    )
    .expect("valid");
    let outcome = planner.solve(Budget::Iterations(10)).expect("ok");
    assert_eq!(outcome.path, Some(vec![OFFICE_START.to_vec()]));
}

#[test]
fn planners_are_send() {
    fn assert_send<T: Send>() {}
    assert_send::<RrtConnect<Se2Space, BaseChecker, GoalState<Se2Space>>>();
    assert_send::<
        RrtConnect<motion::CompoundSpace, Arc<dyn StateValidityChecker>, Arc<dyn GoalRegion>>,
    >();
}

#[test]
fn fixture_starts_and_goals_are_valid() {
    let base = BaseChecker::new(Arc::new(office_scene()));
    assert!(base.is_valid(&OFFICE_START) && base.is_valid(&OFFICE_GOAL));
    let shelf = ShelfChecker {
        scene: Arc::new(shelves_scene()),
        chain: PlanarChain::new(7, 0.25, 0.03),
    };
    assert!(shelf.is_valid(&shelves_start(7)) && shelf.is_valid(&shelves_goal(7)));
    let arm = MobileArmChecker::new(Arc::new(office_scene()), 7);
    assert!(arm.is_valid(&mobile_arm_start(7)), "folded start");
    assert!(arm.is_valid(&mobile_arm_goal(7)), "stretched goal");
    // The slot is narrow: a small turn of the first joint hits a board.
    let mut bent = shelves_start(7);
    bent[0] = 0.2;
    assert!(!shelf.is_valid(&bent));
}

/// The analytic checkers of the OMPL comparison decide exactly what the parry checkers decide.
#[test]
fn analytic_checkers_agree_with_parry() {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let office = Arc::new(office_scene());
    type Pair = (
        Box<dyn StateSpace>,
        Box<dyn StateValidityChecker>,
        Box<dyn StateValidityChecker>,
    );
    let pairs: [Pair; 3] = [
        (
            Box::new(office_space()),
            Box::new(BaseChecker::new(office.clone())),
            Box::new(SquareChecker {
                rectangles: office_rectangles(),
                half_side: BASE_HALF_SIDE,
            }),
        ),
        (
            Box::new(chain_space(7)),
            Box::new(ShelfChecker {
                scene: Arc::new(shelves_scene()),
                chain: PlanarChain::new(7, 0.25, 0.03),
            }),
            Box::new(ShelfSatChecker::new(7)),
        ),
        (
            Box::new(mobile_arm_space(7)),
            Box::new(MobileArmChecker::new(office, 7)),
            Box::new(MobileArmSatChecker::new(7)),
        ),
    ];
    for (space, parry, sat) in &pairs {
        let mut s = vec![0.0; space.dimension()];
        let (mut valid, mut invalid) = (0, 0);
        for _ in 0..4000 {
            space.sample_uniform(&mut rng, &mut s);
            let expected = parry.is_valid(&s);
            assert_eq!(sat.is_valid(&s), expected, "{space:?} at {s:?}");
            if expected { valid += 1 } else { invalid += 1 }
        }
        // Both answers occur, so the agreement is not vacuous.
        assert!(
            valid > 100 && invalid > 100,
            "{valid} valid, {invalid} invalid"
        );
    }
    let shelf = ShelfSatChecker::new(7);
    assert!(shelf.is_valid(&shelves_start(7)) && shelf.is_valid(&shelves_goal(7)));
    let arm = MobileArmSatChecker::new(7);
    assert!(arm.is_valid(&mobile_arm_start(7)) && arm.is_valid(&mobile_arm_goal(7)));
}

#[test]
fn a_time_budget_keeps_drawing_goal_samples_until_one_is_valid() {
    // A sampler that yields a valid goal only on its 250th draw: one batch of 100 attempts
    // (what an iteration budget allows) fails, a time budget goes on drawing and plans.
    let make = || {
        let draws = std::sync::atomic::AtomicU32::new(0);
        GoalFn::new(
            |s: &[f64]| (s[0] - 10.0).abs() < 1e-9 && (s[1] - 5.0).abs() < 1e-9,
            move |_: &mut dyn rand::Rng, s: &mut [f64]| {
                let n = draws.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                s.copy_from_slice(&[10.0, 5.0, 0.0]);
                n >= 250
            },
        )
    };
    let planner = |goal| {
        RrtConnect::new(
            Subspace::full(office_space()),
            BaseChecker::new(Arc::new(office_scene())),
            goal,
            OFFICE_START.to_vec(),
            settings(5),
        )
        .expect("valid")
    };
    assert_eq!(
        planner(make()).solve(Budget::Iterations(1_000)),
        Err(PlanError::GoalSamplingFailed { attempts: 100 })
    );
    let mut timed = planner(make());
    let outcome = timed
        .solve(Budget::Time(std::time::Duration::from_secs(30)))
        .expect("a goal is drawn within the slice");
    assert!(outcome.path.is_some());
    assert!(outcome.statistics.goal_samples >= 250);
}
