//! Task graphs: named task vertices with a goal payload, directed edges, one root, goal vertices.
//!
//! A [`TaskGraphBuilder`] collects vertices and edges by name; [`TaskGraphBuilder::build`]
//! validates everything at once and yields an immutable [`TaskGraph`].

use std::collections::HashMap;
use std::fmt;

use thiserror::Error;

/// Index of a task vertex; vertices are numbered in the order they were added (from 0).
///
/// The same ids name the vertices of a [`crate::Tmm`] built from the graph.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct VertexId(pub(crate) usize);

impl VertexId {
    /// The 0-based index (insertion order).
    pub const fn index(self) -> usize {
        self.0
    }
}

impl fmt::Display for VertexId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "v{}", self.0)
    }
}

/// Index of a task edge; edges are numbered in the order they were added (from 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct TaskEdgeId(pub(crate) usize);

impl TaskEdgeId {
    /// The 0-based index (insertion order).
    pub const fn index(self) -> usize {
        self.0
    }
}

/// A directed task edge: an action taking the robot from `from`'s states to `to`'s.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TaskEdge {
    /// Source vertex.
    pub from: VertexId,
    /// Target vertex.
    pub to: VertexId,
}

/// Where a vertex name was referenced, for [`TaskGraphError::UnknownVertex`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VertexReference {
    /// The source of edge number `edge` (insertion order, from 0).
    EdgeSource {
        /// Edge index.
        edge: usize,
    },
    /// The target of edge number `edge`.
    EdgeTarget {
        /// Edge index.
        edge: usize,
    },
    /// The root declaration.
    Root,
    /// Goal declaration number `goal` (declaration order, from 0).
    Goal {
        /// Goal declaration index.
        goal: usize,
    },
}

impl fmt::Display for VertexReference {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::EdgeSource { edge } => write!(f, "the source of edge {edge}"),
            Self::EdgeTarget { edge } => write!(f, "the target of edge {edge}"),
            Self::Root => f.write_str("the root"),
            Self::Goal { goal } => write!(f, "goal declaration {goal}"),
        }
    }
}

/// What was wrong with a task graph.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum TaskGraphError {
    /// A vertex was added with an empty name.
    #[error("vertex {index} has an empty name")]
    EmptyVertexName {
        /// Insertion index of the vertex.
        index: usize,
    },
    /// Two vertices share a name.
    #[error("vertex name {name:?} is used twice (vertices {first} and {second})")]
    DuplicateVertex {
        /// The repeated name.
        name: String,
        /// Insertion index of the first vertex.
        first: usize,
        /// Insertion index of the second vertex.
        second: usize,
    },
    /// An edge, the root or a goal names a vertex that was never added.
    #[error("unknown vertex {name:?} named by {reference}")]
    UnknownVertex {
        /// The unknown name.
        name: String,
        /// Where it was named.
        reference: VertexReference,
    },
    /// No root was declared.
    #[error("the task graph has no root vertex")]
    NoRoot,
    /// The root was declared more than once.
    #[error("the root is declared twice: {first:?} and then {second:?}")]
    MultipleRoots {
        /// First declared root.
        first: String,
        /// Second declared root.
        second: String,
    },
    /// No goal was declared.
    #[error("the task graph has no goal vertex")]
    NoGoals,
    /// The same vertex was declared a goal twice.
    #[error("vertex {name:?} is declared a goal twice")]
    DuplicateGoal {
        /// The vertex name.
        name: String,
    },
    /// An edge from a vertex to itself.
    #[error("edge {edge} is a self-loop on vertex {name:?}")]
    SelfLoop {
        /// The vertex name.
        name: String,
        /// Edge index.
        edge: usize,
    },
    /// The same ordered pair of vertices was joined twice.
    #[error("edge {second} repeats edge {first} from {from:?} to {to:?}")]
    DuplicateEdge {
        /// Source name.
        from: String,
        /// Target name.
        to: String,
        /// Index of the first edge.
        first: usize,
        /// Index of the repeating edge.
        second: usize,
    },
    /// The graph has a directed cycle; `cycle[0] → cycle[1] → … → cycle[0]`.
    #[error("the task graph has a cycle: {}", format_cycle(.cycle))]
    Cycle {
        /// Vertex names along the cycle, in edge order, the first not repeated at the end.
        cycle: Vec<String>,
    },
    /// No goal can be reached from the root.
    #[error("no goal vertex is reachable from the root {root:?}")]
    NoGoalReachable {
        /// The root's name.
        root: String,
    },
    /// Vertices that cannot be reached from the root.
    #[error("vertices unreachable from the root {root:?}: {}", .names.join(", "))]
    Unreachable {
        /// The root's name.
        root: String,
        /// Names of all unreachable vertices, in insertion order.
        names: Vec<String>,
    },
    /// Non-goal vertices from which no goal can be reached (an MDP state there has no action).
    #[error("no goal is reachable from vertices: {}", .names.join(", "))]
    DeadEnd {
        /// Names of all such vertices, in insertion order.
        names: Vec<String>,
    },
}

