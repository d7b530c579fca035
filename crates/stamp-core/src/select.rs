//! SelectPossibleTaskPath: Dijkstra (the earlier TMM work) or the MDP of Section III.
//!
//! The MDP is built from the TMM's records exactly as Eq. 1–3 (DESIGN §2.6):
//!
//! ```text
//! S = V_M ∪ {Fail}, A = planning options; goals and Fail absorbing (value 0)
//! T(s, a, s')   = m(e) · (p if sol(e) else h / (1 + t(e)))         for e = (s, s'), Space(e) = a
//!               = 0 if e was found infeasible from its start (DESIGN §2.2)
//! T(s, a, Fail) = Σ_{e from s in a} (1 − T(s, a, s'))   — then every row is normalised
//! R(s, a, Fail) = fail_reward (−10000)
//! R(s, a, s')   = R⁰(p) · d   if sol(s, s')  with d = dim(X) − dim(a) if p > P_C else dim(a)
//!               = −ξ · dim(a) otherwise
//! R⁰(p)         = β · (1 / (1 + e^{−α (p − P_C)}) − ½)
//! ```
//!
//! where in R, `p` and `sol` are pair-level facts (any plan connecting s to s', in any space) and
//! in T they are the edge's own. An option all of whose edges from a vertex are known infeasible
//! is no action there; a vertex left without actions gets a single one that leads to Fail. The MDP is acyclic, so `auto` solves it exactly by backward induction.
//!
//! The path is extracted with the paper's rule s_{i+1} = argmax_{s'} T(s_i, π(s_i), s') ·
//! R(s', π(s_i)) over the successors s' ≠ Fail with T > 0 ([`Extraction::Paper`]), or with the named variant
//! argmax T · (R + γ V(s')) ([`Extraction::Lookahead`]); ties go to the task edge declared first.

use crate::problem::MdpParameters;
use mdp::{ActionId, Mdp, MdpBuilder, Normalization, Outcome, SolveOptions, Solver, StateId};
use tmm_graph::{DijkstraCosts, EdgeId, Tmm, VertexId};

/// How a path is read off the MDP's policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extraction {
    /// The paper's rule, argmax T·R.
    Paper,
    /// argmax T·(R + γV): the successor that is best in expectation, not only immediately.
    Lookahead,
}

/// R⁰(p) = β · (1 / (1 + e^{−α (p − P_C)}) − ½).
pub fn reward_r0(p: f64, params: &MdpParameters) -> f64 {
    params.beta * (1.0 / (1.0 + (-params.alpha * (p - params.p_c)).exp()) - 0.5)
}

/// T(s, Space(e), s') of Eq. 1 for one edge, before normalisation.
pub fn edge_transition<G>(tmm: &Tmm<G>, edge: EdgeId, prior: f64, params: &MdpParameters) -> f64 {
    let Some(e) = tmm.edge(edge) else { return 0.0 };
    let r = e.record();
    if r.solved {
        prior * r.best_probability.unwrap_or(0.0)
    } else if r.infeasible {
        0.0
    } else {
        prior * params.h / (1.0 + r.time_spent)
    }
}

/// R(s, a, s') of Eq. 3 for a transition into a task vertex.
pub fn transition_reward<G>(
    tmm: &Tmm<G>,
    from: VertexId,
    to: VertexId,
    option_dim: usize,
    params: &MdpParameters,
) -> f64 {
    let dim = option_dim as f64;
    if tmm.pair_solved(from, to) {
        let p = tmm.pair_best_probability(from, to).unwrap_or(0.0);
        let d = if p > params.p_c {
            tmm.max_dimension() as f64 - dim
        } else {
            dim
        };
        reward_r0(p, params) * d
    } else {
        -params.xi * dim
    }
}

/// The MDP of a TMM at one moment, with the maps back to TMM vertices and options.
#[derive(Debug, Clone)]
pub struct TmmMdp {
    /// The MDP; state `i < n` is TMM vertex `i`, state `n` is Fail.
    pub mdp: Mdp,
    /// The Fail state.
    pub fail: StateId,
    /// Per MDP action (by row): the planning option index it stands for (`None`: dead end).
    pub action_option: Vec<Option<usize>>,
}

