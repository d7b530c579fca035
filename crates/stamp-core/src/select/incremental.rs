//! The MDP selectors' engine: the MDP of a TMM kept between calls of one run and updated in
//! place, and the rules that read a task path off its policy.
//!
//! The path is extracted with the paper's rule s_{i+1} = argmax_{s'} T(s_i, π(s_i), s') ·
//! R(s', π(s_i)) over the successors s' ≠ Fail with T > 0 ([`Extraction::Paper`]), or with the
//! named variant argmax T · (R + γ V(s')) ([`Extraction::Lookahead`]), or by each successor's
//! contribution ([`Extraction::Contribution`]); ties go to the task edge declared first. Those
//! read the successor within the policy's option; [`Extraction::BestEdge`] reads the edge with
//! the largest contribution over every enabled option.

use super::SelectError;
use super::model::{
    MdpParameters, PairFacts, RowDraft, TmmMdp, UntriedBounds, build_from_rows, dimensions,
    draft_rows, option_outcomes, pair_facts,
};
use crate::runlog::{SelectorView, VertexValue};
use mdp::{ActionId, Normalization, SolveOptions, Solver};
use std::time::{Duration, Instant};
use tmm_graph::{EdgeId, Revision, TaskEdgeId, Tmm, VertexId};

/// The options every MDP selector solves with: its γ and ε, and an iteration cap no TMM of
/// the experiments comes near.
fn solve_options(params: &MdpParameters, solver: Solver) -> SolveOptions {
    SolveOptions {
        gamma: params.gamma,
        epsilon: params.epsilon,
        max_iterations: 100_000,
        solver,
    }
}

/// How a path is read off the MDP's policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extraction {
    /// The paper's rule, argmax T·R.
    Paper,
    /// argmax T·(R + γV): the successor that is best in expectation, not only immediately.
    Lookahead,
    /// argmax T·(R + γV(s') − R_Fail): the successor that contributes most to the chosen
    /// action's advantage over failing, Q(s, a) − R_Fail = Σ_{s'} T·(R + γV(s') − R_Fail).
    /// With Fail dominant ([`with_dominant_fail`](super::model::with_dominant_fail)) every term is ≥ 0, so among successors of equal promise the
    /// one more likely to be reached wins, and an edge that keeps failing loses its place as
    /// its T falls. The other two rules multiply T by a number that is usually negative and so
    /// prefer the edge that has failed longest.
    Contribution,
    /// The same contribution, maximised over every enabled option's row rather than within the
    /// policy's: the edge (task edge and option) whose T·(R + γV(s') − R_Fail) is largest, ties
    /// to the task edge, then the option, declared first. The policy's option maximises Q, a
    /// sum over all of its successors, so an option with several fair out-edges beats one with
    /// a single bright edge; a task path takes one edge a step, and an option's other
    /// successors are not on it (decisions.md D22).
    BestEdge,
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
#[derive(Debug, Clone)]
struct CachedMdp {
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
    untried: Option<Vec<f64>>,
    params: MdpParameters,
}

