//! Continuous collision checking of a straight joint-space motion by conservative advancement.
//!
//! A motion `a → b` moves every variable at a constant rate (the shortest way round for the
//! base angle and continuous joints, as the planner's state spaces interpolate). Every point of
//! a link then moves at most `D·|t₁ − t₀|` between two instants, where `D` sums, over the moving
//! joints above the link, the joint's rate times the longest lever it can have on the link (for
//! a revolute joint: the distance from its pivot to the link's farthest point, bounded by the
//! lengths of the links in between; for a prismatic joint or the base's translation: the rate
//! itself). With clearances `c₀`, `c₁` at the two ends of an interval, a contact inside it would
//! need `c₀ + c₁ ≤ D·|t₁ − t₀|`; when that fails for every link (against the scene) and every
//! checked link pair (relative motion, counting only the joints between the two links), the
//! interval is collision-free, otherwise it is halved at the midpoint, whose clearances are
//! computed exactly. An interval whose bound is below twice the tolerance and still not cleared
//! is *unresolved*: the links come within the tolerance there and a contact cannot be ruled out,
//! which a caller that needs a proof treats as a collision.

use collision::CollisionScene;
use collision::box_distance_lower_bound;
use collision::convert::aabb_gap;
use std::f64::consts::TAU;

use super::{BOUND_MARGIN, CollisionWorkspace};
use crate::error::ModelError;
use crate::model::{Bounds, JointKind, JointValue, RobotModel};

/// How finely a swept check may resolve a motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweptSettings {
    /// Clearance (m) below which a contact is not ruled out: a motion whose every state keeps at
    /// least this clearance is always proven free.
    pub tolerance: f64,
    /// Most interior states evaluated for one motion before it is declared unresolved.
    pub max_states: usize,
}

impl Default for SweptSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-4,
            max_states: 100_000,
        }
    }
}

impl SweptSettings {
    fn validate(&self) -> Result<(), ModelError> {
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(ModelError::BadSweptSettings(format!(
                "tolerance {} must be positive and finite",
                self.tolerance
            )));
        }
        if self.max_states == 0 {
            return Err(ModelError::BadSweptSettings(
                "max_states must be at least 1".to_owned(),
            ));
        }
        Ok(())
    }
}

/// The answer of a swept check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SweptVerdict {
    /// No state of the motion collides; `states` interior states were evaluated.
    Free {
        /// Interior states whose clearances were computed.
        states: usize,
    },
    /// The state at `fraction` of the motion is invalid (0 and 1: an end state).
    Collides {
        /// Where, as a fraction of the motion.
        fraction: f64,
    },
    /// Near `fraction` the geometry comes within the tolerance (or the state budget ran out),
    /// so a contact cannot be ruled out.
    Unresolved {
        /// Where, as a fraction of the motion.
        fraction: f64,
        /// The smallest clearance (m) seen at the ends of the unresolved interval.
        clearance: f64,
    },
}

impl SweptVerdict {
    /// Whether the motion is proven collision-free.
    pub fn is_free(&self) -> bool {
        matches!(self, Self::Free { .. })
    }
}

impl std::fmt::Display for SweptVerdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Free { states } => write!(f, "collision-free ({states} interior states)"),
            Self::Collides { fraction } => write!(f, "collides at fraction {fraction:.4}"),
            Self::Unresolved {
                fraction,
                clearance,
            } => write!(
                f,
                "within {clearance:.2e} m of contact near fraction {fraction:.4}: not proven free"
            ),
        }
    }
}

/// What moves a link: the base (translation and turn) or one joint, at its link in the chain.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Lever {
    /// The link whose own joint (or the base) this is.
    link: usize,
    /// Upper bound (m) on the distance from that joint's pivot to any point of the moved link's
    /// geometry, whatever the joints in between.
    reach: f64,
}

/// Per link with geometry, its levers from the root down (ancestors first).
#[derive(Debug, Clone, PartialEq)]
struct Levers {
    chains: Vec<Vec<Lever>>,
}

/// Scratch space of [`RobotModel::check_motion_swept`]: the collision workspace, the levers of
/// the model it was made for, and per-motion buffers. One per thread.
#[derive(Debug, Clone)]
pub struct SweptWorkspace {
    collision: CollisionWorkspace,
    levers: Levers,
    link_count: usize,
    /// Per-variable change over the motion.
    delta: Vec<f64>,
    /// Per link: its joint's (translation, rotation) speed over the motion.
    speeds: Vec<(f64, f64)>,
    state: Vec<f64>,
}

/// One clearance the check watches: a link against the scene, or a link pair.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Watched {
    Scene(usize),
    Pair(usize, usize),
}

