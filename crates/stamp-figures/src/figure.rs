//! A drawn figure: its SVG, written once, and the PNG rasterised from that SVG.

use crate::canvas::Canvas;
use crate::error::FigureError;
use crate::raster::svg_to_png;
use crate::scene::{Environment, ShownRun};
use crate::{map, task_graph};

/// Pixels per SVG unit of the PNG copies of figures, so every PNG of the workspace has one
/// resolution.
pub const PNG_SCALE: f64 = 1.5;

/// A finished figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    svg: String,
    size: [f64; 2],
}

impl Figure {
    pub(crate) fn from_canvas(canvas: &Canvas) -> Result<Self, FigureError> {
        Ok(Figure {
            svg: canvas.to_svg()?,
            size: [canvas.width, canvas.height],
        })
    }

    /// The standalone SVG document (the map raster embedded as a PNG data URI).
    pub fn svg(&self) -> &str {
        &self.svg
    }

    /// Width and height in SVG user units (pixels at scale 1).
    pub fn size(&self) -> [f64; 2] {
        self.size
    }

    /// The SVG rasterised at `scale` pixels per SVG unit: an RGBA PNG of
    /// ⌈width·scale⌉ × ⌈height·scale⌉ pixels.
    pub fn to_png(&self, scale: f64) -> Result<Vec<u8>, FigureError> {
        svg_to_png(&self.svg, scale)
    }
}

/// The map of `env` titled `title` (empty: no title) with the base paths of `runs` in their
/// selectors' colours.
pub fn map_figure(
    env: &Environment,
    title: &str,
    runs: &[ShownRun],
) -> Result<Figure, FigureError> {
    Figure::from_canvas(&map::layout(env, title, runs)?)
}

/// The task graph of `env` titled `title` with the task paths of `runs` highlighted.
pub fn task_graph_figure(
    env: &Environment,
    title: &str,
    runs: &[ShownRun],
) -> Result<Figure, FigureError> {
    Figure::from_canvas(&task_graph::layout(&env.task, title, runs)?)
}
