//! How well a new demonstration's beginning predicts the rest (SPEC §13, `eval --predict-loo`):
//! fold i refits on the others (their PCA by the rank-one downdate, their α by Eq. 7 and the α
//! distribution of them), observes the first ⌈F·T_i⌉ frames of demonstration i, estimates the
//! duration D̂ and predicts the rest at z = clamp((t_k − t₁)/D̂, 0, 1). The errors are pooled over
//! the unobserved entries with SPEC §7's denominator, beside the mean movement (α = 0) at the
//! same D̂, and the duration error |D̂ − D_i|/D_i.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::data::dataset::Dataset;
use crate::error::{MathError, Result};
use crate::evaluate::loo::{LeaveOneOut, others_alphas};
use crate::evaluate::nrmse::SquaredError;
use crate::fit::basis::RbfBasis;
use crate::fit::pro_primos::{ModelParts, ProPrimos, alpha_gaussian};
use crate::fit::promp::ProMp;
use crate::generate::prediction::{Observation, default_grid, observed_frames, predict};
use crate::numeric::parallel;

/// One (n_c, F) of the prediction leave-one-out.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PredictLooRow {
    pub components: usize,
    /// F: the fraction of each demonstration observed.
    pub observed: f64,
    pub nrmse: f64,
    /// The same folds' mean movement Ψω̄ at the same D̂.
    pub mean_nrmse: f64,
    /// The mean of |D̂ − D_i|/D_i over the folds.
    pub duration_error: f64,
}

/// What one fold gives for one (n_c, F): the prediction's and the mean's squared errors over
/// the unobserved entries, and |D̂ − D_i|/D_i.
type FoldResult = (SquaredError, SquaredError, f64);

/// The prediction leave-one-out of every n_c in `components` and fraction in `fractions`
/// (each in (0, 1]), with σ² = `noise` and the default duration grid of each fold's model.
pub fn predict_loo(
    dataset: &Dataset,
    promp: &ProMp,
    components: &[usize],
    fractions: &[f64],
    noise: f64,
) -> Result<Vec<PredictLooRow>> {
    let m = dataset.len();
    if m < 2 {
        return Err(MathError::LooNeedsTwo(m));
    }
    if let Some(&f) = fractions.iter().find(|f| !(**f > 0.0 && **f <= 1.0)) {
        return Err(MathError::BadFraction(f));
    }
    let loo = LeaveOneOut::new(promp);
    let folds: Vec<usize> = (0..m).collect();
    let per_fold = parallel::map(&folds, |&i| {
        fold_results(dataset, promp, &loo, i, components, fractions, noise)
    })
    .into_iter()
    .collect::<Result<Vec<_>>>()?;
    let std = dataset.value_std();
    let mut rows = Vec::new();
    for (c, &nc) in components.iter().enumerate() {
        for (f, &fraction) in fractions.iter().enumerate() {
            let at = c * fractions.len() + f;
            let (mut err, mut mean, mut duration) =
                (SquaredError::default(), SquaredError::default(), 0.0);
            for fold in &per_fold {
                err = err.merged(fold[at].0);
                mean = mean.merged(fold[at].1);
                duration += fold[at].2 / m as f64;
            }
            rows.push(PredictLooRow {
                components: nc,
                observed: fraction,
                nrmse: err.nrmse(std, dataset)?,
                mean_nrmse: mean.nrmse(std, dataset)?,
                duration_error: duration,
            });
        }
    }
    Ok(rows)
}

/// The model of a fold: the others' ω̄, Ω's first `nc` columns and their α distribution.
fn fold_model(
    promp: &ProMp,
    dofs: &[String],
    pm: &crate::fit::primos::PrincipalMovements,
    omega: &DMatrix<f64>,
    alphas: &[DVector<f64>],
    duration: f64,
) -> Result<ProPrimos> {
    let nc = alphas.first().map_or(0, |a| a.len());
    let prior = alpha_gaussian(alphas, nc)?;
    ProPrimos::from_parts(ModelParts {
        params: *promp.params(),
        dofs: dofs.to_vec(),
        mean_weights: pm.mean_weights().clone(),
        components: omega.columns(0, nc).into_owned(),
        eigenvalues: (0..nc)
            .map(|c| pm.eigenvalues().get(c).copied().unwrap_or(0.0))
            .collect(),
        total_variance: pm.total_variance(),
        mu_alpha: prior.mean,
        sigma_alpha: prior.cov,
        noise_var: 0.0,
        duration,
        demos: alphas.len(),
        context: None,
        units: None,
    })
}

