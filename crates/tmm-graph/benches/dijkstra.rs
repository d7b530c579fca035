//! Dijkstra task-path selection and TMM construction on a paper-sized TMM (10 task vertices,
//! 15 task edges × 7 PR2 options) and on one 100 times larger, both layered
//! ([`tmm_graph::testing::layered`]).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use tmm_graph::testing::{layered, pr2_catalog};
use tmm_graph::{DijkstraCosts, Tmm, dijkstra_task_path};

/// A TMM part way through planning: some edges failed for a while, some were solved.
fn in_progress(vertices: usize, edges: usize) -> Tmm<()> {
    let mut tmm = Tmm::with_all_options(layered(vertices, edges), pr2_catalog())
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
            b.iter(|| Tmm::with_all_options(black_box(graph.clone()), pr2_catalog()))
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
