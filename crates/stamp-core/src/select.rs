//! SelectPossibleTaskPath: Dijkstra (the earlier TMM work) or the MDP of Section III.
//!
//! The MDP is built from the TMM's records exactly as Eq. 1–3:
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
//! is no action there; a vertex left without actions gets a single one that leads to Fail. The MDP is acyclic, so `auto` solves it exactly by backward induction.
//!
//! The path is extracted with the paper's rule s_{i+1} = argmax_{s'} T(s_i, π(s_i), s') ·
//! R(s', π(s_i)) over the successors s' ≠ Fail with T > 0 ([`Extraction::Paper`]), or with the named variant
//! argmax T · (R + γ V(s')) ([`Extraction::Lookahead`]); ties go to the task edge declared first.

use crate::problem::MdpParameters;
use mdp::{ActionId, Mdp, MdpBuilder, Normalization, Outcome, SolveOptions, Solver, StateId};
use tmm_graph::{DijkstraCosts, EdgeId, Revision, TaskEdgeId, Tmm, VertexId};

/// How a path is read off the MDP's policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extraction {
    /// The paper's rule, argmax T·R.
    Paper,
    /// argmax T·(R + γV): the successor that is best in expectation, not only immediately.
    Lookahead,
    /// argmax T·(R + γV(s') − R_Fail): the successor that contributes most to the chosen
    /// action's advantage over failing, Q(s, a) − R_Fail = Σ_{s'} T·(R + γV(s') − R_Fail).
    /// With Fail dominant ([`with_dominant_fail`]) every term is ≥ 0, so among successors of equal promise the
    /// one more likely to be reached wins, and an edge that keeps failing loses its place as
    /// its T falls. The other two rules multiply T by a number that is usually negative and so
    /// prefer the edge that has failed longest.
    Contribution,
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
    let graph = tmm.task_graph();
    let mut depth = vec![0usize; graph.vertex_count()];
    for &v in graph.topological_order() {
        for &w in graph.successors(v).unwrap_or_default() {
            depth[w.index()] = depth[w.index()].max(depth[v.index()] + 1);
        }
    }
    let longest = depth.iter().copied().max().unwrap_or(0).max(1) as f64;
    let largest = largest_transition_reward(params, tmm.max_dimension());
    MdpParameters {
        fail_reward: params
            .fail_reward
            .min(-DOMINANCE * longest * largest.max(1.0)),
        gamma: 1.0,
        ..*params
    }
}

