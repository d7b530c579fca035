//! The task motion multigraph: one edge per task edge per planning option, with planning records.

use petgraph::graph::{DiGraph, EdgeIndex, NodeIndex};
use std::sync::atomic::{AtomicU64, Ordering};
use thiserror::Error;

use crate::options::{GroupCatalog, OptionError, PlanningOption, all_nonempty_options};
use crate::task_graph::{TaskEdgeId, TaskGraph, VertexId};

/// Id of a TMM edge.
///
/// Ids are dense and deterministic: the edge for task edge `t` and option `k` (its position in
/// [`Tmm::options`]) has id `t · K + k`, where `K` is the number of options. The parallel edges
/// of a vertex pair therefore have consecutive ids, in option order. The id is also the
/// petgraph edge index in [`Tmm::graph`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct EdgeId(pub(crate) usize);

impl EdgeId {
    /// The 0-based index.
    pub const fn index(self) -> usize {
        self.0
    }

    /// The same edge as a petgraph index into [`Tmm::graph`].
    pub fn petgraph_index(self) -> EdgeIndex {
        EdgeIndex::new(self.0)
    }
}

impl std::fmt::Display for EdgeId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "e{}", self.0)
    }
}

/// Why a planning record update was refused.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum RecordError {
    /// Time must be finite and ≥ 0.
    #[error("time spent must be finite and >= 0, got {value}")]
    InvalidTime {
        /// The rejected value.
        value: f64,
    },
    /// Adding the time would make the total infinite.
    #[error("adding {added} to the time spent {total} overflows")]
    TimeOverflow {
        /// Total before the update.
        total: f64,
        /// Time that was to be added.
        added: f64,
    },
    /// A probability of feasibility must lie in [0, 1].
    #[error("probability of feasibility must lie in [0, 1], got {value}")]
    InvalidProbability {
        /// The rejected value.
        value: f64,
    },
    /// A plan length must be finite and ≥ 0.
    #[error("plan length must be finite and >= 0, got {value}")]
    InvalidLength {
        /// The rejected value.
        value: f64,
    },
}

/// What the planner has learnt about one TMM edge so far.
///
/// Plans are found per start state by the caller; this record aggregates over all of them, or
/// is the one the caller shows for the start state that currently applies
/// ([`Tmm::set_record`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EdgeRecord {
    /// Total planning time spent on the edge, in the caller's unit (seconds, or deterministic
    /// budget units); only [`record_attempt`](Self::record_attempt) adds to it.
    pub time_spent: f64,
    /// Number of planning attempts (slices) recorded.
    pub attempts: u32,
    /// Whether at least one motion plan was found along the edge.
    pub solved: bool,
    /// The highest probability of feasibility of any plan found.
    pub best_probability: Option<f64>,
    /// The shortest length of any plan found (possibly not the most probable plan's).
    pub best_length: Option<f64>,
    /// Whether the edge was reported infeasible from some start state: the joints outside
    /// Space(e) were fixed at values that violate the target vertex's constraint. This is not a
    /// found plan and never makes the edge solved.
    pub infeasible: bool,
}

impl EdgeRecord {
    /// Records one planning attempt that took `time` (finite, ≥ 0).
    pub fn record_attempt(&mut self, time: f64) -> Result<(), RecordError> {
        if !time.is_finite() || time < 0.0 {
            return Err(RecordError::InvalidTime { value: time });
        }
        let total = self.time_spent + time;
        if !total.is_finite() {
            return Err(RecordError::TimeOverflow {
                total: self.time_spent,
                added: time,
            });
        }
        self.time_spent = total;
        self.attempts = self.attempts.saturating_add(1);
        Ok(())
    }

    /// Records a found plan with its probability of feasibility (in [0, 1]) and length (≥ 0):
    /// marks the edge solved and keeps the best probability and the shortest length.
    pub fn record_plan(&mut self, probability: f64, length: f64) -> Result<(), RecordError> {
        if !(0.0..=1.0).contains(&probability) {
            return Err(RecordError::InvalidProbability { value: probability });
        }
        if !length.is_finite() || length < 0.0 {
            return Err(RecordError::InvalidLength { value: length });
        }
        self.solved = true;
        self.best_probability = Some(
            self.best_probability
                .map_or(probability, |p| p.max(probability)),
        );
        self.best_length = Some(self.best_length.map_or(length, |l| l.min(length)));
        Ok(())
    }

