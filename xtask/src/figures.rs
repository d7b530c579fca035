//! The per-environment figures: the map with the base paths of a representative run of each
//! selector, and the task graph with their task paths.
//!
//! A group's representative run is the solved run whose prob is closest to the group's median
//! prob (ties: the lower run number), so the picture shows a typical run, not the best one.
//! Figures use the groups of one Δt: the one closest to 0.5 s among those run.

use stamp_core::SelectorKind;
use stamp_core::figure::{Colour, FigureError, GrayRaster, MapFigure, TaskGraphFigure};

use crate::runner::RunRecord;

/// A gray-level grid of the ground plane (the probability-of-feasibility map).
#[derive(Debug, Clone, PartialEq)]
pub struct MapRaster {
    /// Cells per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// World position of cell (0, 0)'s lower-left corner.
    pub origin: [f64; 2],
    /// Cell side in metres.
    pub resolution: f64,
    /// Row-major values in [0, 1], row 0 at the bottom (smallest y).
    pub values: Vec<f64>,
}

/// A task region's outline on the ground plane.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionOutline {
    /// The task vertex's name.
    pub name: String,
    /// Polygon in world coordinates.
    pub polygon: Vec<[f64; 2]>,
}

/// Everything the figures need to know about an environment, as plain data filled from the
/// loaded problem.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EnvFigureData {
    /// World box drawn: lower-left, upper-right.
    pub bounds: [[f64; 2]; 2],
    /// The uncertainty map in gray levels; `None` draws a white ground.
    pub map: Option<MapRaster>,
    /// Obstacle footprints on the ground plane.
    pub obstacles: Vec<Vec<[f64; 2]>>,
    /// Task regions (base regions of the task vertices).
    pub regions: Vec<RegionOutline>,
    /// Task vertices, in declaration order.
    pub vertices: Vec<String>,
    /// Task edges (from, to).
    pub edges: Vec<(String, String)>,
    /// The root vertex.
    pub root: String,
    /// Goal vertices.
    pub goals: Vec<String>,
}

/// The colour of a selector's paths.
pub fn selector_colour(selector: SelectorKind) -> Colour {
    match selector {
        SelectorKind::Dijkstra => Colour::DIJKSTRA,
        SelectorKind::Mdp => Colour::MDP,
        SelectorKind::MdpPaper => Colour::MDP_PAPER,
        SelectorKind::MdpDominant => Colour::MDP_DOMINANT,
        SelectorKind::MdpLookahead => Colour::MDP_LOOKAHEAD,
    }
}

/// The Δt whose runs the figures show: the one closest to 0.5 s (ties: the first given).
pub fn figure_dt(dts: &[f64]) -> Option<f64> {
    dts.iter().copied().reduce(|best, dt| {
        if (dt - 0.5).abs() < (best - 0.5).abs() {
            dt
        } else {
            best
        }
    })
}

/// The median of `values` (mean of the two middle ones for an even count).
pub fn median(values: &[f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mid = sorted.len() / 2;
    Some(if sorted.len() % 2 == 1 {
        sorted[mid]
    } else {
        (sorted[mid - 1] + sorted[mid]) / 2.0
    })
}

/// The representative run of one group (records of one env, Δt and selector).
pub fn representative<'a>(group: &[&'a RunRecord]) -> Option<&'a RunRecord> {
    let solved: Vec<(&RunRecord, f64)> = group
        .iter()
        .filter_map(|r| r.solved_metric(r.report.metrics.prob).map(|p| (*r, p)))
        .collect();
    let probs: Vec<f64> = solved.iter().map(|(_, p)| *p).collect();
    let centre = median(&probs)?;
    solved
        .into_iter()
        .min_by(|(a, pa), (b, pb)| {
            (pa - centre)
                .abs()
                .total_cmp(&(pb - centre).abs())
                .then(a.run.cmp(&b.run))
        })
        .map(|(r, _)| r)
}

