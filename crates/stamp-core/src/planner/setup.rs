//! Preparing a run: the TMM, one state space and prior m(e) per planning option, the plan
//! bounds the selector is built with, and the overrides applied to the problem's parameters.

use super::records::RecordBook;
use super::sphere_check::{SphereGeometry, SphereMotionCheck};
use super::tally::EdgeTally;
use super::{Run, RunError, RunOverrides};
use crate::explain::StopReason;
use crate::options::option_subspace;
use crate::problem::{BudgetMode, CollisionChecker, Problem};
use crate::report::Metrics;
use crate::select::SelectorSetup;
use motion::space::CompoundSpace;
use motion::{Resolution, Subspace};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::sync::Arc;
use std::time::Duration;
use tmm_graph::{Tmm, VertexId};
use uncertainty::Probability;

/// Per planning option, in the TMM's option order: what it plans in and what it is worth.
struct OptionSpaces {
    subspaces: Vec<Subspace<CompoundSpace>>,
    /// The groups it moves (indices into the layouts).
    moving_groups: Vec<Vec<usize>>,
    /// m(e).
    priors: Vec<f64>,
}

impl OptionSpaces {
    fn of<G>(problem: &Problem, tmm: &Tmm<G>) -> Self {
        let full_dimension = problem.initial_state.len();
        let mut spaces = Self {
            subspaces: Vec::new(),
            moving_groups: Vec::new(),
            priors: Vec::new(),
        };
        for option in tmm.options() {
            let groups: Vec<usize> = option.groups.indices().collect();
            let (subspace, kind) = option_subspace(&problem.layouts, &groups, full_dimension);
            spaces.subspaces.push(subspace);
            spaces.moving_groups.push(groups);
            spaces.priors.push(kind.prior(&problem.priors).get());
        }
        spaces
    }
}

impl<'p> Run<'p> {
    /// Prepares a run: the TMM, one state space per planning option, priors m(e).
    pub fn new(problem: &'p Problem, overrides: &RunOverrides) -> Result<Self, RunError> {
        let p = &problem.parameters;
        let tmm = Tmm::new(
            problem.task.clone(),
            problem.catalog.clone(),
            problem.options.clone(),
        )?;
        let OptionSpaces {
            subspaces,
            moving_groups,
            priors,
        } = OptionSpaces::of(problem, &tmm);
        let seed = overrides.seed.unwrap_or(p.seed);
        let selector = overrides.selector.unwrap_or(p.selector);
        let plan_bounds = plan_bounds(problem)?;
        let task_selector = selector.build(&SelectorSetup {
            tmm: &tmm,
            priors: &priors,
            plan_bounds: &plan_bounds,
            parameters: p,
        })?;
        let sphere_checks = sphere_checks(problem, &subspaces);
        Ok(Self {
            problem,
            selector,
            dt: overrides.dt.unwrap_or(p.dt),
            max_time: overrides.max_time.unwrap_or(p.max_time),
            seed,
            budget: overrides
                .iterations
                .map(BudgetMode::Iterations)
                .unwrap_or(p.budget),
            book: RecordBook::new(overrides.records.unwrap_or(p.records), tmm.vertex_count()),
            tally: vec![EdgeTally::default(); tmm.edge_count()],
            tmm,
            subspaces,
            sphere_checks,
            moving_groups,
            priors,
            layouts: Arc::new(problem.layouts.clone()),
            task_selector,
            attempts: HashMap::new(),
            fallback: None,
            rng: ChaCha8Rng::seed_from_u64(seed),
            metrics: no_metrics(),
            time_spent: 0.0,
            motion_time: Duration::ZERO,
            select_time: Duration::ZERO,
            record_slices: overrides.record_slices,
            have_solution: p.have_solution,
            value_iteration_time: None,
            value_iteration_pct: overrides.value_iteration_pct,
            last_proposal: None,
            log: None,
            route: None,
            stop: StopReason::MaxTime,
        })
    }
}

/// With the sphere checker, one motion check per planning option at the problem's resolution,
/// all sharing one sphere model and scene built here, once per run; none with the exact checker.
fn sphere_checks(
    problem: &Problem,
    subspaces: &[Subspace<CompoundSpace>],
) -> Vec<SphereMotionCheck> {
    let p = &problem.parameters;
    if p.collision_checker != CollisionChecker::Spheres {
        return Vec::new();
    }
    let geometry = Arc::new(SphereGeometry::new(problem.robot.clone(), &problem.scene));
    let resolution = Resolution {
        fraction: p.resolution,
        counting: p.segment_counting,
    };
    subspaces
        .iter()
        .map(|s| SphereMotionCheck::new(geometry.clone(), s.space(), s.moving(), resolution))
        .collect()
}

/// The metrics of a run that has done nothing yet.
fn no_metrics() -> Metrics {
    Metrics {
        time: 0.0,
        mem: 0.0,
        pct: 0.0,
        length: None,
        prob: None,
        success_probability: None,
        success_probability_with_priors: None,
        slices: 0,
        fallback: false,
        edges_tried: 0,
        plans_found: 0,
        selections: 0,
        prob_with_priors: None,
        reroutes: 0,
        pct_value_iteration: None,
    }
}

/// Per task edge, the most the feasibility model allows any plan for it: the lower of its two
/// ends' bounds, where the root's end is the initial state itself (every plan from the root
/// starts there).
fn plan_bounds(problem: &Problem) -> Result<Vec<f64>, RunError> {
    let graph = &problem.task;
    let model = &problem.feasibility;
    let at_root = model
        .plan_probability(std::slice::from_ref(&problem.initial_state))
        .map_err(|source| RunError::Feasibility {
            edge: "the initial state".into(),
            source,
        })?;
    let bound = |v: VertexId| match graph.payload(v) {
        _ if v == graph.root() => at_root,
        Some(region) => model.region_bound(region),
        None => Probability::ONE,
    };
    Ok(graph
        .edges()
        .iter()
        .map(|e| bound(e.from).min(bound(e.to)).get())
        .collect())
}
