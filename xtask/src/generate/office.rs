//! The `office` family: a row of rooms along the north side of an open hall, furnished, with
//! three task routes from the start in the west of the hall to the goal in the east.
//!
//! ```text
//!  +---------+---------+---------+
//!  | room1  ]|[ room2 ]|[ room3  |   doors 0.8–1.2 m: front doors onto the hall and
//!  +--[ ]----+---------+----[ ]--+   room-to-room doors in the partitions
//!  |  hall1                hall3 |
//!  | ROOT        mid           G |   mid: the dark middle of the hall
//!  |    south1        south2     |   south1, south2: the bright strip along the south wall
//!  +-----------------------------+
//! ```
//!
//! Routes: `ROOT → mid → G` (short, dark), `ROOT → south1 → south2 → G` (longer, bright) and
//! `ROOT → hall1 → room1-in → room1-work → room1-out → room2-in → … → hallK → G` (longest,
//! through every room; with `roomN-ready` and `roomN-stow` beside a work vertex where the arms
//! are tucked for a narrow door). Solvability rests on three rules, on the numbers as written
//! (the tests check them): every base region keeps [`Arms::clearance`] from every wall and
//! obstacle; the segment
//! between the centres of the two ends of every task edge keeps [`LANE_CLEARANCE`] from every
//! obstacle and stays inside one convex room or the hall except where it crosses a door
//! square to the wall through the door's middle; and both ends of a door-crossing edge hold
//! the same arm poses, which fit the door ([`Arms::fits_door`]), so that crossing it needs the
//! base alone.

use std::f64::consts::PI;

use super::arms::{Arms, TRAVEL, TRAVEL_CLEARANCE, WORK};
use super::geometry::{Footprint, Point, Rect, cm};
use super::rng::Draw;
use super::spec::{Furniture, Generated, Map, MapArea, ROOT, Spec, Vertex, Wall};

/// Narrowest and widest door.
pub const DOOR_WIDTH: [f64; 2] = [0.8, 1.2];
/// Rooms per office when `--rooms` is not given: drawn from this range.
pub const DEFAULT_ROOMS: [u32; 2] = [2, 4];
/// Most rooms `--rooms` accepts.
pub const MAX_ROOMS: u32 = 8;
/// Distance from the centre line of a wall to the centre of the vertex on either side of a
/// door in it: half a wall, the travel clearance and the largest half region.
const DOOR_OFFSET: f64 = 0.05 + TRAVEL_CLEARANCE + HALF_REGION[1];
/// Half-sizes of base regions.
const HALF_REGION: [f64; 2] = [0.25, 0.4];
/// Distance the centre line of every task edge keeps from every obstacle: a robot with a raised
/// arm (0.87 m from its centre) can drive along it.
pub const LANE_CLEARANCE: f64 = 0.9;
/// How often a piece of furniture is re-drawn before it is left out.
const PLACEMENT_TRIES: usize = 30;
/// Gap between furniture and the wall it stands against.
const WALL_GAP: f64 = 0.02;

/// Options of the office family.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OfficeOptions {
    /// Rooms along the north side; drawn from [`DEFAULT_ROOMS`] if `None`.
    pub rooms: Option<u32>,
}

/// One room: its extent along x and its front door.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Room {
    /// West partition (or outer wall) centre line.
    pub x0: f64,
    /// East partition (or outer wall) centre line.
    pub x1: f64,
    /// Centre of the front door along x.
    pub door_x: f64,
    /// Width of the front door.
    pub door_width: f64,
}

/// A door in the partition east of a room.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Partition {
    /// Centre of the door along y.
    pub door_y: f64,
    /// Width of the door.
    pub door_width: f64,
}

/// The drawn floor plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Width and depth of the building.
    pub size: [f64; 2],
    /// Centre line of the front wall of the rooms (the hall is below it).
    pub front_y: f64,
    /// The rooms, west to east.
    pub rooms: Vec<Room>,
    /// `partitions[i]` is between `rooms[i]` and `rooms[i + 1]`.
    pub partitions: Vec<Partition>,
}

/// Draws one office problem named `name`.
pub fn generate(draw: &mut Draw, options: OfficeOptions, name: &str) -> Generated {
    build(draw, options, name).1
}

