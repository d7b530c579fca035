//! The loop of Algorithm 1: propose a task path, walk it along recorded plans, plan the first
//! gap (retrying with another option), until a proposal is complete or MaxT is spent.

use super::Run;
use super::RunError;
use super::tally::Shown;
use super::walk::Walk;
use crate::explain::StopReason;
use crate::problem::HaveSolution;
use crate::report::RunReport;
use crate::select::RunProgress;
use std::time::{Duration, Instant};
use tmm_graph::EdgeId;

/// Proposals in a row that taught the run nothing after which it gives up
/// ([`StopReason::NothingToLearn`]).
const STALLED_PROPOSALS: u32 = 64;

/// How one iteration of the loop ended.
enum Iteration {
    /// The run stops (its [`StopReason`] set) with this chain of plans, if any.
    Stop(Option<Vec<EdgeId>>),
    /// The run goes on.
    Continue,
}

impl Run<'_> {
    /// Runs Algorithm 1 to a solution or MaxT.
    pub fn execute(mut self) -> Result<RunReport, RunError> {
        let mut stalled = 0u32;
        let mut solution_chain = None;
        // The chain starts at the root, from the initial state: the first proposal already
        // sees what is known from there.
        let (root, initial) = (self.tmm.root(), self.problem.initial_state.clone());
        self.stand(root, &initial)?;
        while self.time_spent < self.max_time {
            let before = self.progress();
            if let Iteration::Stop(chain) = self.iterate()? {
                solution_chain = chain;
                break;
            }
            // Nothing learnt (every option of the proposed pair known infeasible from here): the
            // next proposal would be the same, so give up after a few tries.
            if before == self.progress() {
                stalled += 1;
                if stalled > STALLED_PROPOSALS {
                    self.stop = StopReason::NothingToLearn;
                    break;
                }
            } else {
                stalled = 0;
            }
        }
        // Anytime: a run that found a complete chain but accepted no proposal returns the best
        // chain found, not nothing.
        if solution_chain.is_none()
            && let Some((_, chain)) = self.fallback.take()
        {
            tracing::debug!("no proposal accepted by MaxT: returning the best complete chain");
            solution_chain = Some(chain);
            self.metrics.fallback = true;
        }
        self.finish(solution_chain)
    }

    /// One iteration: SelectPossibleTaskPath, SelectEdgeFromPath, TMM-MotionPlan (and its
    /// retry with SelectEdge), HaveSolution.
    fn iterate(&mut self) -> Result<Iteration, RunError> {
        let Some(path) = self.select_possible_task_path()? else {
            tracing::debug!(time = self.time_spent, "no task path proposed");
            self.stop = StopReason::NoProposal;
            return Ok(Iteration::Stop(None));
        };
        self.trace_proposal(&path);
        // Shown before the walk, which changes the records the TMM shows.
        let shown = self.record_slices.then(|| Shown {
            proposal: path.iter().map(|&e| self.edge_name(e)).collect(),
            view: self.task_selector.view(&self.tmm),
        });
        let (edge, start) = match self.select_edge_from_path(&path)? {
            // HaveSolution: every edge of the proposed path has a plan, chained from the
            // initial state. ExtractSolution returns that chain.
            Walk::Complete(chain) => return Ok(Iteration::Stop(self.accept(chain))),
            Walk::Gap(edge, start) => (edge, start),
        };
        tracing::debug!(time = self.time_spent, "plan {}", self.edge_label(edge));
        let plans_before = self.metrics.plans_found;
        // The retry is a slice of its own: it too must fit in MaxT.
        if !self.plan_logged(edge, &start, false, &shown)?
            && self.time_spent < self.max_time
            && let Some(next) = self.select_edge(edge, &start)
        {
            self.plan_logged(next, &start, true, &shown)?;
        }
        // HaveSolution by any chain: only a new plan can complete a chain.
        if self.have_solution == HaveSolution::AnyChain
            && self.metrics.plans_found != plans_before
            && let Some(chain) = self.best_recorded_chain()
        {
            self.stop = StopReason::Accepted;
            return Ok(Iteration::Stop(Some(chain)));
        }
        Ok(Iteration::Continue)
    }

    /// The run's answer once a proposal's walk is complete: its chain, or, when the selector
    /// answers with the best chain (its proposal made only to complete one, or the guarded
    /// selectors always), the most probable complete chain the run holds.
    fn accept(&mut self, chain: Vec<EdgeId>) -> Option<Vec<EdgeId>> {
        self.stop = StopReason::Accepted;
        if !self.task_selector.answers_with_best_chain() {
            return Some(chain);
        }
        self.offer_fallback(chain);
        self.fallback.take().map(|(_, best)| best)
    }

    /// The proposal at debug level, every edge's record at trace level.
    fn trace_proposal(&self, path: &[EdgeId]) {
        if tracing::enabled!(tracing::Level::DEBUG) {
            let labels: Vec<String> = path.iter().map(|&e| self.edge_label(e)).collect();
            tracing::debug!(time = self.time_spent, "P = {}", labels.join(" | "));
        }
        if tracing::enabled!(tracing::Level::TRACE) {
            for (id, e) in self.tmm.edges() {
                tracing::trace!("    {} {:?}", self.edge_label(id), e.record());
            }
        }
    }

    /// What only grows while a run learns something: budget spent, (edge, start) pairs tried
    /// (an infeasible start is one), plans found. The records the TMM shows are no measure: with
    /// [`RecordsMode::Chain`](crate::problem::RecordsMode::Chain) they change with the chain's
    /// stance alone.
    fn progress(&self) -> (f64, usize, u64) {
        (
            self.time_spent,
            self.attempts.len(),
            self.metrics.plans_found,
        )
    }

    /// SelectPossibleTaskPath, timed and counted (with the reroutes and, when measured, what
    /// value iteration from scratch would have cost).
    fn select_possible_task_path(&mut self) -> Result<Option<Vec<EdgeId>>, RunError> {
        let started = Instant::now();
        let progress = RunProgress {
            plans_found: self.metrics.plans_found,
            spent: self.time_spent,
            max_time: self.max_time,
            slice: self.dt,
        };
        let path = self.task_selector.propose(&self.tmm, progress)?;
        self.select_time += started.elapsed();
        self.metrics.selections += 1;
        if self.value_iteration_pct
            && let Some(cost) = self.task_selector.value_iteration_cost(&self.tmm)?
        {
            *self.value_iteration_time.get_or_insert(Duration::ZERO) += cost;
        }
        if let Some(path) = &path {
            if self.last_proposal.as_ref().is_some_and(|last| last != path) {
                self.metrics.reroutes += 1;
            }
            self.last_proposal = Some(path.clone());
        }
        Ok(path)
    }
}
