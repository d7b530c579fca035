//! Exact Euclidean distance transform of a binary grid (Felzenszwalb & Huttenlocher, "Distance
//! Transforms of Sampled Functions", Theory of Computing 8, 2012).
//!
//! The squared distance `D(p) = min_q ‖p − q‖²` over all site cells `q` is separable: a 1-D
//! transform along every column, then along every row of the result. On a binary input the
//! column transform is just the squared distance to the nearest site in the column (two sweeps);
//! the row transform is the lower envelope of parabolas `(x − q)² + f(q)`, found in one
//! left-to-right sweep. The whole transform is O(width · height).

use crate::error::MapError;

/// Squared distance, in cells², from every cell to the nearest cell where `sites` is true;
/// `f64::INFINITY` everywhere if there is no site. `sites` is row-major, `width` cells per row,
/// row 0 first; its length must be `width * height`.
pub fn squared_distance_transform(
    sites: &[bool],
    width: usize,
    height: usize,
) -> Result<Vec<f64>, MapError> {
    if width.checked_mul(height) != Some(sites.len()) {
        return Err(MapError::ValueCount {
            width,
            height,
            expected: width.saturating_mul(height),
            found: sites.len(),
        });
    }
    if sites.is_empty() {
        return Ok(Vec::new());
    }
    // Columns: for a binary input the 1-D transform is the squared distance to the nearest site
    // in the column, found by a downward and an upward sweep over whole rows (contiguous memory).
    let mut field = vec![f64::INFINITY; sites.len()];
    for row in 0..height {
        let (above, rest) = field.split_at_mut(row * width);
        let current = &mut rest[..width];
        let site_row = &sites[row * width..(row + 1) * width];
        if row == 0 {
            for (value, &site) in current.iter_mut().zip(site_row) {
                if site {
                    *value = 0.0;
                }
            }
        } else {
            let previous = &above[(row - 1) * width..];
            for ((value, &site), &up) in current.iter_mut().zip(site_row).zip(previous) {
                *value = if site { 0.0 } else { up + 1.0 };
            }
        }
    }
    for row in (0..height - 1).rev() {
        let (head, tail) = field.split_at_mut((row + 1) * width);
        let current = &mut head[row * width..];
        for (value, &down) in current.iter_mut().zip(&tail[..width]) {
            *value = value.min(down + 1.0);
        }
    }
    for value in &mut field {
        *value *= *value;
    }

    let mut scratch = Envelope::with_capacity(width);
    let mut line = vec![0.0; width];
    // Rows are contiguous.
    for row in field.chunks_exact_mut(width) {
        line[..width].copy_from_slice(row);
        scratch.transform(&line[..width], row);
    }
    Ok(field)
}

/// Reusable buffers of the 1-D lower-envelope sweep.
struct Envelope {
    /// Positions of the parabolas in the envelope.
    vertices: Vec<usize>,
    /// Boundaries between consecutive envelope parabolas; `boundaries[k]` starts parabola `k`.
    boundaries: Vec<f64>,
}

impl Envelope {
    fn with_capacity(n: usize) -> Self {
        Self {
            vertices: Vec::with_capacity(n),
            boundaries: Vec::with_capacity(n + 1),
        }
    }

    /// `out[x] = min_q (x − q)² + f[q]` over finite `f[q]`; infinite everywhere if none is finite.
    fn transform(&mut self, f: &[f64], out: &mut [f64]) {
        self.vertices.clear();
        self.boundaries.clear();
        for (q, &fq) in f.iter().enumerate() {
            if !fq.is_finite() {
                continue;
            }
            let qf = q as f64;
            let mut start = f64::NEG_INFINITY;
            while let Some(&v) = self.vertices.last() {
                let vf = v as f64;
                // Where parabola q overtakes parabola v.
                let s = ((fq + qf * qf) - (f[v] + vf * vf)) / (2.0 * (qf - vf));
                let v_starts = *self.boundaries.last().unwrap_or(&f64::NEG_INFINITY);
                if s <= v_starts {
                    self.vertices.pop();
                    self.boundaries.pop();
                } else {
                    start = s;
                    break;
                }
            }
            self.vertices.push(q);
            self.boundaries.push(start);
        }
        if self.vertices.is_empty() {
            out.fill(f64::INFINITY);
            return;
        }
        let mut k = 0;
        for (x, slot) in out.iter_mut().enumerate() {
            let xf = x as f64;
            while k + 1 < self.vertices.len() && self.boundaries[k + 1] < xf {
                k += 1;
            }
            let v = self.vertices[k];
            let d = xf - v as f64;
            *slot = d * d + f[v];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute_force(sites: &[bool], width: usize, height: usize) -> Vec<f64> {
        let points: Vec<(usize, usize)> = (0..sites.len())
            .filter(|&i| sites[i])
            .map(|i| (i % width, i / width))
            .collect();
        (0..width * height)
            .map(|i| {
                let (x, y) = ((i % width) as f64, (i / width) as f64);
                points
                    .iter()
                    .map(|&(px, py)| (x - px as f64).powi(2) + (y - py as f64).powi(2))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect()
    }

    #[test]
    fn single_site_gives_squared_euclidean_distance() {
        let (w, h) = (7, 5);
        let mut sites = vec![false; w * h];
        sites[2 * w + 3] = true;
        let d = squared_distance_transform(&sites, w, h).expect("consistent size");
        assert_eq!(d[2 * w + 3], 0.0);
        assert_eq!(d[0], 9.0 + 4.0);
        assert_eq!(d[4 * w + 6], 9.0 + 4.0);
    }

    #[test]
    fn size_mismatch_is_an_error() {
        assert!(matches!(
            squared_distance_transform(&[true; 5], 3, 2),
            Err(MapError::ValueCount {
                expected: 6,
                found: 5,
                ..
            })
        ));
    }

    #[test]
    fn no_sites_is_infinite_everywhere() {
        let d = squared_distance_transform(&[false; 6], 3, 2).expect("consistent size");
        assert!(d.iter().all(|v| v.is_infinite()));
    }

    proptest! {
        #[test]
        fn matches_brute_force(
            width in 1usize..12,
            height in 1usize..12,
            bits in proptest::collection::vec(proptest::bool::weighted(0.15), 144),
        ) {
            let sites = &bits[..width * height];
            let fast = squared_distance_transform(sites, width, height).expect("consistent size");
            let slow = brute_force(sites, width, height);
            prop_assert_eq!(fast, slow);
        }
    }
}
