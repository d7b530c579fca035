//! The self-collision pairs of the full batch check, proven apart in the lanes before any goes
//! to the exact pair test.
//!
//! In each lane a pair is first tested through its links' bounding spheres; where those meet,
//! each pair of the two links' shapes goes through the steps the exact test begins with, in f32
//! relative to the batch origin: their world AABBs grown by the exact test's bound margin, then
//! the separating-axis test of the oriented boxes around them (the shape-frame boxes of the exact
//! test's own separating-axis step). A lane in which every shape pair is proven apart at one of
//! these steps with [`PAIR_SLACK`] to spare needs no exact test: the exact test, computing the
//! same bounds from its own f32 poses (off from the lanes' by far less than the slack), finds the
//! shapes apart at that step too and answers "apart" as well. So the answer is the exact test's
//! on every pair; only the lanes left go to it.
//!
//! Spheres alone cannot do this: grown spheres of two links that sit close together (a shoulder
//! beside the base) overlap where the shapes do not, and tested one against one they cost more
//! than the exact test.
//!
//! The first test of a pair is of two spheres, each around one link's bounding spheres in all
//! eight lanes. The pairs with one held end are grouped by their moved end, whose sphere is
//! tested against eight held ends' at once (theirs are the same all batch).
//!
//! **The base's frame.** Where the batch moves the base, every link moves, but the links that
//! only the base (and held joints) moves are fixed in the base's frame. Self-collision does not
//! depend on the frame, so the pairs are tested there: those links are held ends, posed once
//! while the held values stay, and an arm's links spread over the lanes only by their own joints,
//! so a base and arm batch's pairs cost what an arm's do. Two things change with the frame. The
//! exact test's margin grows with world coordinates, which are bounded by the base's distance
//! from the origin plus √3 times a coordinate in the base's frame. And the AABBs are the base
//! frame's, not the exact test's world ones: boxes apart there by the margin and the slack hold
//! shapes that far apart, which the exact test finds too, at its last step (parry's intersection
//! test) if not before. The separating-axis test is the same in every frame.

use nalgebra::{Isometry3, Translation3, Vector3};
use wide::f32x4;

use super::lanes::{Isa, LANES, Lane, Mask, arr3};
use super::{
    BOUND_SLACK, End, LaneData, Parent, Pose8, SphereBatch, SphereBatchWorkspace, Store, link_moved,
};
use crate::collision::spheres::SphereModel;
use crate::collision::{BOUND_MARGIN, LinkSphere};
use crate::fk::LinkPoses;
use crate::model::RobotModel;

/// Allowance (m) for the difference between the lanes' separating-axis projections and the exact
/// test's: both are f32 computations of the same boxes, off by well under 0.1 mm (module docs of
/// the batch) and a few micrometres, so twice the bound slack covers both.
const PAIR_SLACK: f32 = 2.0 * BOUND_SLACK;

/// The separating-axis test's allowance for near-parallel axes, as in
/// `collision::oriented_boxes_separated`.
const PARALLEL_SLACK: f32 = 1e-6;

/// Growth (m) of [`lanes_union`]'s radius over the f32 rounding of the lanes' distances from
/// its centre (about a micrometre at the robot-sized coordinates the lanes hold).
const UNION_SLACK: f32 = 1e-5;

/// `lane_boxes_chunk` of a held link's boxes once posed: the same in every chunk, they are
/// posed once a batch.
const WHOLE_BATCH: usize = usize::MAX - 1;

/// An oriented box around one shape, in f32: centre, rotation (rows; its columns are the box's
/// axes) and half extents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Box32 {
    center: [f32; 3],
    axes: [f32; 9],
    half: [f32; 3],
}

impl Box32 {
    /// The box of half extents `half` centred at `pose`, its translation shifted by `-origin`.
    fn new(pose: &Isometry3<f64>, half: [f32; 3], origin: &Vector3<f64>) -> Self {
        let m = pose.rotation.to_rotation_matrix();
        let c = pose.translation.vector - origin;
        Self {
            center: [c.x as f32, c.y as f32, c.z as f32],
            axes: std::array::from_fn(|k| m[(k / 3, k % 3)] as f32),
            half,
        }
    }
}

