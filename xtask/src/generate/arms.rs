//! The arm targets the generators use, which pairs of them the bundled PR2 can hold at once, how
//! wide the robot is in each travel pose and how far its reaching poses stick out.
//!
//! The facts here were measured on `fixtures/pr2` (forward kinematics and collision checks of
//! `stamp robot` and `stamp solve`); the tests re-check the collision facts with the model.

use std::fmt::Write as _;

/// Which arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// `left_arm`.
    Left,
    /// `right_arm`.
    Right,
}

/// A target for one arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArmPose {
    /// The SRDF's `tuck`: folded in front of the body, inside the base footprint.
    Tuck,
    /// `tuck` with a tolerance of [`LOOSE_TOLERANCE`]: paired with a raised or untucked right
    /// arm, which hits the exactly tucked left forearm, so the left arm has to move a little out
    /// of the way within that tolerance.
    TuckLoose,
    /// The SRDF's `untuck`: folded at the side.
    Untuck,
    /// Upper arm level and turned out, elbow half bent (the fixtures' "raised" arm).
    Raise,
    /// Reaching forward and a little down, as over a desk top.
    Forward,
}

/// Joint tolerance of the reaching (`values`) targets, as in the fixtures.
pub const TOLERANCE: f64 = 0.05;
/// Tolerance of [`ArmPose::TuckLoose`]: wide enough that part of it clears the other arm.
pub const LOOSE_TOLERANCE: f64 = 0.15;

/// Left-arm joint values of the reaching poses; the right arm mirrors the shoulder pan.
const RAISE: [f64; 7] = [0.8, 0.0, 0.0, -1.0, 0.0, -0.5, 0.0];
const FORWARD: [f64; 7] = [0.3, 0.2, 0.0, -0.8, 0.0, -0.6, 0.0];
/// The SRDF's named poses; in an initial state the loose tuck is plain `tuck`.
const NAMED: [(ArmPose, &str); 3] = [
    (ArmPose::Tuck, "tuck"),
    (ArmPose::TuckLoose, "tuck"),
    (ArmPose::Untuck, "untuck"),
];

impl ArmPose {
    /// The SRDF name of a named pose.
    fn srdf_name(self) -> Option<&'static str> {
        NAMED.iter().find(|(p, _)| *p == self).map(|(_, n)| *n)
    }

    /// Joint values of a reaching pose for `side`.
    fn values(self, side: Side) -> Option<[f64; 7]> {
        let mut v = match self {
            ArmPose::Raise => RAISE,
            ArmPose::Forward => FORWARD,
            _ => return None,
        };
        if side == Side::Right {
            v[0] = -v[0];
        }
        Some(v)
    }

    /// Whether the arm reaches out of the base footprint far enough to need
    /// [`REACH_CLEARANCE`].
    pub fn is_reaching(self) -> bool {
        matches!(self, ArmPose::Raise | ArmPose::Forward)
    }

    /// The short word used in summaries.
    pub fn word(self) -> &'static str {
        match self {
            ArmPose::Tuck => "tuck",
            ArmPose::TuckLoose => "tuck~",
            ArmPose::Untuck => "untuck",
            ArmPose::Raise => "raise",
            ArmPose::Forward => "forward",
        }
    }

    /// The value of a task vertex's `left_arm =` / `right_arm =` key.
    pub fn target_toml(self, side: Side) -> String {
        if self == ArmPose::TuckLoose {
            return format!("{{ pose = \"tuck\", tolerance = {LOOSE_TOLERANCE} }}");
        }
        match (self.srdf_name(), self.values(side)) {
            (Some(name), _) => format!("\"{name}\""),
            (None, Some(v)) => format!("{{ values = {}, tolerance = {TOLERANCE} }}", list(&v)),
            (None, None) => unreachable!("every pose is named or has values"),
        }
    }

    /// The value of the arm's key in `[robot] initial`.
    pub fn initial_toml(self, side: Side) -> String {
        match (self.srdf_name(), self.values(side)) {
            (Some(name), _) => format!("\"{name}\""),
            (None, Some(v)) => list(&v),
            (None, None) => unreachable!("every pose is named or has values"),
        }
    }
}

fn list(values: &[f64]) -> String {
    let mut out = String::from("[");
    for (i, v) in values.iter().enumerate() {
        let sep = if i == 0 { "" } else { ", " };
        let _ = write!(out, "{sep}{v:.1}");
    }
    out.push(']');
    out
}