    /// Records that the edge is infeasible from some start state (no time spent, not solved).
    pub fn mark_infeasible(&mut self) {
        self.infeasible = true;
    }
}

/// One edge of the TMM: a task edge planned in one option's state space.
#[derive(Debug, Clone, PartialEq)]
pub struct TmmEdge {
    from: VertexId,
    to: VertexId,
    task_edge: TaskEdgeId,
    option_index: usize,
    option: PlanningOption,
    dim: usize,
    record: EdgeRecord,
}

impl TmmEdge {
    /// Source vertex.
    pub fn from(&self) -> VertexId {
        self.from
    }

    /// Target vertex.
    pub fn to(&self) -> VertexId {
        self.to
    }

    /// The task edge this edge plans.
    pub fn task_edge(&self) -> TaskEdgeId {
        self.task_edge
    }

    /// Position of the edge's option in [`Tmm::options`].
    pub fn option_index(&self) -> usize {
        self.option_index
    }

    /// The planning option, Space(e).
    pub fn option(&self) -> PlanningOption {
        self.option
    }

    /// dim(Space(e)).
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// What planning has found so far.
    pub fn record(&self) -> &EdgeRecord {
        &self.record
    }
}

/// What was wrong when building or querying a [`Tmm`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TmmError {
    /// The option list is empty.
    #[error("a TMM needs at least one planning option")]
    NoOptions,
    /// An option in the list is invalid for the catalog.
    #[error("planning option {index} is invalid: {source}")]
    InvalidOption {
        /// Position in the option list.
        index: usize,
        /// Why.
        source: OptionError,
    },
    /// The same option appears twice in the list.
    #[error("planning option {name:?} is listed twice (positions {first} and {second})")]
    DuplicateOption {
        /// The option's display name.
        name: String,
        /// First position.
        first: usize,
        /// Second position.
        second: usize,
    },
    /// All non-empty options could not be enumerated.
    #[error("cannot enumerate the planning options: {0}")]
    Options(#[from] OptionError),
    /// An edge id beyond the TMM's edges.
    #[error("unknown TMM edge {index}: the TMM has {count} edges")]
    UnknownEdge {
        /// The bad index.
        index: usize,
        /// Number of edges.
        count: usize,
    },
    /// A record update was refused.
    #[error("cannot update the record of TMM edge {edge}: {source}")]
    Record {
        /// The edge's index.
        edge: usize,
        /// Why.
        source: RecordError,
    },
    /// The uniform number handed to a random choice is outside [0, 1).
    #[error("a uniform random number must lie in [0, 1), got {value}")]
    InvalidUniform {
        /// The rejected value.
        value: f64,
    },
}

/// A point in the record history of one [`Tmm`] instance, from [`Tmm::revision`]; hand it back
/// to [`Tmm::changes_since`] to learn which edges changed since.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Revision {
    tmm: u64,
    count: u64,
}

impl Revision {
    /// Whether this revision was handed out by `tmm` (not by another TMM or a clone).
    pub fn is_of<G>(self, tmm: &Tmm<G>) -> bool {
        self.tmm == tmm.id
    }
}

/// Source of [`Tmm`] instance ids: a clone or a new TMM never shares its predecessor's history.
static NEXT_TMM_ID: AtomicU64 = AtomicU64::new(0);

fn next_tmm_id() -> u64 {
    NEXT_TMM_ID.fetch_add(1, Ordering::Relaxed)
}

/// Which edges' records changed, newest last: the ids of the last record updates, with the
/// number of updates made before the oldest one kept.
#[derive(Debug, Clone, Default)]
struct ChangeLog {
    /// Record updates before `edges[0]`, over the TMM's life.
    start: u64,
    edges: Vec<EdgeId>,
    /// `edges` never grows beyond this: dropping the older half keeps a push O(1) amortised.
    capacity: usize,
}

impl ChangeLog {
    fn new(edge_count: usize) -> Self {
        // Past about one entry per edge, re-reading every record is as cheap as the log.
        let capacity = (2 * edge_count).max(64);
        Self {
            start: 0,
            edges: Vec::new(),
            capacity,
        }
    }