/// Link `link`'s shape boxes (the exact test's shape-frame AABBs), each as the pose of its centre
/// in the link frame and its half extents.
fn link_boxes(model: &RobotModel, link: usize) -> Vec<(Isometry3<f64>, [f32; 3])> {
    let collision = &model.collision;
    let (start, end) = collision.link_shapes[link];
    (start..end)
        .map(|s| {
            let aabb = &collision.local_aabbs[s];
            let c = aabb.center();
            let h = aabb.half_extents();
            let centre = Translation3::new(f64::from(c.x), f64::from(c.y), f64::from(c.z));
            (collision.shapes[s].offset * centre, [h.x, h.y, h.z])
        })
        .collect()
}

/// Link `link`'s shape boxes in the frame of the slot that carries it, `offset` being the link's
/// pose in that frame.
pub(super) fn shape_boxes(model: &RobotModel, link: usize, offset: &Isometry3<f64>) -> Vec<Box32> {
    link_boxes(model, link)
        .iter()
        .map(|(pose, half)| Box32::new(&(offset * pose), *half, &Vector3::zeros()))
        .collect()
}

/// A link of the batch's pairs that the variables do not move: its bounding sphere and shape
/// boxes in its frame.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct HeldLink {
    link: usize,
    bound: Option<LinkSphere>,
    boxes: Vec<(Isometry3<f64>, [f32; 3])>,
}

impl HeldLink {
    /// The place of `link` in `held`, which gets it when it is not there yet.
    pub(super) fn place(
        spheres: &SphereModel,
        model: &RobotModel,
        link: usize,
        held: &mut Vec<HeldLink>,
    ) -> usize {
        if let Some(i) = held.iter().position(|h| h.link == link) {
            return i;
        }
        held.push(HeldLink {
            link,
            bound: spheres.link_bound(link),
            boxes: link_boxes(model, link),
        });
        held.len() - 1
    }
}

/// The held links' bounding spheres (x, y, z, radius) and shape boxes at the current batch's
/// anchor state, relative to the batch origin.
#[derive(Debug, Clone, Default)]
pub(super) struct HeldBounds {
    /// Whether the anchor state could be posed (if not, no held end proves anything).
    posed: bool,
    /// Per held link, its bounding sphere (with [`BOUND_SLACK`]), `None` without geometry.
    bounds: Vec<Option<[f32; 4]>>,
    boxes: Vec<Vec<Box32>>,
}

impl HeldBounds {
    /// Whether the anchor state could be posed.
    pub(super) fn posed(&self) -> bool {
        self.posed
    }
}

/// The shape boxes of one link of the batch's pairs: in its slot's frame for a moved link,
/// none for a held one (its boxes are [`HeldBounds`]').
#[derive(Debug, Clone, PartialEq)]
pub(super) struct BoxSet {
    pub(super) end: End,
    pub(super) boxes: Vec<Box32>,
}

/// The pairs whose one moved end is box set `set` and whose other end is held, with their held
/// ends' box sets: a chunk tests `set`'s sphere around its lanes against eight of theirs at once
/// (the held ones are the same all batch).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct HeldPartners {
    set: usize,
    pairs: Vec<u32>,
    partners: Vec<usize>,
}

impl HeldPartners {
    /// The pairs of `pair_boxes` with exactly one moved end, grouped by that end's box set, and
    /// the others.
    pub(super) fn group(
        pair_boxes: &[[usize; 2]],
        box_sets: &[BoxSet],
    ) -> (Vec<HeldPartners>, Vec<u32>) {
        let moved = |set: usize| matches!(box_sets[set].end, End::Slot(_));
        let mut groups: Vec<HeldPartners> = Vec::new();
        let mut others = Vec::new();
        for (p, &[a, b]) in pair_boxes.iter().enumerate() {
            let (set, partner) = match (moved(a), moved(b)) {
                (true, false) => (a, b),
                (false, true) => (b, a),
                _ => {
                    others.push(p as u32);
                    continue;
                }
            };
            let at = match groups.iter().position(|g| g.set == set) {
                Some(at) => at,
                None => {
                    groups.push(HeldPartners {
                        set,
                        pairs: Vec::new(),
                        partners: Vec::new(),
                    });
                    groups.len() - 1
                }
            };
            groups[at].pairs.push(p as u32);
            groups[at].partners.push(partner);
        }
        (groups, others)
    }