/// The largest |R| Eq. 3 can give a transition into a task vertex: |R⁰(p)| · dim(X) at p = 0 or
/// p = 1, or ξ · dim(X) without a plan.
pub fn largest_transition_reward(params: &MdpParameters, full_dim: usize) -> f64 {
    let r0 = reward_r0(0.0, params)
        .abs()
        .max(reward_r0(1.0, params).abs());
    r0.max(params.xi) * full_dim as f64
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
struct RowDraft {
    vertex: usize,
    option: Option<usize>,
    outcomes: Vec<(usize, f64, f64)>,
    enabled: bool,
}

/// What the parallel edges of one task edge out of a vertex tell Eq. 3: the pair-level `sol`
/// and best `p`, and R⁰(p) (the same for every option).
#[derive(Debug, Clone, Copy)]
struct PairFacts {
    task_edge: TaskEdgeId,
    to: VertexId,
    solved: bool,
    best: f64,
    r0: f64,
}

impl PairFacts {
    /// Whether Eq. 3 reads the same from both.
    fn same_rewards(&self, other: &PairFacts) -> bool {
        self.solved == other.solved && self.best.to_bits() == other.best.to_bits()
    }
}

/// The pair facts of every task edge out of `v`, in out-edge order, into `pairs`.
fn pair_facts<G>(tmm: &Tmm<G>, v: VertexId, params: &MdpParameters, pairs: &mut Vec<PairFacts>) {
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
fn dimensions<G>(tmm: &Tmm<G>) -> (Vec<f64>, f64) {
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
/// order, and returns the Fail mass Σ (1 − T). A missing prior is NaN, which the MDP refuses as
/// a probability.
fn option_outcomes<G>(
    tmm: &Tmm<G>,
    pairs: &[PairFacts],
    o: usize,
    (dim, full_dim): (f64, f64),
    priors: &[f64],
    params: &MdpParameters,
    mut outcome: impl FnMut(usize, f64, f64),
) -> f64 {
    let prior = priors.get(o).copied().unwrap_or(f64::NAN);
    let mut fail_mass = 0.0;
    for (k, pair) in pairs.iter().enumerate() {
        let edge = tmm
            .edge_for(pair.task_edge, o)
            .expect("every task edge has every option");
        let probability = edge_transition(tmm, edge, prior, params);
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
fn draft_rows<G>(tmm: &Tmm<G>, priors: &[f64], params: &MdpParameters, rows: &mut Vec<RowDraft>) {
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
            let fail_mass = option_outcomes(tmm, &pairs, o, dims, priors, params, |k, p, r| {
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
    /// The priors m(e) are not one per planning option.
    #[error("{found} priors m(e) given for {expected} planning options")]
    Priors {
        /// Number of planning options.
        expected: usize,
        /// Number of priors given.
        found: usize,
    },
}

/// A task edge out of a vertex as its MDP rows see it: the task edge and its target, in the
/// rows' column order (ascending target; Fail, the last state, comes after them).
#[derive(Debug, Clone, Copy)]
struct Column {
    task_edge: TaskEdgeId,
    to: VertexId,
}

/// The MDP kept for one TMM, with what maps its rows and columns back to the TMM and what it
/// was last brought up to date with.
#[derive(Debug)]
struct Kept {
    model: TmmMdp,
    /// Per row, in vertex order (options, then the dead end): its action.
    actions: Vec<ActionId>,
    /// Per vertex `v`: its first row; a goal has none (`first_row[v] == first_row[v + 1]`).
    first_row: Vec<usize>,
    /// Per vertex `v`: `columns[column_start[v]..column_start[v + 1]]` are its out-edges.
    column_start: Vec<usize>,
    columns: Vec<Column>,
    /// Per vertex, per out-edge in out-edge order (same ranges as `columns`): its column.
    column_of: Vec<usize>,
    /// Per vertex, per out-edge in out-edge order: the pair facts the rows were written with.
    pairs: Vec<PairFacts>,
    dims: Vec<f64>,
    full_dim: f64,
    revision: Revision,
    priors: Vec<f64>,
    params: MdpParameters,
}

impl Kept {
    fn new<G>(
        tmm: &Tmm<G>,
        rows: &[RowDraft],
        priors: &[f64],
        params: &MdpParameters,
    ) -> Result<Self, mdp::MdpError> {
        let (model, actions) = build_from_rows(tmm, rows)?;
        let graph = tmm.task_graph();
        let n = graph.vertex_count();
        let mut first_row = Vec::with_capacity(n + 1);
        let mut column_start = Vec::with_capacity(n + 1);
        let mut columns = Vec::new();
        let mut column_of = Vec::new();
        let mut pairs = Vec::new();
        let mut vertex_pairs = Vec::new();
        let mut next_row = 0;
        for v in graph.vertex_ids() {
            first_row.push(next_row);
            column_start.push(columns.len());
            let out = graph.out_edges(v).unwrap_or_default();
            let start = columns.len();
            columns.extend(out.iter().map(|&t| Column {
                task_edge: t,
                to: graph.edge(t).expect("out-edges are edges").to,
            }));
            // The MDP stores a row's outcomes by next state; a task edge's target is unique.
            columns[start..].sort_by_key(|c| c.to.index());
            column_of.extend(out.iter().map(|&t| {
                start
                    + columns[start..]
                        .iter()
                        .position(|c| c.task_edge == t)
                        .expect("every out-edge has a column")
            }));
            pair_facts(tmm, v, params, &mut vertex_pairs);
            pairs.extend_from_slice(&vertex_pairs);
            if !graph.is_goal(v) {
                next_row += tmm.options().len() + 1;
            }
        }
        first_row.push(next_row);
        column_start.push(columns.len());
        let (dims, full_dim) = dimensions(tmm);
        Ok(Self {
            model,
            actions,
            first_row,
            column_start,
            columns,
            column_of,
            pairs,
            dims,
            full_dim,
            revision: tmm.revision(),
            priors: priors.to_vec(),
            params: *params,
        })
    }

    /// Rewrites rows of non-goal vertex `v` from the TMM's records (Eq. 1–3, as
    /// [`draft_rows`]), in place: every option's row if `all` or if the pair facts changed (R
    /// reads them in every row), else only the rows marked in `buffers.row_dirty`.
    fn rewrite<G>(
        &mut self,
        tmm: &Tmm<G>,
        v: VertexId,
        all: bool,
        buffers: &mut Buffers,
    ) -> Result<(), mdp::MdpError> {
        let (start, end) = (
            self.column_start[v.index()],
            self.column_start[v.index() + 1],
        );
        let degree = end - start;
        pair_facts(tmm, v, &self.params, &mut buffers.pairs);
        let kept_pairs = &mut self.pairs[start..end];
        let all = all
            || !kept_pairs
                .iter()
                .zip(&buffers.pairs)
                .all(|(a, b)| a.same_rewards(b));
        kept_pairs.copy_from_slice(&buffers.pairs);
        buffers.probabilities.resize(degree + 1, 0.0);
        buffers.rewards.resize(degree + 1, 0.0);
        let first = self.first_row[v.index()];
        let options = tmm.options().len();
        let mut any = false;
        for o in 0..options {
            let action = self.actions[first + o];
            if !(all || buffers.row_dirty[first + o]) {
                any |= self.model.mdp.is_action_enabled(action);
                continue;
            }
            let (probabilities, rewards) = (&mut buffers.probabilities, &mut buffers.rewards);
            let column_of = &self.column_of[start..end];
            let mut enabled = false;
            let dims = (self.dims[o], self.full_dim);
            let fail_mass = option_outcomes(
                tmm,
                &buffers.pairs,
                o,
                dims,
                &self.priors,
                &self.params,
                |k, p, r| {
                    probabilities[column_of[k] - start] = p;
                    rewards[column_of[k] - start] = r;
                    enabled |= p > 0.0;
                },
            );
            probabilities[degree] = fail_mass;
            rewards[degree] = self.params.fail_reward;
            self.model.mdp.set_outcome_values(
                action,
                probabilities,
                rewards,
                Normalization::Normalize,
            )?;
            self.model.mdp.set_action_enabled(action, enabled)?;
            any |= enabled;
        }
        // The dead end's only outcome, Fail with certainty, never changes.
        self.model
            .mdp
            .set_action_enabled(self.actions[first + options], !any)
    }

    /// Brings the MDP up to date: the rows of the edges that changed since the last update (and
    /// every row of their source vertex if a pair's `sol` or `p` changed), or every row if the
    /// TMM cannot say which edges changed.
    fn update<G>(&mut self, tmm: &Tmm<G>, buffers: &mut Buffers) -> Result<(), mdp::MdpError> {
        let graph = tmm.task_graph();
        let mut dirty = std::mem::take(&mut buffers.dirty);
        dirty.clear();
        let changes = tmm.changes_since(self.revision);
        let all = changes.is_none();
        match changes {
            Some(edges) => {
                buffers.is_dirty.resize(graph.vertex_count(), false);
                buffers.row_dirty.resize(self.actions.len(), false);
                for &e in edges {
                    let edge = tmm.edge(e).expect("logged edges exist");
                    // A goal is terminal: its edges feed no row.
                    if graph.is_goal(edge.from()) {
                        continue;
                    }
                    let from = edge.from().index();
                    if !buffers.is_dirty[from] {
                        buffers.is_dirty[from] = true;
                        dirty.push(edge.from());
                    }
                    buffers.row_dirty[self.first_row[from] + edge.option_index()] = true;
                }
            }
            None => dirty.extend(graph.vertex_ids().filter(|&v| !graph.is_goal(v))),
        }
        let mut result = Ok(());
        for &v in &dirty {
            if result.is_ok() {
                result = self.rewrite(tmm, v, all, buffers);
            }
            if !all {
                buffers.is_dirty[v.index()] = false;
                let rows = self.first_row[v.index()]..self.first_row[v.index() + 1];
                buffers.row_dirty[rows].fill(false);
            }
        }
        buffers.dirty = dirty;
        result?;
        self.revision = tmm.revision();
        Ok(())
    }

    /// Reads the path off the policy (see the module documentation).
    fn extract<G>(
        &self,
        tmm: &Tmm<G>,
        solution: &mdp::MdpSolution,
        params: &MdpParameters,
        extraction: Extraction,
    ) -> Option<Vec<EdgeId>> {
        let model = &self.model;
        let mut path = Vec::with_capacity(8);
        let mut s = tmm.root();
        for _ in 0..tmm.vertex_count() {
            if tmm.is_goal(s) {
                return Some(path);
            }
            let state = model.mdp.state(s.index())?;
            let action = solution.action(state)?;
            let option = model.action_option[model.mdp.row_of(action)]?;
            let columns = &self.columns[self.column_start[s.index()]..];
            // (score, task edge, next vertex); ties go to the task edge declared first.
            let mut best: Option<(f64, TaskEdgeId, VertexId)> = None;
            for (column, outcome) in columns.iter().zip(model.mdp.outcomes(action)) {
                // Only possible successors: an edge found infeasible has T = 0 and is no
                // transition (with negative rewards its T·R = 0 would otherwise beat every real
                // successor). Fail, the last column, has no entry in `columns`.
                if outcome.to == model.fail || outcome.probability <= 0.0 {
                    continue;
                }
                let future = outcome.reward + params.gamma * solution.value(outcome.to);
                let score = match extraction {
                    Extraction::Paper => outcome.probability * outcome.reward,
                    Extraction::Lookahead => outcome.probability * future,
                    Extraction::Contribution => outcome.probability * (future - params.fail_reward),
                };
                if best.is_none_or(|(b, t, _)| {
                    score > b || (score == b && column.task_edge.index() < t.index())
                }) {
                    best = Some((score, column.task_edge, column.to));
                }
            }
            let (_, task_edge, next) = best?;
            path.push(tmm.edge_for(task_edge, option)?);
            s = next;
        }
        tmm.is_goal(s).then_some(path)
    }
}

/// Buffers reused from call to call.
#[derive(Debug, Default)]
struct Buffers {
    rows: Vec<RowDraft>,
    pairs: Vec<PairFacts>,
    probabilities: Vec<f64>,
    rewards: Vec<f64>,
    dirty: Vec<VertexId>,
    is_dirty: Vec<bool>,
    /// Per row: whether one of its edges changed.
    row_dirty: Vec<bool>,
}

/// SelectPossibleTaskPath with the MDP, keeping the MDP between calls of one run.
///
/// Algorithm 1 changes the records of one edge per iteration, and the MDP's rows (one per
/// vertex and option) never change, only their numbers and which options are available. The
/// first call builds the MDP; later ones ask the TMM which edges changed
/// ([`Tmm::changes_since`]), rewrite in place only the rows of those edges' source vertices
/// ([`mdp::Mdp::set_outcome_values`]: an edge's record feeds its own row's T and, through the
/// pair-level `sol` and `p`, R in every option's row of that vertex), and re-solve only the
/// states those rows affect ([`mdp::SolverWorkspace::resolve`]). A different TMM, other priors or other
/// parameters rebuild it. Results are bit for bit those of a fresh [`build_mdp`] every time.
#[derive(Debug, Default)]
pub struct MdpSelector {
    cached: Option<Kept>,
    workspace: mdp::SolverWorkspace,
    buffers: Buffers,
}

impl MdpSelector {
    /// A selector with nothing cached.
    pub fn new() -> Self {
        Self::default()
    }

    /// The MDP of the last call, if any.
    pub fn model(&self) -> Option<&TmmMdp> {
        self.cached.as_ref().map(|kept| &kept.model)
    }

    /// The solution of the MDP of the last call (empty before the first).
    pub fn solution(&self) -> &mdp::MdpSolution {
        self.workspace.solution()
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
        if priors.len() != tmm.options().len() {
            return Err(SelectError::Priors {
                expected: tmm.options().len(),
                found: priors.len(),
            });
        }
        // Revisions name their TMM instance, so another TMM (or a clone) is never taken for ours.
        let reusable = self.cached.as_ref().is_some_and(|kept| {
            kept.revision.is_of(tmm) && kept.priors == priors && kept.params == *params
        });
        if reusable {
            let kept = self.cached.as_mut().expect("checked above");
            if let Err(err) = kept.update(tmm, &mut self.buffers) {
                // Half-updated rows must not be taken for up to date.
                self.cached = None;
                return Err(err.into());
            }
        } else {
            self.cached = None;
            draft_rows(tmm, priors, params, &mut self.buffers.rows);
            self.cached = Some(Kept::new(tmm, &self.buffers.rows, priors, params)?);
        }
        let kept = self.cached.as_ref().expect("built above");
        let options = SolveOptions {
            gamma: params.gamma,
            epsilon: params.epsilon,
            max_iterations: 100_000,
            solver: Solver::Auto,
        };
        let solution = self.workspace.resolve(&kept.model.mdp, &options)?;
        Ok(kept.extract(tmm, solution, params, extraction))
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

/// SelectPossibleTaskPath with Dijkstra over the documented edge costs.
pub fn dijkstra_task_path<G>(tmm: &Tmm<G>, costs: &DijkstraCosts) -> Option<Vec<EdgeId>> {
    tmm_graph::dijkstra_task_path(tmm, costs).map(|p| p.edges().to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use tmm_graph::TaskGraph;
    use tmm_graph::testing::pr2_catalog;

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
        Tmm::with_all_options(b.build().unwrap(), pr2_catalog()).unwrap()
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

    /// The kept MDP and its solution equal a fresh build and solve, bit for bit.
    fn assert_same_as_fresh(selector: &MdpSelector, tmm: &Tmm<()>, pri: &[f64], p: &MdpParameters) {
        let kept = &selector.model().unwrap().mdp;
        let new = build_mdp(tmm, pri, p).unwrap().mdp;
        assert_eq!(kept.enabled_rows(), new.enabled_rows());
        assert_eq!(kept.expected_rewards(), new.expected_rewards());
        assert_eq!(
            kept.transition_matrix().val(),
            new.transition_matrix().val()
        );
        assert_eq!(kept.reward_matrix().val(), new.reward_matrix().val());
        let options = SolveOptions {
            gamma: p.gamma,
            epsilon: p.epsilon,
            max_iterations: 100_000,
            solver: Solver::Auto,
        };
        let fresh = mdp::solve(&new, &options).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&selector.solution().values), bits(&fresh.values));
        assert_eq!(selector.solution().policy, fresh.policy);
    }

    /// A layered task graph: a chain v0 → … → v(n−1) plus the given forward edges.
    fn layered(vertices: usize, extra: &[(usize, usize)]) -> Tmm<()> {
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

    /// One step of a random run: an edge (modulo the edge count) and what happens to it.
    #[derive(Debug, Clone)]
    enum Change {
        Attempt(usize, f64),
        Plan(usize, f64, f64),
        Infeasible(usize),
        /// Proposes a path after the changes so far.
        Select,
        /// Starts over (every record cleared).
        Reset,
        /// Continues on a clone of the TMM.
        Clone,
    }

    fn change() -> impl Strategy<Value = Change> {
        prop_oneof![
            6 => (0usize..1000, 0.0f64..3.0).prop_map(|(e, t)| Change::Attempt(e, t)),
            3 => (0usize..1000, 0.0f64..=1.0, 0.0f64..20.0).prop_map(|(e, p, l)| Change::Plan(e, p, l)),
            2 => (0usize..1000).prop_map(Change::Infeasible),
            6 => Just(Change::Select),
            1 => Just(Change::Reset),
            1 => Just(Change::Clone),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

        /// Through any sequence of record changes, with proposals in between, the kept MDP, its
        /// solution and the proposed paths equal those of a fresh build.
        #[test]
        fn the_kept_mdp_equals_a_fresh_build_through_random_record_changes(
            vertices in 3usize..9,
            extra in prop::collection::vec((0usize..8, 0usize..4), 0..8),
            changes in prop::collection::vec(change(), 1..60),
        ) {
            let mut tmm = layered(vertices, &extra);
            let pri = priors(&tmm);
            let p = paper();
            let mut selector = MdpSelector::new();
            let edges = tmm.edge_count();
            for (step, change) in changes.into_iter().chain([Change::Select]).enumerate() {
                match change {
                    Change::Attempt(e, t) => tmm.record_attempt(tmm.edge_ids().nth(e % edges).unwrap(), t).unwrap(),
                    Change::Plan(e, pr, l) => tmm.record_plan(tmm.edge_ids().nth(e % edges).unwrap(), pr, l).unwrap(),
                    Change::Infeasible(e) => tmm.mark_infeasible(tmm.edge_ids().nth(e % edges).unwrap()).unwrap(),
                    Change::Reset => tmm.reset_records(),
                    Change::Clone => tmm = tmm.clone(),
                    Change::Select => {
                        for extraction in [Extraction::Paper, Extraction::Lookahead] {
                            let kept = selector.select(&tmm, &pri, &p, extraction).unwrap();
                            let fresh = mdp_task_path(&tmm, &pri, &p, extraction).unwrap();
                            prop_assert_eq!(kept, fresh, "step {}", step);
                            assert_same_as_fresh(&selector, &tmm, &pri, &p);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn other_tmms_priors_and_parameters_rebuild_the_kept_mdp() {
        let mut selector = MdpSelector::new();
        let mut p = paper();
        let mut a = motivating();
        let b = layered(6, &[(0, 1), (2, 0)]);
        let (pri_a, pri_b) = (priors(&a), priors(&b));
        for round in 0..3 {
            a.record_attempt(a.edge_ids().nth(round).unwrap(), 1.0)
                .unwrap();
            for (tmm, pri) in [(&a, &pri_a), (&b, &pri_b)] {
                let kept = selector.select(tmm, pri, &p, Extraction::Paper).unwrap();
                assert_eq!(
                    kept,
                    mdp_task_path(tmm, pri, &p, Extraction::Paper).unwrap()
                );
                assert_same_as_fresh(&selector, tmm, pri, &p);
            }
            p.h *= 0.5;
        }
        let mut other = pri_a.clone();
        other[0] = 0.5;
        selector.select(&a, &other, &p, Extraction::Paper).unwrap();
        assert_same_as_fresh(&selector, &a, &other, &p);
        assert!(matches!(
            selector.select(&a, &other[..3], &p, Extraction::Paper),
            Err(SelectError::Priors {
                expected: 7,
                found: 3
            })
        ));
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

    /// The MDP constants with Fail dominant.
    fn dominant_params(tmm: &Tmm<()>) -> MdpParameters {
        with_dominant_fail(tmm, &paper())
    }

    /// What planning an edge will show, for a simulated Algorithm 1.
    #[derive(Debug, Clone, Copy)]
    enum Oracle {
        /// Never a plan.
        Impossible,
        /// Infeasible at once (a held group violates the target).
        Infeasible,
        /// A plan of this probability after this many failed slices.
        Solvable(u32, f64),
    }

    fn oracle() -> impl Strategy<Value = Oracle> {
        prop_oneof![
            3 => Just(Oracle::Impossible),
            1 => Just(Oracle::Infeasible),
            4 => (0u32..6, 0.05f64..=1.0).prop_map(|(k, p)| Oracle::Solvable(k, p)),
        ]
    }

    /// Which selector a simulated run uses, as the planner runs them.
    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Sim {
        Dijkstra,
        /// The paper's MDP and extraction.
        Paper,
        /// Fail dominant, path by contribution.
        Dominant,
        /// The paper's until `STALL_PROPOSALS` proposals in a row found no plan (here every
        /// proposal plans one slice), then Fail dominant until one does (the planner's `mdp`).
        Guarded,
    }

    /// Algorithm 1 on records alone, with chain records' progress-first walk: propose, plan the
    /// first edge whose pair has no plan (or, if every pair has one, the first edge without a
    /// plan) for one slice of 0.5 as `oracles` say. The slices until a proposed path has a plan
    /// on every edge, `limit` if only a chain with other options' plans reached a goal (the
    /// fallback), or `None`.
    fn simulate(tmm: &mut Tmm<()>, oracles: &[Oracle], sim: Sim, limit: usize) -> Option<usize> {
        let pri = priors(tmm);
        let (mut paper_mdp, mut dominant_mdp) = (MdpSelector::new(), MdpSelector::new());
        let dominant = dominant_params(tmm);
        let (mut fallback, mut without_plan) = (false, 0);
        for slice in 0..limit {
            let guarded = without_plan >= crate::planner::STALL_PROPOSALS;
            let path = match sim {
                Sim::Dijkstra => Ok(dijkstra_task_path(tmm, &DijkstraCosts::default())),
                Sim::Dominant => {
                    dominant_mdp.select(tmm, &pri, &dominant, Extraction::Contribution)
                }
                Sim::Guarded if guarded => {
                    dominant_mdp.select(tmm, &pri, &dominant, Extraction::Contribution)
                }
                Sim::Paper | Sim::Guarded => {
                    paper_mdp.select(tmm, &pri, &paper(), Extraction::Paper)
                }
            }
            .unwrap()?;
            let open = |e: &EdgeId| !tmm.edge(*e).unwrap().record().solved;
            let crossed = |e: &EdgeId| {
                let (from, to) = tmm.endpoints(*e).unwrap();
                tmm.pair_solved(from, to)
            };
            let gap = match path.iter().find(|e| open(e) && !crossed(e)) {
                Some(&gap) => gap,
                None => match path.iter().find(|e| open(e)) {
                    Some(&exploring) => {
                        fallback = true;
                        exploring
                    }
                    None => return Some(slice),
                },
            };
            let record = *tmm.edge(gap).unwrap().record();
            without_plan += 1;
            match oracles[gap.index() % oracles.len()] {
                Oracle::Infeasible => tmm.mark_infeasible(gap).unwrap(),
                Oracle::Solvable(k, p) if record.attempts >= k => {
                    tmm.record_attempt(gap, 0.5).unwrap();
                    tmm.record_plan(gap, p, 1.0).unwrap();
                    without_plan = 0;
                }
                _ => tmm.record_attempt(gap, 0.5).unwrap(),
            }
        }
        fallback.then_some(limit)
    }

    /// The shape of `tuck-a`: a pair whose only plan is dark makes every option's success on it
    /// worth R⁰(p)·dim(a) ≈ −480·dim(a), less than the paper's Fail after a discounted future.
    fn dark_pair_tmm() -> (Tmm<()>, EdgeId) {
        let mut tmm = layered(5, &[]);
        let dark = edge(&tmm, "v1", "v2", "base+left_arm+right_arm");
        tmm.record_plan(edge(&tmm, "v0", "v1", "base"), 1.0, 5.0)
            .unwrap();
        tmm.record_plan(dark, 0.16, 5.0).unwrap();
        let failing = edge(&tmm, "v1", "v2", "base+left_arm");
        (tmm, failing)
    }

    #[test]
    fn with_the_papers_fail_reward_a_success_can_be_worth_less_than_failing() {
        let (tmm, _) = dark_pair_tmm();
        let pri = priors(&tmm);
        for (params, worse_than_fail) in [(paper(), true), (dominant_params(&tmm), false)] {
            let model = build_mdp(&tmm, &pri, &params).unwrap();
            let options = SolveOptions {
                gamma: params.gamma,
                ..SolveOptions::default()
            };
            let solution = mdp::solve(&model.mdp, &options).unwrap();
            let v1 = model.mdp.state_id("v1").unwrap();
            let v2 = model.mdp.state_id("v2").unwrap();
            let action = model.mdp.action_id(v1, "base+left_arm").unwrap();
            let success = model.mdp.outcomes(action).find(|o| o.to == v2).unwrap();
            let worth = success.reward + params.gamma * solution.value(v2);
            assert_eq!(worth < params.fail_reward, worse_than_fail, "{worth}");
        }
    }

    #[test]
    fn on_a_chain_of_dark_pairs_the_papers_mdp_accepts_no_proposal() {
        // A chain of five vertices where one option per pair is solvable, and only dark (0.05):
        // the paper's MDP settles on options that never plan, since failing is worth more
        // than a dark success, and never accepts a proposal; Dijkstra does.
        use Oracle::*;
        let oracles = [
            Impossible,
            Impossible,
            Impossible,
            Solvable(0, 0.05),
            Impossible,
        ];
        let tmm = layered(5, &[]);
        let run = |sim| simulate(&mut tmm.clone(), &oracles, sim, 400);
        let accepted = |slices: Option<usize>| slices.is_some_and(|n| n < 400);
        assert!(accepted(run(Sim::Dijkstra)));
        // Every option but one per pair is impossible and that one dark, so the MDPs explore
        // long; the chain of dark plans is there by the end all the same.
        assert!(run(Sim::Guarded).is_some());
        assert!(run(Sim::Dominant).is_some());
        // Only the fallback: a chain of other options' plans, no proposal accepted.
        assert_eq!(run(Sim::Paper), Some(400));
    }

    #[test]
    fn with_dominant_fail_changes_only_the_fail_reward_and_gamma() {
        let p = paper();
        let tmm = layered(5, &[(0, 1)]);
        let dominant = with_dominant_fail(&tmm, &p);
        // Four edges on the longest task path; R⁰(0) · 17 is the largest |R|.
        let largest = reward_r0(0.0, &p).abs() * 17.0;
        assert!((largest_transition_reward(&p, 17) - largest).abs() < 1e-9);
        assert!((dominant.fail_reward + 1e6 * 4.0 * largest).abs() < 1e-3);
        // Any failing run (at most 4 · largest collected) is below any successful one.
        assert!(dominant.fail_reward + 4.0 * largest < -4.0 * largest);
        assert_eq!(dominant.gamma, 1.0);
        let restored = MdpParameters {
            fail_reward: p.fail_reward,
            gamma: p.gamma,
            ..dominant
        };
        assert_eq!(restored, p);
        // A fail reward already lower is kept.
        let deep = MdpParameters {
            fail_reward: -1e15,
            ..p
        };
        assert_eq!(with_dominant_fail(&tmm, &deep).fail_reward, -1e15);
    }

    proptest! {
        // A fixed seed: the same cases on every run.
        #![proptest_config(ProptestConfig {
            cases: 256,
            rng_seed: proptest::test_runner::RngSeed::Fixed(12),
            ..ProptestConfig::default()
        })]

        /// Algorithm 1 with the default MDP selector (and with Fail dominant throughout)
        /// completes whenever it does with Dijkstra,
        /// on random layered task graphs with edges that are impossible, infeasible, or solvable
        /// after a few slices.
        #[test]
        fn the_default_mdp_completes_whenever_dijkstra_does(
            vertices in 3usize..8,
            extra in prop::collection::vec((0usize..8, 0usize..4), 0..6),
            oracles in prop::collection::vec(oracle(), 1..64),
        ) {
            const LIMIT: usize = 400;
            let tmm = layered(vertices, &extra);
            let dijkstra = simulate(&mut tmm.clone(), &oracles, Sim::Dijkstra, LIMIT);
            if dijkstra.is_some_and(|n| n < LIMIT) {
                for sim in [Sim::Dominant, Sim::Guarded] {
                    let mdp = simulate(&mut tmm.clone(), &oracles, sim, LIMIT);
                    prop_assert!(
                        mdp.is_some_and(|n| n < LIMIT),
                        "Dijkstra in {dijkstra:?} slices, {sim:?} not in {LIMIT}"
                    );
                }
            }
        }
    }
}
