//! Co-activation of two primitives (SPEC §5): per time step, the product of the two trajectory
//! Gaussians raised to their activations, Σ = (a₁Σ₁⁻¹ + a₂Σ₂⁻¹)⁻¹, μ = Σ(a₁Σ₁⁻¹μ₁ + a₂Σ₂⁻¹μ₂).

use nalgebra::{DMatrix, DVector};

use super::error::{MathError, Result};
use super::gaussian::Gaussian;
use super::linalg::symmetrize;

/// The d-dimensional distribution of one time step, N(Ψ_zμ_ω, Ψ_zFFᵀΨ_zᵀ + σ_τ²I), for weights
/// with mean `mean` and covariance factor `factor` (Σ_ω = FFᵀ) on basis values `phi` = Φ(z).
pub fn step_distribution(
    phi: &[f64],
    dofs: usize,
    mean: &DVector<f64>,
    factor: &DMatrix<f64>,
    noise_var: f64,
) -> Result<Gaussian> {
    let n = phi.len();
    let expected = n * dofs;
    if mean.len() != expected || factor.nrows() != expected {
        return Err(MathError::WrongLength {
            what: "weights (basis × DoFs)",
            expected,
            got: mean.len(),
        });
    }
    let r = factor.ncols();
    let mut mu = DVector::<f64>::zeros(dofs);
    let mut g = DMatrix::<f64>::zeros(dofs, r); // Ψ_z F
    for d in 0..dofs {
        mu[d] = (0..n).map(|i| phi[i] * mean[d * n + i]).sum::<f64>();
        for c in 0..r {
            g[(d, c)] = (0..n).map(|i| phi[i] * factor[(d * n + i, c)]).sum::<f64>();
        }
    }
    let mut cov: DMatrix<f64> = &g * g.transpose();
    for d in 0..dofs {
        cov[(d, d)] += noise_var;
    }
    Gaussian::new(mu, cov)
}

/// The co-activated Gaussian of two distributions of one time step.
pub fn coactivate(g1: &Gaussian, a1: f64, g2: &Gaussian, a2: f64) -> Result<Gaussian> {
    let valid = |a: f64| (0.0..=1.0).contains(&a);
    if !valid(a1) || !valid(a2) || (a1 == 0.0 && a2 == 0.0) {
        return Err(MathError::BadActivation { a1, a2 });
    }
    if g1.dim() != g2.dim() {
        return Err(MathError::WrongLength {
            what: "DoFs of the second primitive",
            expected: g1.dim(),
            got: g2.dim(),
        });
    }
    let d = g1.dim();
    let mut precision = DMatrix::zeros(d, d);
    let mut info = DVector::zeros(d);
    for (g, a) in [(g1, a1), (g2, a2)] {
        if a == 0.0 {
            continue;
        }
        let p = g.cov.clone().cholesky().ok_or(MathError::Singular {
            what: "co-activation (a step covariance is singular; set σ_τ² > 0)",
        })?;
        let inv = p.inverse();
        info += &inv * &g.mean * a;
        precision += inv * a;
    }
    symmetrize(&mut precision);
    let chol = precision.cholesky().ok_or(MathError::Singular {
        what: "co-activation",
    })?;
    let mut cov = chol.inverse();
    symmetrize(&mut cov);
    let mean = &cov * info;
    Gaussian::new(mean, cov)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g(mean: &[f64], cov: &[f64]) -> Gaussian {
        let n = mean.len();
        Gaussian::new(
            DVector::from_column_slice(mean),
            DMatrix::from_row_slice(n, n, cov),
        )
        .unwrap()
    }

    #[test]
    fn one_dimensional_by_hand() {
        // N(0, 1)^0.5 · N(4, 4)^1: precision 0.5 + 0.25 = 0.75, mean (0 + 1)/0.75 = 4/3
        let c = coactivate(&g(&[0.0], &[1.0]), 0.5, &g(&[4.0], &[4.0]), 1.0).unwrap();
        assert!((c.cov[(0, 0)] - 1.0 / 0.75).abs() < 1e-14);
        assert!((c.mean[0] - 4.0 / 3.0).abs() < 1e-14);
    }

    #[test]
    fn single_activation_returns_the_primitive_scaled() {
        let a = g(&[1.0, 2.0], &[2.0, 0.3, 0.3, 1.0]);
        let b = g(&[-1.0, 0.0], &[1.0, 0.0, 0.0, 1.0]);
        let c = coactivate(&a, 1.0, &b, 0.0).unwrap();
        assert!((c.mean - &a.mean).abs().max() < 1e-12);
        assert!((c.cov - &a.cov).abs().max() < 1e-12);
        assert!(coactivate(&a, 0.0, &b, 0.0).is_err());
        assert!(coactivate(&a, 1.5, &b, 0.0).is_err());
    }

    #[test]
    fn step_distribution_matches_explicit_psi() {
        let phi = [0.2, 0.8];
        let mean = DVector::from_vec(vec![1.0, 2.0, 3.0, 4.0]);
        let f = DMatrix::from_row_slice(4, 1, &[1.0, 0.0, 0.0, 2.0]);
        let s = step_distribution(&phi, 2, &mean, &f, 0.1).unwrap();
        assert!((s.mean[0] - 1.8).abs() < 1e-14 && (s.mean[1] - 3.8).abs() < 1e-14);
        // Ψ_z F = (0.2, 1.6)ᵀ
        assert!((s.cov[(0, 0)] - (0.04 + 0.1)).abs() < 1e-14);
        assert!((s.cov[(0, 1)] - 0.32).abs() < 1e-14);
        assert!((s.cov[(1, 1)] - (2.56 + 0.1)).abs() < 1e-14);
    }
}
