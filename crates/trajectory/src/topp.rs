//! Time-optimal path parameterisation by reachability analysis (TOPP-RA, Pham & Pham 2018) of
//! one section of the path, which starts and ends at rest.
//!
//! The section's arc length s is cut into stages at grid points s_0 < … < s_N (every piece
//! boundary is a grid point). The state at grid point i is x_i = ṡ², the control of stage i
//! is u_i = s̈, constant over the stage, so x_{i+1} = x_i + 2 Δ_i u_i. A joint's velocity is
//! q'_j ṡ and its acceleration q'_j u + q''_j x; the limits are imposed at both ends of each
//! stage (TOPP-RA's "interpolation" discretisation) and at its middle, with the tangent and curvature of the
//! stage's own piece, so a jump of curvature where an arc meets a line is respected on both
//! sides. The backward pass computes the controllable sets K_i = [0, hi_i] (states from which
//! the end can be reached at rest); the forward pass takes, stage by stage, the largest control
//! that stays within the limits and lands in K_{i+1}.
//!
//! Each stage's constraints are linear in (u, x) — a two-variable linear program. It is solved
//! exactly by Fourier–Motzkin elimination of u (every lower bound on u against every upper
//! bound gives a bound on x): with a few dozen rows this is a few hundred multiply-adds, exact,
//! allocation-free and without the tolerances and set-up cost of a general LP solver, which is
//! why no LP crate is used.

use crate::limits::Limits;
use crate::path::{Piece, Section};

/// A control coefficient smaller than this in magnitude makes its row a bound on x alone, so
/// that no bound on u is divided by a rounding residue.
const TINY: f64 = 1e-12;

/// The largest turn (radians) an arc's stage may span: the limits are imposed at the start,
/// middle and end of each stage, and between those points the tangent and curvature of an arc
/// vary, by a second-order amount in the step (seen at most ≈ 10⁻⁴ of a limit at this step).
const MAX_ARC_STEP: f64 = 1.0 / 64.0;

/// The fewest stages a section gets, however short: rest to rest needs two (one accelerating,
/// one braking), and a few more let a velocity limit be reached in between.
const MIN_SECTION_STAGES: f64 = 16.0;

/// One linear constraint `a u + b x ≤ c` of a stage.
#[derive(Debug, Clone, Copy)]
struct Row {
    a: f64,
    b: f64,
    c: f64,
}

/// The time-parameterisation of one section.
#[derive(Debug, Clone)]
pub(crate) struct Profile {
    /// Each stage's piece.
    pub(crate) piece: Vec<usize>,
    /// Each stage's start, as arc length from its piece's start (not from the section's, so
    /// a short piece after a long one keeps its precision).
    pub(crate) local: Vec<f64>,
    /// Each stage's length.
    pub(crate) delta: Vec<f64>,
    /// ṡ² at the grid points.
    pub(crate) x: Vec<f64>,
    /// s̈ over each stage.
    pub(crate) u: Vec<f64>,
    /// Time at the grid points, from the section's start.
    pub(crate) t: Vec<f64>,
}

impl Profile {
    pub(crate) fn duration(&self) -> f64 {
        *self.t.last().expect("a profile has grid points")
    }
}

/// The stages of a section: piece, start within the piece, length.
struct Grid {
    piece: Vec<usize>,
    local: Vec<f64>,
    delta: Vec<f64>,
}

/// The grid of `section`: each piece cut into equal stages no longer than `ds` (nor than a
/// [`MIN_SECTION_STAGES`]th of the section), an arc's no wider than [`MAX_ARC_STEP`].
fn grid(section: &Section, ds: f64) -> Grid {
    let ds = ds.min(section.length() / MIN_SECTION_STAGES);
    let mut g = Grid {
        piece: Vec::new(),
        local: Vec::new(),
        delta: Vec::new(),
    };
    for (p, pc) in section.pieces.iter().enumerate() {
        let len = pc.length();
        let mut n = (len / ds).ceil().max(1.0);
        if let Piece::Arc { angle, .. } = pc {
            n = n.max((angle / MAX_ARC_STEP).ceil()).max(2.0);
        }
        let n = n as usize;
        for k in 0..n {
            g.piece.push(p);
            g.local.push(len * k as f64 / n as f64);
            g.delta.push(len / n as f64);
        }
    }
    g
}

/// The largest x = ṡ² the velocity limits allow where the path's tangent is `tangent`.
fn velocity_bound(tangent: &[f64], limits: &Limits) -> f64 {
    let mut bound = f64::INFINITY;
    for (t, l) in tangent.iter().zip(limits.joints()) {
        if t.abs() > 0.0 {
            bound = bound.min((l.velocity / t).powi(2));
        }
    }
    if let Some(p) = limits.planar_speed() {
        let speed2 = tangent[p.x].powi(2) + tangent[p.y].powi(2);
        if speed2 > 0.0 {
            bound = bound.min(p.max_speed.powi(2) / speed2);
        }
    }
    bound
}

