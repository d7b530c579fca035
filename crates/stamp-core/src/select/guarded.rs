//! The default selector: the MDP of Eq. 1–3 with each edge without a plan worth its plan bound
//! (the most the feasibility model allows any plan for it, decisions.md D17, where the paper has
//! a constant h), its path read edge by edge: at each vertex the edge (task edge and option)
//! with the largest contribution T·(R + γV − R_Fail) over every enabled option
//! ([`Extraction::BestEdge`], D22), with a stall guard and a budget guard. After
//! [`STALL_PROPOSALS`] proposals in a row without a new plan, proposals come from the MDP with
//! Fail dominant (a [`PlainMdp`] with [`FailReward::Dominant`]) until a plan is found; once the
//! budget runs low, from Dijkstra.
//! [`GuardedMdp::half`] is the same with the paper's constant h (`mdp-half`).
//!
//! Why the bound: with h = ½ any plan at p > ½ beats every untried edge, so the first mediocre
//! chain the MDP meets is kept; bounded by the map, it explores only edges that could be
//! brighter.
//!
//! Why the contribution: the paper's argmax T·R (and T·(R + γV)) multiplies T by a negative
//! number wherever a successor is worth less than nothing, and then prefers the successor that
//! is *less* likely to be reached: on layered graphs it walks into dark plans. Shifting by
//! R_Fail makes every term the successor's gain over failing, so a likelier and better
//! successor always wins (decisions.md D12).
//!
//! Why over every option: the policy's option maximises Q, a sum over all of its successors, so
//! an option with several fair out-edges outscores one with a single bright edge, and reading
//! the successor within the policy's option alone walks the fair edge. A task path takes one
//! edge a step, so the edge is chosen by its own contribution (D22).
//!
//! Why the guard: the paper's MDP can prefer an option that keeps failing, or one known
//! infeasible from where the chain stands (see
//! [`with_dominant_fail`](super::model::with_dominant_fail)), and a bound on how long it may do
//! so makes the run give way within that many proposals (D8). The two MDPs are kept apart, so
//! that switching between them rebuilds neither.
//!
//! Why the budget guard: on a large task graph the MDP keeps exploring for brighter plans while
//! the budget runs out, and a run that ends at MaxT with no complete chain returns nothing where
//! Dijkstra, blind to probabilities, completes one. Once the budget left would no longer cover
//! Dijkstra's path, one plan an edge at the pace plans have come so far (with a margin of
//! [`BUDGET_MARGIN`]), the selector proposes Dijkstra's paths for the rest of the run (D18), and
//! the run returns the most probable complete chain it holds: the one Dijkstra's path completes
//! or one the exploration found. The walk along Dijkstra's paths crosses vertex pairs by the
//! plans the exploration found, the most probable first.
//!
//! Why the best chain held, whichever proposal is accepted: Eq. 1–3 weigh a chain's chance of
//! failing, which falls with every edge, so the MDP can accept a short dark chain after its
//! exploration completed a long bright one; both are proven, and the run answers with the more
//! probable (D23, [`answers_with_best_chain`](TaskPathSelector::answers_with_best_chain)).

use super::dijkstra::Dijkstra;
use super::incremental::{Extraction, MdpProposer};
use super::model::longest_task_path;
use super::plain::{FailReward, PlainMdp};
use super::{RunProgress, SelectError, SelectorSetup, TaskPathSelector};
use tmm_graph::{EdgeId, Tmm};

/// Proposals in a row without a new plan after which the `mdp` selector proposes with Fail
/// dominant (until the next plan).
pub const STALL_PROPOSALS: u32 = 8;

/// How many times the budget Dijkstra's path would take at the run's pace (one plan an edge)
/// must be left for the `mdp` selector to go on exploring.
pub const BUDGET_MARGIN: f64 = 2.0;

/// Which of its proposers the `mdp` selector used last.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Proposer {
    Paper,
    Dominant,
    Dijkstra,
}

/// The `mdp` selector of one run: the MDP guarded against stalls and against running out of
/// budget.
#[derive(Debug)]
pub struct GuardedMdp {
    paper: MdpProposer,
    dominant: PlainMdp,
    /// What completes a run once the budget runs low.
    dijkstra: Dijkstra,
    /// The most edges of a task path: Dijkstra's has no more.
    longest: usize,
    /// Proposals in a row that led to no plan, this one included.
    proposals_without_plan: u32,
    /// The run's plan count when the last proposal was made.
    plans_seen: u64,
    /// Where the last proposal came from; once Dijkstra, for the rest of the run.
    last: Proposer,
}

