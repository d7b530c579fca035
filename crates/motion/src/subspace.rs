//! Planning in part of a robot's state: which full-state indices a plan moves.

use crate::space::StateSpace;

/// What was wrong with a subspace description.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SubspaceError {
    /// The number of moving indices differs from the subspace's dimension.
    #[error("subspace has dimension {space_dimension} but {moving} moving indices were given")]
    DimensionMismatch {
        /// Dimension of the subspace's state space.
        space_dimension: usize,
        /// Number of moving indices.
        moving: usize,
    },
    /// A moving index does not exist in the full state.
    #[error(
        "moving index {index} (subspace dimension {position}) is outside a full state of length {full_dimension}"
    )]
    IndexOutOfRange {
        /// Subspace dimension whose index is wrong.
        position: usize,
        /// The full-state index given.
        index: usize,
        /// Length of the full state.
        full_dimension: usize,
    },
    /// Two subspace dimensions map onto the same full-state index.
    #[error("full-state index {index} is moved by more than one subspace dimension")]
    DuplicateIndex {
        /// The repeated full-state index.
        index: usize,
    },
}

/// A state space over some components of a longer "full" state.
///
/// Subspace dimension `i` is full-state component `moving[i]`; all other full-state components are
/// held at the values of a template (the start state).
#[derive(Debug, Clone)]
pub struct Subspace<S> {
    space: S,
    moving: Vec<usize>,
    full_dimension: usize,
}

impl<S: StateSpace> Subspace<S> {
    /// A subspace moving `moving[i]` as dimension `i` of `space`, inside full states of length
    /// `full_dimension`.
    pub fn new(space: S, moving: Vec<usize>, full_dimension: usize) -> Result<Self, SubspaceError> {
        if moving.len() != space.dimension() {
            return Err(SubspaceError::DimensionMismatch {
                space_dimension: space.dimension(),
                moving: moving.len(),
            });
        }
        let mut seen = vec![false; full_dimension];
        for (position, &index) in moving.iter().enumerate() {
            if index >= full_dimension {
                return Err(SubspaceError::IndexOutOfRange {
                    position,
                    index,
                    full_dimension,
                });
            }
            if std::mem::replace(&mut seen[index], true) {
                return Err(SubspaceError::DuplicateIndex { index });
            }
        }
        Ok(Subspace {
            space,
            moving,
            full_dimension,
        })
    }

    /// The whole state is moving: full state = subspace state.
    pub fn full(space: S) -> Self {
        let n = space.dimension();
        Subspace {
            space,
            moving: (0..n).collect(),
            full_dimension: n,
        }
    }

    /// The space of the moving components.
    pub fn space(&self) -> &S {
        &self.space
    }

    /// Full-state index of every subspace dimension.
    pub fn moving(&self) -> &[usize] {
        &self.moving
    }

    /// Length of a full state.
    pub fn full_dimension(&self) -> usize {
        self.full_dimension
    }

    /// Copies the moving components of `full` into `out` (length = subspace dimension).
    #[inline]
    pub fn project(&self, full: &[f64], out: &mut [f64]) {
        for (o, &i) in out.iter_mut().zip(&self.moving) {
            *o = full[i];
        }
    }

    /// Writes subspace state `sub` into the moving components of `full`, leaving the others.
    #[inline]
    pub fn embed(&self, sub: &[f64], full: &mut [f64]) {
        for (&v, &i) in sub.iter().zip(&self.moving) {
            full[i] = v;
        }
    }

    /// Distance between two full states, measured on their moving components.
    pub fn full_distance(&self, a: &[f64], b: &[f64]) -> f64 {
        let (pa, pb) = (self.projected(a), self.projected(b));
        self.space.distance(&pa, &pb)
    }

    /// The moving components of `full` as a new vector.
    pub fn projected(&self, full: &[f64]) -> Vec<f64> {
        self.moving.iter().map(|&i| full[i]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::RealVectorSpace;

    fn space2() -> RealVectorSpace {
        RealVectorSpace::bounded(&[(-1.0, 1.0), (-1.0, 1.0)]).expect("valid")
    }

    #[test]
    fn project_and_embed_touch_only_moving_components() {
        let sub = Subspace::new(space2(), vec![3, 1], 5).expect("valid");
        let full = [10.0, 11.0, 12.0, 13.0, 14.0];
        let mut p = [0.0; 2];
        sub.project(&full, &mut p);
        assert_eq!(p, [13.0, 11.0]);
        let mut out = full;
        sub.embed(&[0.5, -0.5], &mut out);
        assert_eq!(out, [10.0, -0.5, 12.0, 0.5, 14.0]);
        assert!(
            (sub.full_distance(&full, &out) - (12.5f64.powi(2) + 11.5f64.powi(2)).sqrt()).abs()
                < 1e-12
        );
    }

    #[test]
    fn bad_descriptions_are_typed_errors() {
        assert_eq!(
            Subspace::new(space2(), vec![0], 3).unwrap_err(),
            SubspaceError::DimensionMismatch {
                space_dimension: 2,
                moving: 1
            }
        );
        assert_eq!(
            Subspace::new(space2(), vec![0, 3], 3).unwrap_err(),
            SubspaceError::IndexOutOfRange {
                position: 1,
                index: 3,
                full_dimension: 3
            }
        );
        assert_eq!(
            Subspace::new(space2(), vec![2, 2], 3).unwrap_err(),
            SubspaceError::DuplicateIndex { index: 2 }
        );
    }
}
