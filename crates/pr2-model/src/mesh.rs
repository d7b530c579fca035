//! Mesh files: `package://` resolution through a search path, and STL (binary and ASCII) reading.

use crate::error::ModelError;
use crate::xml::parse_xml;
use std::path::{Path, PathBuf};

/// Resolves a URDF mesh `uri` to candidate files, in search order.
///
/// `package://NAME/REST` is looked up in every search directory `DIR` as `DIR/NAME/REST`; when
/// `DIR` itself is the package (its last component is `NAME`, or its `package.xml` says
/// `<name>NAME</name>`), as `DIR/REST`; and as `PKG/REST` for a package `PKG` found below `DIR`
/// whose `package.xml` names it `NAME`. ROS resolves a package by that name, not by its folder
/// (MoveIt's `moveit_resources_panda_description` lives in `panda_description/`), and finds it
/// by crawling the path as rospack does, when no directory holds the file directly: at most
/// [`PACKAGE_SEARCH_DEPTH`] levels down and [`PACKAGE_SEARCH_VISITS`] folders, not into hidden
/// folders nor below a folder that is a package. `file://PATH` and plain paths are taken
/// as written, relative ones against `base_dir` (the URDF's directory).
pub(crate) fn candidate_paths(
    uri: &str,
    package_paths: &[PathBuf],
    base_dir: &Path,
) -> Vec<PathBuf> {
    if let Some(rest) = uri.strip_prefix("package://") {
        let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
        let mut candidates = Vec::new();
        for dir in package_paths {
            candidates.push(dir.join(package).join(inner));
            if dir_is_package(dir, package) {
                candidates.push(dir.join(inner));
            }
        }
        // Crawling is the slow way, taken only when no search directory holds the file directly.
        if !candidates.iter().any(|p| p.is_file()) {
            let mut visits = PACKAGE_SEARCH_VISITS;
            for dir in package_paths {
                let depth = PACKAGE_SEARCH_DEPTH;
                if let Some(found) = find_package_below(dir, package, depth, &mut visits) {
                    candidates.push(found.join(inner));
                }
            }
        }
        return candidates;
    }
    let path = Path::new(uri.strip_prefix("file://").unwrap_or(uri));
    if path.is_absolute() {
        vec![path.to_path_buf()]
    } else {
        vec![base_dir.join(path)]
    }
}

/// How many folder levels below a search directory packages are looked for.
pub const PACKAGE_SEARCH_DEPTH: usize = 4;

/// How many folders one crawl reads at most, over all search directories: a search path of
/// `/` must end quickly rather than read the whole disk.
pub const PACKAGE_SEARCH_VISITS: usize = 4_000;

/// The directories of `ROS_PACKAGE_PATH` (`:`-separated; empty entries skipped), for callers to
/// search after the paths they were given.
pub fn ros_package_path() -> Vec<PathBuf> {
    std::env::var_os("ROS_PACKAGE_PATH")
        .map(|value| split_package_path(&value))
        .unwrap_or_default()
}

fn split_package_path(value: &std::ffi::OsStr) -> Vec<PathBuf> {
    std::env::split_paths(value)
        .filter(|p| !p.as_os_str().is_empty())
        .collect()
}

/// The folder below `dir` (not `dir` itself) whose `package.xml` names `package`, crawling
/// `depth` levels in sorted order so the same tree always gives the same answer, and reading at
/// most `visits` more folders.
fn find_package_below(
    dir: &Path,
    package: &str,
    depth: usize,
    visits: &mut usize,
) -> Option<PathBuf> {
    if depth == 0 || *visits == 0 {
        return None;
    }
    *visits -= 1;
    let mut children: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|entry| entry.ok())
        .filter(|entry| entry.file_type().is_ok_and(|t| t.is_dir()))
        .filter(|entry| !entry.file_name().to_string_lossy().starts_with('.'))
        .map(|entry| entry.path())
        .collect();
    children.sort();
    for child in children {
        match manifest_name(&child) {
            Some(name) if name == package => return Some(child),
            // A package holds no packages of its own (rospack stops there too).
            Some(_) => {}
            None => {
                if let Some(found) = find_package_below(&child, package, depth - 1, visits) {
                    return Some(found);
                }
            }
        }
    }
    None
}

/// The `<name>` in `dir/package.xml`, when it has a readable one.
fn manifest_name(dir: &Path) -> Option<String> {
    let manifest = std::fs::read_to_string(dir.join("package.xml")).ok()?;
    let doc = parse_xml(&manifest, "package.xml").ok()?;
    let name = doc
        .root_element()
        .children()
        .find(|n| n.has_tag_name("name"))
        .and_then(|n| n.text())?;
    Some(name.trim().to_owned())
}

fn dir_is_package(dir: &Path, package: &str) -> bool {
    // A manifest that cannot be read names no package.
    dir.file_name().is_some_and(|name| name == package)
        || manifest_name(dir).is_some_and(|name| name == package)
}

