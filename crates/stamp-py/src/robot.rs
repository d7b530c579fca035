//! `stamp.Robot` and `stamp.Group`.

use crate::convert::{matrix, state_vec, vector};
use crate::errors::robot_error;
use crate::upstream::pr2_model::{self as model, RobotModel};
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;

/// A robot model from a URDF (and SRDF): state layout, joint groups, named poses, forward
/// kinematics and self-collision.
///
/// A full state `q` is a 1-D array of `len(joint_names)` floats: `base_x`, `base_y`,
/// `base_theta`, then the joints. Every method checks its length and values and raises
/// `RobotError` rather than guessing.
#[pyclass(frozen, name = "Robot", module = "stamp")]
pub struct PyRobot {
    model: Arc<RobotModel>,
}

impl PyRobot {
    /// Wraps a model (shared with a problem).
    pub fn from_model(model: Arc<RobotModel>) -> Self {
        Self { model }
    }
}

/// Refuses a state of the wrong length or with a non-finite value.
pub fn check_shape(robot: &RobotModel, state: &[f64]) -> PyResult<()> {
    model::check_state(robot, state, false).map_err(robot_error)
}

#[pymethods]
impl PyRobot {
    /// Loads a URDF (a `.xacro` one expanded by the `xacro` program on PATH) with an optional
    /// SRDF. `package_path` lists directories searched for `package://` meshes (then those of
    /// `ROS_PACKAGE_PATH`); `allow_missing_meshes` replaces meshes that cannot be found by small
    /// spheres (see `warnings`) instead of raising `RobotError`.
    #[staticmethod]
    #[pyo3(signature = (urdf, srdf=None, package_path=Vec::new(), allow_missing_meshes=false))]
    fn load(
        py: Python<'_>,
        urdf: PathBuf,
        srdf: Option<PathBuf>,
        package_path: Vec<PathBuf>,
        allow_missing_meshes: bool,
    ) -> PyResult<Self> {
        let loaded =
            py.detach(|| model::load(&urdf, srdf.as_deref(), package_path, allow_missing_meshes));
        Ok(Self::from_model(Arc::new(loaded.map_err(robot_error)?)))
    }

    /// The robot's name from the URDF.
    #[getter]
    fn name(&self) -> String {
        model::name(&self.model)
    }

    /// Names of the full state's coordinates, in state order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        model::variable_names(&self.model)
    }

    /// `(lower, upper)` limits of every state coordinate: float64 array of shape (dim, 2),
    /// ±inf where unbounded.
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        limits_matrix(py, &model::limits(&self.model), None)
    }

    /// Every joint group by name.
    #[getter]
    fn groups<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let names = model::variable_names(&self.model);
        let limits = model::limits(&self.model);
        let out = PyDict::new(py);
        for group in model::groups(&self.model) {
            let value = PyGroup {
                limits: limits_matrix(py, &limits, Some(&group.variables))?.unbind(),
                variables: group.variables.iter().map(|&v| names[v].clone()).collect(),
                indices: group.variables,
                joints: group.joints,
                planning: group.planning,
                name: group.name.clone(),
            };
            out.set_item(group.name, Py::new(py, value)?)?;
        }
        Ok(out)
    }

    /// Named poses from the SRDF: group name → pose name → values in the group's coordinate
    /// order (see `Group.variables`).
    #[getter]
    fn named_poses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for (group, name, values) in model::named_poses(&self.model) {
            let poses = match out.get_item(&group)? {
                Some(poses) => poses.cast_into::<PyDict>()?,
                None => {
                    let poses = PyDict::new(py);
                    out.set_item(&group, &poses)?;
                    poses
                }
            };
            poses.set_item(name, vector(py, &values)?)?;
        }
        Ok(out)
    }

    /// Warnings from loading (e.g. meshes replaced by spheres).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        model::warnings(&self.model)
    }

    /// The default state: base at the origin, every joint at 0 or its limit nearest 0.
    fn default_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_vec(py, model::default_state(&self.model)))
    }

    /// A copy of `q` with pose `name` of `group` written into the group's coordinates.
    fn apply_named_pose<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLike1<'_, f64, AllowTypeChange>,
        group: &str,
        name: &str,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let state = model::apply_named_pose(&self.model, &state_vec(&q), group, name)
            .map_err(robot_error)?;
        Ok(PyArray1::from_vec(py, state))
    }

    /// Every link's world pose at `q`: dict link name → 4×4 float64 homogeneous matrix.
    /// `q` must be within the joint limits.
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLike1<'_, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let state = state_vec(&q);
        let poses = model::fk(&self.model, &state).map_err(robot_error)?;
        let out = PyDict::new(py);
        for (link, pose) in poses {
            let rows: Vec<Vec<f64>> = pose.iter().map(|r| r.to_vec()).collect();
            out.set_item(link, matrix(py, &rows, 4)?)?;
        }
        Ok(out)
    }

    /// Whether any two checked links intersect at `q` (self-collision only; against a
    /// problem's world use `Problem.robot_valid`). The GIL is released while checking.
    fn in_collision(
        &self,
        py: Python<'_>,
        q: PyArrayLike1<'_, f64, AllowTypeChange>,
    ) -> PyResult<bool> {
        let state = state_vec(&q);
        let robot = &*self.model;
        py.detach(|| model::in_self_collision(robot, &state))
            .map_err(robot_error)
    }

    fn __repr__(&self) -> String {
        format!(
            "<stamp.Robot {:?}: {} coordinates>",
            model::name(&self.model),
            model::variable_names(&self.model).len()
        )
    }
}

/// Rows `(lower, upper)` for the given state indices (all when `None`).
fn limits_matrix<'py>(
    py: Python<'py>,
    limits: &[(f64, f64)],
    indices: Option<&[usize]>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<Vec<f64>> = match indices {
        Some(indices) => indices
            .iter()
            .map(|&i| vec![limits[i].0, limits[i].1])
            .collect(),
        None => limits.iter().map(|&(l, u)| vec![l, u]).collect(),
    };
    matrix(py, &rows, 2)
}

/// A joint group: the coordinates it spans and their limits.
#[pyclass(frozen, name = "Group", module = "stamp")]
pub struct PyGroup {
    name: String,
    joints: Vec<String>,
    variables: Vec<String>,
    indices: Vec<usize>,
    limits: Py<PyArray2<f64>>,
    planning: bool,
}

#[pymethods]
impl PyGroup {
    /// The group's name.
    #[getter]
    fn name(&self) -> String {
        self.name.clone()
    }

    /// Its joints as the SRDF names them (the planar base joint stands for three coordinates).
    #[getter]
    fn joints(&self) -> Vec<String> {
        self.joints.clone()
    }

    /// The full-state coordinates it spans, in order.
    #[getter]
    fn variables(&self) -> Vec<String> {
        self.variables.clone()
    }

    /// The state indices of `variables`.
    #[getter]
    fn indices(&self) -> Vec<usize> {
        self.indices.clone()
    }

    /// `(lower, upper)` of each coordinate: float64 array of shape (len(variables), 2).
    #[getter]
    fn limits(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.limits.clone_ref(py)
    }

    /// Whether it is a planning group (a joint group of the task motion multigraph).
    #[getter]
    fn planning(&self) -> bool {
        self.planning
    }

    fn __repr__(&self) -> String {
        format!(
            "<stamp.Group {:?}: {}>",
            self.name,
            self.variables.join(", ")
        )
    }
}

/// Adds this file's classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add_class::<PyGroup>()?;
    Ok(())
}
