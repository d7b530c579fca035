//! The robot model: kinematic tree, state layout, joint groups, named poses.

use crate::collision::CollisionModel;
use crate::error::{ModelError, SourceLocation};
use crate::srdf::Srdf;
use crate::urdf::UrdfDocument;
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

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

/// The planar base joint (virtual, or a URDF planar joint below the root).
#[derive(Debug, Clone, PartialEq)]
pub struct BaseJoint {
    /// Its name (`world_joint` for the PR2).
    pub name: String,
    /// The link the base variables move.
    pub link: usize,
    /// Pose of the base frame in the parent link (identity for a virtual joint).
    pub origin: Isometry3<f64>,
}

/// A named set of joints (and the base) with their state indices.
#[derive(Debug, Clone, PartialEq)]
pub struct JointGroup {
    /// The group's name.
    pub name: String,
    /// Joint names; the base joint's name stands for the three base variables.
    pub joints: Vec<String>,
    /// Indices into the full state, in group order.
    pub variables: Vec<usize>,
    /// Whether this is one of the planning groups (the paper's joint groups).
    pub planning: bool,
}

impl JointGroup {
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
    pub(crate) groups: Vec<JointGroup>,
    pub(crate) named_poses: Vec<NamedPose>,
    pub(crate) link_index: HashMap<String, usize>,
    pub(crate) variable_index: HashMap<String, usize>,
    pub(crate) collision: CollisionModel,
    pub(crate) warnings: Vec<String>,
}

