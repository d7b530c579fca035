//! SelectEdge support: after a failed slice, another planning option for the same vertex pair.
//!
//! Distribution: each candidate edge c is chosen with probability
//! `(1 / dim(Space(c))) / Σ_k (1 / dim(Space(k)))`, so lower-dimensional spaces are favoured
//! (with groups `base` 3 and `arm` 7, the alternatives of a `base` edge are `arm`, weight 1/7,
//! and `base+arm`, 1/10, normalised to 10/17 and 7/17). The caller draws the uniform number,
//! so this crate needs no random number generator; the same number always gives the same edge.

use crate::tmm::{EdgeId, Tmm, TmmError};

impl<G> Tmm<G> {
    /// Chooses one of the alternatives of `edge` (its parallel edges with another option) with
    /// probability ∝ 1/dim, using `uniform` ∈ [0, 1). `Ok(None)` if the TMM has a single option.
    ///
    /// Records are not looked at; to skip, say, edges known infeasible from the current start,
    /// filter [`Tmm::alternative_edges`] and call [`Tmm::choose_by_inverse_dimension`].
    pub fn choose_alternative(
        &self,
        edge: EdgeId,
        uniform: f64,
    ) -> Result<Option<EdgeId>, TmmError> {
        self.try_edge(edge)?;
        let candidates: Vec<EdgeId> = self.alternative_edges(edge).into_iter().flatten().collect();
        self.choose_by_inverse_dimension(&candidates, uniform)
    }

    /// Chooses among `candidates` with probability ∝ 1/dim, using `uniform` ∈ [0, 1): the
    /// first candidate whose cumulative weight exceeds `uniform · total`, in the given order.
    /// `Ok(None)` for no candidates.
    pub fn choose_by_inverse_dimension(
        &self,
        candidates: &[EdgeId],
        uniform: f64,
    ) -> Result<Option<EdgeId>, TmmError> {
        if !(0.0..1.0).contains(&uniform) {
            return Err(TmmError::InvalidUniform { value: uniform });
        }
        let weights = self.inverse_dimension_weights(candidates)?;
        let Some(&(last, _)) = weights.last() else {
            return Ok(None);
        };
        let target = uniform * weights.iter().map(|&(_, w)| w).sum::<f64>();
        let mut cumulative = 0.0;
        for &(id, weight) in &weights {
            cumulative += weight;
            if target < cumulative {
                return Ok(Some(id));
            }
        }
        // Rounding can leave `target` at the total; the last candidate owns that end.
        Ok(Some(last))
    }

    /// The probabilities [`choose_by_inverse_dimension`](Self::choose_by_inverse_dimension)
    /// gives each candidate (they sum to 1), in the given order.
    pub fn inverse_dimension_weights(
        &self,
        candidates: &[EdgeId],
    ) -> Result<Vec<(EdgeId, f64)>, TmmError> {
        let mut weights = Vec::with_capacity(candidates.len());
        for &id in candidates {
            // Dimensions are ≥ 1 (catalog groups have dimension ≥ 1 and options are non-empty).
            weights.push((id, 1.0 / self.try_edge(id)?.dim() as f64));
        }
        let total: f64 = weights.iter().map(|&(_, w)| w).sum();
        for (_, w) in &mut weights {
            *w /= total;
        }
        Ok(weights)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task_graph::TaskGraphBuilder;
    use crate::testing::pr2_catalog;

    fn single_pair(options: Option<Vec<&str>>) -> Tmm<()> {
        let mut b = TaskGraphBuilder::new();
        b.add_vertex("a", ()).add_vertex("b", ()).add_edge("a", "b");
        b.root("a").goal("b");
        let graph = b.build().unwrap();
        let catalog = pr2_catalog();
        match options {
            None => Tmm::with_all_options(graph, catalog).unwrap(),
            Some(names) => {
                let options = names
                    .iter()
                    .map(|n| crate::PlanningOption::parse(n, &catalog).unwrap())
                    .collect();
                Tmm::new(graph, catalog, options).unwrap()
            }
        }
    }

    #[test]
    fn weights_are_inverse_dimension() {
        let tmm = single_pair(None);
        let alternatives: Vec<EdgeId> = tmm.alternative_edges(EdgeId(0)).unwrap().collect();
        let weights = tmm.inverse_dimension_weights(&alternatives).unwrap();
        let raw = [1.0 / 7.0, 1.0 / 7.0, 0.1, 0.1, 1.0 / 14.0, 1.0 / 17.0];
        let total: f64 = raw.iter().sum();
        for ((id, w), (k, r)) in weights.iter().zip(raw.iter().enumerate()) {
            assert_eq!(id.index(), k + 1);
            assert!((w - r / total).abs() < 1e-12);
        }
        assert!((weights.iter().map(|(_, w)| w).sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn uniform_numbers_map_onto_the_cumulative_weights() {
        let tmm = single_pair(None);
        let alternatives: Vec<EdgeId> = tmm.alternative_edges(EdgeId(0)).unwrap().collect();
        let weights = tmm.inverse_dimension_weights(&alternatives).unwrap();
        let mut cumulative = 0.0;
        for &(id, w) in &weights {
            let mid = cumulative + w / 2.0;
            assert_eq!(tmm.choose_alternative(EdgeId(0), mid).unwrap(), Some(id));
            cumulative += w;
        }
        assert_eq!(
            tmm.choose_alternative(EdgeId(0), 0.0).unwrap(),
            Some(EdgeId(1))
        );
        let just_below_one = 1.0 - f64::EPSILON;
        assert_eq!(
            tmm.choose_alternative(EdgeId(0), just_below_one).unwrap(),
            Some(EdgeId(6))
        );
        // Never the edge itself.
        for k in 0..100 {
            let u = k as f64 / 100.0;
            assert_ne!(
                tmm.choose_alternative(EdgeId(3), u).unwrap(),
                Some(EdgeId(3))
            );
        }
    }

    #[test]
    fn lower_dimensions_are_chosen_more_often() {
        let tmm = single_pair(None);
        let mut counts = [0usize; 7];
        for k in 0..1000 {
            let u = (k as f64 + 0.5) / 1000.0;
            let chosen = tmm.choose_alternative(EdgeId(6), u).unwrap().unwrap();
            counts[chosen.index()] += 1;
        }
        assert_eq!(counts[6], 0);
        assert!(counts[0] > counts[1] && counts[1] > counts[3] && counts[3] > counts[5]);
    }

    #[test]
    fn no_alternative_with_one_option_and_errors_for_bad_input() {
        let tmm = single_pair(Some(vec!["base"]));
        assert_eq!(tmm.choose_alternative(EdgeId(0), 0.5).unwrap(), None);
        assert_eq!(
            tmm.choose_alternative(EdgeId(1), 0.5),
            Err(TmmError::UnknownEdge { index: 1, count: 1 })
        );
        for u in [-0.1, 1.0, f64::NAN] {
            assert!(matches!(
                tmm.choose_alternative(EdgeId(0), u),
                Err(TmmError::InvalidUniform { .. })
            ));
        }
        assert_eq!(tmm.choose_by_inverse_dimension(&[], 0.3).unwrap(), None);
        assert!(matches!(
            tmm.choose_by_inverse_dimension(&[EdgeId(5)], 0.3),
            Err(TmmError::UnknownEdge { index: 5, .. })
        ));
    }
}
