//! Mimic joints: each follows a state variable through a chain of `<mimic>` tags, composed into
//! one multiplier and offset; a chain that loops or ends at a joint without a variable is an error.

use super::{Joint, JointKind, JointValue};
use crate::error::ModelError;
use crate::urdf::UrdfDocument;

/// Gives every moving mimic joint its [`JointValue::Mimic`] (run after the state layout, whose
/// variables the chains end at).
pub(super) fn resolve_mimics(
    doc: &UrdfDocument,
    model_joint_of: &[Option<usize>],
    joints: &mut [Joint],
) -> Result<(), ModelError> {
    for (j, joint) in doc.robot.joints.iter().enumerate() {
        let (Some(k), Some(_)) = (model_joint_of[j], &joint.mimic) else {
            continue;
        };
        if joints[k].kind == JointKind::Fixed {
            continue;
        }
        joints[k].value = mimic_value(doc, j, model_joint_of, joints)?;
    }
    Ok(())
}

/// The value of URDF joint `j` (a mimic joint), its `<mimic>` tags followed to a variable.
fn mimic_value(
    doc: &UrdfDocument,
    j: usize,
    model_joint_of: &[Option<usize>],
    joints: &[Joint],
) -> Result<JointValue, ModelError> {
    let robot = &doc.robot;
    let joint = &robot.joints[j];
    let bad = |target: &str| ModelError::BadMimic {
        joint: joint.name.clone(),
        target: target.to_owned(),
        location: doc.joint_at(&joint.name),
    };
    let (mut multiplier, mut offset) = (1.0, 0.0);
    let mut current = j;
    let mut hops = 0;
    let variable = loop {
        let Some(mimic) = &robot.joints[current].mimic else {
            match model_joint_of[current].map(|c| joints[c].value) {
                Some(JointValue::Variable(v)) => break v,
                _ => return Err(bad(&robot.joints[current].name)),
            }
        };
        let target = robot.joints.iter().position(|t| t.name == mimic.joint);
        hops += 1;
        match target {
            // More hops than joints: the chain loops.
            Some(t) if hops <= robot.joints.len() => {
                let m = mimic.multiplier.unwrap_or(1.0);
                // v_joint = M·v_current + O and v_current = m·v_target + o.
                offset += multiplier * mimic.offset.unwrap_or(0.0);
                multiplier *= m;
                current = t;
            }
            _ => return Err(bad(&mimic.joint)),
        }
    };
    Ok(JointValue::Mimic {
        variable,
        multiplier,
        offset,
    })
}
