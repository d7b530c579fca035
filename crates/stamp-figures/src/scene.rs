//! The scene model: what a figure of an environment shows, as plain data.
//!
//! An [`Environment`] is the ground plane (bounds, map raster, obstacles, task regions, the
//! robot's scale) and the task graph as a [`TaskDiagram`]; a [`ShownRun`] is one run drawn over
//! it (its base path, task path, probability and selector). Both figures, the map and the task
//! graph, are drawn from these two types only.

use stamp_core::{RunReport, SelectorKind};
use tmm_graph::TaskGraph;
use uncertainty::Bounds2;

use crate::error::FigureError;

/// A polygon of the ground plane, world coordinates (metres), in order around its boundary.
pub type Polygon = Vec<[f64; 2]>;

/// A gray-level grid over the ground plane, e.g. a probability-of-feasibility map
/// (0 = black, 1 = white).
#[derive(Debug, Clone, PartialEq)]
pub struct GrayRaster {
    width: usize,
    height: usize,
    origin: [f64; 2],
    resolution: f64,
    values: Vec<f64>,
}

impl GrayRaster {
    /// A raster of `width` × `height` cells of side `resolution` metres; `origin` is the world
    /// position of cell (0, 0)'s lower-left corner; `values` are row-major with row 0 at the
    /// bottom (smallest y), each in [0, 1].
    pub fn new(
        width: usize,
        height: usize,
        origin: [f64; 2],
        resolution: f64,
        values: Vec<f64>,
    ) -> Result<Self, FigureError> {
        let expected = width.saturating_mul(height);
        if width == 0 || height == 0 || values.len() != expected {
            return Err(FigureError::RasterSize {
                width,
                height,
                given: values.len(),
                expected,
            });
        }
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(FigureError::NotPositive {
                what: "raster resolution",
                value: resolution,
            });
        }
        if !(origin[0].is_finite() && origin[1].is_finite()) {
            return Err(FigureError::NonFinite {
                what: "raster origin".into(),
                index: 0,
                x: origin[0],
                y: origin[1],
            });
        }
        if let Some(i) = values.iter().position(|v| !(0.0..=1.0).contains(v)) {
            return Err(FigureError::RasterValue {
                column: i % width,
                row: i / width,
                value: values[i],
            });
        }
        Ok(GrayRaster {
            width,
            height,
            origin,
            resolution,
            values,
        })
    }

    /// A feasibility map's cells as gray levels (a map's values are probabilities, so always
    /// in [0, 1]).
    pub fn from_map(map: &uncertainty::FeasibilityMap) -> Result<Self, FigureError> {
        Self::new(
            map.width(),
            map.height(),
            map.origin(),
            map.resolution(),
            map.values().to_vec(),
        )
    }

    /// Cells per row.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The value of cell (`column`, `row`), row 0 at the bottom; `None` outside the grid.
    pub fn value(&self, column: usize, row: usize) -> Option<f64> {
        (column < self.width && row < self.height).then(|| self.values[row * self.width + column])
    }

    /// The world box covered.
    pub fn extent(&self) -> Bounds2 {
        Bounds2::new(
            self.origin,
            [
                self.origin[0] + self.width as f64 * self.resolution,
                self.origin[1] + self.height as f64 * self.resolution,
            ],
        )
    }

    /// 8-bit gray levels, `round(255 · value)`, top row (largest y) first, as images store
    /// them.
    pub(crate) fn top_down_gray(&self) -> Vec<u8> {
        let mut bytes = Vec::with_capacity(self.values.len());
        for row in (0..self.height).rev() {
            let start = row * self.width;
            bytes.extend(
                self.values[start..start + self.width]
                    .iter()
                    .map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8),
            );
        }
        bytes
    }
}

/// A task region's outline on the ground plane, labelled with its task vertex.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// The task vertex's name.
    pub label: String,
    /// The outline (at least 3 points).
    pub outline: Polygon,
}

/// A task graph as the task-graph figure draws it: vertex names, edges, root and goals, and
/// each vertex's layer (longest edge count from the root).
///
/// Made only from a validated [`TaskGraph`], so it is a DAG with known names by construction
/// and drawing never checks it again.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskDiagram {
    pub(crate) names: Vec<String>,
    pub(crate) edges: Vec<(usize, usize)>,
    pub(crate) root: usize,
    pub(crate) goals: Vec<usize>,
    pub(crate) layer: Vec<usize>,
}

impl TaskDiagram {
    /// The diagram of a validated task graph (any payload).
    pub fn from_graph<G>(graph: &TaskGraph<G>) -> Self {
        let edges: Vec<(usize, usize)> = graph
            .edges()
            .iter()
            .map(|e| (e.from.index(), e.to.index()))
            .collect();
        let mut layer = vec![0usize; graph.vertex_count()];
        // In topological order every predecessor's layer is final before its successors'.
        for &v in graph.topological_order() {
            for s in graph.successors(v).unwrap_or_default() {
                layer[s.index()] = layer[s.index()].max(layer[v.index()] + 1);
            }
        }
        TaskDiagram {
            names: graph.vertex_names().to_vec(),
            edges,
            root: graph.root().index(),
            goals: graph.goals().iter().map(|g| g.index()).collect(),
            layer,
        }
    }

