//! The sphere check of many states at once: the states of one moving set of variables (a motion
//! segment's interpolated states, say) are checked eight at a time, one state per SIMD lane, in
//! AVX2 where the processor has it and in the target's baseline otherwise (module `lanes`).
//!
//! Only the links the variables move (and that carry geometry) are posed, in structure-of-arrays
//! form (each of a pose's twelve numbers is one eight-lane value holding it for eight states); a
//! link fixed to a moved one rides on its parent's pose. The box around all links' bounding
//! spheres in all eight lanes is compared with the obstacles' boxes; only the obstacles it meets are tested, each
//! link through its bounding sphere, then blocks of [`GROUP`] groups of [`GROUP`] spheres, each
//! under its own bound, eight lanes at a time; a chunk stops at the first link after which every
//! lane has met the scene. For the full check ([`SphereBatch::check`]) the same bounding spheres,
//! then the separating-axis test of the links' shape boxes, prove self-collision pairs apart in
//! each lane (module `self_pairs`, in the base's frame where the base moves); only the (lane,
//! pair) left go to the exact pair test, which re-poses just their links.
//!
//! The batch is anchored on its first well-formed state: the links the variables do not move are
//! posed for it, and the other states must hold its values there (those that do not are checked
//! one by one).
//!
//! **Precision.** The lanes compute in f32, and positions are taken relative to a point of the
//! batch (the anchor state's pose of the first moved link), so the numbers the lanes hold are
//! robot-sized (a few metres) wherever the robot stands; so are the moved variables' values, which
//! a state must hold within ±1 000 (rad, or m from the anchor's base position) to go into the
//! lanes (a joint turned further is checked one by one). One f32 operation on such numbers
//! rounds by at most 2⁻²⁴ of the magnitude, under 0.3 µm at 4 m; a sphere centre goes through at
//! most a few hundred of them down the PR2's chains (each pose product is three-term sums), so it
//! is off by well under 0.1 mm, and the obstacles' data are rounded the same way. Every sphere's
//! radius carries the 1 mm bound margin, which covers this more than tenfold: the batch stays
//! sound against the exact checks. It may answer differently from the f64
//! [`SphereModel::links_touch_scene`] only for a sphere within about a micrometre of touching,
//! which the tests' random states never hit.

use collision::ObstacleShape;
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

use super::LinkSphere;
use super::spheres::{SphereModel, SphereScene, enclosing};
use super::{CollisionSubset, CollisionWorkspace};
use crate::fk::LinkPoses;
use crate::model::{JointKind, JointValue, RobotModel};
use lanes::{Baseline, Isa, LANES, Lane, Mask, arr3, arr9};
use self_pairs::{Box8, BoxSet, HeldBounds, HeldLink, HeldPartners, PartnerBlock, shape_boxes};

pub use lanes::Simd;

mod lanes;
mod self_pairs;

/// Which [`SphereBatch`] or [`SphereScene`] a workspace's prepared anchor data were made for:
/// unique per construction and kept by clones (neither changes once made), so a workspace used
/// with another batch or scene prepares afresh. Equality of batches or scenes is of their
/// content and ignores it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Identity(u64);

impl Identity {
    pub(super) fn new() -> Self {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        Self(NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed))
    }
}

impl PartialEq for Identity {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// Most spheres under one group bound: a link's hundreds of spheres (the base's) are tested only
/// in the groups whose bound meets an obstacle.
const GROUP: usize = 8;

/// Largest magnitude of a moved variable's value in the lanes (rad or m; the base position
/// relative to the anchor's). Below it an f32 value is off by at most 2⁻²⁴ · 1 000 ≈ 0.06 mrad
/// or 0.06 mm, within what the module docs' precision account allows; a continuous joint
/// turned thousands of times, where an f32 angle would be off by whole degrees, is checked one
/// by one in f64 instead.
const LANE_RANGE: f64 = 1_000.0;

/// Slack (m) on a link's bounding sphere in f32, so that its test never drops a lane the
/// sphere tests would find in contact (rounding, see the module docs).
const BOUND_SLACK: f32 = 1e-4;

/// A rigid transform in each of eight lanes: rotation rows, then translation.
#[derive(Debug, Clone, Copy)]
struct Pose8<F> {
    r: [F; 9],
    t: [F; 3],
}

impl<F: Lane> Pose8<F> {
    /// `pose` in every lane, its translation shifted by `-origin`.
    #[inline(always)]
    fn splat<S: Isa<F = F>>(isa: S, pose: &Isometry3<f64>, origin: &Vector3<f64>) -> Self {
        let m = pose.rotation.to_rotation_matrix();
        let t = pose.translation.vector - origin;
        Self {
            r: arr9(
                #[inline(always)]
                |k| isa.splat(m[(k / 3, k % 3)] as f32),
            ),
            t: arr3(
                #[inline(always)]
                |k| isa.splat(t[k] as f32),
            ),
        }
    }

    /// The rotation by angle `q` (per lane) about unit axis `a` (Rodrigues' formula).
    #[inline(always)]
    fn rotation<S: Isa<F = F>>(isa: S, a: &[f32; 3], q: F) -> Self {
        let (s, c) = q.sin_cos();
        let v = isa.splat(1.0) - c;
        let [x, y, z] = isa.splat3(a);
        let o = isa.splat(0.0);
        Self {
            r: [
                c + v * x * x,
                v * x * y - s * z,
                v * x * z + s * y,
                v * x * y + s * z,
                c + v * y * y,
                v * y * z - s * x,
                v * x * z - s * y,
                v * y * z + s * x,
                c + v * z * z,
            ],
            t: [o, o, o],
        }
    }

    /// The planar motion by (`dx`, `dy`) and a turn `theta` about z.
    #[inline(always)]
    fn planar<S: Isa<F = F>>(isa: S, dx: F, dy: F, theta: F) -> Self {
        let (s, c) = theta.sin_cos();
        let (o, i) = (isa.splat(0.0), isa.splat(1.0));
        Self {
            r: [c, -s, o, s, c, o, o, o, i],
            t: [dx, dy, o],
        }
    }

    /// `self ∘ other`.
    #[inline(always)]
    fn then(&self, other: &Self) -> Self {
        Self {
            r: self.rotate(&other.r),
            t: self.apply_v(other.t),
        }
    }

    /// This pose's rotation times the rotation `m` (rows).
    #[inline(always)]
    fn rotate(&self, m: &[F; 9]) -> [F; 9] {
        let a = &self.r;
        arr9(
            #[inline(always)]
            |k| {
                let (i, j) = (k / 3, k % 3);
                a[3 * i].mul_add(
                    m[j],
                    a[3 * i + 1].mul_add(m[3 + j], a[3 * i + 2] * m[6 + j]),
                )
            },
        )
    }

    /// `self ∘ translation(d)`: the rotation kept, the translation moved by the turned `d`.
    /// (By value, changed in place: a copy of the pose costs as much as the change.)
    #[inline(always)]
    fn shifted(mut self, d: [F; 3]) -> Self {
        self.t = self.apply_v(d);
        self
    }

    /// `self ∘ rotation(e_k, q)`: a turn about coordinate axis `k` changes only the two other
    /// columns (by value, changed in place, as [`Self::shifted`]).
    #[inline(always)]
    fn turned(mut self, k: usize, q: F) -> Self {
        let (s, c) = q.sin_cos();
        // The columns (i, j) such that (i, j, k) is a cyclic order of the axes.
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        for row in 0..3 {
            let (a, b) = (self.r[3 * row + i], self.r[3 * row + j]);
            self.r[3 * row + i] = c.mul_add(a, s * b);
            self.r[3 * row + j] = c.mul_add(b, -(s * a));
        }
        self
    }

    /// The point `p` (per lane) moved by this pose.
    #[inline(always)]
    fn apply_v(&self, p: [F; 3]) -> [F; 3] {
        let r = &self.r;
        arr3(
            #[inline(always)]
            |i| {
                r[3 * i].mul_add(
                    p[0],
                    r[3 * i + 1].mul_add(p[1], r[3 * i + 2].mul_add(p[2], self.t[i])),
                )
            },
        )
    }

    /// The point `p` (the same in every lane) moved by this pose.
    #[inline(always)]
    fn apply<S: Isa<F = F>>(&self, isa: S, p: &[f32; 3]) -> [F; 3] {
        self.apply_v(isa.splat3(p))
    }
}

/// How a moved link's pose follows from the lanes' variables.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Motion {
    /// A fixed joint: the constant part only.
    Fixed,
    /// A revolute or continuous joint about `axis` by `multiplier · state[variable] + offset`;
    /// `basis` names the axis when it is a coordinate axis (index, sign), the usual case, which
    /// turns two columns instead of multiplying matrices.
    Turn {
        axis: [f32; 3],
        basis: Option<(usize, f32)>,
        variable: usize,
        multiplier: f32,
        offset: f32,
    },
    /// A prismatic joint along `axis`, the value as for `Turn`.
    Slide {
        axis: [f32; 3],
        variable: usize,
        multiplier: f32,
        offset: f32,
    },
    /// The planar base (variables 0, 1, 2), its position relative to the anchor state's.
    Planar,
}

/// Where a moved link's parent pose comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Parent {
    /// A link the variables do not move (its pose is the anchor state's), or none for the root.
    Held(Option<usize>),
    /// An earlier moved link, by its place in [`SphereBatch::links`].
    Moved(usize),
}

/// Where one link of a self-collision pair is: carried by a moved slot (its bounding sphere
/// covers the link's), or held (by its place in [`SphereBatch::held_links`], posed at the
/// anchor state).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum End {
    Slot(usize),
    Held(usize),
}

