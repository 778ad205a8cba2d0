//! Fitting, the paper's pipeline in order: the normalised RBF basis (Eq. 1), the ridge fit per
//! demonstration (Eq. 2), the ProMP (Eqs. 3–4), its principal movements (Eqs. 5–7, 13), Pro-PriMos
//! (Eqs. 8–12) and the configuration-space baseline CPCA (SPEC §6).

pub mod basis;
pub mod context;
pub mod cpca;
pub mod primos;
pub mod pro_primos;
pub mod promp;
pub mod ridge;
pub mod stats;
