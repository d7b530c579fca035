//! Dijkstra task-path selection, the SelectPossibleTaskPath of the earlier TMM work.
//!
//! The cost of an edge e with record r, dimension d = dim(Space(e)):
//!
//! ```text
//! solved:            solved_scale · best_length
//! not solved:        d · (1 + time_spent / time_scale)  [+ infeasible_penalty if infeasible]
//! ```
//!
//! An unsolved edge costs more the higher its dimension and the longer it has been planned
//! without success; a solved edge costs little. An edge that is solved from some start counts as
//! solved even if it was reported infeasible from another. With `infeasible_penalty = ∞` edges
//! reported infeasible (and not solved) are left out. Probabilities are never looked at.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use thiserror::Error;

use crate::task_graph::{TaskEdgeId, VertexId};
use crate::tmm::{EdgeId, Revision, Tmm, TmmEdge};

/// Why a [`DijkstraCosts`] was refused.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum CostsError {
    /// `time_scale` must be finite and > 0.
    #[error("time_scale must be finite and > 0, got {0}")]
    TimeScale(f64),
    /// `solved_scale` must be finite and ≥ 0.
    #[error("solved_scale must be finite and >= 0, got {0}")]
    SolvedScale(f64),
    /// `infeasible_penalty` must be ≥ 0 (∞ allowed, NaN not).
    #[error("infeasible_penalty must be >= 0 (infinity allowed), got {0}")]
    InfeasiblePenalty(f64),
}

/// Parameters of the Dijkstra edge cost; the formula is in the [crate docs](crate#dijkstra-edge-cost).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DijkstraCosts {
    time_scale: f64,
    solved_scale: f64,
    infeasible_penalty: f64,
}

impl Default for DijkstraCosts {
    /// `time_scale = 1` (one caller time unit doubles an unsolved edge's cost), `solved_scale =
    /// 0.01`, `infeasible_penalty = 1e6` (large but finite, so that an edge infeasible from one
    /// start can still be proposed when nothing else reaches a goal).
    fn default() -> Self {
        Self {
            time_scale: 1.0,
            solved_scale: 0.01,
            infeasible_penalty: 1e6,
        }
    }
}

impl DijkstraCosts {
    /// Validated costs.
    pub fn new(
        time_scale: f64,
        solved_scale: f64,
        infeasible_penalty: f64,
    ) -> Result<Self, CostsError> {
        if !time_scale.is_finite() || time_scale <= 0.0 {
            return Err(CostsError::TimeScale(time_scale));
        }
        if !solved_scale.is_finite() || solved_scale < 0.0 {
            return Err(CostsError::SolvedScale(solved_scale));
        }
        if infeasible_penalty.is_nan() || infeasible_penalty < 0.0 {
            return Err(CostsError::InfeasiblePenalty(infeasible_penalty));
        }
        Ok(Self {
            time_scale,
            solved_scale,
            infeasible_penalty,
        })
    }

    /// Time (in the records' unit) after which an unsolved edge costs twice its dimension.
    pub fn time_scale(&self) -> f64 {
        self.time_scale
    }

    /// Cost per unit of plan length of a solved edge.
    pub fn solved_scale(&self) -> f64 {
        self.solved_scale
    }

    /// Extra cost of an unsolved edge reported infeasible; ∞ removes such edges.
    pub fn infeasible_penalty(&self) -> f64 {
        self.infeasible_penalty
    }

    /// The cost of `edge`, or `None` if it is left out (unsolved, infeasible, infinite penalty).
    pub fn edge_cost(&self, edge: &TmmEdge) -> Option<f64> {
        let record = edge.record();
        if record.solved {
            return Some(self.solved_scale * record.best_length.unwrap_or(0.0));
        }
        let planning = edge.dim() as f64 * (1.0 + record.time_spent / self.time_scale);
        if record.infeasible {
            if self.infeasible_penalty.is_infinite() {
                return None;
            }
            return Some(planning + self.infeasible_penalty);
        }
        Some(planning)
    }
}

/// A root-to-goal path through the TMM.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskPath {
    edges: Vec<EdgeId>,
    vertices: Vec<VertexId>,
    cost: f64,
}

impl TaskPath {
    /// The TMM edges from the root to the goal, in order (empty if the root is a goal).
    pub fn edges(&self) -> &[EdgeId] {
        &self.edges
    }

