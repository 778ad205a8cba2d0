//! Measuring a model: the NRMSE (SPEC §7), leave-one-out, the subspace bound, the demonstration
//! inspector, envelopes, the paper's comparison (SPEC §8 `eval`) and the variance-band figures.

pub mod analysis;
pub mod bands;
pub mod bound;
pub mod context_loo;
pub mod envelope;
pub mod evaluation;
pub mod inspect;
pub mod loo;
pub mod nrmse;
pub mod per_dof;
pub mod predict_loo;