/// An interval of the motion still to prove, with the clearances at its ends of the watched
/// items not yet proven over it.
struct Interval {
    t0: f64,
    t1: f64,
    open: Vec<(usize, f64, f64)>,
}

impl RobotModel {
    /// A workspace for [`RobotModel::check_motion_swept`].
    pub fn swept_workspace(&self) -> SweptWorkspace {
        SweptWorkspace {
            collision: self.collision_workspace(),
            levers: self.levers(),
            link_count: self.links.len(),
            delta: vec![0.0; self.variables.len()],
            speeds: vec![(0.0, 0.0); self.links.len()],
            state: vec![0.0; self.variables.len()],
        }
    }

    /// Whether the straight motion `a → b` (full states; the base angle and continuous joints go
    /// the shortest way round) is collision-free at *every* instant against `scene` and for every
    /// checked self-collision pair, not only at sampled states (see the module docs for the
    /// bound). Both end states are checked in full; states that are malformed or out of limits
    /// are an error.
    pub fn check_motion_swept(
        &self,
        a: &[f64],
        b: &[f64],
        scene: &CollisionScene,
        settings: &SweptSettings,
        workspace: &mut SweptWorkspace,
    ) -> Result<SweptVerdict, ModelError> {
        settings.validate()?;
        self.check_state(a)?;
        self.check_state(b)?;
        if workspace.link_count != self.links.len() || workspace.delta.len() != a.len() {
            *workspace = self.swept_workspace();
        }
        for (fraction, end) in [(0.0, a), (1.0, b)] {
            if !self.is_state_valid_with(end, scene, &mut workspace.collision) {
                return Ok(SweptVerdict::Collides { fraction });
            }
        }
        self.motion_speeds(a, b, workspace);
        let watched = self.watched(workspace);
        if watched.is_empty() {
            return Ok(SweptVerdict::Free { states: 0 });
        }
        let ends = [0.0, 1.0].map(|t| self.clearances_at(a, t, &watched, scene, workspace));
        let open = (0..watched.len())
            .map(|i| (i, ends[0][i], ends[1][i]))
            .collect();
        Ok(self.advance(a, &watched, open, scene, settings, workspace))
    }

    /// [`RobotModel::check_motion_swept`] on every segment of a path of full states: the first
    /// segment not proven collision-free (its index and the verdict), or `None`.
    pub fn check_path_swept(
        &self,
        path: &[Vec<f64>],
        scene: &CollisionScene,
        settings: &SweptSettings,
        workspace: &mut SweptWorkspace,
    ) -> Result<Option<(usize, SweptVerdict)>, ModelError> {
        for (segment, w) in path.windows(2).enumerate() {
            let verdict = self.check_motion_swept(&w[0], &w[1], scene, settings, workspace)?;
            if !verdict.is_free() {
                return Ok(Some((segment, verdict)));
            }
        }
        Ok(None)
    }

    /// Halves intervals until every watched item is proven clear over each (module docs).
    fn advance(
        &self,
        a: &[f64],
        watched: &[(Watched, f64)],
        open: Vec<(usize, f64, f64)>,
        scene: &CollisionScene,
        settings: &SweptSettings,
        workspace: &mut SweptWorkspace,
    ) -> SweptVerdict {
        let mut stack = vec![Interval {
            t0: 0.0,
            t1: 1.0,
            open,
        }];
        let mut states = 0;
        while let Some(Interval { t0, t1, open }) = stack.pop() {
            let length = t1 - t0;
            let open: Vec<(usize, f64, f64)> = open
                .into_iter()
                .filter(|&(i, c0, c1)| c0 + c1 <= watched[i].1 * length)
                .collect();
            if open.is_empty() {
                continue;
            }
            let unresolved = open
                .iter()
                .find(|&&(i, _, _)| watched[i].1 * length <= 2.0 * settings.tolerance);
            let out_of_budget = open.first().filter(|_| states >= settings.max_states);
            if let Some(&(_, c0, c1)) = unresolved.or(out_of_budget) {
                return SweptVerdict::Unresolved {
                    fraction: if c0 <= c1 { t0 } else { t1 },
                    clearance: c0.min(c1),
                };
            }
            let tm = 0.5 * (t0 + t1);
            states += 1;
            let items: Vec<(Watched, f64)> = open.iter().map(|&(i, _, _)| watched[i]).collect();
            let mid = self.clearances_at(a, tm, &items, scene, workspace);
            if mid.iter().any(|&c| c <= 0.0) {
                return SweptVerdict::Collides { fraction: tm };
            }
            // The later half first onto the stack, so the earlier half is proven (or fails) first.
            let halves = |pick: &dyn Fn(usize, f64, f64, f64) -> (usize, f64, f64)| {
                open.iter()
                    .zip(&mid)
                    .map(|(&(i, c0, c1), &cm)| pick(i, c0, c1, cm))
                    .collect::<Vec<_>>()
            };
            stack.push(Interval {
                t0: tm,
                t1,
                open: halves(&|i, _, c1, cm| (i, cm, c1)),
            });
            stack.push(Interval {
                t0,
                t1: tm,
                open: halves(&|i, c0, _, cm| (i, c0, cm)),
            });
        }
        SweptVerdict::Free { states }
    }

