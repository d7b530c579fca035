//! Scene queries on an 11-box office, 64 poses along a diagonal: a turning box through the box
//! fast path against the same boxes through parry's shape dispatch (same broad phase), a ball
//! (always parry), and the clearance query.

use std::hint::black_box;

use collision::convert::pose_from_isometry;
use collision::parry3d::bounding_volume::{Aabb, BoundingVolume};
use collision::parry3d::math::{Pose, Vector};
use collision::parry3d::query;
use collision::parry3d::shape::{Ball, Cuboid, Shape};
use collision::testing::office_scene;
use collision::{ObstacleShape, OrientedBox};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, Vector3};

/// Poses on a line through the office: free space, walls, doors and desks.
fn poses() -> Vec<Pose> {
    (0..64)
        .map(|i| {
            let s = f64::from(i) / 63.0;
            pose_from_isometry(&Isometry3::new(
                Vector3::new(0.3 + 11.4 * s, 0.4 + 5.2 * s, 0.6),
                Vector3::new(0.0, 0.2, 6.0 * s),
            ))
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let scene = office_scene();
    let poses = poses();
    let cuboid = Cuboid::new(Vector::new(0.334, 0.334, 0.3));
    c.bench_function("scene_box_fast_path_64", |b| {
        b.iter(|| {
            poses
                .iter()
                .filter(|p| scene.intersects_box(&OrientedBox::from_cuboid(&cuboid, p)))
                .count()
        })
    });
    // The same boxes as parry shapes, built once: only the queries are timed.
    let parry_boxes: Vec<(Aabb, Cuboid, Pose)> = scene
        .obstacles()
        .iter()
        .enumerate()
        .filter_map(|(i, o)| match o.shape {
            ObstacleShape::Box { half_extents: h } => Some((
                *scene.obstacle_aabb(i)?,
                Cuboid::new(Vector::new(h[0] as f32, h[1] as f32, h[2] as f32)),
                pose_from_isometry(&o.pose),
            )),
            ObstacleShape::Cylinder { .. } => None,
        })
        .collect();
    c.bench_function("scene_box_through_parry_64", |b| {
        b.iter(|| {
            poses
                .iter()
                .filter(|p| {
                    let aabb = cuboid.compute_aabb(p);
                    parry_boxes.iter().any(|(ob_aabb, ob, ob_pose)| {
                        ob_aabb.intersects(&aabb)
                            && query::intersection_test(p, &cuboid, ob_pose, ob)
                                .expect("cuboid pairs are supported")
                                .intersecting
                    })
                })
                .count()
        })
    });
    let ball = Ball::new(0.3);
    c.bench_function("scene_ball_64", |b| {
        b.iter(|| poses.iter().filter(|p| scene.intersects(&ball, p)).count())
    });
    c.bench_function("scene_ball_distance_64", |b| {
        b.iter(|| {
            poses
                .iter()
                .map(|p| scene.distance(black_box(&ball), p))
                .sum::<f64>()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
