//! The geometric path: the waypoints joined by straight segments and, where blending is asked
//! for, circular blends at the corners (Kunz & Stilman's construction, as in TOTG), all
//! parameterised by arc length.
//!
//! A path is split into *sections* at every point where it must stop: without blending at every
//! waypoint (a corner of a polyline has infinite curvature), with blending only where the path
//! turns back on itself. Within a section the path is C¹ in arc length, so the speed along it
//! need not drop to zero.

/// Two consecutive waypoints closer than this (Euclidean, in the coordinates' own units) are one
/// waypoint: the segment between them has no direction.
pub const MIN_SEGMENT: f64 = 1e-10;

/// Corners turning by less than this (radians between the segments' directions) are straight:
/// the blend would deviate by less than rounding.
const STRAIGHT_ANGLE: f64 = 1e-7;

/// Corners turning by more than π minus this are reversals: no circle fits, the path stops.
const REVERSAL_MARGIN: f64 = 1e-6;

/// How corners between segments are treated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Blend {
    /// Follow the polyline exactly and stop at every interior waypoint.
    None,
    /// Replace each corner by a circular arc tangent to both segments that comes no farther
    /// than `tolerance` from the corner's waypoint (Euclidean distance in the coordinates'
    /// units), and no farther than half of either segment from the corner, so blends never
    /// overlap. The arc's distance from the polyline is at most its distance from the
    /// waypoint, so the whole path stays within `tolerance` of the polyline.
    Circular {
        /// Largest deviation from a waypoint; finite and ≥ 0 (0 is [`Blend::None`]).
        tolerance: f64,
    },
}

impl Default for Blend {
    /// Circular blends within 0.01 (rad or m) of the waypoints.
    fn default() -> Self {
        Blend::Circular { tolerance: 0.01 }
    }
}

/// One C¹ piece of a section, parameterised by arc length from its start.
#[derive(Debug, Clone)]
pub(crate) enum Piece {
    /// `start + s · dir`, `dir` a unit vector.
    Line {
        start: Vec<f64>,
        dir: Vec<f64>,
        length: f64,
    },
    /// `center + r (x cos(s/r) + y sin(s/r))`, `x`, `y` orthonormal.
    Arc {
        center: Vec<f64>,
        x: Vec<f64>,
        y: Vec<f64>,
        radius: f64,
        angle: f64,
    },
}

impl Piece {
    pub(crate) fn length(&self) -> f64 {
        match self {
            Piece::Line { length, .. } => *length,
            Piece::Arc { radius, angle, .. } => radius * angle,
        }
    }

    /// Position q(s).
    pub(crate) fn position(&self, s: f64, out: &mut [f64]) {
        match self {
            Piece::Line { start, dir, .. } => {
                for (o, (p, d)) in out.iter_mut().zip(start.iter().zip(dir)) {
                    *o = p + s * d;
                }
            }
            Piece::Arc {
                center,
                x,
                y,
                radius,
                ..
            } => {
                let (sin, cos) = (s / radius).sin_cos();
                for (j, o) in out.iter_mut().enumerate() {
                    *o = center[j] + radius * (x[j] * cos + y[j] * sin);
                }
            }
        }
    }

    /// Tangent q'(s) (unit length).
    pub(crate) fn tangent(&self, s: f64, out: &mut [f64]) {
        match self {
            Piece::Line { dir, .. } => out.copy_from_slice(dir),
            Piece::Arc { x, y, radius, .. } => {
                let (sin, cos) = (s / radius).sin_cos();
                for (j, o) in out.iter_mut().enumerate() {
                    *o = y[j] * cos - x[j] * sin;
                }
            }
        }
    }

    /// Curvature vector q''(s).
    pub(crate) fn curvature(&self, s: f64, out: &mut [f64]) {
        match self {
            Piece::Line { .. } => out.fill(0.0),
            Piece::Arc { x, y, radius, .. } => {
                let (sin, cos) = (s / radius).sin_cos();
                for (j, o) in out.iter_mut().enumerate() {
                    *o = -(x[j] * cos + y[j] * sin) / radius;
                }
            }
        }
    }
}

/// A run of pieces the path follows without stopping; it starts and ends at rest.
#[derive(Debug, Clone)]
pub(crate) struct Section {
    pub(crate) pieces: Vec<Piece>,
}

impl Section {
    pub(crate) fn length(&self) -> f64 {
        self.pieces.iter().map(Piece::length).sum()
    }
}

fn sub(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(a, b)| a - b).collect()
}

fn norm(a: &[f64]) -> f64 {
    a.iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(a, b)| a * b).sum()
}

