//! Task graphs and task motion multigraphs (TMMs): the task vertices a robot must pass through,
//! expanded into one edge per task edge per planning option, with per-edge planning records and
//! the Dijkstra task-path selection of the earlier TMM work.
//!
//! This crate deliberately knows no MDP, no geometry and no robot: a planning option is a set of
//! named joint groups the caller declares and a vertex goal is an opaque payload. Times in
//! planning records are in whatever unit the caller uses (seconds, or deterministic budget
//! units); this crate only adds and compares them. It draws no random numbers: randomised
//! choices take a uniform number. The `testing` module (tests, or the `testing` feature) holds
//! shared test fixtures only.
//!
//! # Pieces
//! - [`TaskGraphBuilder`] → [`TaskGraph`]: named vertices with a payload `G` (the description of
//!   Q(v)), directed edges, one root, goals. [`TaskGraphBuilder::build`] refuses duplicate or
//!   empty names, unknown names, a missing or repeated root, missing or repeated goals,
//!   self-loops, repeated edges, cycles (naming one, in order), a root that reaches no goal,
//!   vertices unreachable from the root and non-goal vertices that reach no goal.
//! - [`GroupCatalog`], [`GroupSet`], [`PlanningOption`]: the robot's joint groups, as the caller
//!   names them (say `base` 3 and `arm` 7), sets of them as bitsets, and options (non-empty sets)
//!   with their dimension and a `base+arm` text form. [`all_nonempty_options`] lists the 2^k − 1
//!   options by ascending dimension, then bitset value.
//! - [`Tmm`]: a petgraph multigraph with one [`TmmEdge`] per task edge per option; edge
//!   `t · K + k` is task edge `t` with option `k` of `K`. Each edge carries an [`EdgeRecord`]
//!   (time spent, attempts, solved, best probability, best length, infeasible). Pair queries
//!   ([`Tmm::pair_solved`], [`Tmm::pair_best_probability`]) aggregate over parallel edges, as the
//!   paper's reward needs. An edge reported infeasible from a start (a fixed joint group violates
//!   the target's constraint) is not a found plan and never makes a pair solved.
//!   Every record update is logged: [`Tmm::changes_since`] a [`Revision`] lists the edges
//!   updated since, so derived data (a selector's MDP) can be updated for those edges only.
//! - [`dijkstra_task_path`]: the cheapest root-to-goal path under [`DijkstraCosts`].
//! - [`Tmm::choose_alternative`]: SelectEdge's randomised choice of another option for the same
//!   pair, with probability ∝ 1/dim.
//!
//! # Dijkstra edge cost
//! For an edge e of dimension d = dim(Space(e)):
//!
//! ```text
//! solved:      c(e) = solved_scale · best_length
//! not solved:  c(e) = d · (1 + time_spent / time_scale)   (+ infeasible_penalty if infeasible)
//! ```
//!
//! Defaults: `time_scale = 1`, `solved_scale = 0.01`, `infeasible_penalty = 1e6`; an infinite
//! penalty leaves such edges out. Probabilities of feasibility are never looked at. Ties are
//! broken deterministically: cheapest goal first, then smallest vertex id; between equally cheap
//! edges into a vertex, the smallest edge id.
//!
//! ```
//! use tmm_graph::{DijkstraCosts, GroupCatalog, TaskGraphBuilder, Tmm, dijkstra_task_path};
//!
//! let mut builder = TaskGraphBuilder::new();
//! builder.add_vertex("ROOT", ()).add_vertex("r2", ()).add_edge("ROOT", "r2");
//! builder.root("ROOT").goal("r2");
//! let catalog = GroupCatalog::new([("base", 3), ("arm", 7)])?;
//! let mut tmm = Tmm::with_all_options(builder.build()?, catalog)?;
//! assert_eq!(tmm.edge_count(), 3); // base, arm, base+arm
//!
//! let path = dijkstra_task_path(&tmm, &DijkstraCosts::default()).expect("a path");
//! assert_eq!(tmm.edge_label(path.edges()[0]).unwrap(), "ROOT -> r2 [base]");
//!
//! // The base edge failed for 5 time units: 3 · (1 + 5) = 18 > 7, the arm edge is tried next.
//! tmm.record_attempt(path.edges()[0], 5.0)?;
//! let path = dijkstra_task_path(&tmm, &DijkstraCosts::default()).expect("a path");
//! assert_eq!(tmm.edge_label(path.edges()[0]).unwrap(), "ROOT -> r2 [arm]");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod dijkstra;
mod options;
mod select;
mod task_graph;
mod tmm;

#[cfg(any(test, feature = "testing"))]
pub mod testing;

pub use dijkstra::{CostsError, DijkstraCosts, KeptDijkstra, TaskPath, dijkstra_task_path};
pub use options::{
    GROUP_SEPARATOR, GroupCatalog, GroupSet, JointGroup, MAX_ENUMERATED_GROUPS, MAX_GROUPS,
    OptionDisplay, OptionError, PlanningOption, all_nonempty_options,
};
pub use task_graph::{
    TaskEdge, TaskEdgeId, TaskGraph, TaskGraphBuilder, TaskGraphError, VertexId, VertexReference,
};
pub use tmm::{EdgeId, EdgeRecord, RecordError, Revision, Tmm, TmmEdge, TmmError};