fn format_cycle(cycle: &[String]) -> String {
    let mut text = cycle.join(" -> ");
    if let Some(first) = cycle.first() {
        text.push_str(" -> ");
        text.push_str(first);
    }
    text
}

/// Collects a task graph by vertex names; nothing is checked until [`build`](Self::build).
#[derive(Debug, Clone)]
pub struct TaskGraphBuilder<G> {
    vertices: Vec<(String, G)>,
    edges: Vec<(String, String)>,
    roots: Vec<String>,
    goals: Vec<String>,
}

impl<G> Default for TaskGraphBuilder<G> {
    fn default() -> Self {
        Self::new()
    }
}

impl<G> TaskGraphBuilder<G> {
    /// An empty builder.
    pub fn new() -> Self {
        Self {
            vertices: Vec::new(),
            edges: Vec::new(),
            roots: Vec::new(),
            goals: Vec::new(),
        }
    }

    /// Adds a vertex with its goal payload (the description of Q(v)).
    pub fn add_vertex(&mut self, name: impl Into<String>, goal: G) -> &mut Self {
        self.vertices.push((name.into(), goal));
        self
    }

    /// Adds a directed edge between two vertices named earlier or later.
    pub fn add_edge(&mut self, from: impl Into<String>, to: impl Into<String>) -> &mut Self {
        self.edges.push((from.into(), to.into()));
        self
    }

    /// Declares the root vertex (the robot's initial state lies in it); exactly once.
    pub fn root(&mut self, name: impl Into<String>) -> &mut Self {
        self.roots.push(name.into());
        self
    }

    /// Declares a goal vertex; at least once.
    pub fn goal(&mut self, name: impl Into<String>) -> &mut Self {
        self.goals.push(name.into());
        self
    }

    /// Validates and builds the graph.
    ///
    /// Checks, in this order, reporting the first failure: vertex names non-empty and unique;
    /// every name in edges, root and goals known; exactly one root; at least one goal, none
    /// repeated; no self-loops; no repeated edges; no cycle; a goal reachable from the root;
    /// every vertex reachable from the root; a goal reachable from every non-goal vertex.
    pub fn build(self) -> Result<TaskGraph<G>, TaskGraphError> {
        let index = index_names(&self.vertices)?;
        let edges = self.resolve_edges(&index)?;
        let root = self.resolve_root(&index)?;
        let goals = self.resolve_goals(&index)?;
        let name_of = |v: VertexId| self.vertices[v.0].0.clone();
        check_edges(&edges, name_of)?;
        let adjacency = Adjacency::of(&edges, self.vertices.len());
        if let Some(cycle) = find_cycle(&adjacency.successors) {
            return Err(TaskGraphError::Cycle {
                cycle: cycle.into_iter().map(name_of).collect(),
            });
        }
        let topological_order = topological_order(&adjacency.successors, &adjacency.predecessors);
        let is_goal = check_reachability(root, &goals, &adjacency, &topological_order, name_of)?;
        let (names, payloads) = self.vertices.into_iter().unzip();
        Ok(TaskGraph {
            names,
            payloads,
            index,
            edges,
            out_edges: adjacency.out_edges,
            successors: adjacency.successors,
            predecessors: adjacency.predecessors,
            root,
            goals,
            is_goal,
            topological_order,
        })
    }

