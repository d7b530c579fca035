//! SelectEdgeFromPath and SelectEdge: walking a proposed task path along recorded plans to the
//! first edge without one, and the option to retry a vertex pair with; and where the walk
//! stands at each vertex, with the out-edges known blocked from there.

use super::attempt::{Attempt, state_key};
use super::{Run, RunError};
use crate::problem::RecordsMode;
use rand::RngExt;
use tmm_graph::{EdgeId, VertexId};

/// Where walking a proposed task path along recorded plans ends.
pub(super) enum Walk {
    /// Every edge has a plan: the TMM edges whose plans chain from the initial state.
    Complete(Vec<EdgeId>),
    /// The first edge without a plan from the state reached, with that state.
    Gap(EdgeId, Vec<f64>),
}

impl Run<'_> {
    /// Walks P along recorded plans from the initial state, to the first edge without a plan
    /// from the state reached. With [`RecordsMode::Chain`] every vertex passed shows the
    /// records from the state reached there, and progress comes first: where P asks for a new
    /// plan across a vertex pair that another option's plan already crosses from that state
    /// (P explores for a better plan), the walk goes on along the most probable such plan to
    /// the next pair that no plan crosses, and plans that one. Only when the chain so reaches
    /// a goal is the first exploring edge planned, and the chain is kept as the run's fallback.
    pub(super) fn select_edge_from_path(&mut self, path: &[EdgeId]) -> Result<Walk, RunError> {
        let mut state = self.problem.initial_state.clone();
        self.stand(self.tmm.root(), &state)?;
        let mut chain = Vec::with_capacity(path.len());
        let mut exploring = None;
        for &edge in path {
            let used = if self.plan_of(edge, &state).is_some() {
                edge
            } else if let Some(other) = self.crossing(edge, &state) {
                exploring.get_or_insert_with(|| (edge, state.clone()));
                other
            } else {
                if self.route.as_ref().is_none_or(|(d, _)| chain.len() >= *d) {
                    self.route = Some((chain.len(), path.to_vec()));
                }
                return Ok(Walk::Gap(edge, state));
            };
            let plan = self.plan_of(used, &state).expect("crossings have plans");
            state = plan.states.last().expect("plans are non-empty").clone();
            chain.push(used);
            let (_, to) = self.tmm.endpoints(used).expect("edge of the TMM");
            self.stand(to, &state)?;
        }
        match exploring {
            Some((edge, start)) => {
                self.offer_fallback(chain);
                Ok(Walk::Gap(edge, start))
            }
            None => Ok(Walk::Complete(chain)),
        }
    }

    /// Makes `v`'s out-edges show their records from `state`. With [`RecordsMode::Chain`], at
    /// a stance new to `v`, the out-edges whose option holds a group outside the target's
    /// constraint are noted infeasible from there at once: the test an attempt starts with,
    /// made before the selectors see the stance, so that no proposal is spent finding it.
    pub(super) fn stand(&mut self, v: VertexId, state: &[f64]) -> Result<(), RunError> {
        if !self.book.stand(&mut self.tmm, v, state)? {
            return Ok(());
        }
        let key = state_key(state);
        let out: Vec<EdgeId> = self.tmm.out_edges(v).expect("vertex of the TMM").collect();
        for edge in out {
            let Some(group) = self.blocking_group(edge, state) else {
                continue;
            };
            let attempt_key = (edge, key.clone());
            if !self.attempts.contains_key(&attempt_key) {
                self.note_blocked(attempt_key, group)?;
                self.metrics.edges_tried += 1;
                self.tally[edge.index()].starts += 1;
            }
        }
        Ok(())
    }

    /// With [`RecordsMode::Chain`], the most probable plan from `state` of another option of
    /// `edge`'s vertex pair (the first declared on ties).
    fn crossing(&self, edge: EdgeId, state: &[f64]) -> Option<EdgeId> {
        if self.book.mode == RecordsMode::Aggregate {
            return None;
        }
        let mut best: Option<(f64, EdgeId)> = None;
        for other in self.tmm.alternative_edges(edge).into_iter().flatten() {
            if let Some(plan) = self.plan_of(other, state)
                && best.is_none_or(|(p, _)| plan.probability > p)
            {
                best = Some((plan.probability, other));
            }
        }
        best.map(|(_, e)| e)
    }

    /// SelectEdge: another option for the same vertex pair, ∝ 1/dim, skipping options already
    /// known infeasible or solved from this start.
    pub(super) fn select_edge(&mut self, edge: EdgeId, start: &[f64]) -> Option<EdgeId> {
        let start_key = state_key(start);
        let candidates: Vec<EdgeId> = self
            .tmm
            .alternative_edges(edge)
            .into_iter()
            .flatten()
            .filter(|&e| match self.attempts.get(&(e, start_key.clone())) {
                None => true,
                Some(Attempt::Planning(_, plan)) => plan.is_none(),
                Some(Attempt::Infeasible(_)) => false,
            })
            .collect();
        let uniform: f64 = self.rng.random_range(0.0..1.0);
        self.tmm
            .choose_by_inverse_dimension(&candidates, uniform)
            .ok()
            .flatten()
    }
}
