//! Serialisable summaries (what `stamp robot --json` prints) and name-based joint assignments.

use crate::collision::PairSkipReason;
use crate::error::ModelError;
use crate::fk::LinkPoses;
use crate::model::{Bounds, JointKind, RobotModel};
use serde::Serialize;
use std::collections::BTreeMap;

/// A robot model in brief.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotSummary {
    /// The robot's name.
    pub name: String,
    /// Number of links.
    pub links: usize,
    /// Length of the full state.
    pub state_dim: usize,
    /// Every group.
    pub groups: Vec<GroupSummary>,
    /// Collision geometry.
    pub collision: CollisionSummary,
    /// The SRDF's named poses (`group_state`s), in file order.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub named_poses: Vec<NamedPoseSummary>,
    /// Load warnings.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// One joint group.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupSummary {
    /// The group's name.
    pub name: String,
    /// Number of state variables.
    pub dim: usize,
    /// Whether it is a planning group.
    pub planning: bool,
    /// Its joints (the base joint stands for three variables).
    pub joints: Vec<JointSummary>,
}

/// One joint of a group.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointSummary {
    /// The joint's name.
    pub name: String,
    /// `revolute`, `continuous`, `prismatic` or `planar`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Lower limit (absent when unbounded).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lower: Option<f64>,
    /// Upper limit (absent when unbounded).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper: Option<f64>,
}

/// One named pose of a group: each state variable it sets, in group order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NamedPoseSummary {
    /// The pose's name.
    pub name: String,
    /// The group it is for.
    pub group: String,
    /// `(variable name, value)` in group order; the base's variables are `base_x`, `base_y`,
    /// `base_theta`.
    pub values: Vec<(String, f64)>,
}

/// Collision geometry in brief.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CollisionSummary {
    /// Links with at least one shape.
    pub links_with_geometry: usize,
    /// Number of shapes.
    pub shapes: usize,
    /// Shapes per kind (`box`, `cylinder`, `capsule`, `sphere`, `convex_mesh`, `mesh_fallback`).
    pub shape_kinds: BTreeMap<String, usize>,
    /// Link pairs checked for self-collision.
    pub self_collision_pairs: usize,
    /// Pairs skipped as adjacent (same rigid body or one moving joint apart).
    pub skipped_adjacent: usize,
    /// Pairs skipped because the SRDF disables them.
    pub skipped_srdf: usize,
    /// Pairs skipped because they touch in the default state.
    pub skipped_default: usize,
}

/// A link's world pose: position and unit quaternion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseSummary {
    /// Position (m).
    pub xyz: [f64; 3],
    /// Orientation as a unit quaternion, scalar first.
    pub wxyz: [f64; 4],
}

/// Every link's world pose at one state, keyed by link name.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FkSummary {
    /// Link name to pose.
    pub links: BTreeMap<String, PoseSummary>,
}

/// Parses `NAME=VALUE,NAME=VALUE,...` (spaces around items allowed; empty text gives no
/// assignments).
pub fn parse_assignments(text: &str) -> Result<Vec<(String, f64)>, ModelError> {
    let mut assignments = Vec::new();
    for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, value) = item.split_once('=').ok_or(ModelError::BadAssignment {
            text: item.to_owned(),
            problem: "expected NAME=VALUE",
        })?;
        let name = name.trim();
        if name.is_empty() {
            return Err(ModelError::BadAssignment {
                text: item.to_owned(),
                problem: "the name is empty",
            });
        }
        let value: f64 = value
            .trim()
            .parse()
            .map_err(|_| ModelError::BadAssignment {
                text: item.to_owned(),
                problem: "the value is not a number",
            })?;
        if !value.is_finite() {
            return Err(ModelError::BadAssignment {
                text: item.to_owned(),
                problem: "the value is not finite",
            });
        }
        assignments.push((name.to_owned(), value));
    }
    Ok(assignments)
}

