//! The task-graph figure: a layered drawing from left to right (vertex names in ellipses,
//! edges with arrows, the root drawn bold, goals with a double ring) with the task paths of
//! runs highlighted in their selectors' colours.
//!
//! The graph comes as a [`TaskDiagram`], made from a validated task graph, so its layers are
//! known and nothing about the graph is checked here; only the runs' task paths are looked up.

use crate::canvas::{Anchor, Canvas, Pen, Primitive};
use crate::colour::{Rgb, colour};
use crate::error::FigureError;
use crate::layout::{
    Footer, LABEL_SIZE, MARGIN, ROW_HEIGHT, title_height, title_item, title_width,
};
use crate::scene::{ShownRun, TaskDiagram};
use crate::text::text_width;

/// The polyline an edge is drawn along, in picture coordinates.
pub(crate) type Route = Vec<[f64; 2]>;

/// Vertical distance between vertices of one layer.
const ROW_GAP: f64 = 58.0;
/// Vertical radius of a vertex ellipse.
const NODE_RY: f64 = 16.0;
/// Horizontal gap between the widest vertices of neighbouring layers.
const LAYER_GAP: f64 = 70.0;
/// Width of a highlighted task path.
const HIGHLIGHT_WIDTH: f64 = 5.0;

/// A vertex's ellipse, or a dummy slot (radii 0) of an edge that skips layers.
struct NodeBox {
    centre: [f64; 2],
    rx: f64,
    ry: f64,
}

impl NodeBox {
    /// Where the ray from the centre towards `target` leaves the ellipse.
    fn boundary_towards(&self, target: [f64; 2]) -> [f64; 2] {
        let d = [target[0] - self.centre[0], target[1] - self.centre[1]];
        let k = ((d[0] / self.rx).powi(2) + (d[1] / self.ry).powi(2)).sqrt();
        if k < 1e-12 {
            return self.centre;
        }
        [self.centre[0] + d[0] / k, self.centre[1] + d[1] / k]
    }
}

/// The edge indices a run's task path steps along.
fn path_edges(diagram: &TaskDiagram, run: &ShownRun) -> Result<Vec<usize>, FigureError> {
    let index = |name: &String| {
        diagram
            .index(name)
            .ok_or_else(|| FigureError::UnknownVertex {
                label: run.label.clone(),
                name: name.clone(),
            })
    };
    let mut steps = Vec::new();
    for name in &run.task_path {
        index(name)?;
    }
    for pair in run.task_path.windows(2) {
        let step = (index(&pair[0])?, index(&pair[1])?);
        let edge = diagram
            .edges
            .iter()
            .position(|e| *e == step)
            .ok_or_else(|| FigureError::NotAnEdge {
                label: run.label.clone(),
                from: pair[0].clone(),
                to: pair[1].clone(),
            })?;
        steps.push(edge);
    }
    Ok(steps)
}

/// Where every vertex and dummy slot stands, and each edge's route through them.
struct Placement {
    nodes: Vec<NodeBox>,
    /// Per edge: the slots it passes, source vertex first, target vertex last.
    routes: Vec<Vec<usize>>,
    right: f64,
    bottom: f64,
}

impl Placement {
    /// The drawn polyline of an edge: from the source's outline through its dummy slots to the
    /// target's outline.
    fn polyline(&self, edge: usize) -> Vec<[f64; 2]> {
        let route = &self.routes[edge];
        let n = route.len();
        let mut points: Vec<[f64; 2]> = route.iter().map(|v| self.nodes[*v].centre).collect();
        points[0] = self.nodes[route[0]].boundary_towards(points[1]);
        points[n - 1] = self.nodes[route[n - 1]].boundary_towards(points[n - 2]);
        points
    }
}