impl CachedMdp {
    fn new<G>(
        tmm: &Tmm<G>,
        rows: &[RowDraft],
        (priors, untried): (&[f64], UntriedBounds<'_>),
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
            untried: untried.map(<[f64]>::to_vec),
            params: *params,
        })
    }

    /// Rewrites rows of non-goal vertex `v` from the TMM's records (Eq. 1–3, as
    /// [`draft_rows`]), in place: every option's row if `all` or if the pair facts changed (R
    /// reads them in every row), else only the rows marked in `scratch.row_dirty`.
    fn rewrite<G>(
        &mut self,
        tmm: &Tmm<G>,
        v: VertexId,
        all: bool,
        scratch: &mut RowScratch,
    ) -> Result<(), mdp::MdpError> {
        let (start, end) = (
            self.column_start[v.index()],
            self.column_start[v.index() + 1],
        );
        let degree = end - start;
        pair_facts(tmm, v, &self.params, &mut scratch.pairs);
        let kept_pairs = &mut self.pairs[start..end];
        let all = all
            || !kept_pairs
                .iter()
                .zip(&scratch.pairs)
                .all(|(a, b)| a.same_rewards(b));
        kept_pairs.copy_from_slice(&scratch.pairs);
        scratch.probabilities.resize(degree + 1, 0.0);
        scratch.rewards.resize(degree + 1, 0.0);
        let first = self.first_row[v.index()];
        let options = tmm.options().len();
        let mut any = false;
        for o in 0..options {
            let action = self.actions[first + o];
            if !(all || scratch.row_dirty[first + o]) {
                any |= self.model.mdp.is_action_enabled(action);
                continue;
            }
            let (probabilities, rewards) = (&mut scratch.probabilities, &mut scratch.rewards);
            let column_of = &self.column_of[start..end];
            let mut enabled = false;
            let dims = (self.dims[o], self.full_dim);
            let fail_mass = option_outcomes(
                tmm,
                &scratch.pairs,
                o,
                dims,
                (&self.priors, self.untried.as_deref()),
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
    fn update<G>(&mut self, tmm: &Tmm<G>, scratch: &mut RowScratch) -> Result<(), mdp::MdpError> {
        let graph = tmm.task_graph();
        let mut dirty = std::mem::take(&mut scratch.dirty);
        dirty.clear();
        let changes = tmm.changes_since(self.revision);
        let all = changes.is_none();
        match changes {
            Some(edges) => {
                scratch.is_dirty.resize(graph.vertex_count(), false);
                scratch.row_dirty.resize(self.actions.len(), false);
                for &e in edges {
                    let edge = tmm.edge(e).expect("logged edges exist");
                    // A goal is terminal: its edges feed no row.
                    if graph.is_goal(edge.from()) {
                        continue;
                    }
                    let from = edge.from().index();
                    if !scratch.is_dirty[from] {
                        scratch.is_dirty[from] = true;
                        dirty.push(edge.from());
                    }
                    scratch.row_dirty[self.first_row[from] + edge.option_index()] = true;
                }
            }
            None => dirty.extend(graph.vertex_ids().filter(|&v| !graph.is_goal(v))),
        }
        let mut result = Ok(());
        for &v in &dirty {
            if result.is_ok() {
                result = self.rewrite(tmm, v, all, scratch);
            }
            if !all {
                scratch.is_dirty[v.index()] = false;
                let rows = self.first_row[v.index()]..self.first_row[v.index() + 1];
                scratch.row_dirty[rows].fill(false);
            }
        }
        scratch.dirty = dirty;
        result?;
        self.revision = tmm.revision();
        Ok(())
    }

    /// The same rows under other constants: every row rewritten from the TMM's current records
    /// with `params` (the dead ends too, whose Fail reward is a constant), which is what a fresh
    /// build with them gives, bit for bit, at the cost of the rewrites alone.
    fn reparameterise<G>(
        &mut self,
        tmm: &Tmm<G>,
        params: &MdpParameters,
        scratch: &mut RowScratch,
    ) -> Result<(), mdp::MdpError> {
        self.params = *params;
        let options = tmm.options().len();
        for v in tmm.task_graph().vertex_ids() {
            if tmm.is_goal(v) {
                continue;
            }
            self.rewrite(tmm, v, true, scratch)?;
            let dead_end = self.actions[self.first_row[v.index()] + options];
            let fail = [params.fail_reward];
            let certain = Normalization::Normalize;
            self.model
                .mdp
                .set_outcome_values(dead_end, &[1.0], &fail, certain)?;
        }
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
            // A policy that leads into a dead end proposes nothing, whatever the rule.
            let action = solution.action(state)?;
            let option = model.action_option[model.mdp.row_of(action)]?;
            let columns = &self.columns[self.column_start[s.index()]..];
            let (task_edge, option, next) = if extraction == Extraction::BestEdge {
                self.best_edge(s, columns, solution, params)?
            } else {
                let (_, task_edge, next) =
                    best_successor(model, columns, action, solution, params, extraction)?;
                (task_edge, option, next)
            };
            path.push(tmm.edge_for(task_edge, option)?);
            s = next;
        }
        tmm.is_goal(s).then_some(path)
    }

    /// [`Extraction::BestEdge`] at vertex `v`: the task edge, option and next vertex of the
    /// enabled row's successor with the largest contribution; ties to the task edge, then the
    /// option, declared first.
    fn best_edge(
        &self,
        v: VertexId,
        columns: &[Column],
        solution: &mdp::MdpSolution,
        params: &MdpParameters,
    ) -> Option<(TaskEdgeId, usize, VertexId)> {
        let model = &self.model;
        let enabled = model.mdp.enabled_rows();
        // A vertex's rows are its options in order, then the dead end, which has no edge.
        let first = self.first_row[v.index()];
        let options = self.first_row[v.index() + 1] - first - 1;
        // (score, task edge, option, next vertex). Each row's best already has the row's
        // first task edge among its ties, so comparing the rows' bests is the argmax.
        let mut best: Option<(f64, TaskEdgeId, usize, VertexId)> = None;
        for (option, &action) in self.actions[first..first + options].iter().enumerate() {
            if !enabled[model.mdp.row_of(action)] {
                continue;
            }
            let extraction = Extraction::Contribution;
            let Some((score, task_edge, next)) =
                best_successor(model, columns, action, solution, params, extraction)
            else {
                continue;
            };
            let key = (task_edge.index(), option);
            if best.is_none_or(|(b, t, o, _)| score > b || (score == b && key < (t.index(), o))) {
                best = Some((score, task_edge, option, next));
            }
        }
        best.map(|(_, task_edge, option, next)| (task_edge, option, next))
    }
}

/// The successor of `action`'s row that the rule picks: its score, task edge and next vertex.
fn best_successor(
    model: &TmmMdp,
    columns: &[Column],
    action: ActionId,
    solution: &mdp::MdpSolution,
    params: &MdpParameters,
    extraction: Extraction,
) -> Option<(f64, TaskEdgeId, VertexId)> {
    // (score, task edge, next vertex); ties go to the task edge declared first.
    let mut best: Option<(f64, TaskEdgeId, VertexId)> = None;
    for (column, outcome) in columns.iter().zip(model.mdp.outcomes(action)) {
        // Only possible successors: an edge found infeasible has T = 0 and is no transition
        // (with negative rewards its T·R = 0 would otherwise beat every real successor). Fail,
        // the last column, has no entry in `columns`.
        if outcome.to == model.fail || outcome.probability <= 0.0 {
            continue;
        }
        let future = outcome.reward + params.gamma * solution.value(outcome.to);
        let score = match extraction {
            Extraction::Paper => outcome.probability * outcome.reward,
            Extraction::Lookahead => outcome.probability * future,
            Extraction::Contribution | Extraction::BestEdge => {
                outcome.probability * (future - params.fail_reward)
            }
        };
        if best.is_none_or(|(b, t, _)| {
            score > b || (score == b && column.task_edge.index() < t.index())
        }) {
            best = Some((score, column.task_edge, column.to));
        }
    }
    best
}

/// Scratch space for rewriting rows, reused from call to call so that an update allocates nothing.
#[derive(Debug, Default)]
struct RowScratch {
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
/// parameters rebuild it. Results are bit for bit those of a fresh [`build_mdp`](super::model::build_mdp) every time.
#[derive(Debug, Default)]
pub struct MdpSelector {
    cached: Option<CachedMdp>,
    workspace: mdp::SolverWorkspace,
    scratch: RowScratch,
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

    /// Takes `other`'s kept MDP of `tmm`, rewritten under `params`, instead of building one at the
    /// next call: the rows, columns and pair maps of one TMM are the same under any constants.
    /// Nothing happens if this selector keeps an MDP already or `other` keeps none of `tmm` with
    /// these priors and bounds; the next call then builds as usual.
    fn seed_from<G>(
        &mut self,
        other: &MdpSelector,
        tmm: &Tmm<G>,
        (priors, untried): (&[f64], UntriedBounds<'_>),
        params: &MdpParameters,
    ) -> Result<(), SelectError> {
        let Some(source) = other.cached.as_ref().filter(|kept| {
            self.cached.is_none()
                && kept.revision.is_of(tmm)
                && kept.priors == priors
                && kept.untried.as_deref() == untried
        }) else {
            return Ok(());
        };
        let mut kept = source.clone();
        kept.reparameterise(tmm, params, &mut self.scratch)?;
        self.cached = Some(kept);
        Ok(())
    }

    /// Per task vertex, in declaration order, V(s) and the option the policy chooses there, as
    /// of the last call (`None` before the first).
    pub fn vertex_values<G>(&self, tmm: &Tmm<G>) -> Option<Vec<VertexValue>> {
        let model = self.model()?;
        let solution = self.solution();
        let graph = tmm.task_graph();
        graph
            .vertex_ids()
            .map(|v| {
                let state = model.mdp.state(v.index())?;
                let action = solution
                    .action(state)
                    .and_then(|a| model.action_option[model.mdp.row_of(a)])
                    .map(|o| tmm.options()[o].name(tmm.catalog()));
                Some(VertexValue {
                    vertex: graph.name(v).unwrap_or_default().to_string(),
                    value: solution.values.get(state.index()).copied()?,
                    action,
                })
            })
            .collect()
    }

    /// The TMM edges of the extracted path, root to goal, or `None` when the policy leads into a
    /// dead end.
    pub fn select<G>(
        &mut self,
        tmm: &Tmm<G>,
        given: (&[f64], UntriedBounds<'_>),
        params: &MdpParameters,
        extraction: Extraction,
    ) -> Result<Option<Vec<EdgeId>>, SelectError> {
        self.select_given(tmm, given, params, extraction, Given::Compare)
    }

    /// [`MdpSelector::select`]; with [`Given::Kept`] the caller vouches that the priors and
    /// bounds are those the kept MDP was built for, if one is kept, and they are not compared.
    fn select_given<G>(
        &mut self,
        tmm: &Tmm<G>,
        (priors, untried): (&[f64], UntriedBounds<'_>),
        params: &MdpParameters,
        extraction: Extraction,
        given: Given,
    ) -> Result<Option<Vec<EdgeId>>, SelectError> {
        if priors.len() != tmm.options().len() {
            return Err(SelectError::Priors {
                expected: tmm.options().len(),
                found: priors.len(),
            });
        }
        // Revisions name their TMM instance, so another TMM (or a clone) is never taken for ours.
        let reusable = self.cached.as_ref().is_some_and(|kept| {
            kept.revision.is_of(tmm)
                && kept.params == *params
                && (given == Given::Kept
                    || (kept.priors == priors && kept.untried.as_deref() == untried))
        });
        if reusable {
            let kept = self.cached.as_mut().expect("checked above");
            if let Err(err) = kept.update(tmm, &mut self.scratch) {
                // Half-updated rows must not be taken for up to date.
                self.cached = None;
                return Err(err.into());
            }
        } else {
            self.cached = None;
            let given = (priors, untried);
            draft_rows(tmm, given, params, &mut self.scratch.rows);
            self.cached = Some(CachedMdp::new(tmm, &self.scratch.rows, given, params)?);
        }
        let kept = self.cached.as_ref().expect("built above");
        let options = solve_options(params, Solver::Auto);
        let solution = self.workspace.resolve(&kept.model.mdp, &options)?;
        Ok(kept.extract(tmm, solution, params, extraction))
    }
}

/// Whether [`MdpSelector`] compares the priors and bounds it is given with those of the MDP it
/// keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Given {
    /// Compare them: a caller may pass other ones at any call.
    Compare,
    /// The caller vouches that they are the kept MDP's.
    Kept,
}

/// SelectPossibleTaskPath with the MDP, built afresh: the TMM edges of the extracted path, root
/// to goal, or `None` when the policy leads into a dead end.
pub fn mdp_task_path<G>(
    tmm: &Tmm<G>,
    priors: &[f64],
    params: &MdpParameters,
    extraction: Extraction,
) -> Result<Option<Vec<EdgeId>>, SelectError> {
    MdpSelector::new().select(tmm, (priors, None), params, extraction)
}

/// An MDP selector's whole state for one run: the kept MDP, the run's priors m(e), the MDP
/// constants and the rule that reads a path off the policy. The MDP selectors are this with
/// their own constants and rule.
#[derive(Debug)]
pub struct MdpProposer {
    engine: MdpSelector,
    priors: Vec<f64>,
    untried: Option<Vec<f64>>,
    params: MdpParameters,
    extraction: Extraction,
}

impl MdpProposer {
    /// A proposer with nothing kept yet.
    pub fn new(priors: &[f64], params: MdpParameters, extraction: Extraction) -> Self {
        Self {
            engine: MdpSelector::new(),
            priors: priors.to_vec(),
            untried: None,
            params,
            extraction,
        }
    }

    /// The same, giving each edge without a plan the chance its task edge's bound allows
    /// instead of the constant h (decisions.md D17): `bounds[t]` for task edge `t`.
    pub fn with_untried_bounds(mut self, bounds: &[f64]) -> Self {
        self.untried = Some(bounds.to_vec());
        // What the engine keeps was built for the bounds before.
        self.engine = MdpSelector::new();
        self
    }

    /// The MDP constants it uses.
    pub fn params(&self) -> &MdpParameters {
        &self.params
    }

    /// Starts from `other`'s kept MDP of `tmm` under this proposer's constants, if it has none
    /// of its own yet and `other`'s has the same priors and bounds: proposals are those of a
    /// fresh build, without its cost.
    pub fn seed_from<G>(&mut self, other: &MdpProposer, tmm: &Tmm<G>) -> Result<(), SelectError> {
        let given = (&self.priors[..], self.untried.as_deref());
        self.engine
            .seed_from(&other.engine, tmm, given, &self.params)
    }

    /// The path the MDP of `tmm`'s current records proposes.
    pub fn propose<G>(&mut self, tmm: &Tmm<G>) -> Result<Option<Vec<EdgeId>>, SelectError> {
        // The engine is this proposer's alone and its priors and bounds never change, so the
        // MDP it keeps (built or seeded for them) needs no comparison with them: with a bound
        // per task edge, comparing them was 7 % of a proposal's instructions on a 30 × 8 graph.
        self.engine.select_given(
            tmm,
            (&self.priors, self.untried.as_deref()),
            &self.params,
            self.extraction,
            Given::Kept,
        )
    }

    /// What a proposal costs when the MDP is built afresh from `tmm`'s records and solved by
    /// value iteration from scratch ([`Solver::ValueIteration`], the same γ and ε), as the
    /// paper's SelectPossibleTaskPath did at every call: the time of that build and solve. The
    /// MDP is this proposer's own (its priors, plan bounds and constants); nothing kept changes.
    pub fn value_iteration_cost<G>(&self, tmm: &Tmm<G>) -> Result<Duration, SelectError> {
        let started = Instant::now();
        let mut rows = Vec::new();
        draft_rows(
            tmm,
            (&self.priors, self.untried.as_deref()),
            &self.params,
            &mut rows,
        );
        let (model, _) = build_from_rows(tmm, &rows)?;
        let options = solve_options(&self.params, Solver::ValueIteration);
        let solution = mdp::solve(&model.mdp, &options)?;
        std::hint::black_box(&solution);
        Ok(started.elapsed())
    }

    /// The last proposal's MDP as a run log shows it, under the name `mdp`.
    pub fn view<G>(&self, tmm: &Tmm<G>, mdp: &str) -> Option<SelectorView> {
        Some(SelectorView::Mdp {
            mdp: mdp.to_string(),
            vertices: self.engine.vertex_values(tmm)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::select::model::build_mdp;
    use crate::select::testing::{layered, motivating, paper, priors};
    use proptest::prelude::*;

    /// ROOT → a, b, c → G. From ROOT, `base` has fair plans to a and b (p 0.6) and none to c;
    /// `left_arm` has a bright plan to c (p 0.95) and none to a or b; every other option of a
    /// root edge is infeasible. Every option of the edges into G has a plan at p 1.
    fn fan() -> Tmm<()> {
        let mut b = tmm_graph::TaskGraph::builder();
        for v in ["ROOT", "a", "b", "c", "G"] {
            b.add_vertex(v, ());
        }
        for x in ["a", "b", "c"] {
            b.add_edge("ROOT", x).add_edge(x, "G");
        }
        b.root("ROOT").goal("G");
        let mut tmm =
            Tmm::with_all_options(b.build().unwrap(), tmm_graph::testing::pr2_catalog()).unwrap();
        let ids: Vec<EdgeId> = tmm.edge_ids().collect();
        for id in ids {
            let (from, to, option) = {
                let e = tmm.edge(id).unwrap();
                let g = tmm.task_graph();
                let name = tmm.options()[e.option_index()].name(tmm.catalog());
                (
                    g.name(e.from()).unwrap().to_string(),
                    g.name(e.to()).unwrap().to_string(),
                    name,
                )
            };
            match (from.as_str(), to.as_str(), option.as_str()) {
                ("ROOT", "a" | "b", "base") => tmm.record_plan(id, 0.6, 2.0).unwrap(),
                ("ROOT", "c", "left_arm") => tmm.record_plan(id, 0.95, 2.0).unwrap(),
                ("ROOT", _, _) => tmm.mark_infeasible(id).unwrap(),
                _ => tmm.record_plan(id, 1.0, 2.0).unwrap(),
            }
        }
        tmm
    }

    #[test]
    fn the_best_edge_is_read_over_every_option_not_within_the_policys() {
        let tmm = fan();
        let pri = priors(&tmm);
        let p = paper();
        let label = |path: &[EdgeId]| {
            let e = tmm.edge(path[0]).unwrap();
            let g = tmm.task_graph();
            let option = tmm.options()[e.option_index()].name(tmm.catalog());
            format!("{} {option}", g.name(e.to()).unwrap())
        };
        let mut selector = MdpSelector::new();
        let within = selector.select(&tmm, (&pri, None), &p, Extraction::Contribution);
        let within = within.unwrap().unwrap();
        // `base` reaches a or b for sure (its T sum to more than 1), `left_arm` may fail: the
        // policy takes `base`, and reading within it walks a fair edge.
        assert_eq!(label(&within), "a base");
        let best = selector.select(&tmm, (&pri, None), &p, Extraction::BestEdge);
        let best = best.unwrap().unwrap();
        assert_eq!(label(&best), "c left_arm");
        assert_eq!(best.len(), 2);
        // The same as a fresh build reads.
        let fresh = mdp_task_path(&tmm, &pri, &p, Extraction::BestEdge).unwrap();
        assert_eq!(fresh, Some(best));
    }

    #[test]
    fn untried_bounds_replace_h_edge_by_edge() {
        let mut tmm = motivating();
        let pri = priors(&tmm);
        let p = paper();
        let n = tmm.task_graph().edge_count();
        // Bounds equal to h everywhere are the paper's constant, through every kind of record.
        let same = vec![p.h; n];
        // Bounds of 0 leave only edges with a plan worth proposing.
        let nothing = vec![0.0; n];
        let (mut a, mut b, mut c) = (MdpSelector::new(), MdpSelector::new(), MdpSelector::new());
        let edges: Vec<EdgeId> = tmm.edge_ids().collect();
        for (step, &e) in edges.iter().enumerate().take(12) {
            let bounded = a.select(&tmm, (&pri, Some(&same)), &p, Extraction::Contribution);
            let constant = b.select(&tmm, (&pri, None), &p, Extraction::Contribution);
            assert_eq!(bounded.unwrap(), constant.unwrap(), "step {step}");
            let path = c.select(&tmm, (&pri, Some(&nothing)), &p, Extraction::Contribution);
            for edge in path.unwrap().into_iter().flatten() {
                let record = tmm.edge(edge).unwrap().record();
                assert!(record.solved, "step {step}: untried edge {edge:?} proposed");
            }
            tmm.record_plan(e, 0.6, 2.0).unwrap();
        }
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
                let cached = selector.select(&tmm, (&pri, None), &p, extraction).unwrap();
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
        let options = solve_options(p, Solver::Auto);
        let fresh = mdp::solve(&new, &options).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&selector.solution().values), bits(&fresh.values));
        assert_eq!(selector.solution().policy, fresh.policy);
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
                            let kept = selector.select(&tmm, (&pri, None), &p, extraction).unwrap();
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
    fn a_selector_seeded_from_another_under_other_constants_equals_a_fresh_build() {
        let mut tmm = layered(7, &[(0, 2), (3, 1)]);
        let pri = priors(&tmm);
        let p = paper();
        let dominant = crate::select::with_dominant_fail(&tmm, &p);
        let (mut source, mut seeded) = (MdpSelector::new(), MdpSelector::new());
        let edges: Vec<EdgeId> = tmm.edge_ids().collect();
        for (step, &e) in edges.iter().enumerate().take(24) {
            match step % 3 {
                0 => tmm.record_attempt(e, 0.5).unwrap(),
                1 => tmm.record_plan(e, (step % 10) as f64 / 10.0, 2.0).unwrap(),
                _ => tmm.mark_infeasible(e).unwrap(),
            }
            if step % 4 == 0 {
                source
                    .select(&tmm, (&pri, None), &p, Extraction::Paper)
                    .unwrap();
            }
            if step == 13 {
                // Seeded at a revision the source has not seen yet: the rows are rewritten from
                // the records as they are now.
                seeded
                    .seed_from(&source, &tmm, (&pri, None), &dominant)
                    .unwrap();
                assert!(seeded.cached.is_some());
            }
            if step >= 13 {
                let path = seeded
                    .select(&tmm, (&pri, None), &dominant, Extraction::Contribution)
                    .unwrap();
                let fresh = mdp_task_path(&tmm, &pri, &dominant, Extraction::Contribution);
                assert_eq!(path, fresh.unwrap(), "step {step}");
                assert_same_as_fresh(&seeded, &tmm, &pri, &dominant);
            }
        }
        // A selector that keeps an MDP already, or a source of another TMM, seeds nothing.
        let other = layered(5, &[]);
        let mut fresh = MdpSelector::new();
        fresh
            .seed_from(&source, &other, (&priors(&other), None), &dominant)
            .unwrap();
        assert!(fresh.cached.is_none());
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
                let kept = selector
                    .select(tmm, (pri, None), &p, Extraction::Paper)
                    .unwrap();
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
        selector
            .select(&a, (&other, None), &p, Extraction::Paper)
            .unwrap();
        assert_same_as_fresh(&selector, &a, &other, &p);
        assert!(matches!(
            selector.select(&a, (&other[..3], None), &p, Extraction::Paper),
            Err(SelectError::Priors {
                expected: 7,
                found: 3
            })
        ));
    }

    #[test]
    fn the_value_iteration_cost_solves_the_same_mdp_and_changes_nothing_kept() {
        let mut tmm = motivating();
        let pri = priors(&tmm);
        let p = paper();
        let mut proposer = MdpProposer::new(&pri, p, Extraction::Paper);
        let mut twin = MdpProposer::new(&pri, p, Extraction::Paper);
        let edges: Vec<EdgeId> = tmm.edge_ids().collect();
        for (step, &e) in edges.iter().enumerate().take(8) {
            let before = proposer.propose(&tmm).unwrap();
            proposer.value_iteration_cost(&tmm).unwrap();
            // Measuring leaves the kept MDP as it was: the next proposals agree with a twin's.
            assert_eq!(before, twin.propose(&tmm).unwrap(), "step {step}");
            tmm.record_attempt(e, 1.0).unwrap();
        }
        // Value iteration from scratch reaches the incremental solver's policy.
        let fresh = build_mdp(&tmm, &pri, &p).unwrap();
        let vi = mdp::solve(&fresh.mdp, &solve_options(&p, Solver::ValueIteration)).unwrap();
        proposer.propose(&tmm).unwrap();
        assert_eq!(vi.policy, proposer.engine.solution().policy);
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
