//! Reading SRDF text (MoveIt's semantic robot description) with roxmltree: virtual joints, groups,
//! named group states and disabled collision pairs. Names are checked against the URDF later.

use crate::error::{ModelError, SourceLocation};
use crate::xml::{Lines, parse_xml};

/// A `<virtual_joint>` element.
pub(crate) struct SrdfVirtualJoint {
    pub name: String,
    pub kind: String,
    pub child_link: String,
    pub location: SourceLocation,
}

/// A `<group>` element, its members as written.
pub(crate) struct SrdfGroup {
    pub name: String,
    pub chains: Vec<(String, String, SourceLocation)>,
    pub joints: Vec<(String, SourceLocation)>,
    pub links: Vec<(String, SourceLocation)>,
    pub subgroups: Vec<(String, SourceLocation)>,
    pub location: SourceLocation,
}

/// A `<group_state>` element: a named pose of a group.
pub(crate) struct SrdfGroupState {
    pub name: String,
    pub group: String,
    pub values: Vec<(String, f64, SourceLocation)>,
    pub location: SourceLocation,
}

/// A `<disable_collisions>` element.
pub(crate) struct SrdfDisabledPair {
    pub link1: String,
    pub link2: String,
    pub location: SourceLocation,
}

/// Everything this crate reads from an SRDF.
pub(crate) struct Srdf {
    pub virtual_joints: Vec<SrdfVirtualJoint>,
    /// What was read past: elements MoveIt accepts that this model does not use (a group's
    /// `<passive_joint>`, say), each with its position.
    pub warnings: Vec<String>,
    pub groups: Vec<SrdfGroup>,
    pub group_states: Vec<SrdfGroupState>,
    pub disabled: Vec<SrdfDisabledPair>,
}

fn required<'a>(
    node: roxmltree::Node<'a, '_>,
    attribute: &str,
    location: &SourceLocation,
) -> Result<&'a str, ModelError> {
    node.attribute(attribute)
        .ok_or_else(|| ModelError::BadSrdf {
            element: node.tag_name().name().to_owned(),
            problem: format!("missing attribute '{attribute}'"),
            location: location.clone(),
        })
}

/// Source locations of a parsed document's nodes.
struct Locator<'a> {
    file: &'a str,
    lines: Lines,
}

impl Locator<'_> {
    fn location(&self, node: roxmltree::Node<'_, '_>) -> SourceLocation {
        SourceLocation {
            file: self.file.to_owned(),
            line: self.lines.line_of(node),
        }
    }
}

impl Srdf {
    /// Parses SRDF `text`; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, ModelError> {
        let doc = parse_xml(text, file)?;
        let locator = Locator {
            file,
            lines: Lines::new(text),
        };
        let root = doc.root_element();
        if root.tag_name().name() != "robot" {
            return Err(ModelError::BadSrdf {
                element: root.tag_name().name().to_owned(),
                problem: "the root element must be <robot>".to_owned(),
                location: locator.location(root),
            });
        }
        let mut srdf = Srdf {
            virtual_joints: Vec::new(),
            warnings: Vec::new(),
            groups: Vec::new(),
            group_states: Vec::new(),
            disabled: Vec::new(),
        };
        for node in root.children().filter(|n| n.is_element()) {
            let here = locator.location(node);
            match node.tag_name().name() {
                "virtual_joint" => srdf.virtual_joints.push(SrdfVirtualJoint {
                    name: required(node, "name", &here)?.to_owned(),
                    kind: required(node, "type", &here)?.to_owned(),
                    child_link: required(node, "child_link", &here)?.to_owned(),
                    location: here,
                }),
                "group" => srdf
                    .groups
                    .push(parse_group(node, here, &locator, &mut srdf.warnings)?),
                "group_state" => srdf
                    .group_states
                    .push(parse_group_state(node, here, &locator)?),
                "disable_collisions" => srdf.disabled.push(SrdfDisabledPair {
                    link1: required(node, "link1", &here)?.to_owned(),
                    link2: required(node, "link2", &here)?.to_owned(),
                    location: here,
                }),
                // end_effector, passive_joint, link_sphere_approximations, ...: not needed here.
                _ => {}
            }
        }
        Ok(srdf)
    }
}

/// A `<group>` at `here` with its chains, joints, links and subgroups. Anything else inside is
/// read past with a warning, as MoveIt's SRDF reader reads past it: a `<passive_joint>` (a
/// joint the group lists but does not actuate, such as a gripper's mimic finger) changes
/// nothing here, where mimic joints already follow their leader.
fn parse_group(
    node: roxmltree::Node<'_, '_>,
    here: SourceLocation,
    locator: &Locator<'_>,
    warnings: &mut Vec<String>,
) -> Result<SrdfGroup, ModelError> {
    let mut group = SrdfGroup {
        name: required(node, "name", &here)?.to_owned(),
        chains: Vec::new(),
        joints: Vec::new(),
        links: Vec::new(),
        subgroups: Vec::new(),
        location: here,
    };
    for member in node.children().filter(|n| n.is_element()) {
        let member_at = locator.location(member);
        match member.tag_name().name() {
            "chain" => group.chains.push((
                required(member, "base_link", &member_at)?.to_owned(),
                required(member, "tip_link", &member_at)?.to_owned(),
                member_at,
            )),
            "joint" => group
                .joints
                .push((required(member, "name", &member_at)?.to_owned(), member_at)),
            "link" => group
                .links
                .push((required(member, "name", &member_at)?.to_owned(), member_at)),
            "group" => group
                .subgroups
                .push((required(member, "name", &member_at)?.to_owned(), member_at)),
            other => warnings.push(format!(
                "{member_at}: SRDF <{other}> inside group '{}' is not used and was read past",
                group.name
            )),
        }
    }
    Ok(group)
}