/// The base's frame, in which a batch that moves the base tests its self-collision pairs: the
/// links only the base moves (and held joints) are fixed there, so they are posed once a batch,
/// like held links, and the others spread only by their own joints.
#[derive(Debug, Clone, PartialEq)]
struct BaseFrame {
    /// The base's slot and link.
    slot: usize,
    link: usize,
    /// Per slot, whether it is fixed in the base's frame.
    rigid: Vec<bool>,
    /// Per slot not fixed there whose parent slot is, that parent's link.
    rigid_parents: Vec<Option<usize>>,
}

impl BaseFrame {
    /// The base's frame of a plan whose slots are `links` (of `slot_links`) and whose moving
    /// variables are `moving` (sorted): `None` unless the base moves and every other slot
    /// hangs below it.
    fn of(links: &[BatchLink], slot_links: &[usize], moving: &[usize]) -> Option<Self> {
        let slot = links.iter().position(|l| l.motion == Motion::Planar)?;
        let mut rigid = vec![false; links.len()];
        for (s, link) in links.iter().enumerate() {
            rigid[s] = s == slot
                || match link.parent {
                    Parent::Moved(p) => {
                        rigid[p]
                            && match link.motion {
                                Motion::Fixed => true,
                                Motion::Turn { variable, .. } | Motion::Slide { variable, .. } => {
                                    moving.binary_search(&variable).is_err()
                                }
                                Motion::Planar => false,
                            }
                    }
                    Parent::Held(_) => return None,
                };
        }
        let rigid_parents = links
            .iter()
            .enumerate()
            .map(|(s, link)| match link.parent {
                Parent::Moved(p) if rigid[p] && !rigid[s] => Some(slot_links[p]),
                _ => None,
            })
            .collect();
        Some(Self {
            slot,
            link: slot_links[slot],
            rigid,
            rigid_parents,
        })
    }
}

/// One moved link of a batch plan.
#[derive(Debug, Clone, PartialEq)]
struct BatchLink {
    parent: Parent,
    /// The link's pose in its parent's frame before its joint moves (joint origin; for the base,
    /// the base origin).
    origin: Isometry3<f64>,
    /// `origin`'s translation when its rotation is the identity (as URDF joints mostly are), so
    /// posing below a moved parent is a shift, not a product.
    shift: Option<[f32; 3]>,
    motion: Motion,
    /// Spheres in the link frame, with those of the links fixed to it: x, y, z, radius.
    spheres: Vec<[f32; 4]>,
    /// Runs of `spheres` (at most [`GROUP`], neighbours in a shape's grid), each with a bounding
    /// sphere (with [`BOUND_SLACK`]), tested before its spheres.
    groups: Vec<([f32; 4], std::ops::Range<usize>)>,
    /// Runs of `groups` (at most [`GROUP`]), each with a bounding sphere of all their spheres
    /// (with [`BOUND_SLACK`]), tested before its groups.
    blocks: Vec<([f32; 4], std::ops::Range<usize>)>,
    /// The bounding sphere, with [`BOUND_SLACK`]; `None` without geometry.
    bound: Option<[f32; 4]>,
}

impl BatchLink {
    /// A link without spheres yet.
    fn new(parent: Parent, origin: Isometry3<f64>, motion: Motion) -> Self {
        let shift = (origin.rotation == UnitQuaternion::identity())
            .then(|| axis_f32(&origin.translation.vector));
        Self {
            parent,
            origin,
            shift,
            motion,
            spheres: Vec::new(),
            groups: Vec::new(),
            blocks: Vec::new(),
            bound: None,
        }
    }
}

/// A plan for checking many states of one set of moving variables against the scene with the
/// sphere model, eight states at a time (module docs). Made by [`SphereModel::batch`].
#[derive(Debug, Clone, PartialEq)]
pub struct SphereBatch {
    links: Vec<BatchLink>,
    /// The moving variables (sorted, each once) and the others.
    moving: Vec<usize>,
    held: Vec<usize>,
    /// Per moving variable, its index and limits (infinite where it has none).
    moving_limits: Vec<(usize, f64, f64)>,
    /// `held` as runs of consecutive variables (an arm's neighbours are whole groups).
    held_runs: Vec<std::ops::Range<usize>>,
    /// Per self-collision pair of the subset, where each link's spheres come from.
    pair_ends: Vec<[End; 2]>,
    /// Per pair, each end's place in `box_sets`.
    pair_boxes: Vec<[usize; 2]>,
    /// Per link of the pairs, its shape boxes (posed in the lanes once a chunk, for all its
    /// pairs).
    box_sets: Vec<BoxSet>,
    /// The pairs with one moved end, grouped by it (their first test, eight at a time).
    held_partners: Vec<HeldPartners>,
    /// The other pairs (both ends moved), tested one at a time.
    moved_pairs: Vec<u32>,
    /// The held links of those pairs, with their shape boxes (where the pairs are tested in the
    /// base's frame, the links fixed in it too).
    held_links: Vec<HeldLink>,
    /// Where the base moves, the pairs are tested in its frame (module docs).
    base_frame: Option<BaseFrame>,
    /// Per pair, the moved links whose poses its exact test needs (its links and their moved
    /// ancestors), in link order.
    pair_chains: Vec<Vec<usize>>,
    subset: CollisionSubset,
    /// The variables whose values at the anchor state the batch-wide preparation reads (module
    /// docs): the held ones, and the base position when the base moves.
    anchor_variables: Vec<usize>,
    identity: Identity,
}

/// One obstacle for the lanes: relative to the batch origin, in f32.
#[derive(Debug, Clone, Copy)]
struct Obstacle8 {
    /// World-to-obstacle rotation rows.
    to_local: [f32; 9],
    center: [f32; 3],
    shape: Shape8,
    lo: [f32; 3],
    hi: [f32; 3],
}

#[derive(Debug, Clone, Copy)]
enum Shape8 {
    Box([f32; 3]),
    Cylinder { radius: f32, half_height: f32 },
}

/// Scratch space of [`SphereBatch::scene_clear`], reused between calls.
#[derive(Debug, Clone)]
pub struct SphereBatchWorkspace {
    /// The lane values kept between chunks and batches, per instruction set.
    lanes: LaneStores,
    /// Obstacles the box around all bounding spheres meets.
    candidates: Vec<usize>,
    obstacles: Vec<Obstacle8>,
    /// The scene `obstacles` were made from.
    obstacles_scene: Option<u64>,
    near: Vec<usize>,
    /// The batch origin (module docs).
    origin: Vector3<f64>,
    /// States checked one by one.
    odd: Vec<usize>,
    /// Whether the chunks also find which self-collision pairs may touch ([`SphereBatch::check`]).
    with_pairs: bool,
    /// Per held link of the pairs, its bounding sphere and shape boxes at the anchor state.
    held: HeldBounds,
    /// Per box set, the chunk (its place in the batch) its boxes in the lanes are for.
    lane_boxes_chunk: Vec<usize>,
    /// Per box set, one sphere around its bounding sphere's eight lanes.
    set_unions: Vec<[wide::f32x4; 2]>,
    /// Bounds on the exact pair test's margin in this chunk: the world coordinates' largest
    /// magnitude is at most `pair_far` plus `pair_reach` times a box centre's in the frame the
    /// pairs are tested in.
    pair_far: f32,
    pair_reach: f32,
    /// The base link's largest world coordinate at the anchor state (for `pair_far`).
    base_far: f32,
    /// The batch (by identity) and the bits of its held values that the held links' bounds and
    /// boxes in the base's frame were last made for.
    base_frame_of: Option<u64>,
    base_frame_values: Vec<u64>,
    /// Per group of [`SphereBatch::held_partners`], its held ends' spheres around their lanes,
    /// eight to a block (made with those spheres, once a batch).
    partner_blocks: Vec<Vec<PartnerBlock>>,
    /// Per chunk, the pairs (by index, with a lane mask) whose spheres meet in some of its lanes
    /// that are clear of the scene: chunk `c`'s are `close[close_starts[c]..close_starts[c + 1]]`.
    close: Vec<(u32, u32)>,
    close_starts: Vec<usize>,
    /// Per state, its chunk and lane, `None` for a state checked one by one.
    lane_of: Vec<Option<(usize, usize)>>,
    /// The pairs to test exactly for one state, and the moved links they need posed.
    near_pairs: Vec<(usize, usize)>,
    near_links: Vec<usize>,
    /// The exact pair test's workspace for the lanes: the anchor state's poses, with only the
    /// links of the pairs under test re-posed for each state.
    pair_exact: CollisionWorkspace,
    /// Whether `pair_exact` holds the current batch's anchor poses.
    pair_exact_posed: bool,
    /// Link poses of the last batch's anchor state (for the held pair ends).
    held_poses: Option<LinkPoses>,
    /// The state the current batch is anchored on: its first well-formed one.
    anchor: usize,
    /// What the batch-wide preparation (the held links' poses, the origin, the obstacles and,
    /// with pairs, the held links' bounds) was last made for: the batch, the scene and the bits
    /// of the anchor's values of [`SphereBatch::anchor_variables`]. A batch whose anchor matches
    /// reuses it: a planner's motions all hold the same values, so for a plan that keeps the
    /// base still only its first batch prepares.
    prepared: Option<(u64, u64)>,
    prepared_values: Vec<u64>,
    /// Whether the held links' bounds are part of that preparation (made by the first full
    /// check since).
    held_prepared: bool,
    simd: Simd,
}

