//! Leave-one-out reconstruction (SPEC §7): for each demonstration, ω̄ and Ω come from the others
//! and the held-out one is reconstructed with its own α — how well principal movements generalize.

use nalgebra::{DMatrix, DVector};

use crate::data::dataset::Dataset;
use crate::error::{MathError, Result};
use crate::evaluate::nrmse::{SquaredError, pooled_nrmse, primos_errors};
use crate::fit::primos::NormalEquations;
use crate::fit::primos::PrincipalMovements;
use crate::fit::promp::ProMp;
use crate::fit::ridge::DemoFit;
use crate::numeric::linalg::matvec;
use crate::numeric::parallel;

/// Below this fraction of the full scatter's top eigenvalue, a fold's top eigenvalue is mostly
/// round-off of the downdate (the held-out demonstration carried nearly all the variance): that
/// fold is refitted from its weights instead.
const DOWNDATE_FLOOR: f64 = 1e-8;

/// What every fold shares: the full fit's mean μ and the eigenpairs of its scatter
/// S = Σ_j (w_j − μ)(w_j − μ)ᵀ. Without demonstration i (x = w_i − μ) the others' mean is
/// μ − x/(m−1) and their scatter S − m/(m−1)·xxᵀ: a rank-one downdate, whose top eigenpairs
/// come from the secular equation ([`crate::numeric::downdate`]) in O(k·r²) instead of a new PCA.
#[derive(Debug, Clone)]
pub struct LeaveOneOut {
    mean: DVector<f64>,
    /// Unit eigenvectors of S as columns ((n·d)×r), eigenvalues decreasing.
    directions: DMatrix<f64>,
    scatter: Vec<f64>,
    /// trace S.
    total_scatter: f64,
}

impl LeaveOneOut {
    /// The full PCA of a ProMP's weights, once for every fold.
    pub fn new(promp: &ProMp) -> Self {
        Self::from_pca(&PrincipalMovements::fit(promp), promp.fits().len())
    }

    /// The same from the PCA `pm` of the `m` demonstrations' weights, already computed.
    pub fn from_pca(pm: &PrincipalMovements, m: usize) -> Self {
        let m = m as f64;
        Self {
            mean: pm.mean_weights().clone(),
            directions: pm.directions().clone(),
            scatter: pm.eigenvalues().iter().map(|l| l * m).collect(),
            total_scatter: pm.total_variance() * m,
        }
    }

    /// ω̄ and at least the top `k` principal movements of every demonstration but `held_out`
    /// (exact up to round-off; what [`fold_from_scratch`] computes by a new PCA).
    pub fn fold(&self, promp: &ProMp, held_out: usize, k: usize) -> Result<PrincipalMovements> {
        let fits = promp.fits();
        let m = fits.len();
        let Some(fit) = fits.get(held_out).filter(|_| m >= 2) else {
            return Err(MathError::LooNeedsTwo(m));
        };
        match self.downdated(&fit.weights, m, k) {
            Some(pm) => Ok(pm),
            None => fold_from_scratch(promp, held_out),
        }
    }

    /// The fold without the weight vector `w` (one of the `m`) by the downdate; `None` where it
    /// would be inaccurate (close eigenvalues, or `w` carried nearly all the variance).
    fn downdated(&self, w: &DVector<f64>, m: usize, k: usize) -> Option<PrincipalMovements> {
        let x = w - &self.mean;
        let others = (m - 1) as f64;
        let rho = m as f64 / others;
        let u = self.directions.tr_mul(&x);
        let top = self.scatter.first().copied().unwrap_or(0.0);
        let pairs = crate::numeric::downdate::top_eigenpairs(&self.scatter, u.as_slice(), rho, k)?;
        if pairs
            .first()
            .is_some_and(|(l, _)| *l < DOWNDATE_FLOOR * top)
        {
            return None;
        }
        let pairs = pairs
            .into_iter()
            .map(|(l, y)| (l / others, matvec(&self.directions, y.as_slice())))
            .collect();
        let total = (self.total_scatter - rho * x.norm_squared()).max(0.0) / others;
        let mean = &self.mean - &x / others;
        Some(PrincipalMovements::from_eigenpairs(mean, pairs, total))
    }
}

