//! Behaviour of the two figures through the public API: the SVG parses (with resvg's own
//! parser too) and holds the expected elements; the PNG decodes with the right size and shows
//! what the SVG shows.

use resvg::tiny_skia::Pixmap;
use resvg::usvg::roxmltree::{Document, Node};
use stamp_core::SelectorKind;

use super::*;
use crate::layout::MARGIN;

fn parse(svg: &str) -> Document<'_> {
    Document::parse(svg).expect("well-formed SVG")
}

fn count(doc: &Document<'_>, tag: &str) -> usize {
    doc.descendants().filter(|n| n.has_tag_name(tag)).count()
}

fn texts<'a>(doc: &'a Document<'a>) -> Vec<&'a str> {
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text())
        .collect()
}

fn square(x: f64, y: f64, side: f64) -> Polygon {
    vec![[x, y], [x + side, y], [x + side, y + side], [x, y + side]]
}

/// ROOT → r2 directly, or ROOT → r0 → r1 → r2.
fn motivating_diagram() -> TaskDiagram {
    TaskDiagram::from_graph(&tmm_graph::testing::motivating_graph())
}

/// A 10 m × 10 m world (64 px per metre) with an obstacle in the top-left corner only.
fn top_obstacle_env() -> Environment {
    Environment {
        bounds: Bounds2::new([0.0, 0.0], [10.0, 10.0]),
        raster: None,
        obstacles: vec![square(0.0, 8.0, 2.0)],
        regions: vec![Region {
            label: "r2".into(),
            outline: square(7.0, 1.0, 1.0),
        }],
        robot_diameter: PR2_BASE_SIDE,
        task: motivating_diagram(),
    }
}

fn run(selector: SelectorKind, label: &str, path: &[&str], base: Vec<[f64; 2]>) -> ShownRun {
    ShownRun {
        selector,
        label: label.into(),
        base_path: base,
        task_path: path.iter().map(|s| s.to_string()).collect(),
        probability: Some(0.5),
        top_views: Vec::new(),
    }
}

fn two_runs() -> Vec<ShownRun> {
    vec![
        run(
            SelectorKind::Dijkstra,
            "Dij.",
            &["ROOT", "r2"],
            vec![[0.5, 0.5], [7.5, 1.5]],
        ),
        run(
            SelectorKind::Mdp,
            "MDP",
            &["ROOT", "r0", "r1", "r2"],
            vec![[0.5, 0.5], [4.0, 6.0], [7.5, 1.5]],
        ),
    ]
}

fn decode(png: &[u8]) -> Pixmap {
    Pixmap::decode_png(png).expect("the PNG decodes")
}

/// Every pixel's colour, in pixel order.
fn pixel_colours(image: &Pixmap) -> Vec<[u8; 3]> {
    image
        .pixels()
        .iter()
        .map(|p| [p.red(), p.green(), p.blue()])
        .collect()
}

fn rgb(image: &Pixmap, x: f64, y: f64) -> [u8; 3] {
    let p = image.pixel(x as u32, y as u32).expect("inside the image");
    [p.red(), p.green(), p.blue()]
}

/// The world point (x, y) of the top-obstacle map, in PNG pixels at `scale`.
fn map_px(x: f64, y: f64, scale: f64) -> (f64, f64) {
    let title = 15.0 + 12.0;
    (
        (MARGIN + x * 64.0) * scale,
        (MARGIN + title + (10.0 - y) * 64.0) * scale,
    )
}

