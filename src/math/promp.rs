//! The ProMP of SPEC §3 (Eqs. 3–4): per-demonstration weights (Eq. 2), their mean μ_ω and
//! population covariance Σ_ω, and the trajectory distribution they induce.

use nalgebra::{DMatrix, DVector};

use super::basis::RbfBasis;
use super::dataset::Dataset;
use super::error::Result;
use super::parallel;
use super::params::FitParams;
use super::ridge::{DemoFit, fit_demo};

/// Weights of every demonstration of a dataset, fitted with one basis.
#[derive(Debug, Clone)]
pub struct ProMp {
    params: FitParams,
    basis: RbfBasis,
    dofs: usize,
    fits: Vec<DemoFit>,
    mean: DVector<f64>,
}

impl ProMp {
    /// Fits Eq. 2 for every demonstration (in parallel natively) and takes the mean of Eq. 3.
    pub fn fit(dataset: &Dataset, params: &FitParams) -> Result<Self> {
        let basis = RbfBasis::new(params);
        let ridge = params.ridge();
        let fits = parallel::map(dataset.demos(), |d| fit_demo(&basis, ridge, d))
            .into_iter()
            .collect::<Result<Vec<_>>>()?;
        let dim = basis.len() * dataset.dof_count();
        let mut mean = DVector::zeros(dim);
        for f in &fits {
            mean += &f.weights;
        }
        mean /= fits.len() as f64;
        Ok(Self {
            params: *params,
            basis,
            dofs: dataset.dof_count(),
            fits,
            mean,
        })
    }

    /// Fit parameters.
    pub fn params(&self) -> &FitParams {
        &self.params
    }
    /// The basis Φ.
    pub fn basis(&self) -> &RbfBasis {
        &self.basis
    }
    /// Number of DoFs d.
    pub fn dofs(&self) -> usize {
        self.dofs
    }
    /// Dimension n·d of the weight space.
    pub fn weight_dim(&self) -> usize {
        self.basis.len() * self.dofs
    }
    /// Per-demonstration fits, in dataset order.
    pub fn fits(&self) -> &[DemoFit] {
        &self.fits
    }
    /// μ_ω (Eq. 3).
    pub fn mean(&self) -> &DVector<f64> {
        &self.mean
    }

    /// The centred weights ω_i − μ_ω as columns of an (n·d)×m matrix.
    pub fn centred_weights(&self) -> DMatrix<f64> {
        let mut x = DMatrix::zeros(self.weight_dim(), self.fits.len());
        for (i, f) in self.fits.iter().enumerate() {
            x.set_column(i, &(&f.weights - &self.mean));
        }
        x
    }

    /// Σ_ω = (1/m) Σ (ω_i − μ_ω)(ω_i − μ_ω)ᵀ (Eq. 3, population). O((n·d)²·m): computed on demand.
    pub fn covariance(&self) -> DMatrix<f64> {
        let x = self.centred_weights();
        let mut cov = &x * x.transpose();
        cov /= self.fits.len() as f64;
        super::linalg::symmetrize(&mut cov);
        cov
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::dataset::Demonstration;

    #[test]
    fn mean_and_covariance_by_hand() {
        let params = FitParams::new(2, None, 1e-6).unwrap();
        let t = vec![0.0, 0.5, 1.0];
        let mk = |name: &str, s: f64| {
            Demonstration::new(
                name,
                t.clone(),
                DMatrix::from_row_slice(3, 1, &[0.0, s, 2.0 * s]),
            )
            .unwrap()
        };
        let ds = Dataset::new(vec!["x".into()], vec![mk("a", 1.0), mk("b", 3.0)]).unwrap();
        let promp = ProMp::fit(&ds, &params).unwrap();
        let (w0, w1) = (&promp.fits()[0].weights, &promp.fits()[1].weights);
        let mean = (w0 + w1) / 2.0;
        assert!((promp.mean() - &mean).abs().max() < 1e-15);
        let d0 = w0 - &mean;
        let d1 = w1 - &mean;
        let cov = (&d0 * d0.transpose() + &d1 * d1.transpose()) / 2.0;
        assert!((promp.covariance() - cov).abs().max() < 1e-12);
        // linear data: the weights of b are 3× those of a
        assert!((w1 - w0 * 3.0).abs().max() < 1e-9);
    }
}
