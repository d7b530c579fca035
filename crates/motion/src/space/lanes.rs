//! Distances from one state to four others at once, one per f64 SIMD lane (`wide`'s `f64x4`),
//! for this crate's spaces and compounds of them ([`KnownSpace`]).
//!
//! Each lane computes exactly what the scalar metric computes, operation for operation and in
//! the same order (no fused multiply-adds, sums left to right), with the branches of the
//! angle arithmetic taken as selections. IEEE arithmetic, square root included, rounds each
//! operation the same in a lane as in a scalar register, so every lane's value is the scalar
//! distance to the bit, and a nearest-neighbour search over them answers exactly as before; what
//! changes is that four distances share their instructions and none waits on a mispredicted
//! branch (the sign of an angle difference is a coin toss).

use std::f64::consts::TAU;

use wide::f64x4;

use super::{KnownSpace, RealVectorSpace, Se2Space};

/// Lanes of a batch.
pub(super) const LANES: usize = 4;

/// Coordinate `k` of each of `points`.
#[inline]
fn column(points: &[&[f64]; LANES], k: usize) -> f64x4 {
    f64x4::new([points[0][k], points[1][k], points[2][k], points[3][k]])
}

/// `rem_euclid` of the scalar metric per lane, or `None` when some lane needs its general path
/// (`fmod`: NaN, or at least two periods away).
#[inline]
fn rem_euclid(x: f64x4, period: f64) -> Option<f64x4> {
    let p = f64x4::splat(period);
    let magnitude = x.abs();
    if (magnitude.is_nan() | magnitude.simd_ge(f64x4::splat(2.0 * period))).any() {
        return None;
    }
    // Where |x| ≥ period, x is not zero, so its sign is whether it is below zero.
    let negative = x.simd_lt(f64x4::ZERO);
    let shifted = x - negative.select(-p, p);
    // fmod's zero keeps the dividend's sign.
    let zero = negative.select(f64x4::splat(-0.0), f64x4::ZERO);
    let shifted = shifted.simd_eq(f64x4::ZERO).select(zero, shifted);
    let r = magnitude.simd_ge(p).select(shifted, x);
    Some(r.simd_lt(f64x4::ZERO).select(r + p, r))
}

/// The scalar metric's `circular_difference(a, b, period)` per lane.
#[inline]
fn circular_difference(a: f64x4, b: f64x4, period: f64) -> Option<f64x4> {
    let d = rem_euclid(b - a, period)?;
    Some(
        d.simd_gt(f64x4::splat(period / 2.0))
            .select(d - f64x4::splat(period), d),
    )
}

/// SE(2)'s distance from each of `points` (their coordinates from `offset` on) to `b`.
#[inline]
fn se2(points: &[&[f64]; LANES], offset: usize, b: &[f64]) -> Option<f64x4> {
    let (dx, dy) = (
        f64x4::splat(b[0]) - column(points, offset),
        f64x4::splat(b[1]) - column(points, offset + 1),
    );
    let theta = circular_difference(column(points, offset + 2), f64x4::splat(b[2]), TAU)?;
    Some((dx * dx + dy * dy).sqrt() + f64x4::splat(Se2Space::ROTATION_WEIGHT) * theta.abs())
}

/// Joint box `s`'s distance from each of `points` (their coordinates from `offset` on) to `b`.
#[inline]
fn real_vector(
    s: &RealVectorSpace,
    points: &[&[f64]; LANES],
    offset: usize,
    b: &[f64],
) -> Option<f64x4> {
    let mut sum = f64x4::splat(-0.0);
    for (k, (bounds, &continuous)) in s.bounds.iter().zip(&s.continuous).enumerate() {
        let (x, y) = (column(points, offset + k), f64x4::splat(b[k]));
        let d = if continuous {
            circular_difference(x, y, bounds.width())?
        } else {
            y - x
        };
        sum += d * d;
    }
    Some(sum.sqrt())
}

impl KnownSpace {
    /// This space's distance from each of `points` (their coordinates from `offset` on) to `b`,
    /// or `None` when some lane needs the scalar path.
    #[inline]
    fn lanes(&self, points: &[&[f64]; LANES], offset: usize, b: &[f64]) -> Option<f64x4> {
        match self {
            KnownSpace::Se2(_) => se2(points, offset, b),
            KnownSpace::RealVector(s) => real_vector(s, points, offset, b),
        }
    }
}

/// The weighted sum of `parts`' distances from each of `points` to `b`, as the compound's
/// scalar `distance_below` adds them, stopped after the first part at which every lane has
/// reached `bound`; `None` when some lane needs the scalar path.
#[inline]
pub(super) fn compound(
    parts: &[(KnownSpace, f64, std::ops::Range<usize>)],
    points: &[&[f64]; LANES],
    b: &[f64],
    bound: f64,
) -> Option<[f64; LANES]> {
    let mut total = f64x4::ZERO;
    for (space, w, r) in parts {
        total += f64x4::splat(*w) * space.lanes(points, r.start, &b[r.clone()])?;
        if total.simd_ge(f64x4::splat(bound)).all() {
            break;
        }
    }
    Some(total.to_array())
}

/// SE(2)'s distances from `points` to `b`.
#[inline]
pub(super) fn se2_space(points: &[&[f64]; LANES], b: &[f64]) -> Option<[f64; LANES]> {
    se2(points, 0, b).map(f64x4::to_array)
}

/// Joint box `s`'s distances from `points` to `b`.
#[inline]
pub(super) fn real_vector_space(
    s: &RealVectorSpace,
    points: &[&[f64]; LANES],
    b: &[f64],
) -> Option<[f64; LANES]> {
    real_vector(s, points, 0, b).map(f64x4::to_array)
}

/// Fills `out` with the distances of `points`, [`LANES`] at a time by `lanes`, one by one by
/// `scalar` for the rest and for a batch `lanes` leaves to the scalar path.
#[inline]
pub(super) fn in_lanes(
    points: &[&[f64]],
    out: &mut [f64],
    lanes: impl Fn(&[&[f64]; LANES]) -> Option<[f64; LANES]>,
    scalar: impl Fn(&[f64]) -> f64,
) {
    // As the one-by-one default: as many as the shorter of the two.
    let n = points.len().min(out.len());
    let (points, out) = (&points[..n], &mut out[..n]);
    let mut batches = points.chunks_exact(LANES);
    let mut outs = out.chunks_exact_mut(LANES);
    for (batch, into) in batches.by_ref().zip(outs.by_ref()) {
        let batch: &[&[f64]; LANES] = batch.try_into().expect("a batch of lanes");
        match lanes(batch) {
            Some(d) => into.copy_from_slice(&d),
            // A lane needs the scalar path (an angle far outside its period, or NaN).
            None => {
                for (p, o) in batch.iter().zip(into.iter_mut()) {
                    *o = scalar(p);
                }
            }
        }
    }
    for (p, o) in batches.remainder().iter().zip(outs.into_remainder()) {
        *o = scalar(p);
    }
}
