//! Sparse finite Markov decision processes on faer, with value iteration, Gauss–Seidel, policy
//! iteration and exact backward induction.
//!
//! This crate deliberately knows no robots and no task graphs.