/// [`generate`], also returning the floor plan.
fn build(draw: &mut Draw, options: OfficeOptions, name: &str) -> (Layout, Generated) {
    let rooms = options
        .rooms
        .unwrap_or_else(|| draw.int(DEFAULT_ROOMS[0], DEFAULT_ROOMS[1]));
    let layout = draw_layout(draw, rooms);
    let plan = draw_task(draw, &layout);
    let distance_map = draw.chance(0.5);
    let obstacles = furnish(draw, &layout, &plan, !distance_map);
    let map = if distance_map {
        Map::DistanceToWalls {
            resolution: 0.1,
            bright: draw.cm(1.5, 2.0),
            dark: draw.cm(3.0, 3.4),
        }
    } else {
        areas_map(draw, &layout, &plan)
    };
    let spec = Spec {
        name: name.to_string(),
        description: format!(
            "office with {rooms} rooms: cross the dark hall via mid, or go round by the south \
             wall or through the rooms"
        ),
        size: layout.size,
        walls: walls(&layout),
        obstacles,
        map,
        start: plan.start,
        start_arms: plan.start_arms,
        vertices: plan.vertices,
        edges: plan.edges,
        goal: "G".into(),
    };
    let summary = summarise(&layout, &spec, &plan.routes);
    (layout, Generated { spec, summary })
}

/// Draws rooms 5–6 m wide and deep and a hall 7.5–9 m deep, so that the middle of the hall is
/// over 3.75 m from every wall (dark in a distance map) and each room has space for a desk
/// behind its work vertex.
pub fn draw_layout(draw: &mut Draw, rooms: u32) -> Layout {
    let hall = draw.cm(7.5, 9.0);
    let depth = draw.cm(5.0, 6.0);
    let mut x = 0.0;
    let mut list = Vec::new();
    for _ in 0..rooms {
        let width = draw.cm(4.5, 6.0);
        let door_width = draw.cm(DOOR_WIDTH[0], DOOR_WIDTH[1]);
        // The extra half wall: an outer wall's centre line is 0.05 m inside the world.
        let door_x = draw.cm(x + DOOR_OFFSET + 0.05, x + width - DOOR_OFFSET - 0.05);
        list.push(Room {
            x0: x,
            x1: cm(x + width),
            door_x,
            door_width,
        });
        x = cm(x + width);
    }
    let size = [x, cm(hall + depth)];
    let partitions = (1..rooms)
        .map(|_| Partition {
            door_y: draw.cm(hall + DOOR_OFFSET, size[1] - DOOR_OFFSET - 0.05),
            door_width: draw.cm(DOOR_WIDTH[0], DOOR_WIDTH[1]),
        })
        .collect();
    Layout {
        size,
        front_y: hall,
        rooms: list,
        partitions,
    }
}

/// The outer walls, the front wall with a door per room and the partitions with a door each.
fn walls(layout: &Layout) -> Vec<Wall> {
    let mut walls = Spec::outer_walls(layout.size);
    let y = layout.front_y;
    let mut x = 0.0;
    for (i, room) in layout.rooms.iter().enumerate() {
        let half = room.door_width / 2.0;
        walls.push(wall(
            format!("front{}", i + 1),
            [x, y],
            [cm(room.door_x - half), y],
        ));
        x = cm(room.door_x + half);
    }
    walls.push(wall("front-end".into(), [x, y], [layout.size[0], y]));
    for (i, (room, p)) in layout.rooms.iter().zip(&layout.partitions).enumerate() {
        let half = p.door_width / 2.0;
        let (bottom, top) = (cm(p.door_y - half), cm(p.door_y + half));
        let x = room.x1;
        walls.push(wall(format!("partition{}a", i + 1), [x, y], [x, bottom]));
        walls.push(wall(
            format!("partition{}b", i + 1),
            [x, top],
            [x, layout.size[1]],
        ));
    }
    walls
}

fn wall(name: String, from: Point, to: Point) -> Wall {
    Wall { name, from, to }
}

