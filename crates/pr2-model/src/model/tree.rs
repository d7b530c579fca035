//! The URDF's links as one tree: parent joints, the single root, and the depth-first order in
//! which the model stores its links.

use std::collections::HashMap;

use super::{Joint, Link};
use crate::error::ModelError;
use crate::urdf::UrdfDocument;

/// The URDF's kinematic tree, indexed both ways between URDF order and the model's depth-first
/// order.
pub(super) struct UrdfTree<'a> {
    /// URDF link name → URDF link index.
    link_by_name: HashMap<&'a str, usize>,
    /// Per URDF link, the URDF joint whose child it is (`None` for the root).
    parent_joint_of: Vec<Option<usize>>,
    /// The root's URDF index.
    pub(super) root: usize,
    /// Model link index → URDF link index (depth-first from the root).
    order: Vec<usize>,
    /// URDF link index → model link index.
    pub(super) model_index: Vec<usize>,
    /// Per model link, one past the last link of its subtree.
    subtree_end: Vec<usize>,
}

impl<'a> UrdfTree<'a> {
    /// Connects the links through their joints, finds the one root and orders the links
    /// depth-first. Missing links, second parents, cycles and several roots are errors.
    pub(super) fn build(doc: &'a UrdfDocument) -> Result<Self, ModelError> {
        let robot = &doc.robot;
        let link_by_name: HashMap<&str, usize> = robot
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        let (parent_joint_of, children_of) = connect(doc, &link_by_name)?;
        let root = single_root(doc, &parent_joint_of)?;
        let mut tree = UrdfTree {
            link_by_name,
            parent_joint_of,
            root,
            order: Vec::with_capacity(robot.links.len()),
            model_index: vec![usize::MAX; robot.links.len()],
            subtree_end: vec![0; robot.links.len()],
        };
        tree.order_depth_first(doc, &children_of)?;
        Ok(tree)
    }

    /// The model index of the URDF link named `name` (a name the tree was built from).
    pub(super) fn model_link(&self, name: &str) -> usize {
        self.model_index[self.link_by_name[name]]
    }

    /// Whether the URDF link named `name` (a name the tree was built from) is the root.
    pub(super) fn is_root(&self, name: &str) -> bool {
        self.link_by_name[name] == self.root
    }

    /// Fills `order`, `model_index` and `subtree_end`; links never reached hang below a cycle.
    fn order_depth_first(
        &mut self,
        doc: &UrdfDocument,
        children_of: &[Vec<usize>],
    ) -> Result<(), ModelError> {
        let robot = &doc.robot;
        // (urdf link, whether its subtree is finished)
        let mut stack = vec![(self.root, false)];
        while let Some((link, done)) = stack.pop() {
            if done {
                self.subtree_end[self.model_index[link]] = self.order.len();
                continue;
            }
            self.model_index[link] = self.order.len();
            self.order.push(link);
            stack.push((link, true));
            for &j in children_of[link].iter().rev() {
                stack.push((
                    self.link_by_name[robot.joints[j].child.link.as_str()],
                    false,
                ));
            }
        }
        if self.order.len() != robot.links.len() {
            return Err(ModelError::KinematicCycle {
                file: doc.file.clone(),
                links: (0..robot.links.len())
                    .filter(|&l| self.model_index[l] == usize::MAX)
                    .map(|l| robot.links[l].name.clone())
                    .collect(),
            });
        }
        Ok(())
    }

    /// The model's links in depth-first order; `model_joint_of` maps URDF joints to model joints.
    pub(super) fn links(&self, doc: &UrdfDocument, model_joint_of: &[Option<usize>]) -> Vec<Link> {
        let robot = &doc.robot;
        self.order
            .iter()
            .enumerate()
            .map(|(i, &l)| Link {
                name: robot.links[l].name.clone(),
                parent: self.parent_joint_of[l]
                    .map(|j| self.model_link(robot.joints[j].parent.link.as_str())),
                parent_joint: self.parent_joint_of[l].and_then(|j| model_joint_of[j]),
                subtree_end: self.subtree_end[i],
            })
            .collect()
    }
}

/// Per URDF link its parent joint, and per URDF link its child joints, in URDF order.
type Connections = (Vec<Option<usize>>, Vec<Vec<usize>>);

/// Each joint's parent and child link looked up; a link with two parent joints is an error.
fn connect(
    doc: &UrdfDocument,
    link_by_name: &HashMap<&str, usize>,
) -> Result<Connections, ModelError> {
    let robot = &doc.robot;
    let mut parent_joint_of: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children_of: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        let lookup = |name: &str| {
            link_by_name
                .get(name)
                .copied()
                .ok_or_else(|| ModelError::MissingLink {
                    joint: joint.name.clone(),
                    link: name.to_owned(),
                    location: doc.joint_at(&joint.name),
                })
        };
        let parent = lookup(&joint.parent.link)?;
        let child = lookup(&joint.child.link)?;
        if let Some(first) = parent_joint_of[child] {
            return Err(ModelError::MultipleParents {
                link: joint.child.link.clone(),
                first: robot.joints[first].name.clone(),
                second: joint.name.clone(),
                location: doc.joint_at(&joint.name),
            });
        }
        parent_joint_of[child] = Some(j);
        children_of[parent].push(j);
    }
    Ok((parent_joint_of, children_of))
}

/// The one link without a parent joint: none (a cycle through every link) or several are errors.
fn single_root(doc: &UrdfDocument, parent_joint_of: &[Option<usize>]) -> Result<usize, ModelError> {
    let robot = &doc.robot;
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
    Ok(roots[0])
}

/// Name → index of the model's joints.
pub(super) fn joint_index(joints: &[Joint]) -> HashMap<&str, usize> {
    joints
        .iter()
        .enumerate()
        .map(|(i, j)| (j.name.as_str(), i))
        .collect()
}
