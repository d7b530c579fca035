//! The crate's one error type: every variant says what was wrong and where.

use std::path::PathBuf;

/// Where in a source file something was found: the file's name and a 1-based line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceLocation {
    /// The file (or a description such as `<URDF string>` for in-memory text).
    pub file: String,
    /// 1-based line number, 0 when unknown.
    pub line: u32,
}

impl std::fmt::Display for SourceLocation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.line == 0 {
            write!(f, "{}", self.file)
        } else {
            write!(f, "{}:{}", self.file, self.line)
        }
    }
}

/// Everything that can go wrong loading a robot description or using a robot model.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// A `.xacro` description, and no `xacro` program to expand it.
    #[error(
        "{path} is a xacro file and no `xacro` program is on PATH to expand it: install it (pip install xacro, or ROS's xacro package), or expand it first with `xacro {path} > robot.urdf`"
    )]
    XacroMissing {
        /// The file.
        path: PathBuf,
    },
    /// `xacro` ran and failed.
    #[error("{path}: xacro failed: {message}")]
    Xacro {
        /// The file.
        path: PathBuf,
        /// What xacro printed (its last lines), or why it could not run.
        message: String,
    },
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The text is not well-formed XML.
    #[error("{file}:{line}:{column}: malformed XML: {message}")]
    Xml {
        /// The file.
        file: String,
        /// 1-based line of the problem.
        line: u32,
        /// 1-based column of the problem.
        column: u32,
        /// The XML parser's description.
        message: String,
    },
    /// Elements nested deeper than [`crate::MAX_XML_DEPTH`] (refused before parsing, whose
    /// recursion such nesting would overflow).
    #[error("{file}:{line}: XML elements nested deeper than {limit} levels")]
    XmlTooDeep {
        /// The file.
        file: String,
        /// 1-based line of the first element past the limit.
        line: u32,
        /// The deepest nesting read.
        limit: usize,
    },
    /// urdf-rs rejected the URDF (structure or values), message passed through.
    #[error("{file}: invalid URDF: {message}")]
    Urdf {
        /// The file.
        file: String,
        /// urdf-rs's description.
        message: String,
    },
    /// Two links or two joints share a name.
    #[error("{location}: duplicate {element} name '{name}'")]
    DuplicateName {
        /// `link` or `joint`.
        element: &'static str,
        /// The repeated name.
        name: String,
        /// The second occurrence.
        location: SourceLocation,
    },
    /// A joint names a parent or child link that does not exist.
    #[error("{location}: joint '{joint}' refers to missing link '{link}'")]
    MissingLink {
        /// The joint.
        joint: String,
        /// The link it names.
        link: String,
        /// Where the joint is.
        location: SourceLocation,
    },
    /// A link is the child of more than one joint.
    #[error("{location}: link '{link}' has two parent joints, '{first}' and '{second}'")]
    MultipleParents {
        /// The link.
        link: String,
        /// The first parent joint.
        first: String,
        /// The second parent joint.
        second: String,
        /// Where the second joint is.
        location: SourceLocation,
    },
    /// The joints form a cycle, so the links are not a tree.
    #[error("{file}: kinematic cycle through links {links:?}")]
    KinematicCycle {
        /// The file.
        file: String,
        /// Links on or below the cycle.
        links: Vec<String>,
    },
    /// The description has no links, or more than one root link.
    #[error("{file}: the kinematic tree must have exactly one root link, found {roots:?}")]
    RootCount {
        /// The file.
        file: String,
        /// Every link that is no joint's child.
        roots: Vec<String>,
    },
    /// A joint type this model does not support where it appears.
    #[error("{location}: joint '{joint}' of type {kind} is not supported here: {reason}")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its URDF type.
        kind: String,
        /// Why.
        reason: &'static str,
        /// Where the joint is.
        location: SourceLocation,
    },
    /// A joint's limits or axis are unusable.
    #[error("{location}: joint '{joint}': {problem}")]
    BadJoint {
        /// The joint.
        joint: String,
        /// What is wrong (e.g. lower > upper, zero axis).
        problem: String,
        /// Where the joint is.
        location: SourceLocation,
    },
    /// A mimic joint names an unknown joint, or mimic joints form a loop.
    #[error("{location}: joint '{joint}' mimics '{target}', which is not an actuated joint")]
    BadMimic {
        /// The mimicking joint.
        joint: String,
        /// The joint it names.
        target: String,
        /// Where the mimicking joint is.
        location: SourceLocation,
    },
    /// A geometry element has unusable dimensions.
    #[error("{location}: link '{link}': {problem}")]
    BadGeometry {
        /// The link.
        link: String,
        /// What is wrong.
        problem: String,
        /// Where the link is.
        location: SourceLocation,
    },
    /// A `package://` URI names a package not found on the search path.
    #[error("link '{link}': mesh '{uri}' not found (searched {searched:?})")]
    MeshNotFound {
        /// The link whose collision geometry it is.
        link: String,
        /// The URI as written.
        uri: String,
        /// Every path tried.
        searched: Vec<PathBuf>,
    },
    /// A mesh file is not a readable STL, or is of a format this crate does not read.
    #[error("{path}: {problem}")]
    BadMesh {
        /// The mesh file.
        path: PathBuf,
        /// What is wrong, with the line (ASCII) or triangle (binary) where known.
        problem: String,
    },
    /// An SRDF element is missing an attribute or has a bad value.
    #[error("{location}: SRDF <{element}>: {problem}")]
    BadSrdf {
        /// The element's tag name.
        element: String,
        /// What is wrong.
        problem: String,
        /// Where the element is.
        location: SourceLocation,
    },
    /// An SRDF group or pose names something the URDF does not have.
    #[error("{location}: SRDF group '{group}' refers to unknown {kind} '{name}'")]
    SrdfUnknown {
        /// The group.
        group: String,
        /// `joint`, `link` or `group`.
        kind: &'static str,
        /// The unknown name.
        name: String,
        /// Where the reference is.
        location: SourceLocation,
    },
    /// An SRDF chain whose tip is not below its base.
    #[error("{location}: SRDF group '{group}': link '{tip}' is not below link '{base}'")]
    BrokenChain {
        /// The group.
        group: String,
        /// The chain's base link.
        base: String,
        /// The chain's tip link.
        tip: String,
        /// Where the chain is.
        location: SourceLocation,
    },
    /// SRDF groups include each other in a loop.
    #[error("{location}: SRDF group '{group}' includes itself through nested groups")]
    GroupCycle {
        /// The group.
        group: String,
        /// Where the group is.
        location: SourceLocation,
    },
    /// A group requested as a planning group does not exist.
    #[error("unknown joint group '{0}'")]
    UnknownGroup(String),
    /// A link name the model does not have.
    #[error("unknown link '{0}'")]
    UnknownLink(String),
    /// A state variable or joint name the model does not have.
    #[error("unknown joint '{0}'")]
    UnknownJoint(String),
    /// A state has the wrong number of values.
    #[error("state has {actual} values, the model needs {expected}")]
    StateLength {
        /// The model's state dimension.
        expected: usize,
        /// What was given.
        actual: usize,
    },
    /// A joint value is NaN, infinite, or outside its limits.
    #[error("joint '{joint}' value {} is outside its limits [{lower}, {upper}]", readable(.value))]
    OutOfLimits {
        /// The joint.
        joint: String,
        /// The value given.
        value: f64,
        /// Its lower limit.
        lower: f64,
        /// Its upper limit.
        upper: f64,
    },
    /// Settings of a swept motion check that cannot be used.
    #[error("bad swept-check settings: {0}")]
    BadSweptSettings(String),
    /// A `NAME=VALUE` assignment that does not parse.
    #[error("bad joint assignment '{text}': {problem}")]
    BadAssignment {
        /// The assignment as written.
        text: String,
        /// What is wrong.
        problem: &'static str,
    },
}

/// A user's number for a message: plain notation, scientific when plain would be unreadable
/// (`1e300`, not three hundred digits).
fn readable(v: &f64) -> String {
    if v.is_finite() && *v != 0.0 && !(1e-6..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_limits_writes_huge_and_tiny_values_readably() {
        let error = |value| ModelError::OutOfLimits {
            joint: "l_elbow_flex_joint".into(),
            value,
            lower: -2.3213,
            upper: 0.0,
        };
        assert_eq!(
            error(1e300).to_string(),
            "joint 'l_elbow_flex_joint' value 1e300 is outside its limits [-2.3213, 0]"
        );
        assert!(error(0.5).to_string().contains("value 0.5 is"));
        assert!(error(f64::NAN).to_string().contains("value NaN is"));
    }
}
