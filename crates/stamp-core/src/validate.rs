//! Re-validation of an extracted solution before it is reported. A failure here is a bug.

use crate::planner::RobotValidity;
use crate::problem::Problem;
use crate::report::Solution;
use motion::space::CompoundSpace;
use motion::{Resolution, Subspace, check_path};

/// How much finer than planning the final collision check is.
pub const VALIDATION_REFINEMENT: f64 = 4.0;

/// The resolution of the final check: [`VALIDATION_REFINEMENT`]× finer than planning, with the
/// problem's segment counting.
pub fn validation_resolution(parameters: &crate::Parameters) -> Resolution {
    Resolution {
        fraction: parameters.resolution / VALIDATION_REFINEMENT,
        counting: parameters.segment_counting,
    }
}

/// Whether `path` (full states) is proven collision-free at every instant of every segment, not
/// only at checked states: [`pr2_model::RobotModel::check_path_swept`] with its default
/// settings, a contact not ruled out counting as a collision. Why a swept check and not a finer
/// resolution: any resolution leaves the motion between two checked states unchecked, and
/// a base box turning next to a wall was seen inside it by 5–10 mm there.
pub fn swept_free(problem: &Problem, path: &[Vec<f64>]) -> Result<(), String> {
    let robot = &problem.robot;
    let mut workspace = robot.swept_workspace();
    let settings = pr2_model::SweptSettings::default();
    match robot.check_path_swept(path, &problem.scene, &settings, &mut workspace) {
        Ok(None) => Ok(()),
        Ok(Some((segment, verdict))) => Err(format!(
            "segment {segment} is not proven collision-free by the swept check: {verdict:?}"
        )),
        Err(e) => Err(format!("the swept check refused the path: {e}")),
    }
}

/// Checks that the solution executes in sequence from the initial state to a goal, that each plan
/// moves only its space's joints and ends in its target's Q(v), and that every plan is
/// collision-free at [`VALIDATION_REFINEMENT`]× the planning resolution with full (not subset)
/// checks. `subspaces[i]` is the space of plan `i`.
pub fn validate_solution(
    problem: &Problem,
    solution: &Solution,
    subspaces: &[Subspace<CompoundSpace>],
) -> Result<(), String> {
    let graph = &problem.task;
    let checker = RobotValidity::new(problem.robot.clone(), problem.scene.clone(), None);
    let resolution = validation_resolution(&problem.parameters);
    let mut state = solution.initial_state.clone();
    if state != problem.initial_state {
        return Err("the solution does not start at the initial state".into());
    }
    let mut vertex = graph.root();
    for (i, (edge, subspace)) in solution.edges.iter().zip(subspaces).enumerate() {
        let here = format!("plan {i} ({} → {})", edge.from, edge.to);
        if graph.name(vertex) != Some(edge.from.as_str()) {
            return Err(format!(
                "{here} does not start where the previous plan ended"
            ));
        }
        let first = edge
            .states
            .first()
            .ok_or_else(|| format!("{here} has no states"))?;
        if *first != state {
            return Err(format!(
                "{here} does not start at the state the previous plan reached"
            ));
        }
        let moving = subspace.moving();
        for (k, s) in edge.states.iter().enumerate() {
            if let Some(j) = (0..s.len()).find(|j| !moving.contains(j) && s[*j] != first[*j]) {
                return Err(format!(
                    "{here}: state {k} moves {} which is outside its space",
                    solution.joint_names[j]
                ));
            }
        }
        check_path(subspace, &checker, &edge.states, resolution).map_err(|e| {
            format!("{here} collides when re-checked at {VALIDATION_REFINEMENT}× resolution: {e}")
        })?;
        if problem.parameters.swept_check {
            swept_free(problem, &edge.states).map_err(|e| format!("{here}: {e}"))?;
        }
        let to = graph
            .vertex(&edge.to)
            .ok_or_else(|| format!("{here} ends in an unknown vertex"))?;
        if graph.find_edge(vertex, to).is_none() {
            return Err(format!("{here} is not a task edge"));
        }
        state = edge.states.last().expect("non-empty").clone();
        let region = graph.payload(to).expect("vertex of the graph");
        if !region.contains(&problem.layouts, &state) {
            return Err(format!("{here} does not end in Q({})", edge.to));
        }
        vertex = to;
    }
    if !graph.is_goal(vertex) {
        return Err(format!(
            "the solution ends in '{}', which is not a goal",
            graph.name(vertex).unwrap_or_default()
        ));
    }
    Ok(())
}