    /// The edges, their vertex names resolved.
    fn resolve_edges(&self, index: &VertexIndex) -> Result<Vec<TaskEdge>, TaskGraphError> {
        let mut edges = Vec::with_capacity(self.edges.len());
        for (edge, (from, to)) in self.edges.iter().enumerate() {
            let from = resolve(index, from, VertexReference::EdgeSource { edge })?;
            let to = resolve(index, to, VertexReference::EdgeTarget { edge })?;
            edges.push(TaskEdge { from, to });
        }
        Ok(edges)
    }

    /// The one root.
    fn resolve_root(&self, index: &VertexIndex) -> Result<VertexId, TaskGraphError> {
        match self.roots.as_slice() {
            [] => Err(TaskGraphError::NoRoot),
            [only] => resolve(index, only, VertexReference::Root),
            [first, second, ..] => Err(TaskGraphError::MultipleRoots {
                first: first.clone(),
                second: second.clone(),
            }),
        }
    }

    /// The goals: at least one, none repeated.
    fn resolve_goals(&self, index: &VertexIndex) -> Result<Vec<VertexId>, TaskGraphError> {
        if self.goals.is_empty() {
            return Err(TaskGraphError::NoGoals);
        }
        let mut goals = Vec::with_capacity(self.goals.len());
        for (goal, name) in self.goals.iter().enumerate() {
            let id = resolve(index, name, VertexReference::Goal { goal })?;
            if goals.contains(&id) {
                return Err(TaskGraphError::DuplicateGoal { name: name.clone() });
            }
            goals.push(id);
        }
        Ok(goals)
    }
}

/// Each vertex's index by name.
type VertexIndex = HashMap<String, usize>;

/// The index of the vertices' names: non-empty and unique.
fn index_names<G>(vertices: &[(String, G)]) -> Result<VertexIndex, TaskGraphError> {
    let mut index = VertexIndex::with_capacity(vertices.len());
    for (i, (name, _)) in vertices.iter().enumerate() {
        if name.is_empty() {
            return Err(TaskGraphError::EmptyVertexName { index: i });
        }
        if let Some(&first) = index.get(name) {
            return Err(TaskGraphError::DuplicateVertex {
                name: name.clone(),
                first,
                second: i,
            });
        }
        index.insert(name.clone(), i);
    }
    Ok(index)
}

/// The vertex of a name referenced at `reference`.
fn resolve(
    index: &VertexIndex,
    name: &str,
    reference: VertexReference,
) -> Result<VertexId, TaskGraphError> {
    index
        .get(name)
        .map(|&i| VertexId(i))
        .ok_or_else(|| TaskGraphError::UnknownVertex {
            name: name.to_owned(),
            reference,
        })
}

/// No self-loops and no edge given twice.
fn check_edges(
    edges: &[TaskEdge],
    name_of: impl Fn(VertexId) -> String,
) -> Result<(), TaskGraphError> {
    let mut seen_pairs: HashMap<(VertexId, VertexId), usize> = HashMap::new();
    for (i, e) in edges.iter().enumerate() {
        if e.from == e.to {
            return Err(TaskGraphError::SelfLoop {
                name: name_of(e.from),
                edge: i,
            });
        }
        if let Some(&first) = seen_pairs.get(&(e.from, e.to)) {
            return Err(TaskGraphError::DuplicateEdge {
                from: name_of(e.from),
                to: name_of(e.to),
                first,
                second: i,
            });
        }
        seen_pairs.insert((e.from, e.to), i);
    }
    Ok(())
}

/// Each vertex's outgoing edges, successors and predecessors.
struct Adjacency {
    out_edges: Vec<Vec<TaskEdgeId>>,
    successors: Vec<Vec<VertexId>>,
    predecessors: Vec<Vec<VertexId>>,
}

