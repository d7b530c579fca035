//! The HTML run report: one self-contained file that replays a run slice by slice.
//!
//! The map and the task graph are the crate's own figures ([`crate::map`], [`crate::task_graph`])
//! written inline as SVG, drawn without runs; what changes from slice to slice is embedded as
//! one JSON document (the run log, the figures' world → picture transform and edge routes, the
//! solution with its arms seen from above at each task vertex) and drawn over them by a small
//! plain script (`report.js`). A run without a solution also gets its explanation, written into
//! the page as tables ([`crate::report_explain`]). Nothing is fetched: no network, no external
//! file.
//!
//! Only what the replay shows is embedded: a plan's base path (x, y, θ rounded to the
//! millimetre / milliradian), not its full states, and the arms' outlines to the millimetre, so
//! a run of 300 slices stays small.

use serde::Serialize;
use stamp_core::runlog::{EdgeName, SelectorView, SliceOutcome, SliceRecord};
use stamp_core::{Problem, RunReport};

use crate::error::FigureError;
use crate::figure::Figure;
use crate::problem::{PR2_BASE_SIDE, footprint, start_pose};
use crate::report_explain::explanation_html;
use crate::scene::{Environment, TopView};
use crate::top_view::top_views;
use crate::{map, task_graph};

const SCRIPT: &str = include_str!("report.js");
const STYLE: &str = include_str!("report.css");

/// The report of `report`, a run of `problem`, as one HTML document. The run should have kept
/// its log (`RunOverrides::record_slices`); without it the report shows the map, the task
/// graph and the result only.
pub fn run_report(problem: &Problem, report: &RunReport) -> Result<String, FigureError> {
    let env = Environment::from_problem(problem)?;
    let (map_canvas, frame) = map::layout_framed(&env, "", &[])?;
    let (graph_canvas, routes) = task_graph::layout_routed(&env.task, "", &[])?;
    let views = report
        .solution
        .as_ref()
        .map(|s| top_views(problem, s))
        .transpose()?
        .unwrap_or_default();
    let map_svg = Figure::from_canvas(&map_canvas)?;
    let graph_svg = Figure::from_canvas(&graph_canvas)?;
    let data = ReportData {
        title: &problem.name,
        selector: report.selector.name(),
        seed: report.seed,
        frame,
        footprint_side: PR2_BASE_SIDE,
        start: start_pose(problem).map(footprint),
        regions: env
            .regions
            .iter()
            .map(|r| RegionView {
                label: &r.label,
                outline: r.outline.iter().map(|p| round2(*p)).collect(),
            })
            .collect(),
        task_edges: env
            .task
            .edges
            .iter()
            .zip(routes)
            .map(|(&(a, b), route)| TaskEdgeView {
                from: &env.task.names[a],
                to: &env.task.names[b],
                route: route.into_iter().map(round2).collect(),
            })
            .collect(),
        slices: report.slices.iter().map(SliceView::from).collect(),
        solution: report.solution.as_ref().map(|s| SolutionView {
            task_path: s.task_path(),
            plans: s
                .edges
                .iter()
                .map(|e| SolutionPlanView {
                    from: &e.from,
                    to: &e.to,
                    space: e.space.join("+"),
                    probability: e.probability,
                    length: e.length,
                    base_path: e
                        .states
                        .iter()
                        .map(|q| round3([q[0], q[1], q[2]]))
                        .collect(),
                })
                .collect(),
            top_views: views.iter().map(TopViewView::from).collect(),
        }),
        metrics: &report.metrics,
    };
    let json = serde_json::to_string(&data).map_err(|e| FigureError::Report(e.to_string()))?;
    let explanation = report.explanation().map(|e| explanation_html(&e));
    Ok(page(
        &problem.name,
        [map_svg.svg(), graph_svg.svg()],
        &script_safe(&json),
        explanation.as_deref().unwrap_or_default(),
    ))
}