/// The lane values a workspace keeps between chunks and batches, for one instruction set.
#[derive(Debug, Clone)]
struct LaneData<F> {
    poses: Vec<Pose8<F>>,
    fixed: Vec<Pose8<F>>,
    /// Per moved link with geometry: its slot and its bounding sphere's centre in the lanes.
    bounds: Vec<(usize, [F; 3])>,
    /// Per state variable, its value in the lanes (the base position relative to the first
    /// state's).
    values: Vec<F>,
    /// Per slot, its bounding sphere's centre in the lanes of the current chunk.
    slot_bounds: Vec<[F; 3]>,
    /// Per box set, its boxes in the lanes (for the chunk `lane_boxes_chunk` names).
    lane_boxes: Vec<Vec<Box8<F>>>,
    /// Per box set, its link's bounding sphere in the lanes of the current chunk.
    set_balls: Vec<([F; 3], F)>,
    /// Where the pairs are tested in the base's frame: per slot not fixed there, its pose and
    /// bounding sphere's centre in that frame in the current chunk, and for those whose parent
    /// slot is fixed there, their pose before their joint moves (the batch's).
    base_poses: Vec<Pose8<F>>,
    base_bounds: Vec<[F; 3]>,
    base_fixed: Vec<Pose8<F>>,
}

impl<F> Default for LaneData<F> {
    fn default() -> Self {
        Self {
            poses: Vec::new(),
            fixed: Vec::new(),
            bounds: Vec::new(),
            values: Vec::new(),
            slot_bounds: Vec::new(),
            lane_boxes: Vec::new(),
            set_balls: Vec::new(),
            base_poses: Vec::new(),
            base_bounds: Vec::new(),
            base_fixed: Vec::new(),
        }
    }
}

/// A workspace's [`LaneData`] for each instruction set.
#[derive(Debug, Clone, Default)]
struct LaneStores {
    baseline: LaneData<wide::f32x8>,
    #[cfg(target_arch = "x86_64")]
    avx: LaneData<lanes::Avx8>,
}

/// An instruction set with its place in [`LaneStores`].
trait Store: Isa {
    fn data(stores: &mut LaneStores) -> &mut LaneData<Self::F>;
}

impl Store for Baseline {
    #[inline(always)]
    fn data(stores: &mut LaneStores) -> &mut LaneData<wide::f32x8> {
        &mut stores.baseline
    }
}

#[cfg(target_arch = "x86_64")]
impl Store for pulp::x86::V3 {
    #[inline(always)]
    fn data(stores: &mut LaneStores) -> &mut LaneData<lanes::Avx8> {
        &mut stores.avx
    }
}

/// Lane work generic over the instruction set, for [`run`].
trait WithIsa {
    type Output;
    fn call<S: Store>(self, isa: S) -> Self::Output;
}

/// `job` on the best instruction set `simd` allows and the processor has, everything it inlines
/// compiled for that set ([`lanes`]).
#[inline(always)]
fn run<J: WithIsa>(simd: Simd, job: J) -> J::Output {
    #[cfg(target_arch = "x86_64")]
    if simd == Simd::Best
        && let Some(v3) = pulp::x86::V3::try_new()
    {
        return v3.vectorize(
            #[inline(always)]
            || job.call(v3),
        );
    }
    let _ = simd;
    job.call(Baseline)
}

impl SphereBatchWorkspace {
    /// A workspace for batches of `model`.
    pub fn new(model: &RobotModel) -> Self {
        Self {
            lanes: LaneStores::default(),
            candidates: Vec::new(),
            obstacles: Vec::new(),
            obstacles_scene: None,
            near: Vec::new(),
            origin: Vector3::zeros(),
            odd: Vec::new(),
            with_pairs: false,
            held: HeldBounds::default(),
            lane_boxes_chunk: Vec::new(),
            set_unions: Vec::new(),
            partner_blocks: Vec::new(),
            pair_far: 0.0,
            pair_reach: 1.0,
            base_far: 0.0,
            base_frame_of: None,
            base_frame_values: Vec::new(),
            close: Vec::new(),
            close_starts: Vec::new(),
            lane_of: Vec::new(),
            near_pairs: Vec::new(),
            near_links: Vec::new(),
            pair_exact: model.collision_workspace(),
            pair_exact_posed: false,
            held_poses: None,
            anchor: 0,
            prepared: None,
            prepared_values: Vec::new(),
            held_prepared: false,
            simd: Simd::default(),
        }
    }

    /// The instruction set the chunks run with ([`Simd::Best`] unless set).
    pub fn simd(&self) -> Simd {
        self.simd
    }

    /// Runs the chunks with `simd` from now on (the next batch prepares afresh).
    pub fn set_simd(&mut self, simd: Simd) {
        self.simd = simd;
        self.prepared = None;
        self.base_frame_of = None;
    }
}

/// A sphere as the lanes read it: x, y, z, radius.
fn sphere_f32(s: &LinkSphere) -> [f32; 4] {
    [s.center.x, s.center.y, s.center.z, s.radius].map(|v| v as f32)
}

/// What the lanes subtract from variable `v`: the anchor state's base position, for `x` and `y`
/// (module docs), else nothing.
fn base_shift(first: &[f64], v: usize) -> f64 {
    if v < 2 { first[v] } else { 0.0 }
}

/// `(k, ±1)` when `axis` is ± the k-th coordinate axis exactly.
fn basis_axis(axis: &Vector3<f64>) -> Option<(usize, f32)> {
    (0..3).find_map(|k| {
        let rest_zero = (0..3).all(|j| j == k || axis[j] == 0.0);
        (rest_zero && axis[k].abs() == 1.0).then(|| (k, axis[k].signum() as f32))
    })
}

/// Per link, whether `moved` (the links a batch's variables move) lists it.
fn place_moved(moved: &[usize], model: &RobotModel) -> Vec<bool> {
    let mut is_moved = vec![false; model.links.len()];
    for &l in moved {
        is_moved[l] = true;
    }
    is_moved
}

/// The moved links among `ends` and their ancestors, in link order: what a pair's exact test
/// needs re-posed when every held link keeps its anchor pose.
fn moved_chains(model: &RobotModel, is_moved: &[bool], ends: [usize; 2]) -> Vec<usize> {
    let mut chain = Vec::new();
    for mut link in ends {
        while is_moved[link] {
            chain.push(link);
            match model.links[link].parent {
                Some(p) => link = p,
                None => break,
            }
        }
    }
    chain.sort_unstable();
    chain.dedup();
    chain
}

fn axis_f32(axis: &Vector3<f64>) -> [f32; 3] {
    [axis.x as f32, axis.y as f32, axis.z as f32]
}

impl SphereModel {
    /// The batch plan for states that differ only in `variables` (state indices): the links they
    /// move that carry geometry (or have some below them), and the self-collision pairs
    /// [`RobotModel::collision_subset`] keeps for them.
    pub fn batch(&self, model: &RobotModel, variables: &[usize]) -> SphereBatch {
        let moved = model.links_moved_by(variables);
        // Per link: the slot whose pose carries it, and its pose in that slot's frame.
        let mut place: Vec<Option<(usize, Isometry3<f64>)>> = vec![None; model.links.len()];
        let mut links: Vec<BatchLink> = Vec::with_capacity(moved.len());
        // Per slot, the link whose frame it is.
        let mut slot_links: Vec<usize> = Vec::with_capacity(moved.len());
        // Per slot, its spheres in runs of at most GROUP, a run from one link.
        let mut gathered: Vec<Vec<Vec<LinkSphere>>> = Vec::with_capacity(moved.len());
        // Links with no geometry at or below them (tool frames, sensors) need no pose.
        let carries = |link: usize| {
            (link..model.links[link].subtree_end).any(|l| !self.link_spheres(l).is_empty())
        };
        for &link in moved.iter().filter(|&&l| carries(l)) {
            let (origin, motion) = link_motion(model, link);
            let parent = model.links[link].parent;
            let here = match (parent.and_then(|p| place[p]), motion) {
                // Below a moved link through a fixed joint: it rides on its parent's slot, its
                // spheres moved into that slot's frame.
                (Some((slot, offset)), Motion::Fixed) => (slot, offset * origin),
                (above, _) => {
                    let (parent, origin) = match above {
                        Some((slot, offset)) => (Parent::Moved(slot), offset * origin),
                        None => (Parent::Held(parent), origin),
                    };
                    links.push(BatchLink::new(parent, origin, motion));
                    slot_links.push(link);
                    gathered.push(Vec::new());
                    (links.len() - 1, Isometry3::identity())
                }
            };
            place[link] = Some(here);
            let moved_in: Vec<LinkSphere> = self
                .link_spheres(link)
                .iter()
                .map(|s| LinkSphere {
                    center: here.1 * s.center,
                    radius: s.radius,
                })
                .collect();
            gathered[here.0].extend(moved_in.chunks(GROUP).map(<[LinkSphere]>::to_vec));
        }
        for (link, runs) in links.iter_mut().zip(&gathered) {
            let bound = |spheres: &[LinkSphere]| {
                enclosing(spheres).map(|b| {
                    let mut b = sphere_f32(&b);
                    b[3] += BOUND_SLACK;
                    b
                })
            };
            for block in runs.chunks(GROUP) {
                let first_group = link.groups.len();
                for run in block {
                    let start = link.spheres.len();
                    link.spheres.extend(run.iter().map(sphere_f32));
                    if let Some(b) = bound(run) {
                        link.groups.push((b, start..link.spheres.len()));
                    }
                }
                if let Some(b) = bound(&block.concat()) {
                    link.blocks.push((b, first_group..link.groups.len()));
                }
            }
            link.bound = bound(&runs.concat());
        }
        let mut moving: Vec<usize> = variables
            .iter()
            .copied()
            .filter(|&v| v < model.state_dim())
            .collect();
        moving.sort_unstable();
        moving.dedup();
        let held: Vec<usize> = (0..model.state_dim())
            .filter(|v| moving.binary_search(v).is_err())
            .collect();
        let moving_limits = moving
            .iter()
            .map(|&v| match model.variables[v].bounds {
                Some(b) => (v, b.lower, b.upper),
                None => (v, f64::NEG_INFINITY, f64::INFINITY),
            })
            .collect();
        let base_frame = BaseFrame::of(&links, &slot_links, &moving);
        let rigid = |slot: usize| base_frame.as_ref().is_some_and(|f| f.rigid[slot]);
        let subset = model.collision_subset(variables);
        let mut held_links: Vec<HeldLink> = Vec::new();
        // Per link of a pair, its place in `box_sets`.
        let mut box_set_of: Vec<Option<usize>> = vec![None; model.links.len()];
        let mut box_sets: Vec<BoxSet> = Vec::new();
        let mut end = |link: usize| {
            let i = *box_set_of[link].get_or_insert_with(|| {
                box_sets.push(match place[link] {
                    Some((slot, offset)) if !rigid(slot) => BoxSet {
                        end: End::Slot(slot),
                        boxes: shape_boxes(model, link, &offset),
                    },
                    // Held, or fixed in the base's frame where the pairs are tested in it.
                    _ => BoxSet {
                        end: End::Held(HeldLink::place(self, model, link, &mut held_links)),
                        boxes: Vec::new(),
                    },
                });
                box_sets.len() - 1
            });
            (box_sets[i].end, i)
        };
        let (pair_ends, pair_boxes): (Vec<_>, Vec<[usize; 2]>) = subset
            .pairs
            .iter()
            .map(|&(a, b)| {
                let ((ea, ia), (eb, ib)) = (end(a), end(b));
                ([ea, eb], [ia, ib])
            })
            .unzip();
        let (held_partners, moved_pairs) = HeldPartners::group(&pair_boxes, &box_sets);
        let is_moved = place_moved(&moved, model);
        let base_moves = links.iter().any(|l| l.motion == Motion::Planar);
        // The base position first: where it moves, it tells anchors apart at once.
        let mut anchor_variables = if base_moves { vec![0, 1] } else { Vec::new() };
        anchor_variables.extend(&held);
        let pair_chains = subset
            .pairs
            .iter()
            .map(|&(a, b)| moved_chains(model, &is_moved, [a, b]))
            .collect();
        SphereBatch {
            links,
            moving,
            moving_limits,
            held_runs: runs(&held),
            held,
            anchor_variables,
            identity: Identity::new(),
            pair_ends,
            pair_boxes,
            box_sets,
            held_partners,
            moved_pairs,
            held_links,
            base_frame,
            pair_chains,
            subset,
        }
    }
}

