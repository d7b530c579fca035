//! The scene of a loaded problem: the one place that reads a [`Problem`] for drawing.

use collision::ObstacleShape;
use stamp_core::Problem;
use stamp_core::region::GroupConstraint;

use crate::error::FigureError;
use crate::scene::{Environment, GrayRaster, Polygon, Region, TaskDiagram};

/// Side of the PR2 base footprint (m): the robot dot's diameter, and the root's region is
/// this square around the initial base position.
pub const PR2_BASE_SIDE: f64 = 0.668;

impl Environment {
    /// Everything the figures of `problem` show: its bounds, map, obstacle footprints, task
    /// regions and task graph.
    pub fn from_problem(problem: &Problem) -> Result<Self, FigureError> {
        Ok(Environment {
            bounds: problem.bounds,
            raster: Some(GrayRaster::from_map(&problem.map)?),
            obstacles: obstacle_outlines(problem),
            regions: region_outlines(problem),
            robot_diameter: PR2_BASE_SIDE,
            task: TaskDiagram::from_graph(&problem.task),
        })
    }
}

/// The ground-plane outline of every obstacle (boxes as rectangles, cylinders as 24-gons).
fn obstacle_outlines(problem: &Problem) -> Vec<Polygon> {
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
                } => vec![
                    place(-hx, -hy),
                    place(hx, -hy),
                    place(hx, hy),
                    place(-hx, hy),
                ],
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

/// The ground outline of every task region that constrains the base, labelled by vertex name.
/// The root has no region (its state is the initial state): figures show the robot's start
/// instead.
fn region_outlines(problem: &Problem) -> Vec<Region> {
    let graph = &problem.task;
    let mut regions = Vec::new();
    for v in graph.vertex_ids() {
        let label = graph.name(v).unwrap_or_default().to_string();
        for constraint in graph
            .payload(v)
            .into_iter()
            .flat_map(|r| r.constraints.iter().flatten())
        {
            if let GroupConstraint::Base(base) = constraint {
                regions.push(Region {
                    label: label.clone(),
                    outline: base.shape.outline(),
                });
            }
        }
    }
    regions
}

/// The robot's base pose `[x, y, θ]` at the start, when the state begins with a planar base.
pub fn start_pose(problem: &Problem) -> Option<[f64; 3]> {
    match problem.initial_state[..] {
        [x, y, theta, ..] => Some([x, y, theta]),
        _ => None,
    }
}

/// The square base footprint of side [`PR2_BASE_SIDE`] at `pose`, corners in order.
pub fn footprint(pose: [f64; 3]) -> Polygon {
    let [x, y, theta] = pose;
    let (s, c) = theta.sin_cos();
    let d = PR2_BASE_SIDE / 2.0;
    [[-d, -d], [d, -d], [d, d], [-d, d]]
        .iter()
        .map(|[u, v]| [x + c * u - s * v, y + s * u + c * v])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn motivating() -> Problem {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/motivating/problem.toml");
        Problem::load(&path).expect("the motivating fixture loads")
    }

    #[test]
    fn the_footprint_is_the_base_square_turned_by_the_heading() {
        let square = footprint([1.0, 2.0, 0.0]);
        let d = PR2_BASE_SIDE / 2.0;
        assert_eq!(square[0], [1.0 - d, 2.0 - d]);
        let turned = footprint([0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        assert!((turned[0][0] - d).abs() < 1e-12 && (turned[0][1] + d).abs() < 1e-12);
        assert_eq!(
            start_pose(&motivating()).unwrap()[..2],
            motivating().initial_state[..2]
        );
    }

    #[test]
    fn the_scene_of_a_problem_has_its_map_obstacles_regions_and_graph() {
        let problem = motivating();
        let env = Environment::from_problem(&problem).unwrap();
        let raster = env.raster.as_ref().unwrap();
        assert_eq!(
            (raster.width(), raster.height()),
            (problem.map.width(), problem.map.height())
        );
        assert_eq!(env.obstacles.len(), problem.obstacles.len());
        assert!(env.obstacles.iter().all(|o| o.len() >= 4));
        let root = problem.task.name(problem.task.root()).unwrap();
        assert!(
            env.regions.iter().all(|r| r.label != root),
            "the root has no region"
        );
        assert!(!env.regions.is_empty());
        assert_eq!(env.task.names(), problem.task.vertex_names());
    }
}