fn unit(a: &[f64]) -> Vec<f64> {
    let n = norm(a);
    a.iter().map(|v| v / n).collect()
}

/// The waypoints without consecutive repeats (closer than [`MIN_SEGMENT`]).
pub(crate) fn dedup(waypoints: &[&[f64]]) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = Vec::with_capacity(waypoints.len());
    for w in waypoints {
        if out
            .last()
            .is_none_or(|last| norm(&sub(w, last)) > MIN_SEGMENT)
        {
            out.push(w.to_vec());
        }
    }
    out
}

/// The sections of the path through `points` (deduplicated, at least two).
pub(crate) fn sections(points: &[Vec<f64>], blend: Blend) -> Vec<Section> {
    let tolerance = match blend {
        Blend::None => 0.0,
        Blend::Circular { tolerance } => tolerance,
    };
    let segments: Vec<(Vec<f64>, f64)> = points
        .windows(2)
        .map(|w| {
            let d = sub(&w[1], &w[0]);
            (unit(&d), norm(&d))
        })
        .collect();
    // Each corner i (between segment i-1 and i) either gets an arc, passes straight, or stops.
    let mut sections = Vec::new();
    let mut pieces = Vec::new();
    let mut line_start = points[0].clone();
    let mut trimmed_start = 0.0; // length of segment i already taken by the previous blend
    for i in 0..segments.len() {
        let (dir, length) = &segments[i];
        let corner = segments.get(i + 1).map(|next| {
            let cos = dot(dir, &next.0).clamp(-1.0, 1.0);
            (next, cos.acos())
        });
        let Some((next, angle)) = corner else {
            push_line(&mut pieces, &line_start, dir, length - trimmed_start);
            break;
        };
        if angle < STRAIGHT_ANGLE {
            push_line(&mut pieces, &line_start, dir, length - trimmed_start);
            line_start = points[i + 1].clone();
            trimmed_start = 0.0;
            continue;
        }
        let reversal = angle > std::f64::consts::PI - REVERSAL_MARGIN;
        let arc = (tolerance > 0.0 && !reversal)
            .then(|| {
                blend_arc(
                    &points[i + 1],
                    dir,
                    *length,
                    &next.0,
                    next.1,
                    angle,
                    tolerance,
                )
            })
            .filter(|arc| arc.trim > negligible(&points[i + 1]));
        if let Some(arc) = arc {
            push_line(
                &mut pieces,
                &line_start,
                dir,
                length - trimmed_start - arc.trim,
            );
            let mut end = vec![0.0; dir.len()];
            arc.piece.position(arc.piece.length(), &mut end);
            pieces.push(arc.piece);
            line_start = end;
            trimmed_start = arc.trim;
        } else {
            push_line(&mut pieces, &line_start, dir, length - trimmed_start);
            sections.push(Section {
                pieces: std::mem::take(&mut pieces),
            });
            line_start = points[i + 1].clone();
            trimmed_start = 0.0;
        }
    }
    sections.push(Section { pieces });
    sections
}

/// A blend shorter than this at `corner` would be lost in rounding of the coordinates (an arc
/// whose points all round to the corner): the path stops there instead.
fn negligible(corner: &[f64]) -> f64 {
    let scale = corner.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    MIN_SEGMENT.max(1e-12 * scale)
}

fn push_line(pieces: &mut Vec<Piece>, start: &[f64], dir: &[f64], length: f64) {
    // A segment wholly taken by its blends leaves a line of (rounding-)zero length.
    if length > MIN_SEGMENT {
        pieces.push(Piece::Line {
            start: start.to_vec(),
            dir: dir.to_vec(),
            length,
        });
    }
}

struct BlendArc {
    piece: Piece,
    /// How much of each adjacent segment the arc replaces.
    trim: f64,
}

/// Kunz & Stilman's circular blend at `corner` between a segment of direction `a` (length
/// `len_a`) and one of direction `b` (length `len_b`) turning by `angle` ∈ (0, π).
fn blend_arc(
    corner: &[f64],
    a: &[f64],
    len_a: f64,
    b: &[f64],
    len_b: f64,
    angle: f64,
    tolerance: f64,
) -> BlendArc {
    let half = angle / 2.0;
    // The deviation from the corner is trim · (1 − cos(α/2)) / sin(α/2); cap it at tolerance.
    let trim = (len_a / 2.0)
        .min(len_b / 2.0)
        .min(tolerance * half.sin() / (1.0 - half.cos()));
    let radius = trim / half.tan();
    let bisector = unit(&sub(b, a));
    let center: Vec<f64> = corner
        .iter()
        .zip(&bisector)
        .map(|(q, d)| q + d * radius / half.cos())
        .collect();
    let arc_start: Vec<f64> = corner.iter().zip(a).map(|(q, d)| q - trim * d).collect();
    let x = unit(&sub(&arc_start, &center));
    BlendArc {
        piece: Piece::Arc {
            center,
            x,
            y: a.to_vec(),
            radius,
            angle,
        },
        trim,
    }
}