#[test]
fn map_svg_has_every_layer_and_label() {
    let mut env = top_obstacle_env();
    env.raster =
        Some(GrayRaster::new(3, 2, [0.0, 0.0], 2.0, vec![0.1, 0.5, 1.0, 1.0, 0.5, 0.1]).unwrap());
    let figure = map_figure(&env, "office <1> & co", &two_runs()).unwrap();
    let doc = parse(figure.svg());
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    assert_eq!(count(&doc, "image"), 1);
    assert_eq!(count(&doc, "clipPath"), 1);
    assert!(count(&doc, "polygon") >= 3, "obstacle, region, frame");
    assert!(count(&doc, "polyline") >= 2, "two paths");
    let texts = texts(&doc);
    for expected in [
        "office <1> & co",
        "r2",
        "Dij. (prob 0.50)",
        "MDP (prob 0.50)",
        "robot (0.67 m)",
        "2 m",
        "task region",
        "obstacle",
    ] {
        assert!(texts.contains(&expected), "no {expected:?} in {texts:?}");
    }
    let strokes = |s: SelectorKind| {
        doc.descendants()
            .filter(|n| n.attribute("stroke") == Some(colour(s).to_hex().as_str()))
            .count()
    };
    assert!(strokes(SelectorKind::Dijkstra) >= 2 && strokes(SelectorKind::Mdp) >= 2);
}

