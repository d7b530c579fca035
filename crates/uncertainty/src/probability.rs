//! A validated probability and a validated range of probabilities.

use std::fmt;

use serde::{Deserialize, Serialize};

/// Why a number is not a probability, or two numbers are not a range.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ProbabilityError {
    /// The number was NaN or infinite.
    #[error("probability must be a finite number, got {value}")]
    NotFinite {
        /// The rejected number.
        value: f64,
    },
    /// The number was finite but outside [0, 1].
    #[error("probability must lie in [0, 1], got {value}")]
    OutOfRange {
        /// The rejected number.
        value: f64,
    },
    /// A range whose minimum exceeds its maximum.
    #[error("probability range minimum {min} exceeds its maximum {max}")]
    InvertedRange {
        /// The given minimum.
        min: f64,
        /// The given maximum.
        max: f64,
    },
}

/// A probability of feasibility: a finite number in [0, 1].
///
/// Ordered totally (NaN cannot occur), so `min`/`max` and sorting work directly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "f64", into = "f64")]
pub struct Probability(pub(crate) f64);

impl Probability {
    /// Certainty, 1.0.
    pub const ONE: Self = Self(1.0);
    /// Impossibility, 0.0.
    pub const ZERO: Self = Self(0.0);

    /// A probability written in the source; an invalid literal fails to compile when used in a
    /// constant.
    pub(crate) const fn from_const(value: f64) -> Self {
        assert!(
            value >= 0.0 && value <= 1.0,
            "probability literal outside [0, 1]"
        );
        Self(value)
    }

    /// Validates `value`: it must be finite and in [0, 1].
    pub fn new(value: f64) -> Result<Self, ProbabilityError> {
        if !value.is_finite() {
            Err(ProbabilityError::NotFinite { value })
        } else if !(0.0..=1.0).contains(&value) {
            Err(ProbabilityError::OutOfRange { value })
        } else {
            // Normalises -0.0 so equal probabilities compare and print the same.
            Ok(Self(value + 0.0))
        }
    }

    /// Clamps any number into [0, 1]; NaN becomes 0 (the pessimistic choice).
    pub fn saturating(value: f64) -> Self {
        if value.is_nan() {
            Self::ZERO
        } else {
            Self(value.clamp(0.0, 1.0) + 0.0)
        }
    }

    /// The number itself.
    pub fn get(self) -> f64 {
        self.0
    }

    /// The smaller of two probabilities.
    pub fn min(self, other: Self) -> Self {
        if other.0 < self.0 { other } else { self }
    }

    /// The larger of two probabilities.
    pub fn max(self, other: Self) -> Self {
        if other.0 > self.0 { other } else { self }
    }
}

impl Eq for Probability {}

impl PartialOrd for Probability {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Probability {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

impl TryFrom<f64> for Probability {
    type Error = ProbabilityError;

    fn try_from(value: f64) -> Result<Self, Self::Error> {
        Self::new(value)
    }
}

impl From<Probability> for f64 {
    fn from(probability: Probability) -> Self {
        probability.0
    }
}

impl fmt::Display for Probability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.0, f)
    }
}

/// A closed range of probabilities `[min, max]` that every value of a map is clamped into.
///
/// The default is the paper's `[0.1, 1.0]`: 0.1 is "almost black, high uncertainty", 1.0 is
/// "white, no uncertainty". Written in problem files as `range = [0.1, 1.0]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "[f64; 2]", into = "[f64; 2]")]
pub struct ValueRange {
    min: Probability,
    max: Probability,
}

impl ValueRange {
    /// The paper's range, `[0.1, 1.0]`.
    pub const PAPER: Self = Self {
        min: Probability(0.1),
        max: Probability(1.0),
    };

    /// Validates a range: both ends must be probabilities and `min <= max`.
    pub fn new(min: f64, max: f64) -> Result<Self, ProbabilityError> {
        let (min_p, max_p) = (Probability::new(min)?, Probability::new(max)?);
        if min_p > max_p {
            return Err(ProbabilityError::InvertedRange { min, max });
        }
        Ok(Self {
            min: min_p,
            max: max_p,
        })
    }

