//! CPCA, the paper's configuration-space baseline (SPEC §6): PCA over every pooled frame, then a
//! movement primitive on the k latent coordinates: q̂ = Φ w V_kᵀ + x̄, k·n parameters per movement.

use nalgebra::{DMatrix, DVector};

use crate::data::dataset::{Dataset, Demonstration};
use crate::data::params::FitParams;
use crate::error::{MathError, Result};
use crate::evaluate::nrmse::SquaredError;
use crate::evaluate::per_dof::{DofErrors, Normalisation};
use crate::fit::basis::{RbfBasis, phases};
use crate::fit::ridge::fit_design;
use crate::numeric::linalg::apply_sign_rule;
use crate::numeric::parallel;

/// The pooled-frame PCA: x̄ and every eigenvector of the population covariance, sorted by
/// decreasing eigenvalue, sign rule applied.
#[derive(Debug, Clone, PartialEq)]
pub struct Cpca {
    mean: DVector<f64>,
    directions: DMatrix<f64>,
    eigenvalues: Vec<f64>,
}

/// One point of a CPCA grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CpcaPoint {
    pub latent: usize,
    pub basis: usize,
    pub nrmse: f64,
}

/// How CPCA fits each latent trajectory: the ridge λ and the basis width h, the default rule
/// h(n) of each basis size n (SPEC §6) unless one width is given for every n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatentFit {
    ridge: f64,
    width: Option<f64>,
}

impl LatentFit {
    /// SPEC §6: ridge λ, the default width of each n.
    pub fn spec(ridge: f64) -> Self {
        Self { ridge, width: None }
    }

    /// One width for every basis size, checked as every fit's (finite and positive).
    pub fn new(ridge: f64, width: Option<f64>) -> Result<Self> {
        FitParams::new(2, width, ridge)?;
        Ok(Self { ridge, width })
    }

    fn params(&self, basis: usize) -> Result<FitParams> {
        FitParams::new(basis, self.width, self.ridge)
    }
}

impl CpcaPoint {
    /// Parameters per movement, k·n.
    pub fn params(&self) -> usize {
        self.latent * self.basis
    }
}

impl Cpca {
    /// [`Self::fit`] when its d × d covariance (and eigenvectors) fit within the values primos
    /// makes at once (`numeric::sizes::MAX_VALUES`): 20 000 DoFs would be 3.2 GB of each, and
    /// an eigendecomposition of hours.
    pub fn fit_checked(dataset: &Dataset) -> Result<Self> {
        let d = dataset.dof_count();
        crate::generate::trajectory::check_size(&[
            (d, "DoF", "DoFs"),
            (d, "DoF", "DoFs (CPCA's covariance)"),
        ])?;
        Ok(Self::fit(dataset))
    }

    /// Pools every frame of every demonstration into X (N×d) and decomposes its covariance.
    pub fn fit(dataset: &Dataset) -> Self {
        let d = dataset.dof_count();
        let n = dataset.total_frames() as f64;
        let mut mean = DVector::zeros(d);
        for demo in dataset.demos() {
            for c in 0..d {
                mean[c] += demo.q().column(c).sum();
            }
        }
        mean /= n;
        let mut cov = DMatrix::zeros(d, d);
        for demo in dataset.demos() {
            let mut x = demo.q().clone();
            for c in 0..d {
                x.column_mut(c).add_scalar_mut(-mean[c]);
            }
            cov += x.tr_mul(&x);
        }
        cov /= n;
        crate::numeric::linalg::symmetrize(&mut cov);
        let eig = cov.symmetric_eigen();
        let mut order: Vec<usize> = (0..d).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
        let mut directions = DMatrix::zeros(d, d);
        for (c, &i) in order.iter().enumerate() {
            let mut v: Vec<f64> = eig.eigenvectors.column(i).iter().copied().collect();
            apply_sign_rule(&mut v);
            directions.set_column(c, &DVector::from_vec(v));
        }
        let eigenvalues = order.iter().map(|&i| eig.eigenvalues[i]).collect();
        Self {
            mean,
            directions,
            eigenvalues,
        }
    }

    /// x̄.
    pub fn mean(&self) -> &DVector<f64> {
        &self.mean
    }
    /// Eigenvectors as columns, sorted.
    pub fn directions(&self) -> &DMatrix<f64> {
        &self.directions
    }
    /// Eigenvalues, decreasing.
    pub fn eigenvalues(&self) -> &[f64] {
        &self.eigenvalues
    }