/// Link `link`'s pose in its parent's frame before its joint moves, and how the joint moves it.
fn link_motion(model: &RobotModel, link: usize) -> (Isometry3<f64>, Motion) {
    if link == model.base.link {
        return (model.base.origin, Motion::Planar);
    }
    let Some(j) = model.links[link].parent_joint else {
        return (Isometry3::identity(), Motion::Fixed);
    };
    let joint = &model.joints[j];
    let (variable, multiplier, offset) = match joint.value {
        JointValue::Variable(v) => (v, 1.0, 0.0),
        JointValue::Mimic {
            variable,
            multiplier,
            offset,
        } => (variable, multiplier as f32, offset as f32),
        JointValue::Fixed => return (joint.origin, Motion::Fixed),
    };
    let axis = axis_f32(&joint.axis);
    let motion = match joint.kind {
        JointKind::Revolute | JointKind::Continuous => Motion::Turn {
            axis,
            basis: basis_axis(&joint.axis),
            variable,
            multiplier,
            offset,
        },
        JointKind::Prismatic => Motion::Slide {
            axis,
            variable,
            multiplier,
            offset,
        },
        JointKind::Fixed | JointKind::Planar => Motion::Fixed,
    };
    (joint.origin, motion)
}

impl SphereBatch {
    /// The collision subset of the plan's variables (scene links and self-collision pairs).
    pub fn subset(&self) -> &CollisionSubset {
        &self.subset
    }

    /// For each of `states` (full states, cleared into `out`), whether the spheres of the links
    /// the plan's variables move are clear of `scene`. States whose other variables differ from
    /// the anchor state's, or whose moved values are too large for the lanes (module docs), are
    /// checked one by one by [`SphereModel::links_touch_scene`]; a malformed state (wrong
    /// length, a non-finite value) is never clear. No limit or
    /// self-collision check: see [`SphereBatch::check`].
    pub fn scene_clear(
        &self,
        model: &RobotModel,
        spheres: &SphereModel,
        states: &[Vec<f64>],
        scene: &SphereScene,
        workspace: &mut SphereBatchWorkspace,
        out: &mut Vec<bool>,
    ) {
        out.clear();
        // The batch is anchored on its first well-formed state (module docs).
        let well_formed =
            |s: &[f64]| model.check_length(s).is_ok() && s.iter().all(|v| v.is_finite());
        let Some(anchor) = states.iter().position(|s| well_formed(s)) else {
            out.resize(states.len(), false);
            return;
        };
        workspace.anchor = anchor;
        let prepare = !self.is_prepared(&states[anchor], scene, workspace);
        out.resize(states.len(), false);
        let mut odd = std::mem::take(&mut workspace.odd);
        odd.clear();
        /// [`SphereBatch::scene_lanes`] as a call of [`run`].
        struct Lanes<'a> {
            batch: &'a SphereBatch,
            model: &'a RobotModel,
            states: &'a [Vec<f64>],
            scene: &'a SphereScene,
            prepare: bool,
            workspace: &'a mut SphereBatchWorkspace,
            out: &'a mut [bool],
            odd: &'a mut Vec<usize>,
        }
        impl WithIsa for Lanes<'_> {
            type Output = ();