    /// The per-variable change of the motion and every link's joint speed (translation m, turn
    /// rad, per unit of the motion's fraction).
    fn motion_speeds(&self, a: &[f64], b: &[f64], workspace: &mut SweptWorkspace) {
        for (i, variable) in self.variables.iter().enumerate() {
            workspace.delta[i] = if variable.wraps {
                shortest_turn(a[i], b[i])
            } else {
                b[i] - a[i]
            };
        }
        let delta = &workspace.delta;
        for (link, speed) in workspace.speeds.iter_mut().enumerate() {
            *speed = if link == self.base.link {
                (delta[0].hypot(delta[1]), delta[2].abs())
            } else {
                self.joint_speed(link, delta)
            };
        }
    }

    /// (translation, rotation) speed of link `link`'s own joint for the change `delta`.
    fn joint_speed(&self, link: usize, delta: &[f64]) -> (f64, f64) {
        let Some(j) = self.links[link].parent_joint else {
            return (0.0, 0.0);
        };
        let joint = &self.joints[j];
        let rate = match joint.value {
            JointValue::Fixed => return (0.0, 0.0),
            JointValue::Variable(v) => delta[v].abs(),
            JointValue::Mimic {
                variable,
                multiplier,
                ..
            } => (delta[variable] * multiplier).abs(),
        };
        match joint.kind {
            JointKind::Revolute | JointKind::Continuous => (0.0, rate),
            JointKind::Prismatic => (rate, 0.0),
            JointKind::Fixed | JointKind::Planar => (0.0, 0.0),
        }
    }

    /// How far any point of link `link` can move over the whole motion relative to link
    /// `above` (`None`: the world), counting only the levers below `above`.
    fn sweep_of(&self, link: usize, above: Option<usize>, workspace: &SweptWorkspace) -> f64 {
        let chain = &workspace.levers.chains[link];
        let start = above.map_or(0, |l| {
            chain
                .iter()
                .position(|lever| lever.link == l)
                .map_or(0, |p| p + 1)
        });
        chain[start..]
            .iter()
            .map(|lever| {
                let (translation, rotation) = workspace.speeds[lever.link];
                // A lever that does not move adds nothing, even an unbounded one.
                let turn = if rotation > 0.0 {
                    rotation * lever.reach
                } else {
                    0.0
                };
                translation + turn
            })
            .sum()
    }

    /// The scene links and self-collision pairs that move during the motion, with the bound on
    /// their displacement over it.
    fn watched(&self, workspace: &SweptWorkspace) -> Vec<(Watched, f64)> {
        let collision = &self.collision;
        let mut watched: Vec<(Watched, f64)> = collision
            .geometry_links
            .iter()
            .map(|&l| (Watched::Scene(l), self.sweep_of(l, None, workspace)))
            .collect();
        watched.extend(collision.pairs.iter().map(|&(x, y)| {
            let above = self.common_ancestor(x, y);
            let sweep = self.sweep_of(x, above, workspace) + self.sweep_of(y, above, workspace);
            (Watched::Pair(x, y), sweep)
        }));
        watched.retain(|&(_, sweep)| sweep > 0.0);
        watched
    }

    /// The lowest common ancestor of two links (`None` only for links of two roots).
    fn common_ancestor(&self, a: usize, b: usize) -> Option<usize> {
        let (mut a, mut b) = (a, b);
        // Depth-first order: the larger index is never the other's ancestor.
        while a != b {
            let lower = if a > b { &mut a } else { &mut b };
            *lower = self.links[*lower].parent?;
        }
        Some(a)
    }

