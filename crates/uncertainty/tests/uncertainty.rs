//! End-to-end properties of maps and plan probabilities through the public API.

use proptest::prelude::*;
use uncertainty::{
    Area, AreasSpec, Bounds2, DistanceFalloff, FeasibilityMap, Grid, Lookup, MapSpec, OutsideValue,
    Probability, Shape, ValueRange, Wall2d, WallSpec, areas, distance_to_walls, plan_probability,
    solution_probability,
};

const SIDE: usize = 20;

fn p(v: f64) -> Probability {
    Probability::new(v).expect("valid probability")
}

/// A SIDE × SIDE map, all white except one dark row (`horizontal`) or column.
fn stripe_map(
    origin: [f64; 2],
    resolution: f64,
    index: usize,
    horizontal: bool,
    dark: f64,
) -> FeasibilityMap {
    let grid = Grid::new(origin, resolution, SIDE, SIDE).expect("valid grid");
    let mut values = vec![1.0; SIDE * SIDE];
    for i in 0..SIDE {
        let (column, row) = if horizontal { (i, index) } else { (index, i) };
        values[grid.index(column, row)] = dark;
    }
    FeasibilityMap::new(grid, values, ValueRange::PAPER).expect("valid values")
}

fn world(map: &FeasibilityMap, cell: [f64; 2]) -> [f64; 2] {
    let o = map.origin();
    [
        o[0] + cell[0] * map.resolution(),
        o[1] + cell[1] * map.resolution(),
    ]
}