    /// The moved end's box set, the pairs and their held ends' box sets.
    #[cfg(test)]
    pub(super) fn parts(&self) -> (usize, &[u32], &[usize]) {
        (self.set, &self.pairs, &self.partners)
    }
}

/// Eight held ends' spheres around their lanes ([`lanes_union`]), one coordinate to an array
/// (the last block of a group may have fewer: as many as its pairs).
#[derive(Debug, Clone, Copy)]
pub(super) struct PartnerBlock {
    x: [f32; LANES],
    y: [f32; LANES],
    z: [f32; LANES],
    r: [f32; LANES],
}

/// A box in each lane.
#[derive(Debug, Clone, Copy)]
pub(super) struct Box8<F> {
    c: [F; 3],
    /// Rotation rows: column `i` is the box's axis `i`.
    a: [F; 9],
    h: [f32; 3],
    /// Half extents of its world AABB.
    e: [F; 3],
    /// The largest absolute coordinate of the centre, per lane (for the exact test's margin,
    /// once a box rather than once a pair of boxes).
    reach: F,
}

impl<F: Lane> Box8<F> {
    /// A box of zeros (room to pose one in).
    #[inline(always)]
    fn zero<S: Isa<F = F>>(isa: S) -> Self {
        let z = isa.splat(0.0);
        Self {
            c: [z; 3],
            a: [z; 9],
            h: [0.0; 3],
            e: [z; 3],
            reach: z,
        }
    }

    /// `b` (in a slot's frame) moved by the slot's `pose`, or `b` itself in every lane.
    #[inline(always)]
    fn new<S: Isa<F = F>>(isa: S, b: &Box32, pose: Option<&Pose8<F>>) -> Self {
        let m = isa.splat9(&b.axes);
        let (c, a) = match pose {
            None => (isa.splat3(&b.center), m),
            Some(pose) => (pose.apply(isa, &b.center), pose.rotate(&m)),
        };
        let h = isa.splat3(&b.half);
        let e = arr3(
            #[inline(always)]
            |k| {
                a[3 * k].abs().mul_add(
                    h[0],
                    a[3 * k + 1].abs().mul_add(h[1], a[3 * k + 2].abs() * h[2]),
                )
            },
        );
        let reach = c[0].abs().max(c[1].abs()).max(c[2].abs());
        Self {
            c,
            a,
            h: b.half,
            e,
            reach,
        }
    }

    /// The lanes (bits) in which the world AABBs of `self` and `other`, each grown by `margin`
    /// (as the exact test grows the shapes' AABBs), are apart by more than `slack` on some axis.
    #[inline(always)]
    fn aabbs_apart(&self, other: &Self, margin: F, slack: F) -> u32 {
        let reach = margin + margin + slack;
        let mut apart = (self.c[0] - other.c[0])
            .abs()
            .simd_gt(self.e[0] + other.e[0] + reach);
        for k in 1..3 {
            apart |= (self.c[k] - other.c[k])
                .abs()
                .simd_gt(self.e[k] + other.e[k] + reach);
        }
        apart.to_bitmask()
    }
}