/// One MDP row before it is built: a vertex, the option it stands for (`None`: dead end), its
/// outcomes as (MDP state index, T before normalisation, R) with Fail last, and whether the
/// action is available.
#[derive(Debug, Clone, Default)]
struct RowDraft {
    vertex: usize,
    option: Option<usize>,
    outcomes: Vec<(usize, f64, f64)>,
    enabled: bool,
}

/// Computes every row of Eq. 1–3 into `rows` (buffers reused): per non-goal vertex one row per
/// option, then a dead-end row. The rows are the same every call; only numbers and `enabled`
/// change. An option whose every edge from the vertex is known infeasible is disabled: it could
/// only fail, and its certain −10000 would otherwise beat a risky real move. The dead end (Fail
/// with certainty) is enabled only when no option is.
fn draft_rows<G>(tmm: &Tmm<G>, priors: &[f64], params: &MdpParameters, rows: &mut Vec<RowDraft>) {
    let graph = tmm.task_graph();
    let fail = graph.vertex_count();
    let options = tmm.options();
    let catalog = tmm.catalog();
    let full_dim = tmm.max_dimension() as f64;
    let mut used = 0;
    let mut next_row = |rows: &mut Vec<RowDraft>, vertex: usize, option: Option<usize>| {
        if used == rows.len() {
            rows.push(RowDraft::default());
        }
        let row = &mut rows[used];
        used += 1;
        row.vertex = vertex;
        row.option = option;
        row.outcomes.clear();
        used - 1
    };
    // Per out-edge of the current vertex: (task edge, target, pair solved, pair best p).
    let mut pairs = Vec::new();
    for v in graph.vertex_ids() {
        if graph.is_goal(v) {
            continue;
        }
        pairs.clear();
        for &t in graph.out_edges(v).unwrap_or_default() {
            let to = graph.edge(t).expect("out-edges are edges").to;
            let (mut solved, mut best) = (false, 0.0f64);
            for o in 0..options.len() {
                let edge = tmm
                    .edge_for(t, o)
                    .expect("every task edge has every option");
                let r = tmm.edge(edge).expect("edge of the TMM").record();
                solved |= r.solved;
                best = best.max(r.best_probability.unwrap_or(0.0));
            }
            pairs.push((t, to, solved, best));
        }
        let mut any = false;
        for (o, option) in options.iter().enumerate() {
            let index = next_row(rows, v.index(), Some(o));
            let row = &mut rows[index];
            let dim = option.dim(catalog) as f64;
            let mut fail_mass = 0.0;
            for &(t, to, pair_solved, p) in &pairs {
                let edge = tmm
                    .edge_for(t, o)
                    .expect("every task edge has every option");
                let probability = edge_transition(tmm, edge, priors[o], params);
                fail_mass += 1.0 - probability;
                // Eq. 3 with the pair-level facts (see `transition_reward`).
                let reward = if pair_solved {
                    let d = if p > params.p_c { full_dim - dim } else { dim };
                    reward_r0(p, params) * d
                } else {
                    -params.xi * dim
                };
                row.outcomes.push((to.index(), probability, reward));
            }
            row.enabled = row
                .outcomes
                .iter()
                .any(|&(_, probability, _)| probability > 0.0);
            any |= row.enabled;
            row.outcomes.push((fail, fail_mass, params.fail_reward));
        }
        let index = next_row(rows, v.index(), None);
        rows[index].outcomes.push((fail, 1.0, params.fail_reward));
        rows[index].enabled = !any;
    }
    rows.truncate(used);
}

