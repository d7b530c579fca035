//! The map figure, as in the paper's Figs. 2–5: gray levels, obstacles, task regions and the
//! base paths of runs, with a footer holding a dot of the robot's size, a scale bar and the
//! legend.
//!
//! World coordinates have y up; SVG has y down. The map flips y: a point at the top of the
//! world is drawn at the top of the picture.

use crate::canvas::{Anchor, Canvas, Pen, Primitive, fmt_number};
use crate::colour::{Rgb, colour};
use crate::error::FigureError;
use crate::layout::{
    Footer, LABEL_SIZE, MARGIN, ROW_HEIGHT, title_height, title_item, title_width,
};
use crate::scene::{Environment, ShownRun};
use crate::text::text_width;

/// The longer side of the map, in pixels.
const MAP_SIDE: f64 = 640.0;

/// The dashed pen of task regions, on the map and in the legend.
const REGION_PEN: Pen = Pen {
    colour: Rgb::REGION,
    width: 1.8,
    dash: Some([5.0, 3.0]),
};

fn check_points(
    what: impl Fn() -> String,
    points: &[[f64; 2]],
    needed: usize,
) -> Result<(), FigureError> {
    if points.len() < needed {
        return Err(FigureError::TooFewPoints {
            what: what(),
            needed,
            got: points.len(),
        });
    }
    if let Some(index) = points
        .iter()
        .position(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        let [x, y] = points[index];
        return Err(FigureError::NonFinite {
            what: what(),
            index,
            x,
            y,
        });
    }
    Ok(())
}

fn validate(env: &Environment, runs: &[ShownRun]) -> Result<(), FigureError> {
    let b = env.bounds;
    if !b.is_valid() {
        return Err(FigureError::InvalidBounds {
            min_x: b.min[0],
            min_y: b.min[1],
            max_x: b.max[0],
            max_y: b.max[1],
        });
    }
    for (i, polygon) in env.obstacles.iter().enumerate() {
        check_points(|| format!("obstacle {i}"), polygon, 3)?;
    }
    for region in &env.regions {
        check_points(
            || format!("region \"{}\"", region.label),
            &region.outline,
            3,
        )?;
    }
    for run in runs {
        check_points(|| format!("path \"{}\"", run.label), &run.base_path, 1)?;
        for view in &run.top_views {
            let what = || format!("footprint at \"{}\" of \"{}\"", view.vertex, run.label);
            check_points(what, &view.footprint, 3)?;
            for link in &view.links {
                let what = || {
                    format!(
                        "link {} at \"{}\" of \"{}\"",
                        link.link, view.vertex, run.label
                    )
                };
                check_points(what, &link.outline, 2)?;
            }
        }
    }
    if !(env.robot_diameter.is_finite() && env.robot_diameter > 0.0) {
        return Err(FigureError::NotPositive {
            what: "robot diameter",
            value: env.robot_diameter,
        });
    }
    Ok(())
}

/// The world → picture transform of the map.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub(crate) struct Frame {
    pub min: [f64; 2],
    pub max: [f64; 2],
    /// Pixels per metre.
    pub ppm: f64,
    /// The map's top-left corner in the picture.
    pub origin: [f64; 2],
}

impl Frame {
    fn to_px(&self, p: &[f64; 2]) -> [f64; 2] {
        [
            self.origin[0] + (p[0] - self.min[0]) * self.ppm,
            self.origin[1] + (self.max[1] - p[1]) * self.ppm,
        ]
    }

    fn size(&self) -> [f64; 2] {
        [
            (self.max[0] - self.min[0]) * self.ppm,
            (self.max[1] - self.min[1]) * self.ppm,
        ]
    }
}

/// The map figure of `env` with the base paths of `runs`.
pub(crate) fn layout(
    env: &Environment,
    title: &str,
    runs: &[ShownRun],
) -> Result<Canvas, FigureError> {
    layout_framed(env, title, runs).map(|(canvas, _)| canvas)
}

