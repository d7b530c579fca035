//! The planar base: an SRDF virtual joint at the root, or one URDF planar (or floating) joint
//! directly below it.

use nalgebra::Isometry3;

use super::tree::UrdfTree;
use super::{BaseJoint, DEFAULT_BASE_JOINT, urdf_pose};
use crate::error::ModelError;
use crate::srdf::Srdf;
use crate::urdf::UrdfDocument;

/// The base joint, and the URDF joint that became it (`None` for a virtual base). Spherical
/// joints, a second planar joint and a planar joint away from the root are errors, as is an
/// SRDF virtual joint that is not planar or not at the root.
pub(super) fn planar_base(
    doc: &UrdfDocument,
    tree: &UrdfTree<'_>,
    srdf: Option<&Srdf>,
) -> Result<(BaseJoint, Option<usize>), ModelError> {
    let (mut base, urdf_base_joint) = urdf_base(doc, tree)?;
    if let Some(srdf) = srdf
        && let Some(virtual_joint) = srdf.virtual_joints.first()
    {
        if virtual_joint.kind != "planar" {
            return Err(ModelError::BadSrdf {
                element: "virtual_joint".to_owned(),
                problem: format!(
                    "type '{}' is not supported: the base is planar",
                    virtual_joint.kind
                ),
                location: virtual_joint.location.clone(),
            });
        }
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
    Ok((base, urdf_base_joint))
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