    fn count(&self) -> u64 {
        self.start + self.edges.len() as u64
    }

    fn push(&mut self, edge: EdgeId) {
        if self.edges.len() == self.capacity {
            let dropped = self.capacity / 2;
            self.edges.drain(..dropped);
            self.start += dropped as u64;
        }
        self.edges.push(edge);
    }

    /// Forgets every entry: all revisions handed out so far become too old.
    fn forget(&mut self) {
        self.start = self.count() + 1;
        self.edges.clear();
    }
}

/// A task motion multigraph over a [`TaskGraph`]: vertices are the task vertices (same
/// [`VertexId`]s), and each task edge becomes one parallel edge per planning option.
///
/// Every successful record update is logged, so a caller that derives data from the records
/// (the MDP of a selector) can update only what changed ([`Tmm::revision`],
/// [`Tmm::changes_since`]). A clone starts a history of its own.
#[derive(Debug)]
pub struct Tmm<G> {
    task_graph: TaskGraph<G>,
    catalog: GroupCatalog,
    options: Vec<PlanningOption>,
    graph: DiGraph<VertexId, TmmEdge>,
    id: u64,
    changes: ChangeLog,
}

impl<G: Clone> Clone for Tmm<G> {
    fn clone(&self) -> Self {
        Self {
            task_graph: self.task_graph.clone(),
            catalog: self.catalog.clone(),
            options: self.options.clone(),
            graph: self.graph.clone(),
            // The clone's records diverge from here: revisions of the original mean nothing to it.
            id: next_tmm_id(),
            changes: self.changes.clone(),
        }
    }
}

impl<G> Tmm<G> {
    /// A TMM with every non-empty option of the catalog, in [`all_nonempty_options`] order.
    pub fn with_all_options(
        task_graph: TaskGraph<G>,
        catalog: GroupCatalog,
    ) -> Result<Self, TmmError> {
        let options = all_nonempty_options(&catalog)?;
        Self::new(task_graph, catalog, options)
    }

    /// A TMM with the given options, in the given order (non-empty, distinct, within the catalog).
    pub fn new(
        task_graph: TaskGraph<G>,
        catalog: GroupCatalog,
        options: Vec<PlanningOption>,
    ) -> Result<Self, TmmError> {
        if options.is_empty() {
            return Err(TmmError::NoOptions);
        }
        for (index, option) in options.iter().enumerate() {
            PlanningOption::new(option.groups, &catalog)
                .map_err(|source| TmmError::InvalidOption { index, source })?;
            if let Some(first) = options[..index].iter().position(|o| o == option) {
                return Err(TmmError::DuplicateOption {
                    name: option.name(&catalog),
                    first,
                    second: index,
                });
            }
        }
        let dims: Vec<usize> = options.iter().map(|o| o.dim(&catalog)).collect();
        let task_edges = task_graph.edges();
        let mut graph =
            DiGraph::with_capacity(task_graph.vertex_count(), task_edges.len() * options.len());
        for v in task_graph.vertex_ids() {
            graph.add_node(v);
        }
        for (t, task_edge) in task_edges.iter().enumerate() {
            for (k, option) in options.iter().enumerate() {
                graph.add_edge(
                    NodeIndex::new(task_edge.from.index()),
                    NodeIndex::new(task_edge.to.index()),
                    TmmEdge {
                        from: task_edge.from,
                        to: task_edge.to,
                        task_edge: TaskEdgeId(t),
                        option_index: k,
                        option: *option,
                        dim: dims[k],
                        record: EdgeRecord::default(),
                    },
                );
            }
        }
        let changes = ChangeLog::new(graph.edge_count());
        Ok(Self {
            task_graph,
            catalog,
            options,
            graph,
            id: next_tmm_id(),
            changes,
        })
    }

    /// The underlying task graph.
    pub fn task_graph(&self) -> &TaskGraph<G> {
        &self.task_graph
    }

    /// The joint groups the options are made of.
    pub fn catalog(&self) -> &GroupCatalog {
        &self.catalog
    }

    /// The planning options, in edge-id order.
    pub fn options(&self) -> &[PlanningOption] {
        &self.options
    }

