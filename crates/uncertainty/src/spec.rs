//! The file form of a feasibility map, as problem files write it.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::builders::{
    Area, AreasSpec, DistanceFalloff, FalloffProfile, PngPlacement, WallSpec, areas,
    distance_to_walls, from_png_file,
};
use crate::error::MapError;
use crate::geometry::{Bounds2, Wall2d};
use crate::map::{FeasibilityMap, Grid, Lookup, OutsideValue};
use crate::probability::{Probability, ValueRange};
use crate::ros_map::OccupancyGrid;

/// Obstacles a map brings to the world: ground-plane boxes standing `height` metres tall.
#[derive(Debug, Clone, PartialEq)]
pub struct MapObstacles {
    /// The boxes' footprints, axis-aligned.
    pub boxes: Vec<Bounds2>,
    /// Their height, metres, positive and finite.
    pub height: f64,
}

/// A feasibility map described in a problem file, selected by `builder`. Unknown keys are
/// errors. Every variant also takes `range` (default `[0.1, 1.0]`), `lookup` (default
/// `"nearest"`) and `outside` (default `"range_minimum"`).
///
/// ```toml
/// [map]
/// builder = "distance_to_walls"
/// resolution = 0.05
/// bright_distance = 0.5
/// dark_distance = 2.5
/// ```
///
/// ```toml
/// [map]
/// builder = "areas"
/// bounds = { min = [0.0, 0.0], max = [20.0, 12.0] }
/// resolution = 0.05
/// background = 1.0
/// areas = [{ shape = "circle", center = [8.0, 6.0], radius = 2.0, value = 0.1 }]
/// ```
///
/// ```toml
/// [map]
/// builder = "png"
/// path = "office1.png"
/// origin = [0.0, 0.0]
/// resolution = 0.05
/// ```
///
/// ```toml
/// [map]
/// builder = "ros_map"
/// path = "office.yaml"
/// occupied_as_obstacles = true
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "builder", rename_all = "snake_case", deny_unknown_fields)]
pub enum MapSpec {
    /// [`distance_to_walls`] of the world's wall footprints plus any listed here.
    DistanceToWalls {
        /// Map rectangle; default the bounding box of all walls.
        bounds: Option<Bounds2>,
        /// Metres per cell.
        resolution: f64,
        /// Distance (metres) up to which cells are fully bright; default 0.5.
        #[serde(default = "default_bright_distance")]
        bright_distance: f64,
        /// Distance (metres) from which cells are fully dark; default 2.5.
        #[serde(default = "default_dark_distance")]
        dark_distance: f64,
        /// Curve between the two; default linear.
        #[serde(default)]
        profile: FalloffProfile,
        /// Walls in addition to the world's.
        #[serde(default)]
        walls: Vec<Wall2d>,
        /// Whether the world's obstacles (furniture) count as walls; default true. `false` models
        /// a localiser whose map holds the building's walls only, so furniture neither helps
        /// nor hides it.
        #[serde(default = "default_true")]
        obstacles: bool,
        /// Value range.
        #[serde(default)]
        range: ValueRange,
        /// Point lookup.
        #[serde(default)]
        lookup: Lookup,
        /// Value outside the map.
        #[serde(default)]
        outside: OutsideValue,
    },
    /// [`areas`] over a background.
    Areas {
        /// Map rectangle.
        bounds: Bounds2,
        /// Metres per cell.
        resolution: f64,
        /// Value where no area lies; default 1.0.
        #[serde(default = "default_background")]
        background: Probability,
        /// Areas in painting order (later override earlier).
        #[serde(default)]
        areas: Vec<Area>,
        /// Soft-edge width in metres; default 0 (hard edges).
        #[serde(default)]
        soft_edge: f64,
        /// Value range.
        #[serde(default)]
        range: ValueRange,
        /// Point lookup.
        #[serde(default)]
        lookup: Lookup,
        /// Value outside the map.
        #[serde(default)]
        outside: OutsideValue,
    },
    /// A grayscale PNG (white = 1.0), see [`from_png_file`].
    Png {
        /// Image file; relative paths are relative to the problem file's directory.
        path: PathBuf,
        /// World position of the image's lower-left corner.
        origin: [f64; 2],
        /// Metres per pixel.
        resolution: f64,
        /// Value range.
        #[serde(default)]
        range: ValueRange,
        /// Point lookup.
        #[serde(default)]
        lookup: Lookup,
        /// Value outside the map.
        #[serde(default)]
        outside: OutsideValue,
    },
    /// A ROS map_server map (YAML and PGM or PNG image), see [`OccupancyGrid`]: free cells at
    /// the range maximum, occupied and unknown ones at its minimum, scale mode's partial
    /// occupancy linearly between.
    RosMap {
        /// The map_server YAML file; relative paths are relative to the problem file's
        /// directory (and the YAML's `image` to the YAML's).
        path: PathBuf,
        /// Whether the occupied cells also become obstacles of the world, merged into boxes
        /// ([`OccupancyGrid::occupied_boxes`]); default false.
        #[serde(default)]
        occupied_as_obstacles: bool,
        /// Height (metres) of those obstacles; default 2.0, above anything the PR2 reaches.
        #[serde(default = "default_obstacle_height")]
        obstacle_height: f64,
        /// Value range.
        #[serde(default)]
        range: ValueRange,
        /// Point lookup.
        #[serde(default)]
        lookup: Lookup,
        /// Value outside the map.
        #[serde(default)]
        outside: OutsideValue,
    },
    /// The same value everywhere (a world without uncertainty, or a uniform one).
    Uniform {
        /// Map rectangle.
        bounds: Bounds2,
        /// Metres per cell.
        resolution: f64,
        /// The value; default 1.0.
        #[serde(default = "default_background")]
        value: Probability,
        /// Value range.
        #[serde(default)]
        range: ValueRange,
        /// Value outside the map.
        #[serde(default)]
        outside: OutsideValue,
    },
}

