//! Per-run seeds, derived from what identifies a run so that any run can be repeated alone.
//!
//! `seed = splitmix64(fnv1a64(env ‖ 0 ‖ dt as IEEE-754 bits, little endian ‖ 0 ‖ selector name
//! ‖ 0 ‖ run, little endian))`: FNV-1a mixes the bytes, SplitMix64's finaliser spreads nearby
//! inputs (run 0, 1, 2 …) over the whole 64-bit range. The same (env, Δt, selector, run) always
//! gets the same seed, on every machine and for any number of threads.

use stamp_core::SelectorKind;

/// The seed of run `run` of `selector` on `env` with slice length `dt`.
pub fn derive_seed(env: &str, dt: f64, selector: SelectorKind, run: u32) -> u64 {
    let mut hash = Fnv1a::new();
    hash.write(env.as_bytes());
    hash.write(&[0]);
    hash.write(&dt.to_bits().to_le_bytes());
    hash.write(&[0]);
    hash.write(selector.name().as_bytes());
    hash.write(&[0]);
    hash.write(&run.to_le_bytes());
    splitmix64(hash.0)
}

struct Fnv1a(u64);

impl Fnv1a {
    fn new() -> Self {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }

    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn seeds_differ_for_every_coordinate_of_a_run() {
        let mut seen = HashSet::new();
        for env in ["motivating", "office1", "office1-star", "office2"] {
            for dt in [0.1, 0.5, 1.0, 2.0] {
                for selector in SelectorKind::ALL {
                    for run in 0..30 {
                        assert!(seen.insert(derive_seed(env, dt, selector, run)));
                    }
                }
            }
        }
    }

    #[test]
    fn seeds_are_pinned_so_published_runs_stay_repeatable() {
        // Changing the derivation silently would change every reproduction's numbers.
        assert_eq!(
            derive_seed("motivating", 0.5, SelectorKind::Mdp, 0),
            PINNED_MOTIVATING_MDP_0
        );
    }

    #[test]
    fn fnv1a_matches_its_reference_vector() {
        let mut hash = Fnv1a::new();
        hash.write(b"a");
        assert_eq!(hash.0, 0xaf63_dc4c_8601_ec8c);
    }

    /// Computed independently from the documented formula.
    const PINNED_MOTIVATING_MDP_0: u64 = 16_864_240_161_152_508_301;
}
