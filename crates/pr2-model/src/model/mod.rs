//! The robot model: kinematic tree, state layout, joint groups, named poses.
//!
//! Loading is a chain of named steps, each in its own module and each failing with the first
//! problem it finds in source order: `tree` (links, one root, depth-first order), `base` (the
//! planar base), `joints` (kinds, limits, axes), `groups` (SRDF or PR2 groups, which plan),
//! `layout` (the full-state variables), `mimic` (joints that follow a variable), `poses` (named
//! poses), then the collision model.

mod base;
mod groups;
mod joints;
mod layout;
mod mimic;
mod poses;
#[cfg(test)]
mod tests;
mod tree;

use crate::collision::CollisionModel;
use crate::error::ModelError;
use crate::srdf::Srdf;
use crate::urdf::UrdfDocument;
use groups::GroupContext;
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use tree::UrdfTree;

/// Number of base variables at the start of every state: `base_x`, `base_y`, `base_theta`.
pub const BASE_DOF: usize = 3;

/// Names of the base variables, in state order.
pub const BASE_VARIABLES: [&str; BASE_DOF] = ["base_x", "base_y", "base_theta"];

/// Name of the virtual base joint when neither the SRDF nor the URDF names one (MoveIt's).
pub const DEFAULT_BASE_JOINT: &str = "world_joint";

/// The paper's planning groups, used when [`LoadOptions::planning_groups`] is `None`.
pub const DEFAULT_PLANNING_GROUPS: [&str; 3] = ["base", "left_arm", "right_arm"];

/// PR2 left arm joints in chain order: the `left_arm` group when there is no SRDF.
pub const PR2_LEFT_ARM: [&str; 7] = [
    "l_shoulder_pan_joint",
    "l_shoulder_lift_joint",
    "l_upper_arm_roll_joint",
    "l_elbow_flex_joint",
    "l_forearm_roll_joint",
    "l_wrist_flex_joint",
    "l_wrist_roll_joint",
];

/// PR2 right arm joints in chain order: the `right_arm` group when there is no SRDF.
pub const PR2_RIGHT_ARM: [&str; 7] = [
    "r_shoulder_pan_joint",
    "r_shoulder_lift_joint",
    "r_upper_arm_roll_joint",
    "r_elbow_flex_joint",
    "r_forearm_roll_joint",
    "r_wrist_flex_joint",
    "r_wrist_roll_joint",
];

/// What to do when a collision mesh file cannot be found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MissingMesh {
    /// Fail with [`ModelError::MeshNotFound`].
    #[default]
    Error,
    /// Record a warning ([`RobotModel::warnings`]) and use a sphere of
    /// [`crate::MISSING_MESH_FALLBACK_RADIUS`] at the collision origin instead.
    WarnAndUsePrimitive,
}

/// How to load a robot description.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadOptions {
    /// Directories searched for `package://NAME/...` URIs, like `ROS_PACKAGE_PATH`: each is either
    /// a directory containing package `NAME` or the package directory itself.
    pub package_paths: Vec<PathBuf>,
    /// What to do with a mesh that cannot be found.
    pub missing_mesh: MissingMesh,
    /// The planning groups, in state order. `None`: those of [`DEFAULT_PLANNING_GROUPS`] the model
    /// has. A named group that does not exist is an error.
    pub planning_groups: Option<Vec<String>>,
    /// Also skip self-collision checks for link pairs already touching in the default state, as
    /// MoveIt's setup assistant does ("Default" pairs).
    pub disable_default_collisions: bool,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            package_paths: Vec::new(),
            missing_mesh: MissingMesh::Error,
            planning_groups: None,
            disable_default_collisions: true,
        }
    }
}

/// The URDF joint types this model knows; `Planar` is only the base.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Rigid connection.
    Fixed,
    /// Rotation about the axis within limits.
    Revolute,
    /// Unbounded rotation about the axis (angles wrap).
    Continuous,
    /// Translation along the axis within limits.
    Prismatic,
    /// The base: x, y translation and rotation θ about z.
    Planar,
}

