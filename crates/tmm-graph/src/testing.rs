//! Shared test fixtures: the PR2's joint groups as the paper uses them, the paper's motivating
//! task graph, a layered task-graph generator and the paper's priors m(e), for this crate's tests
//! and benchmarks and for dependants' (enable the `testing` feature in `[dev-dependencies]`).
//!
//! Not part of the library proper: it is compiled only for tests or with that feature, and it is
//! the one place in this crate that names a robot. Library code takes its groups from the
//! caller ([`GroupCatalog::new`]).

use crate::{GroupCatalog, TaskGraph, TaskGraphBuilder, Tmm};

/// The PR2's joint groups as the paper plans with them: `base` (SE(2), 3), `left_arm` (7),
/// `right_arm` (7). Their options, by [`crate::all_nonempty_options`], are the paper's seven.
pub const PR2_GROUPS: [(&str, usize); 3] = [("base", 3), ("left_arm", 7), ("right_arm", 7)];

/// [`PR2_GROUPS`] as a catalog.
pub fn pr2_catalog() -> GroupCatalog {
    GroupCatalog::new(PR2_GROUPS).expect("the PR2's groups form a valid catalog")
}

/// The paper's motivating task graph: ROOT → r0 → r1 → r2, and ROOT → r2 directly, with task
/// edges declared in that order (ROOT → r2 last) and goal r2.
pub fn motivating_graph() -> TaskGraph<()> {
    let mut builder = TaskGraphBuilder::new();
    for v in ["ROOT", "r0", "r1", "r2"] {
        builder.add_vertex(v, ());
    }
    builder
        .add_edge("ROOT", "r0")
        .add_edge("r0", "r1")
        .add_edge("r1", "r2")
        .add_edge("ROOT", "r2")
        .root("ROOT")
        .goal("r2");
    builder.build().expect("the motivating task graph is valid")
}

/// [`motivating_graph`] with all seven PR2 options and no records.
pub fn motivating_tmm() -> Tmm<()> {
    Tmm::with_all_options(motivating_graph(), pr2_catalog())
        .expect("the PR2's options fit the catalog")
}

/// A layered task graph: a chain `v0 → v1 → … → v(n−1)` (so every vertex reaches the goal, the
/// last vertex; the root is `v0`) plus forward edges 2–5 vertices long, picked by a fixed linear
/// congruential sequence, until `edges` edges exist. Deterministic. Needs `vertices ≥ 3` and
/// `vertices − 1 ≤ edges` ≤ the number of forward pairs 2–5 apart plus the chain, or it never
/// returns; the sizes the benchmarks use (10 vertices with 14–15 edges, 1000 with 1400–1500)
/// are far from either bound.
pub fn layered(vertices: usize, edges: usize) -> TaskGraph<()> {
    let mut builder = TaskGraphBuilder::new();
    for v in 0..vertices {
        builder.add_vertex(format!("v{v}"), ());
    }
    let mut pairs: Vec<(usize, usize)> = (1..vertices).map(|v| (v - 1, v)).collect();
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    while pairs.len() < edges {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let from = (state >> 33) as usize % (vertices - 1);
        let to = (from + 2 + (state >> 13) as usize % 4).min(vertices - 1);
        if to > from + 1 && !pairs.contains(&(from, to)) {
            pairs.push((from, to));
        }
    }
    for (from, to) in pairs {
        builder.add_edge(format!("v{from}"), format!("v{to}"));
    }
    builder.root("v0").goal(format!("v{}", vertices - 1));
    builder.build().expect("the layered graph is valid")
}

/// The `(from, to)` vertex names of every task edge of `graph`, in edge order.
pub fn edge_names<G>(graph: &TaskGraph<G>) -> Vec<(&str, &str)> {
    let name = |v| graph.name(v).expect("an edge's vertices are in its graph");
    graph
        .edges()
        .iter()
        .map(|e| (name(e.from), name(e.to)))
        .collect()
}

/// The paper's priors m(e), one per option of `tmm` in option order: 0.99 for an option that
/// moves arms only, 0.90 for the `base` alone, 0.75 for the base with an arm.
pub fn paper_priors<G>(tmm: &Tmm<G>) -> Vec<f64> {
    let base = tmm.catalog().index_of("base");
    tmm.options()
        .iter()
        .map(|option| {
            let moves_base = base.is_some_and(|base| option.groups.contains(base));
            let moves_arm = option.groups.indices().any(|g| Some(g) != base);
            match (moves_base, moves_arm) {
                (false, true) => 0.99,
                (true, false) => 0.90,
                _ => 0.75,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fixtures_are_the_papers() {
        let tmm = motivating_tmm();
        assert_eq!((tmm.task_graph().vertex_count(), tmm.edge_count()), (4, 28));
        assert_eq!(tmm.max_dimension(), 17);
        assert_eq!(
            paper_priors(&tmm),
            [0.90, 0.99, 0.99, 0.75, 0.75, 0.99, 0.75]
        );
    }

    #[test]
    fn layered_graphs_have_the_asked_size_and_are_deterministic() {
        for (vertices, edges) in [(10, 14), (10, 15), (1000, 1500)] {
            let graph = layered(vertices, edges);
            assert_eq!(graph.vertex_count(), vertices);
            assert_eq!(graph.edges().len(), edges);
            let again = layered(vertices, edges);
            assert_eq!(edge_names(&graph), edge_names(&again));
        }
    }
}