/// The task: vertices, edges, the start, and the routes (as vertex lists) for the summary.
#[derive(Debug, Clone)]
pub struct TaskPlan {
    /// Initial base pose.
    pub start: [f64; 3],
    /// Initial arms.
    pub start_arms: Arms,
    /// Vertices other than ROOT.
    pub vertices: Vec<Vertex>,
    /// Task edges.
    pub edges: Vec<(String, String)>,
    /// Named routes from ROOT to G.
    pub routes: Vec<(&'static str, Vec<String>)>,
}

impl TaskPlan {
    /// The centre of a vertex's region (the start point for ROOT).
    pub fn center(&self, name: &str) -> Point {
        if name == ROOT {
            return [self.start[0], self.start[1]];
        }
        self.vertices
            .iter()
            .find(|v| v.name == name)
            .map(|v| v.region.center())
            .unwrap_or_else(|| panic!("edge names an unknown vertex {name}"))
    }
}

/// Builds the three routes. Vertices beside a door hold poses that fit it; the others work.
fn draw_task(draw: &mut Draw, layout: &Layout) -> TaskPlan {
    let [w, _] = layout.size;
    let hall = layout.front_y;
    // Start and goal near the middle line of the hall, so that the way via `mid` is the
    // shortest and the way by the south wall a detour.
    let start = [
        draw.cm(1.3, 2.0),
        draw.cm(hall / 2.0 - 1.0, hall / 2.0 + 1.0),
        draw.cm(-PI, PI),
    ];
    let mut vertices = Vec::new();
    // Ranges keep each region (half-size at most 0.4 m) the reach clearance from the walls.
    let places = [
        (
            "mid",
            [w / 2.0 - 0.5, w / 2.0 + 0.5],
            [hall / 2.0 - 0.5, hall / 2.0 + 0.5],
        ),
        ("south1", [w / 3.0 - 0.5, w / 3.0 + 0.5], [1.55, 1.55]),
        (
            "south2",
            [2.0 * w / 3.0 - 0.5, 2.0 * w / 3.0 + 0.5],
            [1.55, 1.55],
        ),
        (
            "G",
            [w - 2.2, w - 1.6],
            [hall / 2.0 - 1.0, hall / 2.0 + 1.0],
        ),
    ];
    for (name, xs, ys) in places {
        let center = [draw.cm(xs[0], xs[1]), draw.cm(ys[0], ys[1])];
        let arms = draw.pick(&WORK);
        vertices.push(region(draw, name, center, arms));
    }
    let room_route = room_vertices(draw, layout, &mut vertices);
    let mut routes = vec![
        ("short, across the dark hall", names(&[ROOT, "mid", "G"])),
        ("south wall", names(&[ROOT, "south1", "south2", "G"])),
        ("through the rooms", room_route),
    ];
    if draw.chance(0.5) {
        routes.push(("direct", names(&[ROOT, "G"])));
    }
    let edges = routes
        .iter()
        .flat_map(|(_, r)| r.windows(2).map(|p| (p[0].clone(), p[1].clone())))
        .collect();
    TaskPlan {
        start,
        start_arms: draw.pick(&TRAVEL).0,
        vertices,
        edges,
        routes,
    }
}

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// A region of random half-sizes around `center`.
fn region(draw: &mut Draw, name: &str, center: Point, arms: Arms) -> Vertex {
    let half = [
        draw.cm(HALF_REGION[0], HALF_REGION[1]),
        draw.cm(HALF_REGION[0], HALF_REGION[1]),
    ];
    Vertex {
        name: name.to_string(),
        region: Rect::around(center, half),
        arms,
    }
}

/// The widest poses that fit a door of `width`: both arms tucked only where nothing else
/// fits, since moving into or out of the interleaved tuck takes RRT-Connect many slices.
fn door_arms(width: f64) -> Arms {
    let fitting = TRAVEL.iter().rev().find(|(a, _)| a.fits_door(width));
    fitting.map_or(TRAVEL[0].0, |(a, _)| *a)
}

/// The vertices of a route being built, and the route's names.
struct Route<'a> {
    vertices: &'a mut Vec<Vertex>,
    names: Vec<String>,
}

impl Route<'_> {
    /// Adds a vertex beside a door, holding `arms` (poses that fit through it).
    fn door(&mut self, draw: &mut Draw, name: String, center: Point, arms: Arms) {
        let vertex = region(draw, &name, center, arms);
        self.push(vertex);
    }

    fn push(&mut self, vertex: Vertex) {
        self.names.push(vertex.name.clone());
        self.vertices.push(vertex);
    }
}