impl Adjacency {
    /// The adjacency of `n` vertices joined by `edges`, each list in edge order.
    fn of(edges: &[TaskEdge], n: usize) -> Self {
        let mut out_edges = vec![Vec::new(); n];
        let mut in_edges = vec![Vec::new(); n];
        for (i, e) in edges.iter().enumerate() {
            out_edges[e.from.0].push(TaskEdgeId(i));
            in_edges[e.to.0].push(TaskEdgeId(i));
        }
        let ends =
            |lists: &[Vec<TaskEdgeId>], end: fn(&TaskEdge) -> VertexId| -> Vec<Vec<VertexId>> {
                lists
                    .iter()
                    .map(|es| es.iter().map(|e| end(&edges[e.0])).collect())
                    .collect()
            };
        let successors = ends(&out_edges, |e| e.to);
        let predecessors = ends(&in_edges, |e| e.from);
        Self {
            out_edges,
            successors,
            predecessors,
        }
    }
}

/// A goal reachable from the root, every vertex reachable from the root, a goal reachable from
/// every vertex; returns which vertices are goals.
fn check_reachability(
    root: VertexId,
    goals: &[VertexId],
    adjacency: &Adjacency,
    topological_order: &[VertexId],
    name_of: impl Fn(VertexId) -> String,
) -> Result<Vec<bool>, TaskGraphError> {
    let n = adjacency.successors.len();
    let mut is_goal = vec![false; n];
    for g in goals {
        is_goal[g.0] = true;
    }
    let reachable = reachable_from(root, &adjacency.successors);
    if !goals.iter().any(|g| reachable[g.0]) {
        return Err(TaskGraphError::NoGoalReachable {
            root: name_of(root),
        });
    }
    let names_where = |keep: &dyn Fn(usize) -> bool| -> Vec<String> {
        (0..n)
            .filter(|&i| keep(i))
            .map(|i| name_of(VertexId(i)))
            .collect()
    };
    let unreachable = names_where(&|i| !reachable[i]);
    if !unreachable.is_empty() {
        return Err(TaskGraphError::Unreachable {
            root: name_of(root),
            names: unreachable,
        });
    }
    // Reverse topological order: every successor is decided before its predecessors.
    let mut reaches_goal = is_goal.clone();
    for &v in topological_order.iter().rev() {
        if adjacency.successors[v.0].iter().any(|s| reaches_goal[s.0]) {
            reaches_goal[v.0] = true;
        }
    }
    let dead_ends = names_where(&|i| !reaches_goal[i]);
    if !dead_ends.is_empty() {
        return Err(TaskGraphError::DeadEnd { names: dead_ends });
    }
    Ok(is_goal)
}

/// Finds one directed cycle, returned as vertices in edge order, by iterative depth-first search
/// from vertices in ascending index, successors in edge order (so the answer is deterministic).
fn find_cycle(successors: &[Vec<VertexId>]) -> Option<Vec<VertexId>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        OnStack,
        Done,
    }
    let n = successors.len();
    let mut mark = vec![Mark::New; n];
    for start in 0..n {
        if mark[start] != Mark::New {
            continue;
        }
        // Stack of (vertex, position of its next successor to explore).
        let mut stack: Vec<(usize, usize)> = vec![(start, 0)];
        mark[start] = Mark::OnStack;
        while let Some(top) = stack.last_mut() {
            let v = top.0;
            if let Some(&w) = successors[v].get(top.1) {
                top.1 += 1;
                match mark[w.0] {
                    Mark::New => {
                        mark[w.0] = Mark::OnStack;
                        stack.push((w.0, 0));
                    }
                    Mark::OnStack => {
                        let from = stack.iter().position(|&(u, _)| u == w.0).unwrap_or(0);
                        return Some(stack[from..].iter().map(|&(u, _)| VertexId(u)).collect());
                    }
                    Mark::Done => {}
                }
            } else {
                mark[v] = Mark::Done;
                stack.pop();
            }
        }
    }
    None
}

/// Kahn's algorithm taking the smallest ready vertex index first: the lexicographically smallest
/// topological order. The graph must be acyclic.
fn topological_order(
    successors: &[Vec<VertexId>],
    predecessors: &[Vec<VertexId>],
) -> Vec<VertexId> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let mut remaining: Vec<usize> = predecessors.iter().map(Vec::len).collect();
    let mut ready: BinaryHeap<Reverse<usize>> = (0..successors.len())
        .filter(|&i| remaining[i] == 0)
        .map(Reverse)
        .collect();
    let mut order = Vec::with_capacity(successors.len());
    while let Some(Reverse(v)) = ready.pop() {
        order.push(VertexId(v));
        for w in &successors[v] {
            remaining[w.0] -= 1;
            if remaining[w.0] == 0 {
                ready.push(Reverse(w.0));
            }
        }
    }
    order
}