/// The lanes (bits) in which boxes `a` and `b` are separated by more than `margin` along one of
/// the separating-axis test's 15 axes, computed as `collision::oriented_boxes_separated` does;
/// the edge axes only when the face axes leave some of `lanes` unseparated.
#[inline(always)]
fn separated<S: Isa>(isa: S, a: &Box8<S::F>, b: &Box8<S::F>, margin: S::F, lanes: u32) -> u32 {
    // r[i][j] = aᵢ · bⱼ, and t = b's centre in a's frame.
    let r: [[S::F; 3]; 3] = arr3(
        #[inline(always)]
        |i| {
            arr3(
                #[inline(always)]
                |j| {
                    a.a[i].mul_add(
                        b.a[j],
                        a.a[3 + i].mul_add(b.a[3 + j], a.a[6 + i] * b.a[6 + j]),
                    )
                },
            )
        },
    );
    let d: [S::F; 3] = arr3(
        #[inline(always)]
        |k| b.c[k] - a.c[k],
    );
    let t: [S::F; 3] = arr3(
        #[inline(always)]
        |i| a.a[i].mul_add(d[0], a.a[3 + i].mul_add(d[1], a.a[6 + i] * d[2])),
    );
    let slack = isa.splat(PARALLEL_SLACK);
    let ar: [[S::F; 3]; 3] = arr3(
        #[inline(always)]
        |i| {
            arr3(
                #[inline(always)]
                |j| r[i][j].abs() + slack,
            )
        },
    );
    let (ea, eb) = (isa.splat3(&a.h), isa.splat3(&b.h));
    let mut apart = isa.none();
    for i in 0..3 {
        let rb = eb[0].mul_add(ar[i][0], eb[1].mul_add(ar[i][1], eb[2] * ar[i][2]));
        apart |= t[i].abs().simd_gt(ea[i] + rb + margin);
    }
    if apart.to_bitmask() & lanes == lanes {
        return apart.to_bitmask();
    }
    for j in 0..3 {
        let ra = ea[0].mul_add(ar[0][j], ea[1].mul_add(ar[1][j], ea[2] * ar[2][j]));
        let d = t[0].mul_add(r[0][j], t[1].mul_add(r[1][j], t[2] * r[2][j]));
        apart |= d.abs().simd_gt(ra + eb[j] + margin);
    }
    if apart.to_bitmask() & lanes == lanes {
        return apart.to_bitmask();
    }
    for i in 0..3 {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        for j in 0..3 {
            let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
            let ra = ea[i1].mul_add(ar[i2][j], ea[i2] * ar[i1][j]);
            let rb = eb[j1].mul_add(ar[i][j2], eb[j2] * ar[i][j1]);
            let d = t[i2].mul_add(r[i1][j], -(t[i1] * r[i2][j]));
            apart |= d.abs().simd_gt(ra + rb + margin);
        }
    }
    apart.to_bitmask()
}

/// One sphere around a bounding sphere's eight lanes, `[x, y, z, radius]`: lane 0's centre,
/// the largest of every lane's distance from it plus its radius, and [`UNION_SLACK`]. Where two
/// of these are apart, the two links' bounding spheres are apart in every lane with room to
/// spare for the lanes' own rounding, so the lane test would find them apart too. A non-finite
/// lane (no bounding sphere: an infinite radius) gives an infinite radius, which proves nothing.
/// It is kept twice, `[x, y, z, radius]` and `[x, y, z, -radius]`, for [`spheres_apart`].
#[inline(always)]
fn lanes_union<S: Isa>(isa: S, (c, r): &([S::F; 3], S::F)) -> [f32x4; 2] {
    let c0 = [c[0].to_array()[0], c[1].to_array()[0], c[2].to_array()[0]];
    let mut d2 = isa.splat(0.0);
    for k in 0..3 {
        let d = c[k] - isa.splat(c0[k]);
        d2 = d.mul_add(d, d2);
    }
    let reach = d2.sqrt() + *r;
    let far = if reach.is_finite().all() {
        reach.to_array().into_iter().fold(0.0f32, f32::max) + UNION_SLACK
    } else {
        f32::INFINITY
    };
    let [x, y, z] = c0;
    [f32x4::new([x, y, z, far]), f32x4::new([x, y, z, -far])]
}

/// Whether spheres `a` and `b` (each as [`lanes_union`] keeps it) are apart; never for a
/// non-finite one. One subtraction gives the centres' difference and the sum of the radii.
#[inline(always)]
fn spheres_apart(a: &[f32x4; 2], b: &[f32x4; 2]) -> bool {
    let d = a[0] - b[1];
    let [x, y, z, reach] = (d * d).to_array();
    x + y + z > reach
}

/// Sphere `s` of a link at `pose`, relative to `origin` in f32, its radius grown by `slack`.
fn world(pose: &Isometry3<f64>, s: &LinkSphere, origin: &Vector3<f64>, slack: f32) -> [f32; 4] {
    let c = (pose * s.center).coords - origin;
    [c.x as f32, c.y as f32, c.z as f32, s.radius as f32 + slack]
}