/// Whether both arms are tucked: moving into or out of that interleaved pose while the base
/// moves takes RRT-Connect tens of slices, in place only a few.
fn is_tucked(arms: Arms) -> bool {
    arms == TRAVEL[0].0
}

/// The rooms route: in through the first room's front door, room to room through the
/// partitions, out through the last room's front door. Returns the route's vertex names.
///
/// Both vertices beside a door hold the same poses, the widest that fit through it, so that
/// the edge through the door needs the base alone: a plan in 3 dimensions through the narrow
/// passage rather than one in 17 that also moves the arms on the way. Where those poses are
/// both arms tucked, the robot changes them standing at the work vertex (`roomN-ready` before
/// it, `roomN-stow` after it, both with the work vertex's region), so that no edge moves the
/// base and the arms into or out of the tuck together.
fn room_vertices(draw: &mut Draw, layout: &Layout, vertices: &mut Vec<Vertex>) -> Vec<String> {
    let k = layout.rooms.len();
    let (first, last) = (layout.rooms[0], layout.rooms[k - 1]);
    let (below, above) = (layout.front_y - DOOR_OFFSET, layout.front_y + DOOR_OFFSET);
    let mut route = Route {
        vertices,
        names: vec![ROOT.to_string()],
    };
    let arms = door_arms(first.door_width);
    route.door(draw, "hall1".into(), [first.door_x, below], arms);
    let mut entry = ([first.door_x, above], arms);
    for (i, room) in layout.rooms.iter().enumerate() {
        let n = i + 1;
        route.door(draw, format!("room{n}-in"), entry.0, entry.1);
        let center = work_center(draw, layout, room);
        let arms = draw.pick(&WORK);
        let work = region(draw, &format!("room{n}-work"), center, arms);
        let in_place = |name: String, arms: Arms| Vertex {
            name,
            region: work.region,
            arms,
        };
        if is_tucked(entry.1) {
            route.push(in_place(format!("room{n}-ready"), entry.1));
        }
        route.push(work.clone());
        // Out through the partition to the next room, or through the last front door.
        let (exit, next) = match layout.partitions.get(i) {
            Some(p) => (
                [room.x1 - DOOR_OFFSET, p.door_y],
                [room.x1 + DOOR_OFFSET, p.door_y],
            ),
            None => ([last.door_x, above], [last.door_x, below]),
        };
        let width = layout
            .partitions
            .get(i)
            .map_or(last.door_width, |p| p.door_width);
        let arms = door_arms(width);
        if is_tucked(arms) {
            route.push(in_place(format!("room{n}-stow"), arms));
        }
        route.door(draw, format!("room{n}-out"), exit, arms);
        entry = (next, arms);
    }
    route.door(draw, format!("hall{k}"), entry.0, entry.1);
    route.names.push("G".into());
    route.names
}

/// Near the middle of the room and 2.4 m or more from its back wall, leaving a desk's depth
/// plus the reach clearance behind it.
fn work_center(draw: &mut Draw, layout: &Layout, room: &Room) -> Point {
    let middle = (room.x0 + room.x1) / 2.0;
    [
        draw.cm(middle - 0.3, middle + 0.3),
        draw.cm(layout.front_y + 2.1, layout.size[1] - 2.9),
    ]
}

/// What furniture must stay clear of: base regions (by their clearance), the start and every
/// task edge's centre line.
struct KeepOut<'a> {
    plan: &'a TaskPlan,
    lanes: Vec<(Point, Point)>,
}

impl<'a> KeepOut<'a> {
    fn new(plan: &'a TaskPlan) -> Self {
        let lanes = plan
            .edges
            .iter()
            .map(|(a, b)| (plan.center(a), plan.center(b)))
            .collect();
        Self { plan, lanes }
    }

