//! A generated problem as plain data, and its text in format 1 (docs/problem-format.md).
//!
//! Coordinates are whole centimetres (see [`super::geometry::cm`]) written with fixed decimals
//! (box centres, halfway between two such corners, with three), so that the text, and with it
//! every clearance checked on it, is exactly what the generator computed.

use std::fmt::Write as _;

use super::arms::{Arms, Side};
use super::geometry::{Footprint, Point, Rect};

/// Thickness of every generated wall (the format's default).
pub const WALL_THICKNESS: f64 = 0.1;

/// A wall between two points; generated walls are axis-aligned.
#[derive(Debug, Clone, PartialEq)]
pub struct Wall {
    /// Name in messages and figures.
    pub name: String,
    /// One end.
    pub from: Point,
    /// The other end.
    pub to: Point,
}

impl Wall {
    /// The wall's footprint: the segment widened by half the thickness on every side.
    #[cfg(test)]
    pub fn footprint(&self) -> Rect {
        let h = WALL_THICKNESS / 2.0;
        Rect {
            min: [
                self.from[0].min(self.to[0]) - h,
                self.from[1].min(self.to[1]) - h,
            ],
            max: [
                self.from[0].max(self.to[0]) + h,
                self.from[1].max(self.to[1]) + h,
            ],
        }
    }
}

/// A piece of furniture standing on the floor.
#[derive(Debug, Clone, PartialEq)]
pub struct Furniture {
    /// Name in messages and figures.
    pub name: String,
    /// Its footprint.
    pub shape: Footprint,
    /// Its height.
    pub height: f64,
}

/// An area of the `areas` map builder.
#[derive(Debug, Clone, PartialEq)]
pub enum MapArea {
    /// A disc.
    Circle {
        /// Centre.
        center: Point,
        /// Radius.
        radius: f64,
        /// Probability of feasibility inside.
        value: f64,
    },
    /// An axis-aligned rectangle.
    Rect {
        /// The rectangle.
        rect: Rect,
        /// Probability of feasibility inside.
        value: f64,
    },
}

/// The probability-of-feasibility map.
#[derive(Debug, Clone, PartialEq)]
pub enum Map {
    /// `builder = "areas"` on a background of 1.
    Areas {
        /// Metres per cell.
        resolution: f64,
        /// Painted in order.
        areas: Vec<MapArea>,
    },
    /// `builder = "distance_to_walls"` over the world's walls and obstacles.
    DistanceToWalls {
        /// Metres per cell.
        resolution: f64,
        /// Cells this close to a wall are 1.
        bright: f64,
        /// Cells this far from every wall are the range minimum.
        dark: f64,
    },
}

/// A task vertex: a base region and both arms' targets.
#[derive(Debug, Clone, PartialEq)]
pub struct Vertex {
    /// Its name.
    pub name: String,
    /// Where the base must end.
    pub region: Rect,
    /// The arm targets.
    pub arms: Arms,
}

/// A whole generated problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    /// `name =`.
    pub name: String,
    /// `description =`.
    pub description: String,
    /// The world is `[0, size[0]] × [0, size[1]]`.
    pub size: [f64; 2],
    /// Walls.
    pub walls: Vec<Wall>,
    /// Furniture.
    pub obstacles: Vec<Furniture>,
    /// The map.
    pub map: Map,
    /// The initial base pose `[x, y, θ]`.
    pub start: [f64; 3],
    /// The initial arm poses.
    pub start_arms: Arms,
    /// The task vertices other than `ROOT`.
    pub vertices: Vec<Vertex>,
    /// The task edges.
    pub edges: Vec<(String, String)>,
    /// The goal vertex.
    pub goal: String,
}

/// A generated problem and the lines that summarise it in the header.
#[derive(Debug, Clone)]
pub struct Generated {
    /// The problem.
    pub spec: Spec,
    /// What it contains, for the header.
    pub summary: Vec<String>,
}

/// Name of the root vertex.
pub const ROOT: &str = "ROOT";

impl Spec {
    /// The four outer walls, each inside the world along one side.
    pub fn outer_walls(size: [f64; 2]) -> Vec<Wall> {
        let [w, h] = size;
        let t = WALL_THICKNESS / 2.0;
        let wall = |name: &str, from: Point, to: Point| Wall {
            name: name.to_string(),
            from,
            to,
        };
        vec![
            wall("south", [0.0, t], [w, t]),
            wall("north", [0.0, h - t], [w, h - t]),
            wall("west", [t, 0.0], [t, h]),
            wall("east", [w - t, 0.0], [w - t, h]),
        ]
    }

    /// Footprints of every wall and obstacle.
    #[cfg(test)]
    pub fn footprints(&self) -> Vec<Footprint> {
        let walls = self.walls.iter().map(|w| Footprint::Rect(w.footprint()));
        walls
            .chain(self.obstacles.iter().map(|o| o.shape))
            .collect()
    }

    /// The problem in format 1, without the header.
    pub fn to_toml(&self) -> String {
        let mut out = String::new();
        self.write_top(&mut out);
        self.write_world(&mut out);
        self.write_map(&mut out);
        self.write_robot(&mut out);
        self.write_task(&mut out);
        out.push_str("\n[parameters]\ndt = 0.5\nmax_time = 60.0\nseed = 1\n");
        out
    }

