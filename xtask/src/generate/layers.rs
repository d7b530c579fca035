//! The `layers` family: a layered task graph in an open walled field with dark discs.
//!
//! `ROOT` → every vertex of layer 0, every vertex of layer `l` → every vertex of layer `l + 1`,
//! every vertex of the last layer → `G`. Layer `l` stands in column `l + 1` of a grid with
//! [`PITCH`] between columns and [`ROW`] between rows; `ROOT` is the start in column 0 and `G` is
//! in column `depth + 1`. There are no obstacles but the outer walls, every region is at least
//! [`REACH_CLEARANCE`] from them, and every arm target is a pair of poses the PR2 can hold, so
//! every task edge has a plan. The discs (value 0.1–0.6) only change how likely each plan is
//! to succeed.

use std::f64::consts::PI;

use super::arms::{ArmPose, Arms, LAYER_POSES, REACH_CLEARANCE};
use super::geometry::{Point, Rect, cm};
use super::rng::Draw;
use super::spec::{Generated, Map, MapArea, ROOT, Spec, Vertex};

/// Distance between layers along x.
pub const PITCH: f64 = 4.0;
/// Distance between the vertices of a layer along y.
pub const ROW: f64 = 3.0;
/// Space between the outermost region centres and the world's edge: the largest region's half
/// size and jitter plus the reach clearance and a wall.
const MARGIN: f64 = HALF_REGION[1] + JITTER + REACH_CLEARANCE + 0.1 + 0.05;
/// Half-sizes of base regions.
const HALF_REGION: [f64; 2] = [0.3, 0.45];
/// How far a region centre strays from its grid point.
const JITTER: f64 = 0.5;
/// Map cell size: coarse, so that a 30 × 8 problem's map (130 m × 28 m) builds in milliseconds.
pub const RESOLUTION: f64 = 0.25;
/// Default depth (layers).
pub const DEFAULT_DEPTH: u32 = 4;
/// Default width (vertices per layer).
pub const DEFAULT_WIDTH: u32 = 3;
/// Largest depth accepted.
pub const MAX_DEPTH: u32 = 500;
/// Largest width accepted.
pub const MAX_WIDTH: u32 = 50;

/// Options of the layers family.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LayersOptions {
    /// Number of layers.
    pub depth: u32,
    /// Vertices per layer.
    pub width: u32,
}

impl Default for LayersOptions {
    fn default() -> Self {
        Self {
            depth: DEFAULT_DEPTH,
            width: DEFAULT_WIDTH,
        }
    }
}

/// The number of task edges of a `depth` × `width` graph.
pub fn edge_count(depth: u32, width: u32) -> u64 {
    let (d, w) = (u64::from(depth), u64::from(width));
    2 * w + (d - 1) * w * w
}

/// Draws one layered problem named `name`.
pub fn generate(draw: &mut Draw, options: LayersOptions, name: &str) -> Generated {
    let LayersOptions { depth, width } = options;
    let size = [
        cm(2.0 * MARGIN + f64::from(depth + 1) * PITCH),
        cm(2.0 * MARGIN + f64::from(width - 1) * ROW),
    ];
    let mut vertices = Vec::new();
    for l in 0..depth {
        for j in 0..width {
            let arms = Arms {
                left: draw.pick(&LAYER_POSES),
                right: draw.pick(&LAYER_POSES),
            };
            let center = jittered(draw, grid(l + 1, j));
            vertices.push(region(draw, vertex_name(l, j), center, arms));
        }
    }
    let goal_arms = Arms {
        left: draw.pick(&LAYER_POSES),
        right: draw.pick(&LAYER_POSES),
    };
    let goal_center = jittered(draw, grid(depth + 1, (width - 1) / 2));
    vertices.push(region(draw, "G".into(), goal_center, goal_arms));
    let start = grid(0, (width - 1) / 2);
    let spec = Spec {
        name: name.to_string(),
        description: format!("{depth} layers of {width} vertices, all-to-all between layers"),
        size,
        walls: Spec::outer_walls(size),
        obstacles: Vec::new(),
        map: dark_discs(draw, size, depth * width),
        start: [start[0], start[1], draw.cm(-PI, PI)],
        start_arms: Arms {
            left: ArmPose::Untuck,
            right: ArmPose::Untuck,
        },
        vertices,
        edges: edges(depth, width),
        goal: "G".into(),
    };
    let summary = summarise(&spec, options);
    Generated { spec, summary }
}

