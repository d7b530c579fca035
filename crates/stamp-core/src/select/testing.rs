//! Task graphs and priors shared by the selectors' tests: the paper's motivating TMM and
//! layered generators.

use crate::select::MdpParameters;
use tmm_graph::testing::pr2_catalog;
use tmm_graph::{EdgeId, TaskGraph, Tmm};

pub(crate) fn paper() -> MdpParameters {
    MdpParameters::default()
}

/// The paper's Fig. 2 task graph: ROOT → r2 directly, or ROOT → r0 → r1 → r2.
pub(crate) fn motivating() -> Tmm<()> {
    let mut b = TaskGraph::builder();
    for v in ["ROOT", "r0", "r1", "r2"] {
        b.add_vertex(v, ());
    }
    b.add_edge("ROOT", "r2")
        .add_edge("ROOT", "r0")
        .add_edge("r0", "r1")
        .add_edge("r1", "r2");
    b.root("ROOT").goal("r2");
    Tmm::with_all_options(b.build().unwrap(), pr2_catalog()).unwrap()
}

pub(crate) fn priors(tmm: &Tmm<()>) -> Vec<f64> {
    let base = tmm.catalog().index_of("base").unwrap();
    tmm.options()
        .iter()
        .map(|o| {
            let moves_base = o.groups.contains(base);
            let moves_arm = o.groups.indices().any(|g| g != base);
            match (moves_base, moves_arm) {
                (false, true) => 0.99,
                (true, false) => 0.90,
                _ => 0.75,
            }
        })
        .collect()
}

pub(crate) fn edge(tmm: &Tmm<()>, from: &str, to: &str, option: &str) -> EdgeId {
    let g = tmm.task_graph();
    let t = g
        .find_edge(g.vertex(from).unwrap(), g.vertex(to).unwrap())
        .unwrap();
    let o = tmm
        .options()
        .iter()
        .position(|o| o.name(tmm.catalog()) == option)
        .unwrap();
    tmm.edge_for(t, o).unwrap()
}

/// A layered task graph: a chain v0 → … → v(n−1) plus the given forward edges.
pub(crate) fn layered(vertices: usize, extra: &[(usize, usize)]) -> Tmm<()> {
    let mut b = TaskGraph::builder();
    for v in 0..vertices {
        b.add_vertex(format!("v{v}"), ());
    }
    for v in 1..vertices {
        b.add_edge(format!("v{}", v - 1), format!("v{v}"));
    }
    let mut seen = Vec::new();
    for &(from, skip) in extra {
        let from = from % (vertices - 1);
        let to = (from + 2 + skip).min(vertices - 1);
        if to > from + 1 && !seen.contains(&(from, to)) {
            seen.push((from, to));
            b.add_edge(format!("v{from}"), format!("v{to}"));
        }
    }
    b.root("v0").goal(format!("v{}", vertices - 1));
    Tmm::with_all_options(b.build().unwrap(), pr2_catalog()).unwrap()
}
