//! Nearest-neighbour search over states of any [`StateSpace`] metric.
//!
//! Points live in one contiguous `f64` buffer. Below a crossover size the search is a linear scan
//! of that buffer; from the crossover on, a metric tree in the spirit of OMPL's GNAT is built and
//! kept up to date incrementally. Wherever only a distance below the best so far matters (scans
//! of points, the nearest pivot of an insert or a split), it is taken with
//! [`StateSpace::distance_below`], so a compound space skips components once past the best; the
//! scans of leaves and of the linear buffer, and a node's child pivots, are measured in runs
//! ([`StateSpace::distances_below`], four at a time in SIMD lanes for this crate's spaces).
//! The tree prunes with the triangle inequality only (covering radii and the
//! generalised-hyperplane bound between sibling pivots), so it is exact for every metric here,
//! SE(2) wrap-around and compound weights included.

use crate::space::StateSpace;

/// Size from which the metric tree beats the linear scan, measured in `benches/nearest.rs`:
/// about 64 points in SE(2), about 512 in a 7-joint space (the tree prunes less in more
/// dimensions).
pub fn default_tree_crossover(dimension: usize) -> usize {
    if dimension <= 3 { 64 } else { 512 }
}

const LEAF_CAPACITY: usize = 24;
const DEGREE: usize = 8;
/// Points measured in one [`StateSpace::distances_below`] call of a scan.
const RUN: usize = 8;

#[derive(Debug, Clone)]
struct Node {
    pivot: u32,
    /// Largest distance from the pivot to any point of the subtree.
    radius: f64,
    children: Vec<u32>,
    points: Vec<u32>,
}

impl Node {
    fn leaf(pivot: u32) -> Self {
        Node {
            pivot,
            radius: 0.0,
            children: Vec::new(),
            points: vec![pivot],
        }
    }
}

/// A growing set of points with exact nearest-neighbour queries.
#[derive(Debug, Clone)]
pub struct NearestNeighbors {
    dimension: usize,
    data: Vec<f64>,
    crossover: usize,
    nodes: Vec<Node>,
}

