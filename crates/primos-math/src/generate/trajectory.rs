//! Trajectories from weights on any time grid (time modulation, SPEC §5): τ = Ψ ω with a Φ that
//! is computed once per grid, so a slider move costs one T×n by n×d product and nothing else.

use nalgebra::{DMatrix, DVector};

use crate::error::{MathError, Result};
use crate::fit::basis::{RbfBasis, uniform_phases};

pub use crate::numeric::sizes::MAX_VALUES;

/// One factor of a request's size: a count and its noun, singular and plural
/// (`(200, "sample", "samples")`).
pub type SizeFactor = (usize, &'static str, &'static str);

/// Refuses a request of more than [`MAX_VALUES`] values (the product of `factors`), each factor
/// named in the message: "1000000000 samples × 100 steps × 2 DoFs would be …".
pub fn check_size(factors: &[SizeFactor]) -> Result<()> {
    let values = factors.iter().fold(1usize, |a, f| a.saturating_mul(f.0));
    if values > MAX_VALUES {
        let what = factors
            .iter()
            .map(|&(n, one, many)| format!("{n} {}", if n == 1 { one } else { many }))
            .collect::<Vec<_>>()
            .join(" × ");
        return Err(MathError::TooManyValues { what, values });
    }
    Ok(())
}

/// Time stamps t_k = D·k/(T−1) and their phases z_k = k/(T−1).
#[derive(Debug, Clone, PartialEq)]
pub struct TimeGrid {
    t: Vec<f64>,
    phases: Vec<f64>,
}

impl TimeGrid {
    /// T steps over a duration D (SPEC §5); T ≥ 2, D > 0.
    pub fn uniform(duration: f64, steps: usize) -> Result<Self> {
        if steps < 2 {
            return Err(MathError::TooFewSteps(steps));
        }
        check_size(&[(steps, "step", "steps")])?;
        if !(duration.is_finite() && duration > 0.0) {
            return Err(MathError::BadDuration(duration));
        }
        let phases = uniform_phases(steps);
        let t: Vec<f64> = phases.iter().map(|z| duration * z).collect();
        if crate::data::time::first_not_increasing(&t).is_some() {
            return Err(MathError::GridNotIncreasing { duration, steps });
        }
        Ok(Self { t, phases })
    }

    /// Time stamps.
    pub fn t(&self) -> &[f64] {
        &self.t
    }
    /// Phases in [0, 1].
    pub fn phases(&self) -> &[f64] {
        &self.phases
    }
    /// Number of steps T.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// Never true for a constructed grid.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Φ evaluated on a fixed set of phases, ready to turn weight vectors into trajectories.
#[derive(Debug, Clone, PartialEq)]
pub struct Synthesizer {
    phi: DMatrix<f64>,
    dofs: usize,
}

impl Synthesizer {
    /// Φ (T×n) for these phases and a trajectory of `dofs` DoFs.
    pub fn new(basis: &RbfBasis, phases: &[f64], dofs: usize) -> Self {
        Self {
            phi: basis.matrix(phases),
            dofs,
        }
    }

    /// Number of steps T.
    pub fn steps(&self) -> usize {
        self.phi.nrows()
    }
    /// Number of DoFs d.
    pub fn dofs(&self) -> usize {
        self.dofs
    }
    /// The design matrix Φ (T×n).
    pub fn phi(&self) -> &DMatrix<f64> {
        &self.phi
    }

    fn check(&self, what: &'static str, len: usize) -> Result<()> {
        let expected = self.phi.ncols() * self.dofs;
        if len != expected {
            return Err(MathError::WrongLength {
                what,
                expected,
                got: len,
            });
        }
        Ok(())
    }

    /// τ = Ψω as a T×d matrix (a column per DoF), ω stacked DoF-major.
    pub fn trajectory(&self, weights: &DVector<f64>) -> Result<DMatrix<f64>> {
        let mut out = DMatrix::zeros(self.steps(), self.dofs);
        self.trajectory_into(weights.as_slice(), &mut out)?;
        Ok(out)
    }

    /// [`Self::trajectory`] into an existing T×d buffer (no allocation when the shape fits).
    pub fn trajectory_into(&self, weights: &[f64], out: &mut DMatrix<f64>) -> Result<()> {
        self.check("weights", weights.len())?;
        if out.shape() != (self.steps(), self.dofs) {
            *out = DMatrix::zeros(self.steps(), self.dofs);
        }
        let (t, n) = self.phi.shape();
        primos_kernels::matmul(
            self.phi.as_slice(),
            t,
            n,
            weights,
            self.dofs,
            out.as_mut_slice(),
        );
        Ok(())
    }

