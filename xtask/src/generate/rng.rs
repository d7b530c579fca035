//! The random draws the generators make, all rounded to centimetres or hundredths.

use rand::RngExt;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::geometry::cm;

/// The generators' random source: ChaCha8 seeded with the problem's seed, on a stream of its
/// own per family, so that two families never share draws.
pub struct Draw(ChaCha8Rng);

impl Draw {
    /// The source of the problem with seed `seed` of the family numbered `stream`.
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        Self(rng)
    }

    /// A number in `[lo, hi]`, rounded to centimetres (`lo` when the interval is empty).
    pub fn cm(&mut self, lo: f64, hi: f64) -> f64 {
        if hi > lo {
            cm(self.0.random_range(lo..hi))
        } else {
            cm(lo)
        }
    }

    /// A whole number in `lo..=hi`.
    pub fn int(&mut self, lo: u32, hi: u32) -> u32 {
        self.0.random_range(lo..=hi.max(lo))
    }

    /// One of `items` (which must not be empty).
    pub fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.0.random_range(0..items.len())]
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.0.random_bool(p)
    }
}