    /// The petgraph multigraph; node index = [`VertexId::index`], edge index = [`EdgeId::index`].
    pub fn graph(&self) -> &DiGraph<VertexId, TmmEdge> {
        &self.graph
    }

    /// dim(𝒳): the dimension of the robot's full planning space (the sum over all catalog
    /// groups), whether or not the full option is among the TMM's options.
    pub fn max_dimension(&self) -> usize {
        self.catalog.total_dimension()
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.task_graph.vertex_count()
    }

    /// Number of edges (task edges × options).
    pub fn edge_count(&self) -> usize {
        self.graph.edge_count()
    }

    /// The root vertex.
    pub fn root(&self) -> VertexId {
        self.task_graph.root()
    }

    /// The goal vertices.
    pub fn goals(&self) -> &[VertexId] {
        self.task_graph.goals()
    }

    /// Whether `v` is a goal.
    pub fn is_goal(&self, v: VertexId) -> bool {
        self.task_graph.is_goal(v)
    }

    /// The name of vertex `v`.
    pub fn vertex_name(&self, v: VertexId) -> Option<&str> {
        self.task_graph.name(v)
    }

    /// All edge ids, ascending.
    pub fn edge_ids(&self) -> impl ExactSizeIterator<Item = EdgeId> + Clone + use<G> {
        (0..self.graph.edge_count()).map(EdgeId)
    }

    /// All edges with their ids, ascending.
    pub fn edges(&self) -> impl ExactSizeIterator<Item = (EdgeId, &TmmEdge)> + Clone {
        self.graph
            .raw_edges()
            .iter()
            .enumerate()
            .map(|(i, e)| (EdgeId(i), &e.weight))
    }

    /// The edge with id `id`.
    pub fn edge(&self, id: EdgeId) -> Option<&TmmEdge> {
        self.graph.edge_weight(id.petgraph_index())
    }

    /// The edge with id `id`, or [`TmmError::UnknownEdge`].
    pub fn try_edge(&self, id: EdgeId) -> Result<&TmmEdge, TmmError> {
        self.edge(id).ok_or(TmmError::UnknownEdge {
            index: id.0,
            count: self.edge_count(),
        })
    }

    /// `(from, to)` of edge `id`.
    pub fn endpoints(&self, id: EdgeId) -> Option<(VertexId, VertexId)> {
        self.edge(id).map(|e| (e.from, e.to))
    }

    /// The planning option of edge `id`.
    pub fn option_of(&self, id: EdgeId) -> Option<PlanningOption> {
        self.edge(id).map(|e| e.option)
    }

    /// A readable label such as `ROOT -> r2 [base+arm]`.
    pub fn edge_label(&self, id: EdgeId) -> Option<String> {
        let e = self.edge(id)?;
        Some(format!(
            "{} -> {} [{}]",
            self.vertex_name(e.from)?,
            self.vertex_name(e.to)?,
            e.option.display(&self.catalog)
        ))
    }

    /// The TMM edges of task edge `task_edge`, one per option, ascending.
    pub(crate) fn task_edge_range(
        &self,
        task_edge: TaskEdgeId,
    ) -> impl ExactSizeIterator<Item = EdgeId> + Clone + use<G> {
        let k = self.options.len();
        (task_edge.0 * k..(task_edge.0 + 1) * k).map(EdgeId)
    }

    /// The TMM edge of task edge `task_edge` with option number `option_index`.
    pub fn edge_for(&self, task_edge: TaskEdgeId, option_index: usize) -> Option<EdgeId> {
        (task_edge.0 < self.task_graph.edge_count() && option_index < self.options.len())
            .then(|| EdgeId(task_edge.0 * self.options.len() + option_index))
    }

