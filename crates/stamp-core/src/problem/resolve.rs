//! Resolution: from the file as written ([`super::schema`]) to a checked [`Problem`](super::Problem)
//! part by part (world, robot, groups, options, initial state, task graph, parameters), each
//! error naming the file, line and key.

use super::schema::*;
use super::spans::Source;
use super::*;
use crate::region::angle_difference;

/// The feasibility model the file names (`uncertainty.model`), built from the problem.
pub(super) fn resolve_feasibility(
    src: &Source<'_>,
    name: Option<&Spanned<String>>,
    inputs: &FeasibilityInputs<'_>,
) -> Result<Arc<dyn FeasibilityModel>, ProblemError> {
    let (name, span) = match name {
        Some(n) => (n.get_ref().as_str(), n.span()),
        None => (crate::feasibility::DEFAULT_MODEL, 0..0),
    };
    let entry = crate::feasibility::feasibility_model(name)
        .map_err(|message| src.invalid(span.clone(), "uncertainty.model", message))?;
    (entry.new)(inputs).map_err(|e| src.invalid(span, "uncertainty.model", e.to_string()))
}

/// The uncertainty map the file describes (`uncertainty.map`), built from the walls (and the
/// obstacles, if the map counts them) and checked to reach the whole world, and the obstacles
/// the map brings to the world (a ROS map's occupied cells), if any.
pub(super) fn resolve_map(
    src: &Source<'_>,
    raw: &RawProblem,
    footprints: &[Wall2d],
    bounds: Bounds2,
) -> Result<(FeasibilityMap, Option<MapObstacles>), ProblemError> {
    let map_span = raw.uncertainty.map.span();
    let map_spec = raw.uncertainty.map.get_ref();
    // Footprints run walls first, then obstacles (`resolve_world`).
    let map_walls = if map_spec.counts_obstacles() {
        footprints
    } else {
        &footprints[..raw.world.walls.len()]
    };
    let (map, brought) = map_spec
        .build_with_obstacles(src.path.parent().unwrap_or(Path::new(".")), map_walls)
        .map_err(|e| src.invalid(map_span.clone(), "uncertainty.map", e.to_string()))?;
    // The planner rates base paths anywhere in the world: all of it must be within the
    // map's reach in cells (a map placed at 1e308, or with cells of 1e-300 m, is not).
    map.grid()
        .check_reach(bounds)
        .map_err(|e| src.invalid(map_span, "uncertainty.map", e.to_string()))?;
    Ok((map, brought))
}

/// The obstacles a map brings, as boxes standing on the floor named `map<i>`, and their
/// footprints, in the map's order.
pub(super) fn map_obstacles(brought: Option<MapObstacles>) -> Vec<(Obstacle, Wall2d)> {
    let Some(MapObstacles { boxes, height }) = brought else {
        return Vec::new();
    };
    boxes
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let [sx, sy] = b.size();
            let center = [(b.min[0] + b.max[0]) / 2.0, (b.min[1] + b.max[1]) / 2.0];
            placed(
                format!("map{i}"),
                ObstacleShape::Box {
                    half_extents: [sx / 2.0, sy / 2.0, height / 2.0],
                },
                ([center[0], center[1], height / 2.0], 0.0),
                [sx, sy],
            )
        })
        .collect()
}

type World = (Bounds2, Vec<Obstacle>, Vec<Wall2d>);