fn build_from_rows<G>(
    tmm: &Tmm<G>,
    rows: &[RowDraft],
) -> Result<(TmmMdp, Vec<ActionId>), mdp::MdpError> {
    let graph = tmm.task_graph();
    let n = graph.vertex_count();
    let catalog = tmm.catalog();
    let option_names: Vec<String> = tmm.options().iter().map(|o| o.name(catalog)).collect();
    let transitions = rows.iter().map(|r| r.outcomes.len()).sum();
    let mut builder = MdpBuilder::with_capacity(n + 1, rows.len(), transitions);
    let mut ids = Vec::with_capacity(n + 1);
    for (v, name) in graph.vertex_ids().zip(graph.vertex_names()) {
        ids.push(builder.add_state(name.as_str(), graph.is_goal(v))?);
    }
    let fail = builder.add_state("Fail", true)?;
    ids.push(fail);
    let mut actions = Vec::with_capacity(rows.len());
    for row in rows {
        let name = row.option.map_or("dead-end", |o| option_names[o].as_str());
        let outcomes = row
            .outcomes
            .iter()
            .map(|&(to, probability, reward)| Outcome {
                to: ids[to],
                probability,
                reward,
            });
        actions.push(builder.add_action(ids[row.vertex], name, outcomes)?);
    }
    let mut mdp = builder.build(Normalization::Normalize)?;
    for (row, &action) in rows.iter().zip(&actions) {
        mdp.set_action_enabled(action, row.enabled)?;
    }
    let action_option = rows.iter().map(|r| r.option).collect();
    Ok((
        TmmMdp {
            mdp,
            fail,
            action_option,
        },
        actions,
    ))
}

/// Builds the paper's MDP from the TMM's current records. `priors[o]` is m(e) for option `o`.
pub fn build_mdp<G>(
    tmm: &Tmm<G>,
    priors: &[f64],
    params: &MdpParameters,
) -> Result<TmmMdp, mdp::MdpError> {
    let mut rows = Vec::new();
    draft_rows(tmm, priors, params, &mut rows);
    build_from_rows(tmm, &rows).map(|(model, _)| model)
}