    /// Outgoing edges of `v`, ascending by id (task edges in insertion order, then options).
    pub fn out_edges(&self, v: VertexId) -> Option<impl Iterator<Item = EdgeId> + Clone + '_> {
        let task_edges = self.task_graph.out_edges(v)?;
        Some(task_edges.iter().flat_map(|&t| self.task_edge_range(t)))
    }

    /// The parallel edges `from → to` (one per option, ascending), or `None` if the task graph
    /// has no such edge.
    pub fn pair_edges(
        &self,
        from: VertexId,
        to: VertexId,
    ) -> Option<impl ExactSizeIterator<Item = EdgeId> + Clone + use<G>> {
        let t = self.task_graph.find_edge(from, to)?;
        Some(self.task_edge_range(t))
    }

    /// All edges parallel to `id`, including `id` itself, ascending.
    pub fn parallel_edges(
        &self,
        id: EdgeId,
    ) -> Option<impl ExactSizeIterator<Item = EdgeId> + Clone + use<G>> {
        let e = self.edge(id)?;
        Some(self.task_edge_range(e.task_edge))
    }

    /// The edges parallel to `id` with another planning option, ascending (SelectEdge's
    /// candidates).
    pub fn alternative_edges(
        &self,
        id: EdgeId,
    ) -> Option<impl Iterator<Item = EdgeId> + Clone + use<G>> {
        Some(self.parallel_edges(id)?.filter(move |&e| e != id))
    }

    /// Whether any plan connects `from` to `to`, in any space (the paper's pair-level `sol`).
    /// Edges marked infeasible are not plans. False if the pair is not a task edge.
    pub fn pair_solved(&self, from: VertexId, to: VertexId) -> bool {
        self.pair_edges(from, to)
            .is_some_and(|mut es| es.any(|e| self.graph[e.petgraph_index()].record.solved))
    }

    /// The best probability of any plan connecting `from` to `to`, in any space (the paper's
    /// pair-level `p`); `None` if no plan was found or the pair is not a task edge.
    pub fn pair_best_probability(&self, from: VertexId, to: VertexId) -> Option<f64> {
        self.pair_edges(from, to)?
            .filter_map(|e| self.graph[e.petgraph_index()].record.best_probability)
            .reduce(f64::max)
    }

    /// The shortest plan connecting `from` to `to`, in any space.
    pub fn pair_best_length(&self, from: VertexId, to: VertexId) -> Option<f64> {
        self.pair_edges(from, to)?
            .filter_map(|e| self.graph[e.petgraph_index()].record.best_length)
            .reduce(f64::min)
    }

    fn record_mut(&mut self, id: EdgeId) -> Result<&mut EdgeRecord, TmmError> {
        let count = self.edge_count();
        self.graph
            .edge_weight_mut(id.petgraph_index())
            .map(|e| &mut e.record)
            .ok_or(TmmError::UnknownEdge { index: id.0, count })
    }

    /// The current point in this TMM's record history.
    pub fn revision(&self) -> Revision {
        Revision {
            tmm: self.id,
            count: self.changes.count(),
        }
    }

    /// The edges whose records were updated since `revision`, oldest first, an edge once per
    /// update (so possibly repeated); empty if nothing changed. `None` when the history does not
    /// reach back that far: the revision is another TMM's (or its clone's), it predates
    /// [`Tmm::reset_records`], or more updates than about twice the edge count happened since.
    /// Then every record may have changed.
    pub fn changes_since(&self, revision: Revision) -> Option<&[EdgeId]> {
        if revision.tmm != self.id || revision.count < self.changes.start {
            return None;
        }
        let offset = usize::try_from(revision.count - self.changes.start).ok()?;
        self.changes.edges.get(offset..)
    }

    /// Adds one planning attempt of `time` to edge `id`.
    pub fn record_attempt(&mut self, id: EdgeId, time: f64) -> Result<(), TmmError> {
        self.record_mut(id)?
            .record_attempt(time)
            .map_err(|source| TmmError::Record { edge: id.0, source })?;
        self.changes.push(id);
        Ok(())
    }

    /// Records a plan found along edge `id` with its probability of feasibility and length.
    pub fn record_plan(
        &mut self,
        id: EdgeId,
        probability: f64,
        length: f64,
    ) -> Result<(), TmmError> {
        self.record_mut(id)?
            .record_plan(probability, length)
            .map_err(|source| TmmError::Record { edge: id.0, source })?;
        self.changes.push(id);
        Ok(())
    }

    /// Records that edge `id` is infeasible from some start state (no time spent, not solved).
    pub fn mark_infeasible(&mut self, id: EdgeId) -> Result<(), TmmError> {
        self.record_mut(id)?.mark_infeasible();
        self.changes.push(id);
        Ok(())
    }

    /// Replaces edge `id`'s record with `record`, for callers that keep records of their own
    /// (e.g. per start state) and show the TMM the one that currently applies. Logged as a
    /// change only if the record differs, so a selector that reads the log redoes no work for
    /// a record put back unchanged.
    pub fn set_record(&mut self, id: EdgeId, record: EdgeRecord) -> Result<(), TmmError> {
        let current = self.record_mut(id)?;
        if *current != record {
            *current = record;
            self.changes.push(id);
        }
        Ok(())
    }

    /// Clears every edge's record, as before any planning. Earlier revisions become unknown to
    /// [`Tmm::changes_since`].
    pub fn reset_records(&mut self) {
        for e in self.graph.edge_weights_mut() {
            e.record = EdgeRecord::default();
        }
        self.changes.forget();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{motivating_tmm as motivating, pr2_catalog};

    fn v(tmm: &Tmm<()>, name: &str) -> VertexId {
        tmm.task_graph().vertex(name).unwrap()
    }

    #[test]
    fn one_edge_per_task_edge_per_option() {
        let tmm = motivating();
        assert_eq!(tmm.edge_count(), 4 * 7);
        assert_eq!(tmm.graph().node_count(), 4);
        assert_eq!(tmm.max_dimension(), 17);
        for (id, e) in tmm.edges() {
            assert_eq!(id.index(), e.task_edge().index() * 7 + e.option_index());
            assert_eq!(tmm.edge_for(e.task_edge(), e.option_index()), Some(id));
            let (from, to) = tmm.graph().edge_endpoints(id.petgraph_index()).unwrap();
            assert_eq!(
                (from.index(), to.index()),
                (e.from().index(), e.to().index())
            );
        }
        assert_eq!(
            tmm.edge_label(EdgeId(3 * 7 + 3)).unwrap(),
            "ROOT -> r2 [base+left_arm]"
        );
    }

    #[test]
    fn given_options_are_validated() {
        let graph = motivating().task_graph().clone();
        let catalog = pr2_catalog();
        let base = PlanningOption::parse("base", &catalog).unwrap();
        let arm = PlanningOption::parse("left_arm", &catalog).unwrap();
        let tmm = Tmm::new(graph.clone(), catalog.clone(), vec![base, arm]).unwrap();
        assert_eq!(tmm.edge_count(), 8);
        assert_eq!(tmm.options(), &[base, arm]);
        assert_eq!(tmm.option_of(EdgeId(1)), Some(arm));
        assert_eq!(tmm.option_of(EdgeId(6)), Some(base));
        assert_eq!(tmm.edge(EdgeId(1)).unwrap().dim(), 7);
        assert_eq!(tmm.max_dimension(), 17);
        assert_eq!(
            Tmm::new(graph.clone(), catalog.clone(), vec![]).unwrap_err(),
            TmmError::NoOptions
        );
        assert_eq!(
            Tmm::new(graph.clone(), catalog.clone(), vec![base, arm, base]).unwrap_err(),
            TmmError::DuplicateOption {
                name: "base".into(),
                first: 0,
                second: 2
            }
        );
        let foreign = PlanningOption {
            groups: crate::GroupSet::from_bits(0b1001),
        };
        assert!(matches!(
            Tmm::new(graph, catalog, vec![base, foreign]).unwrap_err(),
            TmmError::InvalidOption { index: 1, .. }
        ));
    }

    #[test]
    fn out_edges_and_parallel_edges() {
        let tmm = motivating();
        let root_out: Vec<usize> = tmm
            .out_edges(tmm.root())
            .unwrap()
            .map(EdgeId::index)
            .collect();
        assert_eq!(root_out, (0..7).chain(21..28).collect::<Vec<_>>());
        let parallel: Vec<usize> = tmm
            .parallel_edges(EdgeId(9))
            .unwrap()
            .map(EdgeId::index)
            .collect();
        assert_eq!(parallel, (7..14).collect::<Vec<_>>());
        let alternatives: Vec<usize> = tmm
            .alternative_edges(EdgeId(9))
            .unwrap()
            .map(EdgeId::index)
            .collect();
        assert_eq!(alternatives, vec![7, 8, 10, 11, 12, 13]);
        assert!(tmm.parallel_edges(EdgeId(28)).is_none());
        assert!(tmm.out_edges(VertexId(4)).is_none());
        assert_eq!(tmm.out_edges(v(&tmm, "r2")).unwrap().count(), 0);
        let pair: Vec<usize> = tmm
            .pair_edges(v(&tmm, "r1"), v(&tmm, "r2"))
            .unwrap()
            .map(EdgeId::index)
            .collect();
        assert_eq!(pair, (14..21).collect::<Vec<_>>());
        assert!(tmm.pair_edges(v(&tmm, "r2"), v(&tmm, "r1")).is_none());
    }

    #[test]
    fn pair_queries_aggregate_parallel_edges() {
        let mut tmm = motivating();
        let (root, r2) = (tmm.root(), v(&tmm, "r2"));
        assert!(!tmm.pair_solved(root, r2));
        assert_eq!(tmm.pair_best_probability(root, r2), None);
        tmm.record_plan(EdgeId(21), 0.1, 12.0).unwrap();
        tmm.record_plan(EdgeId(24), 0.3, 15.0).unwrap();
        tmm.record_plan(EdgeId(24), 0.2, 11.0).unwrap();
        assert!(tmm.pair_solved(root, r2));
        assert_eq!(tmm.pair_best_probability(root, r2), Some(0.3));
        assert_eq!(tmm.pair_best_length(root, r2), Some(11.0));
        let record = tmm.edge(EdgeId(24)).unwrap().record();
        assert_eq!(record.best_probability, Some(0.3));
        assert_eq!(record.best_length, Some(11.0));
        assert!(!tmm.pair_solved(root, v(&tmm, "r0")));
        assert!(!tmm.pair_solved(r2, root));
    }

    #[test]
    fn infeasible_is_not_solved() {
        let mut tmm = motivating();
        let (root, r0) = (tmm.root(), v(&tmm, "r0"));
        tmm.mark_infeasible(EdgeId(1)).unwrap();
        let record = *tmm.edge(EdgeId(1)).unwrap().record();
        assert!(record.infeasible && !record.solved);
        assert_eq!(record.time_spent, 0.0);
        assert_eq!(record.attempts, 0);
        assert!(!tmm.pair_solved(root, r0));
        assert_eq!(tmm.pair_best_probability(root, r0), None);
    }

    #[test]
    fn attempts_accumulate_and_reset() {
        let mut tmm = motivating();
        tmm.record_attempt(EdgeId(2), 0.5).unwrap();
        tmm.record_attempt(EdgeId(2), 1.5).unwrap();
        let record = *tmm.edge(EdgeId(2)).unwrap().record();
        assert_eq!(record.time_spent, 2.0);
        assert_eq!(record.attempts, 2);
        assert!(!record.solved);
        tmm.record_plan(EdgeId(3), 1.0, 0.0).unwrap();
        tmm.reset_records();
        assert!(
            tmm.edges()
                .all(|(_, e)| *e.record() == EdgeRecord::default())
        );
    }

    #[test]
    fn bad_record_updates_are_typed_errors() {
        let mut tmm = motivating();
        assert_eq!(
            tmm.record_attempt(EdgeId(99), 1.0),
            Err(TmmError::UnknownEdge {
                index: 99,
                count: 28
            })
        );
        assert_eq!(
            tmm.record_plan(EdgeId(99), 0.5, 1.0),
            Err(TmmError::UnknownEdge {
                index: 99,
                count: 28
            })
        );
        assert!(tmm.mark_infeasible(EdgeId(28)).is_err());
        for time in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                tmm.record_attempt(EdgeId(0), time),
                Err(TmmError::Record {
                    edge: 0,
                    source: RecordError::InvalidTime { .. }
                })
            ));
        }
        tmm.record_attempt(EdgeId(0), f64::MAX).unwrap();
        assert!(matches!(
            tmm.record_attempt(EdgeId(0), f64::MAX),
            Err(TmmError::Record {
                source: RecordError::TimeOverflow { .. },
                ..
            })
        ));
        for p in [-0.1, 1.1, f64::NAN] {
            assert!(matches!(
                tmm.record_plan(EdgeId(1), p, 1.0),
                Err(TmmError::Record {
                    edge: 1,
                    source: RecordError::InvalidProbability { .. }
                })
            ));
        }
        for length in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                tmm.record_plan(EdgeId(1), 0.5, length),
                Err(TmmError::Record {
                    source: RecordError::InvalidLength { .. },
                    ..
                })
            ));
        }
        assert!(!tmm.edge(EdgeId(1)).unwrap().record().solved);
        let message = tmm
            .record_plan(EdgeId(5), 2.0, 1.0)
            .unwrap_err()
            .to_string();
        assert!(
            message.contains("edge 5") && message.contains('2'),
            "{message}"
        );
    }

    #[test]
    fn changes_since_lists_updated_edges_in_order() {
        let mut tmm = motivating();
        let start = tmm.revision();
        assert_eq!(tmm.changes_since(start), Some(&[][..]));
        tmm.record_attempt(EdgeId(2), 0.5).unwrap();
        let middle = tmm.revision();
        tmm.record_plan(EdgeId(9), 0.4, 1.0).unwrap();
        tmm.mark_infeasible(EdgeId(2)).unwrap();
        // Refused updates change nothing and are not logged.
        assert!(tmm.record_attempt(EdgeId(3), -1.0).is_err());
        assert!(tmm.record_plan(EdgeId(99), 0.5, 1.0).is_err());
        assert_eq!(
            tmm.changes_since(start),
            Some(&[EdgeId(2), EdgeId(9), EdgeId(2)][..])
        );
        assert_eq!(tmm.changes_since(middle), Some(&[EdgeId(9), EdgeId(2)][..]));
        assert_eq!(tmm.changes_since(tmm.revision()), Some(&[][..]));
    }

    #[test]
    fn clones_resets_and_long_histories_are_not_tracked_across() {
        let mut tmm = motivating();
        let before = tmm.revision();
        let mut copy = tmm.clone();
        assert_eq!(copy.changes_since(before), None);
        assert_eq!(copy.changes_since(copy.revision()), Some(&[][..]));
        copy.record_attempt(EdgeId(1), 1.0).unwrap();
        assert_eq!(tmm.changes_since(copy.revision()), None);
        assert_eq!(tmm.changes_since(before), Some(&[][..]));
        tmm.record_attempt(EdgeId(1), 1.0).unwrap();
        let after_one = tmm.revision();
        tmm.reset_records();
        assert_eq!(tmm.changes_since(before), None);
        assert_eq!(tmm.changes_since(after_one), None);
        let reset = tmm.revision();
        // The log keeps at least the last max(64, 2 · edges) updates.
        for k in 0..200 {
            tmm.record_attempt(EdgeId(k % 28), 0.1).unwrap();
        }
        assert_eq!(tmm.changes_since(reset), None);
        let recent = tmm.revision();
        tmm.record_attempt(EdgeId(4), 0.1).unwrap();
        assert_eq!(tmm.changes_since(recent), Some(&[EdgeId(4)][..]));
    }

    #[test]
    fn set_record_replaces_a_record_and_logs_only_a_change() {
        let mut tmm = motivating();
        let start = tmm.revision();
        let mut shown = EdgeRecord::default();
        shown.record_plan(0.7, 2.0).unwrap();
        tmm.set_record(EdgeId(3), shown).unwrap();
        assert_eq!(*tmm.edge(EdgeId(3)).unwrap().record(), shown);
        // Putting back the same record is no change.
        let middle = tmm.revision();
        tmm.set_record(EdgeId(3), shown).unwrap();
        assert_eq!(tmm.changes_since(middle), Some(&[][..]));
        // A fresh record replaces a solved one: records shown can go back.
        tmm.set_record(EdgeId(3), EdgeRecord::default()).unwrap();
        assert!(!tmm.edge(EdgeId(3)).unwrap().record().solved);
        assert_eq!(tmm.changes_since(start), Some(&[EdgeId(3), EdgeId(3)][..]));
        assert!(matches!(
            tmm.set_record(EdgeId(99), shown),
            Err(TmmError::UnknownEdge { index: 99, .. })
        ));
    }
}