impl JointKind {
    /// The URDF spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Fixed => "fixed",
            Self::Revolute => "revolute",
            Self::Continuous => "continuous",
            Self::Prismatic => "prismatic",
            Self::Planar => "planar",
        }
    }
}

/// Closed interval of allowed values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest allowed value.
    pub lower: f64,
    /// Largest allowed value.
    pub upper: f64,
}

impl Bounds {
    /// Whether `value` lies in the interval.
    pub fn contains(&self, value: f64) -> bool {
        value >= self.lower && value <= self.upper
    }

    /// The closest allowed value to `value`.
    pub fn clamp(&self, value: f64) -> f64 {
        value.clamp(self.lower, self.upper)
    }
}

/// One entry of the full state vector.
#[derive(Debug, Clone, PartialEq)]
pub struct StateVariable {
    /// `base_x`, `base_y`, `base_theta`, or the joint's name.
    pub name: String,
    /// `Planar` for the three base variables, else the joint's kind.
    pub kind: JointKind,
    /// Limits; `None` for unbounded variables (base position, base angle, continuous joints).
    pub bounds: Option<Bounds>,
    /// Whether the variable is an angle that wraps around (base angle, continuous joints).
    pub wraps: bool,
}

/// How a joint gets its value from the state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointValue {
    /// A fixed joint has no value.
    Fixed,
    /// The state variable at this index.
    Variable(usize),
    /// `multiplier * state[variable] + offset` (a URDF `<mimic>` joint).
    Mimic {
        /// Index of the mimicked variable in the state.
        variable: usize,
        /// Scale.
        multiplier: f64,
        /// Offset.
        offset: f64,
    },
}

/// A URDF joint between two links.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The joint's name.
    pub name: String,
    /// Its type.
    pub kind: JointKind,
    /// Index of the parent link.
    pub parent_link: usize,
    /// Index of the child link.
    pub child_link: usize,
    /// Pose of the joint frame in the parent link frame.
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Limits (revolute, prismatic).
    pub bounds: Option<Bounds>,
    /// Where its value comes from.
    pub value: JointValue,
}

/// A link of the kinematic tree. Links are stored in depth-first order from the root, so the links
/// below link `i` are exactly `i + 1 .. subtree_end`.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// The link's name.
    pub name: String,
    /// Index of the parent link (`None` for the root).
    pub parent: Option<usize>,
    /// Index of the joint connecting it to its parent (`None` for the root and the base link).
    pub parent_joint: Option<usize>,
    /// One past the last link of its subtree.
    pub subtree_end: usize,
}

/// The base joint (virtual, or a URDF planar joint below the root): where the robot stands.
///
/// Its three variables `base_x`, `base_y`, `base_theta` lead every state. A mobile base is
/// planned as the `base` group; a fixed one (an SRDF `fixed` or `floating` virtual joint: an
/// arm bolted to a table) keeps them at the placement the initial state gives, and no group
/// moves them.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseJoint {
    /// Its name (`world_joint` for the PR2).
    pub name: String,
    /// The link the base variables move.
    pub link: usize,
    /// Pose of the base frame in the parent link (identity for a virtual joint).
    pub origin: Isometry3<f64>,
    /// Whether the base is planned (planar); false for a fixed base.
    pub mobile: bool,
}

/// A named group of the robot's joints (an SRDF `<group>`, or one of the PR2's without an SRDF)
/// and their indices in the full state.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupJoints {
    /// The group's name.
    pub name: String,
    /// Joint names; the base joint's name stands for the three base variables.
    pub joints: Vec<String>,
    /// Indices into the full state, in group order.
    pub variables: Vec<usize>,
    /// Whether this is one of the planning groups (the paper's joint groups).
    pub planning: bool,
}

impl GroupJoints {
    /// Number of state variables.
    pub fn dim(&self) -> usize {
        self.variables.len()
    }
}

/// A named configuration of one group (an SRDF `group_state`).
#[derive(Debug, Clone, PartialEq)]
pub struct NamedPose {
    /// The pose's name.
    pub name: String,
    /// The group it is for.
    pub group: String,
    /// One value per group variable, in group order.
    pub values: Vec<f64>,
}

