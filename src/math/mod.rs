//! The math core: movement primitives and principal movements as in Tosatto, Stadtmüller and
//! Peters. No UI, no filesystem, no threads required; compiles for `wasm32-unknown-unknown`.

pub mod analysis;
pub mod basis;
pub mod bound;
pub mod coactivation;
pub mod conditioning;
pub mod cpca;
pub mod dataset;
pub mod downdate;
pub mod envelope;
pub mod error;
pub mod evaluation;
pub mod figures;
pub mod gaussian;
pub mod inspect;
pub mod limits;
pub mod linalg;
pub mod loo;
pub mod nrmse;
pub(crate) mod parallel;
pub mod params;
pub mod per_dof;
pub mod primos;
pub mod pro_primos;
pub mod promp;
pub mod ridge;
pub mod rng;
pub mod synthetic;
pub mod trajectory;

pub use dataset::{Dataset, Demonstration};
pub use error::MathError;
pub use gaussian::Gaussian;
pub use params::FitParams;
pub use primos::PrincipalMovements;
pub use pro_primos::ProPrimos;
pub use promp::ProMp;
