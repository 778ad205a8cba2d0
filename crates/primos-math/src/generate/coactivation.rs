//! Co-activation of two primitives (SPEC §5): per time step, the product of the two trajectory
//! Gaussians raised to their activations, Σ = (a₁Σ₁⁻¹ + a₂Σ₂⁻¹)⁻¹, μ = Σ(a₁Σ₁⁻¹μ₁ + a₂Σ₂⁻¹μ₂).

use nalgebra::{DMatrix, DVector};

use crate::error::{MathError, Result};
use crate::fit::pro_primos::ProPrimos;
use crate::generate::gaussian::Gaussian;
use crate::numeric::linalg::symmetrize;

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

/// Co-activates two Pro-PriMos over a set of phases: at phase z_k the step distributions of
/// both (with their α distributions) are combined with activations `activations[k]` = (a₁, a₂).
/// Both models need the same DoFs and σ_τ² > 0 (or full-rank step covariances).
pub fn coactivate_models(
    first: (&ProPrimos, &Gaussian),
    second: (&ProPrimos, &Gaussian),
    phases: &[f64],
    activations: &[(f64, f64)],
) -> Result<Vec<Gaussian>> {
    let (m1, al1) = first;
    let (m2, al2) = second;
    if m1.dofs() != m2.dofs() {
        return Err(MathError::WrongLength {
            what: "DoFs of the second primitive",
            expected: m1.dofs().len(),
            got: m2.dofs().len(),
        });
    }
    if activations.len() != phases.len() {
        return Err(MathError::WrongLength {
            what: "activation pairs (one per phase)",
            expected: phases.len(),
            got: activations.len(),
        });
    }
    let d = m1.dofs().len();
    let (w1, f1) = (m1.weights(&al1.mean)?, m1.weight_factor(al1));
    let (w2, f2) = (m2.weights(&al2.mean)?, m2.weight_factor(al2));
    phases
        .iter()
        .zip(activations)
        .map(|(&z, &(a1, a2))| {
            let s1 = step_distribution(&m1.basis().eval(z), d, &w1, &f1, m1.noise_var())?;
            let s2 = step_distribution(&m2.basis().eval(z), d, &w2, &f2, m2.noise_var())?;
            coactivate(&s1, a1, &s2, a2)
        })
        .collect()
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
    fn blending_two_models_moves_from_one_to_the_other() {
        use crate::data::params::FitParams;
        use crate::data::synthetic::wave_dataset;
        let params = FitParams::new(6, None, 1e-6).unwrap();
        let m1 = ProPrimos::fit(&wave_dataset(6, 2, 30).unwrap(), &params, 2)
            .unwrap()
            .with_noise(1e-4)
            .unwrap();
        let shifted = wave_dataset(9, 2, 30).unwrap(); // another family
        let m2 = ProPrimos::fit(&shifted, &params, 2)
            .unwrap()
            .with_noise(1e-4)
            .unwrap();
        let phases = [0.0, 0.5, 1.0];
        let acts = [(1.0, 0.0), (0.5, 0.5), (0.0, 1.0)];
        let out = coactivate_models(
            (&m1, m1.alpha_distribution()),
            (&m2, m2.alpha_distribution()),
            &phases,
            &acts,
        )
        .unwrap();
        let synth1 = m1.synthesizer(&phases);
        let (mu1, sd1) = m1.band(m1.alpha_distribution(), &synth1).unwrap();
        let (mu2, _) = m2
            .band(m2.alpha_distribution(), &m2.synthesizer(&phases))
            .unwrap();
        for d in 0..2 {
            assert!((out[0].mean[d] - mu1[(0, d)]).abs() < 1e-9);
            assert!((out[0].cov[(d, d)].sqrt() - sd1[(0, d)]).abs() < 1e-9);
            assert!((out[2].mean[d] - mu2[(2, d)]).abs() < 1e-9);
        }
        assert!(
            coactivate_models(
                (&m1, m1.alpha_distribution()),
                (&m2, m2.alpha_distribution()),
                &phases,
                &acts[..2]
            )
            .is_err()
        );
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
