//! Forward kinematics and validity checks of the project's PR2 in the furnished office of
//! `fixtures/v1/office2`: the planner's subset checks (base, left arm, base + left arm) and the full
//! check, in free space and beside a desk; and the sphere model's batch check of 64 states.

use criterion::{Criterion, criterion_group, criterion_main};
use pr2_model::{LinkPoses, RobotModel, Simd, SphereBatchWorkspace, SphereScene};
use std::hint::black_box;

#[path = "support/office.rs"]
mod office;

use office::{Check, Spot};

fn bench(c: &mut Criterion) {
    let model = RobotModel::pr2();
    let scene = office::office();
    let state = office::state(&model, Spot::Free);
    let mut poses = LinkPoses::new(&model);
    c.bench_function("pr2_fk_full_state", |b| {
        b.iter(|| model.fk(black_box(&state), &mut poses).expect("fk"))
    });

    let checks = [
        (Check::Base, "base_subset"),
        (Check::LeftArm, "left_arm_subset"),
        (Check::BaseLeftArm, "base_left_arm_subset"),
        (Check::Full, "full"),
    ];
    for (spot, spot_name) in [(Spot::Free, "free"), (Spot::Near, "near_desk")] {
        let first = office::state(&model, spot);
        assert!(model.is_state_valid(&first, &scene), "{spot_name} is valid");
        for (check, check_name) in checks {
            let second = office::step(&model, check, &first);
            let subset = office::moving(&model, check).map(|m| model.collision_subset(&m));
            let mut workspace = model.collision_workspace();
            // Alternate two states so every check recomputes what the planner's next one would.
            let mut flip = false;
            c.bench_function(&format!("pr2_valid_{check_name}_{spot_name}"), |b| {
                b.iter(|| {
                    flip = !flip;
                    let s = if flip { &first } else { &second };
                    black_box(match &subset {
                        Some(subset) => model.is_state_valid_subset(
                            black_box(s),
                            &scene,
                            subset,
                            &mut workspace,
                        ),
                        None => model.is_state_valid_with(black_box(s), &scene, &mut workspace),
                    })
                })
            });
        }
    }
}

/// The sphere model's batch check of 64 states along a small step, the scene part alone and the
/// full check (limits and self-collision pairs too; one iteration is one batch: divide by 64 for
/// a state), with the best instructions the processor has and (`_baseline`) with the baseline.
fn sphere_batch(c: &mut Criterion) {
    let model = RobotModel::pr2();
    let scene = SphereScene::new(&office::office());
    let spheres = model.sphere_model();
    let mut lanes = SphereBatchWorkspace::new(&model);
    let mut exact = model.collision_workspace();
    let mut out = Vec::new();
    for (spot, spot_name) in [(Spot::Free, "free"), (Spot::Near, "near_desk")] {
        let first = office::state(&model, spot);
        for (check, check_name) in [(Check::LeftArm, "left_arm"), (Check::Full, "whole_robot")] {
            let second = office::step(&model, check, &first);
            let batch = office::segment(&first, &second, 64);
            let variables =
                office::moving(&model, check).unwrap_or_else(|| (0..model.state_dim()).collect());
            let plan = spheres.batch(&model, &variables);
            for (simd, simd_name) in [(Simd::Best, ""), (Simd::Baseline, "_baseline")] {
                lanes.set_simd(simd);
                c.bench_function(
                    &format!("pr2_sphere_batch64_{check_name}_{spot_name}{simd_name}"),
                    |b| {
                        b.iter(|| {
                            plan.scene_clear(
                                &model,
                                &spheres,
                                black_box(&batch),
                                &scene,
                                &mut lanes,
                                &mut out,
                            );
                            black_box(out.len())
                        })
                    },
                );
                c.bench_function(
                    &format!("pr2_sphere_check64_{check_name}_{spot_name}{simd_name}"),
                    |b| {
                        b.iter(|| {
                            plan.check(
                                &model,
                                &spheres,
                                black_box(&batch),
                                &scene,
                                &mut lanes,
                                &mut exact,
                                &mut out,
                            );
                            black_box(out.len())
                        })
                    },
                );
            }
        }
    }
}

criterion_group!(benches, bench, sphere_batch);
criterion_main!(benches);
