//! The MDP of Section III built from a TMM's records, exactly as Eq. 1–3:
//!
//! ```text
//! S = V_M ∪ {Fail}, A = planning options; goals and Fail absorbing (value 0)
//! T(s, a, s')   = m(e) · (p if sol(e) else h / (1 + t(e)))         for e = (s, s'), Space(e) = a
//!               = 0 if e was found infeasible from its start
//! T(s, a, Fail) = Σ_{e from s in a} (1 − T(s, a, s'))   — then every row is normalised
//! R(s, a, Fail) = fail_reward (−10000)
//! R(s, a, s')   = R⁰(p) · d   if sol(s, s')  with d = dim(X) − dim(a) if p > P_C else dim(a)
//!               = −ξ · dim(a) otherwise
//! R⁰(p)         = β · (1 / (1 + e^{−α (p − P_C)}) − ½)
//! ```
//!
//! where in R, `p` and `sol` are pair-level facts (any plan connecting s to s', in any space) and
//! in T they are the edge's own. An option all of whose edges from a vertex are known infeasible
//! is no action there; a vertex left without actions gets a single one that leads to Fail. The
//! MDP is acyclic, so `auto` solves it exactly by backward induction.

use mdp::{ActionId, Mdp, MdpBuilder, Normalization, Outcome, StateId};
use serde::Deserialize;
use tmm_graph::{EdgeId, TaskEdgeId, Tmm, VertexId};

/// The constants of the paper's MDP (Section III-B), with the paper's values as defaults.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MdpParameters {
    /// Discount factor γ.
    pub gamma: f64,
    /// Trust threshold P_C.
    pub p_c: f64,
    /// Penalty scale ξ for actions without a plan.
    pub xi: f64,
    /// Steepness α of R⁰.
    pub alpha: f64,
    /// Scale β of R⁰.
    pub beta: f64,
    /// Prior chance h of finding a plan.
    pub h: f64,
    /// Reward of entering Fail.
    pub fail_reward: f64,
    /// Convergence threshold of iterative solvers.
    pub epsilon: f64,
}

impl Default for MdpParameters {
    fn default() -> Self {
        Self {
            gamma: 0.95,
            p_c: 0.5,
            xi: 0.05,
            alpha: 10.0,
            beta: 1000.0,
            h: 0.5,
            fail_reward: -10000.0,
            epsilon: 1e-9,
        }
    }
}

impl MdpParameters {
    /// Checks the constants; the message names the bad one.
    pub fn check(&self) -> Result<(), String> {
        let m = self;
        let all = [
            ("gamma", m.gamma),
            ("p_c", m.p_c),
            ("xi", m.xi),
            ("alpha", m.alpha),
            ("beta", m.beta),
            ("h", m.h),
            ("fail_reward", m.fail_reward),
            ("epsilon", m.epsilon),
        ];
        if let Some((name, _)) = all.iter().find(|(_, v)| !v.is_finite()) {
            return Err(format!("{name} must be finite"));
        }
        if !(m.gamma > 0.0 && m.gamma <= 1.0) {
            return Err(format!("gamma must be in (0, 1], got {}", m.gamma));
        }
        if !(0.0..=1.0).contains(&m.p_c) || !(0.0..=1.0).contains(&m.h) {
            return Err("p_c and h must be in [0, 1]".into());
        }
        if m.xi < 0.0 || m.alpha <= 0.0 || m.beta <= 0.0 || m.epsilon <= 0.0 {
            return Err("xi must be >= 0; alpha, beta and epsilon must be > 0".into());
        }
        Ok(())
    }
}

/// R⁰(p) = β · (1 / (1 + e^{−α (p − P_C)}) − ½).
pub fn reward_r0(p: f64, params: &MdpParameters) -> f64 {
    params.beta * (1.0 / (1.0 + (-params.alpha * (p - params.p_c)).exp()) - 0.5)
}

/// How many times the largest total reward of a task path Fail costs in the default MDP: enough
/// that rewards collected before a hopeless continuation never outweigh a real chance of
/// reaching a goal (a finite multiple is always beaten by some small enough chance; with 10⁶,
/// chances above about 10⁻⁶ win).
const DOMINANCE: f64 = 1e6;

