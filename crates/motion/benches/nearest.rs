//! Nearest-neighbour search: linear scan against the metric tree, by tree size, in SE(2) and in a
//! 7-joint space. `motion::nn::default_tree_crossover` comes from these numbers.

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
    ];
    for (name, space) in &spaces {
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
