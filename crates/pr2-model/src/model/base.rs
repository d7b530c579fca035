//! The base: an SRDF virtual joint at the root (planar, or fixed), or one URDF planar (or
//! floating) joint directly below it.

use nalgebra::Isometry3;

use super::tree::UrdfTree;
use super::{BaseJoint, DEFAULT_BASE_JOINT, urdf_pose};
use crate::error::ModelError;
use crate::srdf::Srdf;
use crate::urdf::UrdfDocument;

/// The base joint, the URDF joint that became it (`None` for a virtual base), and load
/// warnings. Spherical joints, a second planar joint and a planar joint away from the root are
/// errors, as is an SRDF virtual joint of another type or not at the root.
///
/// A `fixed` virtual joint makes a fixed base. So does a `floating` one, with a warning: MoveIt
/// puts a robot on a floating joint to place it, and the planner has no use for a base that
/// flies, so it stays where the initial state puts it.
pub(super) fn planar_base(
    doc: &UrdfDocument,
    tree: &UrdfTree<'_>,
    srdf: Option<&Srdf>,
) -> Result<(BaseJoint, Option<usize>, Vec<String>), ModelError> {
    let (mut base, urdf_base_joint) = urdf_base(doc, tree)?;
    let mut warnings = Vec::new();
    if let Some(srdf) = srdf
        && let Some(virtual_joint) = srdf.virtual_joints.first()
    {
        base.mobile = match virtual_joint.kind.as_str() {
            "planar" => true,
            "fixed" => false,
            "floating" => {
                warnings.push(format!(
                    "{}: virtual joint '{}' is floating: the base is held fixed where the initial state places it",
                    virtual_joint.location, virtual_joint.name
                ));
                false
            }
            other => {
                return Err(ModelError::BadSrdf {
                    element: "virtual_joint".to_owned(),
                    problem: format!(
                        "type '{other}' is not supported: the base is planar, fixed or floating (held fixed)"
                    ),
                    location: virtual_joint.location.clone(),
                });
            }
        };
        let root_name = &doc.robot.links[tree.root].name;
        if virtual_joint.child_link != *root_name || urdf_base_joint.is_some() {
            return Err(ModelError::BadSrdf {
                element: "virtual_joint".to_owned(),
                problem: format!(
                    "child_link '{}' must be the URDF root link '{}', and the URDF must not have its own planar base",
                    virtual_joint.child_link, root_name
                ),
                location: virtual_joint.location.clone(),
            });
        }
        base.name = virtual_joint.name.clone();
    }
    Ok((base, urdf_base_joint, warnings))
}

/// The URDF's own planar base, if it has one, else the default virtual base at the root; rejects
/// spherical joints on the way (one pass in URDF order, so the first offending joint is named).
fn urdf_base(
    doc: &UrdfDocument,
    tree: &UrdfTree<'_>,
) -> Result<(BaseJoint, Option<usize>), ModelError> {
    let mut base = BaseJoint {
        name: DEFAULT_BASE_JOINT.to_owned(),
        link: 0,
        origin: Isometry3::identity(),
        mobile: true,
    };
    let mut urdf_base_joint: Option<usize> = None;
    for (j, joint) in doc.robot.joints.iter().enumerate() {
        if matches!(
            joint.joint_type,
            urdf_rs::JointType::Planar | urdf_rs::JointType::Floating
        ) {
            let kind = joint_kind_name(&joint.joint_type).to_owned();
            if !tree.is_root(joint.parent.link.as_str()) || urdf_base_joint.is_some() {
                return Err(ModelError::UnsupportedJoint {
                    joint: joint.name.clone(),
                    kind,
                    reason: "only one planar or floating joint, directly below the root link, is allowed (it becomes the planar base)",
                    location: doc.joint_at(&joint.name),
                });
            }
            urdf_base_joint = Some(j);
            base = BaseJoint {
                name: joint.name.clone(),
                link: tree.model_link(joint.child.link.as_str()),
                origin: urdf_pose(&joint.origin),
                mobile: true,
            };
        } else if joint.joint_type == urdf_rs::JointType::Spherical {
            return Err(ModelError::UnsupportedJoint {
                joint: joint.name.clone(),
                kind: "spherical".to_owned(),
                reason: "only revolute, continuous, prismatic and fixed joints are supported",
                location: doc.joint_at(&joint.name),
            });
        }
    }
    Ok((base, urdf_base_joint))
}

/// The URDF spelling of a joint type.
fn joint_kind_name(kind: &urdf_rs::JointType) -> &'static str {
    match kind {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Continuous => "continuous",
        urdf_rs::JointType::Prismatic => "prismatic",
        urdf_rs::JointType::Fixed => "fixed",
        urdf_rs::JointType::Floating => "floating",
        urdf_rs::JointType::Planar => "planar",
        urdf_rs::JointType::Spherical => "spherical",
    }
}