impl GuardedMdp {
    /// The selector for a run with these priors and constants: each edge without a plan is
    /// given the most its plan bound allows as Eq. 1's h (decisions.md D17).
    pub fn new<G>(setup: &SelectorSetup<'_, G>) -> Result<Self, SelectError> {
        Self::with(
            setup,
            MdpProposer::new(setup.priors, setup.parameters.mdp, Extraction::BestEdge)
                .with_untried_bounds(setup.plan_bounds),
            PlainMdp::new(setup, Extraction::BestEdge, FailReward::Dominant)
                .with_untried_bounds(setup.plan_bounds),
        )
    }

    /// The `mdp-half` variant: the same with Eq. 1's constant h for every edge without a plan,
    /// the paper's ½ by default. It plans about a third as many slices and keeps the first
    /// chain of plans brighter than h it meets.
    pub fn half<G>(setup: &SelectorSetup<'_, G>) -> Result<Self, SelectError> {
        Self::with(
            setup,
            MdpProposer::new(setup.priors, setup.parameters.mdp, Extraction::BestEdge),
            PlainMdp::new(setup, Extraction::BestEdge, FailReward::Dominant),
        )
    }

    fn with<G>(
        setup: &SelectorSetup<'_, G>,
        paper: MdpProposer,
        dominant: PlainMdp,
    ) -> Result<Self, SelectError> {
        Ok(Self {
            paper,
            dominant,
            dijkstra: Dijkstra::new(setup)?,
            longest: longest_task_path(setup.tmm),
            proposals_without_plan: 0,
            plans_seen: 0,
            last: Proposer::Paper,
        })
    }

    /// Whether the budget left no longer covers, with the margin, Dijkstra's path at the run's
    /// pace.
    ///
    /// The longest task path bounds that reserve, so Dijkstra's path is only looked for once
    /// the longest path's reserve is reached. Early in a run the pace rests on a plan or two and
    /// may be several slices; a reserve for the longest path (a route through every room, say)
    /// then took over runs whose Dijkstra path has two edges after four slices.
    fn budget_runs_low<G>(
        &mut self,
        tmm: &Tmm<G>,
        progress: RunProgress,
    ) -> Result<bool, SelectError> {
        let covers =
            |edges: usize| progress.left() > edges as f64 * BUDGET_MARGIN * progress.pace();
        if covers(self.longest) {
            return Ok(false);
        }
        let edges = self
            .dijkstra
            .propose(tmm, progress)?
            .map_or(self.longest, |path| path.len());
        Ok(!covers(edges))
    }
}

impl<G> TaskPathSelector<G> for GuardedMdp {
    fn propose(
        &mut self,
        tmm: &Tmm<G>,
        progress: RunProgress,
    ) -> Result<Option<Vec<EdgeId>>, SelectError> {
        if progress.plans_found != self.plans_seen {
            self.plans_seen = progress.plans_found;
            self.proposals_without_plan = 0;
        }
        self.proposals_without_plan += 1;
        if self.last != Proposer::Dijkstra && self.budget_runs_low(tmm, progress)? {
            tracing::debug!(
                left = progress.left(),
                "budget runs low: Dijkstra completes the run"
            );
            self.last = Proposer::Dijkstra;
        } else if self.last != Proposer::Dijkstra {
            self.last = if self.proposals_without_plan >= STALL_PROPOSALS {
                Proposer::Dominant
            } else {
                Proposer::Paper
            };
        }
        match self.last {
            Proposer::Paper => self.paper.propose(tmm),
            Proposer::Dominant => {
                // The first dominant proposal rewrites the paper's MDP rather than building one.
                self.dominant.seed_from(&self.paper, tmm)?;
                self.dominant.propose(tmm, progress)
            }
            Proposer::Dijkstra => self.dijkstra.propose(tmm, progress),
        }
    }

    fn view(&self, tmm: &Tmm<G>) -> Option<crate::runlog::SelectorView> {
        match self.last {
            Proposer::Paper => self.paper.view(tmm, "paper"),
            Proposer::Dominant => TaskPathSelector::<G>::view(&self.dominant, tmm),
            Proposer::Dijkstra => TaskPathSelector::<G>::view(&self.dijkstra, tmm),
        }
    }

