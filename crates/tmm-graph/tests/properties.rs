//! Property tests on random task graphs: TMM shape, record aggregation, Dijkstra optimality.

use proptest::prelude::*;
use tmm_graph::testing::pr2_catalog;
use tmm_graph::{
    DijkstraCosts, EdgeId, TaskGraph, TaskGraphBuilder, TaskGraphError, Tmm, VertexId,
    dijkstra_task_path,
};

/// A random DAG on `n` vertices named `v0..`: vertex 0 is the root, every other vertex gets one
/// edge from an earlier vertex (so all are reachable) plus optional extra forward edges; sinks and
/// a few random vertices are goals (so no vertex is a dead end).
#[derive(Debug, Clone)]
struct RandomDag {
    n: usize,
    edges: Vec<(usize, usize)>,
    goals: Vec<usize>,
}

fn random_dag(max_vertices: usize) -> impl Strategy<Value = RandomDag> {
    (2..=max_vertices).prop_flat_map(|n| {
        let parents = (1..n).map(|j| 0..j).collect::<Vec<_>>();
        let extra = proptest::collection::vec((0..n, 0..n), 0..2 * n);
        let extra_goals = proptest::collection::vec(0..n, 0..3);
        (Just(n), parents, extra, extra_goals).prop_map(|(n, parents, extra, extra_goals)| {
            let mut edges: Vec<(usize, usize)> = parents
                .into_iter()
                .enumerate()
                .map(|(j, p)| (p, j + 1))
                .collect();
            for (a, b) in extra {
                let (from, to) = (a.min(b), a.max(b));
                if from != to && !edges.contains(&(from, to)) {
                    edges.push((from, to));
                }
            }
            let mut goals: Vec<usize> = (0..n)
                .filter(|&v| !edges.iter().any(|&(from, _)| from == v))
                .collect();
            for g in extra_goals {
                if !goals.contains(&g) {
                    goals.push(g);
                }
            }
            RandomDag { n, edges, goals }
        })
    })
}

fn build(dag: &RandomDag) -> Result<TaskGraph<usize>, TaskGraphError> {
    let mut b = TaskGraphBuilder::new();
    for v in 0..dag.n {
        b.add_vertex(format!("v{v}"), v);
    }
    for &(from, to) in &dag.edges {
        b.add_edge(format!("v{from}"), format!("v{to}"));
    }
    b.root("v0");
    for g in &dag.goals {
        b.goal(format!("v{g}"));
    }
    b.build()
}

/// What happens to one edge in a random planning history.
#[derive(Debug, Clone)]
enum Event {
    Attempt(f64),
    Plan(f64, f64),
    Infeasible,
}

fn events() -> impl Strategy<Value = Vec<(usize, Event)>> {
    let event = prop_oneof![
        (0.0..5.0f64).prop_map(Event::Attempt),
        (0.0..=1.0f64, 0.0..20.0f64).prop_map(|(p, l)| Event::Plan(p, l)),
        Just(Event::Infeasible),
    ];
    proptest::collection::vec((any::<usize>(), event), 0..60)
}

fn apply(tmm: &mut Tmm<usize>, history: &[(usize, Event)]) {
    let count = tmm.edge_count();
    for (raw, event) in history {
        let id = tmm.edge_ids().nth(raw % count).unwrap();
        match *event {
            Event::Attempt(t) => tmm.record_attempt(id, t).unwrap(),
            Event::Plan(p, l) => tmm.record_plan(id, p, l).unwrap(),
            Event::Infeasible => tmm.mark_infeasible(id).unwrap(),
        }
    }
}