/// Tangent and curvature at the start, middle and end of every stage, from the stage's own
/// piece.
struct StageGeometry {
    /// Per stage, `[t0, c0, tm, cm, t1, c1]` each of n values, flattened.
    data: Vec<f64>,
    n: usize,
}

/// One stage's tangents and curvatures: `(t, c)` at its start, middle and end.
type Ends<'a> = [(&'a [f64], &'a [f64]); 3];

impl StageGeometry {
    fn new(section: &Section, grid: &Grid, n: usize) -> Self {
        let piece = &grid.piece;
        let mut data = vec![0.0; piece.len() * 6 * n];
        for (i, chunk) in data.chunks_mut(6 * n).enumerate() {
            let pc = &section.pieces[piece[i]];
            let (l0, l1) = (grid.local[i], grid.local[i] + grid.delta[i]);
            for (k, l) in [l0, 0.5 * (l0 + l1), l1].into_iter().enumerate() {
                let (t, c) = chunk[2 * k * n..(2 * k + 2) * n].split_at_mut(n);
                pc.tangent(l, t);
                pc.curvature(l, c);
            }
        }
        Self { data, n }
    }

    fn stage(&self, i: usize) -> Ends<'_> {
        let n = self.n;
        let c = &self.data[i * 6 * n..(i + 1) * 6 * n];
        let at = |k: usize| {
            (
                &c[2 * k * n..(2 * k + 1) * n],
                &c[(2 * k + 1) * n..(2 * k + 2) * n],
            )
        };
        [at(0), at(1), at(2)]
    }
}

/// Stage `i`'s rows in (u, x_i), given the velocity bounds at its start, middle and end, and
/// the interval `next` in which x_{i+1} must land. With x linear in s over the stage, the state
/// at a fraction f of it is x_i + 2fΔu; the limits are imposed at f = 0, ½ and 1 (the middle
/// as well as TOPP-RA's two ends, since on an arc the tangent turns within the stage).
fn stage_rows(
    rows: &mut Vec<Row>,
    geometry: Ends<'_>,
    delta: f64,
    limits: &Limits,
    xmax: [f64; 3],
    next: (f64, f64),
) {
    rows.clear();
    for (k, (t, c)) in geometry.into_iter().enumerate() {
        let along = k as f64 * delta; // 2fΔ
        for (j, l) in limits.joints().iter().enumerate() {
            // q'(s) u + q''(s) (x_i + 2fΔu) within ± the acceleration limit.
            let a = t[j] + along * c[j];
            rows.push(Row {
                a,
                b: c[j],
                c: l.acceleration,
            });
            rows.push(Row {
                a: -a,
                b: -c[j],
                c: l.acceleration,
            });
        }
        let bound = if k == 2 { xmax[2].min(next.1) } else { xmax[k] };
        rows.push(Row {
            a: along,
            b: 1.0,
            c: bound,
        });
    }
    rows.push(Row {
        a: 0.0,
        b: -1.0,
        c: 0.0,
    });
    rows.push(Row {
        a: -2.0 * delta,
        b: -1.0,
        c: -next.0.max(0.0),
    });
}

/// The interval of x for which some u satisfies every row (Fourier–Motzkin elimination of u),
/// or `None` when it is empty.
fn project(rows: &[Row]) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut empty = false;
    let mut bound = |b: f64, c: f64| {
        if b > 0.0 {
            hi = hi.min(c / b);
        } else if b < 0.0 {
            lo = lo.max(c / b);
        } else if c < 0.0 {
            empty = true;
        }
    };
    for p in rows.iter().filter(|r| r.a.abs() <= TINY) {
        bound(p.b, p.c);
    }
    for p in rows.iter().filter(|r| r.a < -TINY) {
        for q in rows.iter().filter(|r| r.a > TINY) {
            // a_q·(row p) − a_p·(row q): u cancels, both multipliers positive.
            bound(q.a * p.b - p.a * q.b, q.a * p.c - p.a * q.c);
        }
    }
    (!empty && lo <= hi).then_some((lo, hi))
}

/// The largest u the rows allow at state x.
fn greatest_control(rows: &[Row], x: f64) -> f64 {
    rows.iter()
        .filter(|r| r.a > TINY)
        .map(|r| (r.c - r.b * x) / r.a)
        .fold(f64::INFINITY, f64::min)
}