    /// The paper's MDP (this selector's, with its plan bounds) at every call, and the MDP
    /// with Fail dominant while the stall guard proposes from it: the MDP the paper would have
    /// solved where the budget guard proposes Dijkstra's path.
    fn value_iteration_cost(
        &self,
        tmm: &Tmm<G>,
    ) -> Result<Option<std::time::Duration>, SelectError> {
        match self.last {
            Proposer::Dominant => TaskPathSelector::<G>::value_iteration_cost(&self.dominant, tmm),
            Proposer::Paper | Proposer::Dijkstra => self.paper.value_iteration_cost(tmm).map(Some),
        }
    }

    fn completing(&self) -> bool {
        self.last == Proposer::Dijkstra
    }

    /// Always: a chain the exploration completed is as proven as the one accepted, and the
    /// MDP, weighing each edge's chance of failing, can accept a short dark chain over a
    /// brighter long one it already holds (D23).
    fn answers_with_best_chain(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::Parameters;
    use crate::select::dijkstra_task_path;
    use crate::select::testing::{layered, priors};

    /// The default selector for `tmm` with the test priors, no plan bounds and the default
    /// parameters, and Dijkstra's path under the same parameters.
    fn guarded_and_dijkstra(tmm: &Tmm<()>) -> (GuardedMdp, Option<Vec<EdgeId>>) {
        let pri = priors(tmm);
        let parameters = Parameters::default();
        let bounds = vec![1.0; tmm.task_graph().edge_count()];
        let setup = SelectorSetup {
            tmm,
            priors: &pri,
            plan_bounds: &bounds,
            parameters: &parameters,
        };
        let costs = parameters.dijkstra.costs().unwrap();
        (
            GuardedMdp::new(&setup).unwrap(),
            dijkstra_task_path(tmm, &costs),
        )
    }

    fn progress(spent: f64) -> RunProgress {
        RunProgress {
            plans_found: 2,
            spent,
            max_time: 60.0,
            slice: 0.5,
        }
    }

    #[test]
    fn once_the_budget_runs_low_it_completes_with_dijkstra_for_the_rest_of_the_run() {
        let tmm = layered(6, &[(0, 1), (2, 0)]);
        let (mut mdp, dijkstra) = guarded_and_dijkstra(&tmm);
        // Five edges on the longest path. Two plans in 1 s: a pace of one slice (0.5 s), a
        // reserve of 5 · 2 · 0.5 = 5 s of the 59 s left. Two plans in 55 s: a pace of 27.5 s.
        assert_eq!(mdp.longest, 5);
        mdp.propose(&tmm, progress(1.0)).unwrap();
        assert!(!TaskPathSelector::<()>::completing(&mdp));
        let late = mdp.propose(&tmm, progress(55.0)).unwrap();
        assert!(TaskPathSelector::<()>::completing(&mdp));
        assert_eq!(late, dijkstra);
        // For the rest of the run, even where the pace has fallen since.
        let faster = RunProgress {
            plans_found: 100,
            ..progress(50.0)
        };
        mdp.propose(&tmm, faster).unwrap();
        assert!(TaskPathSelector::<()>::completing(&mdp));
    }

    #[test]
    fn the_reserve_is_for_dijkstras_path_not_the_longest() {
        // A chain of seven edges and a shortcut v0 → v6: Dijkstra's path has two edges.
        let tmm = layered(8, &[(0, 4)]);
        let (mut mdp, dijkstra) = guarded_and_dijkstra(&tmm);
        let dijkstra = dijkstra.unwrap();
        assert_eq!((mdp.longest, dijkstra.len()), (7, 2));
        // One plan in 2 s: a pace of 2 s. 18 s left would not cover the longest path
        // (7 · 2 · 2 = 28 s) but covers Dijkstra's (2 · 2 · 2 = 8 s).
        let early = RunProgress {
            plans_found: 1,
            spent: 2.0,
            max_time: 20.0,
            slice: 0.5,
        };
        mdp.propose(&tmm, early).unwrap();
        assert!(!TaskPathSelector::<()>::completing(&mdp));
        // 7 s later, 11 s left of the 18 s (2 · 2 · 4.5) Dijkstra's path now needs.
        let late = RunProgress {
            plans_found: 2,
            spent: 9.0,
            ..early
        };
        assert_eq!(mdp.propose(&tmm, late).unwrap(), Some(dijkstra));
        assert!(TaskPathSelector::<()>::completing(&mdp));
    }
}