/// Euclidean distance from `q` to the polyline through `points`.
pub fn distance_to_polyline(points: &[&[f64]], q: &[f64]) -> f64 {
    if points.len() == 1 {
        return norm(&sub(q, points[0]));
    }
    points
        .windows(2)
        .map(|w| {
            let d = sub(w[1], w[0]);
            let len2 = dot(&d, &d);
            let t = if len2 > 0.0 {
                (dot(&sub(q, w[0]), &d) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let foot: Vec<f64> = w[0].iter().zip(&d).map(|(p, d)| p + t * d).collect();
            norm(&sub(q, &foot))
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(p: &[&[f64]]) -> Vec<Vec<f64>> {
        p.iter().map(|w| w.to_vec()).collect()
    }

    #[test]
    fn no_blend_stops_at_every_corner_and_keeps_straight_runs() {
        let p = pts(&[&[0.0, 0.0], &[1.0, 0.0], &[2.0, 0.0], &[2.0, 1.0]]);
        let s = sections(&p, Blend::None);
        // The collinear waypoint is no stop; the right angle is.
        assert_eq!(s.len(), 2);
        assert!((s[0].length() - 2.0).abs() < 1e-12);
        assert!((s[1].length() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn circular_blend_is_tangent_continuous_and_within_tolerance() {
        let p = pts(&[&[0.0, 0.0], &[1.0, 0.0], &[1.0, 1.0]]);
        let tol = 0.05;
        let s = sections(&p, Blend::Circular { tolerance: tol });
        assert_eq!(s.len(), 1);
        let pieces = &s[0].pieces;
        assert_eq!(pieces.len(), 3);
        let (mut end, mut start) = (vec![0.0; 2], vec![0.0; 2]);
        let (mut t_end, mut t_start) = (vec![0.0; 2], vec![0.0; 2]);
        for w in pieces.windows(2) {
            w[0].position(w[0].length(), &mut end);
            w[1].position(0.0, &mut start);
            w[0].tangent(w[0].length(), &mut t_end);
            w[1].tangent(0.0, &mut t_start);
            assert!(norm(&sub(&end, &start)) < 1e-12, "{end:?} {start:?}");
            assert!(
                norm(&sub(&t_end, &t_start)) < 1e-12,
                "{t_end:?} {t_start:?}"
            );
        }
        let mut mid = vec![0.0; 2];
        pieces[1].position(pieces[1].length() / 2.0, &mut mid);
        let dev = norm(&sub(&mid, &[1.0, 0.0]));
        assert!(
            (dev - tol).abs() < 1e-12,
            "the 90° blend reaches the tolerance: {dev}"
        );
        let mut last = vec![0.0; 2];
        pieces[2].position(pieces[2].length(), &mut last);
        assert!(norm(&sub(&last, &[1.0, 1.0])) < 1e-12);
    }

    #[test]
    fn blends_share_a_short_segment_without_overlapping() {
        let p = pts(&[&[0.0, 0.0], &[1.0, 0.0], &[1.0, 0.01], &[2.0, 0.01]]);
        let s = sections(&p, Blend::Circular { tolerance: 1.0 });
        assert_eq!(s.len(), 1);
        // Both arcs take half of the 0.01 segment, so no line remains between them.
        assert_eq!(s[0].pieces.len(), 4);
    }

    #[test]
    fn reversal_stops_even_when_blending() {
        let p = pts(&[&[0.0], &[1.0], &[0.5]]);
        assert_eq!(sections(&p, Blend::default()).len(), 2);
    }

    #[test]
    fn dedup_drops_repeats_and_distance_measures_the_polyline() {
        let a: &[f64] = &[0.0, 0.0];
        let b: &[f64] = &[1.0, 0.0];
        assert_eq!(dedup(&[a, a, b, b]).len(), 2);
        assert!((distance_to_polyline(&[a, b], &[0.5, 0.3]) - 0.3).abs() < 1e-12);
        assert!((distance_to_polyline(&[a, b], &[2.0, 0.0]) - 1.0).abs() < 1e-12);
    }
}
