//! SelectPossibleTaskPath: one Dijkstra call against one MDP call (update, solve, extract with
//! the paper's rule), on a TMM of the paper's size (10 task vertices, 14 task edges × 7 PR2
//! options) and on one 100 times larger, both part way through planning (some edges solved with
//! probabilities, some failed for a while, some infeasible).
//!
//! The planner's calls (`select_dijkstra`, `select_mdp_kept`) are measured as Algorithm 1 makes
//! them: before every call one edge's record changes, an attempt of Δt on the next edge (round
//! robin over the whole TMM) that is neither infeasible nor solved, and every eighth time a plan
//! on it too. Both selectors pay for the same record change. Every batch starts from the same
//! records (restored outside the timing). The MDP built afresh per call and `build_mdp` alone are measured on the
//! unchanged TMM.

use criterion::{Criterion, criterion_group, criterion_main};
use stamp_core::problem::{DijkstraParameters, MdpParameters};
use stamp_core::select::{self, Extraction};
use std::hint::black_box;
use std::time::{Duration, Instant};
use tmm_graph::testing::{layered, paper_priors, pr2_catalog};
use tmm_graph::{DijkstraCosts, EdgeId, Tmm};

/// The TMM with mixed records: per edge, in turn, untried, solved (probability 0.1–0.9),
/// failed for a while, infeasible, untried, failed briefly.
fn in_progress(vertices: usize, edges: usize) -> Tmm<()> {
    let mut tmm = Tmm::with_all_options(layered(vertices, edges), pr2_catalog())
        .expect("PR2 options are valid");
    fill_records(&mut tmm);
    tmm
}

/// The records of [`in_progress`], on a TMM without records.
fn fill_records(tmm: &mut Tmm<()>) {
    let ids: Vec<_> = tmm.edge_ids().collect();
    for (k, id) in ids.into_iter().enumerate() {
        match k % 6 {
            1 => {
                tmm.record_attempt(id, 0.5 * (1 + k % 4) as f64)
                    .expect("valid time");
                let p = 0.1 + 0.8 * ((k % 9) as f64 / 8.0);
                tmm.record_plan(id, p, 2.0 + (k % 5) as f64)
                    .expect("valid plan");
            }
            2 => tmm
                .record_attempt(id, 0.5 * (k % 13) as f64)
                .expect("valid time"),
            3 => tmm.mark_infeasible(id).expect("valid edge"),
            5 => tmm.record_attempt(id, 0.5).expect("valid time"),
            _ => {}
        }
    }
}

/// Algorithm 1's record changes between two calls, from the records of [`in_progress`].
struct Planning {
    tmm: Tmm<()>,
    /// Edges neither infeasible nor solved, in id order.
    open: Vec<EdgeId>,
    initial_open: Vec<EdgeId>,
    step: usize,
}

impl Planning {
    const DT: f64 = 0.5;

    fn new(vertices: usize, edges: usize) -> Self {
        let tmm = in_progress(vertices, edges);
        let open: Vec<EdgeId> = tmm
            .edges()
            .filter(|(_, e)| !e.record().infeasible && !e.record().solved)
            .map(|(id, _)| id)
            .collect();
        Self {
            tmm,
            initial_open: open.clone(),
            open,
            step: 0,
        }
    }

    /// Calls per batch: plans close an eighth of them, so at most a quarter of the open edges.
    fn batch(&self) -> u64 {
        2 * self.initial_open.len() as u64
    }

    /// Back to the records of [`in_progress`]. The round robin goes on where it was: short
    /// batches would otherwise only ever plan the first edges (near the root, where a change
    /// reaches the fewest states).
    fn restart(&mut self) {
        self.tmm.reset_records();
        fill_records(&mut self.tmm);
        self.open.clone_from(&self.initial_open);
    }

    /// One slice of planning on one edge.
    fn advance(&mut self) {
        let k = self.step % self.open.len();
        let edge = self.open[k];
        self.tmm.record_attempt(edge, Self::DT).expect("valid time");
        if self.step % 8 == 7 {
            let p = 0.1 + 0.8 * ((self.step / 8) % 9) as f64 / 8.0;
            self.tmm.record_plan(edge, p, 3.0).expect("valid plan");
            self.open.swap_remove(k);
        }
        self.step += 1;
    }
}

/// Times `iterations` calls of `call`, each after one [`Planning::advance`], in batches that
/// start from the same records; after each restart one call catches up, untimed.
fn time_planning(
    planning: &mut Planning,
    iterations: u64,
    mut call: impl FnMut(&Tmm<()>),
) -> Duration {
    let mut total = Duration::ZERO;
    let mut done = 0;
    while done < iterations {
        planning.restart();
        call(&planning.tmm);
        let batch = planning.batch().min(iterations - done);
        let started = Instant::now();
        for _ in 0..batch {
            planning.advance();
            call(black_box(&planning.tmm));
        }
        total += started.elapsed();
        done += batch;
    }
    total
}

fn bench(c: &mut Criterion) {
    let params = MdpParameters::default();
    let d = DijkstraParameters::default();
    let costs = DijkstraCosts::new(d.time_scale, d.solved_scale, d.infeasible_penalty)
        .expect("default costs are valid");
    for (label, vertices, edges) in [("paper_10v_14e", 10, 14), ("large_1000v_1400e", 1000, 1400)] {
        let tmm = in_progress(vertices, edges);
        assert_eq!(tmm.edge_count(), edges * 7);
        let priors = paper_priors(&tmm);
        // Both selectors propose a path on these TMMs; a benchmark of a failing call means nothing.
        assert!(select::dijkstra_task_path(&tmm, &costs).is_some());
        assert!(
            select::mdp_task_path(&tmm, &priors, &params, Extraction::Paper)
                .expect("the MDP solves")
                .is_some()
        );
        let mut planning = Planning::new(vertices, edges);
        c.bench_function(&format!("select_dijkstra/{label}"), |b| {
            b.iter_custom(|iterations| {
                time_planning(&mut planning, iterations, |tmm| {
                    black_box(select::dijkstra_task_path(tmm, &costs));
                })
            })
        });
        // The planner's call: the MDP kept between calls, updated in place and re-solved.
        let mut selector = select::MdpSelector::new();
        c.bench_function(&format!("select_mdp_kept/{label}"), |b| {
            b.iter_custom(|iterations| {
                time_planning(&mut planning, iterations, |tmm| {
                    let path = selector.select(tmm, (&priors, None), &params, Extraction::Paper);
                    black_box(path.expect("the MDP solves"));
                })
            })
        });
        c.bench_function(&format!("select_mdp_fresh/{label}"), |b| {
            b.iter(|| {
                select::mdp_task_path(
                    black_box(&tmm),
                    black_box(&priors),
                    &params,
                    Extraction::Paper,
                )
            })
        });
        c.bench_function(&format!("build_mdp/{label}"), |b| {
            b.iter(|| select::build_mdp(black_box(&tmm), black_box(&priors), &params))
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
