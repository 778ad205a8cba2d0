//! The math core: movement primitives and principal movements as in Tosatto, Stadtmüller and
//! Peters. No UI, no filesystem, no threads required; compiles for `wasm32-unknown-unknown`.
//!
//! The folders follow the paper's pipeline, bottom to top: `numeric` (linear algebra, the RNG,
//! size limits) → `data` (demonstrations, fit settings) → `fit` (basis, ridge, ProMP, PriMos,
//! Pro-PriMos, CPCA) → `generate` (trajectories, Gaussians, conditioning, co-activation, limits)
//! → `evaluate` (NRMSE, leave-one-out, the comparison, the inspector). Files name each other by
//! their real paths and never import in a cycle (`module_cycles.py`); the re-exports below keep
//! the short paths (`math::basis`, `math::ProMp`) for callers outside the core.

#![forbid(unsafe_code)]

pub mod data;
pub mod error;
pub mod evaluate;
pub mod fit;
pub mod generate;
pub mod improve;
pub mod numeric;

pub use self::data::{dataset, params, synthetic};
pub use self::evaluate::{
    analysis, bands, bound, context_loo, envelope, evaluation, inspect, loo, nrmse, per_dof,
    predict_loo,
};
pub use self::fit::{basis, context, cpca, primos, pro_primos, promp, ridge, stats};
pub use self::generate::{coactivation, conditioning, gaussian, limits, prediction, trajectory};
pub use self::numeric::parallel;
pub use self::numeric::{downdate, linalg, rng, sizes};

pub use self::data::dataset::{Dataset, Demonstration};
pub use self::data::params::FitParams;
pub use self::error::MathError;
pub use self::fit::primos::PrincipalMovements;
pub use self::fit::pro_primos::ProPrimos;
pub use self::fit::promp::ProMp;
pub use self::generate::gaussian::Gaussian;
