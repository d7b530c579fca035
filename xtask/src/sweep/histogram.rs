//! `prob-diff.svg`: a histogram of the per-problem (selector − Dijkstra) mean-prob differences,
//! one colour per selector, bins of 0.1 over [−1, 1].
//!
//! `stamp_figures` lays out maps and task graphs only and keeps its SVG primitives private, so
//! this small chart writes its few rectangles, lines and labels itself (text stays SVG text; no
//! font or raster is involved); its colours are `stamp_figures::colour`'s.

use std::fmt::Write as _;

use stamp_core::SelectorKind;
use stamp_figures::colour;

use super::summary::Summary;

/// Bins over [−1, 1].
const BINS: usize = 20;
const WIDTH: f64 = 640.0;
const HEIGHT: f64 = 380.0;
/// Plot area: left, top, right, bottom edges, in pixels.
const PLOT: [f64; 4] = [56.0, 64.0, 620.0, 320.0];
/// Baseline of the legend row, between the title and the plot.
const LEGEND_Y: f64 = 50.0;
/// Approximate advance of a 12-pixel character, for spacing legend entries.
const CHAR_WIDTH: f64 = 7.8;
/// The tallest bar fills this share of the plot's height, so it stays clear of the frame.
const HEADROOM: f64 = 0.92;

/// The bin of a difference in [−1, 1] (values outside are clamped, 1 goes in the last bin).
fn bin(diff: f64) -> usize {
    let k = ((diff + 1.0) * (BINS as f64 / 2.0)).floor();
    (k.max(0.0) as usize).min(BINS - 1)
}

/// Per selector other than Dijkstra that has a difference on some problem: counts per bin.
fn counts(summary: &Summary) -> Vec<(SelectorKind, [usize; BINS])> {
    let mut out: Vec<(SelectorKind, [usize; BINS])> = Vec::new();
    for o in summary.overall.iter().filter(|o| o.compared > 0) {
        let mut bins = [0; BINS];
        for g in summary.groups.iter().filter(|g| g.selector == o.selector) {
            if let Some(d) = g.diff {
                bins[bin(d.mean)] += 1;
            }
        }
        out.push((o.selector, bins));
    }
    out
}

/// A round tick step (1, 2, 5, 10, 20, …) giving at most 5 ticks above 0 for counts up to `max`.
fn count_step(max: usize) -> usize {
    let mut scale = 1;
    loop {
        for step in [scale, 2 * scale, 5 * scale] {
            if max / step <= 5 {
                return step;
            }
        }
        scale *= 10;
    }
}

fn x_of(value: f64) -> f64 {
    PLOT[0] + (value + 1.0) / 2.0 * (PLOT[2] - PLOT[0])
}

fn axes(svg: &mut String, max_count: usize) {
    let [left, top, right, bottom] = PLOT;
    let _ = writeln!(
        svg,
        "<rect x=\"{left}\" y=\"{top}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#000\"/>",
        right - left,
        bottom - top
    );
    for tick in [-1.0, -0.5, 0.0, 0.5, 1.0] {
        let x = x_of(tick);
        let _ = writeln!(
            svg,
            "<line x1=\"{x}\" y1=\"{bottom}\" x2=\"{x}\" y2=\"{}\" stroke=\"#000\"/>\
             <text x=\"{x}\" y=\"{}\" font-size=\"12\" text-anchor=\"middle\">{tick}</text>",
            bottom + 5.0,
            bottom + 19.0
        );
    }
    let zero = x_of(0.0);
    let _ = writeln!(
        svg,
        "<line x1=\"{zero}\" y1=\"{top}\" x2=\"{zero}\" y2=\"{bottom}\" stroke=\"#888\" stroke-dasharray=\"4 3\"/>"
    );
    let step = count_step(max_count);
    for count in (0..=max_count).step_by(step) {
        let y = bottom - count as f64 / max_count as f64 * HEADROOM * (bottom - top);
        let _ = writeln!(
            svg,
            "<line x1=\"{}\" y1=\"{y:.1}\" x2=\"{left}\" y2=\"{y:.1}\" stroke=\"#000\"/>\
             <text x=\"{}\" y=\"{:.1}\" font-size=\"12\" text-anchor=\"end\">{count}</text>",
            left - 5.0,
            left - 8.0,
            y + 4.0
        );
    }
    let _ = writeln!(
        svg,
        "<text x=\"{}\" y=\"{}\" font-size=\"13\" text-anchor=\"middle\">mean prob − Dijkstra's mean prob, per problem</text>\
         <text x=\"16\" y=\"{}\" font-size=\"13\" text-anchor=\"middle\" transform=\"rotate(-90 16 {})\">problems</text>",
        (left + right) / 2.0,
        bottom + 40.0,
        (top + bottom) / 2.0,
        (top + bottom) / 2.0
    );
}

fn bars(svg: &mut String, counts: &[(SelectorKind, [usize; BINS])], max_count: usize) {
    let [_, top, _, bottom] = PLOT;
    let bin_width = (PLOT[2] - PLOT[0]) / BINS as f64;
    let bar_width = bin_width / counts.len() as f64;
    for (s, (selector, bins)) in counts.iter().enumerate() {
        let colour = colour(*selector).to_hex();
        for (k, &n) in bins.iter().enumerate().filter(|(_, n)| **n > 0) {
            let height = n as f64 / max_count as f64 * HEADROOM * (bottom - top);
            let _ = writeln!(
                svg,
                "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{bar_width:.1}\" height=\"{height:.1}\" fill=\"{colour}\"><title>{selector}: {n}</title></rect>",
                PLOT[0] + k as f64 * bin_width + s as f64 * bar_width,
                bottom - height
            );
        }
    }
}