/// Whether segment a–b meets the closed square [lo, hi] (Liang–Barsky clipping).
fn segment_meets_square(a: [f64; 2], b: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> bool {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for axis in 0..2 {
        let d = b[axis] - a[axis];
        if d == 0.0 {
            if a[axis] < lo[axis] || a[axis] > hi[axis] {
                return false;
            }
            continue;
        }
        let (mut ta, mut tb) = ((lo[axis] - a[axis]) / d, (hi[axis] - a[axis]) / d);
        if ta > tb {
            std::mem::swap(&mut ta, &mut tb);
        }
        t0 = t0.max(ta);
        t1 = t1.min(tb);
        if t0 > t1 {
            return false;
        }
    }
    true
}

fn random_map(values: &[f64], lookup: Lookup) -> FeasibilityMap {
    let grid = Grid::new([-1.0, 2.0], 0.5, 8, 8).expect("valid grid");
    FeasibilityMap::new(grid, values.to_vec(), ValueRange::PAPER)
        .expect("valid values")
        .with_lookup(lookup)
        .with_outside(OutsideValue::Value(p(0.05)))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// The issue's invariant: a segment crossing a one-cell dark stripe always sees it.
    #[test]
    fn crossing_a_one_cell_stripe_always_sees_it(
        origin in (-50.0f64..50.0, -50.0f64..50.0),
        resolution in 0.01f64..2.0,
        index in 1usize..SIDE - 1,
        horizontal in any::<bool>(),
        dark in 0.1f64..0.95,
        along in (0.0f64..SIDE as f64, 0.0f64..SIDE as f64),
        before in 0.0f64..1.0,
        after in 0.0f64..1.0,
        bilinear in any::<bool>(),
    ) {
        let lookup = if bilinear { Lookup::Bilinear } else { Lookup::Nearest };
        let map = stripe_map([origin.0, origin.1], resolution, index, horizontal, dark)
            .with_lookup(lookup);
        // Across-stripe coordinates strictly before and strictly after the stripe's cells.
        let across_a = before * index as f64 * 0.999;
        let across_b = (index + 1) as f64 + 1e-3 + after * (SIDE - index - 1) as f64 * 0.999;
        let (a, b) = if horizontal {
            ([along.0, across_a], [along.1, across_b])
        } else {
            ([across_a, along.0], [across_b, along.1])
        };
        let (a, b) = (world(&map, a), world(&map, b));
        prop_assert!(map.value_at(a[0], a[1]).get() == 1.0 || lookup == Lookup::Bilinear);
        let seen = plan_probability(&map, [a, b]).expect("finite plan");
        prop_assert!((seen.get() - dark).abs() < 1e-9, "saw {seen}, stripe is {dark}");
        let reversed = plan_probability(&map, [b, a]).expect("finite plan");
        prop_assert!((reversed.get() - dark).abs() < 1e-9);
    }

    /// Nearest lookup: the walk equals the brute-force minimum over every closed cell the
    /// segment meets (cells beyond the map taking the outside value).
    #[test]
    fn nearest_walk_is_the_exact_supercover_minimum(
        values in proptest::collection::vec(0.1f64..=1.0, 64),
        a in (-2.0f64..4.0, 1.0f64..7.0),
        b in (-2.0f64..4.0, 1.0f64..7.0),
    ) {
        let map = random_map(&values, Lookup::Nearest);
        let (a, b) = ([a.0, a.1], [b.0, b.1]);
        let walked = plan_probability(&map, [a, b]).expect("finite plan").get();
        let mut expected = f64::INFINITY;
        // Cells -3..=10 cover every point the segment can reach.
        for row in -3i64..=10 {
            for column in -3i64..=10 {
                let lo = [-1.0 + column as f64 * 0.5, 2.0 + row as f64 * 0.5];
                let hi = [lo[0] + 0.5, lo[1] + 0.5];
                if segment_meets_square(a, b, lo, hi) {
                    let inside = (0..8).contains(&column) && (0..8).contains(&row);
                    let value = if inside {
                        map.cell(column as usize, row as usize).expect("inside").get()
                    } else {
                        // The outside value 0.05, clamped into the paper's range.
                        0.1
                    };
                    expected = expected.min(value);
                }
            }
        }
        prop_assert_eq!(walked, expected);
    }

    /// Bilinear lookup: the walk is never brighter than any sampled point and is within the
    /// sampling error of the densest sampling.
    #[test]
    fn bilinear_walk_is_the_exact_minimum_along_the_segment(
        values in proptest::collection::vec(0.1f64..=1.0, 64),
        a in (-0.9f64..2.9, 2.1f64..5.9),
        b in (-0.9f64..2.9, 2.1f64..5.9),
    ) {
        let map = random_map(&values, Lookup::Bilinear);
        let (a, b) = ([a.0, a.1], [b.0, b.1]);
        let walked = plan_probability(&map, [a, b]).expect("finite plan").get();
        let samples = 4000;
        let mut sampled = f64::INFINITY;
        for i in 0..=samples {
            let t = i as f64 / samples as f64;
            let q = [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
            sampled = sampled.min(map.value_at(q[0], q[1]).get());
        }
        prop_assert!(walked <= sampled + 1e-12, "walk {walked} brighter than sample {sampled}");
        // Interpolant slope is at most 0.9 per half-metre cell; sample spacing below 2 mm.
        prop_assert!(sampled - walked <= 0.9 / 0.5 * 0.0015 + 1e-12, "walk {walked}, samples {sampled}");
    }

    /// A plan is never brighter than any of its states, and adding states never brightens it.
    #[test]
    fn plan_probability_is_a_monotone_minimum(
        values in proptest::collection::vec(0.1f64..=1.0, 64),
        states in proptest::collection::vec((-2.0f64..4.0, 1.0f64..7.0), 1..12),
        bilinear in any::<bool>(),
    ) {
        let lookup = if bilinear { Lookup::Bilinear } else { Lookup::Nearest };
        let map = random_map(&values, lookup);
        let states: Vec<[f64; 2]> = states.into_iter().map(|(x, y)| [x, y]).collect();
        let whole = plan_probability(&map, states.iter().copied()).expect("finite plan");
        for s in &states {
            prop_assert!(whole <= map.value_at(s[0], s[1]));
        }
        let prefix = plan_probability(&map, states[..states.len().div_ceil(2)].iter().copied())
            .expect("finite plan");
        prop_assert!(whole <= prefix);
    }

    /// The solution probability is a weighted mean: between its plans' extremes.
    #[test]
    fn solution_probability_lies_between_its_plans(
        plans in proptest::collection::vec((0.0f64..=1.0, 0.001f64..100.0), 1..20),
    ) {
        let plans: Vec<(Probability, f64)> = plans.into_iter().map(|(q, l)| (p(q), l)).collect();
        let value = solution_probability(&plans).expect("valid plans");
        let lo = plans.iter().map(|x| x.0).min().expect("non-empty");
        let hi = plans.iter().map(|x| x.0).max().expect("non-empty");
        prop_assert!(lo.get() - 1e-12 <= value.get() && value.get() <= hi.get() + 1e-12);
    }
}

/// The paper's Fig. 2 situation: the direct route crosses a dark area, the detour does not.
#[test]
fn detour_around_a_dark_area_scores_higher_than_the_direct_route() {
    let map = areas(&AreasSpec {
        bounds: Bounds2::new([0.0, 0.0], [10.0, 6.0]),
        resolution: 0.05,
        background: Probability::ONE,
        areas: vec![Area {
            shape: Shape::Rectangle {
                min: [4.0, 0.0],
                max: [6.0, 4.0],
            },
            value: p(0.1),
        }],
        soft_edge: 0.0,
        range: ValueRange::PAPER,
    })
    .expect("valid areas");
    let direct = plan_probability(&map, [[1.0, 1.0], [9.0, 1.0]]).expect("finite");
    let detour = [[1.0, 1.0], [3.0, 5.0], [7.0, 5.0], [9.0, 1.0]];
    let around = plan_probability(&map, detour).expect("finite");
    assert_eq!(direct.get(), 0.1);
    assert_eq!(around.get(), 1.0);
    // An arm-only plan at the start plus the base plan.
    let solution = solution_probability(&[(p(1.0), 2.0), (direct, 8.0)]).expect("valid");
    assert!((solution.get() - (2.0 + 0.8) / 10.0).abs() < 1e-12);
}

/// A rotated wall footprint lights its own surroundings and the SVG layer lines up with it.
#[test]
fn rotated_wall_map_renders_in_its_frame() {
    let spec = WallSpec {
        bounds: Bounds2::new([0.0, 0.0], [8.0, 8.0]),
        resolution: 0.05,
        walls: vec![Wall2d::Rectangle {
            center: [4.0, 4.0],
            size: [6.0, 0.2],
            angle: std::f64::consts::FRAC_PI_4,
        }],
        falloff: DistanceFalloff::default(),
        range: ValueRange::PAPER,
    };
    let map = distance_to_walls(&spec).expect("valid");
    assert_eq!(map.value_at(5.0, 5.0).get(), 1.0);
    assert!((map.value_at(1.0, 7.0).get() - 0.1).abs() < 1e-12);
    // Perpendicular distance 1.5 m from the wall's axis, 1.4 m from its face.
    let offset = 1.5 / std::f64::consts::SQRT_2;
    let mid = map.value_at(4.0 - offset, 4.0 + offset).get();
    assert!(mid > 0.45 && mid < 0.7, "got {mid}");
}

/// A problem-file map spec builds the same map as the builder it names.
#[test]
fn spec_and_builder_agree() {
    let text = r#"
        builder = "areas"
        bounds = { min = [0.0, 0.0], max = [5.0, 5.0] }
        resolution = 0.1
        background = 0.8
        soft_edge = 0.5
        areas = [
            { shape = "oriented_rectangle", center = [2.5, 2.5], size = [2.0, 1.0], angle = 0.3, value = 0.2 },
            { shape = "circle", center = [1.0, 1.0], radius = 0.5, value = 0.5 },
        ]
    "#;
    let spec: MapSpec = toml::from_str(text).expect("valid spec");
    let from_spec = spec.build(std::path::Path::new("."), &[]).expect("builds");
    let direct = areas(&AreasSpec {
        bounds: Bounds2::new([0.0, 0.0], [5.0, 5.0]),
        resolution: 0.1,
        background: p(0.8),
        areas: vec![
            Area {
                shape: Shape::OrientedRectangle {
                    center: [2.5, 2.5],
                    size: [2.0, 1.0],
                    angle: 0.3,
                },
                value: p(0.2),
            },
            Area {
                shape: Shape::Circle {
                    center: [1.0, 1.0],
                    radius: 0.5,
                },
                value: p(0.5),
            },
        ],
        soft_edge: 0.5,
        range: ValueRange::PAPER,
    })
    .expect("builds");
    assert_eq!(from_spec, direct);
}