/// The representative run of each selector, in `selectors` order, for `env` at `dt`.
pub fn representatives<'a>(
    records: &'a [RunRecord],
    env: &str,
    dt: f64,
    selectors: &[SelectorKind],
) -> Vec<&'a RunRecord> {
    selectors
        .iter()
        .filter_map(|&selector| {
            let group: Vec<&RunRecord> = records
                .iter()
                .filter(|r| r.env == env && r.dt == dt && r.selector == selector)
                .collect();
            representative(&group)
        })
        .collect()
}

fn legend(record: &RunRecord) -> String {
    let prob = record
        .report
        .metrics
        .prob
        .map_or(String::new(), |p| format!(", prob {p:.2}"));
    format!("{} (run {}{prob})", record.selector.label(), record.run)
}

/// The map figure of an environment with the base paths of `shown` runs.
pub fn map_figure(
    title: &str,
    data: &EnvFigureData,
    shown: &[&RunRecord],
) -> Result<MapFigure, FigureError> {
    let mut figure = MapFigure::new()
        .title(title)
        .bounds(data.bounds[0], data.bounds[1]);
    if let Some(map) = &data.map {
        figure = figure.raster(GrayRaster::new(
            map.width,
            map.height,
            map.origin,
            map.resolution,
            map.values.clone(),
        )?);
    }
    for obstacle in &data.obstacles {
        figure = figure.obstacle(obstacle.clone());
    }
    for region in &data.regions {
        figure = figure.region(region.name.clone(), region.polygon.clone());
    }
    for record in shown {
        if let Some(solution) = &record.report.solution {
            figure = figure.path(
                legend(record),
                selector_colour(record.selector),
                solution.base_path(),
            );
        }
    }
    Ok(figure)
}

