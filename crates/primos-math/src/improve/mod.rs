//! Improving a movement by trial (SPEC §14): the search over the principal movements' α (or
//! the ProMP's ω) against a task's cost.

pub mod cmaes;