#[test]
fn top_views_are_drawn_where_their_polygons_are() {
    let mut runs = two_runs();
    runs[1].top_views = vec![TopView {
        vertex: "r2".into(),
        footprint: square(4.0, 4.0, 0.5),
        links: vec![LinkOutline {
            link: "r_gripper_palm_link".into(),
            outline: square(6.0, 2.0, 0.25),
        }],
    }];
    let figure = map_figure(&top_obstacle_env(), "m", &runs).unwrap();
    let doc = parse(figure.svg());
    let mdp = colour(SelectorKind::Mdp).to_hex();
    let drawn: Vec<Node<'_, '_>> = doc
        .descendants()
        .filter(|n| n.has_tag_name("polygon") && n.attribute("stroke") == Some(mdp.as_str()))
        .collect();
    assert_eq!(drawn.len(), 2, "the footprint and one link");
    // The link, white on the map, spans y 2 m to 2.25 m: pixels (10 - y) · 64 below the top.
    let link = drawn[1];
    assert_eq!(link.attribute("fill"), Some("#ffffff"));
    let ys = polygon_ys(link);
    let top = MARGIN + 27.0;
    let (min, max) = (
        ys.iter().copied().fold(f64::INFINITY, f64::min),
        ys.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    assert_eq!((min, max), (top + 7.75 * 64.0, top + 8.0 * 64.0));
    runs[1].top_views[0].links[0].outline.truncate(1);
    assert!(matches!(
        map_figure(&top_obstacle_env(), "m", &runs),
        Err(FigureError::TooFewPoints {
            needed: 2,
            got: 1,
            ..
        })
    ));
}

#[test]
fn the_svg_is_what_resvg_reads() {
    let env = top_obstacle_env();
    let figure = map_figure(&env, "m", &two_runs()).unwrap();
    let tree = resvg::usvg::Tree::from_str(figure.svg(), &resvg::usvg::Options::default())
        .expect("usvg parses the SVG");
    let [w, h] = figure.size();
    assert!((f64::from(tree.size().width()) - w).abs() < 0.01);
    assert!((f64::from(tree.size().height()) - h).abs() < 0.01);
}

fn polygon_ys(node: Node<'_, '_>) -> Vec<f64> {
    node.attribute("points")
        .unwrap()
        .split(' ')
        .map(|p| p.split(',').nth(1).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn the_top_of_the_world_is_drawn_at_the_top() {
    let figure = map_figure(&top_obstacle_env(), "m", &[]).unwrap();
    let doc = parse(figure.svg());
    let obstacle = doc
        .descendants()
        .find(|n| n.has_tag_name("polygon") && n.attribute("fill") == Some("#000000"))
        .unwrap();
    let ys = polygon_ys(obstacle);
    let min = ys.iter().copied().fold(f64::INFINITY, f64::min);
    let max = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let top = MARGIN + 27.0;
    assert_eq!((min, max), (top, top + 2.0 * 64.0));
}

#[test]
fn map_png_has_the_scaled_size_and_shows_the_map() {
    let figure = map_figure(&top_obstacle_env(), "m", &two_runs()).unwrap();
    let image = decode(&figure.to_png(2.0).unwrap());
    let [w, h] = figure.size();
    assert_eq!(
        (image.width(), image.height()),
        ((w * 2.0).ceil() as u32, (h * 2.0).ceil() as u32)
    );
    let at = |x, y| {
        let (px, py) = map_px(x, y, 2.0);
        rgb(&image, px, py)
    };
    assert_eq!(at(1.0, 9.0), [0, 0, 0], "inside the obstacle");
    assert_eq!(
        at(1.0, 6.0),
        [255, 255, 255],
        "white ground without a raster"
    );
    let mdp = colour(SelectorKind::Mdp);
    let colours = pixel_colours(&image);
    assert!(
        colours.contains(&[mdp.r, mdp.g, mdp.b]),
        "the MDP path is drawn"
    );
}

#[test]
fn png_raster_cells_keep_their_gray_level_and_are_clipped_to_the_bounds() {
    let mut env = top_obstacle_env();
    env.obstacles.clear();
    env.regions.clear();
    // Two 10 m cells wider than the 10 m world: the right one is drawn only from x = 5.
    env.raster = Some(GrayRaster::new(2, 1, [-5.0, 0.0], 10.0, vec![0.2, 0.8]).unwrap());
    let figure = map_figure(&env, "m", &[]).unwrap();
    let image = decode(&figure.to_png(1.0).unwrap());
    let (lx, ly) = map_px(2.5, 5.0, 1.0);
    let (rx, ry) = map_px(7.5, 5.0, 1.0);
    assert_eq!(rgb(&image, lx, ly), [51, 51, 51]);
    assert_eq!(rgb(&image, rx, ry), [204, 204, 204]);
    assert_eq!(
        rgb(&image, 3.0, 40.0),
        [255, 255, 255],
        "margin stays white"
    );
}

#[test]
fn robot_dot_has_the_robot_diameter() {
    let figure = map_figure(&top_obstacle_env(), "m", &[]).unwrap();
    let doc = parse(figure.svg());
    let radius: f64 = doc
        .descendants()
        .find(|n| n.has_tag_name("circle") && n.attribute("fill") == Some("#000000"))
        .and_then(|n| n.attribute("r"))
        .unwrap()
        .parse()
        .unwrap();
    assert!((radius - PR2_BASE_SIDE / 2.0 * 64.0).abs() < 0.01);
}

#[test]
fn bad_map_input_is_an_error_not_a_panic() {
    let mut env = top_obstacle_env();
    env.obstacles.push(vec![[0.0, 0.0], [1.0, 1.0]]);
    assert!(matches!(
        map_figure(&env, "m", &[]),
        Err(FigureError::TooFewPoints {
            needed: 3,
            got: 2,
            ..
        })
    ));
    let mut runs = two_runs();
    runs[0].base_path = vec![[0.0, f64::NAN]];
    assert!(matches!(
        map_figure(&top_obstacle_env(), "m", &runs),
        Err(FigureError::NonFinite { index: 0, .. })
    ));
    runs[0].base_path.clear();
    assert!(matches!(
        map_figure(&top_obstacle_env(), "m", &runs),
        Err(FigureError::TooFewPoints { needed: 1, .. })
    ));
    let mut env = top_obstacle_env();
    env.bounds = Bounds2::new([0.0, 0.0], [0.0, 1.0]);
    assert!(matches!(
        map_figure(&env, "m", &[]),
        Err(FigureError::InvalidBounds { .. })
    ));
    let mut env = top_obstacle_env();
    env.robot_diameter = -1.0;
    assert!(matches!(
        map_figure(&env, "m", &[]),
        Err(FigureError::NotPositive { .. })
    ));
    let ok = map_figure(&top_obstacle_env(), "m", &[]).unwrap();
    assert!(matches!(
        ok.to_png(0.0),
        Err(FigureError::NotPositive {
            what: "PNG scale",
            ..
        })
    ));
    assert!(matches!(ok.to_png(1e6), Err(FigureError::PngSize { .. })));
}

/// (name, x, y) of every vertex label.
fn node_centres(svg: &str) -> Vec<(String, f64, f64)> {
    let doc = parse(svg);
    doc.descendants()
        .filter(|n| n.has_tag_name("text") && n.attribute("text-anchor") == Some("middle"))
        .map(|n| {
            (
                n.text().unwrap().to_string(),
                n.attribute("x").unwrap().parse().unwrap(),
                n.attribute("y").unwrap().parse().unwrap(),
            )
        })
        .collect()
}

#[test]
fn task_graph_is_layered_left_to_right_with_one_arrow_per_edge() {
    let figure = task_graph_figure(&top_obstacle_env(), "motivating", &[]).unwrap();
    let centres = node_centres(figure.svg());
    let x = |name: &str| centres.iter().find(|c| c.0 == name).unwrap().1;
    assert!(x("ROOT") < x("r0") && x("r0") < x("r1") && x("r1") < x("r2"));
    let doc = parse(figure.svg());
    let triangles = doc
        .descendants()
        .filter(|n| n.has_tag_name("polygon"))
        .filter(|n| n.attribute("points").unwrap().split(' ').count() == 3)
        .count();
    assert_eq!(triangles, 4);
    // Root bold, goal ringed twice: 4 vertices + 1 ring + 3 legend ellipses.
    assert_eq!(count(&doc, "ellipse"), 4 + 1 + 3);
}

#[test]
fn long_edges_bend_around_the_layers_they_skip() {
    let figure = task_graph_figure(&top_obstacle_env(), "", &[]).unwrap();
    let doc = parse(figure.svg());
    let mut edge_points: Vec<usize> = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke-width") == Some("1.3"))
        .map(|n| n.attribute("points").unwrap().split(' ').count())
        .collect();
    edge_points.sort();
    // ROOT → r2 skips the layers of r0 and r1: two bends, four points.
    assert_eq!(edge_points, vec![2, 2, 2, 4]);
    assert_eq!(count(&doc, "title"), 0, "an empty title is left out");
}

#[test]
fn highlighted_task_paths_are_drawn_in_their_selectors_colours() {
    let figure = task_graph_figure(&top_obstacle_env(), "m", &two_runs()).unwrap();
    let doc = parse(figure.svg());
    let strokes = |s: SelectorKind| {
        doc.descendants()
            .filter(|n| {
                n.has_tag_name("polyline")
                    && n.attribute("stroke") == Some(colour(s).to_hex().as_str())
            })
            .count()
    };
    // One stroke per drawn segment plus the legend sample; ROOT → r2 bends twice.
    assert_eq!(strokes(SelectorKind::Dijkstra), 3 + 1);
    assert_eq!(strokes(SelectorKind::Mdp), 3 + 1);
    assert!(texts(&doc).contains(&"MDP (prob 0.50)"));
}

#[test]
fn runs_that_do_not_fit_the_graph_are_errors() {
    let env = top_obstacle_env();
    let stray = run(SelectorKind::Mdp, "x", &["ROOT", "r1"], vec![[0.0, 0.0]]);
    assert!(matches!(
        task_graph_figure(&env, "m", &[stray]),
        Err(FigureError::NotAnEdge { .. })
    ));
    let unknown = run(SelectorKind::Mdp, "x", &["nowhere"], vec![[0.0, 0.0]]);
    assert!(matches!(
        task_graph_figure(&env, "m", &[unknown]),
        Err(FigureError::UnknownVertex { name, .. }) if name == "nowhere"
    ));
}

#[test]
fn task_graph_png_has_the_scaled_size_and_the_highlight() {
    let figure = task_graph_figure(&top_obstacle_env(), "m", &two_runs()).unwrap();
    let image = decode(&figure.to_png(PNG_SCALE).unwrap());
    let [w, h] = figure.size();
    assert_eq!(
        (image.width(), image.height()),
        ((w * PNG_SCALE).ceil() as u32, (h * PNG_SCALE).ceil() as u32)
    );
    let mdp = colour(SelectorKind::Mdp);
    let colours = pixel_colours(&image);
    assert!(colours.contains(&[mdp.r, mdp.g, mdp.b]), "highlight drawn");
    assert!(colours.contains(&[0, 0, 0]), "edges and text drawn");
}
