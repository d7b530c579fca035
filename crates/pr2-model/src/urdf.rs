//! Reading URDF text: well-formedness and line numbers through roxmltree, content through urdf-rs.

use crate::error::{ModelError, SourceLocation};
use crate::xml::{Lines, parse_xml};
use std::collections::HashMap;

/// A parsed URDF plus where each link and joint element starts, for error messages.
pub(crate) struct UrdfDocument {
    pub robot: urdf_rs::Robot,
    pub file: String,
    link_lines: HashMap<String, u32>,
    joint_lines: HashMap<String, u32>,
}

impl UrdfDocument {
    /// Parses `text`; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, ModelError> {
        let doc = parse_xml(text, file)?;
        let lines = Lines::new(text);
        let mut link_lines = HashMap::new();
        let mut joint_lines = HashMap::new();
        for node in doc.root_element().children().filter(|n| n.is_element()) {
            let Some(name) = node.attribute("name") else {
                continue;
            };
            let line = lines.line_of(node);
            match node.tag_name().name() {
                "link" if link_lines.insert(name.to_owned(), line).is_some() => {
                    return Err(ModelError::DuplicateName {
                        element: "link",
                        name: name.to_owned(),
                        location: SourceLocation {
                            file: file.to_owned(),
                            line,
                        },
                    });
                }
                "joint" if joint_lines.insert(name.to_owned(), line).is_some() => {
                    return Err(ModelError::DuplicateName {
                        element: "joint",
                        name: name.to_owned(),
                        location: SourceLocation {
                            file: file.to_owned(),
                            line,
                        },
                    });
                }
                _ => {}
            }
        }
        let robot = urdf_rs::read_from_string(text).map_err(|err| ModelError::Urdf {
            file: file.to_owned(),
            message: err.to_string().replace('\n', " "),
        })?;
        Ok(Self {
            robot,
            file: file.to_owned(),
            link_lines,
            joint_lines,
        })
    }

    /// Where the link element named `name` is.
    pub fn link_at(&self, name: &str) -> SourceLocation {
        SourceLocation {
            file: self.file.clone(),
            line: self.link_lines.get(name).copied().unwrap_or(0),
        }
    }

    /// Where the joint element named `name` is.
    pub fn joint_at(&self, name: &str) -> SourceLocation {
        SourceLocation {
            file: self.file.clone(),
            line: self.joint_lines.get(name).copied().unwrap_or(0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn malformed_xml_reports_line_and_column() {
        let err = UrdfDocument::parse(
            "<robot name=\"r\">\n  <link name=\"a\">\n</robot>",
            "t.urdf",
        )
        .err()
        .expect("malformed XML must fail");
        match err {
            ModelError::Xml { file, line, .. } => {
                assert_eq!(file, "t.urdf");
                assert_eq!(line, 3);
            }
            other => panic!("unexpected error {other}"),
        }
    }

    #[test]
    fn duplicate_link_names_are_rejected_with_line() {
        let text = "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"a\"/>\n</robot>";
        let err = UrdfDocument::parse(text, "t.urdf")
            .err()
            .expect("duplicate must fail");
        assert!(err.to_string().contains("t.urdf:3"), "{err}");
        assert!(err.to_string().contains("'a'"), "{err}");
    }

    #[test]
    fn element_lines_are_recorded() {
        let text = "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n\
                    <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n</robot>";
        let doc = UrdfDocument::parse(text, "t.urdf").expect("valid URDF");
        assert_eq!(doc.link_at("b").line, 3);
        assert_eq!(doc.joint_at("j").line, 4);
        assert_eq!(doc.robot.links.len(), 2);
    }
}
