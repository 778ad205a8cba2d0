//! Generating movements from a fitted model: trajectories on any time grid, Gaussians over α or ω,
//! via-point conditioning, co-activation of two primitives, and joint limits of what is generated.

pub mod coactivation;
pub mod conditioning;
pub mod gaussian;
pub mod limits;
pub mod prediction;
pub mod trajectory;
