//! Complete chains of recorded plans from the initial state: how they are scored, the best of
//! them (HaveSolution by any chain), and the run's fallback at MaxT.

use super::Run;
use tmm_graph::{EdgeId, VertexId};

/// A chain's score: its reported `prob`, then minus its length (the shorter wins ties).
type Score = (f64, f64);

/// The score of a chain of plans given as (probability, length).
fn score(plans: &[(f64, f64)]) -> Score {
    (
        chain_probability(plans),
        -plans.iter().map(|p| p.1).sum::<f64>(),
    )
}

/// The `prob` of a chain of plans given as (probability, length): the length-weighted mean of
/// the plans' probabilities, or the plain mean if every plan has length zero.
pub(super) fn chain_probability(plans: &[(f64, f64)]) -> f64 {
    let weighted: Vec<(uncertainty::Probability, f64)> = plans
        .iter()
        .filter_map(|&(p, length)| uncertainty::Probability::new(p).ok().map(|p| (p, length)))
        .collect();
    match uncertainty::solution_probability(&weighted) {
        Ok(p) => p.get(),
        _ => plans.iter().map(|p| p.0).sum::<f64>() / plans.len().max(1) as f64,
    }
}

/// A depth-first search along the plans recorded from each state reached, keeping the best
/// complete chain.
struct Search<'r, 'p> {
    run: &'r Run<'p>,
    chain: Vec<EdgeId>,
    plans: Vec<(f64, f64)>,
    best: Option<(Score, Vec<EdgeId>)>,
}

impl Search<'_, '_> {
    fn from(&mut self, v: VertexId, state: &[f64]) {
        let run = self.run;
        if run.tmm.is_goal(v) {
            let score = score(&self.plans);
            if self.best.as_ref().is_none_or(|(b, _)| score > *b) {
                self.best = Some((score, self.chain.clone()));
            }
            return;
        }
        let out: Vec<EdgeId> = run.tmm.out_edges(v).into_iter().flatten().collect();
        for edge in out {
            let Some(plan) = run.plan_of(edge, state) else {
                continue;
            };
            let (_, to) = run.tmm.endpoints(edge).expect("edge of the TMM");
            let end = plan.states.last().expect("plans are non-empty");
            self.chain.push(edge);
            self.plans.push((plan.probability, plan.length));
            self.from(to, end);
            self.chain.pop();
            self.plans.pop();
        }
    }
}

impl Run<'_> {
    /// The most probable complete chain of recorded plans (by the reported `prob`, then the
    /// shorter; the first found on ties), over every chain from the initial state: a
    /// depth-first search along the plans recorded from each state reached, scored as
    /// [`offer_fallback`](Self::offer_fallback) scores. `None` while no chain reaches a goal.
    pub(super) fn best_recorded_chain(&self) -> Option<Vec<EdgeId>> {
        let mut search = Search {
            run: self,
            chain: Vec::new(),
            plans: Vec::new(),
            best: None,
        };
        search.from(self.tmm.root(), &self.problem.initial_state);
        search.best.map(|(_, chain)| chain)
    }

    /// Keeps `chain` (complete, from the initial state) as the fallback if it is more probable
    /// (by the reported `prob`) than the one kept, or as probable and shorter.
    pub(super) fn offer_fallback(&mut self, chain: Vec<EdgeId>) {
        let mut state = self.problem.initial_state.clone();
        let mut plans = Vec::with_capacity(chain.len());
        for &edge in &chain {
            let plan = self
                .plan_of(edge, &state)
                .expect("complete chains have plans");
            plans.push((plan.probability, plan.length));
            state = plan.states.last().expect("plans are non-empty").clone();
        }
        let score = score(&plans);
        if self.fallback.as_ref().is_none_or(|(best, _)| score > *best) {
            self.fallback = Some((score, chain));
        }
    }
}
