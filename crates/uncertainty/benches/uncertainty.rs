//! Benchmarks: point lookup, probability of a 10 000-state plan, distance transform of a
//! 1000 × 1000 grid, painting a 366 m × 50 m hall with 10 to 1000 areas.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use uncertainty::{
    Area, AreasSpec, Bounds2, DistanceFalloff, FeasibilityMap, Lookup, Probability, Shape,
    ValueRange, Wall2d, WallSpec, areas, distance_to_walls, plan_probability,
    squared_distance_transform,
};

/// A deterministic stream of numbers in [0, 1) (64-bit LCG, top 53 bits).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// An office-like floor: outer walls and a grid of interior walls with door gaps.
fn office(size: f64, resolution: f64) -> WallSpec {
    let mut walls = Vec::new();
    let t = 0.1;
    for (from, to) in [
        ([0.0, 0.0], [size, 0.0]),
        ([0.0, size], [size, size]),
        ([0.0, 0.0], [0.0, size]),
        ([size, 0.0], [size, size]),
    ] {
        walls.push(Wall2d::Segment {
            from,
            to,
            thickness: t,
        });
    }
    let rooms = (size / 8.0).floor() as usize;
    for i in 1..rooms {
        let c = i as f64 * 8.0;
        for j in 0..rooms {
            let (a, b) = (j as f64 * 8.0 + 1.0, j as f64 * 8.0 + 8.0);
            walls.push(Wall2d::Segment {
                from: [c, a],
                to: [c, b],
                thickness: t,
            });
            walls.push(Wall2d::Segment {
                from: [a, c],
                to: [b, c],
                thickness: t,
            });
        }
    }
    WallSpec {
        bounds: Bounds2::new([0.0, 0.0], [size, size]),
        resolution,
        walls,
        falloff: DistanceFalloff::default(),
        range: ValueRange::PAPER,
    }
}

fn map(lookup: Lookup) -> FeasibilityMap {
    distance_to_walls(&office(40.0, 0.05))
        .expect("valid office")
        .with_lookup(lookup)
}

fn bench_lookup(c: &mut Criterion) {
    let mut rng = Lcg(7);
    let points: Vec<[f64; 2]> = (0..1000)
        .map(|_| [rng.next() * 40.0, rng.next() * 40.0])
        .collect();
    for (name, lookup) in [("nearest", Lookup::Nearest), ("bilinear", Lookup::Bilinear)] {
        let map = map(lookup);
        c.bench_function(&format!("value_at/{name}/1000_points"), |b| {
            b.iter(|| {
                let mut sum = 0.0;
                for p in &points {
                    sum += map.value_at(p[0], p[1]).get();
                }
                black_box(sum)
            })
        });
    }
}

fn bench_plan(c: &mut Criterion) {
    // 10 000 states around the office 0.3 m inside its outer walls, jittered by up to 2 cm.
    // The path stays bright, so the walk never stops early at the range minimum.
    let mut rng = Lcg(11);
    let corners = [
        [0.3, 0.3],
        [39.7, 0.3],
        [39.7, 39.7],
        [0.3, 39.7],
        [0.3, 0.3],
    ];
    let states = 10_000;
    let path: Vec<[f64; 2]> = (0..states)
        .map(|i| {
            let u = i as f64 / (states - 1) as f64 * 4.0;
            let side = (u.floor() as usize).min(3);
            let t = u - side as f64;
            let (a, b) = (corners[side], corners[side + 1]);
            [
                a[0] + (b[0] - a[0]) * t + (rng.next() - 0.5) * 0.04,
                a[1] + (b[1] - a[1]) * t + (rng.next() - 0.5) * 0.04,
            ]
        })
        .collect();
    for (name, lookup) in [("nearest", Lookup::Nearest), ("bilinear", Lookup::Bilinear)] {
        let map = map(lookup);
        let value = plan_probability(&map, path.iter().copied()).expect("finite path");
        assert_eq!(value.get(), 1.0, "the benchmark path must stay bright");
        c.bench_function(&format!("plan_probability/{name}/10k_states"), |b| {
            b.iter(|| black_box(plan_probability(&map, path.iter().copied())))
        });
    }
}

fn bench_distance(c: &mut Criterion) {
    let (w, h) = (1000, 1000);
    let mut rng = Lcg(13);
    let sites: Vec<bool> = (0..w * h).map(|_| rng.next() < 0.001).collect();
    c.bench_function("squared_distance_transform/1000x1000", |b| {
        b.iter(|| black_box(squared_distance_transform(&sites, w, h)))
    });
    // The whole builder: 50 m × 50 m at 5 cm is 1000 × 1000 cells (plus a 2.5 m margin).
    let spec = office(50.0, 0.05);
    c.bench_function("distance_to_walls/office_1000x1000", |b| {
        b.iter(|| black_box(distance_to_walls(&spec)))
    });
}

/// A 366 m × 50 m hall at 0.1 m (3660 × 500 cells) with `count` dark discs of radius 0.8–2 m
/// at random places, hard-edged or with a 0.5 m soft edge.
fn hall(count: usize, soft_edge: f64) -> AreasSpec {
    let mut rng = Lcg(17);
    let areas = (0..count)
        .map(|_| Area {
            shape: Shape::Circle {
                center: [rng.next() * 366.0, rng.next() * 50.0],
                radius: 0.8 + rng.next() * 1.2,
            },
            value: Probability::new(0.1 + rng.next() * 0.5).expect("in [0, 1]"),
        })
        .collect();
    AreasSpec {
        bounds: Bounds2::new([0.0, 0.0], [366.0, 50.0]),
        resolution: 0.1,
        background: Probability::ONE,
        areas,
        soft_edge,
        range: ValueRange::PAPER,
    }
}

fn bench_areas(c: &mut Criterion) {
    let mut group = c.benchmark_group("areas/hall_3660x500");
    group.sample_size(20);
    for count in [10, 100, 1000] {
        for (label, soft_edge) in [("hard", 0.0), ("soft", 0.5)] {
            let spec = hall(count, soft_edge);
            group.bench_function(format!("{count}_discs_{label}"), |b| {
                b.iter(|| black_box(areas(&spec)))
            });
        }
    }
    group.finish();
}

criterion_group!(
    benches,
    bench_lookup,
    bench_plan,
    bench_distance,
    bench_areas
);
criterion_main!(benches);