fn default_bright_distance() -> f64 {
    DistanceFalloff::default().bright_distance
}

fn default_dark_distance() -> f64 {
    DistanceFalloff::default().dark_distance
}

fn default_true() -> bool {
    true
}

fn default_obstacle_height() -> f64 {
    2.0
}

fn default_background() -> Probability {
    Probability::ONE
}

impl MapSpec {
    /// Whether [`MapSpec::build`] wants the footprints of the world's obstacles among
    /// `world_walls`, or those of its walls only (`obstacles = false`).
    pub fn counts_obstacles(&self) -> bool {
        match self {
            Self::DistanceToWalls { obstacles, .. } => *obstacles,
            _ => true,
        }
    }

    /// Builds the map. `base_dir` resolves relative image and YAML paths; `world_walls` are the
    /// ground-plane footprints of the world's obstacles, used by `distance_to_walls` (other
    /// builders ignore them).
    pub fn build(
        &self,
        base_dir: &Path,
        world_walls: &[Wall2d],
    ) -> Result<FeasibilityMap, MapError> {
        self.build_with_obstacles(base_dir, world_walls)
            .map(|(map, _)| map)
    }

    /// [`MapSpec::build`], and the obstacles the map brings to the world: those of a
    /// `ros_map` with `occupied_as_obstacles`, `None` for every other map.
    pub fn build_with_obstacles(
        &self,
        base_dir: &Path,
        world_walls: &[Wall2d],
    ) -> Result<(FeasibilityMap, Option<MapObstacles>), MapError> {
        let map = match self {
            Self::RosMap {
                path,
                occupied_as_obstacles,
                obstacle_height,
                range,
                lookup,
                outside,
            } => {
                let height = occupied_as_obstacles.then_some(*obstacle_height);
                let (map, obstacles) = ros_map(&base_dir.join(path), *range, height)?;
                return Ok((map.with_lookup(*lookup).with_outside(*outside), obstacles));
            }
            Self::DistanceToWalls {
                bounds,
                resolution,
                bright_distance,
                dark_distance,
                profile,
                walls,
                obstacles: _,
                range,
                lookup,
                outside,
            } => {
                let falloff = DistanceFalloff {
                    bright_distance: *bright_distance,
                    dark_distance: *dark_distance,
                    profile: *profile,
                };
                let spec = wall_spec(*bounds, *resolution, falloff, *range, world_walls, walls)?;
                distance_to_walls(&spec)?
                    .with_lookup(*lookup)
                    .with_outside(*outside)
            }
            Self::Areas {
                bounds,
                resolution,
                background,
                areas: list,
                soft_edge,
                range,
                lookup,
                outside,
            } => {
                let spec = AreasSpec {
                    bounds: *bounds,
                    resolution: *resolution,
                    background: *background,
                    areas: list.clone(),
                    soft_edge: *soft_edge,
                    range: *range,
                };
                areas(&spec)?.with_lookup(*lookup).with_outside(*outside)
            }
            Self::Png {
                path,
                origin,
                resolution,
                range,
                lookup,
                outside,
            } => {
                let placement = PngPlacement {
                    origin: *origin,
                    resolution: *resolution,
                    range: *range,
                };
                from_png_file(&base_dir.join(path), &placement)?
                    .with_lookup(*lookup)
                    .with_outside(*outside)
            }
            Self::Uniform {
                bounds,
                resolution,
                value,
                range,
                outside,
            } => {
                let grid = Grid::covering(*bounds, *resolution)?;
                FeasibilityMap::uniform(grid, *value, *range).with_outside(*outside)
            }
        };
        Ok((map, None))
    }
}

