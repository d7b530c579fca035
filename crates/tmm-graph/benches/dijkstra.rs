//! Dijkstra task-path selection and TMM construction on a paper-sized TMM (10 task vertices,
//! 15 task edges × 7 PR2 options) and on one 100 times larger.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use tmm_graph::{
    DijkstraCosts, GroupCatalog, TaskGraph, TaskGraphBuilder, Tmm, dijkstra_task_path,
};

/// A layered task graph: vertex 0 is the root, the last vertex the goal; every vertex gets an
/// edge from its predecessor and extra forward edges until `edges` edges exist. Deterministic
/// (a fixed linear congruential sequence picks the extra edges).
fn layered(vertices: usize, edges: usize) -> TaskGraph<()> {
    let mut builder = TaskGraphBuilder::new();
    for v in 0..vertices {
        builder.add_vertex(format!("v{v}"), ());
    }
    let mut pairs: Vec<(usize, usize)> = (1..vertices).map(|v| (v - 1, v)).collect();
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    while pairs.len() < edges {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1);
        let from = (state >> 33) as usize % (vertices - 1);
        let span = 2 + (state >> 17) as usize % 4;
        let to = (from + span).min(vertices - 1);
        if !pairs.contains(&(from, to)) {
            pairs.push((from, to));
        }
    }
    for (from, to) in pairs {
        builder.add_edge(format!("v{from}"), format!("v{to}"));
    }
    builder.root("v0").goal(format!("v{}", vertices - 1));
    builder.build().expect("the layered graph is valid")
}

/// A TMM part way through planning: some edges failed for a while, some were solved.
fn in_progress(vertices: usize, edges: usize) -> Tmm<()> {
    let mut tmm = Tmm::with_all_options(layered(vertices, edges), GroupCatalog::pr2())
        .expect("PR2 options are valid");
    let ids: Vec<_> = tmm.edge_ids().collect();
    for (k, id) in ids.into_iter().enumerate() {
        match k % 5 {
            0 => tmm
                .record_attempt(id, 0.5 * (k % 7) as f64)
                .expect("valid time"),
            1 => tmm
                .record_plan(id, 0.1 + 0.8 * ((k % 11) as f64 / 10.0), 3.0)
                .expect("valid plan"),
            2 => tmm.mark_infeasible(id).expect("valid edge"),
            _ => {}
        }
    }
    tmm
}

fn bench(c: &mut Criterion) {
    let costs = DijkstraCosts::default();
    for (label, vertices, edges) in [("paper_10v_15e", 10, 15), ("large_1000v_1500e", 1000, 1500)] {
        let tmm = in_progress(vertices, edges);
        assert_eq!(tmm.edge_count(), edges * 7);
        c.bench_function(&format!("dijkstra/{label}"), |b| {
            b.iter(|| dijkstra_task_path(black_box(&tmm), black_box(&costs)))
        });
        let graph = layered(vertices, edges);
        c.bench_function(&format!("build_tmm/{label}"), |b| {
            b.iter(|| Tmm::with_all_options(black_box(graph.clone()), GroupCatalog::pr2()))
        });
        c.bench_function(&format!("pair_queries/{label}"), |b| {
            b.iter(|| {
                let mut best = 0.0;
                for e in tmm.task_graph().edges() {
                    if tmm.pair_solved(e.from, e.to) {
                        best += tmm.pair_best_probability(e.from, e.to).unwrap_or(0.0);
                    }
                }
                best
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
