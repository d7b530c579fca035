//! The explanation of a run without a solution as HTML tables, written into the report page
//! itself rather than drawn by its script: it is static (the same at every slice), reads with
//! scripts off, and is plain text to search. The script shows it in the final view only.
//!
//! Every number comes from [`Explanation`]'s fields as they are; nothing is recomputed here.

use std::fmt::Write;

use stamp_core::Explanation;
use stamp_core::explain::TaskEdgeActivity;

use crate::report::html_escape;

/// The `<div id="explanation">` of the final view: a headline, the most promising route and
/// the other task edges that consumed slices, one table row per option tried.
pub(crate) fn explanation_html(explanation: &Explanation) -> String {
    let mut html = String::from("<div id=\"explanation\">\n<h2>Why no solution</h2>\n");
    let _ = writeln!(
        html,
        "<p class=\"stop\">{} ({} slices, {:.3} s of {:.3} s)</p>",
        html_escape(explanation.stop.phrase()),
        explanation.slices,
        explanation.time_spent,
        explanation.max_time
    );
    if explanation.route.is_empty() {
        html.push_str("<p>no task path was proposed</p>\n");
    } else {
        let mut names = vec![explanation.route[0].activity.from.as_str()];
        names.extend(explanation.route.iter().map(|e| e.activity.to.as_str()));
        let _ = writeln!(
            html,
            "<h3>Most promising route: {} (plans reach {})</h3>",
            html_escape(&names.join(" \u{2192} ")),
            html_escape(explanation.reached_vertex().unwrap_or_default())
        );
        let edges = explanation.route.iter().map(|e| (&e.activity, e.planned));
        html.push_str(&edge_table("route", edges));
    }
    if !explanation.elsewhere.is_empty() {
        html.push_str("<h3>Elsewhere</h3>\n");
        let edges = explanation.elsewhere.iter().map(|a| (a, false));
        html.push_str(&edge_table("elsewhere", edges));
    }
    html.push_str("</div>\n");
    html
}

const HEAD: [&str; 10] = [
    "task edge",
    "edge slices",
    "edge time (s)",
    "option",
    "slices",
    "time (s)",
    "plans",
    "starts",
    "no valid goal sample / rejected",
    "infeasible",
];

/// One table of task edges (with whether the chain of plans crosses each), a row per option.
fn edge_table<'a>(
    class: &str,
    edges: impl Iterator<Item = (&'a TaskEdgeActivity, bool)>,
) -> String {
    let mut html = format!("<table class=\"{class}\">\n<tr>");
    for h in HEAD {
        let _ = write!(html, "<th>{h}</th>");
    }
    html.push_str("</tr>\n");
    for (edge, planned) in edges {
        // The task edge's cells span its option rows (one row when no option was tried).
        let span = edge.options.len().max(1);
        let planned = if planned { " (planned)" } else { "" };
        let _ = write!(
            html,
            "<tr><td rowspan=\"{span}\">{} \u{2192} {}{planned}</td>\
             <td rowspan=\"{span}\">{}</td><td rowspan=\"{span}\">{:.3}</td>",
            html_escape(&edge.from),
            html_escape(&edge.to),
            edge.slices,
            edge.time
        );
        if edge.options.is_empty() {
            html.push_str("<td colspan=\"7\">no option tried</td></tr>\n");
        }
        for (i, o) in edge.options.iter().enumerate() {
            if i > 0 {
                html.push_str("<tr>");
            }
            let _ = writeln!(
                html,
                "<td>{}</td><td>{}</td><td>{:.3}</td><td>{}</td><td>{}</td><td>{} / {}</td>\
                 <td>{}</td></tr>",
                html_escape(&o.option),
                o.slices,
                o.time,
                o.plans,
                o.starts,
                o.goal_sampling_failures,
                o.rejected_plans,
                html_escape(&o.infeasible.join("; "))
            );
        }
    }
    html.push_str("</table>\n");
    html
}

#[cfg(test)]
mod tests {
    use super::*;
    use stamp_core::explain::{OptionActivity, RouteEdge};
    use stamp_core::{Problem, RunOverrides, StopReason};

    fn option(name: &str, slices: u64, infeasible: &[&str]) -> OptionActivity {
        OptionActivity {
            option: name.into(),
            slices,
            time: slices as f64 * 0.5,
            plans: 0,
            starts: 1,
            goal_sampling_failures: 2,
            rejected_plans: 1,
            infeasible: infeasible.iter().map(|s| s.to_string()).collect(),
        }
    }

    #[test]
    fn every_task_edge_and_option_gets_its_numbers_and_reasons() {
        let edge = |from: &str, to: &str, options: Vec<OptionActivity>| TaskEdgeActivity {
            from: from.into(),
            to: to.into(),
            slices: options.iter().map(|o| o.slices).sum(),
            time: options.iter().map(|o| o.time).sum(),
            options,
        };
        let explanation = Explanation {
            stop: StopReason::MaxTime,
            slices: 7,
            time_spent: 3.5,
            max_time: 5.0,
            route: vec![
                RouteEdge {
                    planned: true,
                    activity: edge("ROOT", "w0", vec![option("base", 1, &[])]),
                },
                RouteEdge {
                    planned: false,
                    activity: edge(
                        "w0",
                        "G",
                        vec![
                            option("base+left_arm", 4, &[]),
                            option("left_arm", 0, &["base target <unreachable>"]),
                        ],
                    ),
                },
            ],
            elsewhere: vec![
                edge("ROOT", "x", vec![]),
                edge("x", "G", vec![option("base", 2, &[])]),
            ],
        };
        let html = explanation_html(&explanation);
        assert!(
            html.contains("MaxT spent (7 slices, 3.500 s of 5.000 s)"),
            "{html}"
        );
        assert!(
            html.contains("ROOT \u{2192} w0 \u{2192} G (plans reach w0)"),
            "{html}"
        );
        assert!(
            html.contains("<td rowspan=\"1\">ROOT \u{2192} w0 (planned)</td>"),
            "{html}"
        );
        // w0 → G spans its two options; its total is the options' sum.
        assert!(html.contains("<td rowspan=\"2\">w0 \u{2192} G</td><td rowspan=\"2\">4</td>"));
        assert!(html.contains(
            "<td>base+left_arm</td><td>4</td><td>2.000</td><td>0</td><td>1</td><td>2 / 1</td>"
        ));
        // Reasons are escaped text.
        assert!(
            html.contains("<td>base target &lt;unreachable&gt;</td>"),
            "{html}"
        );
        assert!(html.contains("<td colspan=\"7\">no option tried</td>"));
        assert_eq!(html.matches("<table").count(), 2);
    }

    #[test]
    fn a_failed_run_shows_its_explanation_in_the_page() {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/tests/walled-off.toml");
        let problem = Problem::load(&path).unwrap();
        let overrides = RunOverrides {
            iterations: Some(300),
            record_slices: true,
            ..RunOverrides::default()
        };
        let report = stamp_core::solve(&problem, &overrides).unwrap();
        let explanation = report.explanation().expect("the pen is walled off");
        let html = crate::run_report(&problem, &report).unwrap();
        let start = html
            .find("<div id=\"explanation\">")
            .expect("the explanation is shown");
        let shown = &html[start..start + html[start..].find("</div>").unwrap()];
        assert!(
            shown.contains("Most promising route: ROOT \u{2192} pen"),
            "{shown}"
        );
        for edge in &explanation.route {
            for o in &edge.activity.options {
                let row = format!("<td>{}</td><td>{}</td>", o.option, o.slices);
                assert!(shown.contains(&row), "{row} in {shown}");
            }
        }
    }
}
