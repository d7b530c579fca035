//! The Dijkstra selector, the earlier TMM work (the paper's "Dij." rows): the cheapest task path
//! under the documented edge costs, with no notion of probability.

use super::{RunProgress, SelectError, SelectorSetup, TaskPathSelector};
use crate::runlog::{SelectorView, TaskEdgeCost};
use serde::Deserialize;
use tmm_graph::{DijkstraCosts, EdgeId, KeptDijkstra, Tmm};

/// Costs of the Dijkstra selector (see `tmm_graph::DijkstraCosts`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DijkstraParameters {
    /// Time (in budget units) after which an unsolved edge's cost has doubled.
    pub time_scale: f64,
    /// Cost per unit of plan length of a solved edge.
    pub solved_scale: f64,
    /// Extra cost of an edge found infeasible.
    pub infeasible_penalty: f64,
}

impl Default for DijkstraParameters {
    fn default() -> Self {
        let d = DijkstraCosts::default();
        Self {
            time_scale: d.time_scale(),
            solved_scale: d.solved_scale(),
            infeasible_penalty: d.infeasible_penalty(),
        }
    }
}

impl DijkstraParameters {
    /// The validated costs these parameters give.
    pub fn costs(&self) -> Result<DijkstraCosts, tmm_graph::CostsError> {
        DijkstraCosts::new(self.time_scale, self.solved_scale, self.infeasible_penalty)
    }
}

/// SelectPossibleTaskPath with Dijkstra over the documented edge costs.
pub fn dijkstra_task_path<G>(tmm: &Tmm<G>, costs: &DijkstraCosts) -> Option<Vec<EdgeId>> {
    tmm_graph::dijkstra_task_path(tmm, costs).map(|p| p.edges().to_vec())
}

/// The Dijkstra selector of one run: Dijkstra kept between calls, so that a call redoes only
/// the task edges whose records changed.
#[derive(Debug, Clone)]
pub struct Dijkstra {
    kept: KeptDijkstra,
}

impl Dijkstra {
    /// The selector for a run with these parameters.
    pub fn new<G>(setup: &SelectorSetup<'_, G>) -> Result<Self, SelectError> {
        Ok(Self {
            kept: KeptDijkstra::new(setup.parameters.dijkstra.costs()?),
        })
    }
}

impl<G> TaskPathSelector<G> for Dijkstra {
    fn propose(
        &mut self,
        tmm: &Tmm<G>,
        _progress: RunProgress,
    ) -> Result<Option<Vec<EdgeId>>, SelectError> {
        Ok(self.kept.task_path(tmm).map(|p| p.edges().to_vec()))
    }

    fn view(&self, tmm: &Tmm<G>) -> Option<SelectorView> {
        Some(SelectorView::Dijkstra {
            edges: task_edge_costs(tmm, self.kept.costs()),
        })
    }
}

/// Per task edge, in declaration order, its cheapest option under `costs` (the first declared
/// on ties).
pub fn task_edge_costs<G>(tmm: &Tmm<G>, costs: &DijkstraCosts) -> Vec<TaskEdgeCost> {
    let graph = tmm.task_graph();
    let name = |v| graph.name(v).unwrap_or_default().to_string();
    graph
        .edges()
        .iter()
        .map(|t| {
            let mut best: Option<(f64, EdgeId)> = None;
            let mut first = None;
            for e in tmm.pair_edges(t.from, t.to).into_iter().flatten() {
                first.get_or_insert(e);
                let cost = tmm.edge(e).and_then(|edge| costs.edge_cost(edge));
                if let Some(c) = cost
                    && best.is_none_or(|(b, _)| c < b)
                {
                    best = Some((c, e));
                }
            }
            let shown = best.map(|b| b.1).or(first);
            TaskEdgeCost {
                from: name(t.from),
                to: name(t.to),
                option: shown
                    .and_then(|e| tmm.option_of(e))
                    .map(|o| o.name(tmm.catalog()))
                    .unwrap_or_default(),
                cost: best.map(|b| b.0),
            }
        })
        .collect()
}