            #[inline(always)]
            fn call<S: Store>(self, isa: S) {
                let (batch, model, states, scene) =
                    (self.batch, self.model, self.states, self.scene);
                let (workspace, out, odd) = (self.workspace, self.out, self.odd);
                batch.scene_lanes(isa, model, states, scene, self.prepare, workspace, out, odd);
            }
        }
        let simd = workspace.simd;
        run(
            simd,
            Lanes {
                batch: self,
                model,
                states,
                scene,
                prepare,
                workspace,
                out,
                odd: &mut odd,
            },
        );
        if !odd.is_empty() {
            let mut poses = LinkPoses::new(model);
            for &i in &odd {
                // A non-finite value would pose links nowhere, where nothing is met.
                out[i] = states[i].iter().all(|v| v.is_finite())
                    && model.fk(&states[i], &mut poses).is_ok()
                    && !spheres.links_touch_scene(&self.subset.scene_links, &poses, scene);
            }
        }
        workspace.odd = odd;
    }

    /// The lane part of [`Self::scene_clear`], on the instruction set `isa`: the batch-wide
    /// preparation when `prepare`, then every chunk, each lane's answer into `out`; the states
    /// that cannot go into the lanes into `odd`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn scene_lanes<S: Store>(
        &self,
        isa: S,
        model: &RobotModel,
        states: &[Vec<f64>],
        scene: &SphereScene,
        prepare: bool,
        workspace: &mut SphereBatchWorkspace,
        out: &mut [bool],
        odd: &mut Vec<usize>,
    ) {
        let first = &states[workspace.anchor];
        if prepare {
            self.prepare_fixed(isa, model, first, workspace);
            let origin = workspace.origin;
            prepare_obstacles(
                scene,
                &origin,
                &mut workspace.obstacles,
                &mut workspace.obstacles_scene,
            );
            workspace.held_prepared = false;
        }
        // Without pairs (a base plan's) nothing reads the held links' bounds.
        if workspace.with_pairs && !self.pair_ends.is_empty() {
            if workspace.held_prepared {
                self.reuse_held_bounds(workspace);
            } else {
                self.prepare_held_bounds(isa, model, first, workspace);
                workspace.held_prepared = true;
            }
        }
        let data = S::data(&mut workspace.lanes);
        data.values.resize(model.state_dim(), isa.splat(0.0));
        for &v in &self.held {
            data.values[v] = isa.splat((first[v] - base_shift(first, v)) as f32);
        }
        workspace.lane_of.clear();
        workspace.lane_of.resize(states.len(), None);
        workspace.close.clear();
        workspace.close_starts.clear();
        workspace.close_starts.push(0);
        let (mut lanes, mut filled, mut chunks) = ([0usize; LANES], 0, 0);
        for (i, state) in states.iter().enumerate() {
            if self.same_held(first, state) {
                lanes[filled] = i;
                filled += 1;
            } else {
                odd.push(i);
            }
            if filled == LANES || (i + 1 == states.len() && filled > 0) {
                let hit = self.chunk_hits(isa, states, &lanes[..filled], workspace);
                for (k, &lane) in lanes[..filled].iter().enumerate() {
                    out[lane] = hit & (1 << k) == 0;
                    workspace.lane_of[lane] = Some((chunks, k));
                }
                chunks += 1;
                filled = 0;
            }
        }
    }

    /// Full validity of each of `states`, into `out` (cleared first): within limits, clear of the
    /// scene by [`SphereBatch::scene_clear`], and free of self-collision in the plan's pairs by
    /// the exact pair test's answer (the lanes prove most pairs apart first, in a way that never
    /// changes it). Sound, as [`RobotModel::is_state_valid_subset`], when the variables outside
    /// the plan hold values at which the full check passed; `exact` serves the states checked one
    /// by one.
    #[allow(clippy::too_many_arguments)]
    pub fn check(
        &self,
        model: &RobotModel,
        spheres: &SphereModel,
        states: &[Vec<f64>],
        scene: &SphereScene,
        workspace: &mut SphereBatchWorkspace,
        exact: &mut CollisionWorkspace,
        out: &mut Vec<bool>,
    ) {
        if self.moving.len() + self.held.len() != model.state_dim()
            || self.subset.link_count != model.links.len()
        {
            out.clear();
            out.resize(states.len(), false);
            return;
        }
        workspace.with_pairs = true;
        self.scene_clear(model, spheres, states, scene, workspace, out);
        workspace.with_pairs = false;
        // A state in the lanes holds the anchor's values in the variables the plan does not
        // move, so those limits are tested once, on the anchor (which exists once any state is
        // clear), and each lane's state only in the moved ones.
        let held_in_limits = out.iter().any(|&clear| clear)
            && in_limits(model, &states[workspace.anchor], &self.held);
        for (i, state) in states.iter().enumerate() {
            out[i] = out[i]
                && match workspace.lane_of[i] {
                    Some((chunk, lane)) => {
                        held_in_limits
                            && self.moved_in_limits(state)
                            && !self.lane_pairs_collide(model, state, chunk, lane, workspace, exact)
                    }
                    // Checked one by one: every pair, by the exact test.
                    None => {
                        let pairs = &self.subset.pairs;
                        model.state_in_limits(state)
                            && (pairs.is_empty()
                                || (exact.update(model, state).is_ok()
                                    && !model.collision.pairs_collide(pairs, exact)))
                    }
                };
        }
    }

    /// Whether `state` (of a lane) is within the limits of the variables the plan moves.
    fn moved_in_limits(&self, state: &[f64]) -> bool {
        // As `RobotModel::state_in_limits` tests each, folded: a lane's state mostly passes.
        self.moving_limits
            .iter()
            .fold(true, |within, &(v, lower, upper)| {
                let value = state[v];
                within & value.is_finite() & (value >= lower) & (value <= upper)
            })
    }

    /// Whether a pair collides in `state`, lane `lane` of chunk `chunk`: only the pairs whose
    /// spheres meet there go to the exact test, with only their moved links re-posed (from their
    /// held parents' anchor poses), which gives the poses full forward kinematics would.
    fn lane_pairs_collide(
        &self,
        model: &RobotModel,
        state: &[f64],
        chunk: usize,
        lane: usize,
        workspace: &mut SphereBatchWorkspace,
        exact: &mut CollisionWorkspace,
    ) -> bool {
        let SphereBatchWorkspace {
            close,
            close_starts,
            near_pairs: near,
            near_links: links,
            held,
            held_poses,
            pair_exact,
            pair_exact_posed,
            ..
        } = workspace;
        near.clear();
        links.clear();
        for &(p, mask) in &close[close_starts[chunk]..close_starts[chunk + 1]] {
            if mask & (1 << lane) != 0 {
                near.push(self.subset.pairs[p as usize]);
                links.extend_from_slice(&self.pair_chains[p as usize]);
            }
        }
        if near.is_empty() {
            return false;
        }
        let Some(anchor) = held_poses.as_ref().filter(|_| held.posed()) else {
            // Not reached for a well-formed anchor; the full update stays right regardless.
            return exact.update(model, state).is_err()
                || model.collision.pairs_collide(near, exact);
        };
        if !*pair_exact_posed {
            pair_exact.pose_from(model, anchor);
            *pair_exact_posed = true;
        }
        // Depth-first order: a parent's index is below its children's.
        links.sort_unstable();
        links.dedup();
        pair_exact.pose_links(model, state, links);
        model.collision.pairs_collide(near, pair_exact)
    }

    /// Each moved link's constant part for this batch: for a link below a held one, its world
    /// pose before its own joint moves (relative to the batch origin, the first moved link's
    /// position in `first`); below a moved one, its pose in the parent's frame before its joint
    /// moves. The base's includes the anchor state's position, the lanes then holding only their
    /// difference from it (and their heading). Held poses come from the chain above each link.
    #[inline(always)]
    fn prepare_fixed<S: Store>(
        &self,
        isa: S,
        model: &RobotModel,
        first: &[f64],
        workspace: &mut SphereBatchWorkspace,
    ) {
        let local = |link: &BatchLink| {
            if link.motion == Motion::Planar {
                link.origin * Translation3::new(first[0], first[1], 0.0)
            } else {
                link.origin
            }
        };
        let above = |link: &BatchLink| match link.parent {
            Parent::Held(Some(p)) => model.chain_pose(p, first) * local(link),
            _ => local(link),
        };
        let origin = self
            .links
            .first()
            .map_or(Vector3::zeros(), |l| above(l).translation.vector);
        workspace.origin = origin;
        let fixed = &mut S::data(&mut workspace.lanes).fixed;
        fixed.clear();
        for link in &self.links {
            fixed.push(match link.parent {
                Parent::Held(_) => Pose8::splat(isa, &above(link), &origin),
                Parent::Moved(_) => Pose8::splat(isa, &local(link), &Vector3::zeros()),
            });
        }
    }

    /// Whether `workspace` holds the batch-wide preparation for this batch, `scene` and the
    /// anchor state `first` (bit for bit in the values it reads); if not, records that it is
    /// about to be made for them.
    fn is_prepared(
        &self,
        first: &[f64],
        scene: &SphereScene,
        workspace: &mut SphereBatchWorkspace,
    ) -> bool {
        let target = (self.identity.0, scene.identity().0);
        let values = self.anchor_variables.iter().map(|&v| first[v].to_bits());
        if workspace.prepared == Some(target)
            && values.clone().eq(workspace.prepared_values.iter().copied())
        {
            return true;
        }
        workspace.prepared = Some(target);
        workspace.prepared_values.clear();
        workspace.prepared_values.extend(values);
        false
    }

    /// Whether `state` holds `first`'s values in every variable the plan does not move, and
    /// values the lanes hold precisely enough in those it moves: finite and within
    /// [`LANE_RANGE`] (the base position relative to `first`'s).
    fn same_held(&self, first: &[f64], state: &[f64]) -> bool {
        // Folded rather than stopped at the first difference: a lane's state mostly passes,
        // and the fold has no branch a value.
        state.len() == first.len()
            && self
                .held_runs
                .iter()
                .all(|r| state[r.clone()] == first[r.clone()])
            && self.moving.iter().fold(true, |within, &v| {
                within & ((state[v] - base_shift(first, v)).abs() <= LANE_RANGE)
            })
    }

    /// The lanes (bit `k` for `lanes[k]`) whose spheres meet an obstacle ([`Self::scene_hits`]);
    /// for the full check, also the pairs whose spheres meet in the other lanes.
    #[inline(always)]
    fn chunk_hits<S: Store>(
        &self,
        isa: S,
        states: &[Vec<f64>],
        lanes: &[usize],
        workspace: &mut SphereBatchWorkspace,
    ) -> u32 {
        let hit = self.scene_hits(isa, states, lanes, workspace);
        if workspace.with_pairs {
            // A lane that meets the scene is invalid whatever its pairs do.
            let full = (1u32 << lanes.len()) - 1;
            self.pair_masks(isa, workspace, full & !hit);
        }
        hit
    }

    /// The lanes (bit `k` for `lanes[k]`) whose spheres meet an obstacle: every moved link is
    /// posed, the box around all their bounding spheres in all lanes picks the obstacles that
    /// may be met (none, mostly), then each link is tested against those.
    #[inline(always)]
    fn scene_hits<S: Store>(
        &self,
        isa: S,
        states: &[Vec<f64>],
        lanes: &[usize],
        workspace: &mut SphereBatchWorkspace,
    ) -> u32 {
        // Unused lanes repeat the chunk's first state; their answers are dropped.
        let chunk: [&[f64]; LANES] =
            std::array::from_fn(|k| states[*lanes.get(k).unwrap_or(&lanes[0])].as_slice());
        // The anchor state: the one the held poses were made for. The base position is
        // taken relative to it (module docs).
        let first = states[workspace.anchor].as_slice();
        let data = S::data(&mut workspace.lanes);
        for &v in &self.moving {
            let shift = base_shift(first, v);
            data.values[v] = isa.load(std::array::from_fn::<f32, LANES, _>(|k| {
                (chunk[k][v] - shift) as f32
            }));
        }
        data.poses.clear();
        data.bounds.clear();
        data.slot_bounds
            .resize(self.links.len(), [isa.splat(0.0); 3]);
        let mut lo = [isa.splat(f32::INFINITY); 3];
        let mut hi = [isa.splat(f32::NEG_INFINITY); 3];
        for (slot, link) in self.links.iter().enumerate() {
            let pose = self.link_pose(isa, slot, link, data);
            data.poses.push(pose);
            if let Some(b) = link.bound {
                let c = pose.apply(isa, &[b[0], b[1], b[2]]);
                let r = isa.splat(b[3]);
                for k in 0..3 {
                    lo[k] = lo[k].min(c[k] - r);
                    hi[k] = hi[k].max(c[k] + r);
                }
                data.bounds.push((slot, c));
                data.slot_bounds[slot] = c;
            }
        }
        let lo = lo.map(|x| x.to_array().into_iter().fold(f32::INFINITY, f32::min));
        let hi = hi.map(|x| x.to_array().into_iter().fold(f32::NEG_INFINITY, f32::max));
        let SphereBatchWorkspace {
            obstacles,
            near,
            candidates,
            ..
        } = workspace;
        candidates.clear();
        candidates.extend((0..obstacles.len()).filter(|&i| {
            (0..3).all(|k| lo[k] <= obstacles[i].hi[k] && obstacles[i].lo[k] <= hi[k])
        }));
        if candidates.is_empty() {
            return 0;
        }
        let full = (1u32 << lanes.len()) - 1;
        let mut hit = 0u32;
        for &(slot, c) in data.bounds.iter() {
            let link = &self.links[slot];
            hit |= link_hits(
                isa,
                link,
                &c,
                &data.poses[slot],
                obstacles,
                candidates,
                near,
            ) & full;
            if hit == full {
                break;
            }
        }
        hit
    }

    /// The world pose (relative to the batch origin) of `link` in every lane.
    #[inline(always)]
    fn link_pose<S: Isa>(
        &self,
        isa: S,
        slot: usize,
        link: &BatchLink,
        data: &LaneData<S::F>,
    ) -> Pose8<S::F> {
        let before = match (link.parent, link.shift) {
            (Parent::Held(_), _) => data.fixed[slot],
            (Parent::Moved(p), Some(t)) => data.poses[p].shifted(isa.splat3(&t)),
            (Parent::Moved(p), None) => data.poses[p].then(&data.fixed[slot]),
        };
        link_moved(isa, link, before, &data.values)
    }
}

