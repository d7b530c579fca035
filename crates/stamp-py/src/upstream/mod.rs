//! The only places that call into the workspace's other crates, one file per crate, plus the
//! mirror of what lives only in the `stamp` command. The Python classes call these and nothing
//! else of the planner, so a change of those crates' APIs is met here.

pub mod cli_mirror;
pub mod mdp;
pub mod pr2_model;
pub mod stamp_core;
