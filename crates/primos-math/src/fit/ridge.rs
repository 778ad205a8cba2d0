//! Ridge regression of one demonstration onto the basis (Eq. 2), one n×n Cholesky shared by
//! every DoF: ω_d = (ΦᵀΦ + λI)⁻¹ Φᵀ τ_d. No Kronecker matrix is ever formed.

use std::sync::Arc;

use nalgebra::{Cholesky, Const, DMatrix, DVector, Dyn};

use crate::data::dataset::Demonstration;
use crate::error::{MathError, Result};
use crate::fit::basis::{RbfBasis, phases};
use crate::numeric::linalg::{cholesky_solve, tr_mul};

/// The sufficient statistics and weights of one demonstration's fit.
///
/// `gram` = ΦᵀΦ and `projection` = Φᵀq are all that Eq. 7 needs later, so the α of a
/// demonstration for any set of components costs O(n²·d·n_c), independent of T. What depends on
/// the time grid only (ΦᵀΦ, Φᵀ1) is shared by every demonstration recorded on it.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoFit {
    /// Φ of its time grid, T×n (what a reconstruction Ψω multiplies).
    pub phi: Arc<DMatrix<f64>>,
    /// ΦᵀΦ, n×n.
    pub gram: Arc<DMatrix<f64>>,
    /// Φᵀq, n×d.
    pub projection: DMatrix<f64>,
    /// ω stacked DoF-major, length n·d (Eq. 2).
    pub weights: DVector<f64>,
    /// Φᵀ1: the column sums of Φ, n.
    pub column_sums: Arc<DVector<f64>>,
    /// Per DoF, the mean c_d of its values and Σ_t (q_td − c_d)².
    pub value_means: Vec<f64>,
    pub centred_squares: Vec<f64>,
}

/// Eq. 2 for every DoF of one demonstration.
pub fn fit_demo(basis: &RbfBasis, ridge: f64, demo: &Demonstration) -> Result<DemoFit> {
    let phi = basis.matrix(&phases(demo.t()));
    Design::new(phi, ridge).fit(demo.q(), demo.name())
}

/// Eq. 2 given the design matrix Φ (T×n) and the values q (T×d).
pub fn fit_design(phi: &DMatrix<f64>, ridge: f64, q: &DMatrix<f64>, name: &str) -> Result<DemoFit> {
    Design::new(phi.clone(), ridge).fit(q, name)
}

/// The design matrix Φ (T×n) of one time grid with what every demonstration recorded on it
/// shares: ΦᵀΦ, Φᵀ1 and the Cholesky factor of ΦᵀΦ + λI (Eq. 2's left side).
#[derive(Debug, Clone)]
pub struct Design {
    phi: Arc<DMatrix<f64>>,
    ridge: f64,
    gram: Arc<DMatrix<f64>>,
    column_sums: Arc<DVector<f64>>,
    /// `None` when ΦᵀΦ + λI is (numerically) singular.
    factor: Option<Cholesky<f64, Dyn>>,
}

impl Design {
    pub fn new(phi: DMatrix<f64>, ridge: f64) -> Self {
        let gram = tr_mul(&phi, &phi);
        let factor = regularized_factor(&gram, ridge);
        let column_sums = DVector::from_fn(phi.ncols(), |i, _| {
            primos_kernels::sum(phi.column(i).as_slice())
        });
        Self {
            phi: Arc::new(phi),
            ridge,
            gram: Arc::new(gram),
            column_sums: Arc::new(column_sums),
            factor,
        }
    }

    /// Φ.
    pub fn phi(&self) -> &DMatrix<f64> {
        &self.phi
    }

    /// ΦᵀΦ.
    pub fn gram(&self) -> &DMatrix<f64> {
        &self.gram
    }

    /// Eq. 2 for the values q (T×d) of the demonstration `name` recorded on this grid.
    pub fn fit(&self, q: &DMatrix<f64>, name: &str) -> Result<DemoFit> {
        let singular = || MathError::SingularFit {
            name: name.to_string(),
            frames: self.phi.nrows(),
            basis: self.phi.ncols(),
            ridge: self.ridge,
        };
        let projection = tr_mul(&self.phi, q);
        let factor = self.factor.as_ref().ok_or_else(singular)?;
        let mut weights = projection.clone();
        cholesky_solve(factor.l_dirty(), weights.as_mut_slice());
        if !weights.iter().all(|v| v.is_finite()) {
            return Err(singular());
        }
        let frames = q.nrows().max(1) as f64;
        let value_means: Vec<f64> = q
            .column_iter()
            .map(|c| primos_kernels::sum(c.as_slice()) / frames)
            .collect();
        let centred_squares = q
            .column_iter()
            .zip(&value_means)
            .map(|(c, &m)| primos_kernels::sum_of(c.as_slice(), |v| (v - m) * (v - m)))
            .collect();
        Ok(DemoFit {
            phi: Arc::clone(&self.phi),
            gram: Arc::clone(&self.gram),
            projection,
            // ω stacked DoF-major: the n×d solution's column-major storage, no copy
            weights: weights.reshape_generic(Dyn(self.phi.ncols() * q.ncols()), Const::<1>),
            column_sums: Arc::clone(&self.column_sums),
            value_means,
            centred_squares,
        })
    }
}

