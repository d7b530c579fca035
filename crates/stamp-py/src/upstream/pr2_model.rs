//! Every call into `pr2-model`: loading a URDF (and SRDF), its state layout, groups, named poses,
//! forward kinematics and self-collision.

use std::path::{Path, PathBuf};

pub use pr2_model::RobotModel;

/// Loads a robot as `stamp robot` does.
pub fn load(
    urdf: &Path,
    srdf: Option<&Path>,
    package_paths: Vec<PathBuf>,
    allow_missing_meshes: bool,
) -> Result<RobotModel, String> {
    let options = pr2_model::LoadOptions {
        // As `stamp robot`: ROS's own search path after the given directories.
        package_paths: package_paths
            .into_iter()
            .chain(pr2_model::ros_package_path())
            .collect(),
        missing_mesh: if allow_missing_meshes {
            pr2_model::MissingMesh::WarnAndUsePrimitive
        } else {
            pr2_model::MissingMesh::Error
        },
        ..pr2_model::LoadOptions::default()
    };
    RobotModel::from_urdf_file(urdf, srdf, &options).map_err(|e| e.to_string())
}

/// The robot's name.
pub fn name(model: &RobotModel) -> String {
    model.name().to_owned()
}

/// Names of the full state's variables, in state order (`base_x`, `base_y`, `base_theta`, then
/// the joints).
pub fn variable_names(model: &RobotModel) -> Vec<String> {
    model.variables().iter().map(|v| v.name.clone()).collect()
}

/// `(lower, upper)` of every state variable, infinite where unbounded.
pub fn limits(model: &RobotModel) -> Vec<(f64, f64)> {
    model
        .limits()
        .into_iter()
        .map(|b| b.map_or((f64::NEG_INFINITY, f64::INFINITY), |b| (b.lower, b.upper)))
        .collect()
}

/// One joint group in plain data.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupInfo {
    /// The group's name.
    pub name: String,
    /// Its joints as the SRDF names them (the base joint stands for three variables).
    pub joints: Vec<String>,
    /// The state indices it spans.
    pub variables: Vec<usize>,
    /// Whether it is a planning group.
    pub planning: bool,
}

/// Every joint group, in the model's order.
pub fn groups(model: &RobotModel) -> Vec<GroupInfo> {
    model
        .groups()
        .iter()
        .map(|g| GroupInfo {
            name: g.name.clone(),
            joints: g.joints.clone(),
            variables: g.variables.clone(),
            planning: g.planning,
        })
        .collect()
}

/// Every named pose as `(group, name, values in the group's variable order)`.
pub fn named_poses(model: &RobotModel) -> Vec<(String, String, Vec<f64>)> {
    model
        .named_poses()
        .iter()
        .map(|p| (p.group.clone(), p.name.clone(), p.values.clone()))
        .collect()
}

/// The default state: base at the origin, every joint at 0 or its limit nearest 0.
pub fn default_state(model: &RobotModel) -> Vec<f64> {
    model.default_state()
}

/// Warnings from loading.
pub fn warnings(model: &RobotModel) -> Vec<String> {
    model.warnings().to_vec()
}

/// `state` with pose `name` of `group` written into it.
pub fn apply_named_pose(
    model: &RobotModel,
    state: &[f64],
    group: &str,
    name: &str,
) -> Result<Vec<f64>, String> {
    let mut out = state.to_vec();
    model
        .apply_named_pose(&mut out, group, name)
        .map_err(|e| e.to_string())?;
    Ok(out)
}

/// Checks a state's length and that every value is finite; with `limits`, also that each is
/// within its limits. Messages are the model's own.
pub fn check_state(model: &RobotModel, state: &[f64], limits: bool) -> Result<(), String> {
    if limits {
        return model.check_state(state).map_err(|e| e.to_string());
    }
    if state.len() != model.state_dim() {
        return Err(pr2_model::ModelError::StateLength {
            expected: model.state_dim(),
            actual: state.len(),
        }
        .to_string());
    }
    match state.iter().position(|v| !v.is_finite()) {
        // A non-finite value is refused with the message limit checks give it.
        Some(i) => {
            let (lower, upper) = self::limits(model)[i];
            Err(pr2_model::ModelError::OutOfLimits {
                joint: model.variables()[i].name.clone(),
                value: state[i],
                lower,
                upper,
            }
            .to_string())
        }
        None => Ok(()),
    }
}

/// A row-major 4×4 homogeneous transform.
pub type Homogeneous = [[f64; 4]; 4];

/// Every link's world pose as a row-major 4×4 homogeneous matrix, in the model's link order.
/// The state is checked (length, finite, limits) first.
pub fn fk(model: &RobotModel, state: &[f64]) -> Result<Vec<(String, Homogeneous)>, String> {
    check_state(model, state, true)?;
    let mut poses = pr2_model::LinkPoses::new(model);
    model.fk(state, &mut poses).map_err(|e| e.to_string())?;
    Ok(model
        .links()
        .iter()
        .zip(poses.poses())
        .map(|(link, pose)| {
            let m = pose.to_homogeneous();
            let rows = std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]));
            (link.name.clone(), rows)
        })
        .collect())
}

/// Whether two checked links intersect at `state` (checked for length and finiteness first).
pub fn in_self_collision(model: &RobotModel, state: &[f64]) -> Result<bool, String> {
    check_state(model, state, false)?;
    Ok(model.in_self_collision(state))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pr2() -> RobotModel {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/pr2");
        load(
            &dir.join("pr2.urdf"),
            Some(&dir.join("pr2.srdf")),
            Vec::new(),
            false,
        )
        .unwrap()
    }

    #[test]
    fn the_base_link_follows_the_base_variables() {
        let model = pr2();
        let mut state = default_state(&model);
        state[0] = 1.5;
        state[1] = -0.5;
        let poses = fk(&model, &state).unwrap();
        let base = poses
            .iter()
            .find(|(name, _)| name == "base_link")
            .expect("the PR2 has a base_link");
        assert_eq!(base.1[0][3], 1.5);
        assert_eq!(base.1[1][3], -0.5);
        assert_eq!(base.1[3], [0.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn bad_states_are_refused_with_the_models_messages() {
        let model = pr2();
        let message = check_state(&model, &[0.0], false).unwrap_err();
        assert!(message.contains("the model needs"), "{message}");
        let mut state = default_state(&model);
        state[4] = f64::NAN;
        let message = in_self_collision(&model, &state).unwrap_err();
        assert!(message.contains("NaN"), "{message}");
    }
}
