//! Leave-one-out reconstruction (SPEC §7): for each demonstration, ω̄ and Ω come from the others
//! and the held-out one is reconstructed with its own α — how well principal movements generalize.

use nalgebra::{DMatrix, DVector};

use super::dataset::Dataset;
use super::error::{MathError, Result};
use super::nrmse::{SquaredError, pooled_nrmse, primos_errors};
use super::parallel;
use super::primos::PrincipalMovements;
use super::promp::ProMp;
use super::ridge::DemoFit;

/// LOO NRMSE for each n_c in `components`: √(mean squared error over all held-out entries) /
/// std(every entry of the whole dataset). The ridge weights of a demonstration do not depend on
/// the others, so only the PCA is repeated.
pub fn loo_nrmse(dataset: &Dataset, promp: &ProMp, components: &[usize]) -> Result<Vec<f64>> {
    let m = dataset.len();
    if m < 2 {
        return Err(MathError::LooNeedsTwo(m));
    }
    let dim = promp.weight_dim();
    if let Some(&k) = components.iter().find(|&&k| k > dim) {
        return Err(MathError::TooManyComponents { asked: k, max: dim });
    }
    let indices: Vec<usize> = (0..m).collect();
    let per_demo = parallel::map(&indices, |&i| {
        held_out_errors(dataset, promp, i, components)
    })
    .into_iter()
    .collect::<Result<Vec<_>>>()?;
    pooled_nrmse(&per_demo, components.len(), dataset)
}

/// Squared errors of demonstration `held_out` for each n_c in `components`, with ω̄ and Ω from
/// the PCA of the other demonstrations' weights: one term of [`loo_nrmse`], so that a caller
/// without threads (the editor in a browser) can spread the work over frames.
pub fn held_out_errors(
    dataset: &Dataset,
    promp: &ProMp,
    held_out: usize,
    components: &[usize],
) -> Result<Vec<SquaredError>> {
    let (Some(demo), Some(fit)) = (dataset.demos().get(held_out), promp.fits().get(held_out))
    else {
        return Err(MathError::LooNeedsTwo(dataset.len()));
    };
    let others: Vec<&DemoFit> = promp
        .fits()
        .iter()
        .enumerate()
        .filter(|(j, _)| *j != held_out)
        .map(|(_, f)| f)
        .collect();
    if others.is_empty() {
        return Err(MathError::LooNeedsTwo(dataset.len()));
    }
    let dim = promp.weight_dim();
    let mut mean = DVector::zeros(dim);
    for f in &others {
        mean += &f.weights;
    }
    mean /= others.len() as f64;
    let mut centred = DMatrix::zeros(dim, others.len());
    for (c, f) in others.iter().enumerate() {
        centred.set_column(c, &(&f.weights - &mean));
    }
    let pm = PrincipalMovements::from_weights(mean, &centred);
    let omegas = components
        .iter()
        .map(|&k| pm.components(k))
        .collect::<Result<Vec<_>>>()?;
    primos_errors(promp, demo, fit, pm.mean_weights(), &omegas)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::basis::phases;
    use crate::math::params::FitParams;
    use crate::math::primos::{alpha, weights_of};
    use crate::math::synthetic::wave_dataset;

    #[test]
    fn matches_refitting_from_scratch() {
        let ds = wave_dataset(5, 2, 30).unwrap();
        let params = FitParams::new(5, None, 1e-6).unwrap();
        let promp = ProMp::fit(&ds, &params).unwrap();
        let got = loo_nrmse(&ds, &promp, &[1, 2]).unwrap();
        // brute force: a fresh dataset without demo i, a fresh fit and PCA
        for (c, &k) in [1usize, 2].iter().enumerate() {
            let mut err = SquaredError::default();
            for i in 0..5 {
                let rest: Vec<_> = ds
                    .demos()
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| *j != i)
                    .map(|(_, d)| d.clone())
                    .collect();
                let sub = Dataset::new(ds.dofs().to_vec(), rest).unwrap();
                let p = ProMp::fit(&sub, &params).unwrap();
                let pm = PrincipalMovements::fit(&p);
                let omega = pm.components(k).unwrap();
                let a = alpha(&omega, pm.mean_weights(), &promp.fits()[i], 1e-6).unwrap();
                let w = weights_of(pm.mean_weights(), &omega, &a);
                let demo = &ds.demos()[i];
                let phi = promp.basis().matrix(&phases(demo.t()));
                let rec = phi * DMatrix::from_column_slice(5, 2, w.as_slice());
                err.add(&rec, demo.q());
            }
            let expect = err.rmse() / ds.value_std();
            assert!((got[c] - expect).abs() < 1e-12, "{} vs {expect}", got[c]);
        }
    }

    #[test]
    fn needs_two_demonstrations() {
        let ds = wave_dataset(1, 2, 10).unwrap();
        let promp = ProMp::fit(&ds, &FitParams::default()).unwrap();
        assert!(matches!(
            loo_nrmse(&ds, &promp, &[1]),
            Err(MathError::LooNeedsTwo(1))
        ));
    }
}