    fn allows(&self, f: &Footprint) -> bool {
        let start = Rect::around([self.plan.start[0], self.plan.start[1]], [0.0, 0.0]);
        let regions_clear = self
            .plan
            .vertices
            .iter()
            .all(|v| f.distance_to_rect(&v.region) >= v.arms.clearance());
        regions_clear
            && f.distance_to_rect(&start) >= TRAVEL_CLEARANCE
            && self
                .lanes
                .iter()
                .all(|(a, b)| f.distance_to_segment(*a, *b) >= LANE_CLEARANCE)
    }
}

/// A kind of furniture: how to draw one and what to call it.
struct Piece {
    name: String,
    height: f64,
    draw: Box<dyn Fn(&mut Draw) -> Footprint>,
}

/// Desks against the back wall, shelves against the side walls and a table in each room;
/// shelves along the south wall of the hall; tables in the hall only when `hall_tables` (they
/// would light up the middle of a distance-to-walls map). A piece that cannot be placed clear
/// of the task in [`PLACEMENT_TRIES`] draws is left out.
fn furnish(draw: &mut Draw, layout: &Layout, plan: &TaskPlan, hall_tables: bool) -> Vec<Furniture> {
    let keep_out = KeepOut::new(plan);
    let mut placed: Vec<Furniture> = Vec::new();
    for piece in pieces(layout, hall_tables) {
        for _ in 0..PLACEMENT_TRIES {
            let shape = (piece.draw)(draw);
            let apart = placed.iter().all(|o| distance(&o.shape, &shape) > WALL_GAP);
            if apart && keep_out.allows(&shape) {
                placed.push(Furniture {
                    name: piece.name.clone(),
                    shape,
                    height: piece.height,
                });
                break;
            }
        }
    }
    placed
}

/// A lower bound on the distance between two footprints (exact for the pairs that occur).
fn distance(a: &Footprint, b: &Footprint) -> f64 {
    match (a, b) {
        (Footprint::Rect(r), other) | (other, Footprint::Rect(r)) => other.distance_to_rect(r),
        (
            Footprint::Circle {
                center: c,
                radius: r,
            },
            Footprint::Circle {
                center: d,
                radius: s,
            },
        ) => ((c[0] - d[0]).hypot(c[1] - d[1]) - r - s).max(0.0),
    }
}

/// The furniture to try, in order.
fn pieces(layout: &Layout, hall_tables: bool) -> Vec<Piece> {
    let mut list = Vec::new();
    for (i, room) in layout.rooms.iter().enumerate() {
        list.extend(room_pieces(layout, i + 1, room));
    }
    list.extend(hall_pieces(layout, hall_tables));
    list
}

/// Inset of furniture from a wall's centre line: half the wall and a gap.
const INSET: f64 = 0.05 + WALL_GAP;

/// Two desks against the back wall, a shelf against a side wall and a round table.
fn room_pieces(layout: &Layout, n: usize, room: &Room) -> Vec<Piece> {
    let (x0, x1) = (room.x0 + INSET, room.x1 - INSET);
    let (y0, y1) = (layout.front_y + INSET, layout.size[1] - INSET);
    let desk = move |d: &mut Draw| {
        let size = [d.cm(1.2, 1.6), d.cm(0.6, 0.8)];
        boxed([d.cm(x0, x1 - size[0]), y1 - size[1]], size)
    };
    let shelf = move |d: &mut Draw| {
        let size = [d.cm(0.35, 0.45), d.cm(0.8, 1.5)];
        let x = if d.chance(0.5) { x0 } else { x1 - size[0] };
        boxed([x, d.cm(y0, y1 - size[1])], size)
    };
    let table = move |d: &mut Draw| {
        let r = d.cm(0.35, 0.55);
        let center = [d.cm(x0 + r, x1 - r), d.cm(y0 + r, y1 - r)];
        Footprint::Circle { center, radius: r }
    };
    vec![
        piece(format!("room{n}-desk1"), 0.74, desk),
        piece(format!("room{n}-desk2"), 0.74, desk),
        piece(format!("room{n}-shelf"), 1.8, shelf),
        piece(format!("room{n}-table"), 0.72, table),
    ]
}

