//! The argument groups several commands share, each beside what it resolves to: the
//! demonstrations ([`data`]), their contexts ([`contexts`]), the robot and how values drive it
//! ([`robot`]), the model a command starts from ([`model`]). Commands build on these and on
//! the library crates, never on each other.

pub mod contexts;
pub mod data;
pub mod model;
pub mod robot;

/// Time steps T of a written trajectory, unless `--steps` says otherwise (`sample`, `predict`).
pub const DEFAULT_STEPS: usize = 100;