    /// The vertices visited, root first, goal last (one more than the edges).
    pub fn vertices(&self) -> &[VertexId] {
        &self.vertices
    }

    /// The goal reached.
    pub fn goal(&self) -> VertexId {
        self.vertices[self.vertices.len() - 1]
    }

    /// Total cost of the path under the costs it was selected with.
    pub fn cost(&self) -> f64 {
        self.cost
    }

    /// Number of edges.
    pub fn len(&self) -> usize {
        self.edges.len()
    }

    /// Whether the path has no edges (the root is a goal).
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }
}

/// A vertex waiting to be settled, ordered for the max-heap so that it pops the cheapest, then
/// the smallest vertex index: `Reverse((cost key, vertex))`, compared as integers.
type Frontier = Reverse<(i64, usize)>;

/// An integer that orders as `f64::total_cmp` orders the costs (the same transform), so that
/// heap comparisons are integer comparisons.
fn order_key(cost: f64) -> i64 {
    let bits = cost.to_bits() as i64;
    bits ^ (((bits >> 63) as u64) >> 1) as i64
}

/// The search's per-vertex arrays and heap, kept between searches to save their allocation.
#[derive(Debug, Clone, Default)]
struct Scratch {
    best: Vec<f64>,
    predecessor: Vec<Option<EdgeId>>,
    settled: Vec<bool>,
    heap: BinaryHeap<Frontier>,
}

impl Scratch {
    /// Cleared for a graph of `n` vertices.
    fn reset(&mut self, n: usize) {
        self.best.clear();
        self.best.resize(n, f64::INFINITY);
        self.predecessor.clear();
        self.predecessor.resize(n, None);
        self.settled.clear();
        self.settled.resize(n, false);
        self.heap.clear();
    }
}

/// The cheapest root-to-goal path under `costs`, as TMM edges; `None` if every path to a goal
/// uses a left-out edge.
///
/// Dijkstra's algorithm from the root, stopping at the first goal settled. Deterministic ties:
/// vertices are settled in order of (cost, vertex index), so among equally cheap goals the one
/// with the smallest id wins; out-edges are relaxed in ascending edge id, and a vertex's
/// predecessor edge is replaced only by a strictly cheaper one, or by an equally cheap one with a
/// smaller id while the vertex is unsettled.
pub fn dijkstra_task_path<G>(tmm: &Tmm<G>, costs: &DijkstraCosts) -> Option<TaskPath> {
    let graph = tmm.task_graph();
    let out = |v: VertexId| {
        let edges = graph.out_edges(v).unwrap_or_default();
        let targets = graph.successors(v).unwrap_or_default();
        targets.iter().zip(edges).map(|(to, &t)| (to.index(), t))
    };
    let cheapest = |task_edge| cheapest_option(tmm, task_edge, costs);
    search(tmm, out, cheapest, &mut Scratch::default())
}

/// [`dijkstra_task_path`] kept between calls: each task edge's cheapest option is kept and
/// recomputed only for the edges whose records changed since the last call
/// ([`Tmm::changes_since`]), so a call costs the search over the task graph, not a look at every
/// TMM edge. The paths are those of [`dijkstra_task_path`], tie for tie.
#[derive(Debug, Clone)]
pub struct KeptDijkstra {
    costs: DijkstraCosts,
    /// The task graph's out-edges, vertex by vertex in out-edge order, each as its target and
    /// its cheapest option with that option's cost (if any): one contiguous array, so that the
    /// search reads what it relaxes in order.
    crossings: Vec<(usize, Option<(f64, EdgeId)>)>,
    /// Per vertex `v`: its out-edges are `crossings[first[v]..first[v + 1]]`.
    first: Vec<usize>,
    /// Per task edge (by index): its place in `crossings`.
    place: Vec<usize>,
    /// The TMM revision `crossings` is up to date with; `None` before the first call.
    revision: Option<Revision>,
    scratch: Scratch,
}

impl KeptDijkstra {
    /// Kept Dijkstra under these costs.
    pub fn new(costs: DijkstraCosts) -> Self {
        Self {
            costs,
            crossings: Vec::new(),
            first: Vec::new(),
            place: Vec::new(),
            revision: None,
            scratch: Scratch::default(),
        }
    }

    /// The costs it selects with.
    pub fn costs(&self) -> &DijkstraCosts {
        &self.costs
    }