fn finite_all(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

/// Why `values` cannot set group `group` (whose variable `k` is named `name(k)`), if they cannot:
/// a wrong count, or the first value that is not a finite number.
fn group_values_problem(
    group: &str,
    expected: usize,
    values: &[f64],
    name: impl Fn(usize) -> String,
) -> Option<String> {
    if values.len() != expected {
        return Some(format!(
            "group '{group}' needs {expected} finite values, got {}",
            values.len()
        ));
    }
    let (k, v) = values.iter().enumerate().find(|(_, v)| !v.is_finite())?;
    Some(format!(
        "group '{group}' needs {expected} finite values, but {} is {v}",
        name(k)
    ))
}

/// `[robot.limits]`: every joint named must be a variable of the robot's state, every flagged
/// value and each base limit finite and positive.
pub(super) fn resolve_limits(
    src: &Source<'_>,
    robot: &RobotModel,
    raw: &RawRobot,
) -> Result<RobotLimits, ProblemError> {
    let Some(table) = &raw.limits else {
        return Ok(RobotLimits::default());
    };
    let variables = robot.variables();
    for (joint, entry) in &table.get_ref().joint_limits {
        if !variables.iter().any(|v| &v.name == joint) {
            return Err(src.invalid(
                entry.span(),
                &format!("robot.limits.joint_limits.{joint}"),
                "the robot has no joint or base variable of that name",
            ));
        }
    }
    let listed = &table.get_ref().joint_limits;
    let entries = listed
        .iter()
        .map(|(joint, entry)| (joint.clone(), entry.get_ref().clone()));
    let joints = trajectory::MoveItLimits::from_entries(entries).map_err(|e| {
        let span = listed
            .get(&e.joint)
            .map_or(table.span(), |entry| entry.span());
        let key = format!("robot.limits.joint_limits.{}.{}", e.joint, e.key);
        src.invalid(span, &key, e.problem)
    })?;
    let base = |value: &Option<Spanned<f64>>, key: &str| match value {
        Some(v) if !(v.get_ref().is_finite() && *v.get_ref() > 0.0) => Err(src.invalid(
            v.span(),
            &format!("robot.limits.{key}"),
            format!("must be a finite positive number, got {}", v.get_ref()),
        )),
        v => Ok(v.as_ref().map(|v| *v.get_ref())),
    };
    Ok(RobotLimits {
        joints,
        base_linear_velocity: base(
            &table.get_ref().base_linear_velocity,
            "base_linear_velocity",
        )?,
        base_angular_velocity: base(
            &table.get_ref().base_angular_velocity,
            "base_angular_velocity",
        )?,
    })
}

/// The finest motion-check resolution a problem may ask for (a fraction of each space's extent,
/// a hundredth of OMPL's default 0.01): at most about 10⁴ checked states per motion.
const MIN_RESOLUTION: f64 = 1e-4;

/// A user's number for a message: plain notation, scientific when plain would be unreadable.
fn readable(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-6..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

pub(super) fn resolve_world(src: &Source<'_>, raw: &RawWorld) -> Result<World, ProblemError> {
    let b = raw.bounds.get_ref();
    if !finite_all(&[b.x[0], b.x[1], b.y[0], b.y[1]]) || b.x[0] >= b.x[1] || b.y[0] >= b.y[1] {
        return Err(src.invalid(
            raw.bounds.span(),
            "world.bounds",
            "needs finite x = [min, max] and y = [min, max] with min < max",
        ));
    }
    let bounds = Bounds2::new([b.x[0], b.y[0]], [b.x[1], b.y[1]]);
    let parts = raw
        .walls
        .iter()
        .enumerate()
        .map(|(i, w)| resolve_wall(src, i, w));
    let parts = parts.chain(
        raw.obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| resolve_obstacle(src, i, o)),
    );
    // Walls first, then obstacles, in file order: the scene's indices follow the file.
    let (obstacles, footprints) = parts.collect::<Result<Vec<_>, _>>()?.into_iter().unzip();
    Ok((bounds, obstacles, footprints))
}

/// The obstacles as a collision scene; an obstacle the scene refuses is named by its line, and
/// so is one that repeats an earlier obstacle exactly (same shape and pose): a copy adds nothing
/// but the time every check near it spends on it again (1000 copies of a wall made a 5-second
/// solve take 17). `obstacles` are the world's walls and obstacles, then the map's, whose line
/// is the map's.
pub(super) fn resolve_scene(
    src: &Source<'_>,
    raw: &RawProblem,
    obstacles: &[Obstacle],
) -> Result<CollisionScene, ProblemError> {
    let world = &raw.world;
    let spans: Vec<_> = world
        .walls
        .iter()
        .map(|w| w.span())
        .chain(world.obstacles.iter().map(|o| o.span()))
        .collect();
    let map_span = raw.uncertainty.map.span();
    let at = |index: usize| match spans.get(index) {
        Some(span) => (span.clone(), "world"),
        None => (map_span.clone(), "uncertainty.map"),
    };
    let mut seen: std::collections::HashMap<Vec<u64>, usize> = std::collections::HashMap::new();
    for (index, obstacle) in obstacles.iter().enumerate() {
        if let Some(&first) = seen.get(&obstacle_key(obstacle)) {
            let (span, key) = at(index);
            let first_line = src.line(at(first).0);
            return Err(src.invalid(
                span,
                key,
                format!(
                    "{:?} repeats {:?} of line {first_line} exactly (same shape and pose)",
                    obstacle.name, obstacles[first].name
                ),
            ));
        }
        seen.insert(obstacle_key(obstacle), index);
    }
    CollisionScene::new(obstacles.to_vec()).map_err(|e| {
        // Scene obstacles are the walls, then the obstacles, in file order, then the map's.
        let index = match &e {
            collision::SceneError::InvalidSize { index, .. }
            | collision::SceneError::NonFinitePose { index, .. } => *index,
        };
        let (span, key) = at(index);
        src.invalid(span, key, e.to_string())
    })
}

/// An obstacle's shape and pose, bit for bit.
fn obstacle_key(obstacle: &Obstacle) -> Vec<u64> {
    let shape = match obstacle.shape {
        ObstacleShape::Box { half_extents } => {
            vec![0.0, half_extents[0], half_extents[1], half_extents[2]]
        }
        ObstacleShape::Cylinder {
            radius,
            half_height,
        } => vec![1.0, radius, half_height],
    };
    let pose = &obstacle.pose;
    shape
        .into_iter()
        .chain(pose.translation.vector.iter().copied())
        .chain(pose.rotation.coords.iter().copied())
        .map(f64::to_bits)
        .collect()
}

/// The initial state must be valid: the base inside the world's bounds (the planner's state
/// space is bounded by them), within limits, clear of the scene and of itself.
pub(super) fn check_initial(
    src: &Source<'_>,
    raw: &RawRobot,
    (robot, layouts, bounds): (&RobotModel, &[GroupLayout], Bounds2),
    scene: &CollisionScene,
    initial_state: &[f64],
) -> Result<(), ProblemError> {
    let span = raw.initial.as_ref().map(|i| i.span()).unwrap_or(0..0);
    let invalid = |reason: String| {
        src.invalid(
            span.clone(),
            "robot.initial",
            format!("initial state is invalid: {reason}"),
        )
    };
    for layout in layouts.iter().filter(|l| l.is_base) {
        let [x, y] = [layout.variables[0], layout.variables[1]].map(|i| initial_state[i]);
        let Bounds2 {
            min: [x0, y0],
            max: [x1, y1],
        } = bounds;
        if !(x0..=x1).contains(&x) || !(y0..=y1).contains(&y) {
            return Err(invalid(format!(
                "{} position [{x}, {y}] lies outside world.bounds x = [{x0}, {x1}], y = [{y0}, {y1}]",
                layout.name
            )));
        }
    }
    if robot.is_state_valid(initial_state, scene) {
        return Ok(());
    }
    let reason = robot
        .first_self_collision(initial_state)
        .map(|(a, b)| format!("links '{a}' and '{b}' collide"))
        .or_else(|| touched_obstacle(robot, scene, initial_state))
        .unwrap_or_else(|| "the robot touches an obstacle".to_string());
    Err(invalid(reason))
}

/// Which obstacle (or wall) the robot touches at `state` and with which link, in words, for the
/// error message: the first of the scene's obstacles that alone collides with it. Only on the
/// error path.
fn touched_obstacle(robot: &RobotModel, scene: &CollisionScene, state: &[f64]) -> Option<String> {
    scene.obstacles().iter().find_map(|o| {
        let alone = CollisionScene::new(vec![o.clone()]).ok()?;
        let link = robot.first_scene_collision(state, &alone)?;
        Some(format!("link '{link}' touches obstacle '{}'", o.name))
    })
}

/// A wall as a box obstacle standing on the ground, and its footprint.
fn resolve_wall(
    src: &Source<'_>,
    i: usize,
    wall: &Spanned<RawWall>,
) -> Result<(Obstacle, Wall2d), ProblemError> {
    let w = wall.get_ref();
    let key = format!("world.walls[{i}]");
    let dx = w.to[0] - w.from[0];
    let dy = w.to[1] - w.from[1];
    let length = dx.hypot(dy);
    if !finite_all(&[
        w.from[0],
        w.from[1],
        w.to[0],
        w.to[1],
        w.thickness,
        w.height,
    ]) || length <= 0.0
        || w.thickness <= 0.0
        || w.height <= 0.0
    {
        return Err(src.invalid(
            wall.span(),
            &key,
            "a wall needs distinct finite ends and positive thickness and height",
        ));
    }
    let center = [(w.from[0] + w.to[0]) / 2.0, (w.from[1] + w.to[1]) / 2.0];
    Ok(placed(
        w.name.clone().unwrap_or_else(|| format!("wall{i}")),
        ObstacleShape::Box {
            half_extents: [length / 2.0, w.thickness / 2.0, w.height / 2.0],
        },
        ([center[0], center[1], w.height / 2.0], dy.atan2(dx)),
        [length, w.thickness],
    ))
}

/// An obstacle (a box or an upright cylinder), and its footprint.
fn resolve_obstacle(
    src: &Source<'_>,
    i: usize,
    obstacle: &Spanned<RawObstacle>,
) -> Result<(Obstacle, Wall2d), ProblemError> {
    let o = obstacle.get_ref();
    let key = format!("world.obstacles[{i}] ({})", o.name);
    let invalid = |message: &str| src.invalid(obstacle.span(), &key, message);
    if !finite_all(&o.center) || !(2..=3).contains(&o.center.len()) || !o.yaw.is_finite() {
        return Err(invalid("center must be [x, y] or [x, y, z], finite"));
    }
    let (shape, height, footprint_size) = match (&o.box_size, &o.cylinder) {
        (Some(size), None) => {
            if !finite_all(size) || size.iter().any(|&s| s <= 0.0) {
                return Err(invalid("box sizes must be positive"));
            }
            (
                ObstacleShape::Box {
                    half_extents: [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0],
                },
                size[2],
                [size[0], size[1]],
            )
        }
        (None, Some(c)) => {
            if !(c.radius > 0.0 && c.height > 0.0 && c.radius.is_finite() && c.height.is_finite()) {
                return Err(invalid("cylinder radius and height must be positive"));
            }
            (
                ObstacleShape::Cylinder {
                    radius: c.radius,
                    half_height: c.height / 2.0,
                },
                c.height,
                [2.0 * c.radius, 2.0 * c.radius],
            )
        }
        _ => {
            return Err(invalid(
                "give exactly one of `box = [sx, sy, sz]` or `cylinder = { radius, height }`",
            ));
        }
    };
    let z = o.center.get(2).copied().unwrap_or(height / 2.0);
    Ok(placed(
        o.name.clone(),
        shape,
        ([o.center[0], o.center[1], z], o.yaw),
        footprint_size,
    ))
}

/// An obstacle of `shape` with its centre at `[x, y, z]`, turned by `yaw` about the vertical,
/// and its footprint: a rectangle of `footprint_size` around `[x, y]`, turned the same.
fn placed(
    name: String,
    shape: ObstacleShape,
    ([x, y, z], yaw): ([f64; 3], f64),
    footprint_size: [f64; 2],
) -> (Obstacle, Wall2d) {
    let obstacle3d = Obstacle {
        name,
        shape,
        pose: Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
        ),
    };
    let footprint = Wall2d::Rectangle {
        center: [x, y],
        size: footprint_size,
        angle: yaw,
    };
    (obstacle3d, footprint)
}