/// A robot: kinematic tree with a planar base, the full-state layout, joint groups, named poses
/// and collision geometry.
///
/// The full state is a flat `&[f64]`: `base_x, base_y, base_theta`, then the actuated joints of
/// the planning groups in group order (PR2: `left_arm`, `right_arm`), then every other actuated
/// joint in URDF order (PR2: `torso_lift_joint`, head, ...). Mimic joints follow their joint and are
/// not in the state.
#[derive(Debug, Clone)]
pub struct RobotModel {
    pub(crate) name: String,
    pub(crate) links: Vec<Link>,
    pub(crate) joints: Vec<Joint>,
    pub(crate) base: BaseJoint,
    pub(crate) variables: Vec<StateVariable>,
    pub(crate) groups: Vec<GroupJoints>,
    pub(crate) named_poses: Vec<NamedPose>,
    pub(crate) link_index: HashMap<String, usize>,
    pub(crate) variable_index: HashMap<String, usize>,
    pub(crate) collision: CollisionModel,
    pub(crate) warnings: Vec<String>,
}

/// How far (m) a robot's geometry may reach: each joint and collision origin's offset, each
/// collision size and each prismatic joint's travel. Collision checks run in parry's f32, which
/// resolves 0.06 mm at 1 km but the whole 1 mm bound margin at 16 km (and nothing past
/// `f32::MAX`), and a swept check's levers grow with the reach: a shoulder box 9e15 m long made
/// every motion of the arm unresolvable, at 100 000 evaluated states each. No robot comes near.
pub const MAX_ROBOT_REACH: f64 = 1000.0;

/// Whether `pose`'s translation is finite and within [`MAX_ROBOT_REACH`] and its rotation finite.
pub(crate) fn pose_within_reach(pose: &Isometry3<f64>) -> bool {
    pose.translation
        .vector
        .iter()
        .all(|v| v.abs() <= MAX_ROBOT_REACH)
        && pose.rotation.coords.iter().all(|v| v.is_finite())
}