fn reachable_from(root: VertexId, successors: &[Vec<VertexId>]) -> Vec<bool> {
    let mut seen = vec![false; successors.len()];
    let mut stack = vec![root];
    seen[root.0] = true;
    while let Some(v) = stack.pop() {
        for &w in &successors[v.0] {
            if !seen[w.0] {
                seen[w.0] = true;
                stack.push(w);
            }
        }
    }
    seen
}

/// A validated task graph: a DAG with one root, goal vertices, every vertex reachable from the
/// root and a goal reachable from every vertex. `G` describes Q(v) and is opaque to this crate.
#[derive(Debug, Clone)]
pub struct TaskGraph<G> {
    names: Vec<String>,
    payloads: Vec<G>,
    index: HashMap<String, usize>,
    edges: Vec<TaskEdge>,
    out_edges: Vec<Vec<TaskEdgeId>>,
    successors: Vec<Vec<VertexId>>,
    predecessors: Vec<Vec<VertexId>>,
    root: VertexId,
    goals: Vec<VertexId>,
    is_goal: Vec<bool>,
    topological_order: Vec<VertexId>,
}

impl<G> TaskGraph<G> {
    /// A fresh builder.
    pub fn builder() -> TaskGraphBuilder<G> {
        TaskGraphBuilder::new()
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.names.len()
    }

    /// Number of edges.
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// All vertex ids in insertion order.
    pub fn vertex_ids(&self) -> impl ExactSizeIterator<Item = VertexId> + Clone + use<G> {
        (0..self.names.len()).map(VertexId)
    }

    /// Vertex names in insertion order (index = [`VertexId::index`]).
    pub fn vertex_names(&self) -> &[String] {
        &self.names
    }

    /// The name of vertex `v`.
    pub fn name(&self, v: VertexId) -> Option<&str> {
        self.names.get(v.0).map(String::as_str)
    }

    /// The vertex called `name`.
    pub fn vertex(&self, name: &str) -> Option<VertexId> {
        self.index.get(name).map(|&i| VertexId(i))
    }

    /// The goal payload of vertex `v` (its Q(v) description).
    pub fn payload(&self, v: VertexId) -> Option<&G> {
        self.payloads.get(v.0)
    }

    /// All goal payloads, indexed by vertex.
    pub fn payloads(&self) -> &[G] {
        &self.payloads
    }

    /// Edges in insertion order (index = [`TaskEdgeId::index`]).
    pub fn edges(&self) -> &[TaskEdge] {
        &self.edges
    }

    /// The edge with id `e`.
    pub fn edge(&self, e: TaskEdgeId) -> Option<TaskEdge> {
        self.edges.get(e.0).copied()
    }

    /// Outgoing edges of `v`, in insertion order.
    pub fn out_edges(&self, v: VertexId) -> Option<&[TaskEdgeId]> {
        self.out_edges.get(v.0).map(Vec::as_slice)
    }

    /// Successors of `v`, in edge insertion order.
    pub fn successors(&self, v: VertexId) -> Option<&[VertexId]> {
        self.successors.get(v.0).map(Vec::as_slice)
    }

    /// Predecessors of `v`, in edge insertion order.
    pub fn predecessors(&self, v: VertexId) -> Option<&[VertexId]> {
        self.predecessors.get(v.0).map(Vec::as_slice)
    }

    /// The root vertex.
    pub fn root(&self) -> VertexId {
        self.root
    }

    /// Goal vertices, in declaration order.
    pub fn goals(&self) -> &[VertexId] {
        &self.goals
    }

    /// Whether `v` is a goal.
    pub fn is_goal(&self, v: VertexId) -> bool {
        self.is_goal.get(v.0).copied().unwrap_or(false)
    }

    /// A topological order (every edge goes forward in it); among the valid orders, the one that
    /// always takes the smallest ready vertex id. Starts with the root.
    pub fn topological_order(&self) -> &[VertexId] {
        &self.topological_order
    }

