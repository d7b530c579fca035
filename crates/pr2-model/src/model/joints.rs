//! The URDF's joints as model joints: kinds, limits, axes and origins checked, in URDF order.

use nalgebra::{Unit, Vector3};

use super::tree::UrdfTree;
use super::{Bounds, Joint, JointKind, JointValue, MAX_ROBOT_REACH, pose_within_reach, urdf_pose};
use crate::error::ModelError;
use crate::urdf::UrdfDocument;

/// Every URDF joint except the one that became the base, and per URDF joint its model index.
/// Values are [`JointValue::Fixed`] until the state layout numbers the variables.
pub(super) fn model_joints(
    doc: &UrdfDocument,
    tree: &UrdfTree<'_>,
    urdf_base_joint: Option<usize>,
) -> Result<(Vec<Joint>, Vec<Option<usize>>), ModelError> {
    let robot = &doc.robot;
    let mut joints: Vec<Joint> = Vec::new();
    let mut model_joint_of: Vec<Option<usize>> = vec![None; robot.joints.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        if Some(j) == urdf_base_joint {
            continue;
        }
        model_joint_of[j] = Some(joints.len());
        joints.push(model_joint(doc, tree, joint)?);
    }
    Ok((joints, model_joint_of))
}

/// One URDF joint checked: finite limits for revolute and prismatic joints, an axis with a
/// direction for moving joints, an origin within reach (a prismatic travel too).
fn model_joint(
    doc: &UrdfDocument,
    tree: &UrdfTree<'_>,
    joint: &urdf_rs::Joint,
) -> Result<Joint, ModelError> {
    let bad = |problem: String| ModelError::BadJoint {
        joint: joint.name.clone(),
        problem,
        location: doc.joint_at(&joint.name),
    };
    let kind = match joint.joint_type {
        urdf_rs::JointType::Revolute => JointKind::Revolute,
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        _ => JointKind::Fixed,
    };
    let bounds = match kind {
        JointKind::Revolute | JointKind::Prismatic => {
            let (lower, upper) = (joint.limit.lower, joint.limit.upper);
            // The width too must be finite: planners measure distances across the range.
            if !(lower.is_finite() && upper.is_finite() && (upper - lower).is_finite())
                || lower > upper
            {
                return Err(bad(format!(
                    "limits [{lower:?}, {upper:?}] are not a finite interval"
                )));
            }
            if kind == JointKind::Prismatic && upper - lower > MAX_ROBOT_REACH {
                return Err(bad(format!(
                    "travel [{lower:?}, {upper:?}] is longer than {MAX_ROBOT_REACH} m"
                )));
            }
            Some(Bounds { lower, upper })
        }
        _ => None,
    };
    let axis_vector = Vector3::from(joint.axis.xyz.0);
    let axis = match Unit::try_new(axis_vector, 1e-12) {
        Some(axis) if axis_vector.iter().all(|v| v.is_finite()) => axis,
        _ if kind == JointKind::Fixed => Vector3::x_axis(),
        _ => {
            return Err(bad(format!("axis {:?} has no direction", joint.axis.xyz.0)));
        }
    };
    let origin = urdf_pose(&joint.origin);
    if !pose_within_reach(&origin) {
        return Err(bad(format!(
            "origin {:?} is not finite or lies beyond {MAX_ROBOT_REACH} m",
            joint.origin.xyz.0
        )));
    }
    Ok(Joint {
        name: joint.name.clone(),
        kind,
        parent_link: tree.model_link(joint.parent.link.as_str()),
        child_link: tree.model_link(joint.child.link.as_str()),
        origin,
        axis,
        bounds,
        value: JointValue::Fixed,
    })
}

/// The actuated, independent joints (moving, not mimic) as model indices, in URDF order.
pub(super) fn actuated_joints(
    doc: &UrdfDocument,
    joints: &[Joint],
    model_joint_of: &[Option<usize>],
) -> Vec<usize> {
    let robot = &doc.robot;
    (0..robot.joints.len())
        .filter(|&j| robot.joints[j].mimic.is_none())
        .filter_map(|j| model_joint_of[j])
        .filter(|&k| joints[k].kind != JointKind::Fixed)
        .collect()
}
