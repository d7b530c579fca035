//! Helpers the integration tests share (a folder, so cargo builds no test of its own from it).

pub mod fixture_edges;