impl SphereBatch {
    /// The bounding spheres and shape boxes of the held links of the subset's pairs at the anchor
    /// state, relative to the batch origin.
    #[inline(always)]
    pub(super) fn prepare_held_bounds<S: Store>(
        &self,
        isa: S,
        model: &RobotModel,
        first: &[f64],
        workspace: &mut SphereBatchWorkspace,
    ) {
        let SphereBatchWorkspace {
            held,
            held_poses,
            origin,
            pair_exact_posed,
            lanes,
            lane_boxes_chunk,
            base_far,
            base_frame_of,
            base_frame_values,
            ..
        } = workspace;
        *pair_exact_posed = false;
        // One incremental FK of the anchor state: consecutive batches of a planner's motions
        // mostly share their held values, so little is recomputed.
        let poses = held_poses.get_or_insert_with(|| LinkPoses::new(model));
        held.posed = model.fk_update(first, poses).is_ok();
        let data = S::data(lanes);
        data.lane_boxes.resize_with(self.box_sets.len(), Vec::new);
        lane_boxes_chunk.clear();
        lane_boxes_chunk.resize(self.box_sets.len(), usize::MAX);
        // The frame the pairs are tested in: the world relative to the batch origin, or the
        // base's (whose links fixed there are held links).
        let (to_frame, at_origin) = match &self.base_frame {
            Some(f) => {
                let base = &poses.poses()[f.link];
                *base_far = base.translation.vector.amax() as f32;
                // Fixed in the base's frame, the held links' bounds and boxes there change
                // only with the held values: a planner's motions mostly keep them.
                let values = self.held.iter().map(|&v| first[v].to_bits());
                if held.posed
                    && *base_frame_of == Some(self.identity.0)
                    && values.clone().eq(base_frame_values.iter().copied())
                {
                    return;
                }
                *base_frame_of = held.posed.then_some(self.identity.0);
                base_frame_values.clear();
                base_frame_values.extend(values);
                (base.inverse(), Vector3::zeros())
            }
            None => {
                // What follows overwrites what a base's frame kept.
                *base_frame_of = None;
                (Isometry3::identity(), *origin)
            }
        };
        let framed = |link: usize| to_frame * poses.poses()[link];
        held.bounds.clear();
        held.bounds.extend(self.held_links.iter().map(|h| {
            h.bound
                .map(|b| world(&framed(h.link), &b, &at_origin, BOUND_SLACK))
        }));
        held.boxes.resize_with(self.held_links.len(), Vec::new);
        for (h, boxes) in self.held_links.iter().zip(&mut held.boxes) {
            let at = framed(h.link);
            boxes.clear();
            boxes.extend(
                h.boxes
                    .iter()
                    .map(|(pose, half)| Box32::new(&(at * pose), *half, &at_origin)),
            );
        }
        if let Some(f) = &self.base_frame {
            data.base_fixed.clear();
            data.base_fixed
                .extend(
                    self.links
                        .iter()
                        .zip(&f.rigid_parents)
                        .map(|(link, parent)| {
                            let before =
                                parent.map_or(Isometry3::identity(), |p| framed(p) * link.origin);
                            Pose8::splat(isa, &before, &Vector3::zeros())
                        }),
                );
        }
        self.prepare_set_balls(isa, workspace);
    }

    /// Starts a batch whose anchor matches the last one's ([`SphereBatch::is_prepared`]): the
    /// held links' bounds, boxes and balls stay; the moved links' boxes are posed afresh per
    /// chunk, and the exact pair test's workspace from the anchor poses, as after
    /// [`Self::prepare_held_bounds`].
    pub(super) fn reuse_held_bounds(&self, workspace: &mut SphereBatchWorkspace) {
        workspace.pair_exact_posed = false;
        for stamp in &mut workspace.lane_boxes_chunk {
            if *stamp != WHOLE_BATCH {
                *stamp = usize::MAX;
            }
        }
    }