/// The task graph figure of an environment with the task paths of `shown` runs highlighted.
pub fn task_graph_figure(
    title: &str,
    data: &EnvFigureData,
    shown: &[&RunRecord],
) -> TaskGraphFigure {
    let mut figure = TaskGraphFigure::new().title(title).root(data.root.clone());
    for vertex in &data.vertices {
        figure = figure.vertex(vertex.clone());
    }
    for (from, to) in &data.edges {
        figure = figure.edge(from.clone(), to.clone());
    }
    for goal in &data.goals {
        figure = figure.goal(goal.clone());
    }
    for record in shown {
        if let Some(solution) = &record.report.solution {
            figure = figure.highlight(
                legend(record),
                selector_colour(record.selector),
                solution.task_path(),
            );
        }
    }
    figure
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::runner::tests::record;

    /// The motivating example's shape: ROOT → r2 directly, or ROOT → r0 → r1 → r2.
    pub(crate) fn motivating_data() -> EnvFigureData {
        let square = |x: f64, y: f64| vec![[x, y], [x + 1.0, y], [x + 1.0, y + 1.0], [x, y + 1.0]];
        EnvFigureData {
            bounds: [[0.0, 0.0], [10.0, 6.0]],
            map: Some(MapRaster {
                width: 2,
                height: 1,
                origin: [0.0, 0.0],
                resolution: 5.0,
                values: vec![0.1, 1.0],
            }),
            obstacles: vec![vec![[4.0, 5.0], [6.0, 5.0], [5.0, 6.0]]],
            regions: vec![
                RegionOutline {
                    name: "ROOT".into(),
                    polygon: square(0.5, 0.5),
                },
                RegionOutline {
                    name: "r2".into(),
                    polygon: square(8.5, 0.5),
                },
            ],
            vertices: ["ROOT", "r0", "r1", "r2"].map(String::from).to_vec(),
            edges: [("ROOT", "r0"), ("r0", "r1"), ("r1", "r2"), ("ROOT", "r2")]
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .to_vec(),
            root: "ROOT".into(),
            goals: vec!["r2".into()],
        }
    }

    #[test]
    fn median_of_odd_and_even_samples() {
        assert_eq!(median(&[]), None);
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), Some(2.5));
    }

    #[test]
    fn representative_is_the_solved_run_closest_to_the_median_prob() {
        let runs = [
            record("m", 0.5, SelectorKind::Mdp, 0, Some((10.0, 0.9)), 1.0),
            record("m", 0.5, SelectorKind::Mdp, 1, Some((10.0, 0.2)), 1.0),
            record("m", 0.5, SelectorKind::Mdp, 2, None, 1.0),
            record("m", 0.5, SelectorKind::Mdp, 3, Some((10.0, 0.55)), 1.0),
            record("m", 0.5, SelectorKind::Mdp, 4, Some((10.0, 0.5)), 1.0),
        ];
        // Solved probs 0.9, 0.2, 0.55, 0.5: median 0.525; runs 3 and 4 tie, the lower wins.
        let group: Vec<&RunRecord> = runs.iter().collect();
        assert_eq!(representative(&group).map(|r| r.run), Some(3));
        let unsolved = [record("m", 0.5, SelectorKind::Mdp, 0, None, 1.0)];
        assert_eq!(representative(&unsolved.iter().collect::<Vec<_>>()), None);
    }

    #[test]
    fn representatives_pick_one_run_per_selector_of_the_right_group() {
        let runs = vec![
            record("m", 0.5, SelectorKind::Dijkstra, 0, Some((10.0, 0.07)), 1.0),
            record("m", 1.0, SelectorKind::Dijkstra, 0, Some((10.0, 0.99)), 1.0),
            record("m", 0.5, SelectorKind::Mdp, 0, Some((12.0, 0.6)), 1.0),
            record("other", 0.5, SelectorKind::Mdp, 0, Some((12.0, 0.6)), 1.0),
        ];
        let shown = representatives(
            &runs,
            "m",
            0.5,
            &[
                SelectorKind::Dijkstra,
                SelectorKind::Mdp,
                SelectorKind::MdpLookahead,
            ],
        );
        let picked: Vec<(SelectorKind, f64)> = shown.iter().map(|r| (r.selector, r.dt)).collect();
        assert_eq!(
            picked,
            vec![(SelectorKind::Dijkstra, 0.5), (SelectorKind::Mdp, 0.5)]
        );
    }

    #[test]
    fn figure_dt_prefers_half_a_second() {
        assert_eq!(figure_dt(&[0.1, 0.5, 1.0, 2.0]), Some(0.5));
        assert_eq!(figure_dt(&[2.0, 0.1]), Some(0.1));
        assert_eq!(figure_dt(&[0.25, 0.75]), Some(0.25));
        assert_eq!(figure_dt(&[]), None);
    }

    #[test]
    fn figures_draw_the_representative_paths() {
        let runs = vec![
            record(
                "motivating",
                0.5,
                SelectorKind::Dijkstra,
                0,
                Some((10.0, 0.07)),
                1.0,
            ),
            record(
                "motivating",
                0.5,
                SelectorKind::Mdp,
                0,
                Some((12.0, 0.6)),
                1.0,
            ),
        ];
        let shown = representatives(
            &runs,
            "motivating",
            0.5,
            &[SelectorKind::Dijkstra, SelectorKind::Mdp],
        );
        let data = motivating_data();
        let svg = map_figure("motivating", &data, &shown)
            .unwrap()
            .to_svg()
            .unwrap();
        assert!(svg.contains("Dij. (run 0, prob 0.07)") && svg.contains("MDP (run 0, prob 0.60)"));
        assert!(svg.contains(&Colour::DIJKSTRA.to_hex()) && svg.contains(&Colour::MDP.to_hex()));
        let graph = task_graph_figure("motivating", &data, &shown)
            .to_svg()
            .unwrap();
        assert!(graph.contains(&Colour::MDP.to_hex()));
    }

    #[test]
    fn bad_map_data_is_a_figure_error() {
        let mut data = motivating_data();
        data.map.as_mut().unwrap().values.pop();
        assert!(matches!(
            map_figure("m", &data, &[]),
            Err(FigureError::RasterSize { .. })
        ));
    }
}
