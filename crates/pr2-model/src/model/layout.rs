//! The full-state layout: the base's three variables, then the planning groups' joints in group
//! order, then every other actuated joint in URDF order.

use std::collections::HashMap;

use super::groups::GroupDraft;
use super::{BASE_VARIABLES, Joint, JointKind, JointValue, StateVariable};

/// The model joints that become state variables, in state order (after the base).
pub(super) fn state_joints(
    drafts: &[GroupDraft],
    planning: &[String],
    joint_index: &HashMap<&str, usize>,
    actuated: &[usize],
) -> Vec<usize> {
    let mut state_joints: Vec<usize> = Vec::new();
    for name in planning {
        if let Some(group) = drafts.iter().find(|g| &g.name == name) {
            for joint in &group.joints {
                if let Some(&k) = joint_index.get(joint.as_str())
                    && !state_joints.contains(&k)
                {
                    state_joints.push(k);
                }
            }
        }
    }
    for &k in actuated {
        if !state_joints.contains(&k) {
            state_joints.push(k);
        }
    }
    state_joints
}

/// The state's variables: the base's, then one per joint of `state_joints`, whose value becomes
/// that variable.
pub(super) fn number_variables(joints: &mut [Joint], state_joints: &[usize]) -> Vec<StateVariable> {
    let mut variables: Vec<StateVariable> = BASE_VARIABLES
        .iter()
        .map(|name| StateVariable {
            name: name.to_string(),
            kind: JointKind::Planar,
            bounds: None,
            wraps: *name == "base_theta",
        })
        .collect();
    for &k in state_joints {
        let joint = &mut joints[k];
        joint.value = JointValue::Variable(variables.len());
        variables.push(StateVariable {
            name: joint.name.clone(),
            kind: joint.kind,
            bounds: joint.bounds,
            wraps: joint.kind == JointKind::Continuous,
        });
    }
    variables
}

/// Name → index of the state's variables.
pub(super) fn variable_index(variables: &[StateVariable]) -> HashMap<String, usize> {
    variables
        .iter()
        .enumerate()
        .map(|(i, v)| (v.name.clone(), i))
        .collect()
}