    /// Exact clearances of `items` at the state a fraction `t` along the motion from `a`.
    fn clearances_at(
        &self,
        a: &[f64],
        t: f64,
        items: &[(Watched, f64)],
        scene: &CollisionScene,
        workspace: &mut SweptWorkspace,
    ) -> Vec<f64> {
        for ((s, &from), &d) in workspace.state.iter_mut().zip(a).zip(&workspace.delta) {
            *s = from + d * t;
        }
        let SweptWorkspace {
            collision, state, ..
        } = workspace;
        if collision.update(self, state).is_err() {
            // The state has the model's length and finite values: unreachable, but never clear.
            return vec![0.0; items.len()];
        }
        items
            .iter()
            .map(|&(item, _)| match item {
                Watched::Scene(link) => self.scene_clearance(link, scene, collision),
                Watched::Pair(x, y) => self.pair_clearance(x, y, collision),
            })
            .collect()
    }

    /// Distance from link `link`'s shapes to the scene at the workspace's state.
    fn scene_clearance(
        &self,
        link: usize,
        scene: &CollisionScene,
        workspace: &mut CollisionWorkspace,
    ) -> f64 {
        let collision = &self.collision;
        collision.pose_link_shapes(link, workspace);
        let (start, end) = collision.link_shapes[link];
        (start..end)
            .map(|s| match collision.bounding_boxes(s, workspace) {
                // parry's f32 distance near nearly parallel faces can be centimetres too large,
                // so where boxes hold the shape its clearance is their separating-axis bound.
                Some(boxes) => boxes
                    .as_slice()
                    .iter()
                    .map(|b| scene.clearance_lower_bound(b))
                    .fold(0.0, f64::max),
                None => scene.distance(
                    collision.shapes[s].shape.as_ref(),
                    &workspace.shape_poses[s],
                ),
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Distance between the shapes of links `x` and `y` at the workspace's state.
    fn pair_clearance(&self, x: usize, y: usize, workspace: &mut CollisionWorkspace) -> f64 {
        let collision = &self.collision;
        collision.pose_link_shapes(x, workspace);
        collision.pose_link_shapes(y, workspace);
        let (x0, x1) = collision.link_shapes[x];
        let (y0, y1) = collision.link_shapes[y];
        let mut best = f64::INFINITY;
        for sx in x0..x1 {
            for sy in y0..y1 {
                // The shape boxes' gap bounds the distance from below (their margins only
                // shrink it): skip pairs that cannot beat the best.
                let gap = aabb_gap(&workspace.shape_aabbs[sx], &workspace.shape_aabbs[sy]);
                if gap >= best {
                    continue;
                }
                best = best.min(shape_distance(collision, sx, sy, workspace));
            }
        }
        best
    }

    /// Every geometry link's levers, from the root down: for each ancestor (itself included)
    /// whose joint can move it, an upper bound on the distance from that joint's pivot to the
    /// link's geometry: the largest offsets of the links in between plus the link box's reach.
    fn levers(&self) -> Levers {
        let offsets: Vec<f64> = (0..self.links.len()).map(|l| self.link_offset(l)).collect();
        let chains = (0..self.links.len())
            .map(|link| {
                let Some(own) = self.collision.link_boxes[link] else {
                    return Vec::new();
                };
                // Corners of the box lie within |centre| + |half| of the link's origin.
                let own_reach = own.center.norm() + own.half.norm() + BOUND_MARGIN;
                let mut path = vec![link];
                while let Some(parent) = self.links[*path.last().expect("non-empty")].parent {
                    path.push(parent);
                }
                path.reverse();
                let mut chain = Vec::with_capacity(path.len());
                for (k, &pivot) in path.iter().enumerate() {
                    let between: f64 = path[k + 1..].iter().map(|&l| offsets[l]).sum();
                    chain.push(Lever {
                        link: pivot,
                        reach: between + own_reach,
                    });
                }
                chain
            })
            .collect();
        Levers { chains }
    }

    /// The largest distance of link `link`'s origin from its parent's over all joint values.
    fn link_offset(&self, link: usize) -> f64 {
        if link == self.base.link {
            // The base moves in its parent's plane: its levers start at the base itself, so
            // its own offset never enters a sum over a moving lever above it.
            return f64::INFINITY;
        }
        let Some(j) = self.links[link].parent_joint else {
            return 0.0;
        };
        let joint = &self.joints[j];
        let fixed = joint.origin.translation.vector.norm();
        if joint.kind != JointKind::Prismatic {
            return fixed;
        }
        // The child's origin slides along the axis by the joint's value.
        let largest = |b: Bounds| b.lower.abs().max(b.upper.abs());
        let travel = match joint.value {
            JointValue::Fixed => 0.0,
            JointValue::Variable(v) => self.variables[v].bounds.map_or(f64::INFINITY, largest),
            JointValue::Mimic {
                variable,
                multiplier,
                offset,
            } => self.variables[variable].bounds.map_or(f64::INFINITY, |b| {
                largest(b) * multiplier.abs() + offset.abs()
            }),
        };
        fixed + travel
    }
}

/// `b − a` the shortest way round a full turn, in `[−π, π]`.
fn shortest_turn(a: f64, b: f64) -> f64 {
    let d = (b - a).rem_euclid(TAU);
    if d > TAU / 2.0 { d - TAU } else { d }
}

/// A lower bound on the distance between shapes `x` and `y` where the workspace posed them:
/// the best separating-axis bound between boxes holding them (parry's f32 GJK is not a bound
/// near parallel faces), parry's distance when either is a shape no box holds; a pair parry
/// cannot measure is never proven clear.
fn shape_distance(
    collision: &super::CollisionModel,
    x: usize,
    y: usize,
    workspace: &CollisionWorkspace,
) -> f64 {
    if let (Some(bx), Some(by)) = (
        collision.bounding_boxes(x, workspace),
        collision.bounding_boxes(y, workspace),
    ) {
        let bound = bx
            .as_slice()
            .iter()
            .flat_map(|a| by.as_slice().iter().map(|b| box_distance_lower_bound(a, b)))
            .fold(0.0, f32::max);
        return f64::from(bound);
    }
    let (sx, sy) = (&collision.shapes[x], &collision.shapes[y]);
    parry3d::query::distance(
        &workspace.shape_poses[x],
        sx.shape.as_ref(),
        &workspace.shape_poses[y],
        sy.shape.as_ref(),
    )
    .map_or(0.0, |d| f64::from(d.distance.max(0.0)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use collision::{Obstacle, ObstacleShape};
    use nalgebra::{Isometry3, Vector3};
    use rand::{Rng, RngExt, SeedableRng};

    fn tucked() -> (RobotModel, Vec<f64>) {
        let model = RobotModel::pr2();
        let mut state = model.default_state();
        for arm in ["left_arm", "right_arm"] {
            model
                .apply_named_pose(&mut state, arm, "tuck")
                .expect("pose");
        }
        (model, state)
    }

    /// Whether the states at `segments` even steps along `a → b` (ends included) are all valid:
    /// what a discrete motion validator with that many segments accepts.
    fn sampled_accepts(
        model: &RobotModel,
        a: &[f64],
        b: &[f64],
        segments: usize,
        scene: &CollisionScene,
    ) -> bool {
        let mut workspace = model.swept_workspace();
        model.motion_speeds(a, b, &mut workspace);
        (0..=segments).all(|k| {
            let t = k as f64 / segments as f64;
            let state: Vec<f64> = a
                .iter()
                .zip(&workspace.delta)
                .map(|(x, d)| x + d * t)
                .collect();
            model.is_state_valid(&state, scene)
        })
    }

    fn swept(model: &RobotModel, a: &[f64], b: &[f64], scene: &CollisionScene) -> SweptVerdict {
        model
            .check_motion_swept(
                a,
                b,
                scene,
                &SweptSettings::default(),
                &mut model.swept_workspace(),
            )
            .expect("well-formed states")
    }

    /// A post 1 cm square standing where the base box's corner (0.472 m from its centre) passes
    /// while the base turns, and its edges (0.334 m) never reach.
    fn corner_post() -> CollisionScene {
        CollisionScene::new(vec![Obstacle::axis_aligned_box(
            "post",
            [0.475, 0.0, 0.15],
            [0.005, 0.005, 0.15],
        )])
        .expect("scene")
    }

    fn short_turn(state: &[f64], theta: f64) -> Vec<f64> {
        let mut turned = state.to_vec();
        turned[2] = theta;
        turned
    }

    #[test]
    fn a_base_turning_its_corner_through_a_post_is_caught_between_sampled_states() {
        let (model, a) = tucked();
        let scene = corner_post();
        let mut b = a.clone();
        b[2] = 1.5;
        // Steps of 0.3 rad check 0.6 and 0.9 rad; the corner reaches the post near π/4 only.
        assert!(sampled_accepts(&model, &a, &b, 5, &scene));
        assert!(
            !sampled_accepts(&model, &a, &b, 400, &scene),
            "the corner does hit the post"
        );
        let verdict = swept(&model, &a, &b, &scene);
        assert!(
            matches!(verdict, SweptVerdict::Collides { fraction } if (fraction * 1.5 - std::f64::consts::FRAC_PI_4).abs() < 0.15),
            "{verdict:?}"
        );
        let path = [a.clone(), short_turn(&a, 0.5), b.clone()];
        let mut workspace = model.swept_workspace();
        let settings = SweptSettings::default();
        let first = model.check_path_swept(&path, &scene, &settings, &mut workspace);
        assert!(
            matches!(first, Ok(Some((1, SweptVerdict::Collides { .. })))),
            "{first:?}"
        );
        assert!(matches!(
            model.check_path_swept(&path[..2], &scene, &settings, &mut workspace),
            Ok(None)
        ));
        // Back again it is caught too; a turn that stops short of the corner's reach is free. A
        // corner points at the post at ±π/4 and ±3π/4: 2.9 → −2.9 the short way (across ±π) stays
        // clear, the long way would not; 2.9 → −2.0 the short way passes −3π/4.
        assert!(!swept(&model, &b, &a, &scene).is_free());
        let mut short = a.clone();
        short[2] = 0.5;
        assert!(swept(&model, &a, &short, &scene).is_free());
        let (mut seam_a, mut seam_b) = (a.clone(), a.clone());
        seam_a[2] = 2.9;
        seam_b[2] = -2.9;
        assert!(
            swept(&model, &seam_a, &seam_b, &scene).is_free(),
            "0.48 rad across ±π"
        );
        seam_b[2] = -2.0;
        assert!(
            !swept(&model, &seam_a, &seam_b, &scene).is_free(),
            "1.38 rad across −3π/4"
        );
    }

    /// A vertical plate 8 mm thick along the direction `angle` from the right shoulder, 0.55 to
    /// 0.95 m out, at shoulder height.
    pub(super) fn plate(model: &RobotModel, angle: f64) -> CollisionScene {
        let shoulder = model
            .link_pose_in(&model.default_state(), "r_shoulder_pan_link")
            .expect("link")
            .translation
            .vector;
        let centre = shoulder + Vector3::new(angle.cos(), angle.sin(), 0.0) * 0.75;
        CollisionScene::new(vec![Obstacle {
            name: "plate".into(),
            shape: ObstacleShape::Box {
                half_extents: [0.2, 0.004, 0.15],
            },
            pose: Isometry3::new(centre, Vector3::z() * angle),
        }])
        .expect("scene")
    }

    #[test]
    fn an_arm_sweeping_through_a_thin_plate_is_caught_between_sampled_states() {
        let model = RobotModel::pr2();
        let mut a = model.default_state();
        let pan = model.joint_index("r_shoulder_pan_joint").expect("joint");
        // The arm meets the plate for pans within about (−0.745, −0.453).
        let scene = plate(&model, -0.6);
        a[pan] = -1.1;
        let mut b = a.clone();
        b[pan] = -0.1;
        // Steps of a third check −0.767 and −0.433, each about 0.02 rad outside.
        assert!(sampled_accepts(&model, &a, &b, 3, &scene));
        assert!(
            !sampled_accepts(&model, &a, &b, 900, &scene),
            "the arm does pass through"
        );
        let verdict = swept(&model, &a, &b, &scene);
        assert!(
            matches!(verdict, SweptVerdict::Collides { .. }),
            "{verdict:?}"
        );
    }

    /// The smallest clearance of everything the motion moves over `samples` even steps, and how
    /// far anything can move between two samples.
    fn sampled_clearance(
        model: &RobotModel,
        a: &[f64],
        b: &[f64],
        scene: &CollisionScene,
        samples: usize,
    ) -> (f64, f64) {
        let mut workspace = model.swept_workspace();
        model.motion_speeds(a, b, &mut workspace);
        let watched = model.watched(&workspace);
        let sweep = watched.iter().map(|w| w.1).fold(0.0, f64::max);
        let lowest = (0..=samples)
            .map(|k| {
                let t = k as f64 / samples as f64;
                let c = model.clearances_at(a, t, &watched, scene, &mut workspace);
                c.into_iter().fold(f64::INFINITY, f64::min)
            })
            .fold(f64::INFINITY, f64::min);
        (lowest, sweep / samples as f64)
    }

    /// A random state near `around` moving only `variables`: the base within 0.4 m and 0.6 rad,
    /// joints within 0.6 rad, all within limits.
    fn nearby(
        model: &RobotModel,
        around: &[f64],
        variables: &[usize],
        rng: &mut impl Rng,
    ) -> Vec<f64> {
        let mut state = around.to_vec();
        for &i in variables {
            let step = if i < 2 { 0.4 } else { 0.6 };
            let value = state[i] + rng.random_range(-step..step);
            state[i] = model.variables()[i]
                .bounds
                .map_or(value, |b| b.clamp(value));
        }
        state
    }

    /// The variables of the planning options: the base, an arm, or both.
    fn options(model: &RobotModel) -> Vec<Vec<usize>> {
        let group = |name: &str| model.group(name).expect("group").variables.clone();
        let (base, arm) = (group("base"), group("right_arm"));
        vec![base.clone(), arm.clone(), [base, arm].concat()]
    }

    #[test]
    fn swept_checks_accept_every_clear_motion_and_no_colliding_one() {
        let (model, tucked) = tucked();
        let scene = CollisionScene::new(vec![
            Obstacle::axis_aligned_box("desk", [0.75, 0.0, 0.36], [0.3, 0.6, 0.36]),
            Obstacle::axis_aligned_box("shelf", [0.0, -0.8, 0.9], [0.5, 0.15, 0.9]),
            Obstacle::axis_aligned_box("plate", [0.0, 0.75, 1.0], [0.4, 0.004, 0.3]),
            // Posts 1 cm thick that base motions pass over between their end states.
            Obstacle::axis_aligned_box("post 1", [0.55, 0.35, 0.7], [0.005, 0.005, 0.7]),
            Obstacle::axis_aligned_box("post 2", [-0.6, 0.2, 0.7], [0.005, 0.005, 0.7]),
            Obstacle::axis_aligned_box("post 3", [-0.1, -0.6, 0.7], [0.005, 0.005, 0.7]),
        ])
        .expect("scene");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let (mut clear, mut colliding, mut near) = (0, 0, 0);
        let settings = SweptSettings::default();
        let mut workspace = model.swept_workspace();
        let options = options(&model);
        let starts = [tucked, model.default_state()];
        let mut tries = 0;
        while (clear < 40 || colliding < 15) && tries < 20_000 {
            tries += 1;
            let moving = &options[tries % options.len()];
            let a = nearby(&model, &starts[tries % 2], moving, &mut rng);
            let b = nearby(&model, &a, moving, &mut rng);
            if !model.is_state_valid(&a, &scene) || !model.is_state_valid(&b, &scene) {
                continue;
            }
            let verdict = model
                .check_motion_swept(&a, &b, &scene, &settings, &mut workspace)
                .expect("valid states");
            let (lowest, step) = sampled_clearance(&model, &a, &b, &scene, 400);
            if lowest <= 0.0 {
                colliding += 1;
                assert!(
                    !verdict.is_free(),
                    "a sampled state collides: {a:?} → {b:?}"
                );
            } else if lowest - step > settings.tolerance {
                clear += 1;
                assert!(
                    verdict.is_free(),
                    "clearance ≥ {lowest} − {step}: {verdict:?}"
                );
            } else {
                near += 1;
            }
        }
        assert!(
            clear >= 40 && colliding >= 15,
            "{clear} clear, {colliding} colliding, {near} near"
        );
    }

    #[test]
    fn bounding_boxes_hold_their_cylinders() {
        // Points on a cylinder's rims (its farthest points from its axis and centre) lie in
        // every one of its boxes, whatever the state poses it at.
        let (model, tucked) = tucked();
        let collision = &model.collision;
        let mut workspace = model.collision_workspace();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let options = options(&model);
        let mut cylinders = 0;
        for k in 0..20 {
            let state = nearby(&model, &tucked, &options[k % options.len()], &mut rng);
            assert!(model.pose_all(&state, &mut workspace));
            for s in 0..collision.shapes.len() {
                let Some(cylinder) = collision.shapes[s].shape.as_cylinder() else {
                    continue;
                };
                cylinders += 1;
                collision.pose_link_shapes(collision.shapes[s].link, &mut workspace);
                let boxes = collision
                    .bounding_boxes(s, &workspace)
                    .expect("a cylinder's boxes");
                let pose = &workspace.shape_poses[s];
                for i in 0..64 {
                    let angle = i as f32 * std::f32::consts::TAU / 64.0;
                    for y in [-cylinder.half_height, cylinder.half_height] {
                        let local = parry3d::math::Vector::new(
                            cylinder.radius * angle.cos(),
                            y,
                            cylinder.radius * angle.sin(),
                        );
                        let point = pose * local;
                        for b in boxes.as_slice() {
                            let inside = b.axes.transpose() * (point - b.center);
                            let excess = (inside.abs() - b.half_extents).max_element();
                            assert!(excess < 1e-5, "a rim point {excess} m outside a box");
                        }
                    }
                }
            }
        }
        assert!(cylinders > 0, "the PR2 model has cylinders");
    }

    #[test]
    fn shape_distances_never_exceed_parrys_where_parry_is_reliable() {
        // Far from contact parry's distance is accurate; the bound must stay below it there,
        // and stay close (a 16-sided prism is within 2 % of a cylinder's radius of it).
        let (model, tucked) = tucked();
        let collision = &model.collision;
        let mut workspace = model.collision_workspace();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(6);
        let options = options(&model);
        let (mut compared, mut close) = (0, 0);
        for k in 0..30 {
            let state = nearby(&model, &tucked, &options[k % options.len()], &mut rng);
            assert!(model.pose_all(&state, &mut workspace));
            for &(x, y) in &collision.pairs {
                collision.pose_link_shapes(x, &mut workspace);
                collision.pose_link_shapes(y, &mut workspace);
                for sx in collision.link_shapes[x].0..collision.link_shapes[x].1 {
                    for sy in collision.link_shapes[y].0..collision.link_shapes[y].1 {
                        let exact = parry3d::query::distance(
                            &workspace.shape_poses[sx],
                            collision.shapes[sx].shape.as_ref(),
                            &workspace.shape_poses[sy],
                            collision.shapes[sy].shape.as_ref(),
                        )
                        .expect("parry measures boxes and cylinders")
                        .distance;
                        if !(0.02..0.5).contains(&exact) {
                            continue;
                        }
                        let bound = shape_distance(collision, sx, sy, &workspace);
                        // 1e-5: parry's own f32 answer is no more exact than that.
                        assert!(
                            bound <= f64::from(exact) + 1e-5,
                            "{bound} > {exact}: {:?} against {:?}",
                            collision.bounding_boxes(sx, &workspace),
                            collision.bounding_boxes(sy, &workspace)
                        );
                        compared += 1;
                        close += usize::from(bound >= 0.5 * f64::from(exact));
                    }
                }
            }
        }
        assert!(compared > 100, "only {compared} shape pairs compared");
        assert!(
            2 * close >= compared,
            "{close} of {compared} bounds within half of parry's"
        );
    }

    #[test]
    fn lever_bounds_cover_what_links_actually_move() {
        // Every point of a link moves along an arc no longer than the summed levers: check the
        // links' shape centres between nearby random states against the bound.
        let (model, tucked) = tucked();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let mut workspace = model.swept_workspace();
        let everything: Vec<usize> = (0..model.state_dim()).collect();
        for _ in 0..200 {
            let a = nearby(&model, &tucked, &everything, &mut rng);
            let b = nearby(&model, &a, &everything, &mut rng);
            model.motion_speeds(&a, &b, &mut workspace);
            let at = |t: f64| {
                let state: Vec<f64> = a
                    .iter()
                    .zip(&workspace.delta)
                    .map(|(x, d)| x + d * t)
                    .collect();
                let mut poses = crate::fk::LinkPoses::new(&model);
                model.fk(&state, &mut poses).expect("fk");
                poses
            };
            let (start, end) = (at(0.0), at(1.0));
            for &link in &model.collision.geometry_links {
                let sweep = model.sweep_of(link, None, &workspace);
                let own = model.collision.link_boxes[link].expect("geometry");
                for corner in 0..8 {
                    let sign = |bit: usize| if corner & (1 << bit) == 0 { -1.0 } else { 1.0 };
                    let local = own.center
                        + Vector3::new(
                            sign(0) * own.half.x,
                            sign(1) * own.half.y,
                            sign(2) * own.half.z,
                        );
                    let moved = (end.poses()[link] * nalgebra::Point3::from(local)
                        - start.poses()[link] * nalgebra::Point3::from(local))
                    .norm();
                    assert!(moved <= sweep + 1e-9, "link {link}: {moved} > {sweep}");
                }
            }
        }
    }

    #[test]
    fn bad_settings_and_malformed_states_are_typed_errors() {
        let (model, a) = tucked();
        let scene = CollisionScene::new(Vec::new()).expect("scene");
        let mut workspace = model.swept_workspace();
        let mut check = |a: &[f64], b: &[f64], settings: SweptSettings| {
            model.check_motion_swept(a, b, &scene, &settings, &mut workspace)
        };
        let bad = SweptSettings {
            tolerance: 0.0,
            ..SweptSettings::default()
        };
        assert!(matches!(
            check(&a, &a, bad),
            Err(ModelError::BadSweptSettings(_))
        ));
        assert!(matches!(
            check(&a, &a[..5], SweptSettings::default()),
            Err(ModelError::StateLength { .. })
        ));
        let mut nan = a.clone();
        nan[4] = f64::NAN;
        assert!(matches!(
            check(&a, &nan, SweptSettings::default()),
            Err(ModelError::OutOfLimits { .. })
        ));
        assert_eq!(
            check(&a, &a, SweptSettings::default()).expect("valid"),
            SweptVerdict::Free { states: 0 }
        );
    }
}
