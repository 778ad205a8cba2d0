//! Numerical building blocks below the pipeline: dense linear algebra, rank-one downdates, the
//! seeded RNG, optional parallelism and the size limits every request is checked against.

pub mod cholesky;
pub mod downdate;
pub mod exp;
pub mod linalg;
pub mod parallel;
pub mod rng;
pub mod sizes;
pub mod sums;
pub mod tr_mul;