    /// The id of edge `from → to`, if the graph has it.
    pub fn find_edge(&self, from: VertexId, to: VertexId) -> Option<TaskEdgeId> {
        self.out_edges
            .get(from.0)?
            .iter()
            .copied()
            .find(|e| self.edges[e.0].to == to)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn builder(vertices: &[&str], edges: &[(&str, &str)]) -> TaskGraphBuilder<()> {
        let mut b = TaskGraphBuilder::new();
        for v in vertices {
            b.add_vertex(*v, ());
        }
        for (from, to) in edges {
            b.add_edge(*from, *to);
        }
        b
    }

    fn diamond() -> TaskGraphBuilder<()> {
        let mut b = builder(
            &["ROOT", "r0", "r1", "r2"],
            &[("ROOT", "r0"), ("r0", "r1"), ("r1", "r2"), ("ROOT", "r2")],
        );
        b.root("ROOT").goal("r2");
        b
    }

    #[test]
    fn builds_the_motivating_example() {
        let g = diamond().build().unwrap();
        assert_eq!(g.vertex_count(), 4);
        assert_eq!(g.edge_count(), 4);
        assert_eq!(g.name(g.root()), Some("ROOT"));
        assert_eq!(g.goals(), &[g.vertex("r2").unwrap()]);
        let root_successors: Vec<&str> = g
            .successors(g.root())
            .unwrap()
            .iter()
            .map(|&v| g.name(v).unwrap())
            .collect();
        assert_eq!(root_successors, ["r0", "r2"]);
        let order: Vec<&str> = g
            .topological_order()
            .iter()
            .map(|&v| g.name(v).unwrap())
            .collect();
        assert_eq!(order, ["ROOT", "r0", "r1", "r2"]);
        assert!(g.is_goal(g.vertex("r2").unwrap()));
        assert!(!g.is_goal(VertexId(99)));
        assert_eq!(g.name(VertexId(99)), None);
        let r1 = g.vertex("r1").unwrap();
        assert_eq!(g.predecessors(r1), Some(&[g.vertex("r0").unwrap()][..]));
        assert_eq!(
            g.find_edge(g.root(), g.vertex("r2").unwrap()),
            Some(TaskEdgeId(3))
        );
        assert_eq!(g.find_edge(g.vertex("r2").unwrap(), g.root()), None);
    }

    #[test]
    fn payloads_follow_vertices() {
        let mut b = TaskGraphBuilder::new();
        b.add_vertex("a", 10).add_vertex("b", 20).add_edge("a", "b");
        b.root("a").goal("b");
        let g = b.build().unwrap();
        assert_eq!(g.payload(g.vertex("b").unwrap()), Some(&20));
        assert_eq!(g.payloads(), &[10, 20]);
    }

    #[test]
    fn rejects_empty_and_duplicate_names() {
        let mut b = builder(&["a", ""], &[]);
        b.root("a").goal("a");
        assert_eq!(
            b.build().unwrap_err(),
            TaskGraphError::EmptyVertexName { index: 1 }
        );
        let mut b = builder(&["a", "b", "a"], &[]);
        b.root("a").goal("a");
        assert_eq!(
            b.build().unwrap_err(),
            TaskGraphError::DuplicateVertex {
                name: "a".into(),
                first: 0,
                second: 2
            }
        );
    }

    #[test]
    fn rejects_unknown_names_everywhere() {
        let cases: Vec<(TaskGraphBuilder<()>, &str, VertexReference)> = vec![
            (
                {
                    let mut b = builder(&["a", "b"], &[("a", "b"), ("x", "b")]);
                    b.root("a").goal("b");
                    b
                },
                "x",
                VertexReference::EdgeSource { edge: 1 },
            ),
            (
                {
                    let mut b = builder(&["a", "b"], &[("a", "y")]);
                    b.root("a").goal("b");
                    b
                },
                "y",
                VertexReference::EdgeTarget { edge: 0 },
            ),
            (
                {
                    let mut b = builder(&["a", "b"], &[("a", "b")]);
                    b.root("z").goal("b");
                    b
                },
                "z",
                VertexReference::Root,
            ),
            (
                {
                    let mut b = builder(&["a", "b"], &[("a", "b")]);
                    b.root("a").goal("b").goal("w");
                    b
                },
                "w",
                VertexReference::Goal { goal: 1 },
            ),
        ];
        for (b, name, reference) in cases {
            let err = b.build().unwrap_err();
            assert_eq!(
                err,
                TaskGraphError::UnknownVertex {
                    name: name.into(),
                    reference
                }
            );
            assert!(err.to_string().contains(name));
        }
    }

    #[test]
    fn rejects_missing_or_repeated_root_and_goals() {
        let mut b = builder(&["a", "b"], &[("a", "b")]);
        b.goal("b");
        assert_eq!(b.build().unwrap_err(), TaskGraphError::NoRoot);
        let mut b = builder(&["a", "b"], &[("a", "b")]);
        b.root("a").root("b").goal("b");
        assert_eq!(
            b.build().unwrap_err(),
            TaskGraphError::MultipleRoots {
                first: "a".into(),
                second: "b".into()
            }
        );
        let mut b = builder(&["a", "b"], &[("a", "b")]);
        b.root("a");
        assert_eq!(b.build().unwrap_err(), TaskGraphError::NoGoals);
        let mut b = builder(&["a", "b"], &[("a", "b")]);
        b.root("a").goal("b").goal("b");
        assert_eq!(
            b.build().unwrap_err(),
            TaskGraphError::DuplicateGoal { name: "b".into() }
        );
    }

    #[test]
    fn rejects_self_loops_and_duplicate_edges() {
        let mut b = builder(&["a", "b"], &[("a", "b"), ("b", "b")]);
        b.root("a").goal("b");
        assert_eq!(
            b.build().unwrap_err(),
            TaskGraphError::SelfLoop {
                name: "b".into(),
                edge: 1
            }
        );
        let mut b = builder(&["a", "b"], &[("a", "b"), ("a", "b")]);
        b.root("a").goal("b");
        assert_eq!(
            b.build().unwrap_err(),
            TaskGraphError::DuplicateEdge {
                from: "a".into(),
                to: "b".into(),
                first: 0,
                second: 1
            }
        );
    }

    #[test]
    fn cycle_error_lists_the_cycle_in_order() {
        let mut b = builder(
            &["r", "a", "b", "c", "g"],
            &[("r", "a"), ("a", "b"), ("b", "c"), ("c", "a"), ("c", "g")],
        );
        b.root("r").goal("g");
        let err = b.build().unwrap_err();
        assert_eq!(
            err,
            TaskGraphError::Cycle {
                cycle: vec!["a".into(), "b".into(), "c".into()]
            }
        );
        assert_eq!(
            err.to_string(),
            "the task graph has a cycle: a -> b -> c -> a"
        );
    }

    #[test]
    fn two_vertex_cycle() {
        let mut b = builder(&["a", "b"], &[("a", "b"), ("b", "a")]);
        b.root("a").goal("b");
        assert_eq!(
            b.build().unwrap_err(),
            TaskGraphError::Cycle {
                cycle: vec!["a".into(), "b".into()]
            }
        );
    }

    #[test]
    fn rejects_unreachable_goal_and_vertices_and_dead_ends() {
        let mut b = builder(&["r", "a", "g"], &[("r", "a")]);
        b.root("r").goal("g");
        assert_eq!(
            b.build().unwrap_err(),
            TaskGraphError::NoGoalReachable { root: "r".into() }
        );
        let mut b = builder(&["r", "x", "g", "y"], &[("r", "g"), ("x", "g")]);
        b.root("r").goal("g");
        let err = b.build().unwrap_err();
        assert_eq!(
            err,
            TaskGraphError::Unreachable {
                root: "r".into(),
                names: vec!["x".into(), "y".into()]
            }
        );
        assert!(err.to_string().contains("x, y"));
        let mut b = builder(&["r", "d", "g"], &[("r", "d"), ("r", "g")]);
        b.root("r").goal("g");
        assert_eq!(
            b.build().unwrap_err(),
            TaskGraphError::DeadEnd {
                names: vec!["d".into()]
            }
        );
    }

    #[test]
    fn root_may_be_a_goal() {
        let mut b = builder(&["r"], &[]);
        b.root("r").goal("r");
        let g = b.build().unwrap();
        assert_eq!(g.topological_order(), &[VertexId(0)]);
    }
}