/// Edges spanning several layers pass through one dummy slot per inner layer, so they are
/// routed around the vertices in between instead of through them; layers are then ordered to
/// reduce crossings and placed left to right.
fn place(diagram: &TaskDiagram, top: f64) -> Placement {
    let mut slot_layer = diagram.layer.clone();
    let mut slot_edges = Vec::new();
    let mut routes = Vec::with_capacity(diagram.edges.len());
    for &(a, b) in &diagram.edges {
        let mut route = vec![a];
        for l in diagram.layer[a] + 1..diagram.layer[b] {
            slot_layer.push(l);
            route.push(slot_layer.len() - 1);
        }
        route.push(b);
        slot_edges.extend(route.windows(2).map(|w| (w[0], w[1])));
        routes.push(route);
    }
    let layer_count = diagram.layer.iter().max().map_or(1, |m| m + 1);
    let mut order: Vec<Vec<usize>> = vec![Vec::new(); layer_count];
    for (v, l) in slot_layer.iter().enumerate() {
        order[*l].push(v);
    }
    reduce_crossings(&mut order, &slot_edges, slot_layer.len());

    let rx: Vec<f64> = (0..slot_layer.len())
        .map(|v| match diagram.names.get(v) {
            Some(name) => (text_width(name, LABEL_SIZE) / 2.0 + 12.0).max(22.0),
            None => 0.0,
        })
        .collect();
    let tallest = order.iter().map(Vec::len).max().unwrap_or(1) as f64;
    let mut nodes: Vec<Option<NodeBox>> = (0..slot_layer.len()).map(|_| None).collect();
    let mut x = MARGIN + 8.0;
    for column in &order {
        let half = column.iter().map(|v| rx[*v]).fold(0.0, f64::max);
        let offset = (tallest - column.len() as f64) * ROW_GAP / 2.0;
        for (row, v) in column.iter().enumerate() {
            let y = top + offset + row as f64 * ROW_GAP + ROW_GAP / 2.0;
            nodes[*v] = Some(NodeBox {
                centre: [x + half, y],
                rx: rx[*v].max(1.0),
                ry: NODE_RY,
            });
        }
        x += 2.0 * half + LAYER_GAP;
    }
    Placement {
        nodes: nodes.into_iter().flatten().collect(),
        routes,
        right: x - LAYER_GAP + 8.0,
        bottom: top + tallest * ROW_GAP,
    }
}

/// The task-graph figure of `diagram` with the task paths of `runs` highlighted.
pub(crate) fn layout(
    diagram: &TaskDiagram,
    title: &str,
    runs: &[ShownRun],
) -> Result<Canvas, FigureError> {
    layout_routed(diagram, title, runs).map(|(canvas, _)| canvas)
}

/// The task-graph figure and, per edge of the diagram (in its order), the polyline it is drawn
/// along, for highlighting more over it (the run report's replay).
pub(crate) fn layout_routed(
    diagram: &TaskDiagram,
    title: &str,
    runs: &[ShownRun],
) -> Result<(Canvas, Vec<Route>), FigureError> {
    let highlights = runs
        .iter()
        .map(|run| path_edges(diagram, run))
        .collect::<Result<Vec<_>, _>>()?;
    let placement = place(diagram, MARGIN + title_height(title) + 8.0);
    let mut items = Vec::new();
    items.extend(title_item(title));
    highlight_items(runs, &highlights, &placement, &mut items);
    edge_items(&placement, &mut items);
    vertex_items(diagram, &placement, &mut items);

    let mut footer = Footer::new(
        MARGIN,
        placement.bottom + 6.0,
        (placement.right - MARGIN).max(240.0),
    );
    legend_items(runs, &mut footer, &mut items);
    let canvas = Canvas {
        width: (placement.right + MARGIN)
            .max(footer.widest() + MARGIN)
            .max(title_width(title)),
        height: footer.bottom().max(placement.bottom) + MARGIN,
        title: (!title.is_empty()).then(|| title.to_string()),
        items,
    };
    let routes = (0..diagram.edges.len())
        .map(|e| placement.polyline(e))
        .collect();
    Ok((canvas, routes))
}

/// Highlights go underneath the edges, side by side when several share an edge.
fn highlight_items(
    runs: &[ShownRun],
    highlights: &[Vec<usize>],
    placement: &Placement,
    items: &mut Vec<Primitive>,
) {
    let count = highlights.len() as f64;
    for (k, (run, edges)) in runs.iter().zip(highlights).enumerate() {
        let shift = (k as f64 - (count - 1.0) / 2.0) * HIGHLIGHT_WIDTH;
        for &edge in edges {
            for pair in placement.polyline(edge).windows(2) {
                let (p, q) = (pair[0], pair[1]);
                let len = ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2))
                    .sqrt()
                    .max(1e-9);
                let normal = [-(q[1] - p[1]) / len * shift, (q[0] - p[0]) / len * shift];
                items.push(Primitive::Polyline {
                    points: vec![
                        [p[0] + normal[0], p[1] + normal[1]],
                        [q[0] + normal[0], q[1] + normal[1]],
                    ],
                    pen: Pen::solid(colour(run.selector), HIGHLIGHT_WIDTH),
                });
            }
        }
    }
}

/// Every edge as a line ending in an arrow head at its target's outline.
fn edge_items(placement: &Placement, items: &mut Vec<Primitive>) {
    for edge in 0..placement.routes.len() {
        let mut points = placement.polyline(edge);
        let n = points.len();
        let (p, q) = (points[n - 2], points[n - 1]);
        let len = ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt();
        if len < 1e-9 {
            continue;
        }
        let dir = [(q[0] - p[0]) / len, (q[1] - p[1]) / len];
        let head = 9.0_f64.min(len);
        let base = [q[0] - dir[0] * head, q[1] - dir[1] * head];
        points[n - 1] = base;
        items.push(Primitive::Polyline {
            points,
            pen: Pen::solid(Rgb::BLACK, 1.3),
        });
        items.push(Primitive::Polygon {
            points: vec![
                q,
                [base[0] - dir[1] * 4.0, base[1] + dir[0] * 4.0],
                [base[0] + dir[1] * 4.0, base[1] - dir[0] * 4.0],
            ],
            fill: Some(Rgb::BLACK),
            stroke: None,
        });
    }
}