    /// Appends this chunk's pairs that may touch in some of `lanes` (bits), with those lanes;
    /// the other pairs are proven apart in every lane of `lanes`.
    #[inline(always)]
    pub(super) fn pair_masks<S: Store>(
        &self,
        isa: S,
        workspace: &mut SphereBatchWorkspace,
        lanes: u32,
    ) {
        let chunk = workspace.close_starts.len();
        if !self.pose_pair_frame(isa, workspace) {
            // The base's frame could not be posed: every pair goes to the exact test.
            workspace
                .close
                .extend((0..self.pair_ends.len() as u32).map(|p| (p, lanes)));
            workspace.close_starts.push(workspace.close.len());
            return;
        }
        // Each moved pair link's bounding sphere once, not once per pair (the held ones' are
        // the batch's, [`Self::prepare_set_balls`]).
        for (set, box_set) in self.box_sets.iter().enumerate() {
            if let End::Slot(_) = box_set.end {
                self.set_ball(isa, set, workspace);
            }
        }
        // Taken out for the loop, which needs the workspace.
        let partner_blocks = std::mem::take(&mut workspace.partner_blocks);
        for (group, blocks) in self.held_partners.iter().zip(&partner_blocks) {
            let [u, _] = workspace.set_unions[group.set];
            let [x, y, z, far] = u.to_array();
            let (x, y, z, far) = (isa.splat(x), isa.splat(y), isa.splat(z), isa.splat(far));
            for (block, pairs) in blocks.iter().zip(group.pairs.chunks(LANES)) {
                let (dx, dy, dz) = (
                    isa.load(block.x) - x,
                    isa.load(block.y) - y,
                    isa.load(block.z) - z,
                );
                let d2 = dx.mul_add(dx, dy.mul_add(dy, dz * dz));
                let reach = isa.load(block.r) + far;
                // Not apart where the sum of the radii is infinite (no sphere proves nothing).
                let mut near = d2.simd_le(reach * reach).to_bitmask() & ((1 << pairs.len()) - 1);
                while near != 0 {
                    let p = pairs[near.trailing_zeros() as usize];
                    near &= near - 1;
                    let mask = self.pair_lanes_near(isa, p as usize, chunk, workspace, lanes);
                    if mask != 0 {
                        workspace.close.push((p, mask));
                    }
                }
            }
        }
        workspace.partner_blocks = partner_blocks;
        for &p in &self.moved_pairs {
            let mask = self.pair_lanes(isa, p as usize, chunk, workspace, lanes);
            if mask != 0 {
                workspace.close.push((p, mask));
            }
        }
        workspace.close_starts.push(workspace.close.len());
    }

    /// Poses the slots the pairs' tests read in the frame they are tested in, with the bounds on
    /// the exact test's margin there; `false` when that frame is the base's and the anchor
    /// state could not be posed.
    #[inline(always)]
    fn pose_pair_frame<S: Store>(&self, isa: S, workspace: &mut SphereBatchWorkspace) -> bool {
        let Some(frame) = &self.base_frame else {
            // The world relative to the batch origin: the slots' poses are the scene part's.
            workspace.pair_far = workspace.origin.amax() as f32;
            workspace.pair_reach = 1.0;
            return true;
        };
        if !workspace.held.posed() {
            return false;
        }
        let data = S::data(&mut workspace.lanes);
        let slots = self.links.len();
        let identity = Pose8::splat(isa, &Isometry3::identity(), &Vector3::zeros());
        data.base_poses.resize(slots, identity);
        data.base_bounds.resize(slots, [isa.splat(0.0); 3]);
        for (s, link) in self.links.iter().enumerate() {
            if frame.rigid[s] {
                continue;
            }
            let before = match (link.parent, link.shift) {
                (Parent::Moved(p), _) if frame.rigid[p] => data.base_fixed[s],
                (Parent::Moved(p), Some(t)) => data.base_poses[p].shifted(isa.splat3(&t)),
                (Parent::Moved(p), None) => data.base_poses[p].then(&data.fixed[s]),
                // Not in a plan with the base's frame (`BaseFrame::of`).
                (Parent::Held(_), _) => data.fixed[s],
            };
            let pose = link_moved(isa, link, before, &data.values);
            data.base_poses[s] = pose;
            if let Some(b) = link.bound {
                data.base_bounds[s] = pose.apply(isa, &[b[0], b[1], b[2]]);
            }
        }
        // A world point is the base's position (the anchor's, moved by the lane's (x, y), whose
        // turn leaves each coordinate below |x| + |y|) plus its turned coordinates in the base's
        // frame, each at most √3 times their largest.
        let moved = data.values[0].abs() + data.values[1].abs();
        let moved = moved.to_array().into_iter().fold(0.0f32, f32::max);
        workspace.pair_far = workspace.base_far + moved;
        workspace.pair_reach = 3.0f32.sqrt() * (1.0 + 1e-6);
        true
    }