/// ω̄ and Ω of every demonstration but `held_out`, by a PCA of their weights: the reference
/// [`LeaveOneOut::fold`] is checked against, and its fallback.
pub fn fold_from_scratch(promp: &ProMp, held_out: usize) -> Result<PrincipalMovements> {
    let others: Vec<&DemoFit> = promp
        .fits()
        .iter()
        .enumerate()
        .filter(|(j, _)| *j != held_out)
        .map(|(_, f)| f)
        .collect();
    if others.is_empty() || held_out >= promp.fits().len() {
        return Err(MathError::LooNeedsTwo(promp.fits().len()));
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
    Ok(PrincipalMovements::from_weights(mean, &centred))
}

/// LOO NRMSE for each n_c in `components`: √(mean squared error over all held-out entries) /
/// std(every entry of the whole dataset). The ridge weights of a demonstration do not depend on
/// the others, so only the PCA is repeated — as a rank-one downdate ([`LeaveOneOut`]).
pub fn loo_nrmse(dataset: &Dataset, promp: &ProMp, components: &[usize]) -> Result<Vec<f64>> {
    let m = dataset.len();
    if m < 2 {
        return Err(MathError::LooNeedsTwo(m));
    }
    let dim = promp.weight_dim();
    if let Some(&k) = components.iter().find(|&&k| k > dim) {
        return Err(MathError::TooManyComponents { asked: k, max: dim });
    }
    let loo = LeaveOneOut::new(promp);
    let indices: Vec<usize> = (0..m).collect();
    let per_demo = parallel::map(&indices, |&i| {
        held_out_errors(dataset, promp, &loo, i, components)
    })
    .into_iter()
    .collect::<Result<Vec<_>>>()?;
    pooled_nrmse(&per_demo, components.len(), dataset)
}

/// Squared errors of demonstration `held_out` for each n_c in `components`, with ω̄ and Ω from
/// the other demonstrations' weights: one term of [`loo_nrmse`], so that a caller without
/// threads (the editor in a browser) can spread the work over frames.
pub fn held_out_errors(
    dataset: &Dataset,
    promp: &ProMp,
    loo: &LeaveOneOut,
    held_out: usize,
    components: &[usize],
) -> Result<Vec<SquaredError>> {
    let (Some(demo), Some(fit)) = (dataset.demos().get(held_out), promp.fits().get(held_out))
    else {
        return Err(MathError::LooNeedsTwo(dataset.len()));
    };
    let k = components.iter().copied().max().unwrap_or(1);
    let pm = loo.fold(promp, held_out, k)?;
    let omega = pm.components(k)?;
    let equations = NormalEquations::new(&omega, &fit.gram, pm.mean_weights());
    primos_errors(
        promp,
        demo,
        fit,
        pm.mean_weights(),
        &omega,
        components,
        &equations,
    )
}

/// α (Eq. 7) of the demonstrations `others` on the fold's ω̄ and Ω (its first k columns, every
/// k in `components`): one set of normal equations per time grid.
pub fn others_alphas(
    promp: &ProMp,
    omega: &DMatrix<f64>,
    mean: &DVector<f64>,
    others: &[usize],
    components: &[usize],
) -> Result<Vec<Vec<DVector<f64>>>> {
    let mut equations: Vec<Option<NormalEquations>> = Vec::new();
    let mut alphas = Vec::with_capacity(others.len());
    for &j in others {
        let fit = &promp.fits()[j];
        let g = promp.grid_of()[j];
        if equations.len() <= g {
            equations.resize_with(g + 1, || None);
        }
        let eq = equations[g].get_or_insert_with(|| NormalEquations::new(omega, &fit.gram, mean));
        alphas.push(eq.alphas(fit, promp.params().ridge(), components)?);
    }
    Ok(alphas)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::data::params::FitParams;
    use crate::data::synthetic::wave_dataset;
    use crate::fit::basis::phases;
    use crate::fit::primos::{alpha, weights_of};

    /// Demonstration `i` reconstructed with n_c = k principal movements of a fresh fit and PCA
    /// of the others (the brute force the leave-one-out tests compare with).
    pub(crate) fn held_out_by_refitting(
        ds: &Dataset,
        params: &FitParams,
        promp: &ProMp,
        i: usize,
        k: usize,
    ) -> DMatrix<f64> {
        let rest: Vec<_> = ds
            .demos()
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .map(|(_, d)| d.clone())
            .collect();
        let sub = Dataset::new(ds.dofs().to_vec(), rest).unwrap();
        let p = ProMp::fit(&sub, params).unwrap();
        let pm = PrincipalMovements::fit(&p);
        let omega = pm.components(k).unwrap();
        let a = alpha(&omega, pm.mean_weights(), &promp.fits()[i], params.ridge()).unwrap();
        let w = weights_of(pm.mean_weights(), &omega, &a);
        let demo = &ds.demos()[i];
        let phi = promp.basis().matrix(&phases(demo.t()));
        let n = phi.ncols();
        phi * DMatrix::from_column_slice(n, ds.dof_count(), w.as_slice())
    }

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
                err.add(
                    &held_out_by_refitting(&ds, &params, &promp, i, k),
                    ds.demos()[i].q(),
                );
            }
            let expect = err.rmse() / ds.value_std();
            assert!((got[c] - expect).abs() < 1e-12, "{} vs {expect}", got[c]);
        }
    }

    /// Smooth movements plus noise: a full-rank spectrum with distinct eigenvalues.
    fn noisy_dataset(m: usize, d: usize, frames: usize, seed: u64) -> Dataset {
        let waves = wave_dataset(m, d, frames).unwrap();
        let mut rng = crate::numeric::rng::Rng::new(seed);
        let demos = waves
            .demos()
            .iter()
            .map(|demo| {
                let q = demo.q().map(|v| v + 0.3 * rng.normal());
                crate::data::dataset::Demonstration::new(demo.name(), demo.t().to_vec(), q).unwrap()
            })
            .collect();
        Dataset::new(waves.dofs().to_vec(), demos).unwrap()
    }

    #[test]
    fn every_fold_is_a_new_pca_of_the_others() {
        let comps = [1, 2, 3, 5, 8];
        // more demonstrations than weights (covariance), fewer (Gram), and in between
        for (m, d, n, seed) in [(60, 2, 5, 1), (7, 3, 5, 2), (24, 4, 6, 3), (40, 1, 20, 4)] {
            let ds = noisy_dataset(m, d, 30, seed);
            let params = FitParams::new(n, None, 1e-6).unwrap();
            let promp = ProMp::fit(&ds, &params).unwrap();
            let loo = LeaveOneOut::new(&promp);
            let k = comps
                .iter()
                .copied()
                .filter(|&k| k <= n * d)
                .collect::<Vec<_>>();
            for i in 0..m {
                let fast = loo
                    .downdated(&promp.fits()[i].weights, m, *k.last().unwrap())
                    .expect("a distinct spectrum takes the downdate");
                let slow = fold_from_scratch(&promp, i).unwrap();
                let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
                assert!((fast.mean_weights() - slow.mean_weights()).norm() < 1e-12);
                for (c, (a, b)) in fast
                    .eigenvalues()
                    .iter()
                    .zip(slow.eigenvalues())
                    .enumerate()
                {
                    assert!(rel(*a, *b) < 1e-9, "m={m} fold {i} λ{c}: {a} vs {b}");
                }
                let errors = |pm: &PrincipalMovements| {
                    let omega = pm.components(*k.last().unwrap()).unwrap();
                    let (demo, fit) = (&ds.demos()[i], &promp.fits()[i]);
                    let eq = NormalEquations::new(&omega, &fit.gram, pm.mean_weights());
                    primos_errors(&promp, demo, fit, pm.mean_weights(), &omega, &k, &eq).unwrap()
                };
                for (a, b) in errors(&fast).iter().zip(errors(&slow)) {
                    assert!(
                        rel(a.sum, b.sum) < 1e-9,
                        "m={m} fold {i}: {} vs {}",
                        a.sum,
                        b.sum
                    );
                }
            }
        }
    }

    #[test]
    fn a_fold_whose_demonstration_carried_the_variance_is_refitted() {
        // two identical demonstrations and one far away: without it nothing varies
        let base = wave_dataset(1, 2, 20).unwrap().demos()[0].clone();
        let far = crate::data::dataset::Demonstration::new(
            "far",
            base.t().to_vec(),
            base.q().map(|v| v + 5.0),
        )
        .unwrap();
        let same =
            crate::data::dataset::Demonstration::new("same", base.t().to_vec(), base.q().clone())
                .unwrap();
        let ds = Dataset::new(vec!["q0".into(), "q1".into()], vec![base, same, far]).unwrap();
        let promp = ProMp::fit(&ds, &FitParams::new(5, None, 1e-6).unwrap()).unwrap();
        let loo = LeaveOneOut::new(&promp);
        assert!(loo.downdated(&promp.fits()[2].weights, 3, 2).is_none());
        let pm = loo.fold(&promp, 2, 2).unwrap();
        assert_eq!(pm.rank(), 0, "the two that remain are identical");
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