pub(super) fn resolve_robot(src: &Source<'_>, raw: &RawRobot) -> Result<RobotModel, ProblemError> {
    let options = LoadOptions {
        // ROS's own search path comes after the file's `package_path`.
        package_paths: raw
            .package_path
            .iter()
            .map(|p| src.resolve(p))
            .chain(pr2_model::ros_package_path())
            .collect(),
        missing_mesh: if raw.allow_missing_meshes {
            MissingMesh::WarnAndUsePrimitive
        } else {
            MissingMesh::Error
        },
        planning_groups: raw.groups.as_ref().map(|g| g.get_ref().clone()),
        ..LoadOptions::default()
    };
    match &raw.urdf {
        None => {
            if let Some(srdf) = &raw.srdf {
                return Err(src.invalid(srdf.span(), "robot.srdf", "an SRDF needs `urdf` too"));
            }
            RobotModel::from_urdf_str(pr2_model::PR2_URDF, Some(pr2_model::PR2_SRDF), &options)
                .map_err(|e| src.invalid(0..0, "robot", e.to_string()))
        }
        Some(urdf) => {
            let srdf = raw.srdf.as_ref().map(|s| src.resolve(s.get_ref()));
            RobotModel::from_urdf_file(&src.resolve(urdf.get_ref()), srdf.as_deref(), &options)
                .map_err(|e| src.invalid(urdf.span(), "robot.urdf", e.to_string()))
        }
    }
}

