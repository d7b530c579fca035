//! The per-environment figures: the map with the base paths of a representative run of each
//! selector, and the task graph with their task paths.
//!
//! A group's representative run is the solved run whose prob is closest to the group's median
//! prob (ties: the lower run number), so the picture shows a typical run, not the best one.
//! Figures use the groups of one Δt: the one closest to 0.5 s among those run.

use stamp_core::SelectorKind;
use stamp_figures::{Environment, Figure, FigureError, ShownRun};

use crate::runner::RunRecord;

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

/// A run as the figures show it: "MDP, run 1" with its base path, task path and prob.
fn shown(record: &RunRecord) -> Option<ShownRun> {
    let label = format!("{}, run {}", record.selector.label(), record.run);
    ShownRun::from_report(&record.report, label)
}

/// The map figure of an environment with the base paths of `shown` runs.
pub fn map_figure(
    title: &str,
    env: &Environment,
    records: &[&RunRecord],
) -> Result<Figure, FigureError> {
    let runs: Vec<ShownRun> = records.iter().filter_map(|r| shown(r)).collect();
    stamp_figures::map_figure(env, title, &runs)
}

/// The task graph figure of an environment with the task paths of `shown` runs highlighted.
pub fn task_graph_figure(
    title: &str,
    env: &Environment,
    records: &[&RunRecord],
) -> Result<Figure, FigureError> {
    let runs: Vec<ShownRun> = records.iter().filter_map(|r| shown(r)).collect();
    stamp_figures::task_graph_figure(env, title, &runs)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::runner::tests::record;
    use stamp_figures::{Bounds2, GrayRaster, Region, TaskDiagram, colour};

    /// The motivating example's shape: ROOT → r2 directly, or ROOT → r0 → r1 → r2.
    pub(crate) fn motivating_env() -> Environment {
        let square = |x: f64, y: f64| vec![[x, y], [x + 1.0, y], [x + 1.0, y + 1.0], [x, y + 1.0]];
        Environment {
            bounds: Bounds2::new([0.0, 0.0], [10.0, 6.0]),
            raster: Some(GrayRaster::new(2, 1, [0.0, 0.0], 5.0, vec![0.1, 1.0]).unwrap()),
            obstacles: vec![vec![[4.0, 5.0], [6.0, 5.0], [5.0, 6.0]]],
            regions: vec![
                Region {
                    label: "ROOT".into(),
                    outline: square(0.5, 0.5),
                },
                Region {
                    label: "r2".into(),
                    outline: square(8.5, 0.5),
                },
            ],
            robot_diameter: stamp_figures::PR2_BASE_SIDE,
            task: TaskDiagram::from_graph(&tmm_graph::testing::motivating_graph()),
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
        let env = motivating_env();
        let map = map_figure("motivating", &env, &shown).unwrap();
        let svg = map.svg();
        assert!(
            svg.contains("Dij., run 0 (prob 0.07)") && svg.contains("MDP, run 0 (prob 0.60)"),
            "{svg}"
        );
        let hex = |s: SelectorKind| colour(s).to_hex();
        assert!(
            svg.contains(&hex(SelectorKind::Dijkstra)) && svg.contains(&hex(SelectorKind::Mdp))
        );
        let graph = task_graph_figure("motivating", &env, &shown).unwrap();
        assert!(graph.svg().contains(&hex(SelectorKind::Mdp)));
    }

    #[test]
    fn a_run_off_the_task_graph_is_a_figure_error() {
        let mut stray = record(
            "motivating",
            0.5,
            SelectorKind::Mdp,
            0,
            Some((1.0, 0.5)),
            1.0,
        );
        stray.report =
            crate::runner::tests::report(SelectorKind::Mdp, Some((1.0, 0.5)), 1.0, &["ROOT", "r1"]);
        assert!(matches!(
            task_graph_figure("m", &motivating_env(), &[&stray]),
            Err(FigureError::NotAnEdge { .. })
        ));
    }
}