    /// Vertex names, in the graph's order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The index of vertex `name`.
    pub(crate) fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

/// Everything a figure of an environment shows apart from the runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Environment {
    /// The ground-plane box drawn.
    pub bounds: Bounds2,
    /// The uncertainty map in gray levels; `None` draws a white ground.
    pub raster: Option<GrayRaster>,
    /// Obstacle footprints (filled black).
    pub obstacles: Vec<Polygon>,
    /// Task regions (outlined and labelled).
    pub regions: Vec<Region>,
    /// Diameter, in metres, of the dot that shows the robot's scale.
    pub robot_diameter: f64,
    /// The task graph.
    pub task: TaskDiagram,
}

/// One link's outline seen from above.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkOutline {
    /// The link's name.
    pub link: String,
    /// Its outline on the ground plane (at least 2 points).
    pub outline: Polygon,
}

/// The robot seen from above at one task vertex: its base footprint and its arms' links.
#[derive(Debug, Clone, PartialEq)]
pub struct TopView {
    /// The task vertex.
    pub vertex: String,
    /// The base footprint.
    pub footprint: Polygon,
    /// The arms' links, each collision shape one outline.
    pub links: Vec<LinkOutline>,
}

/// One run drawn over an environment: its base path on the map, its task path on the graph.
#[derive(Debug, Clone, PartialEq)]
pub struct ShownRun {
    /// The selector, which gives the colour.
    pub selector: SelectorKind,
    /// The name in the legend.
    pub label: String,
    /// The base (x, y) positions along the solution.
    pub base_path: Vec<[f64; 2]>,
    /// The task vertices passed, root first.
    pub task_path: Vec<String>,
    /// The solution's probability of feasibility, shown in the legend.
    pub probability: Option<f64>,
    /// The robot from above at each task vertex passed (`top_views`); empty draws none.
    pub top_views: Vec<TopView>,
}

impl ShownRun {
    /// The solved run of `report`, labelled `label`; `None` when the run found no solution.
    pub fn from_report(report: &RunReport, label: impl Into<String>) -> Option<Self> {
        let solution = report.solution.as_ref()?;
        Some(ShownRun {
            selector: report.selector,
            label: label.into(),
            base_path: solution.base_path(),
            task_path: solution.task_path().into_iter().map(String::from).collect(),
            probability: report.metrics.prob,
            top_views: Vec::new(),
        })
    }

    /// The legend entry: the label and, when known, the probability.
    pub fn legend(&self) -> String {
        match self.probability {
            Some(p) => format!("{} (prob {p:.2})", self.label),
            None => self.label.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raster_rows_are_flipped_to_top_first_with_rounded_gray_levels() {
        let raster = GrayRaster::new(2, 2, [0.0, 0.0], 1.0, vec![0.0, 0.1, 0.5, 1.0]).unwrap();
        assert_eq!(raster.top_down_gray(), vec![128, 255, 0, 26]);
        assert_eq!(raster.value(1, 0), Some(0.1));
        assert_eq!(raster.value(2, 0), None);
        assert_eq!(raster.extent(), Bounds2::new([0.0, 0.0], [2.0, 2.0]));
    }

    #[test]
    fn bad_rasters_are_errors() {
        assert!(matches!(
            GrayRaster::new(2, 2, [0.0, 0.0], 1.0, vec![0.5; 3]),
            Err(FigureError::RasterSize { given: 3, .. })
        ));
        assert!(matches!(
            GrayRaster::new(2, 1, [0.0, 0.0], 1.0, vec![0.5, 1.5]),
            Err(FigureError::RasterValue { column: 1, .. })
        ));
        assert!(matches!(
            GrayRaster::new(1, 1, [0.0, 0.0], 0.0, vec![0.5]),
            Err(FigureError::NotPositive { .. })
        ));
        assert!(matches!(
            GrayRaster::new(1, 1, [f64::NAN, 0.0], 1.0, vec![0.5]),
            Err(FigureError::NonFinite { .. })
        ));
    }

    #[test]
    fn diagram_layers_are_the_longest_edge_count_from_the_root() {
        let diagram = TaskDiagram::from_graph(&tmm_graph::testing::motivating_graph());
        assert_eq!(diagram.layer, vec![0, 1, 2, 3]);
        assert_eq!((diagram.root, diagram.goals.as_slice()), (0, &[3][..]));
        assert_eq!(diagram.index("r1"), Some(2));
    }

    #[test]
    fn legend_shows_the_probability_when_known() {
        let mut run = ShownRun {
            selector: SelectorKind::Mdp,
            label: "MDP, run 1".into(),
            base_path: vec![[0.0, 0.0]],
            task_path: vec!["ROOT".into()],
            probability: Some(0.514),
            top_views: Vec::new(),
        };
        assert_eq!(run.legend(), "MDP, run 1 (prob 0.51)");
        run.probability = None;
        assert_eq!(run.legend(), "MDP, run 1");
    }
}