    /// Box set `set`'s bounding sphere in the lanes, and the sphere around its lanes; without
    /// one (no geometry, or a held link unposed) it reaches everywhere, so proves nothing.
    #[inline(always)]
    fn set_ball<S: Store>(&self, isa: S, set: usize, workspace: &mut SphereBatchWorkspace) {
        let ball = self
            .end_bound(isa, self.box_sets[set].end, workspace)
            .unwrap_or(([isa.splat(0.0); 3], isa.splat(f32::INFINITY)));
        workspace.set_unions[set] = lanes_union(isa, &ball);
        S::data(&mut workspace.lanes).set_balls[set] = ball;
    }

    /// Room for every box set's bounding spheres, and the held links' (the same in every
    /// chunk), once a batch.
    #[inline(always)]
    fn prepare_set_balls<S: Store>(&self, isa: S, workspace: &mut SphereBatchWorkspace) {
        let sets = self.box_sets.len();
        S::data(&mut workspace.lanes)
            .set_balls
            .resize(sets, ([isa.splat(0.0); 3], isa.splat(0.0)));
        workspace.set_unions.resize(sets, [f32x4::ZERO; 2]);
        for (set, box_set) in self.box_sets.iter().enumerate() {
            if let End::Held(_) = box_set.end {
                self.set_ball(isa, set, workspace);
            }
        }
        let SphereBatchWorkspace {
            set_unions,
            partner_blocks,
            ..
        } = workspace;
        partner_blocks.resize_with(self.held_partners.len(), Vec::new);
        for (group, blocks) in self.held_partners.iter().zip(partner_blocks) {
            blocks.clear();
            blocks.extend(group.partners.chunks(LANES).map(|sets| {
                let mut block = PartnerBlock {
                    x: [0.0; LANES],
                    y: [0.0; LANES],
                    z: [0.0; LANES],
                    r: [0.0; LANES],
                };
                for (k, &set) in sets.iter().enumerate() {
                    let [x, y, z, far] = set_unions[set][0].to_array();
                    (block.x[k], block.y[k], block.z[k], block.r[k]) = (x, y, z, far);
                }
                block
            }));
        }
    }

    /// The lanes of `lanes` in which pair `p` is not proven apart: neither by its bounding
    /// spheres nor by the separating-axis test of every pair of its shapes' boxes.
    #[inline(always)]
    fn pair_lanes<S: Store>(
        &self,
        isa: S,
        p: usize,
        chunk: usize,
        workspace: &mut SphereBatchWorkspace,
        lanes: u32,
    ) -> u32 {
        let sets = self.pair_boxes[p];
        // Most pairs are far apart in all eight lanes: one scalar test of their lanes' unions
        // spares the lane test.
        let (ua, ub) = (
            &workspace.set_unions[sets[0]],
            &workspace.set_unions[sets[1]],
        );
        if spheres_apart(ua, ub) {
            return 0;
        }
        self.pair_lanes_near(isa, p, chunk, workspace, lanes)
    }

    /// As [`Self::pair_lanes`] for a pair whose spheres around the lanes meet.
    #[inline(always)]
    fn pair_lanes_near<S: Store>(
        &self,
        isa: S,
        p: usize,
        chunk: usize,
        workspace: &mut SphereBatchWorkspace,
        lanes: u32,
    ) -> u32 {
        let sets = self.pair_boxes[p];
        let balls = &S::data(&mut workspace.lanes).set_balls;
        let (a, b) = (&balls[sets[0]], &balls[sets[1]]);
        let mut d2 = isa.splat(0.0);
        for k in 0..3 {
            let d = a.0[k] - b.0[k];
            d2 = d.mul_add(d, d2);
        }
        let reach = a.1 + b.1;
        let close = d2.simd_le(reach * reach).to_bitmask() & lanes;
        if close == 0 {
            return 0;
        }
        self.boxes_unproven(isa, sets, chunk, workspace, close)
    }

