//! Tidy checks on the workspace's structure, from `cargo metadata` and the sources:
//!
//! * every member sits in one of the layers that `docs/ARCHITECTURE.md` lists under "Layers",
//!   and depends only on members of strictly lower layers (no arrow runs up or across);
//! * library code (not comments) of the robot-agnostic crates below stamp-core never names the
//!   PR2 (tests and `testing` modules may);
//! * every library's `lib.rs` opens with `//!` docs that say what the crate deliberately does not
//!   know.

use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `(name, manifest directory, internal dependencies, has a library target)` of every member.
struct Member {
    dir: PathBuf,
    deps: Vec<String>,
    is_lib: bool,
}

fn members() -> BTreeMap<String, Member> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .current_dir(workspace_root())
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: Value = serde_json::from_slice(&out.stdout).expect("cargo metadata prints JSON");
    let packages = meta["packages"].as_array().expect("packages");
    let names: Vec<&str> = packages
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    packages
        .iter()
        .map(|p| {
            let name = p["name"].as_str().unwrap().to_string();
            let manifest = PathBuf::from(p["manifest_path"].as_str().unwrap());
            let deps = p["dependencies"]
                .as_array()
                .unwrap()
                .iter()
                // Dev-dependencies may reach across (a test may use a sibling's test support).
                .filter(|d| d["kind"].is_null())
                .map(|d| d["name"].as_str().unwrap().to_string())
                .filter(|d| names.contains(&d.as_str()))
                .collect();
            let is_lib = p["targets"]
                .as_array()
                .unwrap()
                .iter()
                .any(|t| t["kind"].as_array().unwrap().iter().any(|k| k == "lib"));
            let dir = manifest.parent().unwrap().to_path_buf();
            (name, Member { dir, deps, is_lib })
        })
        .collect()
}

/// The layers listed in `docs/ARCHITECTURE.md`: lines `N. crate, crate, …` under `## Layers`.
fn documented_layers() -> BTreeMap<String, usize> {
    let text = std::fs::read_to_string(workspace_root().join("docs/ARCHITECTURE.md"))
        .expect("docs/ARCHITECTURE.md is readable");
    let section = text
        .split("\n## Layers")
        .nth(1)
        .expect("docs/ARCHITECTURE.md has a `## Layers` section");
    let section = section.split("\n## ").next().unwrap();
    let mut layers = BTreeMap::new();
    for line in section.lines() {
        let Some((number, crates)) = line.split_once(". ") else {
            continue;
        };
        let Ok(layer) = number.trim().parse::<usize>() else {
            continue;
        };
        for name in crates.split(',') {
            let name = name.trim().trim_matches('`');
            if !name.is_empty() {
                layers.insert(name.to_string(), layer);
            }
        }
    }
    layers
}

#[test]
fn dependencies_point_down_the_documented_layers() {
    let layers = documented_layers();
    let members = members();
    let mut wrong = Vec::new();
    for (name, member) in &members {
        let Some(&layer) = layers.get(name) else {
            wrong.push(format!("{name} is in no layer of docs/ARCHITECTURE.md"));
            continue;
        };
        for dep in &member.deps {
            match layers.get(dep) {
                Some(&below) if below < layer => {}
                Some(&other) => wrong.push(format!(
                    "{name} (layer {layer}) depends on {dep} (layer {other})"
                )),
                None => wrong.push(format!("{dep} is in no layer of docs/ARCHITECTURE.md")),
            }
        }
    }
    for name in layers.keys() {
        if !members.contains_key(name) {
            wrong.push(format!(
                "docs/ARCHITECTURE.md lists {name}, no workspace member"
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// Library code of `dir/src`, with `#[cfg(test)]` items (to the end of their file, where the
/// tests module sits) and test-support modules left out.
fn library_sources(dir: &Path) -> Vec<(PathBuf, String)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.join("src")];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).expect("a source directory is readable") {
            let path = entry.expect("a directory entry").path();
            let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
            if stem == "testing" || stem == "tests" {
                continue;
            }
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let text = std::fs::read_to_string(&path).expect("a source file is readable");
                let library = text.split("#[cfg(test)]").next().unwrap().to_string();
                out.push((path, library));
            }
        }
    }
    out
}

#[test]
fn crates_below_stamp_core_know_no_pr2_outside_tests() {
    let layers = documented_layers();
    let core = layers["stamp-core"];
    let mut wrong = Vec::new();
    for (name, member) in members() {
        // The robot's own crate is the one place that names it.
        if name == "pr2-model" || layers.get(&name).is_none_or(|&l| l >= core) {
            continue;
        }
        for (path, text) in library_sources(&member.dir) {
            for (i, line) in text.lines().enumerate() {
                // Code, not prose: a comment may say the crate knows no PR2, or use it as an example.
                let code = line.trim_start();
                if !code.starts_with("//") && code.to_lowercase().contains("pr2") {
                    wrong.push(format!("{}:{}: {}", path.display(), i + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "the PR2 named below stamp-core:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn every_library_opens_with_what_it_is_and_what_it_does_not_know() {
    let mut wrong = Vec::new();
    for (name, member) in members() {
        if !member.is_lib {
            continue;
        }
        let lib = member.dir.join("src/lib.rs");
        let text = std::fs::read_to_string(&lib).expect("lib.rs is readable");
        let docs: Vec<&str> = text.lines().take_while(|l| l.starts_with("//!")).collect();
        let docs = docs.join("\n").to_lowercase();
        if docs.is_empty() {
            wrong.push(format!("{name}: lib.rs does not open with `//!` docs"));
        } else if !["knows no", "does not know", "deliberately"]
            .iter()
            .any(|p| docs.contains(p))
        {
            wrong.push(format!(
                "{name}: lib.rs's opening docs do not say what it deliberately does not know"
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
