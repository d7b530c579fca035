//! Shared test fixtures: the three-room office that the scene benchmarks and the motion planner's
//! benchmarks and tests run in, for this crate's benchmarks and for dependants' (enable the
//! `testing` feature in `[dev-dependencies]`).
//!
//! Not part of the library proper: it is compiled only for tests or with that feature.

use crate::{CollisionScene, Obstacle};

/// A 2 m high box wall (or desk) over the floor rectangle `[x0, x1] × [y0, y1]`.
fn wall(name: &str, x0: f64, y0: f64, x1: f64, y1: f64) -> Obstacle {
    Obstacle::axis_aligned_box(
        name,
        [(x0 + x1) / 2.0, (y0 + y1) / 2.0, 1.0],
        [(x1 - x0) / 2.0, (y1 - y0) / 2.0, 1.0],
    )
}

/// A 12 × 6 m office: outer walls, two inner walls at x = 4 and x = 8 with 0.9 m doors, and a
/// desk in each room.
pub fn office_scene() -> CollisionScene {
    let t = 0.05;
    CollisionScene::new(vec![
        wall("south", 0.0, -t, 12.0, 0.0),
        wall("north", 0.0, 6.0, 12.0, 6.0 + t),
        wall("west", -t, 0.0, 0.0, 6.0),
        wall("east", 12.0, 0.0, 12.0 + t, 6.0),
        wall("inner-a-low", 4.0 - t, 0.0, 4.0 + t, 4.55),
        wall("inner-a-high", 4.0 - t, 5.45, 4.0 + t, 6.0),
        wall("inner-b-low", 8.0 - t, 0.0, 8.0 + t, 0.55),
        wall("inner-b-high", 8.0 - t, 1.45, 8.0 + t, 6.0),
        wall("desk-1", 1.5, 2.5, 2.5, 3.5),
        wall("desk-2", 5.5, 1.0, 6.5, 4.0),
        wall("desk-3", 9.5, 3.0, 11.0, 4.0),
    ])
    .expect("office scene is well formed")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_office_has_eleven_boxes_and_free_rooms() {
        let office = office_scene();
        assert_eq!(office.obstacles().len(), 11);
        let probe = crate::parry3d::shape::Ball::new(0.3);
        let in_west_room =
            crate::convert::pose_from_isometry(&nalgebra::Isometry3::translation(1.0, 1.0, 0.5));
        assert!(!office.intersects(&probe, &in_west_room));
    }
}
