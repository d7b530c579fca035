//! The furnished office of `fixtures/v1/office2` (walls and furniture built as the problem loader
//! builds them) and PR2 states in it, shared by the benchmarks and the instruction-count example.

use collision::{CollisionScene, Obstacle, ObstacleShape};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use pr2_model::RobotModel;

fn posed(x: f64, y: f64, z: f64, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    )
}

/// `fixtures/v1/office2`: 14 walls (0.1 m thick, 1 m high) and 18 pieces of furniture.
pub fn office() -> CollisionScene {
    let walls: [(&str, [f64; 2], [f64; 2]); 14] = [
        ("south", [0.0, 0.05], [20.0, 0.05]),
        ("north", [0.0, 13.95], [20.0, 13.95]),
        ("west", [0.05, 0.0], [0.05, 14.0]),
        ("east", [19.95, 0.0], [19.95, 14.0]),
        ("offices-front-1", [0.0, 10.0], [1.3, 10.0]),
        ("offices-front-2", [2.7, 10.0], [6.3, 10.0]),
        ("offices-front-3", [7.7, 10.0], [11.3, 10.0]),
        ("offices-front-4", [12.7, 10.0], [16.3, 10.0]),
        ("offices-front-5", [17.7, 10.0], [20.0, 10.0]),
        ("partition-1", [5.0, 10.0], [5.0, 14.0]),
        ("partition-2", [10.0, 10.0], [10.0, 14.0]),
        ("partition-3", [15.0, 10.0], [15.0, 14.0]),
        ("store-east", [2.5, 3.6], [2.5, 6.5]),
        ("store-north", [0.0, 6.5], [2.5, 6.5]),
    ];
    let mut obstacles: Vec<Obstacle> = walls
        .iter()
        .map(|&(name, from, to)| {
            let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
            Obstacle {
                name: name.to_owned(),
                shape: ObstacleShape::Box {
                    half_extents: [dx.hypot(dy) / 2.0, 0.05, 0.5],
                },
                pose: posed(
                    (from[0] + to[0]) / 2.0,
                    (from[1] + to[1]) / 2.0,
                    0.5,
                    dy.atan2(dx),
                ),
            }
        })
        .collect();
    let boxes: [(&str, [f64; 3], [f64; 2]); 12] = [
        ("desks-1a", [3.45, 0.8, 0.72], [5.225, 3.4]),
        ("desks-1b", [3.4, 0.8, 0.72], [9.75, 3.4]),
        ("desks-1c", [3.45, 0.8, 0.72], [14.275, 3.4]),
        ("desks-2a", [2.95, 0.8, 0.72], [4.975, 6.6]),
        ("desks-2b", [3.4, 0.8, 0.72], [9.25, 6.6]),
        ("desks-2c", [3.95, 0.8, 0.72], [14.025, 6.6]),
        ("cabinets-south-1", [1.6, 0.5, 1.2], [6.5, 0.35]),
        ("cabinets-south-2", [1.6, 0.5, 1.2], [16.0, 0.35]),
        ("cabinets-east", [0.5, 1.6, 1.2], [19.65, 3.4]),
        ("cabinets-north", [1.6, 0.5, 1.2], [10.0, 9.7]),
        ("printer-table", [1.0, 0.8, 0.72], [16.8, 5.0]),
        ("spare-desk", [1.0, 0.6, 0.72], [18.5, 12.0]),
    ];
    obstacles.extend(boxes.iter().map(|&(name, size, [x, y])| Obstacle {
        name: name.to_owned(),
        shape: ObstacleShape::Box {
            half_extents: [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0],
        },
        pose: posed(x, y, size[2] / 2.0, 0.0),
    }));
    let cylinders: [(&str, f64, f64, [f64; 2]); 6] = [
        ("table-1", 0.5, 0.72, [5.5, 5.0]),
        ("table-2", 0.5, 0.72, [9.8, 5.0]),
        ("table-3", 0.5, 0.72, [15.0, 5.0]),
        ("pillar-1", 0.25, 2.5, [7.0, 8.5]),
        ("pillar-2", 0.25, 2.5, [12.0, 1.6]),
        ("pillar-3", 0.25, 2.5, [16.5, 8.5]),
    ];
    obstacles.extend(
        cylinders
            .iter()
            .map(|&(name, radius, height, [x, y])| Obstacle {
                name: name.to_owned(),
                shape: ObstacleShape::Cylinder {
                    radius,
                    half_height: height / 2.0,
                },
                pose: posed(x, y, height / 2.0, 0.0),
            }),
    );
    CollisionScene::new(obstacles).expect("office scene is valid")
}

/// Where the robot stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spot {
    /// In the aisle between the desks, over a metre from everything.
    Free,
    /// Facing a desk 0.1 m short of touching it: the broad phase overlaps the desk.
    Near,
}

/// Which check, with which moving variables.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Check {
    /// The base subset (the base moves, the arms are held).
    Base,
    /// The left-arm subset.
    LeftArm,
    /// The base + left-arm subset.
    BaseLeftArm,
    /// `is_state_valid_with`, every check.
    Full,
}

/// A valid state at `spot`: both arms untucked, the left arm raised as at the office vertices.
pub fn state(model: &RobotModel, spot: Spot) -> Vec<f64> {
    let mut state = model.default_state();
    model
        .apply_named_pose(&mut state, "right_arm", "untuck")
        .expect("pose");
    let left = model.group("left_arm").expect("left arm").variables.clone();
    for (&v, value) in left.iter().zip([0.8, 0.0, 0.0, -1.0, 0.0, -0.5, 0.0]) {
        state[v] = value;
    }
    let base = match spot {
        Spot::Free => [7.7, 5.0, 0.3],
        // Facing desks-1a (front edge y = 3.0); 0.1 m further on the right gripper touches it.
        Spot::Near => [4.6, 2.45, std::f64::consts::FRAC_PI_2],
    };
    state[..3].copy_from_slice(&base);
    state
}

/// The moving variables of `check` (`None` for the full check).
pub fn moving(model: &RobotModel, check: Check) -> Option<Vec<usize>> {
    let group = |name: &str| model.group(name).expect("group").variables.clone();
    match check {
        Check::Base => Some(group("base")),
        Check::LeftArm => Some(group("left_arm")),
        Check::BaseLeftArm => Some([group("base"), group("left_arm")].concat()),
        Check::Full => None,
    }
}

/// `count` states evenly from `first` to `second`, both included: one motion segment's
/// interpolated states, as a batch check receives them.
#[allow(dead_code, reason = "validity_counts checks states one at a time")]
pub fn segment(first: &[f64], second: &[f64], count: usize) -> Vec<Vec<f64>> {
    let last = (count.max(2) - 1) as f64;
    (0..count)
        .map(|k| {
            let t = k as f64 / last;
            first
                .iter()
                .zip(second)
                .map(|(a, b)| a + (b - a) * t)
                .collect()
        })
        .collect()
}

/// A second state a small step away in the moving variables, so that alternating the two makes
/// every check recompute what a planner's next state would.
pub fn step(model: &RobotModel, check: Check, state: &[f64]) -> Vec<f64> {
    let mut next = state.to_vec();
    let left = model.group("left_arm").expect("left arm").variables.clone();
    match check {
        Check::Base | Check::Full => {
            next[0] += 0.01;
            next[2] += 0.01;
        }
        Check::LeftArm => next[left[0]] += 0.02,
        Check::BaseLeftArm => {
            next[0] += 0.01;
            next[left[0]] += 0.02;
        }
    }
    next
}