/// A ROS map's feasibility map and, given a height, the boxes of its occupied cells.
fn ros_map(
    path: &Path,
    range: ValueRange,
    obstacle_height: Option<f64>,
) -> Result<(FeasibilityMap, Option<MapObstacles>), MapError> {
    let grid = OccupancyGrid::load(path)?;
    let obstacles = match obstacle_height {
        Some(height) if !(height.is_finite() && height > 0.0) => {
            return Err(MapError::InvalidObstacleHeight { value: height });
        }
        Some(height) => Some(MapObstacles {
            boxes: grid.occupied_boxes(),
            height,
        }),
        None => None,
    };
    Ok((grid.feasibility(range), obstacles))
}

/// The distance-to-walls map's inputs: the world's walls and the spec's own, each validated,
/// and the bounds given or, without them, the walls' bounding box.
fn wall_spec(
    bounds: Option<Bounds2>,
    resolution: f64,
    falloff: DistanceFalloff,
    range: ValueRange,
    world_walls: &[Wall2d],
    walls: &[Wall2d],
) -> Result<WallSpec, MapError> {
    let all_walls: Vec<Wall2d> = world_walls.iter().chain(walls).cloned().collect();
    for (index, wall) in all_walls.iter().enumerate() {
        wall.validate()
            .map_err(|reason| MapError::InvalidWall { index, reason })?;
    }
    let bounds = match bounds {
        Some(bounds) => bounds,
        None => all_walls
            .iter()
            .map(|wall| wall.oriented_box().aabb())
            .reduce(|a, b| a.union(&b))
            .ok_or(MapError::NoBounds)?,
    };
    Ok(WallSpec {
        bounds,
        resolution,
        walls: all_walls,
        falloff,
        range,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Problem {
        map: MapSpec,
    }

    fn parse(text: &str) -> Result<MapSpec, toml::de::Error> {
        toml::from_str::<Problem>(text).map(|p| p.map)
    }

    #[test]
    fn distance_spec_uses_world_walls_and_defaults() {
        let spec = parse(
            "[map]\nbuilder = \"distance_to_walls\"\nresolution = 0.1\n\
             bounds = { min = [0.0, 0.0], max = [6.0, 6.0] }\n",
        )
        .expect("valid");
        let walls = [Wall2d::Rectangle {
            center: [0.0, 3.0],
            size: [0.2, 6.0],
            angle: 0.0,
        }];
        let map = spec.build(Path::new("."), &walls).expect("builds");
        assert_eq!(map.lookup(), Lookup::Nearest);
        assert_eq!(map.range(), ValueRange::PAPER);
        assert_eq!(map.value_at(0.2, 3.0).get(), 1.0);
        assert!((map.value_at(5.0, 3.0).get() - 0.1).abs() < 1e-12);
    }

    #[test]
    fn distance_spec_counts_obstacles_unless_told_not_to() {
        let base = "[map]\nbuilder = \"distance_to_walls\"\nresolution = 0.1\n";
        assert!(parse(base).expect("valid").counts_obstacles());
        let walls_only = parse(&format!("{base}obstacles = false\n")).expect("valid");
        assert!(!walls_only.counts_obstacles());
        let areas = parse(
            "[map]\nbuilder = \"areas\"\nresolution = 0.1\n\
             bounds = { min = [0.0, 0.0], max = [1.0, 1.0] }\n",
        )
        .expect("valid");
        assert!(areas.counts_obstacles());
        assert!(parse(&format!("{base}obstacles = 1\n")).is_err());
    }

    #[test]
    fn distance_spec_without_bounds_takes_the_walls_box() {
        let spec = parse(
            "[map]\nbuilder = \"distance_to_walls\"\nresolution = 0.5\nlookup = \"bilinear\"\n\
             outside = { value = 0.4 }\n\
             walls = [{ shape = \"segment\", from = [0.0, 0.0], to = [4.0, 2.0], thickness = 0.1 }]\n",
        )
        .expect("valid");
        let map = spec.build(Path::new("."), &[]).expect("builds");
        let b = map.grid().bounds();
        assert!(b.min[0] < 0.0 && b.max[0] > 4.0 && b.max[1] > 2.0);
        assert_eq!(map.lookup(), Lookup::Bilinear);
        assert_eq!(
            map.outside(),
            OutsideValue::Value(Probability::new(0.4).expect("valid"))
        );
        let empty =
            parse("[map]\nbuilder = \"distance_to_walls\"\nresolution = 0.5\n").expect("valid");
        assert!(matches!(
            empty.build(Path::new("."), &[]),
            Err(MapError::NoBounds)
        ));
    }

    #[test]
    fn areas_spec_builds_the_listed_areas() {
        let spec = parse(
            "[map]\nbuilder = \"areas\"\nresolution = 0.1\nbackground = 0.9\n\
             bounds = { min = [0.0, 0.0], max = [4.0, 4.0] }\n\
             [[map.areas]]\nshape = \"rectangle\"\nmin = [1.0, 1.0]\nmax = [2.0, 2.0]\nvalue = 0.2\n\
             [[map.areas]]\nshape = \"polygon\"\nvertices = [[3.0, 3.0], [4.0, 3.0], [4.0, 4.0]]\nvalue = 0.5\n",
        )
        .expect("valid");
        let map = spec.build(Path::new("."), &[]).expect("builds");
        assert_eq!(map.value_at(0.5, 0.5).get(), 0.9);
        assert_eq!(map.value_at(1.5, 1.5).get(), 0.2);
        assert_eq!(map.value_at(3.9, 3.5).get(), 0.5);
    }

    #[test]
    fn unknown_keys_and_builders_are_rejected() {
        assert!(parse("[map]\nbuilder = \"areas\"\nresolution = 0.1\nbounds = { min = [0.0, 0.0], max = [1.0, 1.0] }\ncolour = 3\n").is_err());
        assert!(parse("[map]\nbuilder = \"fog\"\nresolution = 0.1\n").is_err());
        assert!(parse(
            "[map]\nbuilder = \"areas\"\nresolution = 0.1\nbounds = { min = [0.0, 0.0], max = [1.0, 1.0] }\n\
             areas = [{ shape = \"circle\", center = [0.0, 0.0], radius = 1.0, value = 0.1, blur = 2 }]\n"
        )
        .is_err());
        assert!(parse("[map]\nbuilder = \"uniform\"\nresolution = 0.1\nbounds = { min = [0.0, 0.0], max = [1.0, 1.0] }\nvalue = 1.1\n").is_err());
    }

    #[test]
    fn png_spec_resolves_relative_paths() {
        let dir = tempfile::tempdir().expect("temp dir");
        // Gray 51 = 0.2, then white.
        let png = crate::builders::tests::encode(
            2,
            1,
            png::ColorType::Grayscale,
            png::BitDepth::Eight,
            &[51, 255],
        );
        std::fs::write(dir.path().join("m.png"), png).expect("writes");
        let spec = parse(
            "[map]\nbuilder = \"png\"\npath = \"m.png\"\norigin = [5.0, 5.0]\nresolution = 0.5\n",
        )
        .expect("valid");
        let loaded = spec.build(dir.path(), &[]).expect("builds");
        assert!((loaded.value_at(5.1, 5.1).get() - 0.2).abs() < 0.5 / 255.0 + 1e-12);
        assert!(matches!(
            spec.build(Path::new("/nonexistent"), &[]),
            Err(MapError::Io { .. })
        ));
    }

    #[test]
    fn ros_map_spec_resolves_the_yaml_then_the_image_and_brings_boxes() {
        let dir = tempfile::tempdir().expect("temp dir");
        let maps = dir.path().join("maps");
        std::fs::create_dir_all(maps.join("images")).expect("creates");
        std::fs::write(
            maps.join("lab.yaml"),
            "image: images/lab.pgm\nresolution: 0.5\norigin: [1.0, 1.0, 0.0]\nnegate: 0\n\
             occupied_thresh: 0.65\nfree_thresh: 0.196\n",
        )
        .expect("writes");
        // Bottom row occupied, top row free.
        let pgm = [b"P5 2 2 255\n".as_slice(), &[255, 255, 0, 0]].concat();
        std::fs::write(maps.join("images/lab.pgm"), pgm).expect("writes");
        let base = "[map]\nbuilder = \"ros_map\"\npath = \"maps/lab.yaml\"\n";
        let plain = parse(base).expect("valid");
        let (map, obstacles) = plain.build_with_obstacles(dir.path(), &[]).expect("builds");
        assert_eq!(obstacles, None);
        assert_eq!(map.value_at(1.25, 1.75).get(), 1.0);
        assert!((map.value_at(1.25, 1.25).get() - 0.1).abs() < 1e-12);
        let walled = parse(&format!("{base}occupied_as_obstacles = true\n")).expect("valid");
        let (_, obstacles) = walled
            .build_with_obstacles(dir.path(), &[])
            .expect("builds");
        assert_eq!(
            obstacles,
            Some(MapObstacles {
                boxes: vec![Bounds2::new([1.0, 1.0], [2.0, 1.5])],
                height: 2.0,
            })
        );
        let flat = parse(&format!(
            "{base}occupied_as_obstacles = true\nobstacle_height = 0.0\n"
        ))
        .expect("valid");
        assert!(matches!(
            flat.build_with_obstacles(dir.path(), &[]),
            Err(MapError::InvalidObstacleHeight { .. })
        ));
        assert!(matches!(
            plain.build(Path::new("/nonexistent"), &[]),
            Err(MapError::Io { .. })
        ));
    }

    #[test]
    fn uniform_spec_is_flat() {
        let spec = parse("[map]\nbuilder = \"uniform\"\nresolution = 0.5\nbounds = { min = [0.0, 0.0], max = [2.0, 1.0] }\nvalue = 0.6\n")
            .expect("valid");
        let map = spec.build(Path::new("."), &[]).expect("builds");
        assert!(map.values().iter().all(|&v| v == 0.6));
    }
}
