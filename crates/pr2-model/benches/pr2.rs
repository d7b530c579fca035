//! Forward kinematics and full collision checks of the project's PR2.

use criterion::{Criterion, criterion_group, criterion_main};
use motion::scene::{CollisionScene, Obstacle};
use pr2_model::{LinkPoses, RobotModel};
use std::hint::black_box;

/// A 10 m × 8 m office: four walls, two desks, a shelf and a pillar.
fn office() -> CollisionScene {
    CollisionScene::new(vec![
        Obstacle::axis_aligned_box("wall_south", [0.0, -4.0, 1.25], [5.0, 0.05, 1.25]),
        Obstacle::axis_aligned_box("wall_north", [0.0, 4.0, 1.25], [5.0, 0.05, 1.25]),
        Obstacle::axis_aligned_box("wall_west", [-5.0, 0.0, 1.25], [0.05, 4.0, 1.25]),
        Obstacle::axis_aligned_box("wall_east", [5.0, 0.0, 1.25], [0.05, 4.0, 1.25]),
        Obstacle::axis_aligned_box("desk_a", [1.6, 0.0, 0.37], [0.4, 0.8, 0.37]),
        Obstacle::axis_aligned_box("desk_b", [-2.5, 2.5, 0.37], [0.8, 0.4, 0.37]),
        Obstacle::axis_aligned_box("shelf", [3.5, -3.0, 0.9], [0.9, 0.2, 0.9]),
        Obstacle::axis_aligned_box("pillar", [-1.0, -1.5, 1.25], [0.2, 0.2, 1.25]),
    ])
    .expect("office scene is valid")
}

fn bench(c: &mut Criterion) {
    let model = RobotModel::pr2();
    let mut state = model.default_state();
    model
        .apply_named_pose(&mut state, "left_arm", "untuck")
        .expect("pose");
    model
        .apply_named_pose(&mut state, "right_arm", "untuck")
        .expect("pose");
    state[0] = 0.4;
    let mut poses = LinkPoses::new(&model);
    c.bench_function("pr2_fk_full_state", |b| {
        b.iter(|| model.fk(black_box(&state), &mut poses).expect("fk"))
    });

    let scene = office();
    let mut workspace = model.collision_workspace();
    let mut alternate = state.clone();
    // Alternate two states so every check really recomputes every link.
    alternate[0] += 0.01;
    let mut flip = false;
    c.bench_function("pr2_is_state_valid_office", |b| {
        b.iter(|| {
            flip = !flip;
            let s = if flip { &state } else { &alternate };
            black_box(model.is_state_valid_with(black_box(s), &scene, &mut workspace))
        })
    });

    let arm = model
        .group("right_arm")
        .expect("right arm")
        .variables
        .clone();
    let subset = model.collision_subset(&arm);
    let mut moved = state.clone();
    moved[arm[3]] -= 0.05;
    c.bench_function("pr2_is_state_valid_right_arm_subset", |b| {
        b.iter(|| {
            flip = !flip;
            let s = if flip { &state } else { &moved };
            black_box(model.is_state_valid_subset(black_box(s), &scene, &subset, &mut workspace))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