/// The targets of both arms at one vertex.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Arms {
    /// `left_arm`.
    pub left: ArmPose,
    /// `right_arm`.
    pub right: ArmPose,
}

const fn arms(left: ArmPose, right: ArmPose) -> Arms {
    Arms { left, right }
}

/// Distance a base region keeps from every obstacle when an arm reaches: the raised and
/// forward grippers end 0.87 m from the base centre.
pub const REACH_CLEARANCE: f64 = 1.0;
/// Distance a base region keeps from every obstacle otherwise: the untucked gripper ends
/// 0.68 m from the base centre, the footprint's corners 0.47 m.
pub const TRAVEL_CLEARANCE: f64 = 0.75;
/// How much wider than the robot a door must be for RRT-Connect to find the way through
/// reliably (measured: 0.8 m doors take up to 11 slices with 0.13 m to spare).
pub const DOOR_MARGIN: f64 = 0.13;

/// Poses in which the robot may drive through a door, with the robot's width in them: the
/// 0.67 m base, plus 0.13 m for an untucked left arm and 0.13 m more for the right.
/// (`tuck` left with `untuck` right is not among them: the right shoulder hits the tucked left
/// forearm.)
pub const TRAVEL: [(Arms, f64); 3] = [
    (arms(ArmPose::Tuck, ArmPose::Tuck), 0.67),
    (arms(ArmPose::Untuck, ArmPose::Tuck), 0.80),
    (arms(ArmPose::Untuck, ArmPose::Untuck), 0.93),
];

/// Poses for the vertices where the robot works: one arm or both reaching, or the loose tuck
/// that makes the left arm step aside for the right.
pub const WORK: [Arms; 11] = [
    arms(ArmPose::Raise, ArmPose::Untuck),
    arms(ArmPose::Untuck, ArmPose::Raise),
    arms(ArmPose::Raise, ArmPose::Raise),
    arms(ArmPose::Forward, ArmPose::Untuck),
    arms(ArmPose::Untuck, ArmPose::Forward),
    arms(ArmPose::Forward, ArmPose::Forward),
    arms(ArmPose::Raise, ArmPose::Tuck),
    arms(ArmPose::Forward, ArmPose::Tuck),
    arms(ArmPose::Tuck, ArmPose::Forward),
    arms(ArmPose::TuckLoose, ArmPose::Raise),
    arms(ArmPose::TuckLoose, ArmPose::Untuck),
];

/// The arm targets of the layers family: each arm untucked or reaching, every pair holdable.
pub const LAYER_POSES: [ArmPose; 3] = [ArmPose::Untuck, ArmPose::Raise, ArmPose::Forward];

impl Arms {
    /// Whether either arm reaches out (so the vertex needs [`REACH_CLEARANCE`]).
    pub fn is_reaching(self) -> bool {
        self.left.is_reaching() || self.right.is_reaching()
    }

    /// The clearance a base region with these targets keeps from obstacles.
    pub fn clearance(self) -> f64 {
        if self.is_reaching() {
            REACH_CLEARANCE
        } else {
            TRAVEL_CLEARANCE
        }
    }

    /// Whether the robot in these poses fits through a door `width` wide.
    pub fn fits_door(self, width: f64) -> bool {
        TRAVEL
            .iter()
            .any(|(a, w)| *a == self && w + DOOR_MARGIN <= width + 1e-9)
    }

    /// `left/right` in words, for summaries.
    pub fn words(self) -> String {
        format!("{}/{}", self.left.word(), self.right.word())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_are_written_as_the_format_wants() {
        assert_eq!(ArmPose::Tuck.target_toml(Side::Left), "\"tuck\"");
        assert_eq!(
            ArmPose::TuckLoose.target_toml(Side::Left),
            "{ pose = \"tuck\", tolerance = 0.15 }"
        );
        assert_eq!(
            ArmPose::Raise.target_toml(Side::Right),
            "{ values = [-0.8, 0.0, 0.0, -1.0, 0.0, -0.5, 0.0], tolerance = 0.05 }"
        );
        assert_eq!(
            ArmPose::Forward.initial_toml(Side::Left),
            "[0.3, 0.2, 0.0, -0.8, 0.0, -0.6, 0.0]"
        );
    }

    #[test]
    fn door_rules() {
        let tucked = TRAVEL[0].0;
        let untucked = TRAVEL[2].0;
        assert!(tucked.fits_door(0.8));
        assert!(!untucked.fits_door(1.05) && untucked.fits_door(1.06));
        assert!(!WORK[0].fits_door(1.2));
    }
}
