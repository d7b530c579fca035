//! What a planning option moves, as the priors m(e) see it, and the state space it plans in.

use crate::region::GroupLayout;
use motion::Subspace;
use motion::space::{CompoundSpace, Interval, JointRange, RealVectorSpace, Se2Space, StateSpace};
use std::sync::Arc;
use uncertainty::{Priors, Probability};

/// The kind of a planning option: which of the paper's three priors m(e) it takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum OptionKind {
    /// Moves arms (any group but the base) and not the base.
    ArmOnly,
    /// Moves the base and nothing else.
    BaseOnly,
    /// Moves the base and at least one other group.
    Mixed,
}

impl OptionKind {
    /// The kind of the option of `groups` (indices into `layouts`); `None` for no group.
    pub fn of(layouts: &[GroupLayout], groups: &[usize]) -> Option<Self> {
        let moves_base = groups.iter().any(|&g| layouts[g].is_base);
        let moves_arm = groups.iter().any(|&g| !layouts[g].is_base);
        match (moves_base, moves_arm) {
            (false, true) => Some(Self::ArmOnly),
            (true, false) => Some(Self::BaseOnly),
            (true, true) => Some(Self::Mixed),
            (false, false) => None,
        }
    }

    /// m(e) for an edge of this kind.
    pub fn prior(self, priors: &Priors) -> Probability {
        match self {
            Self::ArmOnly => priors.arm_only,
            Self::BaseOnly => priors.base_only,
            Self::Mixed => priors.mixed,
        }
    }
}

/// The state space of one planning option (a non-empty set of groups): SE(2) for the base, a
/// joint box per other group, unit weights (OMPL's default), over the full-state indices the
/// groups move; with the option's kind.
pub fn option_subspace(
    layouts: &[GroupLayout],
    groups: &[usize],
    full_dimension: usize,
) -> (Subspace<CompoundSpace>, OptionKind) {
    let mut components: Vec<Arc<dyn StateSpace>> = Vec::new();
    let mut moving = Vec::new();
    for &g in groups {
        let layout = &layouts[g];
        components.push(group_space(layout));
        moving.extend_from_slice(&layout.variables);
    }
    let kind = OptionKind::of(layouts, groups).expect("options are non-empty");
    let space = CompoundSpace::unweighted(components).expect("options are non-empty");
    let subspace =
        Subspace::new(space, moving, full_dimension).expect("group variables are in the state");
    (subspace, kind)
}

/// The space one group moves in: SE(2) within the world's bounds for the base, its joints'
/// box (continuous joints unbounded) otherwise.
fn group_space(layout: &GroupLayout) -> Arc<dyn StateSpace> {
    if layout.is_base {
        let [x, y] = [layout.bounds[0], layout.bounds[1]];
        return Arc::new(
            Se2Space::new(Interval::new(x[0], x[1]), Interval::new(y[0], y[1]))
                .expect("world bounds were validated"),
        );
    }
    let joints: Vec<JointRange> = layout
        .bounds
        .iter()
        .zip(&layout.wraps)
        .map(|(b, &wraps)| {
            if wraps {
                JointRange::continuous()
            } else {
                JointRange::bounded(b[0], b[1])
            }
        })
        .collect();
    Arc::new(RealVectorSpace::new(&joints).expect("joint limits were validated"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout(name: &str, is_base: bool) -> GroupLayout {
        GroupLayout {
            name: name.into(),
            variables: vec![],
            wraps: vec![],
            bounds: vec![],
            is_base,
        }
    }

    #[test]
    fn kinds_follow_the_papers_three_priors() {
        let layouts = [
            layout("base", true),
            layout("left_arm", false),
            layout("torso", false),
        ];
        assert_eq!(OptionKind::of(&layouts, &[0]), Some(OptionKind::BaseOnly));
        assert_eq!(OptionKind::of(&layouts, &[1, 2]), Some(OptionKind::ArmOnly));
        assert_eq!(OptionKind::of(&layouts, &[0, 2]), Some(OptionKind::Mixed));
        assert_eq!(OptionKind::of(&layouts, &[]), None);
        let p = Priors::PAPER;
        assert_eq!(OptionKind::ArmOnly.prior(&p), p.arm_only);
        assert_eq!(OptionKind::BaseOnly.prior(&p), p.base_only);
        assert_eq!(OptionKind::Mixed.prior(&p), p.mixed);
    }
}
