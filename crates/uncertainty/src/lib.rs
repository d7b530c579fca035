//! Ground-plane feasibility maps, the probability of feasibility of a plan, and priors m(e).
//!
//! This crate deliberately knows no planner and no MDP.
