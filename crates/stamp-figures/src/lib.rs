//! Figures of STAMP problems and runs: the environment map of the paper's Figs. 2–5 (gray
//! levels, obstacles, task regions, base paths, a scale bar and a dot of the robot's size) and
//! a layered drawing of the task graph with the runs' task paths highlighted.
//!
//! One scene model ([`Environment`] and [`ShownRun`]) feeds both figures; each is laid out
//! once as primitives and written once as SVG ([`Figure::svg`]); the PNG is that SVG
//! rasterised by `resvg` ([`Figure::to_png`]) with one embedded font (DejaVu Sans, licence in
//! `fonts/`), so no system font is needed and the two formats cannot disagree. [`colour`] is
//! the one table of selector colours.
//!
//! [`top_views`] poses the robot (forward kinematics of `pr2-model`) at the task vertices a
//! solution passes, for the map figure and the run report to draw from above.
//!
//! This crate reads problems and run reports of `stamp-core` but knows no planner, selector
//! logic or MDP; it never checks a task graph (the [`TaskDiagram`] comes from a validated
//! one), only that the runs it is given fit the graph.

mod canvas;
mod colour;
mod error;
mod figure;
mod layout;
mod map;
mod problem;
mod raster;
mod report;
mod report_explain;
mod scene;
mod task_graph;
mod text;
mod top_view;

pub use colour::{Rgb, colour};
pub use error::{FigureError, MAX_PNG_SIDE};
pub use figure::{Figure, PNG_SCALE, map_figure, task_graph_figure};
pub use problem::{PR2_BASE_SIDE, footprint, start_pose};
pub use report::run_report;
pub use scene::{
    Environment, GrayRaster, LinkOutline, Polygon, Region, ShownRun, TaskDiagram, TopView,
};
pub use text::FONT_FAMILY;
pub use top_view::top_views;
pub use uncertainty::Bounds2;

#[cfg(test)]
mod tests;
