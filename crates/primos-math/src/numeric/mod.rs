//! Numerical building blocks below the pipeline: dense linear algebra (on `primos_kernels`),
//! rank-one downdates, the seeded RNG, optional parallelism and the size limits every request
//! is checked against.

pub mod downdate;
pub mod linalg;
pub mod parallel;
pub mod rng;
pub mod sizes;
