//! The only places that call into the workspace's other crates, one file per crate. The Python
//! classes call these and nothing else of the planner, so a change of those crates' APIs is met
//! here.

pub mod mdp;
pub mod pr2_model;
pub mod stamp_core;