/// Cheapest cost from the root to any goal by dynamic programming over the topological order,
/// never leaving a goal (goals are absorbing).
fn reference_cost(tmm: &Tmm<usize>, costs: &DijkstraCosts) -> Option<f64> {
    let mut best = vec![f64::INFINITY; tmm.vertex_count()];
    best[tmm.root().index()] = 0.0;
    let mut answer: Option<f64> = None;
    for &v in tmm.task_graph().topological_order() {
        let here = best[v.index()];
        if here.is_infinite() {
            continue;
        }
        if tmm.is_goal(v) {
            answer = Some(answer.map_or(here, |a| a.min(here)));
            continue;
        }
        for id in tmm.out_edges(v).unwrap() {
            let edge = tmm.edge(id).unwrap();
            if let Some(c) = costs.edge_cost(edge) {
                let to = edge.to().index();
                best[to] = best[to].min(here + c);
            }
        }
    }
    answer
}

fn costs() -> impl Strategy<Value = DijkstraCosts> {
    (
        0.1..10.0f64,
        0.0..1.0f64,
        prop_oneof![Just(f64::INFINITY), 0.0..100.0f64],
    )
        .prop_map(|(t, s, p)| DijkstraCosts::new(t, s, p).unwrap())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn random_dags_build_with_a_valid_topological_order(dag in random_dag(12)) {
        let graph = build(&dag).unwrap();
        let order = graph.topological_order();
        prop_assert_eq!(order.len(), dag.n);
        prop_assert_eq!(order[0], graph.root());
        let mut position = vec![0; dag.n];
        for (i, v) in order.iter().enumerate() {
            position[v.index()] = i;
        }
        for e in graph.edges() {
            prop_assert!(position[e.from.index()] < position[e.to.index()]);
        }
    }

    #[test]
    fn a_back_edge_is_reported_as_a_real_cycle(dag in random_dag(10), pick in any::<usize>()) {
        // Adding the reverse of any edge closes a two-vertex cycle at least.
        let (from, to) = dag.edges[pick % dag.edges.len()];
        let mut cyclic = dag.clone();
        cyclic.edges.push((to, from));
        match build(&cyclic) {
            Err(TaskGraphError::Cycle { cycle }) => {
                prop_assert!(cycle.len() >= 2);
                for k in 0..cycle.len() {
                    let a: usize = cycle[k][1..].parse().unwrap();
                    let b: usize = cycle[(k + 1) % cycle.len()][1..].parse().unwrap();
                    prop_assert!(cyclic.edges.contains(&(a, b)), "{a} -> {b} is not an edge");
                }
            }
            other => prop_assert!(false, "expected a cycle, got {other:?}"),
        }
    }

    #[test]
    fn tmm_has_one_edge_per_task_edge_per_option(dag in random_dag(12)) {
        let graph = build(&dag).unwrap();
        let task_edges = graph.edge_count();
        let tmm = Tmm::with_all_options(graph, pr2_catalog()).unwrap();
        prop_assert_eq!(tmm.edge_count(), task_edges * 7);
        let mut out_total = 0;
        for v in tmm.task_graph().vertex_ids() {
            let out: Vec<EdgeId> = tmm.out_edges(v).unwrap().collect();
            prop_assert!(out.windows(2).all(|w| w[0] < w[1]));
            for &id in &out {
                prop_assert_eq!(tmm.endpoints(id).unwrap().0, v);
                let parallel: Vec<EdgeId> = tmm.parallel_edges(id).unwrap().collect();
                prop_assert_eq!(parallel.len(), 7);
                prop_assert!(parallel.contains(&id));
                let options: std::collections::BTreeSet<_> =
                    parallel.iter().map(|&p| tmm.option_of(p).unwrap()).collect();
                prop_assert_eq!(options.len(), 7);
            }
            out_total += out.len();
        }
        prop_assert_eq!(out_total, tmm.edge_count());
    }

    #[test]
    fn pair_queries_match_a_reference_model(dag in random_dag(8), history in events()) {
        let mut tmm = Tmm::with_all_options(build(&dag).unwrap(), pr2_catalog()).unwrap();
        apply(&mut tmm, &history);
        let count = tmm.edge_count();
        for e in tmm.task_graph().edges().to_vec() {
            let mut solved = false;
            let mut best: Option<f64> = None;
            for (raw, event) in &history {
                let id = tmm.edge_ids().nth(raw % count).unwrap();
                let edge = tmm.edge(id).unwrap();
                if (edge.from(), edge.to()) != (e.from, e.to) {
                    continue;
                }
                if let Event::Plan(p, _) = event {
                    solved = true;
                    best = Some(best.map_or(*p, |b: f64| b.max(*p)));
                }
            }
            prop_assert_eq!(tmm.pair_solved(e.from, e.to), solved);
            prop_assert_eq!(tmm.pair_best_probability(e.from, e.to), best);
        }
    }

    #[test]
    fn dijkstra_returns_a_cheapest_valid_root_to_goal_path(
        dag in random_dag(10),
        history in events(),
        costs in costs(),
    ) {
        let mut tmm = Tmm::with_all_options(build(&dag).unwrap(), pr2_catalog()).unwrap();
        apply(&mut tmm, &history);
        let path = dijkstra_task_path(&tmm, &costs);
        let reference = reference_cost(&tmm, &costs);
        prop_assert_eq!(path.is_some(), reference.is_some());
        let Some(path) = path else { return Ok(()) };
        let vertices = path.vertices();
        prop_assert_eq!(vertices[0], tmm.root());
        prop_assert!(tmm.is_goal(path.goal()));
        prop_assert_eq!(vertices.len(), path.len() + 1);
        let mut total = 0.0;
        for (k, &id) in path.edges().iter().enumerate() {
            let (from, to) = tmm.endpoints(id).unwrap();
            prop_assert_eq!(from, vertices[k]);
            prop_assert_eq!(to, vertices[k + 1]);
            total += costs.edge_cost(tmm.edge(id).unwrap()).unwrap();
        }
        for &v in &vertices[..vertices.len() - 1] {
            prop_assert!(!tmm.is_goal(v), "the path passes through goal {}", v);
        }
        let reference = reference.unwrap();
        prop_assert!((path.cost() - total).abs() <= 1e-9 * total.max(1.0));
        prop_assert!((path.cost() - reference).abs() <= 1e-9 * reference.max(1.0));
        prop_assert_eq!(Some(path), dijkstra_task_path(&tmm.clone(), &costs));
    }

    #[test]
    fn choose_alternative_stays_on_the_pair_and_changes_option(
        dag in random_dag(6),
        pick in any::<usize>(),
        uniform in 0.0..1.0f64,
    ) {
        let tmm = Tmm::with_all_options(build(&dag).unwrap(), pr2_catalog()).unwrap();
        let id = tmm.edge_ids().nth(pick % tmm.edge_count()).unwrap();
        let chosen = tmm.choose_alternative(id, uniform).unwrap().unwrap();
        prop_assert_ne!(chosen, id);
        prop_assert_eq!(tmm.endpoints(chosen), tmm.endpoints(id));
        prop_assert_ne!(tmm.option_of(chosen), tmm.option_of(id));
    }
}

#[test]
fn vertex_ids_are_shared_between_task_graph_and_tmm() {
    let dag = RandomDag {
        n: 3,
        edges: vec![(0, 1), (1, 2)],
        goals: vec![2],
    };
    let tmm = Tmm::with_all_options(build(&dag).unwrap(), pr2_catalog()).unwrap();
    let v2: VertexId = tmm.task_graph().vertex("v2").unwrap();
    assert_eq!(tmm.vertex_name(v2), Some("v2"));
    assert_eq!(tmm.task_graph().payload(v2), Some(&2));
    assert_eq!(tmm.graph()[petgraph_node(v2)], v2);
}

fn petgraph_node(v: VertexId) -> petgraph::graph::NodeIndex {
    petgraph::graph::NodeIndex::new(v.index())
}