/// Three shelves against the south wall, and three tables when `hall_tables`.
fn hall_pieces(layout: &Layout, hall_tables: bool) -> Vec<Piece> {
    let (x0, x1) = (INSET, layout.size[0] - INSET);
    let (y0, y1) = (INSET, layout.front_y - INSET);
    let shelf = move |d: &mut Draw| {
        let size = [d.cm(0.8, 1.6), d.cm(0.35, 0.45)];
        boxed([d.cm(x0, x1 - size[0]), y0], size)
    };
    let table = move |d: &mut Draw| {
        let size = [d.cm(1.0, 1.6), d.cm(0.6, 0.9)];
        boxed([d.cm(x0, x1 - size[0]), d.cm(y0, y1 - size[1])], size)
    };
    let mut list: Vec<Piece> = (1..=3)
        .map(|k| piece(format!("hall-shelf{k}"), 1.8, shelf))
        .collect();
    if hall_tables {
        list.extend((1..=3).map(|k| piece(format!("hall-table{k}"), 0.72, table)));
    }
    list
}

fn piece(name: String, height: f64, f: impl Fn(&mut Draw) -> Footprint + 'static) -> Piece {
    Piece {
        name,
        height,
        draw: Box::new(f),
    }
}

/// A box footprint with lower-left corner `min`.
fn boxed(min: Point, size: [f64; 2]) -> Footprint {
    let min = [cm(min[0]), cm(min[1])];
    Footprint::Rect(Rect {
        min,
        max: [cm(min[0] + size[0]), cm(min[1] + size[1])],
    })
}

/// The areas map: a dark band (0.1–0.3) across the hall through `mid`, between the two south
/// vertices and above the strip along the south wall, so that the south route stays out of it;
/// up to two greyish discs (0.5–0.8) anywhere; the rest bright.
fn areas_map(draw: &mut Draw, layout: &Layout, plan: &TaskPlan) -> Map {
    let (mid, s1, s2) = (
        plan.center("mid"),
        plan.center("south1"),
        plan.center("south2"),
    );
    let gap = 0.3;
    let dark = Rect {
        min: [cm(s1[0] + gap), 2.3],
        max: [cm(s2[0] - gap), cm(layout.front_y - 2.3)],
    };
    debug_assert!(dark.contains(mid), "mid lies in the dark band");
    let mut areas = vec![MapArea::Rect {
        rect: dark,
        value: draw.cm(0.1, 0.3),
    }];
    for _ in 0..draw.int(0, 2) {
        areas.push(MapArea::Circle {
            center: [draw.cm(0.0, layout.size[0]), draw.cm(0.0, layout.size[1])],
            radius: draw.cm(0.8, 1.5),
            value: draw.cm(0.5, 0.8),
        });
    }
    Map::Areas {
        resolution: 0.1,
        areas,
    }
}