/// Why a group's box of variable `bounds` is too wide for the planner, which measures distances
/// across it (its diagonal must be finite), naming the widest variable; `None` if it is not.
fn too_wide(
    group: &str,
    members: &[usize],
    bounds: &[[f64; 2]],
    variables: &[pr2_model::StateVariable],
) -> Option<String> {
    let diagonal: f64 = bounds.iter().map(|[lo, hi]| (hi - lo) * (hi - lo)).sum();
    if diagonal.is_finite() {
        return None;
    }
    let (k, [lo, hi]) = bounds
        .iter()
        .enumerate()
        .max_by(|a, b| (a.1[1] - a.1[0]).total_cmp(&(b.1[1] - b.1[0])))?;
    Some(format!(
        "group '{group}': the range [{}, {}] of '{}' is too wide to measure distances across",
        readable(*lo),
        readable(*hi),
        variables[members[k]].name
    ))
}

pub(super) fn resolve_groups(
    src: &Source<'_>,
    robot: &RobotModel,
    bounds: Bounds2,
    raw: &RawRobot,
) -> Result<(GroupCatalog, Vec<GroupLayout>), ProblemError> {
    let span = raw.groups.as_ref().map(|g| g.span()).unwrap_or(0..0);
    let variables = robot.variables();
    let mut layouts = Vec::new();
    for group in robot.planning_groups() {
        let is_base = group.variables.len() == 3 && group.variables == [0, 1, 2];
        let mut wraps = Vec::new();
        let mut var_bounds = Vec::new();
        for (k, &i) in group.variables.iter().enumerate() {
            let v = &variables[i];
            wraps.push(v.wraps);
            var_bounds.push(if is_base && k < 2 {
                [bounds.min[k], bounds.max[k]]
            } else if v.wraps {
                [-PI, PI]
            } else {
                match v.bounds {
                    Some(b) => [b.lower, b.upper],
                    None => {
                        return Err(src.invalid(
                            span.clone(),
                            "robot.groups",
                            format!(
                                "group '{}': variable '{}' has no bounds",
                                group.name, v.name
                            ),
                        ));
                    }
                }
            });
        }
        if let Some(problem) = too_wide(&group.name, &group.variables, &var_bounds, variables) {
            return Err(src.invalid(span.clone(), "robot.groups", problem));
        }
        layouts.push(GroupLayout {
            name: group.name.clone(),
            variables: group.variables.clone(),
            wraps,
            bounds: var_bounds,
            is_base,
        });
    }
    if layouts.is_empty() {
        return Err(src.invalid(span, "robot.groups", "the robot has no planning groups"));
    }
    let catalog = GroupCatalog::new(layouts.iter().map(|l| (l.name.clone(), l.variables.len())))
        .map_err(|e| src.invalid(span, "robot.groups", e.to_string()))?;
    Ok((catalog, layouts))
}