impl NearestNeighbors {
    /// An empty set of `dimension`-long points using the tree from `crossover` points on
    /// (`usize::MAX`: always linear; 0: always the tree).
    pub fn new(dimension: usize, crossover: usize) -> Self {
        NearestNeighbors {
            dimension,
            data: Vec::new(),
            crossover,
            nodes: Vec::new(),
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.data.len().checked_div(self.dimension).unwrap_or(0)
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Point `index`.
    #[inline]
    pub fn point(&self, index: usize) -> &[f64] {
        &self.data[index * self.dimension..(index + 1) * self.dimension]
    }

    /// Bytes held on the heap by the points and the index.
    pub fn memory_bytes(&self) -> usize {
        let nodes: usize = self
            .nodes
            .iter()
            .map(|n| (n.children.capacity() + n.points.capacity()) * size_of::<u32>())
            .sum();
        self.data.capacity() * size_of::<f64>() + self.nodes.capacity() * size_of::<Node>() + nodes
    }

    /// Adds a point (exactly `dimension` components) and returns its index.
    pub fn add<S: StateSpace + ?Sized>(&mut self, space: &S, point: &[f64]) -> usize {
        debug_assert_eq!(point.len(), self.dimension);
        let index = self.len();
        self.data.extend_from_slice(point);
        if !self.nodes.is_empty() {
            self.insert(space, index as u32);
        } else if index + 1 >= self.crossover.max(1) {
            self.build(space);
        }
        index
    }

    fn build<S: StateSpace + ?Sized>(&mut self, space: &S) {
        self.nodes.clear();
        self.nodes.push(Node::leaf(0));
        for i in 1..self.len() as u32 {
            self.insert(space, i);
        }
    }

    fn insert<S: StateSpace + ?Sized>(&mut self, space: &S, index: u32) {
        let point = index as usize;
        let mut node = 0usize;
        let mut d = space.distance(self.point(self.nodes[0].pivot as usize), self.point(point));
        loop {
            let n = &mut self.nodes[node];
            n.radius = n.radius.max(d);
            if n.children.is_empty() {
                n.points.push(index);
                if n.points.len() > LEAF_CAPACITY {
                    self.split(space, node);
                }
                return;
            }
            let children = &self.nodes[node].children;
            let mut best = (f64::INFINITY, 0u32);
            for &c in children {
                let pivot = self.nodes[c as usize].pivot as usize;
                let dc = space.distance_below(self.point(pivot), self.point(point), best.0);
                if dc < best.0 {
                    best = (dc, c);
                }
            }
            (d, node) = (best.0, best.1 as usize);
        }
    }

    fn split<S: StateSpace + ?Sized>(&mut self, space: &S, node: usize) {
        let points = std::mem::take(&mut self.nodes[node].points);
        // Farthest-point pivots: spread out, deterministic.
        let mut pivots = vec![points[0]];
        let mut nearest_pivot: Vec<(f64, usize)> = points
            .iter()
            .map(|&p| {
                (
                    space.distance(self.point(points[0] as usize), self.point(p as usize)),
                    0,
                )
            })
            .collect();
        while pivots.len() < DEGREE {
            let (far, (dist, _)) = nearest_pivot
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.0.total_cmp(&b.1.0))
                .map(|(i, d)| (i, *d))
                .unwrap_or((0, (0.0, 0)));
            if dist <= 0.0 {
                break;
            }
            let new_pivot = points[far];
            let k = pivots.len();
            pivots.push(new_pivot);
            for (entry, &p) in nearest_pivot.iter_mut().zip(&points) {
                let d = space.distance_below(
                    self.point(new_pivot as usize),
                    self.point(p as usize),
                    entry.0,
                );
                if d < entry.0 {
                    *entry = (d, k);
                }
            }
        }
        if pivots.len() < 2 {
            // All points coincide: keep one oversized leaf.
            self.nodes[node].points = points;
            return;
        }
        let first_child = self.nodes.len() as u32;
        for &p in &pivots {
            self.nodes.push(Node::leaf(p));
        }
        for (&p, &(d, k)) in points.iter().zip(&nearest_pivot) {
            let child = &mut self.nodes[first_child as usize + k];
            if p != child.pivot {
                child.points.push(p);
                child.radius = child.radius.max(d);
            }
        }
        self.nodes[node].children = (first_child..first_child + pivots.len() as u32).collect();
    }

    /// Index of the point nearest to `query`, or `None` if empty.
    pub fn nearest<S: StateSpace + ?Sized>(&self, space: &S, query: &[f64]) -> Option<usize> {
        self.nearest_with_distance(space, query).map(|(i, _)| i)
    }

    /// Index of the point nearest to `query` and its distance, or `None` if empty. Among equally
    /// near points the linear scan returns the first.
    pub fn nearest_with_distance<S: StateSpace + ?Sized>(
        &self,
        space: &S,
        query: &[f64],
    ) -> Option<(usize, f64)> {
        if self.is_empty() {
            return None;
        }
        if self.nodes.is_empty() {
            let mut best = (f64::INFINITY, 0usize);
            let points = self.data.chunks_exact(self.dimension).enumerate();
            self.closest_of(space, points, query, &mut best);
            return Some((best.1, best.0));
        }
        let root_pivot = self.nodes[0].pivot as usize;
        let mut best = (space.distance(self.point(root_pivot), query), root_pivot);
        self.search(space, 0, query, &mut best);
        Some((best.1, best.0))
    }

    /// Makes `best` the nearest of `points` (index, point) to `query` where one is nearer,
    /// measuring them in runs of [`RUN`]. Measured together under the best at the run's start,
    /// which is no smaller than the best when each is compared, every point nearer than the best
    /// so far has its exact distance and no other passes: the answer is the one-by-one scan's.
    fn closest_of<'a, S: StateSpace + ?Sized>(
        &self,
        space: &S,
        mut points: impl Iterator<Item = (usize, &'a [f64])>,
        query: &[f64],
        best: &mut (f64, usize),
    ) {
        loop {
            let (mut run, mut indices): ([&[f64]; RUN], [usize; RUN]) = ([&[]; RUN], [0; RUN]);
            let mut n = 0;
            for (i, p) in points.by_ref().take(RUN) {
                (run[n], indices[n]) = (p, i);
                n += 1;
            }
            if n == 0 {
                return;
            }
            let mut distances = [0.0; RUN];
            space.distances_below(&run[..n], query, best.0, &mut distances[..n]);
            for (&d, &i) in distances[..n].iter().zip(&indices) {
                if d < best.0 {
                    *best = (d, i);
                }
            }
        }
    }

    fn search<S: StateSpace + ?Sized>(
        &self,
        space: &S,
        node: usize,
        query: &[f64],
        best: &mut (f64, usize),
    ) {
        let n = &self.nodes[node];
        if n.children.is_empty() {
            let points = n
                .points
                .iter()
                .map(|&p| (p as usize, self.point(p as usize)));
            self.closest_of(space, points, query, best);
            return;
        }
        // A child at least `radius` past the best is never searched and its pivot is no nearer,
        // so its distance is needed only below that bound (at most the largest, taken before
        // the best shrinks). Leaving it out of `closest` only weakens the hyperplane bound
        // below, and the children searched come in the same order, so the answer is the same.
        let mut pivots: [&[f64]; DEGREE] = [&[]; DEGREE];
        let mut far = 0.0f64;
        for (slot, &c) in pivots.iter_mut().zip(&n.children) {
            let child = &self.nodes[c as usize];
            *slot = self.point(child.pivot as usize);
            far = far.max(best.0 + child.radius);
        }
        let mut distances = [0.0; DEGREE];
        let count = n.children.len();
        space.distances_below(&pivots[..count], query, far, &mut distances[..count]);
        let mut order = [(0.0f64, 0u32); DEGREE];
        let mut open = 0;
        for (&c, &d) in n.children.iter().zip(&distances) {
            let child = &self.nodes[c as usize];
            let pivot = child.pivot as usize;
            let far = best.0 + child.radius;
            if d >= far {
                continue;
            }
            if d < best.0 {
                *best = (d, pivot);
            }
            order[open] = (d, c);
            open += 1;
        }
        let order = &mut order[..open];
        if order.is_empty() {
            return;
        }
        order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let closest = order[0].0;
        for &(d, c) in order.iter() {
            // Every point of a child is at least as near its own pivot as any sibling's (points
            // go to the nearest pivot on split and insert), so it is at least
            // (d − closest) / 2 from the query; the children come in increasing d.
            if (d - closest) / 2.0 >= best.0 {
                break;
            }
            if d - self.nodes[c as usize].radius < best.0 {
                self.search(space, c as usize, query, best);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::{CompoundSpace, Interval, JointRange, RealVectorSpace, Se2Space};
    use proptest::prelude::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use std::sync::Arc;

    fn brute_force(space: &dyn StateSpace, points: &[Vec<f64>], q: &[f64]) -> f64 {
        points
            .iter()
            .map(|p| space.distance(p, q))
            .fold(f64::INFINITY, f64::min)
    }

    fn check_matches_brute_force(
        space: &dyn StateSpace,
        seed: u64,
        count: usize,
        crossover: usize,
    ) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = space.dimension();
        let mut nn = NearestNeighbors::new(n, crossover);
        let mut points = Vec::new();
        let mut s = vec![0.0; n];
        for _ in 0..count {
            space.sample_uniform(&mut rng, &mut s);
            nn.add(space, &s);
            points.push(s.clone());
        }
        assert_eq!(nn.len(), count);
        for _ in 0..50 {
            space.sample_uniform(&mut rng, &mut s);
            let got = nn.nearest(space, &s).expect("non-empty");
            let expected = brute_force(space, &points, &s);
            assert_eq!(space.distance(nn.point(got), &s), expected);
        }
    }

    fn se2() -> Se2Space {
        Se2Space::new(Interval::new(-1.0, 1.0), Interval::new(-1.0, 1.0)).expect("valid")
    }

    /// A space measured one by one: `inner`'s metric through the trait's default
    /// `distances_below`, as a space from outside this crate would be.
    #[derive(Debug)]
    struct OneByOne<S>(S);

    impl<S: StateSpace> StateSpace for OneByOne<S> {
        fn dimension(&self) -> usize {
            self.0.dimension()
        }
        fn bounds(&self) -> &[Interval] {
            self.0.bounds()
        }
        fn sample_uniform(&self, rng: &mut dyn rand::Rng, out: &mut [f64]) {
            self.0.sample_uniform(rng, out)
        }
        fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
            self.0.distance(a, b)
        }
        fn distance_below(&self, a: &[f64], b: &[f64], bound: f64) -> f64 {
            self.0.distance_below(a, b, bound)
        }
        fn interpolate(&self, a: &[f64], b: &[f64], t: f64, out: &mut [f64]) {
            self.0.interpolate(a, b, t, out)
        }
        fn enforce_bounds(&self, state: &mut [f64]) {
            self.0.enforce_bounds(state)
        }
        fn maximum_extent(&self) -> f64 {
            self.0.maximum_extent()
        }
    }

    /// The answers (index and distance bits) of `space` and of `OneByOne(space)` on the same
    /// points, queries and index.
    fn answers_in_lanes_and_one_by_one<S: StateSpace + Clone>(
        space: &S,
        seed: u64,
        count: usize,
        crossover: usize,
    ) {
        let plain = OneByOne(space.clone());
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = space.dimension();
        let (mut lanes, mut one) = (
            NearestNeighbors::new(n, crossover),
            NearestNeighbors::new(n, crossover),
        );
        let mut s = vec![0.0; n];
        for k in 0..count {
            space.sample_uniform(&mut rng, &mut s);
            // Repeated points make ties, which both must break alike.
            let repeat = k % 5 == 4;
            for _ in 0..1 + usize::from(repeat) {
                lanes.add(space, &s);
                one.add(&plain, &s);
            }
            space.sample_uniform(&mut rng, &mut s);
            let got = lanes.nearest_with_distance(space, &s).expect("non-empty");
            let expected = one.nearest_with_distance(&plain, &s).expect("non-empty");
            assert_eq!((got.0, got.1.to_bits()), (expected.0, expected.1.to_bits()));
        }
    }

    #[test]
    fn empty_set_has_no_nearest() {
        let nn = NearestNeighbors::new(3, 0);
        assert_eq!(nn.nearest(&se2(), &[0.0, 0.0, 0.0]), None);
        assert!(nn.is_empty());
    }

    #[test]
    fn se2_tree_respects_wrap_around() {
        let space = se2();
        let mut nn = NearestNeighbors::new(3, 0);
        for i in 0..200 {
            let theta = -3.0 + 6.0 * (i as f64) / 200.0;
            nn.add(&space, &[0.0, 0.0, theta]);
        }
        nn.add(&space, &[0.0, 0.0, 3.13]);
        let got = nn.nearest(&space, &[0.0, 0.0, -3.139]).expect("non-empty");
        assert_eq!(nn.point(got), &[0.0, 0.0, 3.13]);
    }

    #[test]
    fn duplicate_points_do_not_break_splitting() {
        let space = se2();
        let mut nn = NearestNeighbors::new(3, 0);
        for _ in 0..100 {
            nn.add(&space, &[0.5, 0.5, 0.0]);
        }
        nn.add(&space, &[-0.5, 0.5, 0.0]);
        let got = nn.nearest(&space, &[-0.4, 0.5, 0.0]).expect("non-empty");
        assert_eq!(got, 100);
        assert!(nn.memory_bytes() >= 101 * 3 * 8);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(16))]
        #[test]
        fn tree_and_linear_scan_agree_with_brute_force(seed in 0u64..1000, count in 1usize..600) {
            let compound = CompoundSpace::new(vec![
                (Arc::new(se2()) as Arc<dyn StateSpace>, 1.0),
                (Arc::new(RealVectorSpace::new(&[JointRange::continuous(), JointRange::bounded(-2.0, 0.0)]).expect("valid")), 0.5),
            ]).expect("valid");
            check_matches_brute_force(&se2(), seed, count, 0);
            check_matches_brute_force(&se2(), seed, count, usize::MAX);
            check_matches_brute_force(&compound, seed, count, 64);
            check_matches_brute_force(&compound, seed, count, 0);
        }

        #[test]
        fn answers_in_lanes_are_the_answers_one_by_one(seed in 0u64..1000, count in 1usize..400) {
            let compound = CompoundSpace::new(vec![
                (Arc::new(se2()) as Arc<dyn StateSpace>, 1.0),
                (Arc::new(RealVectorSpace::new(&[JointRange::continuous(), JointRange::bounded(-2.0, 0.0)]).expect("valid")), 0.5),
            ]).expect("valid");
            for crossover in [0, 64, usize::MAX] {
                answers_in_lanes_and_one_by_one(&compound, seed, count, crossover);
                answers_in_lanes_and_one_by_one(&se2(), seed, count, crossover);
            }
        }
    }
}
