//! Solvers and MDP assembly on TMM-shaped MDPs (7 actions per state, ~9 transitions per state).

use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use mdp::testing::TmmShape;
use mdp::{Mdp, MdpBuilder, Normalization, Outcome, SolveOptions, Solver, SolverWorkspace};
use std::hint::black_box;

const SIZES: [usize; 5] = [10, 100, 200, 10_000, 100_000];

/// The MDP as plain data, the way a planner holds it before building.
struct Parts {
    states: Vec<(String, bool)>,
    actions: Vec<(usize, String, Vec<Outcome>)>,
}

fn parts(mdp: &Mdp) -> Parts {
    let states = mdp
        .states()
        .map(|s| (mdp.state_name(s).to_owned(), mdp.is_terminal(s)))
        .collect();
    let actions = mdp
        .states()
        .flat_map(|s| mdp.actions_of(s))
        .map(|a| {
            (
                a.state().index(),
                mdp.action_name(a).to_owned(),
                mdp.outcomes(a).collect(),
            )
        })
        .collect();
    Parts { states, actions }
}

fn assemble(parts: &Parts) -> Mdp {
    let outcomes = parts.actions.iter().map(|a| a.2.len()).sum();
    let mut builder = MdpBuilder::with_capacity(parts.states.len(), parts.actions.len(), outcomes);
    let ids: Vec<_> = parts
        .states
        .iter()
        .map(|(name, terminal)| builder.add_state(name.as_str(), *terminal).unwrap())
        .collect();
    for (state, name, outcomes) in &parts.actions {
        builder
            .add_action(ids[*state], name, outcomes.iter().copied())
            .unwrap();
    }
    builder.build(Normalization::Normalize).unwrap()
}

fn build(c: &mut Criterion) {
    let mut group = c.benchmark_group("build");
    for n in SIZES {
        let shape = TmmShape::acyclic(n, 42);
        let parts = parts(&shape.build().unwrap());
        if n >= 10_000 {
            group.sample_size(10);
        }
        group.bench_with_input(BenchmarkId::new("assemble", n), &parts, |b, parts| {
            b.iter(|| assemble(black_box(parts)))
        });
        let builder = shape.builder().unwrap();
        group.bench_with_input(BenchmarkId::new("build_only", n), &builder, |b, builder| {
            b.iter_batched(
                || builder.clone(),
                |builder| builder.build(Normalization::Normalize).unwrap(),
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

fn solvers(c: &mut Criterion) {
    for (label, cyclic) in [("acyclic", false), ("cyclic", true)] {
        let mut group = c.benchmark_group(format!("solve_{label}"));
        for n in SIZES {
            let shape = if cyclic {
                TmmShape::cyclic(n, 42)
            } else {
                TmmShape::acyclic(n, 42)
            };
            let mdp = shape.build().unwrap();
            if n >= 10_000 {
                group.sample_size(10);
            }
            let mut solvers = vec![Solver::Auto, Solver::ValueIteration, Solver::GaussSeidel];
            if n <= 10_000 {
                solvers.push(Solver::PolicyIteration);
            }
            for solver in solvers {
                let options = SolveOptions {
                    solver,
                    ..SolveOptions::default()
                };
                let mut workspace = SolverWorkspace::new();
                group.bench_function(BenchmarkId::new(solver.name(), n), |b| {
                    b.iter(|| {
                        workspace
                            .solve(black_box(&mdp), &options)
                            .map(|solution| solution.values[0])
                            .unwrap()
                    })
                });
            }
        }
        group.finish();
    }
}

criterion_group!(benches, build, solvers);
criterion_main!(benches);