/// Reads the vertices of an STL file (binary or ASCII), three per triangle.
pub(crate) fn read_stl(path: &Path) -> Result<Vec<[f32; 3]>, ModelError> {
    let bytes = std::fs::read(path).map_err(|source| ModelError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_stl(&bytes).map_err(|problem| ModelError::BadMesh {
        path: path.to_path_buf(),
        problem,
    })
}

/// Parses STL bytes. Binary STL may also begin with `solid`, so a file is taken as binary when
/// its size matches the triangle count in its header.
pub(crate) fn parse_stl(bytes: &[u8]) -> Result<Vec<[f32; 3]>, String> {
    if bytes.len() >= 84 {
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if count.checked_mul(50).and_then(|n| n.checked_add(84)) == Some(bytes.len()) {
            return Ok(parse_binary(&bytes[84..], count));
        }
    }
    if bytes.starts_with(b"solid") {
        let text =
            std::str::from_utf8(bytes).map_err(|_| "ASCII STL is not valid UTF-8".to_owned())?;
        return parse_ascii(text);
    }
    Err(format!(
        "not an STL file: {} bytes, neither ASCII ('solid ...') nor binary (84 + 50 per triangle)",
        bytes.len()
    ))
}

fn parse_binary(triangles: &[u8], count: usize) -> Vec<[f32; 3]> {
    let mut vertices = Vec::with_capacity(count * 3);
    for record in triangles.chunks_exact(50) {
        // 12 bytes of normal, then three vertices of 12 bytes, then 2 attribute bytes.
        for vertex in record[12..48].chunks_exact(12) {
            let coordinate = |k: usize| {
                f32::from_le_bytes([vertex[k], vertex[k + 1], vertex[k + 2], vertex[k + 3]])
            };
            vertices.push([coordinate(0), coordinate(4), coordinate(8)]);
        }
    }
    vertices
}

fn parse_ascii(text: &str) -> Result<Vec<[f32; 3]>, String> {
    let mut vertices = Vec::new();
    for (index, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if words.next() != Some("vertex") {
            continue;
        }
        let mut vertex = [0.0f32; 3];
        for coordinate in &mut vertex {
            let word = words
                .next()
                .ok_or_else(|| format!("line {}: vertex needs 3 numbers", index + 1))?;
            *coordinate = word
                .parse()
                .map_err(|_| format!("line {}: '{word}' is not a number", index + 1))?;
        }
        vertices.push(vertex);
    }
    if vertices.is_empty() || vertices.len() % 3 != 0 {
        return Err(format!(
            "ASCII STL has {} vertices, expected a positive multiple of 3",
            vertices.len()
        ));
    }
    Ok(vertices)
}

/// Writes triangles as binary STL bytes (used by tests and by tools that make fixtures).
pub fn binary_stl_bytes(triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut bytes = vec![0u8; 80];
    bytes.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
    for triangle in triangles {
        bytes.extend_from_slice(&[0u8; 12]);
        for vertex in triangle {
            for coordinate in vertex {
                bytes.extend_from_slice(&coordinate.to_le_bytes());
            }
        }
        bytes.extend_from_slice(&[0u8; 2]);
    }
    bytes
}

#[cfg(test)]
mod tests {
    use super::*;

    const TETRAHEDRON: [[[f32; 3]; 3]; 4] = [
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]],
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    ];

    #[test]
    fn binary_round_trip() {
        let bytes = binary_stl_bytes(&TETRAHEDRON);
        let vertices = parse_stl(&bytes).expect("binary STL");
        assert_eq!(vertices.len(), 12);
        assert_eq!(vertices[11], [0.0, 0.0, 1.0]);
    }

    #[test]
    fn binary_with_solid_header_is_still_binary() {
        let mut bytes = binary_stl_bytes(&TETRAHEDRON);
        bytes[..5].copy_from_slice(b"solid");
        assert_eq!(parse_stl(&bytes).expect("binary STL").len(), 12);
    }

    #[test]
    fn ascii_is_read() {
        let text = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                    vertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let vertices = parse_stl(text.as_bytes()).expect("ASCII STL");
        assert_eq!(
            vertices,
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        );
    }

    #[test]
    fn ascii_with_bad_number_names_the_line() {
        let text = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 x 0\n";
        let err = parse_stl(text.as_bytes()).expect_err("bad number");
        assert!(err.contains("line 4"), "{err}");
    }

    #[test]
    fn garbage_is_not_stl() {
        assert!(parse_stl(b"hello").is_err());
    }

    #[test]
    fn ros_package_path_splits_on_colons_and_skips_empty_entries() {
        assert_eq!(
            split_package_path(std::ffi::OsStr::new("/opt/ros/share::/home/me/ws/src:")),
            vec![
                PathBuf::from("/opt/ros/share"),
                PathBuf::from("/home/me/ws/src")
            ]
        );
    }

    #[test]
    fn package_uris_resolve_in_both_layouts() {
        let dirs = vec![PathBuf::from("/opt/ros"), PathBuf::from("/data/my_robot")];
        let found = candidate_paths("package://my_robot/meshes/a.stl", &dirs, Path::new("/u"));
        assert_eq!(
            found,
            vec![
                PathBuf::from("/opt/ros/my_robot/meshes/a.stl"),
                PathBuf::from("/data/my_robot/my_robot/meshes/a.stl"),
                PathBuf::from("/data/my_robot/meshes/a.stl"),
            ]
        );
        assert_eq!(
            candidate_paths("m/a.stl", &[], Path::new("/u")),
            vec![PathBuf::from("/u/m/a.stl")]
        );
        assert_eq!(
            candidate_paths("file:///x/a.stl", &[], Path::new("/u")),
            vec![PathBuf::from("/x/a.stl")]
        );
    }
}