    /// The cheapest root-to-goal path of `tmm` under the costs, as [`dijkstra_task_path`].
    pub fn task_path<G>(&mut self, tmm: &Tmm<G>) -> Option<TaskPath> {
        self.update(tmm);
        let (crossings, first) = (&self.crossings, &self.first);
        let out = |v: VertexId| {
            crossings[first[v.index()]..first[v.index() + 1]]
                .iter()
                .copied()
        };
        search(tmm, out, |cheapest| cheapest, &mut self.scratch)
    }

    fn update<G>(&mut self, tmm: &Tmm<G>) {
        let task_edges = tmm.task_graph().edge_count();
        match self.revision.and_then(|r| tmm.changes_since(r)) {
            Some(changed) if self.place.len() == task_edges => {
                for &id in changed {
                    if let Some(edge) = tmm.edge(id) {
                        let t = edge.task_edge();
                        self.crossings[self.place[t.index()]].1 =
                            cheapest_option(tmm, t, &self.costs);
                    }
                }
            }
            _ => self.rebuild(tmm),
        }
        self.revision = Some(tmm.revision());
    }

    /// Every crossing afresh, for a TMM not seen before.
    fn rebuild<G>(&mut self, tmm: &Tmm<G>) {
        let graph = tmm.task_graph();
        self.crossings.clear();
        self.first.clear();
        self.place = vec![0; graph.edge_count()];
        for v in graph.vertex_ids() {
            self.first.push(self.crossings.len());
            let edges = graph.out_edges(v).unwrap_or_default();
            let targets = graph.successors(v).unwrap_or_default();
            for (to, &t) in targets.iter().zip(edges) {
                self.place[t.index()] = self.crossings.len();
                let cheapest = cheapest_option(tmm, t, &self.costs);
                self.crossings.push((to.index(), cheapest));
            }
        }
        self.first.push(self.crossings.len());
    }
}

/// The cheapest option of `task_edge` under `costs` and its cost (the smallest id on ties), or
/// `None` if every option is left out.
fn cheapest_option<G>(
    tmm: &Tmm<G>,
    task_edge: TaskEdgeId,
    costs: &DijkstraCosts,
) -> Option<(f64, EdgeId)> {
    let mut cheapest: Option<(f64, EdgeId)> = None;
    for id in tmm.task_edge_range(task_edge) {
        let Some(edge_cost) = tmm.edge(id).and_then(|e| costs.edge_cost(e)) else {
            continue;
        };
        if cheapest.is_none_or(|(c, _)| edge_cost < c) {
            cheapest = Some((edge_cost, id));
        }
    }
    cheapest
}

/// Dijkstra's algorithm from the root over task edges: `out(v)` lists `v`'s out-edges in
/// out-edge order, each as its target and what `cheapest` turns into the option that crosses it
/// and that option's cost (parallel edges share their target, so only the cheapest is relaxed).
fn search<G, K, I>(
    tmm: &Tmm<G>,
    out: impl Fn(VertexId) -> I,
    cheapest: impl Fn(K) -> Option<(f64, EdgeId)>,
    scratch: &mut Scratch,
) -> Option<TaskPath>
where
    I: Iterator<Item = (usize, K)>,
{
    scratch.reset(tmm.vertex_count());
    let Scratch {
        best,
        predecessor,
        settled,
        heap,
    } = scratch;
    let root = tmm.root();
    best[root.index()] = 0.0;
    heap.push(Reverse((order_key(0.0), root.index())));
    while let Some(Reverse((_, vertex))) = heap.pop() {
        if settled[vertex] {
            continue;
        }
        settled[vertex] = true;
        let cost = best[vertex];
        let v = VertexId(vertex);
        if tmm.is_goal(v) {
            return Some(trace(tmm, v, cost, predecessor));
        }
        for (to, crossing) in out(v) {
            if settled[to] {
                continue;
            }
            let Some((edge_cost, id)) = cheapest(crossing) else {
                continue;
            };
            let candidate = cost + edge_cost;
            if candidate < best[to] {
                best[to] = candidate;
                predecessor[to] = Some(id);
                heap.push(Reverse((order_key(candidate), to)));
            } else if candidate == best[to] && predecessor[to].is_some_and(|p| id < p) {
                predecessor[to] = Some(id);
            }
        }
    }
    None
}