pub(crate) fn urdf_pose(pose: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = pose.xyz.0;
    let [roll, pitch, yaw] = pose.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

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

/// Group membership before variables are numbered: joint names, the base as its joint name.
struct GroupDraft {
    name: String,
    joints: Vec<String>,
}

impl RobotModel {
    /// Loads a URDF file and optionally an SRDF file. Relative mesh paths are resolved against the
    /// URDF's directory.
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
        let urdf_text = read(urdf)?;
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
        let robot = &doc.robot;

        // Links and their parent joints.
        let urdf_link_index: HashMap<&str, usize> = robot
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        let mut parent_joint_of: Vec<Option<usize>> = vec![None; robot.links.len()];
        let mut children_of: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
        for (j, joint) in robot.joints.iter().enumerate() {
            let lookup = |name: &str| {
                urdf_link_index
                    .get(name)
                    .copied()
                    .ok_or_else(|| ModelError::MissingLink {
                        joint: joint.name.clone(),
                        link: name.to_owned(),
                        at: doc.joint_at(&joint.name),
                    })
            };
            let parent = lookup(&joint.parent.link)?;
            let child = lookup(&joint.child.link)?;
            if let Some(first) = parent_joint_of[child] {
                return Err(ModelError::MultipleParents {
                    link: joint.child.link.clone(),
                    first: robot.joints[first].name.clone(),
                    second: joint.name.clone(),
                    at: doc.joint_at(&joint.name),
                });
            }
            parent_joint_of[child] = Some(j);
            children_of[parent].push(j);
        }
        let roots: Vec<usize> = (0..robot.links.len())
            .filter(|&l| parent_joint_of[l].is_none())
            .collect();
        if roots.is_empty() && !robot.links.is_empty() {
            return Err(ModelError::KinematicCycle {
                file: doc.file.clone(),
                links: robot.links.iter().map(|l| l.name.clone()).collect(),
            });
        }
        if roots.len() != 1 {
            return Err(ModelError::RootCount {
                file: doc.file.clone(),
                roots: roots.iter().map(|&l| robot.links[l].name.clone()).collect(),
            });
        }
        let root = roots[0];

        // Depth-first order from the root; links never reached hang below a cycle.
        let mut order: Vec<usize> = Vec::with_capacity(robot.links.len());
        let mut new_index = vec![usize::MAX; robot.links.len()];
        let mut subtree_end = vec![0usize; robot.links.len()];
        // (urdf link, whether its subtree is finished)
        let mut stack = vec![(root, false)];
        while let Some((link, done)) = stack.pop() {
            if done {
                subtree_end[new_index[link]] = order.len();
                continue;
            }
            new_index[link] = order.len();
            order.push(link);
            stack.push((link, true));
            for &j in children_of[link].iter().rev() {
                stack.push((urdf_link_index[robot.joints[j].child.link.as_str()], false));
            }
        }
        if order.len() != robot.links.len() {
            return Err(ModelError::KinematicCycle {
                file: doc.file.clone(),
                links: (0..robot.links.len())
                    .filter(|&l| new_index[l] == usize::MAX)
                    .map(|l| robot.links[l].name.clone())
                    .collect(),
            });
        }

        // The base: an SRDF virtual joint at the root, or a URDF planar/floating joint below it.
        let mut base = BaseJoint {
            name: DEFAULT_BASE_JOINT.to_owned(),
            link: 0,
            origin: Isometry3::identity(),
        };
        let mut urdf_base_joint: Option<usize> = None;
        for (j, joint) in robot.joints.iter().enumerate() {
            if matches!(
                joint.joint_type,
                urdf_rs::JointType::Planar | urdf_rs::JointType::Floating
            ) {
                let at = doc.joint_at(&joint.name);
                let kind = joint_kind_name(&joint.joint_type).to_owned();
                if urdf_link_index[joint.parent.link.as_str()] != root || urdf_base_joint.is_some()
                {
                    return Err(ModelError::UnsupportedJoint {
                        joint: joint.name.clone(),
                        kind,
                        reason: "only one planar or floating joint, directly below the root link, is allowed (it becomes the planar base)",
                        at,
                    });
                }
                urdf_base_joint = Some(j);
                base = BaseJoint {
                    name: joint.name.clone(),
                    link: new_index[urdf_link_index[joint.child.link.as_str()]],
                    origin: urdf_pose(&joint.origin),
                };
            } else if joint.joint_type == urdf_rs::JointType::Spherical {
                return Err(ModelError::UnsupportedJoint {
                    joint: joint.name.clone(),
                    kind: "spherical".to_owned(),
                    reason: "only revolute, continuous, prismatic and fixed joints are supported",
                    at: doc.joint_at(&joint.name),
                });
            }
        }
        if let Some(srdf) = &srdf
            && let Some(virtual_joint) = srdf.virtual_joints.first()
        {
            if virtual_joint.kind != "planar" {
                return Err(ModelError::BadSrdf {
                    element: "virtual_joint".to_owned(),
                    problem: format!(
                        "type '{}' is not supported: the base is planar",
                        virtual_joint.kind
                    ),
                    at: virtual_joint.at.clone(),
                });
            }
            if virtual_joint.child_link != robot.links[root].name || urdf_base_joint.is_some() {
                return Err(ModelError::BadSrdf {
                    element: "virtual_joint".to_owned(),
                    problem: format!(
                        "child_link '{}' must be the URDF root link '{}', and the URDF must not have its own planar base",
                        virtual_joint.child_link, robot.links[root].name
                    ),
                    at: virtual_joint.at.clone(),
                });
            }
            base.name = virtual_joint.name.clone();
        }

        // Joints in URDF order with their kinds, limits and axes; values are filled in below.
        let mut joints: Vec<Joint> = Vec::new();
        let mut joint_of_urdf: Vec<Option<usize>> = vec![None; robot.joints.len()];
        for (j, joint) in robot.joints.iter().enumerate() {
            if Some(j) == urdf_base_joint {
                continue;
            }
            let at = doc.joint_at(&joint.name);
            let kind = match joint.joint_type {
                urdf_rs::JointType::Revolute => JointKind::Revolute,
                urdf_rs::JointType::Continuous => JointKind::Continuous,
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                _ => JointKind::Fixed,
            };
            let bounds = match kind {
                JointKind::Revolute | JointKind::Prismatic => {
                    let (lower, upper) = (joint.limit.lower, joint.limit.upper);
                    if !(lower.is_finite() && upper.is_finite() && lower <= upper) {
                        return Err(ModelError::BadJoint {
                            joint: joint.name.clone(),
                            problem: format!("limits [{lower}, {upper}] are not a finite interval"),
                            at,
                        });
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
                    return Err(ModelError::BadJoint {
                        joint: joint.name.clone(),
                        problem: format!("axis {:?} has no direction", joint.axis.xyz.0),
                        at,
                    });
                }
            };
            let origin = urdf_pose(&joint.origin);
            if !origin
                .translation
                .vector
                .iter()
                .chain(origin.rotation.coords.iter())
                .all(|v| v.is_finite())
            {
                return Err(ModelError::BadJoint {
                    joint: joint.name.clone(),
                    problem: "origin is not finite".to_owned(),
                    at,
                });
            }
            joint_of_urdf[j] = Some(joints.len());
            joints.push(Joint {
                name: joint.name.clone(),
                kind,
                parent_link: new_index[urdf_link_index[joint.parent.link.as_str()]],
                child_link: new_index[urdf_link_index[joint.child.link.as_str()]],
                origin,
                axis,
                bounds,
                value: JointValue::Fixed,
            });
        }
        let joint_index: HashMap<&str, usize> = joints
            .iter()
            .enumerate()
            .map(|(i, j)| (j.name.as_str(), i))
            .collect();
        let is_mimic = |j: usize| robot.joints[j].mimic.is_some();
        // Actuated, independent joints in URDF order.
        let actuated: Vec<usize> = (0..robot.joints.len())
            .filter(|&j| !is_mimic(j))
            .filter_map(|j| joint_of_urdf[j])
            .filter(|&k| joints[k].kind != JointKind::Fixed)
            .collect();
        let is_actuated_name = |name: &str| {
            joint_index
                .get(name)
                .is_some_and(|&k| actuated.contains(&k))
        };

        let links: Vec<Link> = order
            .iter()
            .enumerate()
            .map(|(i, &l)| Link {
                name: robot.links[l].name.clone(),
                parent: parent_joint_of[l]
                    .map(|j| new_index[urdf_link_index[robot.joints[j].parent.link.as_str()]]),
                parent_joint: parent_joint_of[l].and_then(|j| joint_of_urdf[j]),
                subtree_end: subtree_end[i],
            })
            .collect();
        let link_index: HashMap<String, usize> = links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.clone(), i))
            .collect();

        // Groups as joint-name lists.
        let mut drafts: Vec<GroupDraft> = Vec::new();
        match &srdf {
            Some(srdf) => {
                let mut resolved: HashMap<String, Vec<String>> = HashMap::new();
                for group in &srdf.groups {
                    let joints_of = resolve_group(
                        &group.name,
                        srdf,
                        &links,
                        &joints,
                        &link_index,
                        &base,
                        &is_actuated_name,
                        &mut resolved,
                        &mut Vec::new(),
                    )?;
                    drafts.push(GroupDraft {
                        name: group.name.clone(),
                        joints: joints_of,
                    });
                }
                if !drafts.iter().any(|g| g.name == "base") {
                    drafts.insert(
                        0,
                        GroupDraft {
                            name: "base".to_owned(),
                            joints: vec![base.name.clone()],
                        },
                    );
                }
            }
            None => {
                drafts.push(GroupDraft {
                    name: "base".to_owned(),
                    joints: vec![base.name.clone()],
                });
                for (name, members) in [
                    ("left_arm", &PR2_LEFT_ARM[..]),
                    ("right_arm", &PR2_RIGHT_ARM[..]),
                    ("torso", &["torso_lift_joint"][..]),
                ] {
                    if members.iter().all(|m| is_actuated_name(m)) {
                        drafts.push(GroupDraft {
                            name: name.to_owned(),
                            joints: members.iter().map(|m| m.to_string()).collect(),
                        });
                    }
                }
            }
        }

        // Planning groups, then the state layout.
        let planning: Vec<String> = match &options.planning_groups {
            Some(names) => {
                for name in names {
                    if !drafts.iter().any(|g| &g.name == name) {
                        return Err(ModelError::UnknownGroup(name.clone()));
                    }
                }
                names.clone()
            }
            None => DEFAULT_PLANNING_GROUPS
                .iter()
                .filter(|name| drafts.iter().any(|g| g.name == **name))
                .map(|name| name.to_string())
                .collect(),
        };
        let mut state_joints: Vec<usize> = Vec::new();
        for name in &planning {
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
        for &k in &actuated {
            if !state_joints.contains(&k) {
                state_joints.push(k);
            }
        }
        let mut variables: Vec<StateVariable> = BASE_VARIABLES
            .iter()
            .map(|name| StateVariable {
                name: name.to_string(),
                kind: JointKind::Planar,
                bounds: None,
                wraps: *name == "base_theta",
            })
            .collect();
        for &k in &state_joints {
            let joint = &mut joints[k];
            joint.value = JointValue::Variable(variables.len());
            variables.push(StateVariable {
                name: joint.name.clone(),
                kind: joint.kind,
                bounds: joint.bounds,
                wraps: joint.kind == JointKind::Continuous,
            });
        }
        let variable_index: HashMap<String, usize> = variables
            .iter()
            .enumerate()
            .map(|(i, v)| (v.name.clone(), i))
            .collect();

        // Mimic joints, possibly mimicking other mimic joints (composed; loops are errors).
        for (j, joint) in robot.joints.iter().enumerate() {
            let (Some(k), Some(_)) = (joint_of_urdf[j], &joint.mimic) else {
                continue;
            };
            if joints[k].kind == JointKind::Fixed {
                continue;
            }
            let (mut multiplier, mut offset) = (1.0, 0.0);
            let mut current = j;
            let mut hops = 0;
            let variable = loop {
                let Some(mimic) = &robot.joints[current].mimic else {
                    match joint_of_urdf[current].map(|c| joints[c].value) {
                        Some(JointValue::Variable(v)) => break v,
                        _ => {
                            return Err(ModelError::BadMimic {
                                joint: joint.name.clone(),
                                target: robot.joints[current].name.clone(),
                                at: doc.joint_at(&joint.name),
                            });
                        }
                    }
                };
                let target = robot.joints.iter().position(|t| t.name == mimic.joint);
                hops += 1;
                match target {
                    Some(t) if hops <= robot.joints.len() => {
                        let m = mimic.multiplier.unwrap_or(1.0);
                        // v_joint = M·v_current + O and v_current = m·v_target + o.
                        offset += multiplier * mimic.offset.unwrap_or(0.0);
                        multiplier *= m;
                        current = t;
                    }
                    _ => {
                        return Err(ModelError::BadMimic {
                            joint: joint.name.clone(),
                            target: mimic.joint.clone(),
                            at: doc.joint_at(&joint.name),
                        });
                    }
                }
            };
            joints[k].value = JointValue::Mimic {
                variable,
                multiplier,
                offset,
            };
        }

        let groups: Vec<JointGroup> = drafts
            .into_iter()
            .map(|draft| {
                let mut group_variables = Vec::new();
                for joint in &draft.joints {
                    if *joint == base.name {
                        group_variables.extend(0..BASE_DOF);
                    } else if let Some(&v) = variable_index.get(joint.as_str()) {
                        group_variables.push(v);
                    }
                }
                JointGroup {
                    planning: planning.contains(&draft.name),
                    name: draft.name,
                    joints: draft.joints,
                    variables: group_variables,
                }
            })
            .collect();

        let mut model = RobotModel {
            name: robot.name.clone(),
            links,
            joints,
            base,
            variables,
            groups,
            named_poses: Vec::new(),
            link_index,
            variable_index,
            collision: CollisionModel::default(),
            warnings: Vec::new(),
        };

        if let Some(srdf) = &srdf {
            model.named_poses = named_poses_from_srdf(&model, srdf)?;
        }
        let (collision, warnings) =
            CollisionModel::build(&model, &doc, &new_index, srdf.as_ref(), base_dir, options)?;
        model.collision = collision;
        model.warnings = warnings;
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
    pub fn groups(&self) -> &[JointGroup] {
        &self.groups
    }

    /// The group called `name`.
    pub fn group(&self, name: &str) -> Option<&JointGroup> {
        self.groups.iter().find(|g| g.name == name)
    }

    /// The planning groups in state order.
    pub fn planning_groups(&self) -> impl Iterator<Item = &JointGroup> {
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

/// Joint names of SRDF group `name`, resolving chains, links and nested groups.
#[allow(clippy::too_many_arguments)] // reason: a recursive helper over the loader's local tables.
fn resolve_group(
    name: &str,
    srdf: &Srdf,
    links: &[Link],
    joints: &[Joint],
    link_index: &HashMap<String, usize>,
    base: &BaseJoint,
    is_actuated: &dyn Fn(&str) -> bool,
    resolved: &mut HashMap<String, Vec<String>>,
    visiting: &mut Vec<String>,
) -> Result<Vec<String>, ModelError> {
    if let Some(done) = resolved.get(name) {
        return Ok(done.clone());
    }
    let group = srdf
        .groups
        .iter()
        .find(|g| g.name == name)
        .ok_or_else(|| ModelError::UnknownGroup(name.to_owned()))?;
    if visiting.iter().any(|v| v == name) {
        return Err(ModelError::GroupCycle {
            group: name.to_owned(),
            at: group.at.clone(),
        });
    }
    visiting.push(name.to_owned());
    let mut members: Vec<String> = Vec::new();
    let add = |joint: &str, members: &mut Vec<String>| {
        if !members.iter().any(|m| m == joint) {
            members.push(joint.to_owned());
        }
    };
    let unknown = |kind: &'static str, what: &str, at: &SourceLocation| ModelError::SrdfUnknown {
        group: name.to_owned(),
        kind,
        name: what.to_owned(),
        at: at.clone(),
    };
    for (base_link, tip_link, at) in &group.chains {
        let base = *link_index
            .get(base_link)
            .ok_or_else(|| unknown("link", base_link, at))?;
        let tip = *link_index
            .get(tip_link)
            .ok_or_else(|| unknown("link", tip_link, at))?;
        let mut chain = Vec::new();
        let mut current = tip;
        while current != base {
            let Some(parent) = links[current].parent else {
                return Err(ModelError::BrokenChain {
                    group: name.to_owned(),
                    base: base_link.clone(),
                    tip: tip_link.clone(),
                    at: at.clone(),
                });
            };
            if let Some(j) = links[current].parent_joint {
                chain.push(j);
            }
            current = parent;
        }
        for &j in chain.iter().rev() {
            if is_actuated(&joints[j].name) {
                add(&joints[j].name, &mut members);
            }
        }
    }
    for (joint, at) in &group.joints {
        if *joint == base.name {
            add(joint, &mut members);
        } else if joints.iter().any(|j| &j.name == joint) {
            if is_actuated(joint) {
                add(joint, &mut members);
            }
        } else {
            return Err(unknown("joint", joint, at));
        }
    }
    for (link, at) in &group.links {
        let l = *link_index
            .get(link)
            .ok_or_else(|| unknown("link", link, at))?;
        if let Some(j) = links[l].parent_joint {
            if is_actuated(&joints[j].name) {
                add(&joints[j].name, &mut members);
            }
        } else if l == base.link {
            add(&base.name, &mut members);
        }
    }
    for (subgroup, at) in &group.subgroups {
        if !srdf.groups.iter().any(|g| &g.name == subgroup) {
            return Err(unknown("group", subgroup, at));
        }
        let inner = resolve_group(
            subgroup,
            srdf,
            links,
            joints,
            link_index,
            base,
            is_actuated,
            resolved,
            visiting,
        )?;
        for joint in &inner {
            add(joint, &mut members);
        }
    }
    visiting.pop();
    resolved.insert(name.to_owned(), members.clone());
    Ok(members)
}

fn named_poses_from_srdf(model: &RobotModel, srdf: &Srdf) -> Result<Vec<NamedPose>, ModelError> {
    let mut poses = Vec::new();
    for state in &srdf.group_states {
        let group = model
            .group(&state.group)
            .ok_or_else(|| ModelError::SrdfUnknown {
                group: state.group.clone(),
                kind: "group",
                name: state.group.clone(),
                at: state.at.clone(),
            })?;
        let defaults = model.default_state();
        let mut values: Vec<f64> = group.variables.iter().map(|&v| defaults[v]).collect();
        for (joint, value, at) in &state.values {
            let v = model
                .joint_index(joint)
                .ok_or_else(|| ModelError::SrdfUnknown {
                    group: state.group.clone(),
                    kind: "joint",
                    name: joint.clone(),
                    at: at.clone(),
                })?;
            let position = group
                .variables
                .iter()
                .position(|&g| g == v)
                .ok_or_else(|| ModelError::BadSrdf {
                    element: "group_state".to_owned(),
                    problem: format!("joint '{joint}' is not in group '{}'", state.group),
                    at: at.clone(),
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
                    at: at.clone(),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A two-link arm on a base: `base` → (revolute `j1`, z) → `a` → (prismatic `j2`, x) → `b`.
    fn arm(extra: &str) -> String {
        format!(
            r#"<robot name="arm">
  <link name="base"/>
  <link name="a"/>
  <link name="b"/>
  <joint name="j1" type="revolute">
    <origin xyz="0 0 1"/><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="prismatic">
    <origin xyz="0.5 0 0"/><parent link="a"/><child link="b"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.2" effort="1" velocity="1"/>
  </joint>
  {extra}
</robot>"#
        )
    }

    fn load(urdf: &str) -> Result<RobotModel, ModelError> {
        RobotModel::from_urdf_str(urdf, None, &LoadOptions::default())
    }

    #[test]
    fn state_layout_is_base_then_urdf_order_without_groups() {
        let model = load(&arm("")).expect("valid URDF");
        let names: Vec<&str> = model.variables().iter().map(|v| v.name.as_str()).collect();
        assert_eq!(names, ["base_x", "base_y", "base_theta", "j1", "j2"]);
        assert_eq!(model.joint_names(), ["j1", "j2"]);
        assert_eq!(model.joint_index("j2"), Some(4));
        assert_eq!(model.joint_index("base_theta"), Some(2));
        assert_eq!(
            model.limits()[4],
            Some(Bounds {
                lower: 0.0,
                upper: 0.2
            })
        );
        assert_eq!(model.limits()[0], None);
        let groups: Vec<&str> = model.groups().iter().map(|g| g.name.as_str()).collect();
        assert_eq!(groups, ["base"], "no PR2 joints, so only the base group");
        assert_eq!(model.group("base").map(JointGroup::dim), Some(3));
    }

    #[test]
    fn missing_link_is_named_with_line() {
        let urdf =
            arm(r#"<joint name="j3" type="fixed"><parent link="b"/><child link="ghost"/></joint>"#);
        let err = load(&urdf).expect_err("missing link must fail");
        assert!(
            matches!(&err, ModelError::MissingLink { joint, link, at } if joint == "j3" && link == "ghost" && at.line == 13),
            "{err}"
        );
    }

    #[test]
    fn second_parent_is_rejected() {
        let urdf =
            arm(r#"<joint name="j3" type="fixed"><parent link="a"/><child link="b"/></joint>"#);
        assert!(matches!(
            load(&urdf),
            Err(ModelError::MultipleParents { .. })
        ));
    }

    #[test]
    fn cycle_is_rejected() {
        let urdf = r#"<robot name="c">
  <link name="root"/><link name="x"/><link name="y"/>
  <joint name="rx" type="fixed"><parent link="root"/><child link="root"/></joint>
</robot>"#;
        // root is its own parent: no root at all among {root}, and x, y are roots.
        assert!(load(urdf).is_err());
        let urdf = r#"<robot name="c">
  <link name="root"/><link name="x"/><link name="y"/>
  <joint name="rx" type="fixed"><parent link="root"/><child link="x"/></joint>
  <joint name="xy" type="fixed"><parent link="x"/><child link="y"/></joint>
  <joint name="yx" type="fixed"><parent link="y"/><child link="root"/></joint>
</robot>"#;
        assert!(matches!(load(urdf), Err(ModelError::KinematicCycle { .. })));
    }

    #[test]
    fn cycle_below_a_root_is_rejected() {
        let urdf = r#"<robot name="c">
  <link name="root"/><link name="x"/><link name="y"/>
  <joint name="xy" type="fixed"><parent link="x"/><child link="y"/></joint>
  <joint name="yx" type="fixed"><parent link="y"/><child link="x"/></joint>
</robot>"#;
        let err = load(urdf).expect_err("cycle must fail");
        assert!(
            matches!(&err, ModelError::KinematicCycle { links, .. } if links.len() == 2),
            "{err}"
        );
    }

    #[test]
    fn two_roots_are_rejected() {
        let urdf = r#"<robot name="r"><link name="a"/><link name="b"/></robot>"#;
        assert!(matches!(load(urdf), Err(ModelError::RootCount { roots, .. }) if roots.len() == 2));
    }

    #[test]
    fn planar_joint_below_root_becomes_the_base() {
        let urdf = r#"<robot name="p">
  <link name="world"/><link name="body"/>
  <joint name="floor" type="planar"><origin xyz="0 0 0.1"/><parent link="world"/><child link="body"/><axis xyz="0 0 1"/></joint>
</robot>"#;
        let model = load(urdf).expect("planar base");
        assert_eq!(model.base().name, "floor");
        assert_eq!(
            model.group("base").map(|g| g.joints.clone()),
            Some(vec!["floor".to_owned()])
        );
        let pose = model.link_pose_in(&[1.0, 2.0, 0.0], "body").expect("fk");
        assert!((pose.translation.vector - Vector3::new(1.0, 2.0, 0.1)).norm() < 1e-12);
    }

    #[test]
    fn planar_joint_elsewhere_is_unsupported() {
        let urdf = arm(
            r#"<link name="c"/><joint name="jp" type="planar"><parent link="b"/><child link="c"/></joint>"#,
        );
        let err = load(&urdf).expect_err("planar mid-chain must fail");
        assert!(
            matches!(&err, ModelError::UnsupportedJoint { joint, .. } if joint == "jp"),
            "{err}"
        );
    }

    #[test]
    fn bad_limits_and_zero_axis_are_rejected() {
        let urdf = arm("").replace(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#);
        assert!(matches!(load(&urdf), Err(ModelError::BadJoint { joint, .. }) if joint == "j1"));
        let urdf = arm("").replace(r#"<axis xyz="1 0 0"/>"#, r#"<axis xyz="0 0 0"/>"#);
        assert!(matches!(load(&urdf), Err(ModelError::BadJoint { joint, .. }) if joint == "j2"));
    }

    #[test]
    fn mimic_joints_follow_their_joint_and_are_not_in_the_state() {
        let urdf = arm(r#"<link name="c"/>
  <joint name="jm" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/>
    <limit lower="-5" upper="5" effort="1" velocity="1"/><mimic joint="j1" multiplier="2" offset="0.5"/></joint>"#);
        let model = load(&urdf).expect("mimic");
        assert_eq!(model.state_dim(), 5);
        let jm = model.joints().iter().find(|j| j.name == "jm").expect("jm");
        assert_eq!(
            jm.value,
            JointValue::Mimic {
                variable: 3,
                multiplier: 2.0,
                offset: 0.5
            }
        );
        let bad = arm(r#"<link name="c"/>
  <joint name="jm" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/>
    <limit lower="-5" upper="5" effort="1" velocity="1"/><mimic joint="nope"/></joint>"#);
        assert!(matches!(load(&bad), Err(ModelError::BadMimic { target, .. }) if target == "nope"));
    }

    #[test]
    fn urdf_errors_pass_through_with_file_name() {
        let err = load(r#"<robot name="r"><joint name="j" type="revolute"/></robot>"#)
            .expect_err("invalid");
        assert!(
            matches!(&err, ModelError::Urdf { file, .. } if file == "<URDF string>"),
            "{err}"
        );
    }

    const ARM_SRDF: &str = r#"<robot name="arm">
  <virtual_joint name="world_joint" type="planar" parent_frame="odom" child_link="base"/>
  <group name="arm"><chain base_link="base" tip_link="b"/></group>
  <group name="tip"><link name="b"/></group>
  <group name="all"><group name="arm"/><joint name="world_joint"/></group>
  <group_state name="home" group="arm"><joint name="j1" value="0.5"/></group_state>
</robot>"#;

    #[test]
    fn srdf_groups_chains_links_nesting_and_poses() {
        let options = LoadOptions {
            planning_groups: Some(vec!["base".into(), "tip".into(), "arm".into()]),
            ..LoadOptions::default()
        };
        let model = RobotModel::from_urdf_str(&arm(""), Some(ARM_SRDF), &options).expect("valid");
        // Planning group order decides the state order: tip (j2) before arm's remaining j1.
        assert_eq!(model.joint_names(), ["j2", "j1"]);
        let arm_group = model.group("arm").expect("arm");
        assert_eq!(arm_group.joints, ["j1", "j2"]);
        assert_eq!(arm_group.variables, [4, 3]);
        let all = model.group("all").expect("all");
        assert_eq!(all.dim(), 5);
        assert!(!all.planning);
        assert!(
            model.group("base").is_some_and(|g| g.planning),
            "base group is added when the SRDF has none"
        );
        assert_eq!(model.named_pose("arm", "home"), Some(vec![0.5, 0.0]));
        assert_eq!(model.named_pose("arm", "away"), None);
        let mut state = model.default_state();
        model
            .apply_named_pose(&mut state, "arm", "home")
            .expect("pose");
        assert_eq!(state[4], 0.5);
    }

    #[test]
    fn srdf_reference_errors() {
        let load_srdf =
            |srdf: &str| RobotModel::from_urdf_str(&arm(""), Some(srdf), &LoadOptions::default());
        let unknown = r#"<robot name="arm"><group name="g"><joint name="nope"/></group></robot>"#;
        assert!(matches!(
            load_srdf(unknown),
            Err(ModelError::SrdfUnknown { kind: "joint", .. })
        ));
        let broken = r#"<robot name="arm"><group name="g"><chain base_link="b" tip_link="a"/></group></robot>"#;
        assert!(matches!(
            load_srdf(broken),
            Err(ModelError::BrokenChain { .. })
        ));
        let cycle = r#"<robot name="arm"><group name="g"><group name="h"/></group><group name="h"><group name="g"/></group></robot>"#;
        assert!(matches!(
            load_srdf(cycle),
            Err(ModelError::GroupCycle { .. })
        ));
        let outside = r#"<robot name="arm"><group name="g"><joint name="j1"/></group>
<group_state name="p" group="g"><joint name="j1" value="3"/></group_state></robot>"#;
        assert!(matches!(
            load_srdf(outside),
            Err(ModelError::BadSrdf { .. })
        ));
        let floating = r#"<robot name="arm"><virtual_joint name="w" type="floating" parent_frame="o" child_link="base"/></robot>"#;
        assert!(matches!(
            load_srdf(floating),
            Err(ModelError::BadSrdf { .. })
        ));
        let options = LoadOptions {
            planning_groups: Some(vec!["legs".into()]),
            ..LoadOptions::default()
        };
        assert!(
            matches!(RobotModel::from_urdf_str(&arm(""), None, &options), Err(ModelError::UnknownGroup(g)) if g == "legs")
        );
    }

    #[test]
    fn check_state_reports_the_joint() {
        let model = load(&arm("")).expect("valid");
        assert!(model.check_state(&[0.0, 0.0, 0.0, 0.5, 0.1]).is_ok());
        assert!(matches!(
            model.check_state(&[0.0; 4]),
            Err(ModelError::StateLength {
                expected: 5,
                actual: 4
            })
        ));
        let err = model
            .check_state(&[0.0, 0.0, 0.0, 0.5, 0.3])
            .expect_err("out of limits");
        assert!(
            matches!(&err, ModelError::OutOfLimits { joint, .. } if joint == "j2"),
            "{err}"
        );
        assert!(model.check_state(&[f64::NAN, 0.0, 0.0, 0.5, 0.1]).is_err());
    }

    #[test]
    fn links_moved_by_follow_the_tree() {
        let model = load(&arm("")).expect("valid");
        let names = |links: Vec<usize>| {
            links
                .into_iter()
                .map(|l| model.links()[l].name.clone())
                .collect::<Vec<_>>()
        };
        assert_eq!(names(model.links_moved_by(&[4])), ["b"]);
        assert_eq!(names(model.links_moved_by(&[3])), ["a", "b"]);
        assert_eq!(names(model.links_moved_by(&[0])), ["base", "a", "b"]);
    }
}