    /// Mean and standard deviation per step and DoF of N(Ψμ, ΨFFᵀΨᵀ + σ_τ²I), given a factor F
    /// ((n·d)×r) of the weight covariance: var_{t,d} = Σ_c ((ΦF_c)_{t,d})² + σ_τ².
    pub fn band(
        &self,
        mean: &DVector<f64>,
        factor: &DMatrix<f64>,
        noise_var: f64,
    ) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
        self.check("mean weights", mean.len())?;
        self.check("covariance factor rows", factor.nrows())?;
        let mu = self.trajectory(mean)?;
        let mut var = DMatrix::from_element(self.steps(), self.dofs, noise_var);
        let mut buf = DMatrix::zeros(self.steps(), self.dofs);
        for c in 0..factor.ncols() {
            self.trajectory_into(factor.column(c).as_slice(), &mut buf)?;
            for (v, x) in var.iter_mut().zip(buf.iter()) {
                *v += x * x;
            }
        }
        var.iter_mut().for_each(|v| *v = v.max(0.0).sqrt());
        Ok((mu, var))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::params::FitParams;

    #[test]
    fn oversized_requests_are_refused_before_allocating() {
        assert!(check_size(&[(1000, "a", "b"), (1000, "c", "d"), (50, "e", "f")]).is_ok());
        let e =
            check_size(&[(1, "sample", "samples"), (MAX_VALUES + 1, "step", "steps")]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "1 sample × 50000001 steps would be 50000001 values, more than the 50000000 primos \
             makes at once (400 MB): ask for fewer"
        );
        // a product past usize::MAX saturates, still refused
        assert!(check_size(&[(usize::MAX, "", ""), (3, "", "")]).is_err());
        assert!(matches!(
            TimeGrid::uniform(1.0, MAX_VALUES + 1),
            Err(MathError::TooManyValues { .. })
        ));
    }

    #[test]
    fn grid_follows_spec() {
        let g = TimeGrid::uniform(2.0, 5).unwrap();
        assert_eq!(g.t(), &[0.0, 0.5, 1.0, 1.5, 2.0]);
        assert!(TimeGrid::uniform(1.0, 1).is_err());
        assert!(TimeGrid::uniform(0.0, 3).is_err());
    }

    #[test]
    fn trajectory_is_kron_product() {
        let params = FitParams::new(4, None, 0.0).unwrap();
        let basis = RbfBasis::new(&params);
        let g = TimeGrid::uniform(1.0, 9).unwrap();
        let s = Synthesizer::new(&basis, g.phases(), 2);
        let w = DVector::from_fn(8, |i, _| i as f64 * 0.5 - 1.0);
        let tau = s.trajectory(&w).unwrap();
        for (k, &z) in g.phases().iter().enumerate() {
            let phi = basis.eval(z);
            for d in 0..2 {
                let expect: f64 = (0..4).map(|i| phi[i] * w[d * 4 + i]).sum();
                assert!((tau[(k, d)] - expect).abs() < 1e-14);
            }
        }
        assert!(s.trajectory(&DVector::zeros(3)).is_err());
    }

    #[test]
    fn band_matches_explicit_covariance() {
        let params = FitParams::new(3, None, 0.0).unwrap();
        let basis = RbfBasis::new(&params);
        let g = TimeGrid::uniform(1.0, 4).unwrap();
        let s = Synthesizer::new(&basis, g.phases(), 2);
        let f = DMatrix::from_fn(6, 2, |r, c| (r as f64 - c as f64 * 2.0) * 0.1);
        let cov = &f * f.transpose();
        let mean = DVector::from_element(6, 1.0);
        let (mu, sd) = s.band(&mean, &f, 0.01).unwrap();
        for (k, &z) in g.phases().iter().enumerate() {
            let phi = basis.eval(z);
            for d in 0..2 {
                let mut row = DVector::zeros(6);
                for i in 0..3 {
                    row[d * 3 + i] = phi[i];
                }
                let var = (row.transpose() * &cov * &row)[(0, 0)] + 0.01;
                assert!((sd[(k, d)] - var.sqrt()).abs() < 1e-12);
                assert!((mu[(k, d)] - 1.0).abs() < 1e-12); // partition of unity
            }
        }
    }
}
