//! How well a context predicts a new demonstration (SPEC §13, `eval --context-loo`): fold i
//! refits everything on the others — the PCA (weights do not depend on the others), every α_k
//! (Eq. 7), the standardisation and the Σ's — and predicts demonstration i from its context c_i
//! alone: Ψ(ω̄ + Ωα̂(c_i)) against the demonstration, pooled as SPEC §7, beside the same folds'
//! mean movement Ψω̄.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::data::dataset::Dataset;
use crate::error::{MathError, Result};
use crate::evaluate::loo::{LeaveOneOut, others_alphas};
use crate::evaluate::nrmse::{SquaredError, demo_squared_error, pooled_nrmse};
use crate::fit::context::ContextModel;
use crate::fit::primos::{alphas_of, weights_of};
use crate::fit::promp::ProMp;
use crate::numeric::parallel;

/// One n_c of the context leave-one-out.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContextLooRow {
    pub components: usize,
    /// The pooled NRMSE of Ψ(ω̄ + Ωα̂(c_i)) over the held-out demonstrations.
    pub nrmse: f64,
    /// The same folds' mean movement Ψω̄.
    pub mean_nrmse: f64,
    /// ρ of every fold: as given, or chosen on all demonstrations at this n_c.
    pub ridge: f64,
}

/// The demonstrations' contexts: column names and a row per demonstration.
#[derive(Debug, Clone, Copy)]
pub struct ContextTable<'a> {
    pub names: &'a [String],
    pub values: &'a DMatrix<f64>,
}

/// The context leave-one-out of every n_c in `components`, ρ as given or chosen (per n_c) by
/// [`ContextModel::fit`] on all demonstrations.
pub fn context_loo(
    dataset: &Dataset,
    promp: &ProMp,
    contexts: ContextTable<'_>,
    components: &[usize],
    ridge: Option<f64>,
) -> Result<Vec<ContextLooRow>> {
    let m = dataset.len();
    if m < 3 {
        return Err(MathError::TooFewForContexts(m));
    }
    let loo = LeaveOneOut::new(promp);
    let full = crate::fit::primos::PrincipalMovements::fit(promp);
    let ridges = components
        .iter()
        .map(|&nc| match ridge {
            Some(r) => Ok(r),
            None => {
                let omega = full.components(nc)?;
                let alphas = alphas_of(promp, &omega, full.mean_weights())?;
                Ok(ContextModel::fit(contexts.names, contexts.values, &alphas, None)?.ridge)
            }
        })
        .collect::<Result<Vec<f64>>>()?;
    let folds: Vec<usize> = (0..m).collect();
    let per_demo = parallel::map(&folds, |&i| {
        fold_errors(dataset, promp, &loo, contexts, i, components, &ridges)
    })
    .into_iter()
    .collect::<Result<Vec<_>>>()?;
    let errors = pooled_nrmse(&per_demo, components.len() + 1, dataset)?;
    let mean_nrmse = errors[components.len()];
    Ok(components
        .iter()
        .zip(&ridges)
        .zip(&errors)
        .map(|((&components, &ridge), &nrmse)| ContextLooRow {
            components,
            nrmse,
            mean_nrmse,
            ridge,
        })
        .collect())
}

/// Fold `held_out`'s squared errors: one per n_c of `components` (at its ρ of `ridges`), then
/// the mean movement's.
fn fold_errors(
    dataset: &Dataset,
    promp: &ProMp,
    loo: &LeaveOneOut,
    contexts: ContextTable<'_>,
    held_out: usize,
    components: &[usize],
    ridges: &[f64],
) -> Result<Vec<SquaredError>> {
    let k = components.iter().copied().max().unwrap_or(1);
    let pm = loo.fold(promp, held_out, k)?;
    let omega = pm.components(k)?;
    let mean = pm.mean_weights();
    let others: Vec<usize> = (0..dataset.len()).filter(|&j| j != held_out).collect();
    let alphas = others_alphas(promp, &omega, mean, &others, components)?;
    let values = contexts.values.select_rows(&others);
    let row: Vec<f64> = contexts.values.row(held_out).iter().copied().collect();
    let (demo, fit) = (&dataset.demos()[held_out], &promp.fits()[held_out]);
    let mut out = Vec::with_capacity(components.len() + 1);
    for (c, (&nc, &rho)) in components.iter().zip(ridges).enumerate() {
        let fold_alphas: Vec<DVector<f64>> = alphas.iter().map(|a| a[c].clone()).collect();
        let model = ContextModel::fit(contexts.names, &values, &fold_alphas, Some(rho))?;
        let query = model
            .values_for(contexts.names, &row)
            .map_err(|_| MathError::ContextShape("a fold kept a column the table lacks".into()))?;
        let prior = crate::fit::pro_primos::alpha_gaussian(&fold_alphas, nc)?;
        let predicted = model.predict(&prior, &query, None)?;
        let w = weights_of(mean, &omega.columns(0, nc).into_owned(), &predicted.mean);
        out.push(demo_squared_error(demo, fit, &w));
    }
    out.push(demo_squared_error(demo, fit, mean));
    Ok(out)
}