/// The page around the two figures (map, task graph), the data and, for a run without a
/// solution, the explanation's HTML.
fn page(title: &str, [map_svg, graph_svg]: [&str; 2], json: &str, explanation: &str) -> String {
    let title = html_escape(title);
    // The SVGs are written by this crate (escaped text, no script), so they go in as they are,
    // without their XML declaration if any.
    let strip = |svg: &str| {
        svg.trim_start_matches(|c| c != '<')
            .replacen("<svg ", "<svg class=\"figure\" ", 1)
    };
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>Run report: {title}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n\
         <h1>Run report: {title}</h1>\n<p id=\"summary\"></p>\n\
         <p id=\"path-line\">probability 0 <span class=\"scale\"></span> 1 &#xB7; \
         path: <span id=\"proposal-path\"></span></p>\n\
         <div id=\"controls\">\
         <button id=\"first\" title=\"first slice\">first</button>\
         <button id=\"prev\" title=\"previous slice\">&#x25C0;</button>\
         <input id=\"slider\" type=\"range\" min=\"0\" max=\"0\" value=\"0\">\
         <button id=\"next\" title=\"next slice\">&#x25B6;</button>\
         <button id=\"last\" title=\"final solution\">final</button>\
         <span id=\"counter\"></span></div>\n\
         <div id=\"panes\">\n<div id=\"map\">{}</div>\n<div id=\"graph\">{}</div>\n</div>\n\
         <div id=\"details\">\n<div id=\"slice\"></div>\n<div id=\"times\"></div>\n\
         <div id=\"selector\"></div>\n</div>\n{explanation}\
         <script id=\"run-data\" type=\"application/json\">{json}</script>\n\
         <script>\n{SCRIPT}</script>\n</body>\n</html>\n",
        strip(map_svg),
        strip(graph_svg),
    )
}

/// JSON made safe inside a `<script>` element: no `</` can close it early.
fn script_safe(json: &str) -> String {
    json.replace("</", "<\\/")
}

pub(crate) fn html_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Picture coordinates to 0.01 px.
fn round2([x, y]: [f64; 2]) -> [f64; 2] {
    [(x * 100.0).round() / 100.0, (y * 100.0).round() / 100.0]
}

/// A base pose to the millimetre and milliradian.
fn round3(p: [f64; 3]) -> [f64; 3] {
    p.map(|v| (v * 1000.0).round() / 1000.0)
}

/// A ground point to the millimetre.
fn millimetre(p: [f64; 2]) -> [f64; 2] {
    p.map(|v| (v * 1000.0).round() / 1000.0)
}

#[derive(Serialize)]
struct ReportData<'a> {
    title: &'a str,
    selector: &'a str,
    seed: u64,
    frame: map::Frame,
    footprint_side: f64,
    start: Option<crate::scene::Polygon>,
    regions: Vec<RegionView<'a>>,
    task_edges: Vec<TaskEdgeView<'a>>,
    slices: Vec<SliceView<'a>>,
    solution: Option<SolutionView<'a>>,
    metrics: &'a stamp_core::Metrics,
}

#[derive(Serialize)]
struct RegionView<'a> {
    label: &'a str,
    outline: Vec<[f64; 2]>,
}

#[derive(Serialize)]
struct TaskEdgeView<'a> {
    from: &'a str,
    to: &'a str,
    route: Vec<[f64; 2]>,
}

#[derive(Serialize)]
struct SolutionView<'a> {
    task_path: Vec<&'a str>,
    plans: Vec<SolutionPlanView<'a>>,
    top_views: Vec<TopViewView<'a>>,
}

/// The arms seen from above at a task vertex (its footprint is the plan's end pose, which the
/// script draws already).
#[derive(Serialize)]
struct TopViewView<'a> {
    vertex: &'a str,
    links: Vec<Vec<[f64; 2]>>,
}

impl<'a> From<&'a TopView> for TopViewView<'a> {
    fn from(view: &'a TopView) -> Self {
        TopViewView {
            vertex: &view.vertex,
            links: view
                .links
                .iter()
                .map(|l| l.outline.iter().copied().map(millimetre).collect())
                .collect(),
        }
    }
}

#[derive(Serialize)]
struct SolutionPlanView<'a> {
    from: &'a str,
    to: &'a str,
    space: String,
    probability: f64,
    length: f64,
    base_path: Vec<[f64; 3]>,
}