pub(super) fn resolve_options(
    src: &Source<'_>,
    catalog: &GroupCatalog,
    raw: &RawRobot,
) -> Result<Vec<PlanningOption>, ProblemError> {
    match &raw.options {
        None => tmm_graph::all_nonempty_options(catalog)
            .map_err(|e| src.invalid(0..0, "robot.options", e.to_string())),
        Some(list) => {
            if list.get_ref().is_empty() {
                return Err(src.invalid(list.span(), "robot.options", "needs at least one option"));
            }
            let mut options: Vec<PlanningOption> = Vec::new();
            for o in list.get_ref() {
                let option = PlanningOption::parse(o.get_ref(), catalog)
                    .map_err(|e| src.invalid(o.span(), "robot.options", e.to_string()))?;
                // The same groups in any order are one option; the multigraph has one edge each.
                if let Some(first) = options.iter().position(|&p| p == option) {
                    return Err(src.invalid(
                        o.span(),
                        "robot.options",
                        match list.get_ref()[first].get_ref() {
                            before if before == o.get_ref() => {
                                format!("'{before}' is listed twice")
                            }
                            before => format!("'{}' is the same option as '{before}'", o.get_ref()),
                        },
                    ));
                }
                options.push(option);
            }
            Ok(options)
        }
    }
}

pub(super) fn resolve_initial(
    src: &Source<'_>,
    robot: &RobotModel,
    raw: &RawRobot,
) -> Result<Vec<f64>, ProblemError> {
    let mut state = robot.default_state();
    let span = raw.initial.as_ref().map(|i| i.span()).unwrap_or(0..0);
    let entries = raw.initial.as_ref().map(|i| i.get_ref());
    for (name, value) in entries.into_iter().flatten() {
        let key = format!("robot.initial.{name}");
        let span = value.span();
        if let Some(group) = robot.group(name) {
            let values = match value.get_ref() {
                RawValue::Named(pose) => robot.named_pose(name, pose).ok_or_else(|| {
                    src.invalid(
                        span.clone(),
                        &key,
                        format!("group '{name}' has no named pose '{pose}'"),
                    )
                })?,
                RawValue::Values(v) => v.clone(),
                RawValue::Number(_) => {
                    return Err(src.invalid(
                        span,
                        &key,
                        "a group needs a list of values or a pose name",
                    ));
                }
            };
            let variable = |k: usize| robot.variables()[group.variables[k]].name.clone();
            if let Some(problem) =
                group_values_problem(name, group.variables.len(), &values, variable)
            {
                return Err(src.invalid(span, &key, problem));
            }
            for (&i, v) in group.variables.iter().zip(values) {
                state[i] = v;
            }
        } else if let Some(i) = robot.joint_index(name) {
            match value.get_ref() {
                RawValue::Number(v) if v.is_finite() => state[i] = *v,
                _ => return Err(src.invalid(span, &key, "a joint needs one finite number")),
            }
        } else {
            return Err(src.invalid(span, &key, format!("no group or joint named '{name}'")));
        }
    }
    // An angle that wraps (the base's heading, a continuous joint) is kept in (−π, π], where the
    // planner's states live, as task targets are; a named pose may give any angle.
    for (value, variable) in state.iter_mut().zip(robot.variables()) {
        if variable.wraps && value.is_finite() {
            *value = angle_difference(*value, 0.0);
        }
    }
    robot
        .check_state(&state)
        .map_err(|e| src.invalid(span, "robot.initial", e.to_string()))?;
    Ok(state)
}

