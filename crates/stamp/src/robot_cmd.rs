//! `stamp robot`: load a URDF (and SRDF) and print its groups, limits and collision summary, or
//! every link's world pose at one configuration.

use crate::error::CliError;
use pr2_model::{LoadOptions, MissingMesh, RobotModel, RobotSummary, parse_assignments};
use std::path::PathBuf;

/// Arguments of `stamp robot`.
#[derive(Debug, clap::Args)]
pub struct RobotArgs {
    /// The robot's URDF file (a `.xacro` one is expanded by the `xacro` program on PATH).
    pub urdf: PathBuf,
    /// An SRDF with joint groups, named poses and disabled collision pairs.
    #[arg(long)]
    pub srdf: Option<PathBuf>,
    /// A directory searched for `package://` meshes (repeatable), like ROS_PACKAGE_PATH.
    #[arg(long = "package-path", value_name = "DIR")]
    pub package_paths: Vec<PathBuf>,
    /// Replace meshes that cannot be found by small spheres (with a warning) instead of failing.
    #[arg(long)]
    pub allow_missing_meshes: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// Print every link's world pose (JSON) at this configuration instead, e.g.
    /// `base_x=1,torso_lift_joint=0.2`; unnamed joints are 0, the base at the origin.
    #[arg(long, value_name = "NAME=VALUE,...")]
    pub fk: Option<String>,
}

/// Runs `stamp robot`.
pub fn run(args: RobotArgs) -> Result<(), CliError> {
    let options = LoadOptions {
        // ROS's own search path comes after the directories named on the command line.
        package_paths: args
            .package_paths
            .iter()
            .cloned()
            .chain(pr2_model::ros_package_path())
            .collect(),
        missing_mesh: if args.allow_missing_meshes {
            MissingMesh::WarnAndUsePrimitive
        } else {
            MissingMesh::Error
        },
        ..LoadOptions::default()
    };
    let model = RobotModel::from_urdf_file(&args.urdf, args.srdf.as_deref(), &options)
        .map_err(CliError::bad_input)?;
    for warning in model.warnings() {
        eprintln!("stamp: warning: {warning}");
    }
    if let Some(text) = &args.fk {
        let assignments = parse_assignments(text).map_err(CliError::bad_input)?;
        let state = model
            .state_from_assignments(&assignments)
            .map_err(CliError::bad_input)?;
        let poses = model.fk_summary(&state).map_err(CliError::bad_input)?;
        crate::output::write_stdout(&format!("{}\n", to_json(&poses)?))?;
        return Ok(());
    }
    let summary = model.summary();
    if args.json {
        crate::output::write_stdout(&format!("{}\n", to_json(&summary)?))?;
    } else {
        crate::output::write_stdout(&human_summary(&summary))?;
    }
    Ok(())
}

fn to_json(value: &impl serde::Serialize) -> Result<String, CliError> {
    serde_json::to_string_pretty(value)
        .map_err(|err| CliError::Internal(format!("cannot write JSON: {err}")))
}

fn human_summary(summary: &RobotSummary) -> String {
    let mut out = format!(
        "robot {}: {} links, state of {} values\n",
        summary.name, summary.links, summary.state_dim
    );
    for group in &summary.groups {
        let role = if group.planning {
            ", planning group"
        } else {
            ""
        };
        out.push_str(&format!("group {} (dim {}{role})\n", group.name, group.dim));
        for joint in &group.joints {
            match (joint.lower, joint.upper) {
                (Some(lower), Some(upper)) => {
                    out.push_str(&format!(
                        "  {} {} [{lower}, {upper}]\n",
                        joint.name, joint.kind
                    ));
                }
                _ => out.push_str(&format!("  {} {}\n", joint.name, joint.kind)),
            }
        }
    }
    for pose in &summary.named_poses {
        let values: Vec<String> = pose
            .values
            .iter()
            .map(|(name, value)| format!("{name}={value}"))
            .collect();
        out.push_str(&format!(
            "pose {} of {}: {}\n",
            pose.name,
            pose.group,
            values.join(", ")
        ));
    }
    let collision = &summary.collision;
    let kinds: Vec<String> = collision
        .shape_kinds
        .iter()
        .map(|(kind, n)| format!("{n} {kind}"))
        .collect();
    out.push_str(&format!(
        "collision: {} shapes ({}) on {} links; {} self-collision pairs checked, skipped {} adjacent, {} by SRDF, {} touching by default\n",
        collision.shapes,
        kinds.join(", "),
        collision.links_with_geometry,
        collision.self_collision_pairs,
        collision.skipped_adjacent,
        collision.skipped_srdf,
        collision.skipped_default
    ));
    out
}
