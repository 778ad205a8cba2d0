//! Via-points (SPEC §5, Eqs. 8–12): "at phase z*, DoFs i, j, … pass through y* with variance Σ_y",
//! turned into the linear observation y* = Ψ_{z*} ω + ε that Gaussian conditioning needs.

use nalgebra::{DMatrix, DVector};

use crate::error::{MathError, Result};
use crate::fit::basis::RbfBasis;

/// Default variance of a via-point when none is given: 1e-6 (σ = 10⁻³ in the DoF's unit).
pub const DEFAULT_VIA_VARIANCE: f64 = 1e-6;

/// One via-point: at `phase`, each `(dof, value)` is observed with variance `variance`.
#[derive(Debug, Clone, PartialEq)]
pub struct ViaPoint {
    pub phase: f64,
    pub values: Vec<(usize, f64)>,
    pub variance: f64,
}

impl ViaPoint {
    /// Checks the phase (in [0, 1]), the variance (finite, ≥ 0) and the values (finite).
    pub fn new(phase: f64, values: Vec<(usize, f64)>, variance: f64) -> Result<Self> {
        if !(0.0..=1.0).contains(&phase) {
            return Err(MathError::BadPhase(phase));
        }
        if !(variance.is_finite() && variance >= 0.0) {
            return Err(MathError::BadVariance(variance));
        }
        if values.iter().any(|(_, v)| !v.is_finite()) {
            return Err(MathError::NonFiniteResult {
                what: "a via-point's value",
            });
        }
        Ok(Self {
            phase,
            values,
            variance,
        })
    }
}

/// Stacked observation rows of Ψ for every observed (via-point, DoF): row r is e_d ⊗ Φ(z*)ᵀ,
/// with the observed values y* and the diagonal noise Σ_y.
pub struct Observation {
    pub psi: DMatrix<f64>,
    pub y: DVector<f64>,
    pub noise: DMatrix<f64>,
}

/// Builds the observation of several via-points for weights of `dofs` DoFs on `basis`.
pub fn observe(basis: &RbfBasis, dofs: usize, vias: &[ViaPoint]) -> Result<Observation> {
    let n = basis.len();
    let rows: usize = vias.iter().map(|v| v.values.len()).sum();
    let mut psi = DMatrix::zeros(rows, n * dofs);
    let mut y = DVector::zeros(rows);
    let mut noise = DMatrix::zeros(rows, rows);
    let mut r = 0;
    for via in vias {
        let phi = basis.eval(via.phase);
        for &(dof, value) in &via.values {
            if dof >= dofs {
                return Err(MathError::BadDof { index: dof, dofs });
            }
            for (i, &p) in phi.iter().enumerate() {
                psi[(r, dof * n + i)] = p;
            }
            y[r] = value;
            noise[(r, r)] = via.variance;
            r += 1;
        }
    }
    Ok(Observation { psi, y, noise })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::params::FitParams;

    #[test]
    fn rows_select_the_dof_block() {
        let basis = RbfBasis::new(&FitParams::new(3, None, 0.0).unwrap());
        let via = ViaPoint::new(0.25, vec![(1, 2.0)], 0.5).unwrap();
        let obs = observe(&basis, 2, &[via]).unwrap();
        assert_eq!(obs.psi.shape(), (1, 6));
        let phi = basis.eval(0.25);
        assert_eq!(
            obs.psi.row(0).iter().copied().collect::<Vec<_>>()[3..],
            phi[..]
        );
        assert_eq!(obs.psi[(0, 0)], 0.0);
        assert_eq!(obs.noise[(0, 0)], 0.5);
        assert!(
            observe(
                &basis,
                1,
                &[ViaPoint::new(0.1, vec![(1, 0.0)], 0.0).unwrap()]
            )
            .is_err()
        );
        assert!(ViaPoint::new(1.5, vec![], 0.0).is_err());
        assert!(ViaPoint::new(0.5, vec![], -1.0).is_err());
    }
}
