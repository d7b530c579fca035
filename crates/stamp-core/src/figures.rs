//! Figures of a problem: its map in gray levels with obstacles, task regions and base paths, and
//! its task graph with the task paths of runs highlighted.

use crate::figure::{Colour, GrayRaster, MapFigure, TaskGraphFigure};
use crate::problem::Problem;
use crate::region::GroupConstraint;
use crate::report::{RunReport, SelectorKind};
use collision::ObstacleShape;

/// The colour that stands for a selector in every figure.
pub fn selector_colour(selector: SelectorKind) -> Colour {
    match selector {
        SelectorKind::Dijkstra => Colour::DIJKSTRA,
        SelectorKind::Mdp => Colour::MDP,
        SelectorKind::MdpPaper => Colour::MDP_PAPER,
        SelectorKind::MdpDominant => Colour::MDP_DOMINANT,
        SelectorKind::MdpLookahead => Colour::MDP_LOOKAHEAD,
    }
}

/// The ground-plane outline of every obstacle (boxes as rectangles, cylinders as 24-gons).
pub fn obstacle_outlines(problem: &Problem) -> Vec<Vec<[f64; 2]>> {
    problem
        .obstacles
        .iter()
        .map(|o| {
            let t = o.pose.translation.vector;
            let yaw = o.pose.rotation.euler_angles().2;
            let (s, c) = yaw.sin_cos();
            let place = |x: f64, y: f64| [t.x + c * x - s * y, t.y + s * x + c * y];
            match o.shape {
                ObstacleShape::Box {
                    half_extents: [hx, hy, _],
                } => {
                    vec![
                        place(-hx, -hy),
                        place(hx, -hy),
                        place(hx, hy),
                        place(-hx, hy),
                    ]
                }
                ObstacleShape::Cylinder { radius, .. } => (0..24)
                    .map(|k| {
                        let a = k as f64 * std::f64::consts::TAU / 24.0;
                        place(radius * a.cos(), radius * a.sin())
                    })
                    .collect(),
            }
        })
        .collect()
}

/// The map figure: gray levels, obstacles, the base region of every task vertex, and the base
/// path of each given run's solution with its label.
pub fn problem_figure(problem: &Problem, runs: &[(&RunReport, &str)]) -> MapFigure {
    let map = &problem.map;
    let mut figure = MapFigure::new()
        .title(problem.name.clone())
        .bounds(
            [problem.bounds[0][0], problem.bounds[1][0]],
            [problem.bounds[0][1], problem.bounds[1][1]],
        )
        .robot_diameter(2.0 * BASE_HALF_SIDE);
    if let Ok(raster) = GrayRaster::new(
        map.width(),
        map.height(),
        map.origin(),
        map.resolution(),
        map.values().to_vec(),
    ) {
        figure = figure.raster(raster);
    }
    for outline in obstacle_outlines(problem) {
        figure = figure.obstacle(outline);
    }
    for (name, outline) in region_outlines(problem) {
        figure = figure.region(name, outline);
    }
    for (report, label) in runs {
        if let Some(solution) = &report.solution {
            figure = figure.path(
                *label,
                selector_colour(report.selector),
                solution.base_path(),
            );
        }
    }
    figure
}

/// Half the side of the PR2 base footprint (m): the root's region is the robot's own square.
const BASE_HALF_SIDE: f64 = 0.334;

/// The ground outline of every task region, by vertex name: the base region of each vertex that
/// has one, and for the root (whose state is the initial state) the base footprint there.
pub fn region_outlines(problem: &Problem) -> Vec<(String, Vec<[f64; 2]>)> {
    let graph = &problem.task;
    let mut outlines = Vec::new();
    for v in graph.vertex_ids() {
        let name = graph.name(v).unwrap_or_default();
        for constraint in graph
            .payload(v)
            .into_iter()
            .flat_map(|r| r.constraints.iter().flatten())
        {
            if let GroupConstraint::Base(base) = constraint {
                outlines.push((name.to_string(), base.shape.outline()));
            }
        }
        if v == graph.root() {
            let [x, y] = [problem.initial_state[0], problem.initial_state[1]];
            let d = BASE_HALF_SIDE;
            outlines.push((
                name.to_string(),
                vec![
                    [x - d, y - d],
                    [x + d, y - d],
                    [x + d, y + d],
                    [x - d, y + d],
                ],
            ));
        }
    }
    outlines
}

/// The task-graph figure with the task path of each given run highlighted.
pub fn task_graph_figure(problem: &Problem, runs: &[(&RunReport, &str)]) -> TaskGraphFigure {
    let graph = &problem.task;
    let mut figure = TaskGraphFigure::new().title(format!("{} task graph", problem.name));
    for name in graph.vertex_names() {
        figure = figure.vertex(name.clone());
    }
    for e in graph.edges() {
        let from = graph.name(e.from).unwrap_or_default();
        let to = graph.name(e.to).unwrap_or_default();
        figure = figure.edge(from, to);
    }
    figure = figure.root(graph.name(graph.root()).unwrap_or_default());
    for &g in graph.goals() {
        figure = figure.goal(graph.name(g).unwrap_or_default());
    }
    for (report, label) in runs {
        if let Some(solution) = &report.solution {
            figure = figure.highlight(
                *label,
                selector_colour(report.selector),
                solution.task_path(),
            );
        }
    }
    figure
}
