//! Joint groups: the SRDF's groups (chains, joints, links and nested groups resolved to joint
//! names) or, without an SRDF, the PR2's; which of them plan; and their state indices once the
//! layout is known.

use std::collections::HashMap;

use super::{
    BASE_DOF, BaseJoint, DEFAULT_PLANNING_GROUPS, GroupJoints, Joint, Link, LoadOptions,
    PR2_LEFT_ARM, PR2_RIGHT_ARM,
};
use crate::error::{ModelError, SourceLocation};
use crate::srdf::{Srdf, SrdfGroup};

/// Group membership before variables are numbered: joint names, the base as its joint name.
pub(super) struct GroupDraft {
    pub(super) name: String,
    pub(super) joints: Vec<String>,
}

/// What group resolution reads of the model built so far.
pub(super) struct GroupContext<'a> {
    pub(super) links: &'a [Link],
    pub(super) joints: &'a [Joint],
    pub(super) link_index: &'a HashMap<String, usize>,
    pub(super) base: &'a BaseJoint,
    /// Whether the named joint is actuated and independent (a state variable to be).
    pub(super) is_actuated: &'a dyn Fn(&str) -> bool,
}

/// The groups in declaration order: the SRDF's (a `base` group first when it declares none and
/// the base is mobile), or
/// without an SRDF `base` and those of the PR2's arms and torso the URDF has.
pub(super) fn draft_groups(
    srdf: Option<&Srdf>,
    context: &GroupContext<'_>,
) -> Result<Vec<GroupDraft>, ModelError> {
    let base_group = || GroupDraft {
        name: "base".to_owned(),
        joints: vec![context.base.name.clone()],
    };
    let mut drafts: Vec<GroupDraft> = Vec::new();
    match srdf {
        Some(srdf) => {
            let mut resolver = GroupResolver {
                srdf,
                context,
                resolved: HashMap::new(),
                visiting: Vec::new(),
            };
            for group in &srdf.groups {
                drafts.push(GroupDraft {
                    name: group.name.clone(),
                    joints: resolver.resolve(&group.name)?,
                });
            }
            if context.base.mobile && !drafts.iter().any(|g| g.name == "base") {
                drafts.insert(0, base_group());
            }
        }
        None => {
            drafts.push(base_group());
            for (name, members) in [
                ("left_arm", &PR2_LEFT_ARM[..]),
                ("right_arm", &PR2_RIGHT_ARM[..]),
                ("torso", &["torso_lift_joint"][..]),
            ] {
                if members.iter().all(|m| (context.is_actuated)(m)) {
                    drafts.push(GroupDraft {
                        name: name.to_owned(),
                        joints: members.iter().map(|m| m.to_string()).collect(),
                    });
                }
            }
        }
    }
    Ok(drafts)
}

/// The planning groups in state order: the options' (each must exist), or those of
/// [`DEFAULT_PLANNING_GROUPS`] the model has.
pub(super) fn planning_group_names(
    drafts: &[GroupDraft],
    options: &LoadOptions,
) -> Result<Vec<String>, ModelError> {
    match &options.planning_groups {
        Some(names) => {
            for name in names {
                if !drafts.iter().any(|g| &g.name == name) {
                    return Err(ModelError::UnknownGroup(name.clone()));
                }
            }
            Ok(names.clone())
        }
        None => Ok(DEFAULT_PLANNING_GROUPS
            .iter()
            .filter(|name| drafts.iter().any(|g| g.name == **name))
            .map(|name| name.to_string())
            .collect()),
    }
}

/// The drafts with their state indices: the base joint's name stands for the three base
/// variables; joints that are not state variables (fixed, mimic) have none.
pub(super) fn number_groups(
    drafts: Vec<GroupDraft>,
    planning: &[String],
    base: &BaseJoint,
    variable_index: &HashMap<String, usize>,
) -> Vec<GroupJoints> {
    drafts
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
            GroupJoints {
                planning: planning.contains(&draft.name),
                name: draft.name,
                joints: draft.joints,
                variables: group_variables,
            }
        })
        .collect()
}

/// Resolves SRDF groups to joint names, each group once, nested groups depth-first; a group
/// that contains itself is an error.
struct GroupResolver<'a> {
    srdf: &'a Srdf,
    context: &'a GroupContext<'a>,
    /// Groups already resolved, by name.
    resolved: HashMap<String, Vec<String>>,
    /// The groups being resolved, outermost first (a repeat is a cycle).
    visiting: Vec<String>,
}