/// The Cholesky factor of G + λI; `None` when it is singular or numerically so.
fn regularized_factor(gram: &DMatrix<f64>, ridge: f64) -> Option<Cholesky<f64, Dyn>> {
    let mut a = gram.clone();
    for i in 0..a.nrows() {
        a[(i, i)] += ridge;
    }
    let scale = a.diagonal().max();
    let chol = a.cholesky()?;
    // A Cholesky that "succeeds" on a numerically singular matrix gives a tiny pivot: refuse it.
    let l = chol.l_dirty();
    let min_pivot = (0..l.nrows())
        .map(|i| l[(i, i)])
        .fold(f64::INFINITY, f64::min);
    if min_pivot.is_nan() || min_pivot * min_pivot <= scale * 1e-14 {
        return None;
    }
    Some(chol)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::params::FitParams;

    #[test]
    fn matches_direct_normal_equations_per_dof() {
        let params = FitParams::new(4, None, 1e-3).unwrap();
        let basis = RbfBasis::new(&params);
        let t: Vec<f64> = (0..15).map(|k| k as f64 * 0.1).collect();
        let q = DMatrix::from_fn(15, 2, |r, c| ((r as f64) * 0.3 + c as f64).sin());
        let demo = Demonstration::new("d", t.clone(), q.clone()).unwrap();
        let fit = fit_demo(&basis, 1e-3, &demo).unwrap();
        // reference: build Φ row by row, invert with LU, DoF by DoF
        let phi = DMatrix::from_fn(15, 4, |r, c| basis.eval(r as f64 / 14.0)[c]);
        let a = phi.transpose() * &phi + DMatrix::identity(4, 4) * 1e-3;
        let inv = a.try_inverse().unwrap();
        for d in 0..2 {
            let w = &inv * phi.transpose() * q.column(d);
            for i in 0..4 {
                assert!((fit.weights[d * 4 + i] - w[i]).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn singular_without_ridge_is_an_error() {
        let params = FitParams::new(20, None, 0.0).unwrap();
        let basis = RbfBasis::new(&params);
        let demo = Demonstration::new(
            "two",
            vec![0.0, 1.0],
            DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        )
        .unwrap();
        assert!(matches!(
            fit_demo(&basis, 0.0, &demo),
            Err(MathError::SingularFit {
                frames: 2,
                basis: 20,
                ..
            })
        ));
        // with a ridge factor the same data fits
        assert!(fit_demo(&basis, 1e-6, &demo).is_ok());
    }

    #[test]
    fn the_value_statistics_and_products_agree_with_direct_computations() {
        let params = FitParams::new(5, None, 1e-6).unwrap();
        let basis = RbfBasis::new(&params);
        let mut rng = crate::numeric::rng::Rng::new(8);
        for (frames, d) in [(2, 1), (9, 3), (40, 8), (33, 13), (101, 62)] {
            let t: Vec<f64> = (0..frames).map(|k| k as f64 * 0.01).collect();
            let q = DMatrix::from_fn(frames, d, |i, j| match (i + j) % 3 {
                0 => -0.0,
                _ => rng.normal() * 10f64.powi((j % 4) as i32 - 1),
            });
            let demo = Demonstration::new("d", t.clone(), q.clone()).unwrap();
            let fit = fit_demo(&basis, 1e-6, &demo).unwrap();
            for (j, c) in q.column_iter().enumerate() {
                let mean = c.sum() / frames as f64;
                let squares: f64 = c.iter().map(|v| (v - mean) * (v - mean)).sum();
                let scale = c.iter().map(|v| v.abs()).sum::<f64>() / frames as f64;
                assert!(
                    (fit.value_means[j] - mean).abs() <= 1e-15 * scale,
                    "{frames} × {d}"
                );
                assert!(
                    (fit.centred_squares[j] - squares).abs() <= 1e-13 * (squares + 1e-300),
                    "{frames} × {d}"
                );
            }
            // ΦᵀΦ and Φᵀq as nalgebra's products give them, to round-off
            let phi = basis.matrix(&phases(&t));
            let close = |ours: &DMatrix<f64>, theirs: &DMatrix<f64>| {
                (ours - theirs).abs().max() <= 1e-13 * (1.0 + theirs.abs().max())
            };
            assert!(close(&fit.gram, &phi.tr_mul(&phi)), "{frames} × {d}");
            assert!(close(&fit.projection, &phi.tr_mul(&q)), "{frames} × {d}");
        }
    }
}