/// The number of problems every selector was compared on, if it is the same for all.
fn common_count(counts: &[(SelectorKind, [usize; BINS])]) -> Option<usize> {
    let mut totals = counts.iter().map(|(_, bins)| bins.iter().sum::<usize>());
    let first = totals.next()?;
    totals.all(|n| n == first).then_some(first)
}

fn legend(svg: &mut String, counts: &[(SelectorKind, [usize; BINS])]) {
    let mut x = PLOT[0];
    // One count for all goes in the title, keeping the legend to one row.
    let common = common_count(counts);
    for (selector, bins) in counts {
        let problems: usize = bins.iter().sum();
        let label = match common {
            Some(_) => selector.to_string(),
            None => format!("{selector} (n = {problems})"),
        };
        let _ = writeln!(
            svg,
            "<rect x=\"{x}\" y=\"{}\" width=\"12\" height=\"12\" fill=\"{}\"/>\
             <text x=\"{}\" y=\"{LEGEND_Y}\" font-size=\"12\">{label}</text>",
            LEGEND_Y - 10.0,
            colour(*selector).to_hex(),
            x + 17.0,
        );
        x += 17.0 + label.chars().count() as f64 * CHAR_WIDTH + 18.0;
    }
}

/// The whole SVG document; without anything to compare it says so in place of the bars.
pub fn prob_diff_svg(summary: &Summary) -> String {
    let counts = counts(summary);
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"{HEIGHT}\" \
         viewBox=\"0 0 {WIDTH} {HEIGHT}\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n\
         <rect width=\"{WIDTH}\" height=\"{HEIGHT}\" fill=\"#fff\"/>\n\
         <text x=\"{}\" y=\"26\" font-size=\"15\" text-anchor=\"middle\">Per-problem mean prob difference to Dijkstra{}</text>\n",
        WIDTH / 2.0,
        common_count(&counts).map_or(String::new(), |n| format!(" ({n} problems)")),
    );
    let max_count = counts
        .iter()
        .flat_map(|(_, bins)| bins.iter().copied())
        .max()
        .unwrap_or(0);
    if max_count == 0 {
        let _ = writeln!(
            svg,
            "<text x=\"{}\" y=\"{}\" font-size=\"13\" text-anchor=\"middle\">no problem where Dijkstra and another selector both solved a run</text>",
            WIDTH / 2.0,
            HEIGHT / 2.0
        );
    } else {
        axes(&mut svg, max_count);
        bars(&mut svg, &counts, max_count);
        legend(&mut svg, &counts);
    }
    svg.push_str("</svg>\n");
    svg
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::manifest::tests::settings;
    use crate::sweep::rows::tests::row;
    use crate::sweep::summary::summarise;
    use SelectorKind::{Dijkstra, Mdp, MdpLookahead};

    #[test]
    fn bins_cover_minus_one_to_one() {
        assert_eq!(bin(-1.0), 0);
        assert_eq!(bin(-0.96), 0);
        assert_eq!(bin(0.0), 10);
        assert_eq!(bin(0.05), 10);
        assert_eq!(bin(0.95), 19);
        assert_eq!(bin(1.0), 19);
        assert_eq!(bin(-3.0), 0);
    }

    #[test]
    fn tick_steps_are_round() {
        let steps: Vec<usize> = [1, 5, 6, 12, 30, 60, 400].map(count_step).to_vec();
        assert_eq!(steps, [1, 1, 2, 5, 10, 20, 100]);
    }

    #[test]
    fn one_bar_per_selector_and_occupied_bin() {
        let rows = vec![
            row("p", Dijkstra, 0, Some((0.1, 1.0))),
            row("p", Mdp, 0, Some((0.95, 1.0))),
            row("p", MdpLookahead, 0, Some((0.1, 1.0))),
            row("q", Dijkstra, 0, Some((0.5, 1.0))),
            row("q", Mdp, 0, Some((0.5, 1.0))),
            row("q", MdpLookahead, 0, Some((0.5, 1.0))),
        ];
        let summary = summarise(
            &settings(&["p", "q"], &[Dijkstra, Mdp, MdpLookahead], 1),
            &rows,
        );
        let svg = prob_diff_svg(&summary);
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
        // MDP: bins of 0.85 and 0.0; look-ahead: both in the bin of 0.0.
        assert_eq!(svg.matches("<title>mdp: 1</title>").count(), 2, "{svg}");
        assert_eq!(
            svg.matches("<title>mdp-lookahead: 2</title>").count(),
            1,
            "{svg}"
        );
        assert!(svg.contains("difference to Dijkstra (2 problems)"));
    }

    #[test]
    fn nothing_to_compare_is_said_in_words() {
        let rows = vec![row("p", Mdp, 0, Some((0.95, 1.0)))];
        let svg = prob_diff_svg(&summarise(&settings(&["p"], &[Mdp], 1), &rows));
        assert!(svg.contains("no problem where"), "{svg}");
        assert!(!svg.contains("<title>"));
    }
}