/// Adds `joint` to `members` unless it is there already (groups keep first-seen order).
fn add_member(joint: &str, members: &mut Vec<String>) {
    if !members.iter().any(|m| m == joint) {
        members.push(joint.to_owned());
    }
}

impl GroupResolver<'_> {
    /// Joint names of SRDF group `name`: its chains, then its joints, links and subgroups.
    fn resolve(&mut self, name: &str) -> Result<Vec<String>, ModelError> {
        if let Some(done) = self.resolved.get(name) {
            return Ok(done.clone());
        }
        let group = self
            .srdf
            .groups
            .iter()
            .find(|g| g.name == name)
            .ok_or_else(|| ModelError::UnknownGroup(name.to_owned()))?;
        if self.visiting.iter().any(|v| v == name) {
            return Err(ModelError::GroupCycle {
                group: name.to_owned(),
                location: group.location.clone(),
            });
        }
        self.visiting.push(name.to_owned());
        let mut members: Vec<String> = Vec::new();
        self.add_chains(group, &mut members)?;
        self.add_joints(group, &mut members)?;
        self.add_links(group, &mut members)?;
        for (subgroup, location) in &group.subgroups {
            if !self.srdf.groups.iter().any(|g| &g.name == subgroup) {
                return Err(unknown(name, "group", subgroup, location));
            }
            for joint in &self.resolve(subgroup)? {
                add_member(joint, &mut members);
            }
        }
        self.visiting.pop();
        self.resolved.insert(name.to_owned(), members.clone());
        Ok(members)
    }

    /// The actuated joints of each `<chain>`, from its base link out to its tip.
    fn add_chains(&self, group: &SrdfGroup, members: &mut Vec<String>) -> Result<(), ModelError> {
        let GroupContext {
            links,
            joints,
            link_index,
            is_actuated,
            ..
        } = self.context;
        for (base_link, tip_link, location) in &group.chains {
            let base = *link_index
                .get(base_link)
                .ok_or_else(|| unknown(&group.name, "link", base_link, location))?;
            let tip = *link_index
                .get(tip_link)
                .ok_or_else(|| unknown(&group.name, "link", tip_link, location))?;
            let mut chain = Vec::new();
            let mut current = tip;
            while current != base {
                let Some(parent) = links[current].parent else {
                    return Err(ModelError::BrokenChain {
                        group: group.name.clone(),
                        base: base_link.clone(),
                        tip: tip_link.clone(),
                        location: location.clone(),
                    });
                };
                if let Some(j) = links[current].parent_joint {
                    chain.push(j);
                }
                current = parent;
            }
            for &j in chain.iter().rev() {
                if is_actuated(&joints[j].name) {
                    add_member(&joints[j].name, members);
                }
            }
        }
        Ok(())
    }

    /// Each `<joint>` that is actuated (or the base joint); an unknown joint is an error.
    fn add_joints(&self, group: &SrdfGroup, members: &mut Vec<String>) -> Result<(), ModelError> {
        let context = self.context;
        for (joint, location) in &group.joints {
            if *joint == context.base.name {
                add_member(joint, members);
            } else if context.joints.iter().any(|j| &j.name == joint) {
                if (context.is_actuated)(joint) {
                    add_member(joint, members);
                }
            } else {
                return Err(unknown(&group.name, "joint", joint, location));
            }
        }
        Ok(())
    }

    /// The parent joint of each `<link>` when actuated (the base joint for the base link).
    fn add_links(&self, group: &SrdfGroup, members: &mut Vec<String>) -> Result<(), ModelError> {
        let context = self.context;
        for (link, location) in &group.links {
            let l = *context
                .link_index
                .get(link)
                .ok_or_else(|| unknown(&group.name, "link", link, location))?;
            if let Some(j) = context.links[l].parent_joint {
                if (context.is_actuated)(&context.joints[j].name) {
                    add_member(&context.joints[j].name, members);
                }
            } else if l == context.base.link {
                add_member(&context.base.name, members);
            }
        }
        Ok(())
    }
}

/// Group `group` names a `kind` called `name` that does not exist.
fn unknown(group: &str, kind: &'static str, name: &str, location: &SourceLocation) -> ModelError {
    ModelError::SrdfUnknown {
        group: group.to_owned(),
        kind,
        name: name.to_owned(),
        location: location.clone(),
    }
}
