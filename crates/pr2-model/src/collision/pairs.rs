//! Which link pairs the self-collision check tests: not two links of one rigid body, not bodies
//! one moving joint apart, not pairs the SRDF disables and (optionally) not pairs already in
//! contact in the default state.

use super::{CollisionModel, CollisionWorkspace, PairSkipReason};
use crate::error::ModelError;
use crate::model::{JointKind, RobotModel};
use crate::srdf::Srdf;

/// Per link, the rigid body it belongs to (the index of the body's top link): a link joined to
/// its parent by a fixed joint moves with it.
fn rigid_bodies(model: &RobotModel) -> Vec<usize> {
    let mut body = vec![0; model.links.len()];
    for (i, link) in model.links.iter().enumerate() {
        let fixed = link
            .parent_joint
            .is_some_and(|j| model.joints[j].kind == JointKind::Fixed);
        body[i] = match (fixed, link.parent) {
            (true, Some(parent)) => body[parent],
            _ => i,
        };
    }
    body
}

/// The SRDF's `<disable_collisions>` pairs as `(a, b)` with `a <= b`; unknown links are errors.
fn srdf_disabled_pairs(
    model: &RobotModel,
    srdf: Option<&Srdf>,
) -> Result<Vec<(usize, usize)>, ModelError> {
    let mut disabled: Vec<(usize, usize)> = Vec::new();
    let Some(srdf) = srdf else {
        return Ok(disabled);
    };
    for pair in &srdf.disabled {
        let index = |name: &str| {
            model.link_index(name).ok_or_else(|| ModelError::BadSrdf {
                element: "disable_collisions".to_owned(),
                problem: format!("unknown link '{name}'"),
                location: pair.location.clone(),
            })
        };
        let (a, b) = (index(&pair.link1)?, index(&pair.link2)?);
        disabled.push((a.min(b), a.max(b)));
    }
    Ok(disabled)
}

/// The pairs of links with geometry that are not adjacent and not disabled by the SRDF, in link
/// order; the others go to `collision.skipped` with their reason.
pub(super) fn candidate_pairs(
    model: &RobotModel,
    srdf: Option<&Srdf>,
    collision: &mut CollisionModel,
) -> Result<Vec<(usize, usize)>, ModelError> {
    let body = rigid_bodies(model);
    let parent_body = |b: usize| model.links[b].parent.map(|p| body[p]);
    let srdf_disabled = srdf_disabled_pairs(model, srdf)?;
    let with_geometry = &collision.geometry_links;
    let mut candidates = Vec::new();
    for (k, &a) in with_geometry.iter().enumerate() {
        for &b in &with_geometry[k + 1..] {
            let (ba, bb) = (body[a], body[b]);
            if ba == bb || parent_body(ba) == Some(bb) || parent_body(bb) == Some(ba) {
                collision.skipped.push(((a, b), PairSkipReason::Adjacent));
            } else if srdf_disabled.contains(&(a, b)) {
                collision.skipped.push(((a, b), PairSkipReason::Srdf));
            } else {
                candidates.push((a, b));
            }
        }
    }
    Ok(candidates)
}

/// Moves the candidates that touch in the default state to `collision.skipped` (MoveIt's
/// "Default" pairs); the rest become the checked pairs.
pub(super) fn skip_default_contacts(
    model: &RobotModel,
    candidates: Vec<(usize, usize)>,
    collision: &mut CollisionModel,
) -> Result<(), ModelError> {
    let mut workspace = CollisionWorkspace::for_collision(model, collision);
    // A fresh workspace marks every link out of date, so poses are all it needs.
    model.fk(&model.default_state(), &mut workspace.links)?;
    for pair in candidates {
        if collision.pair_collides(pair, &mut workspace) {
            collision.skipped.push((pair, PairSkipReason::Default));
        } else {
            collision.pairs.push(pair);
        }
    }
    Ok(())
}
