//! Nearest-neighbour search: linear scan against the metric tree, by tree size, in SE(2), in a
//! 7-joint space and in the 10-D mobile arm (SE(2) and 7 joints, a compound whose distance stops
//! adding components past the best so far). `motion::nn::default_tree_crossover` comes from
//! these numbers. `NEAREST_ONLY=mobile10` keeps the spaces whose name contains it.

#[path = "fixtures/mod.rs"]
mod fixtures;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use motion::StateSpace;
use motion::nn::NearestNeighbors;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn filled(space: &dyn StateSpace, count: usize, crossover: usize) -> NearestNeighbors {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut nn = NearestNeighbors::new(space.dimension(), crossover);
    let mut s = vec![0.0; space.dimension()];
    for _ in 0..count {
        space.sample_uniform(&mut rng, &mut s);
        nn.add(space, &s);
    }
    nn
}

fn nearest(c: &mut Criterion) {
    let spaces: Vec<(&str, Box<dyn StateSpace>)> = vec![
        ("se2", Box::new(fixtures::office_space())),
        ("joints7", Box::new(fixtures::chain_space(7))),
        ("mobile10", Box::new(fixtures::mobile_arm_space(7))),
    ];
    let only = std::env::var("NEAREST_ONLY").unwrap_or_default();
    for (name, space) in spaces
        .iter()
        .filter(|(name, _)| name.contains(only.as_str()))
    {
        let mut group = c.benchmark_group(format!("nearest_{name}"));
        for count in [32usize, 64, 128, 256, 512, 2048, 8192] {
            for (kind, crossover) in [("linear", usize::MAX), ("tree", 0)] {
                let nn = filled(space.as_ref(), count, crossover);
                let mut rng = ChaCha8Rng::seed_from_u64(2);
                let mut q = vec![0.0; space.dimension()];
                group.bench_with_input(BenchmarkId::new(kind, count), &count, |b, _| {
                    b.iter(|| {
                        space.sample_uniform(&mut rng, &mut q);
                        nn.nearest(space.as_ref(), &q)
                    })
                });
            }
        }
        group.finish();
    }
}

criterion_group!(benches, nearest);
criterion_main!(benches);