/// Fold `held_out`'s results, n_c-major then F.
fn fold_results(
    dataset: &Dataset,
    promp: &ProMp,
    loo: &LeaveOneOut,
    held_out: usize,
    components: &[usize],
    fractions: &[f64],
    noise: f64,
) -> Result<Vec<FoldResult>> {
    let m = dataset.len();
    let k = components.iter().copied().max().unwrap_or(1);
    let pm = loo.fold(promp, held_out, k)?;
    let omega = pm.components(k)?;
    let others: Vec<usize> = (0..m).filter(|&j| j != held_out).collect();
    let alphas = others_alphas(promp, &omega, pm.mean_weights(), &others, components)?;
    let demo = &dataset.demos()[held_out];
    let duration = (dataset.mean_duration() * m as f64 - demo.duration()) / (m - 1) as f64;
    let grid = default_grid(duration)?;
    let dofs: Vec<usize> = (0..dataset.dof_count()).collect();
    let mut out = Vec::with_capacity(components.len() * fractions.len());
    for c in 0..components.len() {
        let fold_alphas: Vec<DVector<f64>> = alphas.iter().map(|a| a[c].clone()).collect();
        let model = fold_model(promp, dataset.dofs(), &pm, &omega, &fold_alphas, duration)?;
        for &fraction in fractions {
            let frames = demo.frames();
            let seen = observed_frames(fraction, frames).max(1);
            let y = demo.q().rows(0, seen).into_owned();
            let obs = Observation {
                t: &demo.t()[..seen],
                y: &y,
                dofs: &dofs,
            };
            let p = predict(&model, model.alpha_distribution(), &obs, noise, &grid).map_err(
                |e| match e {
                    MathError::DurationsTooShort { observed, longest } => {
                        MathError::PredictedTooLong {
                            demo: demo.name().to_string(),
                            percent: 100.0 * fraction,
                            observed,
                            longest,
                        }
                    }
                    e => e,
                },
            )?;
            let (err, mean) = rest_errors(&model, demo, seen, p.duration, &p.alpha.mean)?;
            let truth = demo.duration();
            out.push((err, mean, (p.duration - truth).abs() / truth));
        }
    }
    Ok(out)
}

/// The squared errors of Ψ(ω̄ + Ωα) and of Ψω̄ on the frames after the first `seen`, at
/// z = clamp((t_k − t₁)/D, 0, 1).
fn rest_errors(
    model: &ProPrimos,
    demo: &crate::data::dataset::Demonstration,
    seen: usize,
    d: f64,
    alpha: &DVector<f64>,
) -> Result<(SquaredError, SquaredError)> {
    let (mut err, mut mean) = (SquaredError::default(), SquaredError::default());
    let rest = demo.frames() - seen;
    if rest == 0 {
        return Ok((err, mean));
    }
    let t1 = demo.t()[0];
    let phases: Vec<f64> = demo.t()[seen..]
        .iter()
        .map(|&t| ((t - t1) / d).clamp(0.0, 1.0))
        .collect();
    let basis: &RbfBasis = model.basis();
    let phi = basis.matrix(&phases);
    let n = phi.ncols();
    let dofs = demo.q().ncols();
    let w = model.weights(alpha)?;
    let truth = demo.q().rows(seen, rest).into_owned();
    let predicted = &phi * DMatrix::from_column_slice(n, dofs, w.as_slice());
    let at_mean = &phi * DMatrix::from_column_slice(n, dofs, model.mean_weights().as_slice());
    err.add(&predicted, &truth);
    mean.add(&at_mean, &truth);
    Ok((err, mean))
}