/// Why no task path could be proposed.
#[derive(Debug, thiserror::Error)]
pub enum SelectError {
    /// The MDP could not be built (a bug: the TMM always yields a valid MDP).
    #[error("building the MDP: {0}")]
    Build(#[from] mdp::MdpError),
    /// The MDP could not be solved.
    #[error("solving the MDP: {0}")]
    Solve(#[from] mdp::SolveError),
}

/// Which vertex and option a row stands for: the MDP's shape, row by row.
type RowShape = (usize, Option<usize>);

/// SelectPossibleTaskPath with the MDP, keeping the MDP between calls of one run.
///
/// Between two calls the TMM's records change the MDP's numbers and which options are
/// available, never its rows: the first call builds the MDP, later ones update every row in place
/// ([`mdp::Mdp::set_outcomes`], [`mdp::Mdp::set_action_enabled`]) and re-solve into the same
/// buffers, so a call costs microseconds and allocates nothing. Results are the same as a fresh
/// [`build_mdp`] every time.
#[derive(Debug, Default)]
pub struct MdpSelector {
    rows: Vec<RowDraft>,
    cached: Option<(TmmMdp, Vec<ActionId>, Vec<RowShape>)>,
    solution: mdp::Solution,
    scratch: Vec<Outcome>,
}

impl MdpSelector {
    /// A selector with nothing cached.
    pub fn new() -> Self {
        Self::default()
    }

    /// The MDP of the last call, if any.
    pub fn model(&self) -> Option<&TmmMdp> {
        self.cached.as_ref().map(|(model, _, _)| model)
    }

    /// The TMM edges of the extracted path, root to goal, or `None` when the policy leads into a
    /// dead end.
    pub fn select<G>(
        &mut self,
        tmm: &Tmm<G>,
        priors: &[f64],
        params: &MdpParameters,
        extraction: Extraction,
    ) -> Result<Option<Vec<EdgeId>>, SelectError> {
        draft_rows(tmm, priors, params, &mut self.rows);
        let same_shape = self.cached.as_ref().is_some_and(|(_, _, shape)| {
            shape.len() == self.rows.len()
                && shape
                    .iter()
                    .zip(&self.rows)
                    .all(|(&(v, o), r)| v == r.vertex && o == r.option)
        });
        if same_shape {
            let (model, actions, _) = self.cached.as_mut().expect("checked above");
            for (row, &action) in self.rows.iter().zip(actions.iter()) {
                self.scratch.clear();
                self.scratch
                    .extend(
                        row.outcomes
                            .iter()
                            .map(|&(to, probability, reward)| Outcome {
                                to: model.mdp.state(to).expect("drafted states exist"),
                                probability,
                                reward,
                            }),
                    );
                model
                    .mdp
                    .set_outcomes(action, &mut self.scratch, Normalization::Normalize)?;
                model.mdp.set_action_enabled(action, row.enabled)?;
            }
        } else {
            let (model, actions) = build_from_rows(tmm, &self.rows)?;
            let shape = self.rows.iter().map(|r| (r.vertex, r.option)).collect();
            self.cached = Some((model, actions, shape));
        }
        let (model, _, _) = self.cached.as_ref().expect("built above");
        let options = SolveOptions {
            gamma: params.gamma,
            epsilon: params.epsilon,
            max_iterations: 100_000,
            solver: Solver::Auto,
        };
        mdp::solve_into(&model.mdp, &options, &mut self.solution)?;
        Ok(extract_path(tmm, model, &self.solution, params, extraction))
    }
}

/// SelectPossibleTaskPath with the MDP, built afresh: the TMM edges of the extracted path, root
/// to goal, or `None` when the policy leads into a dead end.
pub fn mdp_task_path<G>(
    tmm: &Tmm<G>,
    priors: &[f64],
    params: &MdpParameters,
    extraction: Extraction,
) -> Result<Option<Vec<EdgeId>>, SelectError> {
    MdpSelector::new().select(tmm, priors, params, extraction)
}

fn extract_path<G>(
    tmm: &Tmm<G>,
    model: &TmmMdp,
    solution: &mdp::Solution,
    params: &MdpParameters,
    extraction: Extraction,
) -> Option<Vec<EdgeId>> {
    let graph = tmm.task_graph();
    let mut path = Vec::new();
    let mut s = tmm.root();
    for _ in 0..graph.vertex_count() {
        if graph.is_goal(s) {
            return Some(path);
        }
        let state = model
            .mdp
            .state(s.index())
            .expect("every vertex is an MDP state");
        let action = solution.action(state)?;
        let option = model.action_option[model.mdp.row_of(action)]?;
        // (score, task edge, next vertex); ties go to the task edge declared first.
        let mut best: Option<(f64, usize, VertexId)> = None;
        for outcome in model.mdp.outcomes(action) {
            // Only possible successors: an edge found infeasible has T = 0 and is no transition
            // (with negative rewards its T·R = 0 would otherwise beat every real successor).
            if outcome.to == model.fail || outcome.probability <= 0.0 {
                continue;
            }
            let to = vertex_at(tmm, outcome.to.index());
            let task_edge = graph
                .find_edge(s, to)
                .expect("MDP outcomes follow task edges")
                .index();
            let score = match extraction {
                Extraction::Paper => outcome.probability * outcome.reward,
                Extraction::Lookahead => {
                    outcome.probability
                        * (outcome.reward + params.gamma * solution.value(outcome.to))
                }
            };
            if best.is_none_or(|(b, t, _)| score > b || (score == b && task_edge < t)) {
                best = Some((score, task_edge, to));
            }
        }
        let (_, _, next) = best?;
        let task_edge = graph
            .find_edge(s, next)
            .expect("MDP outcomes follow task edges");
        path.push(
            tmm.edge_for(task_edge, option)
                .expect("every task edge has every option"),
        );
        s = next;
    }
    graph.is_goal(s).then_some(path)
}

fn vertex_at<G>(tmm: &Tmm<G>, index: usize) -> VertexId {
    tmm.task_graph()
        .vertex_ids()
        .nth(index)
        .expect("MDP states below Fail are TMM vertices")
}

/// SelectPossibleTaskPath with Dijkstra over the documented edge costs.
pub fn dijkstra_task_path<G>(tmm: &Tmm<G>, costs: &DijkstraCosts) -> Option<Vec<EdgeId>> {
    tmm_graph::dijkstra_task_path(tmm, costs).map(|p| p.edges().to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;
    use tmm_graph::{GroupCatalog, TaskGraph};

    fn paper() -> MdpParameters {
        MdpParameters::default()
    }

    /// The paper's Fig. 2 task graph: ROOT → r2 directly, or ROOT → r0 → r1 → r2.
    fn motivating() -> Tmm<()> {
        let mut b = TaskGraph::builder();
        for v in ["ROOT", "r0", "r1", "r2"] {
            b.add_vertex(v, ());
        }
        b.add_edge("ROOT", "r2")
            .add_edge("ROOT", "r0")
            .add_edge("r0", "r1")
            .add_edge("r1", "r2");
        b.root("ROOT").goal("r2");
        Tmm::with_all_options(b.build().unwrap(), GroupCatalog::pr2()).unwrap()
    }

    fn priors(tmm: &Tmm<()>) -> Vec<f64> {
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

    fn edge(tmm: &Tmm<()>, from: &str, to: &str, option: &str) -> EdgeId {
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

    #[test]
    fn r0_matches_the_paper_figure() {
        let p = paper();
        assert!(reward_r0(0.5, &p).abs() < 1e-12);
        assert!((reward_r0(1.0, &p) - 493.307).abs() < 1e-3);
        assert!((reward_r0(0.0, &p) + 493.307).abs() < 1e-3);
    }

    #[test]
    fn transitions_and_rewards_by_hand() {
        let mut tmm = motivating();
        let pri = priors(&tmm);
        let p = paper();
        let direct_base = edge(&tmm, "ROOT", "r2", "base");
        let base_o = tmm.edge(direct_base).unwrap().option_index();
        // Unplanned: T = m·h = 0.9·0.5; R = −ξ·3.
        assert!((edge_transition(&tmm, direct_base, pri[base_o], &p) - 0.45).abs() < 1e-12);
        let root = tmm.root();
        let r2 = tmm.task_graph().vertex("r2").unwrap();
        assert!((transition_reward(&tmm, root, r2, 3, &p) + 0.15).abs() < 1e-12);
        // After 3 units without a plan: T = 0.9·0.5/4.
        tmm.record_attempt(direct_base, 3.0).unwrap();
        assert!((edge_transition(&tmm, direct_base, pri[base_o], &p) - 0.1125).abs() < 1e-12);
        // A plan of probability 0.1 on the arm-only edge makes the *pair* solved for every space.
        let direct_arm = edge(&tmm, "ROOT", "r2", "left_arm");
        tmm.record_plan(direct_arm, 0.1, 2.0).unwrap();
        let r0 = reward_r0(0.1, &p);
        // p ≤ P_C: d = dim(a).
        assert!((transition_reward(&tmm, root, r2, 3, &p) - r0 * 3.0).abs() < 1e-9);
        assert!((transition_reward(&tmm, root, r2, 17, &p) - r0 * 17.0).abs() < 1e-9);
        // The base edge itself is still unsolved: its T is unchanged.
        assert!((edge_transition(&tmm, direct_base, pri[base_o], &p) - 0.1125).abs() < 1e-12);
        // p > P_C: d = dim(X) − dim(a).
        tmm.record_plan(direct_arm, 0.9, 2.0).unwrap();
        let r0 = reward_r0(0.9, &p);
        assert!((transition_reward(&tmm, root, r2, 3, &p) - r0 * 14.0).abs() < 1e-9);
        // An infeasible edge sends all its mass to Fail.
        let blocked = edge(&tmm, "ROOT", "r0", "right_arm");
        tmm.mark_infeasible(blocked).unwrap();
        assert_eq!(edge_transition(&tmm, blocked, 0.99, &p), 0.0);
    }

    #[test]
    fn mdp_rows_are_eq_1_and_2_normalised() {
        let tmm = motivating();
        let pri = priors(&tmm);
        let model = build_mdp(&tmm, &pri, &paper()).unwrap();
        let root = model.mdp.state_id("ROOT").unwrap();
        let r2 = model.mdp.state_id("r2").unwrap();
        let r0 = model.mdp.state_id("r0").unwrap();
        let base = model.mdp.action_id(root, "base").unwrap();
        // Two edges of option `base` leave ROOT, each T = 0.45, Fail = 2·0.55; sum 2.
        assert!((model.mdp.probability(base, r2) - 0.45 / 2.0).abs() < 1e-12);
        assert!((model.mdp.probability(base, r0) - 0.45 / 2.0).abs() < 1e-12);
        assert!((model.mdp.probability(base, model.fail) - 1.1 / 2.0).abs() < 1e-12);
        // 7 options and a disabled dead end at every non-goal vertex.
        assert_eq!(model.mdp.actions_of(root).len(), 8);
        let enabled = model
            .mdp
            .actions_of(root)
            .filter(|&a| model.mdp.is_action_enabled(a));
        assert_eq!(enabled.count(), 7);
        let dead_end = model.mdp.action_id(root, "dead-end").unwrap();
        assert!(!model.mdp.is_action_enabled(dead_end));
        assert_eq!(model.mdp.actions_of(r2).len(), 0);
    }

    #[test]
    fn a_dark_direct_plan_turns_the_mdp_to_the_detour() {
        let mut tmm = motivating();
        let pri = priors(&tmm);
        let p = paper();
        // Initially the direct route is proposed (fewest penalties).
        let first = mdp_task_path(&tmm, &pri, &p, Extraction::Paper)
            .unwrap()
            .unwrap();
        assert_eq!(first.len(), 1);
        // The direct plan is found with probability 0.1 (the dark area), below P_C.
        tmm.record_plan(first[0], 0.1, 12.0).unwrap();
        let second = mdp_task_path(&tmm, &pri, &p, Extraction::Paper)
            .unwrap()
            .unwrap();
        let names: Vec<_> = second
            .iter()
            .map(|&e| {
                tmm.vertex_name(tmm.endpoints(e).unwrap().1)
                    .unwrap()
                    .to_string()
            })
            .collect();
        assert_eq!(names, ["r0", "r1", "r2"]);
        // Dijkstra ignores probabilities: the solved direct edge is the cheapest.
        let dij = dijkstra_task_path(&tmm, &DijkstraCosts::default()).unwrap();
        assert_eq!(dij, vec![first[0]]);
    }

    #[test]
    fn the_cached_selector_matches_a_fresh_build_as_records_change() {
        let mut tmm = motivating();
        let pri = priors(&tmm);
        let p = paper();
        let mut selector = MdpSelector::new();
        let edges: Vec<EdgeId> = tmm.edge_ids().collect();
        for (step, &e) in edges.iter().enumerate().cycle().take(60) {
            match step % 4 {
                0 => tmm.record_attempt(e, 0.5).unwrap(),
                1 => tmm.mark_infeasible(e).unwrap(),
                2 => tmm.record_plan(e, (step % 10) as f64 / 10.0, 3.0).unwrap(),
                _ => tmm.record_attempt(e, 2.0).unwrap(),
            }
            for extraction in [Extraction::Paper, Extraction::Lookahead] {
                let cached = selector.select(&tmm, &pri, &p, extraction).unwrap();
                let fresh = mdp_task_path(&tmm, &pri, &p, extraction).unwrap();
                assert_eq!(cached, fresh, "step {step}");
                // The kept MDP equals a fresh one: same rows, numbers and available actions.
                let kept = &selector.model().unwrap().mdp;
                let new = build_mdp(&tmm, &pri, &p).unwrap().mdp;
                assert_eq!(kept.enabled_rows(), new.enabled_rows(), "step {step}");
                assert_eq!(
                    kept.expected_rewards(),
                    new.expected_rewards(),
                    "step {step}"
                );
                assert_eq!(
                    kept.transition_matrix().val(),
                    new.transition_matrix().val()
                );
            }
        }
    }

    #[test]
    fn lookahead_extraction_also_reaches_a_goal() {
        let tmm = motivating();
        let pri = priors(&tmm);
        let path = mdp_task_path(&tmm, &pri, &paper(), Extraction::Lookahead)
            .unwrap()
            .unwrap();
        let last = tmm.endpoints(*path.last().unwrap()).unwrap().1;
        assert!(tmm.is_goal(last));
    }
}
