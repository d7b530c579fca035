//! Named poses: the SRDF's group states, checked against the groups and the joint limits.

use super::{NamedPose, RobotModel};
use crate::error::ModelError;
use crate::srdf::Srdf;

/// The SRDF's `<group_state>`s as named poses: each starts from the default state and sets the
/// values it names, which must be joints of its group within their limits (joints without a
/// variable of their own, such as mimic joints, are passed over).
pub(super) fn named_poses_from_srdf(
    model: &RobotModel,
    srdf: &Srdf,
) -> Result<Vec<NamedPose>, ModelError> {
    let mut poses = Vec::new();
    for state in &srdf.group_states {
        let group = model
            .group(&state.group)
            .ok_or_else(|| ModelError::SrdfUnknown {
                group: state.group.clone(),
                kind: "group",
                name: state.group.clone(),
                location: state.location.clone(),
            })?;
        let defaults = model.default_state();
        let mut values: Vec<f64> = group.variables.iter().map(|&v| defaults[v]).collect();
        for (joint, value, location) in &state.values {
            // A joint of the URDF that is no state variable (a mimic joint, as the Panda's
            // second finger) takes its value from its leader; MoveIt's poses list it anyway.
            if model.joint_index(joint).is_none() && model.joints.iter().any(|j| j.name == *joint) {
                continue;
            }
            let v = model
                .joint_index(joint)
                .ok_or_else(|| ModelError::SrdfUnknown {
                    group: state.group.clone(),
                    kind: "joint",
                    name: joint.clone(),
                    location: location.clone(),
                })?;
            let position = group
                .variables
                .iter()
                .position(|&g| g == v)
                .ok_or_else(|| ModelError::BadSrdf {
                    element: "group_state".to_owned(),
                    problem: format!("joint '{joint}' is not in group '{}'", state.group),
                    location: location.clone(),
                })?;
            if let Some(bounds) = model.variables[v].bounds
                && !bounds.contains(*value)
            {
                return Err(ModelError::BadSrdf {
                    element: "group_state".to_owned(),
                    problem: format!(
                        "pose '{}': joint '{joint}' value {value} is outside [{}, {}]",
                        state.name, bounds.lower, bounds.upper
                    ),
                    location: location.clone(),
                });
            }
            values[position] = *value;
        }
        poses.push(NamedPose {
            name: state.name.clone(),
            group: state.group.clone(),
            values,
        });
    }
    Ok(poses)
}