fn trace<G>(tmm: &Tmm<G>, goal: VertexId, cost: f64, predecessor: &[Option<EdgeId>]) -> TaskPath {
    let mut edges = Vec::new();
    let mut vertices = vec![goal];
    let mut vertex = goal;
    while let Some(id) = predecessor[vertex.index()] {
        edges.push(id);
        // Every recorded predecessor is a valid edge id of this TMM.
        let Some((from, _)) = tmm.endpoints(id) else {
            break;
        };
        vertices.push(from);
        vertex = from;
    }
    edges.reverse();
    vertices.reverse();
    TaskPath {
        edges,
        vertices,
        cost,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task_graph::TaskGraphBuilder;
    use crate::testing::{motivating_tmm as motivating, pr2_catalog};

    #[test]
    fn order_keys_order_costs_as_total_cmp() {
        let costs = [
            f64::NEG_INFINITY,
            -1e300,
            -2.5,
            -0.0,
            0.0,
            1e-300,
            0.01,
            1.0,
            1.0 + f64::EPSILON,
            1e6,
            f64::INFINITY,
        ];
        for a in costs {
            for b in costs {
                assert_eq!(
                    order_key(a).cmp(&order_key(b)),
                    a.total_cmp(&b),
                    "{a} vs {b}"
                );
            }
        }
    }

    fn labels(tmm: &Tmm<()>, path: &TaskPath) -> Vec<String> {
        path.edges()
            .iter()
            .map(|&e| tmm.edge_label(e).unwrap())
            .collect()
    }

    #[test]
    fn fresh_tmm_takes_the_direct_base_edge() {
        let tmm = motivating();
        let path = dijkstra_task_path(&tmm, &DijkstraCosts::default()).unwrap();
        assert_eq!(labels(&tmm, &path), ["ROOT -> r2 [base]"]);
        assert_eq!(path.cost(), 3.0);
        assert_eq!(path.vertices().len(), 2);
        assert_eq!(tmm.vertex_name(path.goal()), Some("r2"));
    }

    #[test]
    fn long_failing_edges_are_avoided() {
        let mut tmm = motivating();
        // ROOT → r2 base: 3 · (1 + 3) = 12, its arm options 7 · (1 + 1) = 14 and more: all
        // dearer than three fresh base edges (9).
        tmm.record_attempt(EdgeId(21), 3.0).unwrap();
        for id in 22..28 {
            tmm.record_attempt(EdgeId(id), 1.0).unwrap();
        }
        let path = dijkstra_task_path(&tmm, &DijkstraCosts::default()).unwrap();
        assert_eq!(
            labels(&tmm, &path),
            ["ROOT -> r0 [base]", "r0 -> r1 [base]", "r1 -> r2 [base]"]
        );
        assert_eq!(path.cost(), 9.0);
        // A larger time scale forgives the failures: 3 · (1 + 0.3) = 3.9 < 9.
        let patient = DijkstraCosts::new(10.0, 0.01, 1e6).unwrap();
        let path = dijkstra_task_path(&tmm, &patient).unwrap();
        assert_eq!(labels(&tmm, &path), ["ROOT -> r2 [base]"]);
    }

    #[test]
    fn lower_dimensions_are_preferred_until_they_fail() {
        let mut tmm = motivating();
        // The direct base edge has failed for a long time.
        tmm.record_attempt(EdgeId(21), 100.0).unwrap();
        // Direct: the cheapest is now left_arm (7) vs route ≥ 9.
        let path = dijkstra_task_path(&tmm, &DijkstraCosts::default()).unwrap();
        assert_eq!(labels(&tmm, &path), ["ROOT -> r2 [left_arm]"]);
        tmm.record_attempt(EdgeId(22), 1.0).unwrap();
        let path = dijkstra_task_path(&tmm, &DijkstraCosts::default()).unwrap();
        assert_eq!(labels(&tmm, &path), ["ROOT -> r2 [right_arm]"]);
        tmm.record_attempt(EdgeId(23), 1.0).unwrap();
        let path = dijkstra_task_path(&tmm, &DijkstraCosts::default()).unwrap();
        assert_eq!(path.len(), 3);
    }

    #[test]
    fn solved_edges_are_preferred() {
        let mut tmm = motivating();
        // Solve the long route in high-dimensional spaces: each costs 0.01 · 10 = 0.1.
        tmm.record_plan(EdgeId(6), 0.9, 10.0).unwrap();
        tmm.record_plan(EdgeId(7 + 5), 0.9, 10.0).unwrap();
        tmm.record_plan(EdgeId(14 + 4), 0.9, 10.0).unwrap();
        let path = dijkstra_task_path(&tmm, &DijkstraCosts::default()).unwrap();
        assert_eq!(
            labels(&tmm, &path),
            [
                "ROOT -> r0 [base+left_arm+right_arm]",
                "r0 -> r1 [left_arm+right_arm]",
                "r1 -> r2 [base+right_arm]"
            ]
        );
        assert!((path.cost() - 0.3).abs() < 1e-12);
        // Probabilities are ignored: the direct plan with p = 0.1 costs 0.01 · 12 = 0.12 < 0.3.
        tmm.record_plan(EdgeId(21), 0.1, 12.0).unwrap();
        let path = dijkstra_task_path(&tmm, &DijkstraCosts::default()).unwrap();
        assert_eq!(labels(&tmm, &path), ["ROOT -> r2 [base]"]);
        assert!((path.cost() - 0.12).abs() < 1e-12);
    }

    #[test]
    fn infeasible_edges_are_penalised_or_left_out() {
        let mut tmm = motivating();
        tmm.mark_infeasible(EdgeId(21)).unwrap();
        let path = dijkstra_task_path(&tmm, &DijkstraCosts::default()).unwrap();
        assert_eq!(labels(&tmm, &path), ["ROOT -> r2 [left_arm]"]);
        // Every direct edge and the route's last pair infeasible: the penalty still allows a path.
        for id in (21..28).chain(14..21) {
            tmm.mark_infeasible(EdgeId(id)).unwrap();
        }
        let path = dijkstra_task_path(&tmm, &DijkstraCosts::default()).unwrap();
        assert_eq!(labels(&tmm, &path), ["ROOT -> r2 [base]"]);
        assert_eq!(path.cost(), 3.0 + 1e6);
        let strict = DijkstraCosts::new(1.0, 0.01, f64::INFINITY).unwrap();
        assert_eq!(dijkstra_task_path(&tmm, &strict), None);
        // A plan found from another start overrides the infeasible mark.
        tmm.record_plan(EdgeId(26), 0.5, 4.0).unwrap();
        let path = dijkstra_task_path(&tmm, &strict).unwrap();
        assert_eq!(labels(&tmm, &path), ["ROOT -> r2 [left_arm+right_arm]"]);
    }

    #[test]
    fn ties_go_to_the_smallest_edge_id() {
        let tmm = motivating();
        // Without the base edges out of the root, left_arm and right_arm tie at 7 for ROOT → r2:
        // the smaller id (left_arm) must win.
        let mut tmm2 = tmm.clone();
        tmm2.mark_infeasible(EdgeId(21)).unwrap();
        tmm2.mark_infeasible(EdgeId(0)).unwrap();
        let strict = DijkstraCosts::new(1.0, 0.01, f64::INFINITY).unwrap();
        let path = dijkstra_task_path(&tmm2, &strict).unwrap();
        assert_eq!(labels(&tmm2, &path), ["ROOT -> r2 [left_arm]"]);
        assert_eq!(
            dijkstra_task_path(&tmm, &DijkstraCosts::default()),
            dijkstra_task_path(&tmm, &DijkstraCosts::default())
        );
    }

    #[test]
    fn cheapest_of_several_goals() {
        let mut b = TaskGraphBuilder::new();
        for v in ["r", "a", "g1", "g2"] {
            b.add_vertex(v, ());
        }
        b.add_edge("r", "a")
            .add_edge("a", "g1")
            .add_edge("r", "g2")
            .root("r")
            .goal("g1")
            .goal("g2");
        let mut tmm = Tmm::with_all_options(b.build().unwrap(), pr2_catalog()).unwrap();
        let path = dijkstra_task_path(&tmm, &DijkstraCosts::default()).unwrap();
        assert_eq!(tmm.vertex_name(path.goal()), Some("g2"));
        tmm.record_plan(EdgeId(0), 1.0, 1.0).unwrap();
        tmm.record_plan(EdgeId(7), 1.0, 1.0).unwrap();
        let path = dijkstra_task_path(&tmm, &DijkstraCosts::default()).unwrap();
        assert_eq!(tmm.vertex_name(path.goal()), Some("g1"));
        assert_eq!(path.edges(), &[EdgeId(0), EdgeId(7)]);
    }

    #[test]
    fn root_goal_gives_empty_path() {
        let mut b = TaskGraphBuilder::new();
        b.add_vertex("r", ()).root("r").goal("r");
        let tmm = Tmm::with_all_options(b.build().unwrap(), pr2_catalog()).unwrap();
        let path = dijkstra_task_path(&tmm, &DijkstraCosts::default()).unwrap();
        assert!(path.is_empty());
        assert_eq!(path.goal(), tmm.root());
        assert_eq!(path.cost(), 0.0);
    }

    #[test]
    fn invalid_costs_are_refused() {
        for t in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                DijkstraCosts::new(t, 0.01, 1.0),
                Err(CostsError::TimeScale(_))
            ));
        }
        assert!(matches!(
            DijkstraCosts::new(1.0, -0.1, 1.0),
            Err(CostsError::SolvedScale(_))
        ));
        assert!(matches!(
            DijkstraCosts::new(1.0, f64::NAN, 1.0),
            Err(CostsError::SolvedScale(_))
        ));
        assert!(matches!(
            DijkstraCosts::new(1.0, 0.0, -1.0),
            Err(CostsError::InfeasiblePenalty(_))
        ));
        assert!(matches!(
            DijkstraCosts::new(1.0, 0.0, f64::NAN),
            Err(CostsError::InfeasiblePenalty(_))
        ));
        assert!(DijkstraCosts::new(1.0, 0.0, f64::INFINITY).is_ok());
    }

    /// One change to a TMM's records, as planning makes them.
    #[derive(Debug, Clone)]
    enum Change {
        Attempt(usize, f64),
        Plan(usize, f64, f64),
        Infeasible(usize),
        /// Put the record of one edge on another, as chain records do.
        Copy(usize, usize),
        Reset,
    }

    fn change() -> impl proptest::strategy::Strategy<Value = Change> {
        use proptest::prelude::*;
        prop_oneof![
            4 => (any::<usize>(), 0.0f64..3.0).prop_map(|(e, t)| Change::Attempt(e, t)),
            3 => (any::<usize>(), 0.0f64..=1.0, 0.0f64..20.0)
                .prop_map(|(e, p, l)| Change::Plan(e, p, l)),
            2 => any::<usize>().prop_map(Change::Infeasible),
            2 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Change::Copy(a, b)),
            1 => Just(Change::Reset),
        ]
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config {
            cases: 128,
            rng_seed: proptest::test_runner::RngSeed::Fixed(5),
            ..proptest::test_runner::Config::default()
        })]

        /// Kept between calls, Dijkstra proposes what it proposes afresh, after any changes.
        #[test]
        fn kept_dijkstra_proposes_what_dijkstra_proposes(
            vertices in 3usize..12,
            extra in 0usize..6,
            penalty in proptest::prop_oneof![proptest::strategy::Just(1.0), proptest::strategy::Just(f64::INFINITY)],
            changes in proptest::collection::vec(
                proptest::collection::vec(change(), 0..4), 1..24),
        ) {
            use proptest::prop_assert_eq;
            let graph = crate::testing::layered(vertices, vertices - 1 + extra.min(vertices - 2));
            let mut tmm = Tmm::with_all_options(graph, pr2_catalog()).unwrap();
            let costs = DijkstraCosts::new(2.0, 0.01, penalty).unwrap();
            let mut kept = KeptDijkstra::new(costs);
            let n = tmm.edge_count();
            for batch in changes {
                for c in batch {
                    match c {
                        Change::Attempt(e, t) => tmm.record_attempt(EdgeId(e % n), t).unwrap(),
                        Change::Plan(e, p, l) => tmm.record_plan(EdgeId(e % n), p, l).unwrap(),
                        Change::Infeasible(e) => tmm.mark_infeasible(EdgeId(e % n)).unwrap(),
                        Change::Copy(a, b) => {
                            let record = *tmm.edge(EdgeId(a % n)).unwrap().record();
                            tmm.set_record(EdgeId(b % n), record).unwrap();
                        }
                        Change::Reset => tmm.reset_records(),
                    }
                }
                prop_assert_eq!(kept.task_path(&tmm), dijkstra_task_path(&tmm, &costs));
            }
        }
    }
}