/// The parameters of the default MDP selector: Eq. 1 and Eq. 3 as the paper's, with Fail made
/// dominant. R(s, a, Fail) = −K with K = 10⁶ · L · R_max, where L is the most edges of any
/// task path and R_max ≥ |R| for every transition reward Eq. 3 can give
/// ([`largest_transition_reward`]), and γ = 1.
///
/// So a run of the MDP that fails is worth less than one that reaches a goal, whatever rewards
/// it collected on the way (at most L · R_max), and the policy maximises first the chance of
/// reaching a goal, the product of Eq. 1's T along the way (m(e) · p for a plan of probability
/// p, m(e) · h / (1 + t) for an edge without one), and between paths whose chances agree to
/// about 10⁻⁶ the rewards of Eq. 3. γ = 1 is exact on the acyclic MDP, and needed: with γ < 1 a
/// run that fails later is charged less than one that fails now.
///
/// Why: with the paper's R(s, a, Fail) = −10000, a vertex pair solved only by dark plans has
/// R⁰(p) · dim(a) down to −8400, so that a success can be worth less than Fail. The policy then
/// prefers the option most likely to fail, and Eq. 1's time term works backwards: the longer an
/// edge fails, the lower its T and the more it is proposed. A bright plan's reward collected
/// before a hopeless continuation has the same effect; so has the discount.
pub fn with_dominant_fail<G>(tmm: &Tmm<G>, params: &MdpParameters) -> MdpParameters {
    let longest = longest_task_path(tmm).max(1) as f64;
    let largest = largest_transition_reward(params, tmm.max_dimension());
    MdpParameters {
        fail_reward: params
            .fail_reward
            .min(-DOMINANCE * longest * largest.max(1.0)),
        gamma: 1.0,
        ..*params
    }
}

/// The most edges of any task path (the task graph is acyclic).
pub fn longest_task_path<G>(tmm: &Tmm<G>) -> usize {
    let graph = tmm.task_graph();
    let mut depth = vec![0usize; graph.vertex_count()];
    for &v in graph.topological_order() {
        for &w in graph.successors(v).unwrap_or_default() {
            depth[w.index()] = depth[w.index()].max(depth[v.index()] + 1);
        }
    }
    depth.into_iter().max().unwrap_or(0)
}

/// The largest |R| Eq. 3 can give a transition into a task vertex: |R⁰(p)| · dim(X) at p = 0 or
/// p = 1, or ξ · dim(X) without a plan.
pub fn largest_transition_reward(params: &MdpParameters, full_dim: usize) -> f64 {
    let r0 = reward_r0(0.0, params)
        .abs()
        .max(reward_r0(1.0, params).abs());
    r0.max(params.xi) * full_dim as f64
}

/// T(s, Space(e), s') of Eq. 1 for one edge, before normalisation, with `h` the chance Eq. 1
/// gives the edge while it has no plan (the paper's constant [`MdpParameters::h`], or the
/// edge's [`UntriedBounds`] entry).
pub fn edge_transition<G>(tmm: &Tmm<G>, edge: EdgeId, prior: f64, h: f64) -> f64 {
    let Some(e) = tmm.edge(edge) else { return 0.0 };
    let r = e.record();
    if r.solved {
        prior * r.best_probability.unwrap_or(0.0)
    } else if r.infeasible {
        0.0
    } else {
        prior * h / (1.0 + r.time_spent)
    }
}

/// Per task edge (by index), the most a plan for it can be worth: what the default selector
/// gives Eq. 1's `h` for an edge without a plan, instead of the paper's constant (decisions.md
/// D17). `None` wherever the constant is meant.
pub type UntriedBounds<'a> = Option<&'a [f64]>;

/// The `h` of Eq. 1 for the edges of task edge `t`.
fn untried_chance(untried: UntriedBounds<'_>, t: TaskEdgeId, params: &MdpParameters) -> f64 {
    untried.map_or(params.h, |u| u.get(t.index()).copied().unwrap_or(f64::NAN))
}