/// `v{layer}_{index}`, as in the hand-written layered cases.
fn vertex_name(layer: u32, index: u32) -> String {
    format!("v{layer}_{index}")
}

/// The grid point of column `column`, row `row`.
fn grid(column: u32, row: u32) -> Point {
    [
        cm(MARGIN + f64::from(column) * PITCH),
        cm(MARGIN + f64::from(row) * ROW),
    ]
}

fn jittered(draw: &mut Draw, p: Point) -> Point {
    [
        draw.cm(p[0] - JITTER, p[0] + JITTER),
        draw.cm(p[1] - JITTER, p[1] + JITTER),
    ]
}

fn region(draw: &mut Draw, name: String, center: Point, arms: Arms) -> Vertex {
    let half = [
        draw.cm(HALF_REGION[0], HALF_REGION[1]),
        draw.cm(HALF_REGION[0], HALF_REGION[1]),
    ];
    Vertex {
        name,
        region: Rect::around(center, half),
        arms,
    }
}

/// ROOT → layer 0, all-to-all between consecutive layers, last layer → G.
fn edges(depth: u32, width: u32) -> Vec<(String, String)> {
    let mut edges: Vec<(String, String)> = (0..width)
        .map(|j| (ROOT.to_string(), vertex_name(0, j)))
        .collect();
    for l in 1..depth {
        for a in 0..width {
            for b in 0..width {
                edges.push((vertex_name(l - 1, a), vertex_name(l, b)));
            }
        }
    }
    edges.extend((0..width).map(|j| (vertex_name(depth - 1, j), "G".to_string())));
    edges
}

/// About 0.7 discs per vertex, radius 0.8–2 m, value 0.1–0.6, anywhere.
fn dark_discs(draw: &mut Draw, size: [f64; 2], vertices: u32) -> Map {
    let count = (vertices * 7).div_ceil(10).max(2);
    let areas = (0..count)
        .map(|_| MapArea::Circle {
            center: [draw.cm(0.0, size[0]), draw.cm(0.0, size[1])],
            radius: draw.cm(0.8, 2.0),
            value: draw.cm(0.1, 0.6),
        })
        .collect();
    Map::Areas {
        resolution: RESOLUTION,
        areas,
    }
}

fn summarise(spec: &Spec, options: LayersOptions) -> Vec<String> {
    let discs = match &spec.map {
        Map::Areas { areas, .. } => areas.len(),
        Map::DistanceToWalls { .. } => 0,
    };
    let reaching = spec
        .vertices
        .iter()
        .filter(|v| v.arms.is_reaching())
        .count();
    vec![
        format!(
            "{} layers x {} vertices, {} task edges; world {:.2} m x {:.2} m, no obstacles but \
             the outer walls",
            options.depth,
            options.width,
            edge_count(options.depth, options.width),
            spec.size[0],
            spec.size[1]
        ),
        format!(
            "{discs} dark discs (value 0.1-0.6) on an areas map at {RESOLUTION} m; \
             {reaching} of {} vertices reach with an arm",
            spec.vertices.len()
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    fn layers(depth: u32, width: u32, seed: u64) -> Spec {
        generate(&mut Draw::new(seed, 2), LayersOptions { depth, width }, "t").spec
    }

    #[test]
    fn the_graph_is_depth_by_width_all_to_all() {
        for (depth, width) in [(1, 1), (1, 4), (3, 1), (4, 3), (30, 8)] {
            let spec = layers(depth, width, 7);
            assert_eq!(spec.vertices.len() as u32, depth * width + 1);
            assert_eq!(spec.edges.len() as u64, edge_count(depth, width));
            let set: HashSet<_> = spec.edges.iter().cloned().collect();
            assert_eq!(set.len(), spec.edges.len(), "no repeated edge");
            for l in 1..depth {
                for a in 0..width {
                    for b in 0..width {
                        let e = (vertex_name(l - 1, a), vertex_name(l, b));
                        assert!(set.contains(&e), "{e:?}");
                    }
                }
            }
            let roots = spec.edges.iter().filter(|(a, _)| a == ROOT).count();
            let goals = spec.edges.iter().filter(|(_, b)| b == "G").count();
            assert_eq!((roots, goals), (width as usize, width as usize));
        }
    }

    #[test]
    fn regions_are_clear_of_the_walls() {
        for seed in 0..20 {
            let spec = layers(5, 4, seed);
            for v in &spec.vertices {
                for f in spec.footprints() {
                    assert!(f.distance_to_rect(&v.region) >= REACH_CLEARANCE - 1e-9);
                }
            }
        }
    }
}