    /// The darkest value the range allows.
    pub fn min(self) -> Probability {
        self.min
    }

    /// The brightest value the range allows.
    pub fn max(self) -> Probability {
        self.max
    }

    /// Clamps a probability into the range.
    pub fn clamp(self, value: Probability) -> Probability {
        value.max(self.min).min(self.max)
    }

    /// Linear interpolation from `min` (at `t = 0`) to `max` (at `t = 1`); `t` is clamped to [0, 1].
    pub fn lerp(self, t: f64) -> Probability {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        self.clamp(Probability::saturating(
            self.min.0 + (self.max.0 - self.min.0) * t,
        ))
    }
}

impl Default for ValueRange {
    fn default() -> Self {
        Self::PAPER
    }
}

impl TryFrom<[f64; 2]> for ValueRange {
    type Error = ProbabilityError;

    fn try_from([min, max]: [f64; 2]) -> Result<Self, Self::Error> {
        Self::new(min, max)
    }
}

impl From<ValueRange> for [f64; 2] {
    fn from(range: ValueRange) -> Self {
        [range.min.0, range.max.0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_unit_interval_and_rejects_the_rest() {
        assert_eq!(Probability::new(0.0).map(Probability::get), Ok(0.0));
        assert_eq!(Probability::new(1.0).map(Probability::get), Ok(1.0));
        assert_eq!(Probability::new(0.25).map(Probability::get), Ok(0.25));
        assert!(matches!(
            Probability::new(f64::NAN),
            Err(ProbabilityError::NotFinite { .. })
        ));
        assert!(matches!(
            Probability::new(f64::INFINITY),
            Err(ProbabilityError::NotFinite { .. })
        ));
        assert_eq!(
            Probability::new(1.5),
            Err(ProbabilityError::OutOfRange { value: 1.5 })
        );
        assert_eq!(
            Probability::new(-0.1),
            Err(ProbabilityError::OutOfRange { value: -0.1 })
        );
    }

    #[test]
    fn negative_zero_is_normalised() {
        let p = Probability::new(-0.0).expect("-0.0 is zero");
        assert!(p.get().is_sign_positive());
    }

    #[test]
    fn saturating_clamps_and_maps_nan_to_zero() {
        assert_eq!(Probability::saturating(2.0), Probability::ONE);
        assert_eq!(Probability::saturating(-3.0), Probability::ZERO);
        assert_eq!(Probability::saturating(f64::NAN), Probability::ZERO);
    }

    #[test]
    fn range_validates_and_clamps() {
        assert_eq!(ValueRange::default(), ValueRange::PAPER);
        assert_eq!(ValueRange::PAPER.min().get(), 0.1);
        assert!(matches!(
            ValueRange::new(0.8, 0.2),
            Err(ProbabilityError::InvertedRange { .. })
        ));
        assert!(ValueRange::new(0.0, 2.0).is_err());
        let range = ValueRange::new(0.2, 0.8).expect("valid range");
        assert_eq!(range.clamp(Probability::ZERO).get(), 0.2);
        assert_eq!(range.clamp(Probability::ONE).get(), 0.8);
        assert!((range.lerp(0.5).get() - 0.5).abs() < 1e-12);
    }

    #[test]
    fn deserialises_with_validation() {
        #[derive(Deserialize)]
        struct Holder {
            p: Probability,
            range: ValueRange,
        }
        let ok: Holder = toml::from_str("p = 0.5\nrange = [0.1, 1.0]").expect("valid");
        assert_eq!(ok.p.get(), 0.5);
        assert_eq!(ok.range, ValueRange::PAPER);
        assert!(toml::from_str::<Holder>("p = 1.5\nrange = [0.1, 1.0]").is_err());
        assert!(toml::from_str::<Holder>("p = 0.5\nrange = [0.9, 0.1]").is_err());
    }
}