    /// The lanes of `close` in which some pair of the shape boxes of box sets `sets` is
    /// separated neither by their AABBs nor along one of the separating axes.
    #[inline(always)]
    fn boxes_unproven<S: Store>(
        &self,
        isa: S,
        sets: [usize; 2],
        chunk: usize,
        workspace: &mut SphereBatchWorkspace,
        close: u32,
    ) -> u32 {
        for set in sets {
            self.pose_boxes(isa, set, chunk, workspace);
        }
        // The exact test's margin grows with the distance from the world origin.
        let (far, reach) = (workspace.pair_far, workspace.pair_reach);
        let lane_boxes = &S::data(&mut workspace.lanes).lane_boxes;
        let (boxes_a, boxes_b) = (&lane_boxes[sets[0]], &lane_boxes[sets[1]]);
        // No boxes (no shapes, or a held link unposed): nothing proven.
        if boxes_a.is_empty() || boxes_b.is_empty() {
            return close;
        }
        let base = isa.splat(BOUND_MARGIN as f32 + 1e-6 * far);
        // A lane is proven apart when every shape pair is; one pair not separated keeps it for
        // the exact test.
        let mut unproven = 0;
        for x in boxes_a {
            for y in boxes_b {
                // The exact test's margin at these boxes (an upper bound on it).
                let margin = base + isa.splat(1e-6 * reach) * x.reach.max(y.reach);
                let open = close & !unproven;
                // The exact test's first shape-pair step: their AABBs, far cheaper than the axes.
                let aabb = x.aabbs_apart(y, margin, isa.splat(PAIR_SLACK));
                if aabb & open == open {
                    continue;
                }
                let axes = separated(isa, x, y, margin + isa.splat(PAIR_SLACK), open & !aabb);
                unproven |= open & !(aabb | axes);
                if unproven == close {
                    return close;
                }
            }
        }
        unproven
    }

    /// A pair end's bounding sphere in the lanes (a moved end's is its slot's, which covers the
    /// link's), `None` when there is none to prove anything with.
    #[inline(always)]
    fn end_bound<S: Store>(
        &self,
        isa: S,
        end: End,
        workspace: &mut SphereBatchWorkspace,
    ) -> Option<([S::F; 3], S::F)> {
        match end {
            End::Slot(slot) => self.links[slot].bound.map(|b| {
                let data: &LaneData<S::F> = S::data(&mut workspace.lanes);
                let centre = match self.base_frame {
                    Some(_) => data.base_bounds[slot],
                    None => data.slot_bounds[slot],
                };
                (centre, isa.splat(b[3]))
            }),
            End::Held(h) => {
                let held = &workspace.held;
                let b = held.bounds[h].filter(|_| held.posed)?;
                Some((isa.splat3(&[b[0], b[1], b[2]]), isa.splat(b[3])))
            }
        }
    }

    /// Poses box set `set` in the lanes for chunk `chunk`, once: a link's boxes serve all its
    /// pairs. A held link's are its anchor boxes in every lane (none when it is unposed), posed
    /// once for the whole batch.
    #[inline(always)]
    fn pose_boxes<S: Store>(
        &self,
        isa: S,
        set: usize,
        chunk: usize,
        workspace: &mut SphereBatchWorkspace,
    ) {
        let SphereBatchWorkspace {
            lanes,
            lane_boxes_chunk,
            held,
            ..
        } = workspace;
        let stamp = match self.box_sets[set].end {
            End::Slot(_) => chunk,
            End::Held(_) => WHOLE_BATCH,
        };
        if lane_boxes_chunk[set] == stamp {
            return;
        }
        lane_boxes_chunk[set] = stamp;
        let LaneData {
            poses,
            base_poses,
            lane_boxes,
            ..
        } = S::data(lanes);
        let poses = match self.base_frame {
            Some(_) => base_poses,
            None => poses,
        };
        let out = &mut lane_boxes[set];
        // Posed in place: a box is several hundred bytes, and a push would build it aside and
        // copy it.
        match self.box_sets[set].end {
            End::Slot(slot) => {
                let (pose, boxes) = (&poses[slot], &self.box_sets[set].boxes);
                out.resize(boxes.len(), Box8::zero(isa));
                for (to, b) in out.iter_mut().zip(boxes) {
                    *to = Box8::new(isa, b, Some(pose));
                }
            }
            End::Held(h) if held.posed => {
                out.clear();
                out.extend(held.boxes[h].iter().map(|b| Box8::new(isa, b, None)));
            }
            End::Held(_) => out.clear(),
        }
    }
}
