//! Robot descriptions (URDF + SRDF) turned into joint groups, forward kinematics and collision
//! geometry; ships the project's own PR2 model.
//!
//! - [`RobotModel`] loads a URDF (through urdf-rs, with roxmltree for well-formedness and line
//!   numbers, after a bound on element nesting, [`MAX_XML_DEPTH`]) and an optional SRDF: a
//!   kinematic tree of revolute, continuous, prismatic and fixed joints below a planar base
//!   (MoveIt's virtual `world_joint`), joint groups, named poses and disabled collision pairs.
//!   Without an SRDF the PR2 defaults apply (`base`, `left_arm`, `right_arm`, `torso`).
//! - The full state is a flat `&[f64]`: `base_x, base_y, base_theta`, then the planning groups'
//!   joints in group order, then the other actuated joints in URDF order.
//! - [`RobotModel::fk`] and [`RobotModel::fk_update`] give every link's world pose on nalgebra
//!   f64; the update recomputes only the subtrees below changed joints.
//! - Collision shapes are parry primitives or convex hulls of STL meshes (`package://` resolved
//!   through a search path), checked against the `collision` crate's
//!   [`CollisionScene`](::collision::CollisionScene) and for self-collision.
//! - [`SphereModel`] covers the collision geometry with spheres for a conservative scene check
//!   (never accepting what the exact checks reject), and [`SphereBatch`] checks many states of
//!   one moving set of variables at once, eight SIMD lanes at a time (AVX2 where the processor
//!   has it, chosen at run time: [`Simd`]); the exact checks stay the reference and the default.
//! - [`RobotModel::pr2`] is the project's PR2, written from the published PR2 facts with primitive
//!   shapes (see `fixtures/pr2/README.md`).
//! - [`RobotModel::ground_outlines`] projects chosen links' collision shapes on the ground plane
//!   (the robot seen from above, for figures).
//!
//! This crate deliberately knows no planner and no task graph: it answers "where is every link"
//! and "does this state collide", nothing about which states to try.

mod collision;
mod error;
mod fk;
mod mesh;
mod model;
mod pr2;
mod srdf;
mod summary;
mod top_view;
mod urdf;
mod xacro;
mod xml;

pub use collision::{
    CollisionModel, CollisionSubset, CollisionWorkspace, LinkShape, LinkSphere,
    MISSING_MESH_FALLBACK_RADIUS, PairSkipReason, SPHERE_PROTRUSION, ShapeKind, Simd, SphereBatch,
    SphereBatchWorkspace, SphereModel, SphereScene, SweptSettings, SweptVerdict, SweptWorkspace,
};
pub use error::{ModelError, SourceLocation};
pub use fk::LinkPoses;
pub use mesh::{PACKAGE_SEARCH_DEPTH, PACKAGE_SEARCH_VISITS, binary_stl_bytes, ros_package_path};
pub use model::{
    BASE_DOF, BASE_VARIABLES, BaseJoint, Bounds, DEFAULT_BASE_JOINT, DEFAULT_PLANNING_GROUPS,
    GroupJoints, Joint, JointKind, JointValue, Link, LoadOptions, MAX_ROBOT_REACH, MissingMesh,
    NamedPose, PR2_LEFT_ARM, PR2_RIGHT_ARM, RobotModel, StateVariable,
};
pub use pr2::{PR2_SRDF, PR2_URDF};
pub use summary::{
    CollisionSummary, FkSummary, GroupSummary, JointSummary, NamedPoseSummary, PoseSummary,
    RobotSummary, parse_assignments,
};
pub use top_view::GroundOutline;
pub use xml::MAX_XML_DEPTH;