/// Header lines: the floor plan, the map, the routes and every vertex's arms.
fn summarise(layout: &Layout, spec: &Spec, routes: &[(&str, Vec<String>)]) -> Vec<String> {
    let widths = |it: &mut dyn Iterator<Item = f64>| {
        it.map(|w| format!("{w:.2}")).collect::<Vec<_>>().join(", ")
    };
    let builder = match spec.map {
        Map::Areas { .. } => "areas (a dark band across the middle of the hall)",
        Map::DistanceToWalls { .. } => "distance_to_walls",
    };
    let mut lines = vec![
        format!(
            "{} m x {} m: {} rooms {:.2} m deep over a hall {:.2} m deep; front doors {} m, \
             room-to-room doors {} m",
            spec.size[0],
            spec.size[1],
            layout.rooms.len(),
            spec.size[1] - layout.front_y,
            layout.front_y,
            widths(&mut layout.rooms.iter().map(|r| r.door_width)),
            widths(&mut layout.partitions.iter().map(|p| p.door_width)),
        ),
        format!(
            "{} pieces of furniture; map: {builder}",
            spec.obstacles.len()
        ),
    ];
    for (what, route) in routes {
        let edges = match route.len() - 1 {
            1 => "1 edge".to_string(),
            n => format!("{n} edges"),
        };
        lines.push(format!("route ({what}, {edges}): {}", route.join(" -> ")));
    }
    lines.push(format!(
        "start arms (left/right): {}",
        spec.start_arms.words()
    ));
    let arms: Vec<String> = spec
        .vertices
        .iter()
        .map(|v| format!("{} {}", v.name, v.arms.words()))
        .collect();
    for chunk in arms.chunks(5) {
        lines.push(format!("arms: {}", chunk.join(", ")));
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    fn office(seed: u64) -> (Layout, Generated) {
        build(&mut Draw::new(seed, 1), OfficeOptions::default(), "t")
    }

    /// Gaps between the collinear wall pieces on the line `coordinate[fixed] = at`.
    fn gaps(spec: &Spec, fixed: usize, at: f64) -> Vec<f64> {
        let along = 1 - fixed;
        let mut spans: Vec<[f64; 2]> = spec
            .walls
            .iter()
            .filter(|w| w.from[fixed] == at && w.to[fixed] == at)
            .map(|w| {
                [
                    w.from[along].min(w.to[along]),
                    w.from[along].max(w.to[along]),
                ]
            })
            .collect();
        spans.sort_by(|a, b| a[0].total_cmp(&b[0]));
        spans.windows(2).map(|p| cm(p[1][0] - p[0][1])).collect()
    }

    #[test]
    fn doors_are_between_0_8_and_1_2_m() {
        for seed in 0..40 {
            let (layout, g) = office(seed);
            let mut doors = gaps(&g.spec, 1, layout.front_y);
            for room in &layout.rooms[..layout.rooms.len() - 1] {
                doors.extend(gaps(&g.spec, 0, room.x1));
            }
            assert_eq!(doors.len(), 2 * layout.rooms.len() - 1, "seed {seed}");
            for door in doors {
                assert!((0.8..=1.2).contains(&door), "seed {seed}: door {door}");
            }
        }
    }

    #[test]
    fn regions_keep_their_clearance_and_lanes_are_free() {
        for seed in 0..40 {
            let (_, g) = office(seed);
            let footprints = g.spec.footprints();
            for v in &g.spec.vertices {
                for f in &footprints {
                    let d = f.distance_to_rect(&v.region);
                    assert!(
                        d >= v.arms.clearance() - 1e-9,
                        "seed {seed}: {} at {d}",
                        v.name
                    );
                }
            }
            let start = Rect::around([g.spec.start[0], g.spec.start[1]], [0.0, 0.0]);
            assert!(
                footprints
                    .iter()
                    .all(|f| f.distance_to_rect(&start) >= TRAVEL_CLEARANCE)
            );
            let center = |n: &str| {
                let v = g.spec.vertices.iter().find(|v| v.name == n);
                v.map_or([start.min[0], start.min[1]], |v| v.region.center())
            };
            for (a, b) in &g.spec.edges {
                for o in &g.spec.obstacles {
                    let d = o.shape.distance_to_segment(center(a), center(b));
                    assert!(
                        d >= LANE_CLEARANCE - 1e-9,
                        "seed {seed}: {a}->{b} {}",
                        o.name
                    );
                }
            }
        }
    }

    #[test]
    fn both_sides_of_every_door_hold_the_same_fitting_poses() {
        for seed in 0..40 {
            let (layout, g) = office(seed);
            let arms = |n: String| g.spec.vertices.iter().find(|v| v.name == n).unwrap().arms;
            let k = layout.rooms.len();
            let mut sides = vec![
                (
                    layout.rooms[0].door_width,
                    "hall1".to_string(),
                    "room1-in".to_string(),
                ),
                (
                    layout.rooms[k - 1].door_width,
                    format!("hall{k}"),
                    format!("room{k}-out"),
                ),
            ];
            for (i, p) in layout.partitions.iter().enumerate() {
                sides.push((
                    p.door_width,
                    format!("room{}-out", i + 1),
                    format!("room{}-in", i + 2),
                ));
            }
            for (width, a, b) in sides {
                assert!(arms(a.clone()).fits_door(width), "seed {seed}: {a}");
                assert_eq!(arms(a.clone()), arms(b.clone()), "seed {seed}: {a} {b}");
            }
            assert!(TRAVEL.iter().any(|(a, _)| *a == g.spec.start_arms));
        }
    }

    #[test]
    fn both_map_builders_occur() {
        let kinds: Vec<bool> = (0..20)
            .map(|s| matches!(office(s).1.spec.map, Map::Areas { .. }))
            .collect();
        assert!(kinds.contains(&true) && kinds.contains(&false));
    }
}