    /// Reconstruction of one demonstration with k latent dimensions and an n-basis MP fitted
    /// as `fit` says.
    pub fn reconstruct(
        &self,
        demo: &Demonstration,
        latent: usize,
        basis: usize,
        fit: LatentFit,
    ) -> Result<DMatrix<f64>> {
        let d = self.mean.len();
        if latent == 0 || latent > d {
            return Err(MathError::BadLatent { k: latent, dofs: d });
        }
        let params = fit.params(basis)?;
        let phi = RbfBasis::new(&params).matrix(&phases(demo.t()));
        let vk = self.directions.columns(0, latent).into_owned();
        let latent_traj = self.centred(demo) * &vk;
        let latent_fit = fit_design(&phi, fit.ridge, &latent_traj, demo.name())?;
        let w = DMatrix::from_column_slice(basis, latent, latent_fit.weights.as_slice());
        let mut rec = &phi * w * vk.transpose();
        for c in 0..d {
            rec.column_mut(c).add_scalar_mut(self.mean[c]);
        }
        Ok(rec)
    }

    fn centred(&self, demo: &Demonstration) -> DMatrix<f64> {
        let mut x = demo.q().clone();
        for c in 0..x.ncols() {
            x.column_mut(c).add_scalar_mut(-self.mean[c]);
        }
        x
    }

    /// The residual q − q̂_k of one demonstration for every k = 1..=k_max at one basis size n,
    /// handed to `visit` in turn: the latent fit is linear per coordinate, so
    /// q̂_k = q̂_{k−1} + (Φw_k)v_kᵀ is built one rank at a time.
    fn residuals_by_latent(
        &self,
        demo: &Demonstration,
        k_max: usize,
        basis: usize,
        fit: LatentFit,
        mut visit: impl FnMut(&DMatrix<f64>),
    ) -> Result<()> {
        let d = self.mean.len();
        let params = fit.params(basis)?;
        let phi = RbfBasis::new(&params).matrix(&phases(demo.t()));
        let vk = self.directions.columns(0, k_max).into_owned();
        let latent_traj = self.centred(demo) * &vk;
        let latent_fit = fit_design(&phi, fit.ridge, &latent_traj, demo.name())?;
        let w = DMatrix::from_column_slice(basis, k_max, latent_fit.weights.as_slice());
        let fitted = &phi * w; // T×k_max latent reconstructions
        // residual r = q − x̄ − Σ_{c<k} (Φw_c)v_cᵀ, updated one rank at a time
        let mut residual = self.centred(demo);
        for c in 0..k_max {
            let l = fitted.column(c);
            let v = self.directions.column(c);
            for j in 0..d {
                let vj = v[j];
                residual.column_mut(j).axpy(-vj, &l, 1.0);
            }
            visit(&residual);
        }
        Ok(())
    }