/// `link`'s pose in every lane from `before`, its pose before its joint moves: its joint moved
/// by the lanes' `values`.
#[inline(always)]
fn link_moved<S: Isa>(
    isa: S,
    link: &BatchLink,
    before: Pose8<S::F>,
    values: &[S::F],
) -> Pose8<S::F> {
    #[inline(always)]
    fn value<S: Isa>(isa: S, values: &[S::F], variable: usize, scale: f32, add: f32) -> S::F {
        values[variable].mul_add(isa.splat(scale), isa.splat(add))
    }
    match link.motion {
        Motion::Fixed => before,
        Motion::Turn {
            axis,
            basis,
            variable,
            multiplier,
            offset,
        } => {
            let q = value(isa, values, variable, multiplier, offset);
            match basis {
                Some((k, sign)) => before.turned(k, q * isa.splat(sign)),
                None => before.then(&Pose8::rotation(isa, &axis, q)),
            }
        }
        Motion::Slide {
            axis,
            variable,
            multiplier,
            offset,
        } => {
            let q = value(isa, values, variable, multiplier, offset);
            before.shifted(arr3(
                #[inline(always)]
                |k| isa.splat(axis[k]) * q,
            ))
        }
        Motion::Planar => before.then(&Pose8::planar(isa, values[0], values[1], values[2])),
    }
}

/// Sorted, distinct `values` as runs of consecutive ones.
fn runs(values: &[usize]) -> Vec<std::ops::Range<usize>> {
    let mut runs: Vec<std::ops::Range<usize>> = Vec::new();
    for &v in values {
        match runs.last_mut() {
            Some(run) if run.end == v => run.end += 1,
            _ => runs.push(v..v + 1),
        }
    }
    runs
}

/// Whether `state`'s values of `variables` are finite and within their limits, as
/// [`RobotModel::state_in_limits`] tests each (`state` being of the model's length).
fn in_limits(model: &RobotModel, state: &[f64], variables: &[usize]) -> bool {
    variables.iter().all(|&v| {
        let value = state[v];
        value.is_finite() && model.variables[v].bounds.is_none_or(|b| b.contains(value))
    })
}

/// Fills `out` with the obstacles of `scene` relative to `origin`, in f32.
/// `made_for` is the scene `out` holds, if any: then only the parts relative to the origin are
/// made again (a base plan's batches each have their own origin).
fn prepare_obstacles(
    scene: &SphereScene,
    origin: &Vector3<f64>,
    out: &mut Vec<Obstacle8>,
    made_for: &mut Option<u64>,
) {
    let v = |x: Vector3<f64>| [x.x as f32, x.y as f32, x.z as f32];
    if *made_for == Some(scene.identity().0) && out.len() == scene.obstacles().len() {
        for (o, out) in scene.obstacles().iter().zip(out.iter_mut()) {
            out.center = v(o.center - origin);
            out.lo = v(o.lo - origin);
            out.hi = v(o.hi - origin);
        }
        return;
    }
    *made_for = Some(scene.identity().0);
    out.clear();
    out.extend(scene.obstacles().iter().map(|o| {
        let m: &Matrix3<f64> = &o.to_local;
        Obstacle8 {
            to_local: std::array::from_fn(|k| m[(k / 3, k % 3)] as f32),
            center: v(o.center - origin),
            shape: match o.shape {
                ObstacleShape::Box { half_extents } => Shape8::Box(half_extents.map(|h| h as f32)),
                ObstacleShape::Cylinder {
                    radius,
                    half_height,
                } => Shape8::Cylinder {
                    radius: radius as f32,
                    half_height: half_height as f32,
                },
            },
            lo: v(o.lo - origin),
            hi: v(o.hi - origin),
        }
    }));
}

/// The lanes (bits) in which a sphere of `link` at `pose` meets one of the `candidates`
/// obstacles: those its bounding sphere (centred at `bound` in the lanes) meets in some lane are
/// kept in `near`, then each sphere is tested against each of them in every lane.
#[inline(always)]
fn link_hits<S: Isa>(
    isa: S,
    link: &BatchLink,
    bound: &[S::F; 3],
    pose: &Pose8<S::F>,
    obstacles: &[Obstacle8],
    candidates: &[usize],
    near: &mut Vec<usize>,
) -> u32 {
    let Some(b) = link.bound else {
        return 0;
    };
    let r = isa.splat(b[3]);
    near.clear();
    let mut near_mask = 0u32;
    for &i in candidates {
        let mask = touches(isa, &obstacles[i], bound, r).to_bitmask();
        if mask != 0 {
            near.push(i);
            near_mask |= mask;
        }
    }
    if near_mask == 0 {
        return 0;
    }
    // Blocks of groups, then groups, then spheres: each level only where its bound meets one of
    // the near obstacles in some lane.
    let mut hit = 0u32;
    for (b, groups) in &link.blocks {
        if !meets(isa, pose, b, obstacles, near) {
            continue;
        }
        for (b, range) in &link.groups[groups.clone()] {
            if !meets(isa, pose, b, obstacles, near) {
                continue;
            }
            for s in &link.spheres[range.clone()] {
                let c = pose.apply(isa, &[s[0], s[1], s[2]]);
                let r = isa.splat(s[3]);
                for &i in near.iter() {
                    hit |= touches(isa, &obstacles[i], &c, r).to_bitmask();
                }
            }
        }
        if hit & near_mask == near_mask {
            break;
        }
    }
    hit
}

/// Whether sphere `b` (in the frame of `pose`) meets one of the `near` obstacles in some lane.
#[inline(always)]
fn meets<S: Isa>(
    isa: S,
    pose: &Pose8<S::F>,
    b: &[f32; 4],
    obstacles: &[Obstacle8],
    near: &[usize],
) -> bool {
    let c = pose.apply(isa, &[b[0], b[1], b[2]]);
    let r = isa.splat(b[3]);
    for &i in near {
        if touches(isa, &obstacles[i], &c, r).any() {
            return true;
        }
    }
    false
}

/// Per lane, whether the ball at `c` of radius `r` meets obstacle `o` (a mask).
#[inline(always)]
fn touches<S: Isa>(isa: S, o: &Obstacle8, c: &[S::F; 3], r: S::F) -> <S::F as Lane>::Mask {
    let d: [S::F; 3] = arr3(
        #[inline(always)]
        |k| c[k] - isa.splat(o.center[k]),
    );
    let m = isa.splat9(&o.to_local);
    let local: [S::F; 3] = arr3(
        #[inline(always)]
        |i| m[3 * i].mul_add(d[0], m[3 * i + 1].mul_add(d[1], m[3 * i + 2] * d[2])),
    );
    let zero = isa.splat(0.0);
    let gap2 = match o.shape {
        Shape8::Box(h) => {
            let mut sum = zero;
            for k in 0..3 {
                let g = (local[k].abs() - isa.splat(h[k])).max(zero);
                sum = g.mul_add(g, sum);
            }
            sum
        }
        Shape8::Cylinder {
            radius,
            half_height,
        } => {
            let radial = (local[0].mul_add(local[0], local[1] * local[1]).sqrt()
                - isa.splat(radius))
            .max(zero);
            let axial = (local[2].abs() - isa.splat(half_height)).max(zero);
            radial.mul_add(radial, axial * axial)
        }
    };
    gap2.simd_le(r * r)
}

#[cfg(test)]
mod tests {
    use super::super::spheres::tests::cluttered;
    use super::*;
    use collision::CollisionScene;
    use rand::{RngExt, SeedableRng};
    use std::f64::consts::PI;

    /// `count` states that vary `variables` of `held` at random within their limits (the base
    /// within 0.8 m of the origin, any heading).
    fn states(
        model: &RobotModel,
        held: &[f64],
        variables: &[usize],
        count: usize,
        rng: &mut impl rand::Rng,
    ) -> Vec<Vec<f64>> {
        (0..count)
            .map(|_| {
                let mut s = held.to_vec();
                for &v in variables {
                    s[v] = match (v, model.variables()[v].bounds) {
                        (0 | 1, _) => rng.random_range(-0.8..0.8),
                        (_, Some(b)) => rng.random_range(b.lower..=b.upper),
                        (_, None) => rng.random_range(-PI..PI),
                    };
                }
                s
            })
            .collect()
    }