pub(super) fn resolve_task(
    src: &Source<'_>,
    (robot, bounds): (&RobotModel, Bounds2),
    catalog: &GroupCatalog,
    layouts: &[GroupLayout],
    raw: &RawTask,
) -> Result<TaskGraph<TaskRegion>, ProblemError> {
    let mut builder = TaskGraph::builder();
    let mut declared: Vec<&str> = Vec::new();
    for (i, vertex) in raw.vertices.iter().enumerate() {
        let v = vertex.get_ref();
        let name = v.name.get_ref();
        let mut region = TaskRegion::unconstrained(catalog.len());
        for (group_name, target) in &v.groups {
            let key = format!("task.vertices[{i}] ({name}).{group_name}");
            let span = src.key_span(vertex.span(), group_name);
            let g = catalog.index_of(group_name).ok_or_else(|| {
                src.invalid(
                    span.clone(),
                    &key,
                    format!(
                        "'{group_name}' is not a planning group (groups: {})",
                        layouts
                            .iter()
                            .map(|l| l.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })?;
            let target = RawTarget::from_value(target)
                .map_err(|message| src.invalid(span.clone(), &key, message))?;
            region.constraints[g] = Some(resolve_constraint(
                src,
                (robot, bounds),
                &layouts[g],
                &target,
                span,
                &key,
            )?);
        }
        declared.push(name);
        builder.add_vertex(name.clone(), region);
    }
    // The root needs no declaration: its state is the initial state.
    let root = raw.root.get_ref();
    if !declared.contains(&root.as_str()) {
        builder.add_vertex(root.clone(), TaskRegion::unconstrained(catalog.len()));
    }
    builder.root(root.clone());
    for goal in &raw.goals {
        builder.goal(goal.get_ref().clone());
    }
    for edge in &raw.edges {
        let [from, to] = edge.get_ref();
        builder.add_edge(from.clone(), to.clone());
    }
    builder.build().map_err(|e| {
        // Point at the most specific place we can: the edges list for edge errors.
        let span = raw
            .edges
            .first()
            .map(|e| e.span())
            .unwrap_or_else(|| raw.root.span());
        src.invalid(span, "task", e.to_string())
    })
}

/// The constraint a task vertex puts on the group of `layout`, from the file's `target`: a base
/// region for the base, a joint target for any other group; any fault is reported at `span`
/// under `key`.
pub(super) fn resolve_constraint(
    src: &Source<'_>,
    (robot, bounds): (&RobotModel, Bounds2),
    layout: &GroupLayout,
    target: &RawTarget,
    span: Range<usize>,
    key: &str,
) -> Result<GroupConstraint, ProblemError> {
    let constraint = if layout.is_base {
        resolve_base_region(bounds, target).map(GroupConstraint::Base)
    } else {
        resolve_joint_target(robot, layout, target).map(GroupConstraint::Joints)
    };
    constraint.map_err(|message| src.invalid(span, key, message))
}

/// A base region: a rectangle or polygon that overlaps the world's `bounds`, with an optional
/// heading interval; or what is wrong with the target.
fn resolve_base_region(bounds: Bounds2, target: &RawTarget) -> Result<BaseRegion, String> {
    let RawTarget::Table(t) = target else {
        return Err(
            "a base region is a table: { min = [x, y], max = [x, y] } or { polygon = [[x, y], ...] }, optional theta = [lo, hi]".into(),
        );
    };
    if t.pose.is_some() || t.values.is_some() || t.tolerance.is_some() {
        return Err("base regions take min/max or polygon, and theta".into());
    }
    let shape = base_shape(t)?;
    // A region wholly outside the bounds has no state the planner can sample.
    let ([lx, ly], [hx, hy]) = shape.bounding_box();
    let Bounds2 {
        min: [x0, y0],
        max: [x1, y1],
    } = bounds;
    if hx <= x0 || lx >= x1 || hy <= y0 || ly >= y1 {
        return Err(format!(
            "the base region [{lx}, {ly}]..[{hx}, {hy}] lies outside world.bounds x = [{x0}, {x1}], y = [{y0}, {y1}]"
        ));
    }
    if let Some([lo, hi]) = t.theta
        && !(lo.is_finite() && hi.is_finite() && lo <= hi && hi - lo <= 2.0 * PI)
    {
        return Err("theta = [lo, hi] needs lo <= hi within 2π".into());
    }
    Ok(BaseRegion {
        shape,
        theta: t.theta,
    })
}

/// The shape of a base region: `min` and `max` corners, or a polygon.
fn base_shape(t: &RawTargetTable) -> Result<RegionShape, String> {
    match (&t.min, &t.max, &t.polygon) {
        (Some(min), Some(max), None) => {
            if !finite_all(&[min[0], min[1], max[0], max[1]])
                || min[0] >= max[0]
                || min[1] >= max[1]
            {
                return Err("min must be below and left of max".into());
            }
            Ok(RegionShape::Rectangle {
                min: *min,
                max: *max,
            })
        }
        (None, None, Some(polygon)) => {
            if polygon.len() < 3 || !polygon.iter().all(|p| finite_all(p)) {
                return Err("a polygon needs at least 3 finite vertices".into());
            }
            Ok(RegionShape::Polygon(polygon.clone()))
        }
        _ => Err("give either min and max, or polygon".into()),
    }
}

/// A joint target: a named pose or values within the group's limits (continuous joints' angles
/// taken in (−π, π]), with a positive tolerance; or what is wrong with the target.
fn resolve_joint_target(
    robot: &RobotModel,
    layout: &GroupLayout,
    target: &RawTarget,
) -> Result<JointTarget, String> {
    let (label, values, tolerance) = match target {
        RawTarget::Named(pose) => (Some(pose.clone()), None, None),
        RawTarget::Values(v) => (None, Some(v.clone()), None),
        RawTarget::Table(t) => {
            if t.min.is_some() || t.max.is_some() || t.polygon.is_some() || t.theta.is_some() {
                return Err(format!(
                    "'{}' is a joint group: give pose or values, and tolerance",
                    layout.name
                ));
            }
            (t.pose.clone(), t.values.clone(), t.tolerance)
        }
    };
    let values = joint_values(robot, layout, label.as_deref(), values)?;
    // A continuous joint's target is an angle: kept in (−π, π], where its state lives.
    let values = values
        .iter()
        .zip(&layout.wraps)
        .map(|(&v, &wraps)| if wraps { angle_difference(v, 0.0) } else { v })
        .collect();
    let tolerance = tolerance.unwrap_or(DEFAULT_TOLERANCE);
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err("tolerance must be positive".into());
    }
    Ok(JointTarget {
        label,
        values,
        tolerance,
    })
}

/// The values of a joint target, given as exactly one of a named pose of the group or values:
/// one finite value per variable, each within its limits unless it wraps.
fn joint_values(
    robot: &RobotModel,
    layout: &GroupLayout,
    pose: Option<&str>,
    values: Option<Vec<f64>>,
) -> Result<Vec<f64>, String> {
    let values = match (pose, values) {
        (Some(pose), None) => robot
            .named_pose(&layout.name, pose)
            .ok_or_else(|| format!("group '{}' has no named pose '{pose}'", layout.name))?,
        (None, Some(values)) => values,
        _ => return Err("give exactly one of pose or values".into()),
    };
    let variable = |k: usize| robot.variables()[layout.variables[k]].name.clone();
    if let Some(problem) =
        group_values_problem(&layout.name, layout.variables.len(), &values, variable)
    {
        return Err(problem);
    }
    for (k, &v) in values.iter().enumerate() {
        let [lo, hi] = layout.bounds[k];
        if !layout.wraps[k] && (v < lo - 1e-9 || v > hi + 1e-9) {
            let name = &robot.variables()[layout.variables[k]].name;
            return Err(format!(
                "{name} = {} is outside its limits [{lo}, {hi}]",
                readable(v)
            ));
        }
    }
    Ok(values)
}

/// The parameters of Algorithm 1: the defaults, with what the file sets checked and applied:
/// named choices, numbers, then the plan options and the selectors' constants.
pub(super) fn resolve_parameters(
    src: &Source<'_>,
    raw: &RawParameters,
) -> Result<Parameters, ProblemError> {
    let mut p = Parameters::default();
    resolve_choices(src, raw, &mut p)?;
    resolve_numbers(src, raw, &mut p)?;
    if let Some(s) = raw.simplify {
        p.simplify = s;
    }
    if let Some(s) = raw.swept_check {
        p.swept_check = s;
    }
    if let Some(mdp) = &raw.mdp {
        p.mdp = *mdp.get_ref();
        p.mdp
            .check()
            .map_err(|m| src.invalid(mdp.span(), "parameters.mdp", m))?;
    }
    if let Some(d) = &raw.dijkstra {
        p.dijkstra = *d.get_ref();
        p.dijkstra
            .costs()
            .map_err(|e| src.invalid(d.span(), "parameters.dijkstra", e.to_string()))?;
    }
    Ok(p)
}

/// The parameters chosen by name: selector, records mode, HaveSolution, segment counting,
/// collision checker.
fn resolve_choices(
    src: &Source<'_>,
    raw: &RawParameters,
    p: &mut Parameters,
) -> Result<(), ProblemError> {
    if let Some(s) = &raw.selector {
        p.selector = SelectorKind::parse(s.get_ref())
            .map_err(|message| src.invalid(s.span(), "parameters.selector", message))?;
    }
    if let Some(r) = &raw.records {
        p.records = RecordsMode::parse(r.get_ref())
            .map_err(|message| src.invalid(r.span(), "parameters.records", message))?;
    }
    if let Some(h) = &raw.have_solution {
        p.have_solution = HaveSolution::parse(h.get_ref())
            .map_err(|message| src.invalid(h.span(), "parameters.have_solution", message))?;
    }
    if let Some(c) = &raw.segment_counting {
        let (all, name_of) = (&SegmentCounting::ALL, SegmentCounting::name);
        p.segment_counting = parse_named(all, name_of, "segment counting", c.get_ref())
            .map_err(|message| src.invalid(c.span(), "parameters.segment_counting", message))?;
    }
    if let Some(c) = &raw.collision_checker {
        p.collision_checker = CollisionChecker::parse(c.get_ref())
            .map_err(|message| src.invalid(c.span(), "parameters.collision_checker", message))?;
    }
    Ok(())
}

/// The numeric parameters: Δt, MaxT, resolution and range (positive, the last two within their
/// limits), seed and iterations.
fn resolve_numbers(
    src: &Source<'_>,
    raw: &RawParameters,
    p: &mut Parameters,
) -> Result<(), ProblemError> {
    let positive =
        |v: &Option<Spanned<f64>>, key: &str, target: &mut f64| -> Result<(), ProblemError> {
            if let Some(v) = v {
                let x = *v.get_ref();
                if !(x.is_finite() && x > 0.0) {
                    return Err(src.invalid(
                        v.span(),
                        key,
                        format!("must be a positive number, got {x}"),
                    ));
                }
                *target = x;
            }
            Ok(())
        };
    positive(&raw.dt, "parameters.dt", &mut p.dt)?;
    positive(&raw.max_time, "parameters.max_time", &mut p.max_time)?;
    positive(&raw.resolution, "parameters.resolution", &mut p.resolution)?;
    positive(&raw.range, "parameters.range", &mut p.range_fraction)?;
    // A fraction of a space's extent: a step beyond the whole space is the whole space, and a
    // huge fraction overflows the planner's range to infinity.
    // Each motion is checked in up to 1/resolution segments: below MIN_RESOLUTION one check
    // runs for minutes (and the segment count overflows near f64's smallest numbers).
    if let Some(r) = raw
        .resolution
        .as_ref()
        .filter(|r| *r.get_ref() < MIN_RESOLUTION)
    {
        return Err(src.invalid(
            r.span(),
            "parameters.resolution",
            format!(
                "must be at least {MIN_RESOLUTION:e} of the planning space's extent, got {}",
                readable(*r.get_ref())
            ),
        ));
    }
    if let Some(range) = raw.range.as_ref().filter(|r| *r.get_ref() > 1.0) {
        return Err(src.invalid(
            range.span(),
            "parameters.range",
            format!(
                "must be a fraction of the planning space's extent in (0, 1], got {}",
                readable(*range.get_ref())
            ),
        ));
    }
    if let Some(seed) = raw.seed {
        p.seed = seed;
    }
    if let Some(n) = &raw.iterations {
        if *n.get_ref() == 0 {
            return Err(src.invalid(n.span(), "parameters.iterations", "must be at least 1"));
        }
        p.budget = BudgetMode::Iterations(*n.get_ref());
    }
    Ok(())
}

/// A base region that cannot hold a valid state is refused, naming the vertex and the
/// obstacle: one whose bounding box lies inside an upright obstacle's footprint (a box turned
/// about z only, or a cylinder standing on its axis), where the robot (in its initial arm pose)
/// collides with that obstacle at the region's centre. The base's origin then lies over the
/// obstacle wherever it is in the region, and the obstacle is at a height the robot occupies,
/// so every state of the region collides (the planner would spend MaxT sampling goals there).
/// Tilted obstacles are not judged.
pub(super) fn check_regions(
    src: &Source<'_>,
    raw: &RawTask,
    (robot, layouts, scene): (&RobotModel, &[GroupLayout], &CollisionScene),
    task: &TaskGraph<TaskRegion>,
    initial_state: &[f64],
) -> Result<(), ProblemError> {
    let Some(base) = layouts.iter().position(|l| l.is_base) else {
        return Ok(());
    };
    let layout = &layouts[base];
    for (i, vertex) in raw.vertices.iter().enumerate() {
        let name = vertex.get_ref().name.get_ref();
        let region = task.vertex(name).and_then(|v| task.payload(v));
        let Some(Some(GroupConstraint::Base(region))) = region.map(|r| &r.constraints[base]) else {
            continue;
        };
        let (min, max) = region.shape.bounding_box();
        let mut state = initial_state.to_vec();
        state[layout.variables[0]] = 0.5 * (min[0] + max[0]);
        state[layout.variables[1]] = 0.5 * (min[1] + max[1]);
        let corners = [min, [max[0], min[1]], max, [min[0], max[1]]];
        for o in scene.obstacles() {
            let blocked = corners.iter().all(|&p| footprint_contains(o, p))
                && CollisionScene::new(vec![o.clone()])
                    .is_ok_and(|alone| robot.in_collision_with_scene(&state, &alone));
            if blocked {
                let key = format!("task.vertices[{i}] ({name}).{}", layout.name);
                return Err(src.invalid(
                    src.key_span(vertex.span(), &layout.name),
                    &key,
                    format!(
                        "the base region lies inside obstacle '{}': no state of it is collision-free",
                        o.name
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Whether the ground point `p` lies over `o`'s footprint, for an obstacle standing upright
/// (its z axis vertical); a tilted obstacle's footprint is not judged (false).
fn footprint_contains(o: &Obstacle, [x, y]: [f64; 2]) -> bool {
    let up = o.pose.rotation * nalgebra::Vector3::z();
    if (up.z - 1.0).abs() > 1e-12 {
        return false;
    }
    // The point in the obstacle's frame: upright, so only its turn about z matters.
    let local = o
        .pose
        .inverse_transform_point(&nalgebra::Point3::new(x, y, o.pose.translation.z));
    match o.shape {
        ObstacleShape::Box { half_extents: h } => local.x.abs() <= h[0] && local.y.abs() <= h[1],
        ObstacleShape::Cylinder { radius, .. } => local.x.hypot(local.y) <= radius,
    }
}

/// Every base region must meet the feasibility map, unless the map says what lies outside it:
/// under the default `outside = "range_minimum"` a region wholly off the map rates every plan
/// into it at the darkest value, which is a map that was drawn for another world, not a choice.
pub(super) fn check_regions_on_map(
    src: &Source<'_>,
    raw: &RawTask,
    layouts: &[GroupLayout],
    task: &TaskGraph<TaskRegion>,
    map: &FeasibilityMap,
) -> Result<(), ProblemError> {
    let Some(base) = layouts.iter().position(|l| l.is_base) else {
        return Ok(());
    };
    if map.outside() != OutsideValue::RangeMinimum {
        return Ok(());
    }
    let Bounds2 {
        min: [x0, y0],
        max: [x1, y1],
    } = map.grid().bounds();
    for (i, vertex) in raw.vertices.iter().enumerate() {
        let name = vertex.get_ref().name.get_ref();
        let region = task.vertex(name).and_then(|v| task.payload(v));
        let Some(Some(GroupConstraint::Base(region))) = region.map(|r| &r.constraints[base]) else {
            continue;
        };
        let ([lx, ly], [hx, hy]) = region.shape.bounding_box();
        if hx < x0 || lx > x1 || hy < y0 || ly > y1 {
            let layout = &layouts[base];
            return Err(src.invalid(
                src.key_span(vertex.span(), &layout.name),
                &format!("task.vertices[{i}] ({name}).{}", layout.name),
                format!(
                    "the base region [{lx}, {ly}]..[{hx}, {hy}] lies off the feasibility map x = [{x0}, {x1}], y = [{y0}, {y1}]: widen the map's bounds, or set its `outside` value"
                ),
            ));
        }
    }
    Ok(())
}
