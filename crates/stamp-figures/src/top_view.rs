//! The robot seen from above at every task vertex a solution passes, from forward kinematics of
//! the solution's state there: the base footprint and the arms' links.
//!
//! A link is drawn as the outline of its collision shapes projected on the ground
//! ([`pr2_model::RobotModel::ground_outlines`]) rather than as a segment from its joint to its
//! child's: the PR2's upper arm, forearm and gripper then read as the boxes and cylinders they
//! are, a folded (tucked) arm stays visible as a shape instead of collapsing to overlapping
//! lines, and what is drawn is what the collision checks test.

use stamp_core::{Problem, Solution};

use crate::error::FigureError;
use crate::problem::footprint;
use crate::scene::{LinkOutline, TopView};

/// The top view at the root (the initial state) and at the end of each of the solution's
/// plans.
pub fn top_views(problem: &Problem, solution: &Solution) -> Result<Vec<TopView>, FigureError> {
    let robot = &problem.robot;
    let arm_variables: Vec<usize> = problem
        .layouts
        .iter()
        .filter(|layout| !layout.is_base)
        .flat_map(|layout| layout.variables.iter().copied())
        .collect();
    let arm_links = robot.links_moved_by(&arm_variables);
    let states = std::iter::once(&solution.initial_state)
        .chain(solution.edges.iter().filter_map(|e| e.states.last()));
    solution
        .task_path()
        .into_iter()
        .zip(states)
        .map(|(vertex, state)| {
            let error = |message: String| FigureError::TopView {
                vertex: vertex.to_string(),
                message,
            };
            let [x, y, theta, ..] = state[..] else {
                return Err(error(format!(
                    "a state of {} values has no base",
                    state.len()
                )));
            };
            let outlines = robot
                .ground_outlines(state, &arm_links)
                .map_err(|e| error(e.to_string()))?;
            let links = outlines
                .into_iter()
                .map(|o| LinkOutline {
                    link: robot.links()[o.link].name.clone(),
                    outline: o.corners,
                })
                .collect();
            Ok(TopView {
                vertex: vertex.to_string(),
                footprint: footprint([x, y, theta]),
                links,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::centroid;
    use stamp_core::SolutionEdge;

    fn motivating() -> Problem {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/motivating/problem.toml");
        Problem::load(&path).unwrap()
    }

    /// ROOT → r0 with the base moved and turned and the right arm raised.
    fn solution(problem: &Problem) -> Solution {
        let robot = &problem.robot;
        let mut end = problem.initial_state.clone();
        end[..3].copy_from_slice(&[3.0, 2.0, 0.7]);
        let lift = robot.joint_index("r_shoulder_pan_joint").unwrap();
        end[lift] = -0.6;
        Solution {
            joint_names: robot.joint_names().iter().map(|s| s.to_string()).collect(),
            initial_state: problem.initial_state.clone(),
            edges: vec![SolutionEdge {
                from: "ROOT".into(),
                to: "r0".into(),
                space: vec!["base".into(), "right_arm".into()],
                moved_joints: Vec::new(),
                states: vec![problem.initial_state.clone(), end],
                probability: 0.5,
                length: 1.0,
            }],
        }
    }

    #[test]
    fn the_gripper_is_drawn_where_forward_kinematics_puts_it() {
        let problem = motivating();
        let solution = solution(&problem);
        let views = top_views(&problem, &solution).unwrap();
        assert_eq!(
            views.iter().map(|v| v.vertex.as_str()).collect::<Vec<_>>(),
            ["ROOT", "r0"]
        );
        let robot = &problem.robot;
        for (view, state) in views.iter().zip([
            &solution.initial_state,
            solution.edges[0].states.last().unwrap(),
        ]) {
            assert_eq!(view.footprint, footprint([state[0], state[1], state[2]]));
            let mut poses = pr2_model::LinkPoses::new(robot);
            robot.fk(state, &mut poses).unwrap();
            for side in ["l", "r"] {
                let name = format!("{side}_gripper_palm_link");
                let at = poses
                    .pose(robot.link_index(&name).unwrap())
                    .unwrap()
                    .translation
                    .vector;
                let palm = view.links.iter().find(|l| l.link == name).unwrap();
                let c = centroid(&palm.outline);
                // The palm's box is a few centimetres long, centred ahead of the link's origin.
                assert!(
                    (c[0] - at.x).hypot(c[1] - at.y) < 0.1,
                    "{name} at {c:?}, FK {at:?}"
                );
            }
            // Only the arms' links: no base, torso or head.
            assert!(view.links.iter().all(|l| l.link.starts_with(['l', 'r'])));
        }
    }

    #[test]
    fn a_state_without_a_base_is_an_error_naming_its_vertex() {
        let problem = motivating();
        let mut solution = solution(&problem);
        solution.edges[0].states = vec![vec![1.0, 2.0]];
        let err = top_views(&problem, &solution).unwrap_err();
        assert!(
            matches!(&err, FigureError::TopView { vertex, .. } if vertex == "r0"),
            "{err}"
        );
    }
}