    /// The default state with both arms tucked.
    fn tucked(model: &RobotModel) -> Vec<f64> {
        let mut held = model.default_state();
        for arm in ["left_arm", "right_arm"] {
            model
                .apply_named_pose(&mut held, arm, "tuck")
                .expect("pose");
        }
        held
    }

    /// The PR2 and its sphere model among the [`cluttered`] furniture, and the state the batch
    /// tests hold: [`tucked`] with the base where the tucked robot is valid, so that an arm's
    /// subset check is sound.
    struct Beside {
        model: RobotModel,
        spheres: SphereModel,
        scene: CollisionScene,
        prepared: SphereScene,
        held: Vec<f64>,
    }

    fn beside_the_furniture() -> Beside {
        let model = RobotModel::pr2();
        let spheres = model.sphere_model();
        let scene = cluttered();
        let prepared = SphereScene::new(&scene);
        let mut held = tucked(&model);
        held[0] = -0.1;
        assert!(model.is_state_valid(&held, &scene), "held state is valid");
        Beside {
            model,
            spheres,
            scene,
            prepared,
            held,
        }
    }

    #[test]
    fn every_pair_is_tested_once_by_its_moved_end_or_one_at_a_time() {
        let model = RobotModel::pr2();
        let spheres = model.sphere_model();
        let group = |name: &str| model.group(name).expect("group").variables.clone();
        let everything: Vec<usize> = (0..model.state_dim()).collect();
        // Whether some pairs have a held end: an arm's with the body, base and other arm, the
        // torso's with the base; where the base moves, the links fixed in its frame (in which
        // those pairs are tested), so the body for an arm, the base for the whole robot.
        for (variables, some_held) in [
            (group("left_arm"), true),
            (group("right_arm"), true),
            ([group("base"), group("left_arm")].concat(), true),
            (group("torso"), true),
            (everything, true),
        ] {
            let plan = spheres.batch(&model, &variables);
            let moved = |set: usize| matches!(plan.box_sets[set].end, End::Slot(_));
            let mut seen = vec![0; plan.pair_boxes.len()];
            for g in &plan.held_partners {
                let (set, pairs, partners) = g.parts();
                assert!(moved(set));
                for (&p, &partner) in pairs.iter().zip(partners) {
                    let ends = plan.pair_boxes[p as usize];
                    assert!(ends == [set, partner] || ends == [partner, set]);
                    assert!(!moved(partner));
                    seen[p as usize] += 1;
                }
            }
            for &p in &plan.moved_pairs {
                let [a, b] = plan.pair_boxes[p as usize];
                assert!(moved(a) == moved(b), "a pair with one moved end is grouped");
                seen[p as usize] += 1;
            }
            assert!(seen.iter().all(|&n| n == 1), "{variables:?}: {seen:?}");
            assert_eq!(!plan.held_partners.is_empty(), some_held, "{variables:?}");
        }
    }

    #[test]
    fn the_batch_answers_as_the_scalar_sphere_check() {
        let model = RobotModel::pr2();
        let spheres = model.sphere_model();
        let prepared = SphereScene::new(&cluttered());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let held = tucked(&model);
        let group = |name: &str| model.group(name).expect("group").variables.clone();
        let everything: Vec<usize> = (0..model.state_dim()).collect();
        let mut workspace = SphereBatchWorkspace::new(&model);
        let mut poses = LinkPoses::new(&model);
        let sets = [
            group("left_arm"),
            group("right_arm"),
            group("base"),
            [group("base"), group("torso")].concat(),
            // The heading alone: the base position held.
            vec![2],
            everything,
        ];
        // Both instruction sets (the best one is the baseline where the processor has no AVX2).
        for (simd, variables) in [Simd::Best, Simd::Baseline]
            .into_iter()
            .flat_map(|simd| sets.clone().map(|v| (simd, v)))
        {
            workspace.set_simd(simd);
            let plan = spheres.batch(&model, &variables);
            let mut batch = states(&model, &held, &variables, 3_000, &mut rng);
            // A few states that move a held variable too: checked one by one, same answers.
            for k in (5..batch.len()).step_by(97) {
                batch[k][model.state_dim() - 1] += 0.01;
            }
            // A few continuous joints (and headings) turned ten million times over, where an
            // f32 angle would be off by radians: also one by one, same answers.
            let turned = 2.0 * PI * 1e7;
            for k in (7..batch.len()).step_by(5) {
                for &v in &variables {
                    if v == 2 || (v > 2 && model.variables()[v].bounds.is_none()) {
                        batch[k][v] += turned;
                    }
                }
            }
            let mut out = Vec::new();
            plan.scene_clear(
                &model,
                &spheres,
                &batch,
                &prepared,
                &mut workspace,
                &mut out,
            );
            let scalar: Vec<bool> = batch
                .iter()
                .map(|s| {
                    model.fk(s, &mut poses).expect("fk");
                    !spheres.links_touch_scene(plan.subset().scene_links(), &poses, &prepared)
                })
                .collect();
            let differ: Vec<usize> = (0..out.len()).filter(|&i| out[i] != scalar[i]).collect();
            assert!(
                differ.is_empty(),
                "{simd:?} {variables:?}: {} differ, first {:?}",
                differ.len(),
                differ.first().map(|&i| &batch[i])
            );
            let clear = out.iter().filter(|&&c| c).count();
            assert!(
                clear >= 20 && clear + 100 <= out.len(),
                "{clear} of {} clear for {variables:?}",
                out.len()
            );
        }
    }

    /// Scene and full verdicts of `batch` through `workspace`, which may hold an earlier
    /// batch's preparation.
    fn verdicts(
        plan: &SphereBatch,
        b: &Beside,
        scene: &SphereScene,
        batch: &[Vec<f64>],
        workspace: &mut SphereBatchWorkspace,
    ) -> (Vec<bool>, Vec<bool>) {
        let (mut clear, mut valid) = (Vec::new(), Vec::new());
        let mut exact = b.model.collision_workspace();
        plan.scene_clear(&b.model, &b.spheres, batch, scene, workspace, &mut clear);
        plan.check(
            &b.model, &b.spheres, batch, scene, workspace, &mut exact, &mut valid,
        );
        (clear, valid)
    }

    #[test]
    fn a_workspace_reused_across_batches_answers_as_a_fresh_one() {
        let b = beside_the_furniture();
        let model = &b.model;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
        let group = |name: &str| model.group(name).expect("group").variables.clone();
        let torso = group("torso")[0];
        let empty = SphereScene::new(&CollisionScene::new(vec![]).expect("scene"));
        let mut raised = b.held.clone();
        raised[torso] = model.variables()[torso].bounds.expect("limits").upper;
        let mut workspace = SphereBatchWorkspace::new(model);
        for variables in [
            group("left_arm"),
            group("right_arm"),
            [group("base"), group("left_arm")].concat(),
        ] {
            let plan = b.spheres.batch(model, &variables);
            // Motions' worth of states: held at the tucked state, then with the torso raised
            // (a changed held state), then against another scene, then as at first again.
            let motions: Vec<Vec<Vec<f64>>> = (0..12)
                .map(|k| states(model, &b.held, &variables, 3 + k % 9, &mut rng))
                .collect();
            let with_held = |motion: &[Vec<f64>], held: &[f64]| -> Vec<Vec<f64>> {
                let mut out = motion.to_vec();
                for s in &mut out {
                    for &v in &plan.held {
                        s[v] = held[v];
                    }
                }
                out
            };
            let (mut changed, mut reused) = (0, 0);
            for (k, motion) in motions.iter().enumerate() {
                let (held, scene) = match k % 4 {
                    1 => (&raised, &b.prepared),
                    2 => (&b.held, &empty),
                    _ => (&b.held, &b.prepared),
                };
                let batch = with_held(motion, held);
                let anchor = &batch[0];
                reused += usize::from(plan.is_prepared(anchor, scene, &mut workspace.clone()));
                let ours = verdicts(&plan, &b, scene, &batch, &mut workspace);
                let fresh = verdicts(
                    &plan,
                    &b,
                    scene,
                    &batch,
                    &mut SphereBatchWorkspace::new(model),
                );
                assert_eq!(ours, fresh, "{variables:?}, motion {k}");
                // The same moving values at the first held state and scene answer otherwise:
                // a preparation kept past a change would show.
                let first = verdicts(
                    &plan,
                    &b,
                    &b.prepared,
                    &with_held(motion, &b.held),
                    &mut SphereBatchWorkspace::new(model),
                );
                changed += usize::from(k % 4 != 0 && first != fresh);
            }
            assert!(changed >= 3, "{variables:?}: {changed} changed answers");
            // An arm's batches after the first on one held state and scene reuse its
            // preparation; with the base moving, each anchor is another.
            let base_moves = variables.contains(&0);
            assert_eq!(reused > 0, !base_moves, "{variables:?}: {reused} reused");
        }
    }

