//! Which edge plans of a fixture the edge-plan bench and the OMPL export make: per task edge,
//! the base alone, and each arm the target changes, alone and with the base.

use crate::fixture_edges::only;
use motion::space::{CompoundSpace, StateSpace};
use motion::{GoalRegion, RrtConnect, RrtConnectSettings, Subspace};
use stamp_core::Problem;
use stamp_core::planner::{RobotValidity, SphereMotionCheck};
use stamp_core::region::{GroupLayout, TaskRegion};

/// What an edge plan moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Base,
    Arm,
    BaseArm,
}

impl Kind {
    pub const ALL: [Kind; 3] = [Kind::Base, Kind::Arm, Kind::BaseArm];

    pub fn name(self) -> &'static str {
        match self {
            Kind::Base => "base",
            Kind::Arm => "arm",
            Kind::BaseArm => "base+arm",
        }
    }
}

/// Per task edge into `target`, planned from `start`, the groups of each case: the base alone
/// (where the target constrains it), and each arm the target changes alone and with the base.
pub fn group_sets(
    layouts: &[GroupLayout],
    target: &TaskRegion,
    start: &[f64],
) -> Vec<(Kind, Vec<usize>)> {
    let base = layouts.iter().position(|l| l.is_base);
    let base_target = base.filter(|&b| target.constraints[b].is_some());
    let mut sets: Vec<(Kind, Vec<usize>)> = base_target
        .map(|b| (Kind::Base, vec![b]))
        .into_iter()
        .collect();
    for (g, layout) in layouts.iter().enumerate() {
        let goal = only(target, &[g]);
        // An arm plan only where the target changes the arm.
        if layout.is_base || goal.constraints[g].is_none() || goal.contains(layouts, start) {
            continue;
        }
        sets.push((Kind::Arm, vec![g]));
        sets.extend(base_target.map(|b| (Kind::BaseArm, vec![b, g])));
    }
    sets
}

/// RRT-Connect for `subspace` from `start` into `goal` with the fixture's planner settings
/// (range, resolution, segment counting) and `seed`, with the sphere fast path as its motion
/// validator when `spheres` is given.
pub fn fixture_planner<G: GoalRegion>(
    problem: &Problem,
    subspace: &Subspace<CompoundSpace>,
    (checker, goal): (RobotValidity, G),
    start: &[f64],
    seed: u64,
    spheres: Option<&SphereMotionCheck>,
) -> RrtConnect<CompoundSpace, RobotValidity, G> {
    let p = &problem.parameters;
    let settings = RrtConnectSettings {
        range: Some(p.range_fraction * subspace.space().maximum_extent()),
        resolution: p.resolution,
        seed,
        ..RrtConnectSettings::default()
    };
    let mut planner = RrtConnect::new(subspace.clone(), checker, goal, start.to_vec(), settings)
        .expect("the case's start is valid");
    let si = planner.space_information_mut();
    si.set_counting(p.segment_counting);
    if let Some(spheres) = spheres {
        si.set_motion_validator(Box::new(spheres.clone()));
    }
    planner
}