/// R(s, a, s') of Eq. 3 for a transition into a task vertex.
pub fn transition_reward<G>(
    tmm: &Tmm<G>,
    from: VertexId,
    to: VertexId,
    option_dim: usize,
    params: &MdpParameters,
) -> f64 {
    let solved = tmm.pair_solved(from, to);
    let best = tmm.pair_best_probability(from, to).unwrap_or(0.0);
    let r0 = if solved { reward_r0(best, params) } else { 0.0 };
    pair_reward(
        solved,
        best,
        r0,
        (option_dim as f64, tmm.max_dimension() as f64),
        params,
    )
}

/// Eq. 3 from the pair-level facts: R⁰(p) · d if the pair is solved (d = dim(X) − dim(a) if
/// p > P_C, else dim(a)), −ξ · dim(a) otherwise. `r0` is R⁰(best), computed once per pair.
fn pair_reward(
    solved: bool,
    best: f64,
    r0: f64,
    (dim, full_dim): (f64, f64),
    params: &MdpParameters,
) -> f64 {
    if solved {
        let d = if best > params.p_c {
            full_dim - dim
        } else {
            dim
        };
        r0 * d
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
pub(super) struct RowDraft {
    pub(super) vertex: usize,
    pub(super) option: Option<usize>,
    pub(super) outcomes: Vec<(usize, f64, f64)>,
    pub(super) enabled: bool,
}

/// What the parallel edges of one task edge out of a vertex tell Eq. 3: the pair-level `sol`
/// and best `p`, and R⁰(p) (the same for every option).
#[derive(Debug, Clone, Copy)]
pub(super) struct PairFacts {
    pub(super) task_edge: TaskEdgeId,
    pub(super) to: VertexId,
    pub(super) solved: bool,
    pub(super) best: f64,
    pub(super) r0: f64,
}

impl PairFacts {
    /// Whether Eq. 3 reads the same from both.
    pub(super) fn same_rewards(&self, other: &PairFacts) -> bool {
        self.solved == other.solved && self.best.to_bits() == other.best.to_bits()
    }
}

/// The pair facts of every task edge out of `v`, in out-edge order, into `pairs`.
pub(super) fn pair_facts<G>(
    tmm: &Tmm<G>,
    v: VertexId,
    params: &MdpParameters,
    pairs: &mut Vec<PairFacts>,
) {
    let graph = tmm.task_graph();
    pairs.clear();
    for &t in graph.out_edges(v).unwrap_or_default() {
        let to = graph.edge(t).expect("out-edges are edges").to;
        let (mut solved, mut best) = (false, 0.0f64);
        for o in 0..tmm.options().len() {
            let edge = tmm
                .edge_for(t, o)
                .expect("every task edge has every option");
            let r = tmm.edge(edge).expect("edge of the TMM").record();
            solved |= r.solved;
            best = best.max(r.best_probability.unwrap_or(0.0));
        }
        let r0 = if solved { reward_r0(best, params) } else { 0.0 };
        pairs.push(PairFacts {
            task_edge: t,
            to,
            solved,
            best,
            r0,
        });
    }
}

/// dim(a) per option and dim(X), as Eq. 3 uses them.
pub(super) fn dimensions<G>(tmm: &Tmm<G>) -> (Vec<f64>, f64) {
    let catalog = tmm.catalog();
    let dims = tmm
        .options()
        .iter()
        .map(|o| o.dim(catalog) as f64)
        .collect();
    (dims, tmm.max_dimension() as f64)
}

/// Eq. 1 and 3 for option `o` (of dimension `dim`, in a space of dimension `full_dim`) at the
/// vertex whose pairs are given: calls `outcome(k, T, R)` for the k-th out-edge, in out-edge
/// order, and returns the Fail mass Σ (1 − T). A missing prior or bound is NaN, which the MDP
/// refuses as a probability.
pub(super) fn option_outcomes<G>(
    tmm: &Tmm<G>,
    pairs: &[PairFacts],
    o: usize,
    (dim, full_dim): (f64, f64),
    (priors, untried): (&[f64], UntriedBounds<'_>),
    params: &MdpParameters,
    mut outcome: impl FnMut(usize, f64, f64),
) -> f64 {
    let prior = priors.get(o).copied().unwrap_or(f64::NAN);
    let mut fail_mass = 0.0;
    for (k, pair) in pairs.iter().enumerate() {
        let edge = tmm
            .edge_for(pair.task_edge, o)
            .expect("every task edge has every option");
        let h = untried_chance(untried, pair.task_edge, params);
        let probability = edge_transition(tmm, edge, prior, h);
        fail_mass += 1.0 - probability;
        let reward = pair_reward(pair.solved, pair.best, pair.r0, (dim, full_dim), params);
        outcome(k, probability, reward);
    }
    fail_mass
}

/// Computes every row of Eq. 1–3 into `rows` (buffers reused): per non-goal vertex one row per
/// option, then a dead-end row. The rows are the same every call; only numbers and `enabled`
/// change. An option whose every edge from the vertex is known infeasible is disabled: it could
/// only fail, and its certain −10000 would otherwise beat a risky real move. The dead end (Fail
/// with certainty) is enabled only when no option is.
pub(super) fn draft_rows<G>(
    tmm: &Tmm<G>,
    (priors, untried): (&[f64], UntriedBounds<'_>),
    params: &MdpParameters,
    rows: &mut Vec<RowDraft>,
) {
    let graph = tmm.task_graph();
    let fail = graph.vertex_count();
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
    let mut pairs = Vec::new();
    let (dims, full_dim) = dimensions(tmm);
    for v in graph.vertex_ids() {
        if graph.is_goal(v) {
            continue;
        }
        pair_facts(tmm, v, params, &mut pairs);
        let mut any = false;
        for o in 0..tmm.options().len() {
            let index = next_row(rows, v.index(), Some(o));
            let row = &mut rows[index];
            let dims = (dims[o], full_dim);
            let given = (priors, untried);
            let fail_mass = option_outcomes(tmm, &pairs, o, dims, given, params, |k, p, r| {
                row.outcomes.push((pairs[k].to.index(), p, r));
            });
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

pub(super) fn build_from_rows<G>(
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
    draft_rows(tmm, (priors, None), params, &mut rows);
    build_from_rows(tmm, &rows).map(|(model, _)| model)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::select::dijkstra::dijkstra_task_path;
    use crate::select::incremental::{Extraction, mdp_task_path};
    use crate::select::testing::{edge, motivating, paper, priors};
    use tmm_graph::DijkstraCosts;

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
        assert!((edge_transition(&tmm, direct_base, pri[base_o], p.h) - 0.45).abs() < 1e-12);
        let root = tmm.root();
        let r2 = tmm.task_graph().vertex("r2").unwrap();
        assert!((transition_reward(&tmm, root, r2, 3, &p) + 0.15).abs() < 1e-12);
        // After 3 units without a plan: T = 0.9·0.5/4.
        tmm.record_attempt(direct_base, 3.0).unwrap();
        assert!((edge_transition(&tmm, direct_base, pri[base_o], p.h) - 0.1125).abs() < 1e-12);
        // A plan of probability 0.1 on the arm-only edge makes the *pair* solved for every space.
        let direct_arm = edge(&tmm, "ROOT", "r2", "left_arm");
        tmm.record_plan(direct_arm, 0.1, 2.0).unwrap();
        let r0 = reward_r0(0.1, &p);
        // p ≤ P_C: d = dim(a).
        assert!((transition_reward(&tmm, root, r2, 3, &p) - r0 * 3.0).abs() < 1e-9);
        assert!((transition_reward(&tmm, root, r2, 17, &p) - r0 * 17.0).abs() < 1e-9);
        // The base edge itself is still unsolved: its T is unchanged.
        assert!((edge_transition(&tmm, direct_base, pri[base_o], p.h) - 0.1125).abs() < 1e-12);
        // p > P_C: d = dim(X) − dim(a).
        tmm.record_plan(direct_arm, 0.9, 2.0).unwrap();
        let r0 = reward_r0(0.9, &p);
        assert!((transition_reward(&tmm, root, r2, 3, &p) - r0 * 14.0).abs() < 1e-9);
        // An infeasible edge sends all its mass to Fail.
        let blocked = edge(&tmm, "ROOT", "r0", "right_arm");
        tmm.mark_infeasible(blocked).unwrap();
        assert_eq!(edge_transition(&tmm, blocked, 0.99, p.h), 0.0);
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
}