    /// Plans that move the base keep their held links' bounds in the base's frame across
    /// batches: one workspace used by several plans in turn answers as fresh ones.
    #[test]
    fn a_workspace_shared_by_plans_in_turn_answers_as_fresh_ones() {
        let b = beside_the_furniture();
        let model = &b.model;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(37);
        let group = |name: &str| model.group(name).expect("group").variables.clone();
        let plans: Vec<SphereBatch> = [
            [group("base"), group("left_arm")].concat(),
            group("left_arm"),
            [group("base"), group("right_arm")].concat(),
        ]
        .iter()
        .map(|variables| b.spheres.batch(model, variables))
        .collect();
        let mut workspace = SphereBatchWorkspace::new(model);
        let mut self_colliding = 0;
        for k in 0..30 {
            // The first plan, then each other one between its turns.
            let plan = &plans[if k % 2 == 0 { 0 } else { 1 + k / 2 % 2 }];
            let variables = plan.moving.clone();
            let batch: Vec<Vec<f64>> = (0..24)
                .map(|_| {
                    let mut s = b.held.clone();
                    for &v in &variables {
                        let step = if v < 2 { 0.05 } else { 0.6 };
                        s[v] += rng.random_range(-step..step);
                        if let Some(limits) = model.variables()[v].bounds {
                            s[v] = limits.clamp(s[v]);
                        }
                    }
                    s
                })
                .collect();
            let ours = verdicts(plan, &b, &b.prepared, &batch, &mut workspace);
            let fresh = verdicts(
                plan,
                &b,
                &b.prepared,
                &batch,
                &mut SphereBatchWorkspace::new(model),
            );
            assert_eq!(ours, fresh, "batch {k}");
            self_colliding += ours
                .0
                .iter()
                .zip(&ours.1)
                .filter(|(c, v)| **c && !**v)
                .count();
        }
        assert!(self_colliding >= 20, "{self_colliding} self-colliding");
    }

    #[test]
    fn malformed_states_are_never_clear() {
        let model = RobotModel::pr2();
        let spheres = model.sphere_model();
        // An empty scene: every well-formed state is clear.
        let prepared = SphereScene::new(&CollisionScene::new(vec![]).expect("scene"));
        let left = model.group("left_arm").expect("group").variables.clone();
        let plan = spheres.batch(&model, &left);
        let good = model.default_state();
        let mut moving_nan = good.clone();
        moving_nan[left[0]] = f64::NAN;
        let mut held_nan = good.clone();
        held_nan[0] = f64::INFINITY;
        let short = good[1..].to_vec();
        let mut workspace = SphereBatchWorkspace::new(&model);
        let mut out = Vec::new();
        let states = [good.clone(), moving_nan, held_nan, short, good];
        plan.scene_clear(
            &model,
            &spheres,
            &states,
            &prepared,
            &mut workspace,
            &mut out,
        );
        assert_eq!(out, [true, false, false, false, true]);
        // Malformed first states spoil nothing but themselves.
        plan.scene_clear(
            &model,
            &spheres,
            &states[1..],
            &prepared,
            &mut workspace,
            &mut out,
        );
        assert_eq!(out, [false, false, false, true]);
    }

    #[test]
    fn the_batch_check_never_accepts_a_state_the_exact_check_rejects() {
        let Beside {
            model,
            spheres,
            scene,
            prepared,
            held,
        } = beside_the_furniture();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(23);
        let group = |name: &str| model.group(name).expect("group").variables.clone();
        let everything: Vec<usize> = (0..model.state_dim()).collect();
        let (mut workspace, mut exact) = (
            SphereBatchWorkspace::new(&model),
            model.collision_workspace(),
        );
        let sets = [group("left_arm"), group("right_arm"), everything];
        for (simd, variables) in [Simd::Best, Simd::Baseline]
            .into_iter()
            .flat_map(|simd| sets.clone().map(|v| (simd, v)))
        {
            workspace.set_simd(simd);
            let plan = spheres.batch(&model, &variables);
            let batch = states(&model, &held, &variables, 4_000, &mut rng);
            let mut out = Vec::new();
            plan.check(
                &model,
                &spheres,
                &batch,
                &prepared,
                &mut workspace,
                &mut exact,
                &mut out,
            );
            let mut accepted = 0;
            let mut single = model.collision_workspace();
            for (state, &valid) in batch.iter().zip(&out) {
                let truth = model.is_state_valid(state, &scene);
                assert!(
                    truth || !valid,
                    "the batch accepts a colliding state: {state:?}"
                );
                // The pairs whose bounding spheres stay apart change nothing: the batch answers
                // as the single-state sphere check.
                let one = spheres.is_state_valid_subset(
                    &model,
                    state,
                    &prepared,
                    plan.subset(),
                    &mut single,
                );
                assert_eq!(valid, one, "{state:?}");
                accepted += usize::from(valid);
            }
            assert!(accepted >= 20, "{accepted} accepted for {variables:?}");
        }
    }

    /// Where the base moves, the pairs are tested in its frame: with the robot hundreds of metres
    /// from the origin (where the exact test's margin grows) and the arm near the body, the
    /// answers are still the exact subset check's.
    #[test]
    fn far_from_the_origin_the_pairs_in_the_base_frame_answer_as_the_exact_test() {
        let model = RobotModel::pr2();
        let spheres = model.sphere_model();
        let scene = CollisionScene::new(Vec::new()).expect("scene");
        let prepared = SphereScene::new(&scene);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
        let group = |name: &str| model.group(name).expect("group").variables.clone();
        let mut held = tucked(&model);
        (held[0], held[1], held[2]) = (-640.0, 410.0, 2.0);
        let (mut workspace, mut exact, mut single) = (
            SphereBatchWorkspace::new(&model),
            model.collision_workspace(),
            model.collision_workspace(),
        );
        for variables in [
            [group("base"), group("left_arm")].concat(),
            [group("base"), group("right_arm")].concat(),
        ] {
            let plan = spheres.batch(&model, &variables);
            assert!(plan.base_frame.is_some());
            let mut batch: Vec<Vec<f64>> = Vec::new();
            for k in 0..3_000 {
                let mut s = held.clone();
                for &v in &variables {
                    let step = match v {
                        0 | 1 => 3.0,
                        2 => PI,
                        _ => 0.5,
                    };
                    s[v] += rng.random_range(-step..step);
                    if let Some(b) = model.variables()[v].bounds {
                        s[v] = b.clamp(s[v]);
                    }
                }
                // Every other run of eight is a short motion, as a planner's segments are.
                if (k / 8) % 2 == 1 {
                    s = batch[k - 1].clone();
                    for &v in &variables {
                        s[v] += 0.01;
                    }
                }
                batch.push(s);
            }
            let mut valid = Vec::new();
            for simd in [Simd::Best, Simd::Baseline] {
                workspace.set_simd(simd);
                plan.check(
                    &model,
                    &spheres,
                    &batch,
                    &prepared,
                    &mut workspace,
                    &mut exact,
                    &mut valid,
                );
                let mut self_colliding = 0;
                for (k, state) in batch.iter().enumerate() {
                    let truth =
                        model.is_state_valid_subset(state, &scene, plan.subset(), &mut single);
                    assert_eq!(valid[k], truth, "{variables:?}: {state:?}");
                    self_colliding += usize::from(model.state_in_limits(state) && !truth);
                }
                assert!(
                    (100..2_900).contains(&self_colliding),
                    "{variables:?}: {self_colliding} self-colliding"
                );
            }
        }
    }

    #[test]
    fn the_batch_check_answers_as_the_exact_subset_check_where_the_spheres_clear_the_scene() {
        let Beside {
            model,
            spheres,
            scene,
            prepared,
            held,
        } = beside_the_furniture();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(29);
        let group = |name: &str| model.group(name).expect("group").variables.clone();
        let everything: Vec<usize> = (0..model.state_dim()).collect();
        let (mut workspace, mut exact, mut single) = (
            SphereBatchWorkspace::new(&model),
            model.collision_workspace(),
            model.collision_workspace(),
        );
        for variables in [
            group("left_arm"),
            group("right_arm"),
            [group("base"), group("left_arm")].concat(),
            everything,
        ] {
            let plan = spheres.batch(&model, &variables);
            // Random states, states near the tucked one (where the arms sit close to the body),
            // and short segments from them (consecutive states a step apart, as a motion's), so
            // that lanes hold both scattered and neighbouring states.
            let mut batch = states(&model, &held, &variables, 2_000, &mut rng);
            for _ in 0..1_000 {
                let mut s = held.clone();
                for &v in &variables {
                    let step = if v < 2 { 0.05 } else { 0.4 };
                    s[v] += rng.random_range(-step..step);
                    if let Some(b) = model.variables()[v].bounds {
                        s[v] = b.clamp(s[v]);
                    }
                }
                batch.push(s);
            }
            for k in 0..1_000 {
                let mut s = batch[k].clone();
                for &v in &variables {
                    s[v] += 0.01 * (k % 7) as f64;
                }
                batch.push(s);
            }
            let (mut clear, mut valid) = (Vec::new(), Vec::new());
            plan.scene_clear(
                &model,
                &spheres,
                &batch,
                &prepared,
                &mut workspace,
                &mut clear,
            );
            plan.check(
                &model,
                &spheres,
                &batch,
                &prepared,
                &mut workspace,
                &mut exact,
                &mut valid,
            );
            let (mut self_colliding, mut accepted) = (0, 0);
            for (k, state) in batch.iter().enumerate() {
                if !clear[k] {
                    assert!(!valid[k], "{state:?}");
                    continue;
                }
                let truth = model.is_state_valid_subset(state, &scene, plan.subset(), &mut single);
                assert_eq!(valid[k], truth, "{variables:?}: {state:?}");
                self_colliding += usize::from(model.state_in_limits(state) && !truth);
                accepted += usize::from(truth);
            }
            // Both answers are well represented among the states the scene part clears.
            assert!(
                accepted >= 20 && self_colliding >= 20,
                "{variables:?}: {accepted} accepted, {self_colliding} self-colliding"
            );
        }
    }
}