pub(crate) fn urdf_pose(pose: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = pose.xyz.0;
    let [roll, pitch, yaw] = pose.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

impl RobotModel {
    /// Loads a URDF file and optionally an SRDF file. Relative mesh paths are resolved against the
    /// URDF's directory. A `.xacro` file is expanded by the `xacro` program on PATH first
    /// ([`ModelError::XacroMissing`] without one); messages then refer to the expanded text.
    pub fn from_urdf_file(
        urdf: &Path,
        srdf: Option<&Path>,
        options: &LoadOptions,
    ) -> Result<Self, ModelError> {
        let read = |path: &Path| {
            std::fs::read_to_string(path).map_err(|source| ModelError::Io {
                path: path.to_path_buf(),
                source,
            })
        };
        let urdf_text = if crate::xacro::is_xacro(urdf) {
            crate::xacro::expand(urdf)?
        } else {
            read(urdf)?
        };
        let srdf_text = srdf.map(read).transpose()?;
        let base_dir = urdf.parent().unwrap_or(Path::new("."));
        Self::build(
            &urdf_text,
            &urdf.display().to_string(),
            srdf_text
                .as_deref()
                .zip(srdf.map(|p| p.display().to_string())),
            base_dir,
            options,
        )
    }

    /// Loads URDF (and optionally SRDF) text. Relative mesh paths are resolved against the current
    /// directory; errors name the sources `<URDF string>` and `<SRDF string>`.
    pub fn from_urdf_str(
        urdf: &str,
        srdf: Option<&str>,
        options: &LoadOptions,
    ) -> Result<Self, ModelError> {
        Self::build(
            urdf,
            "<URDF string>",
            srdf.map(|s| (s, "<SRDF string>".to_owned())),
            Path::new("."),
            options,
        )
    }

    /// Loading as a chain of steps; each step's module says what it checks.
    fn build(
        urdf_text: &str,
        urdf_name: &str,
        srdf: Option<(&str, String)>,
        base_dir: &Path,
        options: &LoadOptions,
    ) -> Result<Self, ModelError> {
        let doc = UrdfDocument::parse(urdf_text, urdf_name)?;
        let srdf = match &srdf {
            Some((text, name)) => Some(Srdf::parse(text, name)?),
            None => None,
        };
        let tree = UrdfTree::build(&doc)?;
        let (base, urdf_base_joint, mut warnings) = base::planar_base(&doc, &tree, srdf.as_ref())?;
        if let Some(srdf) = &srdf {
            warnings.extend(srdf.warnings.iter().cloned());
        }
        let (mut joints, model_joint_of) = joints::model_joints(&doc, &tree, urdf_base_joint)?;
        let actuated = joints::actuated_joints(&doc, &joints, &model_joint_of);
        let links = tree.links(&doc, &model_joint_of);
        let link_index: HashMap<String, usize> = links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.clone(), i))
            .collect();

        // Groups and the order of the state's joints read the joints; numbering writes them.
        let (drafts, planning, state_joints) = {
            let joint_index = tree::joint_index(&joints);
            let is_actuated = |name: &str| {
                joint_index
                    .get(name)
                    .is_some_and(|&k| actuated.contains(&k))
            };
            let context = GroupContext {
                links: &links,
                joints: &joints,
                link_index: &link_index,
                base: &base,
                is_actuated: &is_actuated,
            };
            let drafts = groups::draft_groups(srdf.as_ref(), &context)?;
            let planning = groups::planning_group_names(&drafts, options)?;
            let state_joints = layout::state_joints(&drafts, &planning, &joint_index, &actuated);
            (drafts, planning, state_joints)
        };
        let variables = layout::number_variables(&mut joints, &state_joints);
        let variable_index = layout::variable_index(&variables);
        mimic::resolve_mimics(&doc, &model_joint_of, &mut joints)?;
        let groups = groups::number_groups(drafts, &planning, &base, &variable_index);

        let mut model = RobotModel {
            name: doc.robot.name.clone(),
            links,
            joints,
            base,
            variables,
            groups,
            named_poses: Vec::new(),
            link_index,
            variable_index,
            collision: CollisionModel::default(),
            warnings,
        };
        if let Some(srdf) = &srdf {
            model.named_poses = poses::named_poses_from_srdf(&model, srdf)?;
        }
        let (collision, mesh_warnings) = CollisionModel::build(
            &model,
            &doc,
            &tree.model_index,
            srdf.as_ref(),
            base_dir,
            options,
        )?;
        model.collision = collision;
        model.warnings.extend(mesh_warnings);
        Ok(model)
    }

    /// The robot's name from the URDF.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Links in depth-first order from the root (the order of [`crate::LinkPoses`]).
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// Index of the link called `name`.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.link_index.get(name).copied()
    }

    /// Every non-base joint (fixed ones included) in URDF order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The planar base joint.
    pub fn base(&self) -> &BaseJoint {
        &self.base
    }

    /// The full state's variables, in state order.
    pub fn variables(&self) -> &[StateVariable] {
        &self.variables
    }

    /// Length of the full state.
    pub fn state_dim(&self) -> usize {
        self.variables.len()
    }

    /// Names of the actuated joints in state order: `joint_names()[i]` is state index
    /// `BASE_DOF + i`.
    pub fn joint_names(&self) -> Vec<&str> {
        self.variables[BASE_DOF..]
            .iter()
            .map(|v| v.name.as_str())
            .collect()
    }

    /// Index into the full state of a joint or base variable (`base_x`, `base_y`, `base_theta`).
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.variable_index.get(name).copied()
    }

    /// Limits of every state variable (`None` where unbounded), in state order.
    pub fn limits(&self) -> Vec<Option<Bounds>> {
        self.variables.iter().map(|v| v.bounds).collect()
    }

    /// Every joint group (SRDF groups, or the PR2 defaults), the base group included.
    pub fn groups(&self) -> &[GroupJoints] {
        &self.groups
    }

    /// The group called `name`.
    pub fn group(&self, name: &str) -> Option<&GroupJoints> {
        self.groups.iter().find(|g| g.name == name)
    }

    /// The planning groups in state order.
    pub fn planning_groups(&self) -> impl Iterator<Item = &GroupJoints> {
        self.groups.iter().filter(|g| g.planning)
    }

    /// Every named pose from the SRDF.
    pub fn named_poses(&self) -> &[NamedPose] {
        &self.named_poses
    }

    /// The values (group order) of pose `name` of `group`.
    pub fn named_pose(&self, group: &str, name: &str) -> Option<Vec<f64>> {
        self.named_poses
            .iter()
            .find(|p| p.group == group && p.name == name)
            .map(|p| p.values.clone())
    }

    /// Writes pose `name` of `group` into the matching entries of `state`.
    pub fn apply_named_pose(
        &self,
        state: &mut [f64],
        group: &str,
        name: &str,
    ) -> Result<(), ModelError> {
        self.check_length(state)?;
        let joint_group = self
            .group(group)
            .ok_or_else(|| ModelError::UnknownGroup(group.to_owned()))?;
        let pose = self
            .named_poses
            .iter()
            .find(|p| p.group == group && p.name == name)
            .ok_or_else(|| ModelError::UnknownGroup(format!("{group} (pose '{name}')")))?;
        for (&v, &value) in joint_group.variables.iter().zip(&pose.values) {
            state[v] = value;
        }
        Ok(())
    }

    /// Warnings from loading (e.g. missing meshes replaced by primitives).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The default state: base at the origin, every joint at 0 (or the nearest limit to 0).
    pub fn default_state(&self) -> Vec<f64> {
        self.variables
            .iter()
            .map(|v| v.bounds.map_or(0.0, |b| b.clamp(0.0)))
            .collect()
    }

    pub(crate) fn check_length(&self, state: &[f64]) -> Result<(), ModelError> {
        if state.len() == self.variables.len() {
            Ok(())
        } else {
            Err(ModelError::StateLength {
                expected: self.variables.len(),
                actual: state.len(),
            })
        }
    }

    /// Checks a state's length, that every value is finite and within its limits.
    pub fn check_state(&self, state: &[f64]) -> Result<(), ModelError> {
        self.check_length(state)?;
        for (variable, &value) in self.variables.iter().zip(state) {
            let bounds = variable.bounds.unwrap_or(Bounds {
                lower: f64::NEG_INFINITY,
                upper: f64::INFINITY,
            });
            if !value.is_finite() || !bounds.contains(value) {
                return Err(ModelError::OutOfLimits {
                    joint: variable.name.clone(),
                    value,
                    lower: bounds.lower,
                    upper: bounds.upper,
                });
            }
        }
        Ok(())
    }

    /// Whether `state` passes [`RobotModel::check_state`], without building the error (the
    /// validity checks' hot path).
    pub fn state_in_limits(&self, state: &[f64]) -> bool {
        state.len() == self.variables.len()
            && self.variables.iter().zip(state).all(|(variable, &value)| {
                value.is_finite() && variable.bounds.is_none_or(|b| b.contains(value))
            })
    }

    /// Links whose pose depends on any of the given state variables (a joint moves its child's
    /// whole subtree; the base variables move every link below the base link). Sorted.
    pub fn links_moved_by(&self, variables: &[usize]) -> Vec<usize> {
        let mut moved = vec![false; self.links.len()];
        for (i, link) in self.links.iter().enumerate() {
            let depends = if i == self.base.link {
                variables.iter().any(|&v| v < BASE_DOF)
            } else {
                link.parent_joint
                    .is_some_and(|j| match self.joints[j].value {
                        JointValue::Variable(v) | JointValue::Mimic { variable: v, .. } => {
                            variables.contains(&v)
                        }
                        JointValue::Fixed => false,
                    })
            };
            if depends {
                moved[i..link.subtree_end]
                    .iter_mut()
                    .for_each(|m| *m = true);
            }
        }
        (0..self.links.len()).filter(|&i| moved[i]).collect()
    }
}
