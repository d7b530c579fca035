//! The report of a finished run: ExtractSolution's chain as a re-validated [`Solution`], the
//! run's metrics, and its activity per task edge and option.

use super::attempt::Attempt;
use super::chains::chain_probability;
use super::tally::infeasible_reason;
use super::{Run, RunError};
use crate::explain::{OptionActivity, RunActivity, TaskEdgeActivity};
use crate::region::GroupLayout;
use crate::report::{RunReport, Solution, SolutionEdge};
use motion::Subspace;
use motion::space::CompoundSpace;
use tmm_graph::{EdgeId, PlanningOption};

impl Run<'_> {
    /// The run's report, with `chain` (if any) as its solution.
    pub(super) fn finish(mut self, chain: Option<Vec<EdgeId>>) -> Result<RunReport, RunError> {
        self.metrics.time = self.motion_time.as_secs_f64();
        self.metrics.pct = self.select_time.as_secs_f64() * 1e3;
        self.metrics.pct_value_iteration =
            self.value_iteration_time.map(|vi| vi.as_secs_f64() * 1e3);
        self.metrics.mem = self.planner_memory() as f64 / (1024.0 * 1024.0);
        self.trace_sphere_counts();
        let solution = match &chain {
            Some(chain) => Some(self.build_solution(chain)?),
            None => None,
        };
        if let (Some(solution), Some(chain)) = (&solution, &chain) {
            self.measure_solution(solution, chain);
        }
        let activity = self.activity();
        Ok(RunReport {
            selector: self.selector,
            seed: self.seed,
            metrics: self.metrics,
            activity,
            solution,
            slices: self.log.take().unwrap_or_default(),
        })
    }

    /// With the sphere checker, how many motion states the spheres decided: the planners'
    /// validity counts hold only the exact checks.
    fn trace_sphere_counts(&self) {
        if self.sphere_checks.is_empty() {
            return;
        }
        let counts = self.sphere_checks.iter().map(|c| c.counts());
        let (states, rejected) =
            counts.fold((0, 0), |(s, r), c| (s + c.states(), r + c.rejected()));
        tracing::debug!(
            states,
            rejected,
            "motion states checked with the sphere model"
        );
    }

    /// The bytes the run's planners hold.
    fn planner_memory(&self) -> usize {
        self.attempts
            .values()
            .map(|a| match a {
                Attempt::Planning(p, _) => p.statistics().memory_bytes,
                _ => 0,
            })
            .sum()
    }

    /// The metrics of the solution `solution` of `chain`: its length, `prob` and success
    /// probability, each also weighted by the priors m(e).
    fn measure_solution(&mut self, solution: &Solution, chain: &[EdgeId]) {
        let plans: Vec<(f64, f64)> = solution
            .edges
            .iter()
            .map(|e| (e.probability, e.length))
            .collect();
        self.metrics.length = Some(plans.iter().map(|p| p.1).sum());
        self.metrics.prob = Some(chain_probability(&plans));
        let weighted: Vec<(f64, f64)> = chain
            .iter()
            .zip(&plans)
            .map(|(&e, &(p, length))| {
                let option = self.tmm.edge(e).expect("edge of the TMM").option_index();
                (self.priors[option] * p, length)
            })
            .collect();
        self.metrics.prob_with_priors = Some(chain_probability(&weighted));
        let product: f64 = plans.iter().map(|p| p.0).product();
        self.metrics.success_probability = Some(product);
        let priors: f64 = chain
            .iter()
            .flat_map(|&e| self.tmm.edge(e))
            .map(|e| self.priors[e.option_index()])
            .product();
        self.metrics.success_probability_with_priors = Some(product * priors);
    }

    /// The run's tallies per task edge and option, with its most promising route.
    fn activity(&self) -> RunActivity {
        let graph = self.tmm.task_graph();
        let name = |v| graph.name(v).unwrap_or_default().to_string();
        let mut task_edges: Vec<TaskEdgeActivity> = graph
            .edges()
            .iter()
            .map(|t| TaskEdgeActivity {
                from: name(t.from),
                to: name(t.to),
                ..TaskEdgeActivity::default()
            })
            .collect();
        for (id, e) in self.tmm.edges() {
            let tally = &self.tally[id.index()];
            if tally.starts == 0 {
                continue;
            }
            let t = &mut task_edges[e.task_edge().index()];
            t.slices += tally.slices;
            t.time += tally.time;
            t.options.push(OptionActivity {
                option: e.option().name(self.tmm.catalog()),
                slices: tally.slices,
                time: tally.time,
                plans: tally.plans,
                starts: tally.starts,
                goal_sampling_failures: tally.goal_sampling,
                rejected_plans: tally.rejected,
                infeasible: tally
                    .infeasible
                    .iter()
                    .map(|&g| infeasible_reason(&self.layouts[g].name))
                    .collect(),
            });
        }
        let (reached, route) = match &self.route {
            Some((reached, path)) => (
                *reached,
                path.iter()
                    .filter_map(|&e| Some(self.tmm.edge(e)?.task_edge().index()))
                    .collect(),
            ),
            None => (0, Vec::new()),
        };
        RunActivity {
            stop: self.stop,
            slices: self.metrics.slices,
            time_spent: self.time_spent,
            max_time: self.max_time,
            task_edges,
            route,
            reached,
        }
    }

    /// ExtractSolution: the plans of `chain`, from the initial state, as a [`Solution`],
    /// re-validated before it is reported.
    fn build_solution(&self, chain: &[EdgeId]) -> Result<Solution, RunError> {
        let robot = &self.problem.robot;
        // Every state variable, the base's three included, in state order.
        let joint_names: Vec<String> = robot.variables().iter().map(|v| v.name.clone()).collect();
        let mut state = self.problem.initial_state.clone();
        let mut edges = Vec::new();
        for &edge in chain {
            let plan = self.plan_of(edge, &state).expect("chain edges have plans");
            let e = self.tmm.edge(edge).expect("edge of the TMM");
            let option = e.option_index();
            let moving = self.subspaces[option].moving().to_vec();
            let graph = self.tmm.task_graph();
            edges.push(SolutionEdge {
                from: graph.name(e.from()).unwrap_or_default().to_string(),
                to: graph.name(e.to()).unwrap_or_default().to_string(),
                space: option_group_names(self.tmm.options()[option], &self.problem.layouts),
                moved_joints: moving.iter().map(|&i| joint_names[i].clone()).collect(),
                states: plan.states.clone(),
                probability: plan.probability,
                length: plan.length,
            });
            state = plan.states.last().expect("non-empty").clone();
        }
        let solution = Solution {
            joint_names,
            initial_state: self.problem.initial_state.clone(),
            edges,
        };
        crate::validate::validate_solution(self.problem, &solution, &self.subspaces_by_edge(chain))
            .map_err(RunError::InvalidSolution)?;
        Ok(solution)
    }

    /// The state space each edge of `chain` was planned in.
    fn subspaces_by_edge(&self, chain: &[EdgeId]) -> Vec<Subspace<CompoundSpace>> {
        chain
            .iter()
            .map(|&e| {
                self.subspaces[self.tmm.edge(e).expect("edge of the TMM").option_index()].clone()
            })
            .collect()
    }
}

/// The names of the groups `option` moves.
fn option_group_names(option: PlanningOption, layouts: &[GroupLayout]) -> Vec<String> {
    option
        .groups
        .indices()
        .map(|g| layouts[g].name.clone())
        .collect()
}