fn vertex_items(diagram: &TaskDiagram, placement: &Placement, items: &mut Vec<Primitive>) {
    for (v, name) in diagram.names.iter().enumerate() {
        let node = &placement.nodes[v];
        if diagram.goals.contains(&v) {
            items.push(Primitive::Ellipse {
                centre: node.centre,
                radii: [node.rx + 4.0, node.ry + 4.0],
                fill: None,
                stroke: Some(Pen::solid(Rgb::BLACK, 1.3)),
            });
        }
        let width = if v == diagram.root { 3.0 } else { 1.3 };
        items.push(Primitive::Ellipse {
            centre: node.centre,
            radii: [node.rx, node.ry],
            fill: Some(Rgb::WHITE),
            stroke: Some(Pen::solid(Rgb::BLACK, width)),
        });
        items.push(Primitive::Text {
            at: node.centre,
            text: name.clone(),
            size: LABEL_SIZE,
            anchor: Anchor::Middle,
            colour: Rgb::BLACK,
            halo: false,
        });
    }
}

/// The legend: root, goal, then one entry per run.
fn legend_items(runs: &[ShownRun], footer: &mut Footer, items: &mut Vec<Primitive>) {
    let pen = Pen::solid(Rgb::BLACK, 1.3);
    let [x, y] = footer.place(30.0 + text_width("root", LABEL_SIZE), ROW_HEIGHT);
    items.push(Primitive::Ellipse {
        centre: [x + 11.0, y],
        radii: [11.0, 7.0],
        fill: Some(Rgb::WHITE),
        stroke: Some(Pen::solid(Rgb::BLACK, 3.0)),
    });
    items.push(Primitive::label([x + 30.0, y], "root", LABEL_SIZE));
    let [x, y] = footer.place(30.0 + text_width("goal", LABEL_SIZE), ROW_HEIGHT);
    for radii in [[11.0, 8.0], [7.0, 4.0]] {
        items.push(Primitive::Ellipse {
            centre: [x + 11.0, y],
            radii,
            fill: None,
            stroke: Some(pen),
        });
    }
    items.push(Primitive::label([x + 30.0, y], "goal", LABEL_SIZE));
    for run in runs {
        let legend = run.legend();
        let [x, y] = footer.place(30.0 + text_width(&legend, LABEL_SIZE), ROW_HEIGHT);
        items.push(Primitive::Polyline {
            points: vec![[x, y], [x + 24.0, y]],
            pen: Pen::solid(colour(run.selector), HIGHLIGHT_WIDTH),
        });
        items.push(Primitive::label([x + 30.0, y], &legend, LABEL_SIZE));
    }
}

/// Reorders each layer by the barycentre of its neighbours, sweeping down and up a few times
/// (the classic Sugiyama heuristic); ties keep their current order.
fn reduce_crossings(order: &mut [Vec<usize>], edges: &[(usize, usize)], vertex_count: usize) {
    let mut position = vec![0.0; vertex_count];
    let refresh = |order: &[Vec<usize>], position: &mut [f64]| {
        for column in order {
            for (i, v) in column.iter().enumerate() {
                position[*v] = i as f64;
            }
        }
    };
    refresh(order, &mut position);
    for _ in 0..4 {
        for downward in [true, false] {
            let layers: Vec<usize> = if downward {
                (1..order.len()).collect()
            } else {
                (0..order.len().saturating_sub(1)).rev().collect()
            };
            for l in layers {
                let mut keyed: Vec<(f64, usize)> = order[l]
                    .iter()
                    .map(|&v| {
                        let neighbours: Vec<f64> = edges
                            .iter()
                            .filter_map(|&(a, b)| match downward {
                                true if b == v => Some(position[a]),
                                false if a == v => Some(position[b]),
                                _ => None,
                            })
                            .collect();
                        let key = if neighbours.is_empty() {
                            position[v]
                        } else {
                            neighbours.iter().sum::<f64>() / neighbours.len() as f64
                        };
                        (key, v)
                    })
                    .collect();
                keyed.sort_by(|x, y| x.0.total_cmp(&y.0));
                order[l] = keyed.into_iter().map(|(_, v)| v).collect();
                refresh(order, &mut position);
            }
        }
    }
}