/// The map figure and its world → picture transform, for drawing more over it (the run
/// report's replay).
pub(crate) fn layout_framed(
    env: &Environment,
    title: &str,
    runs: &[ShownRun],
) -> Result<(Canvas, Frame), FigureError> {
    validate(env, runs)?;
    let world = env.bounds.size();
    let frame = Frame {
        min: env.bounds.min,
        max: env.bounds.max,
        ppm: MAP_SIDE / world[0].max(world[1]),
        origin: [MARGIN, MARGIN + title_height(title)],
    };
    let [map_w, map_h] = frame.size();
    let [map_x, map_y] = frame.origin;

    let mut items = Vec::new();
    items.extend(title_item(title));
    items.push(Primitive::Clipped {
        rect: [map_x, map_y, map_w, map_h],
        items: map_items(env, runs, &frame),
    });
    items.push(Primitive::Polygon {
        points: vec![
            [map_x, map_y],
            [map_x + map_w, map_y],
            [map_x + map_w, map_y + map_h],
            [map_x, map_y + map_h],
        ],
        fill: None,
        stroke: Some(Pen::solid(Rgb::BLACK, 1.0)),
    });
    let mut footer = Footer::new(MARGIN, map_y + map_h + 8.0, map_w.max(240.0));
    footer_items(env, runs, &frame, &mut footer, &mut items);
    let canvas = Canvas {
        width: (map_x + map_w + MARGIN)
            .max(footer.widest() + MARGIN)
            .max(title_width(title)),
        height: footer.bottom() + MARGIN,
        title: (!title.is_empty()).then(|| title.to_string()),
        items,
    };
    Ok((canvas, frame))
}

/// Everything drawn inside the map's frame, bottom layer first.
fn map_items(env: &Environment, runs: &[ShownRun], frame: &Frame) -> Vec<Primitive> {
    let mut items = Vec::new();
    if let Some(raster) = &env.raster {
        let extent = raster.extent();
        let top_left = frame.to_px(&[extent.min[0], extent.max[1]]);
        let size = extent.size();
        items.push(Primitive::Image {
            rect: [
                top_left[0],
                top_left[1],
                size[0] * frame.ppm,
                size[1] * frame.ppm,
            ],
            columns: raster.width(),
            rows: raster.height(),
            gray: raster.top_down_gray(),
        });
    }
    for polygon in &env.obstacles {
        items.push(Primitive::Polygon {
            points: polygon.iter().map(|p| frame.to_px(p)).collect(),
            fill: Some(Rgb::BLACK),
            stroke: Some(Pen::solid(Rgb::BLACK, 0.5)),
        });
    }
    for region in &env.regions {
        items.push(Primitive::Polygon {
            points: region.outline.iter().map(|p| frame.to_px(p)).collect(),
            fill: None,
            stroke: Some(REGION_PEN),
        });
    }
    for run in runs {
        let c = colour(run.selector);
        let points: Vec<[f64; 2]> = run.base_path.iter().map(|p| frame.to_px(p)).collect();
        if points.len() > 1 {
            items.push(Primitive::Polyline {
                points: points.clone(),
                pen: Pen::solid(c, 2.5),
            });
        }
        top_view_items(run, frame, &mut items);
        // Start: hollow; end: filled.
        items.push(Primitive::circle(
            points[0],
            3.5,
            Some(Rgb::WHITE),
            Some(Pen::solid(c, 2.0)),
        ));
        items.push(Primitive::circle(
            points[points.len() - 1],
            3.5,
            Some(c),
            None,
        ));
    }
    // Labels last, so no path hides them.
    for region in &env.regions {
        items.push(Primitive::Text {
            at: frame.to_px(&centroid(&region.outline)),
            text: region.label.clone(),
            size: LABEL_SIZE,
            anchor: Anchor::Middle,
            colour: Rgb::REGION,
            halo: true,
        });
    }
    items
}

/// The robot from above at the task vertices of `run`, in its colour: the footprint outlined,
/// the arms' links white with a coloured edge so that they stand out on dark ground.
fn top_view_items(run: &ShownRun, frame: &Frame, items: &mut Vec<Primitive>) {
    let pen = Pen::solid(colour(run.selector), 0.8);
    for view in &run.top_views {
        items.push(Primitive::Polygon {
            points: view.footprint.iter().map(|p| frame.to_px(p)).collect(),
            fill: None,
            stroke: Some(Pen::solid(colour(run.selector), 1.2)),
        });
        for link in &view.links {
            items.push(Primitive::Polygon {
                points: link.outline.iter().map(|p| frame.to_px(p)).collect(),
                fill: Some(Rgb::WHITE),
                stroke: Some(pen),
            });
        }
    }
}