/// One slice as the replay shows it (a plan's full states left out).
#[derive(Serialize)]
struct SliceView<'a> {
    slice: u64,
    selection: u64,
    proposal: &'a [EdgeName],
    edge: &'a EdgeName,
    retry: bool,
    outcome: OutcomeView<'a>,
    spent: f64,
    edge_time: f64,
    edge_attempts: u64,
    run_time: f64,
    selector: Option<&'a SelectorView>,
}

#[derive(Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum OutcomeView<'a> {
    Plan {
        probability: f64,
        length: f64,
        base_path: Vec<[f64; 3]>,
    },
    NoPlan {
        reason: &'static str,
    },
    Infeasible {
        group: &'a str,
        reason: &'a str,
    },
}

impl<'a> From<&'a SliceRecord> for SliceView<'a> {
    fn from(r: &'a SliceRecord) -> Self {
        let outcome = match &r.outcome {
            SliceOutcome::Plan {
                probability,
                length,
                base_path,
                ..
            } => OutcomeView::Plan {
                probability: *probability,
                length: *length,
                base_path: base_path.iter().map(|p| round3(*p)).collect(),
            },
            SliceOutcome::NoPlan { reason } => OutcomeView::NoPlan {
                reason: reason.phrase(),
            },
            SliceOutcome::Infeasible { group, reason } => OutcomeView::Infeasible { group, reason },
        };
        SliceView {
            slice: r.slice,
            selection: r.selection,
            proposal: &r.proposal,
            edge: &r.edge,
            retry: r.retry,
            outcome,
            spent: r.spent,
            edge_time: r.edge_time,
            edge_attempts: r.edge_attempts,
            run_time: r.run_time,
            selector: r.selector.as_ref(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stamp_core::RunOverrides;

    fn motivating_report() -> (Problem, RunReport) {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/motivating/problem.toml");
        let problem = Problem::load(&path).unwrap();
        let overrides = RunOverrides {
            seed: Some(1),
            iterations: Some(300),
            record_slices: true,
            ..RunOverrides::default()
        };
        let report = stamp_core::solve(&problem, &overrides).unwrap();
        (problem, report)
    }

    #[test]
    fn the_report_embeds_both_figures_the_slices_and_the_solution() {
        let (problem, report) = motivating_report();
        let html = run_report(&problem, &report).unwrap();
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(
            !html.contains("id=\"explanation\""),
            "a solved run needs none"
        );
        assert_eq!(html.matches("<svg class=\"figure\"").count(), 2);
        let start = html.find("application/json\">").unwrap() + "application/json\">".len();
        let end = start + html[start..].find("</script>").unwrap();
        let data: serde_json::Value = serde_json::from_str(&html[start..end]).unwrap();
        assert_eq!(
            data["slices"].as_array().unwrap().len(),
            report.slices.len()
        );
        assert!(!report.slices.is_empty());
        let plans = report.solution.as_ref().unwrap().edges.len();
        assert_eq!(data["solution"]["plans"].as_array().unwrap().len(), plans);
        // The arms from above at the root and at each plan's end.
        let views = data["solution"]["top_views"].as_array().unwrap();
        assert_eq!(views.len(), plans + 1);
        assert_eq!(views[0]["vertex"], "ROOT");
        assert!(
            views
                .iter()
                .all(|v| !v["links"].as_array().unwrap().is_empty())
        );
        // The root has no task region; the start footprint stands for it.
        assert!(
            data["regions"]
                .as_array()
                .unwrap()
                .iter()
                .all(|r| r["label"] != "ROOT")
        );
        assert_eq!(data["start"].as_array().unwrap().len(), 4);
        // Every task edge has its route on the task graph.
        let edges = data["task_edges"].as_array().unwrap();
        assert_eq!(edges.len(), problem.task.edges().len());
        assert!(
            edges
                .iter()
                .all(|e| e["route"].as_array().unwrap().len() >= 2)
        );
    }

    #[test]
    fn script_text_cannot_close_its_element() {
        assert_eq!(script_safe(r#"{"a":"</script>"}"#), r#"{"a":"<\/script>"}"#);
        assert_eq!(html_escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
        assert_eq!(round2([1.004, -2.006]), [1.0, -2.01]);
    }
}