    fn write_top(&self, out: &mut String) {
        let _ = writeln!(out, "format = 1");
        let _ = writeln!(out, "name = {}", quoted(&self.name));
        let _ = writeln!(out, "description = {}", quoted(&self.description));
    }

    fn write_world(&self, out: &mut String) {
        let [w, h] = self.size;
        let _ = writeln!(out, "\n[world]");
        let _ = writeln!(out, "bounds = {{ x = [0.0, {w:.2}], y = [0.0, {h:.2}] }}");
        out.push_str("walls = [\n");
        for wall in &self.walls {
            let _ = writeln!(
                out,
                "  {{ name = {}, from = {}, to = {} }},",
                quoted(&wall.name),
                point(wall.from),
                point(wall.to)
            );
        }
        out.push_str("]\nobstacles = [\n");
        for o in &self.obstacles {
            let _ = writeln!(out, "  {},", obstacle(o));
        }
        out.push_str("]\n");
    }

    fn write_map(&self, out: &mut String) {
        let [w, h] = self.size;
        let _ = writeln!(out, "\n[uncertainty.map]");
        match &self.map {
            Map::Areas { resolution, areas } => {
                let _ = writeln!(out, "builder = \"areas\"");
                let _ = writeln!(
                    out,
                    "bounds = {{ min = [0.0, 0.0], max = [{w:.2}, {h:.2}] }}"
                );
                let _ = writeln!(out, "resolution = {resolution}\nbackground = 1.0");
                out.push_str("areas = [\n");
                for a in areas {
                    let _ = writeln!(out, "  {},", area(a));
                }
                out.push_str("]\n");
            }
            Map::DistanceToWalls {
                resolution,
                bright,
                dark,
            } => {
                let _ = writeln!(out, "builder = \"distance_to_walls\"");
                let _ = writeln!(
                    out,
                    "bounds = {{ min = [0.0, 0.0], max = [{w:.2}, {h:.2}] }}"
                );
                let _ = writeln!(out, "resolution = {resolution}");
                let _ = writeln!(
                    out,
                    "bright_distance = {bright:.2}\ndark_distance = {dark:.2}"
                );
            }
        }
    }

    fn write_robot(&self, out: &mut String) {
        let [x, y, theta] = self.start;
        let _ = writeln!(
            out,
            "\n[robot]\ninitial = {{ base = [{x:.2}, {y:.2}, {theta:.2}], left_arm = {}, right_arm = {} }}",
            self.start_arms.left.initial_toml(Side::Left),
            self.start_arms.right.initial_toml(Side::Right),
        );
    }

    fn write_task(&self, out: &mut String) {
        let _ = writeln!(out, "\n[task]\nroot = \"{ROOT}\"");
        let _ = writeln!(out, "goals = [{}]", quoted(&self.goal));
        out.push_str("edges = [\n");
        for (from, to) in &self.edges {
            let _ = writeln!(out, "  [{}, {}],", quoted(from), quoted(to));
        }
        out.push_str("]\n");
        for v in &self.vertices {
            let _ = writeln!(out, "\n[[task.vertices]]\nname = {}", quoted(&v.name));
            let _ = writeln!(
                out,
                "base = {{ min = {}, max = {} }}",
                point(v.region.min),
                point(v.region.max)
            );
            let _ = writeln!(out, "left_arm = {}", v.arms.left.target_toml(Side::Left));
            let _ = writeln!(out, "right_arm = {}", v.arms.right.target_toml(Side::Right));
        }
    }
}

/// A TOML basic string; generated names and descriptions hold no quotes or backslashes, but
/// escape them anyway so a future change cannot break the file.
fn quoted(text: &str) -> String {
    format!("\"{}\"", text.replace('\\', "\\\\").replace('"', "\\\""))
}

fn point(p: Point) -> String {
    format!("[{:.2}, {:.2}]", p[0], p[1])
}

fn obstacle(o: &Furniture) -> String {
    let name = quoted(&o.name);
    match o.shape {
        Footprint::Rect(r) => {
            let [sx, sy] = r.size();
            format!(
                "{{ name = {name}, box = [{sx:.2}, {sy:.2}, {:.2}], center = [{:.3}, {:.3}] }}",
                o.height,
                r.center()[0],
                r.center()[1]
            )
        }
        Footprint::Circle { center, radius } => format!(
            "{{ name = {name}, cylinder = {{ radius = {radius:.2}, height = {:.2} }}, center = {} }}",
            o.height,
            point(center)
        ),
    }
}

fn area(a: &MapArea) -> String {
    match a {
        MapArea::Circle {
            center,
            radius,
            value,
        } => format!(
            "{{ shape = \"circle\", center = {}, radius = {radius:.2}, value = {value:.2} }}",
            point(*center)
        ),
        MapArea::Rect { rect, value } => format!(
            "{{ shape = \"rectangle\", min = {}, max = {}, value = {value:.2} }}",
            point(rect.min),
            point(rect.max)
        ),
    }
}