    /// NRMSE over the dataset for every (k, n) pair, pooled (SPEC §7) or per DoF; pairs with
    /// k > d are left out.
    pub fn grid(
        &self,
        dataset: &Dataset,
        latents: &[usize],
        bases: &[usize],
        fit: LatentFit,
        normalisation: Normalisation,
    ) -> Result<Vec<CpcaPoint>> {
        let d = self.mean.len();
        let latents: Vec<usize> = latents.iter().copied().filter(|&k| k <= d).collect();
        if let Some(&k) = latents.iter().find(|&&k| k == 0) {
            return Err(MathError::BadLatent { k, dofs: d });
        }
        let Some(&k_max) = latents.iter().max() else {
            return Ok(Vec::new());
        };
        let std = dataset.value_std();
        let per_basis = parallel::map(bases, |&n| -> Result<Vec<CpcaPoint>> {
            let mut pooled = vec![SquaredError::default(); k_max];
            let mut per_dof = vec![DofErrors::zeros(d); k_max];
            for demo in dataset.demos() {
                let mut k = 0;
                self.residuals_by_latent(demo, k_max, n, fit, |r| {
                    match normalisation {
                        Normalisation::Pooled => {
                            pooled[k] = pooled[k].merged(SquaredError {
                                sum: r.iter().map(|x| x * x).sum(),
                                count: r.len(),
                            });
                        }
                        Normalisation::PerDof => per_dof[k].add_residual(r),
                    }
                    k += 1;
                })?;
            }
            latents
                .iter()
                .map(|&k| {
                    let nrmse = match normalisation {
                        Normalisation::Pooled => pooled[k - 1].nrmse(std, dataset)?,
                        Normalisation::PerDof => per_dof[k - 1].nrmse(dataset)?,
                    };
                    Ok(CpcaPoint {
                        latent: k,
                        basis: n,
                        nrmse,
                    })
                })
                .collect()
        });
        let mut points = Vec::new();
        for p in per_basis {
            points.extend(p?);
        }
        Ok(points)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::synthetic::wave_dataset;
    use crate::evaluate::nrmse::nrmse;

    #[test]
    fn grid_matches_direct_reconstruction() {
        let ds = wave_dataset(4, 3, 40).unwrap();
        let cpca = Cpca::fit(&ds);
        let grid = cpca
            .grid(
                &ds,
                &[1, 2, 3, 4],
                &[4, 7],
                LatentFit::spec(1e-6),
                Normalisation::Pooled,
            )
            .unwrap();
        assert_eq!(grid.len(), 6); // k = 4 > d = 3 left out
        for p in &grid {
            let recs: Vec<_> = ds
                .demos()
                .iter()
                .map(|d| {
                    cpca.reconstruct(d, p.latent, p.basis, LatentFit::spec(1e-6))
                        .unwrap()
                })
                .collect();
            let direct = nrmse(&ds, &recs).unwrap();
            assert!((p.nrmse - direct).abs() < 1e-10, "{p:?} vs {direct}");
            assert_eq!(p.params(), p.latent * p.basis);
        }
    }

    #[test]
    fn every_latent_with_one_width_is_the_promp_of_that_width() {
        // k = d keeps every direction: a rotation, under which the ridge fit of each coordinate
        // is the same, so the CPCA reconstruction is the ProMP's with the same basis
        let ds = wave_dataset(5, 3, 30).unwrap();
        let cpca = Cpca::fit(&ds);
        for width in [None, Some(0.002), Some(0.05)] {
            let fit = LatentFit::new(1e-8, width).unwrap();
            let got = cpca
                .grid(&ds, &[3], &[6], fit, Normalisation::Pooled)
                .unwrap()[0]
                .nrmse;
            let params = FitParams::new(6, width, 1e-8).unwrap();
            let promp = crate::fit::promp::ProMp::fit(&ds, &params).unwrap();
            let want = crate::evaluate::nrmse::promp_nrmse(&ds, &promp).unwrap();
            assert!((got - want).abs() < 1e-9, "{width:?}: {got} against {want}");
        }
        let rule = cpca.grid(
            &ds,
            &[1],
            &[6],
            LatentFit::spec(1e-8),
            Normalisation::Pooled,
        );
        let narrow = LatentFit::new(1e-8, Some(0.002)).unwrap();
        assert!(LatentFit::new(1e-8, Some(-1.0)).is_err());
        let narrow = cpca.grid(&ds, &[1], &[6], narrow, Normalisation::Pooled);
        assert_ne!(rule.unwrap()[0].nrmse, narrow.unwrap()[0].nrmse);
    }

    #[test]
    fn pooled_pca_by_hand() {
        // two DoFs perfectly correlated: x₂ = 2x₁ → one eigenvalue, direction (1, 2)/√5
        let t = vec![0.0, 1.0, 2.0];
        let q = DMatrix::from_row_slice(3, 2, &[0.0, 0.0, 1.0, 2.0, 2.0, 4.0]);
        let ds = Dataset::new(
            vec!["a".into(), "b".into()],
            vec![Demonstration::new("x", t, q).unwrap()],
        )
        .unwrap();
        let cpca = Cpca::fit(&ds);
        assert!((cpca.mean()[0] - 1.0).abs() < 1e-15 && (cpca.mean()[1] - 2.0).abs() < 1e-15);
        // population variance of x₁ is 2/3, of the projection onto (1,2)/√5: 5·2/3
        assert!((cpca.eigenvalues()[0] - 10.0 / 3.0).abs() < 1e-12);
        assert!(cpca.eigenvalues()[1].abs() < 1e-12);
        let v = cpca.directions().column(0);
        assert!(
            (v[0] - 1.0 / 5f64.sqrt()).abs() < 1e-12 && (v[1] - 2.0 / 5f64.sqrt()).abs() < 1e-12
        );
    }

    #[test]
    fn full_latent_and_rich_basis_reconstruct_well() {
        let ds = wave_dataset(3, 2, 60).unwrap();
        let cpca = Cpca::fit(&ds);
        let g = cpca
            .grid(
                &ds,
                &[2],
                &[25],
                LatentFit::spec(1e-9),
                Normalisation::Pooled,
            )
            .unwrap();
        assert!(g[0].nrmse < 0.05, "{g:?}");
        assert!(
            cpca.reconstruct(&ds.demos()[0], 3, 5, LatentFit::spec(0.0))
                .is_err()
        );
    }
}