/// A `<group_state>` at `here`: its joints' values must be finite numbers.
fn parse_group_state(
    node: roxmltree::Node<'_, '_>,
    here: SourceLocation,
    locator: &Locator<'_>,
) -> Result<SrdfGroupState, ModelError> {
    let mut state = SrdfGroupState {
        name: required(node, "name", &here)?.to_owned(),
        group: required(node, "group", &here)?.to_owned(),
        values: Vec::new(),
        location: here,
    };
    for joint in node.children().filter(|n| n.has_tag_name("joint")) {
        let joint_at = locator.location(joint);
        let name = required(joint, "name", &joint_at)?;
        let text = required(joint, "value", &joint_at)?;
        let value: f64 = text.trim().parse().map_err(|_| ModelError::BadSrdf {
            element: "joint".to_owned(),
            problem: format!("value '{text}' of joint '{name}' is not one number"),
            location: joint_at.clone(),
        })?;
        if !value.is_finite() {
            return Err(ModelError::BadSrdf {
                element: "joint".to_owned(),
                problem: format!("value of joint '{name}' is not finite"),
                location: joint_at,
            });
        }
        state.values.push((name.to_owned(), value, joint_at));
    }
    Ok(state)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SRDF: &str = r#"<?xml version="1.0"?>
<robot name="r">
  <virtual_joint name="world_joint" type="planar" parent_frame="odom" child_link="base"/>
  <group name="arm">
    <chain base_link="base" tip_link="tip"/>
  </group>
  <group name="both">
    <group name="arm"/>
    <joint name="j"/>
    <link name="l"/>
  </group>
  <group_state name="home" group="arm">
    <joint name="j" value="0.5"/>
  </group_state>
  <disable_collisions link1="a" link2="b" reason="Adjacent"/>
</robot>"#;

    #[test]
    fn reads_every_element_kind() {
        let srdf = Srdf::parse(SRDF, "r.srdf").expect("valid SRDF");
        assert_eq!(srdf.virtual_joints.len(), 1);
        assert_eq!(srdf.virtual_joints[0].kind, "planar");
        assert_eq!(srdf.groups.len(), 2);
        assert_eq!(srdf.groups[0].chains[0].0, "base");
        assert_eq!(srdf.groups[1].subgroups[0].0, "arm");
        assert_eq!(srdf.groups[1].joints[0].0, "j");
        assert_eq!(srdf.groups[1].links[0].0, "l");
        assert_eq!(srdf.group_states[0].values[0].1, 0.5);
        assert_eq!(srdf.disabled[0].link2, "b");
        assert_eq!(srdf.disabled[0].location.line, 15);
    }

    #[test]
    fn missing_attribute_names_element_and_line() {
        let text =
            "<robot name=\"r\">\n<group name=\"g\">\n<chain base_link=\"a\"/>\n</group>\n</robot>";
        let err = Srdf::parse(text, "r.srdf")
            .err()
            .expect("missing tip_link must fail");
        let message = err.to_string();
        assert!(message.contains("r.srdf:3"), "{message}");
        assert!(message.contains("tip_link"), "{message}");
    }

    #[test]
    fn non_numeric_pose_value_is_rejected() {
        let text = "<robot name=\"r\"><group_state name=\"p\" group=\"g\">\
                    <joint name=\"j\" value=\"abc\"/></group_state></robot>";
        assert!(matches!(
            Srdf::parse(text, "r.srdf"),
            Err(ModelError::BadSrdf { .. })
        ));
    }

    #[test]
    fn many_elements_are_located_in_linear_time() {
        // 20 000 poses of 8 located elements each in 1.3 MB: a scan from the start of the text
        // per element (~10¹¹ bytes) took minutes; an index of line starts takes milliseconds.
        let pose = "<group_state name=\"p\" group=\"g\">\n".to_owned()
            + &"  <joint name=\"j\" value=\"0.5\"/>\n".repeat(7)
            + "</group_state>\n";
        let text = format!("<robot name=\"r\">\n{}</robot>", pose.repeat(20_000));
        let started = std::time::Instant::now();
        let srdf = Srdf::parse(&text, "r.srdf").expect("valid SRDF");
        let elapsed = started.elapsed();
        assert_eq!(srdf.group_states.len(), 20_000);
        assert_eq!(srdf.group_states[19_999].location.line, 2 + 19_999 * 9);
        assert!(elapsed.as_secs_f64() < 5.0, "took {elapsed:?}");
    }
}