impl RobotModel {
    /// The summary printed by `stamp robot --json`.
    pub fn summary(&self) -> RobotSummary {
        let groups = self
            .groups
            .iter()
            .map(|group| GroupSummary {
                name: group.name.clone(),
                dim: group.dim(),
                planning: group.planning,
                joints: group
                    .joints
                    .iter()
                    .map(|joint| {
                        let (kind, bounds) = if *joint == self.base.name {
                            (JointKind::Planar, None)
                        } else {
                            let variable = self.joint_index(joint).map(|v| &self.variables[v]);
                            (
                                variable.map_or(JointKind::Fixed, |v| v.kind),
                                variable.and_then(|v| v.bounds),
                            )
                        };
                        JointSummary {
                            name: joint.clone(),
                            kind: kind.as_str().to_owned(),
                            lower: bounds.map(|b: Bounds| b.lower),
                            upper: bounds.map(|b: Bounds| b.upper),
                        }
                    })
                    .collect(),
            })
            .collect();
        let collision = &self.collision;
        let mut shape_kinds = BTreeMap::new();
        for shape in collision.shapes() {
            *shape_kinds
                .entry(shape.kind.as_str().to_owned())
                .or_insert(0) += 1;
        }
        let skipped = |reason: PairSkipReason| {
            collision
                .skipped_pairs()
                .iter()
                .filter(|(_, r)| *r == reason)
                .count()
        };
        RobotSummary {
            name: self.name.clone(),
            links: self.links.len(),
            state_dim: self.state_dim(),
            groups,
            collision: CollisionSummary {
                links_with_geometry: (0..self.links.len())
                    .filter(|&l| !collision.link_shapes(l).is_empty())
                    .count(),
                shapes: collision.shapes().len(),
                shape_kinds,
                self_collision_pairs: collision.checked_pairs().len(),
                skipped_adjacent: skipped(PairSkipReason::Adjacent),
                skipped_srdf: skipped(PairSkipReason::Srdf),
                skipped_default: skipped(PairSkipReason::Default),
            },
            named_poses: self.named_pose_summaries(),
            warnings: self.warnings.clone(),
        }
    }

    fn named_pose_summaries(&self) -> Vec<NamedPoseSummary> {
        self.named_poses
            .iter()
            // Every pose was matched to its group at load; a missing group cannot occur.
            .filter_map(|pose| {
                let group = self.group(&pose.group)?;
                let values = group
                    .variables
                    .iter()
                    .zip(&pose.values)
                    .map(|(&v, &value)| (self.variables[v].name.clone(), value))
                    .collect();
                Some(NamedPoseSummary {
                    name: pose.name.clone(),
                    group: pose.group.clone(),
                    values,
                })
            })
            .collect()
    }

    /// A full state from name assignments: unnamed joints at 0 (or the nearest limit to 0), the
    /// base at the origin unless `base_x`, `base_y`, `base_theta` are given. Unknown names and
    /// values outside limits are errors.
    pub fn state_from_assignments(
        &self,
        assignments: &[(String, f64)],
    ) -> Result<Vec<f64>, ModelError> {
        let mut state = self.default_state();
        for (name, value) in assignments {
            let index = self
                .joint_index(name)
                .ok_or_else(|| ModelError::UnknownJoint(name.clone()))?;
            if let Some(bounds) = self.variables[index].bounds
                && !bounds.contains(*value)
            {
                return Err(ModelError::OutOfLimits {
                    joint: name.clone(),
                    value: *value,
                    lower: bounds.lower,
                    upper: bounds.upper,
                });
            }
            state[index] = *value;
        }
        Ok(state)
    }

    /// Every link's world pose at `state`, by name.
    pub fn fk_summary(&self, state: &[f64]) -> Result<FkSummary, ModelError> {
        let mut poses = LinkPoses::new(self);
        self.fk(state, &mut poses)?;
        let links = self
            .links
            .iter()
            .zip(poses.poses())
            .map(|(link, pose)| {
                let t = pose.translation.vector;
                let q = pose.rotation.quaternion();
                (
                    link.name.clone(),
                    PoseSummary {
                        xyz: [t.x, t.y, t.z],
                        wxyz: [q.w, q.i, q.j, q.k],
                    },
                )
            })
            .collect();
        Ok(FkSummary { links })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn assignments_parse_and_reject_garbage() {
        let parsed = parse_assignments("a=1, b = -0.5 ,").expect("valid");
        assert_eq!(parsed, vec![("a".to_owned(), 1.0), ("b".to_owned(), -0.5)]);
        assert!(parse_assignments("").expect("empty is fine").is_empty());
        assert!(matches!(
            parse_assignments("a"),
            Err(ModelError::BadAssignment { .. })
        ));
        assert!(matches!(
            parse_assignments("=1"),
            Err(ModelError::BadAssignment { .. })
        ));
        assert!(matches!(
            parse_assignments("a=x"),
            Err(ModelError::BadAssignment { .. })
        ));
        assert!(matches!(
            parse_assignments("a=inf"),
            Err(ModelError::BadAssignment { .. })
        ));
    }
}
