//! What planning each edge from each start state has shown, and which of it the TMM shows the
//! selectors: per the [`RecordsMode`], one record per edge over every start, or the record from
//! where the chain of plans stands.

use super::RunError;
use super::attempt::{StateKey, state_key};
use crate::problem::RecordsMode;
use std::collections::HashMap;
use tmm_graph::{EdgeId, EdgeRecord, Tmm, TmmError, VertexId};

/// One thing learnt by planning an edge from a start state.
#[derive(Debug, Clone, Copy)]
pub(super) enum Note {
    /// A slice of this much time (in budget units) without a plan.
    Attempt(f64),
    /// A plan of this probability and length.
    Plan(f64, f64),
    /// The goal set is empty from this start.
    Infeasible,
}

impl Note {
    fn apply(self, record: &mut EdgeRecord) -> Result<(), tmm_graph::RecordError> {
        match self {
            Note::Attempt(time) => record.record_attempt(time),
            Note::Plan(p, length) => record.record_plan(p, length),
            Note::Infeasible => {
                record.mark_infeasible();
                Ok(())
            }
        }
    }
}

/// What planning each edge from each start state has shown, and which of it the TMM shows.
pub(super) struct RecordBook {
    pub(super) mode: RecordsMode,
    /// Per (edge, start state), with [`RecordsMode::Chain`]: what planning that edge from that
    /// start has shown.
    by_start: HashMap<(EdgeId, StateKey), EdgeRecord>,
    /// Per vertex, with [`RecordsMode::Chain`]: the start state whose records its out-edges
    /// show, the state the last walk along recorded plans reached there.
    stance: Vec<Option<StateKey>>,
}

impl RecordBook {
    pub(super) fn new(mode: RecordsMode, vertices: usize) -> Self {
        Self {
            mode,
            by_start: HashMap::new(),
            stance: vec![None; vertices],
        }
    }

    /// Records what planning `edge` from `start` showed: in the edge's record from that start
    /// and, as the mode says, in the TMM (added to the edge's one record, or shown if the
    /// chain stands at `start`).
    pub(super) fn note<G>(
        &mut self,
        tmm: &mut Tmm<G>,
        edge: EdgeId,
        start: &StateKey,
        what: Note,
    ) -> Result<(), RunError> {
        if self.mode == RecordsMode::Aggregate {
            match what {
                Note::Attempt(time) => tmm.record_attempt(edge, time)?,
                Note::Plan(p, length) => tmm.record_plan(edge, p, length)?,
                Note::Infeasible => tmm.mark_infeasible(edge)?,
            }
            return Ok(());
        }
        let record = self.by_start.entry((edge, start.clone())).or_default();
        what.apply(record).map_err(|source| TmmError::Record {
            edge: edge.index(),
            source,
        })?;
        let record = *record;
        let from = tmm.endpoints(edge).expect("edge of the TMM").0;
        if self.stance[from.index()].as_ref() == Some(start) {
            tmm.set_record(edge, record)?;
        }
        Ok(())
    }

    /// With [`RecordsMode::Chain`]: makes `v`'s out-edges show their records from `state`
    /// (nothing known where nothing was tried), so that the selectors judge the edges out of
    /// `v` from where the chain of plans stands there. Returns whether the stance changed.
    pub(super) fn stand<G>(
        &mut self,
        tmm: &mut Tmm<G>,
        v: VertexId,
        state: &[f64],
    ) -> Result<bool, RunError> {
        if self.mode == RecordsMode::Aggregate {
            return Ok(false);
        }
        let k = state_key(state);
        if self.stance[v.index()].as_ref() == Some(&k) {
            return Ok(false);
        }
        let out: Vec<EdgeId> = tmm.out_edges(v).expect("vertex of the TMM").collect();
        for e in out {
            let record = self.by_start.get(&(e, k.clone())).copied();
            tmm.set_record(e, record.unwrap_or_default())?;
        }
        self.stance[v.index()] = Some(k);
        Ok(true)
    }
}