/// Footer: robot dot, scale bar, then the legend, wrapping onto new rows.
fn footer_items(
    env: &Environment,
    runs: &[ShownRun],
    frame: &Frame,
    footer: &mut Footer,
    items: &mut Vec<Primitive>,
) {
    let radius = (env.robot_diameter * frame.ppm / 2.0).max(1.0);
    let robot_label = format!("robot ({} m)", fmt_number(env.robot_diameter));
    let entry_w = 2.0 * radius + 6.0 + text_width(&robot_label, LABEL_SIZE);
    let [x, y] = footer.place(entry_w, 2.0 * radius + 4.0);
    items.push(Primitive::circle(
        [x + radius, y],
        radius,
        Some(Rgb::BLACK),
        None,
    ));
    items.push(Primitive::label(
        [x + 2.0 * radius + 6.0, y],
        &robot_label,
        LABEL_SIZE,
    ));

    let bar_m = nice_length((frame.max[0] - frame.min[0]) / 4.0);
    let bar_px = bar_m * frame.ppm;
    let bar_label = format!("{} m", fmt_number(bar_m));
    let [x, y] = footer.place(
        bar_px + 6.0 + text_width(&bar_label, LABEL_SIZE),
        ROW_HEIGHT,
    );
    items.push(Primitive::Polyline {
        points: vec![
            [x, y - 4.0],
            [x, y + 4.0],
            [x, y],
            [x + bar_px, y],
            [x + bar_px, y - 4.0],
            [x + bar_px, y + 4.0],
        ],
        pen: Pen::solid(Rgb::BLACK, 2.0),
    });
    items.push(Primitive::label(
        [x + bar_px + 6.0, y],
        &bar_label,
        LABEL_SIZE,
    ));

    let mut line_entry = |label: &str, pen: Pen, items: &mut Vec<Primitive>| {
        let [x, y] = footer.place(30.0 + text_width(label, LABEL_SIZE), ROW_HEIGHT);
        items.push(Primitive::Polyline {
            points: vec![[x, y], [x + 24.0, y]],
            pen,
        });
        items.push(Primitive::label([x + 30.0, y], label, LABEL_SIZE));
    };
    for run in runs {
        line_entry(&run.legend(), Pen::solid(colour(run.selector), 2.5), items);
    }
    if !env.regions.is_empty() {
        line_entry("task region", REGION_PEN, items);
    }
    if !env.obstacles.is_empty() {
        let label = "obstacle";
        let [x, y] = footer.place(22.0 + text_width(label, LABEL_SIZE), ROW_HEIGHT);
        items.push(Primitive::Polygon {
            points: vec![
                [x, y - 6.0],
                [x + 14.0, y - 6.0],
                [x + 14.0, y + 6.0],
                [x, y + 6.0],
            ],
            fill: Some(Rgb::BLACK),
            stroke: None,
        });
        items.push(Primitive::label([x + 22.0, y], label, LABEL_SIZE));
    }
}

/// The largest 1, 2 or 5 × 10^k not above `limit` (at least 10^k of the limit's decade).
fn nice_length(limit: f64) -> f64 {
    if !(limit.is_finite() && limit > 0.0) {
        return 1.0;
    }
    let decade = 10f64.powf(limit.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|l| *l <= limit * (1.0 + 1e-9))
        .unwrap_or(decade)
}

/// Area centroid of a simple polygon; the vertex mean when the area vanishes.
pub(crate) fn centroid(points: &[[f64; 2]]) -> [f64; 2] {
    let n = points.len();
    let mut area2 = 0.0;
    let mut c = [0.0, 0.0];
    for i in 0..n {
        let [x0, y0] = points[i];
        let [x1, y1] = points[(i + 1) % n];
        let cross = x0 * y1 - x1 * y0;
        area2 += cross;
        c[0] += (x0 + x1) * cross;
        c[1] += (y0 + y1) * cross;
    }
    if area2.abs() < 1e-12 {
        let k = n as f64;
        return [
            points.iter().map(|p| p[0]).sum::<f64>() / k,
            points.iter().map(|p| p[1]).sum::<f64>() / k,
        ];
    }
    [c[0] / (3.0 * area2), c[1] / (3.0 * area2)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_bar_lengths_are_round() {
        assert_eq!(nice_length(2.5), 2.0);
        assert_eq!(nice_length(0.3), 0.2);
        assert_eq!(nice_length(7.0), 5.0);
        assert_eq!(nice_length(1.0), 1.0);
        assert_eq!(nice_length(f64::NAN), 1.0);
    }

    #[test]
    fn centroid_of_a_square_is_its_centre() {
        let c = centroid(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]);
        assert!((c[0] - 1.0).abs() < 1e-12 && (c[1] - 1.0).abs() < 1e-12);
        assert_eq!(centroid(&[[1.0, 1.0], [1.0, 1.0], [1.0, 1.0]]), [1.0, 1.0]);
    }
}