/// Time-optimal parameterisation of `section` on a grid of stages no longer than `ds`.
pub(crate) fn solve(section: &Section, limits: &Limits, ds: f64) -> Profile {
    let n = limits.len();
    let grid = grid(section, ds);
    let stages = grid.piece.len();
    let geometry = StageGeometry::new(section, &grid, n);
    // Velocity bound at each grid point, from the tangents of the stages on both sides, and at
    // each stage's middle.
    let mut xmax = vec![f64::INFINITY; stages + 1];
    let mut xmid = vec![f64::INFINITY; stages];
    for i in 0..stages {
        let [(t0, _), (tm, _), (t1, _)] = geometry.stage(i);
        xmax[i] = xmax[i].min(velocity_bound(t0, limits));
        xmid[i] = velocity_bound(tm, limits);
        xmax[i + 1] = xmax[i + 1].min(velocity_bound(t1, limits));
    }
    let delta = |i: usize| grid.delta[i];
    // Both passes constrain stage i the same way; only the next controllable set differs.
    let rows_of_stage = |rows: &mut Vec<Row>, i: usize, next: (f64, f64)| {
        let bounds = [xmax[i], xmid[i], xmax[i + 1]];
        stage_rows(rows, geometry.stage(i), delta(i), limits, bounds, next);
    };
    let mut rows = Vec::with_capacity(6 * n + 5);
    // Backward pass: controllable sets, ending at rest.
    let mut k = vec![(0.0, 0.0); stages + 1];
    for i in (0..stages).rev() {
        rows_of_stage(&mut rows, i, k[i + 1]);
        // x = 0, u = 0 is always feasible, so an empty set can only be rounding: keep rest.
        let (_, hi) = project(&rows).unwrap_or((0.0, 0.0));
        k[i] = (0.0, hi.clamp(0.0, xmax[i]));
    }
    // Forward pass: greatest control into the next controllable set, starting at rest.
    let mut x = vec![0.0; stages + 1];
    let mut u = vec![0.0; stages];
    let mut t = vec![0.0; stages + 1];
    for i in 0..stages {
        rows_of_stage(&mut rows, i, k[i + 1]);
        let d = delta(i);
        let greedy = x[i] + 2.0 * d * greatest_control(&rows, x[i]);
        x[i + 1] = if i + 1 == stages {
            0.0
        } else {
            greedy.clamp(k[i + 1].0, k[i + 1].1)
        };
        u[i] = (x[i + 1] - x[i]) / (2.0 * d);
        // Constant s̈ over the stage: Δt = Δs / mean(ṡ).
        t[i + 1] = t[i] + 2.0 * d / (x[i].sqrt() + x[i + 1].sqrt());
    }
    Profile {
        piece: grid.piece,
        local: grid.local,
        delta: grid.delta,
        x,
        u,
        t,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::limits::JointLimit;

    fn line(len: f64) -> Section {
        Section {
            pieces: vec![Piece::Line {
                start: vec![0.0],
                dir: vec![1.0],
                length: len,
            }],
        }
    }

    fn one(v: f64, a: f64) -> Limits {
        Limits::new(
            vec!["j".into()],
            vec![JointLimit {
                velocity: v,
                acceleration: a,
            }],
        )
        .unwrap()
    }

    #[test]
    fn projection_of_a_box_is_its_x_side() {
        // 0 ≤ x ≤ 2, −1 ≤ u ≤ 1, x + u ≤ 2.5.
        let rows = [
            Row {
                a: 0.0,
                b: 1.0,
                c: 2.0,
            },
            Row {
                a: 0.0,
                b: -1.0,
                c: 0.0,
            },
            Row {
                a: 1.0,
                b: 0.0,
                c: 1.0,
            },
            Row {
                a: -1.0,
                b: 0.0,
                c: 1.0,
            },
            Row {
                a: 1.0,
                b: 1.0,
                c: 2.5,
            },
        ];
        assert_eq!(project(&rows), Some((0.0, 2.0)));
        let rows = [
            Row {
                a: 1.0,
                b: 1.0,
                c: 1.0,
            },
            Row {
                a: -1.0,
                b: 0.0,
                c: -2.0,
            },
        ];
        // u ≥ 2 and u ≤ 1 − x: x ≤ −1.
        assert_eq!(project(&rows), Some((f64::NEG_INFINITY, -1.0)));
        let empty = [Row {
            a: 0.0,
            b: 0.0,
            c: -1.0,
        }];
        assert_eq!(project(&empty), None);
    }

    #[test]
    fn straight_line_is_bang_bang_or_trapezoidal() {
        // Bang-bang: L = 1, a = 1, v large → T = 2 √(L/a).
        let p = solve(&line(1.0), &one(100.0, 1.0), 1.0 / 1000.0);
        assert!((p.duration() - 2.0).abs() < 1e-9, "{}", p.duration());
        // Trapezoid: L = 1, v = 0.5, a = 1 → T = L/v + v/a = 2.5.
        let p = solve(&line(1.0), &one(0.5, 1.0), 1.0 / 1000.0);
        assert!((p.duration() - 2.5).abs() < 1e-3, "{}", p.duration());
        assert!(p.duration() >= 2.5 - 1e-12, "never faster than optimal");
    }
}
