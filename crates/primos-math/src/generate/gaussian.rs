//! A multivariate Gaussian with the two operations movement primitives need: Gaussian
//! conditioning on linear observations (SPEC §5, via-points) and seeded sampling that also
//! works for covariances that are only positive semi-definite.

use nalgebra::{DMatrix, DVector};

use crate::error::{MathError, Result};
use crate::numeric::linalg::{jacobi_eigen, matvec, symmetrize};
use crate::numeric::rng::Rng;

/// N(mean, cov).
#[derive(Debug, Clone, PartialEq)]
pub struct Gaussian {
    pub mean: DVector<f64>,
    pub cov: DMatrix<f64>,
}

/// The metric of a Gaussian: ‖x − μ‖²_Σ⁺ = xᵀ Σ⁺ x with the pseudo-inverse taken on the
/// eigenvalues above 1e-12 of the largest (one eigen-decomposition, any number of points).
#[derive(Debug, Clone)]
pub struct Whitening {
    mean: DVector<f64>,
    /// Rows v_jᵀ/√λ_j of the kept eigenpairs.
    rows: DMatrix<f64>,
}

impl Whitening {
    /// (x − μ)ᵀ Σ⁺ (x − μ).
    pub fn squared(&self, x: &DVector<f64>) -> f64 {
        let c = x - &self.mean;
        (&self.rows * c).norm_squared()
    }
}

impl Gaussian {
    /// Its [`Whitening`].
    pub fn whitening(&self) -> Whitening {
        let (values, vectors) = jacobi_eigen(&self.cov);
        let top = values.first().copied().unwrap_or(0.0);
        let kept: Vec<usize> = (0..values.len())
            .filter(|&j| values[j] > 0.0 && values[j] > 1e-12 * top)
            .collect();
        let rows = DMatrix::from_fn(kept.len(), self.dim(), |r, c| {
            vectors[(c, kept[r])] / values[kept[r]].sqrt()
        });
        Whitening {
            mean: self.mean.clone(),
            rows,
        }
    }

    /// Checks that the shapes agree and every entry is finite.
    pub fn new(mean: DVector<f64>, cov: DMatrix<f64>) -> Result<Self> {
        let n = mean.len();
        if cov.shape() != (n, n) {
            return Err(MathError::WrongLength {
                what: "the covariance matrix (rows × columns)",
                expected: n * n,
                got: cov.len(),
            });
        }
        if mean.iter().any(|v| !v.is_finite()) {
            return Err(MathError::NonFiniteResult {
                what: "the distribution's mean",
            });
        }
        if cov.iter().any(|v| !v.is_finite()) {
            return Err(MathError::NonFiniteResult {
                what: "the distribution's covariance",
            });
        }
        Ok(Self { mean, cov })
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Conditions on y = A x + offset + ε, ε ~ N(0, noise) (SPEC §5):
    /// K = ΣAᵀ(AΣA^T + Σ_y)⁻¹, μ' = μ + K(y − Aμ − offset), Σ' = Σ − KAΣ.
    pub fn condition(
        &self,
        a: &DMatrix<f64>,
        offset: &DVector<f64>,
        y: &DVector<f64>,
        noise: &DMatrix<f64>,
    ) -> Result<Self> {
        let obs = a.nrows();
        if a.ncols() != self.dim() {
            return Err(MathError::WrongLength {
                what: "observation matrix columns",
                expected: self.dim(),
                got: a.ncols(),
            });
        }
        if y.len() != obs || offset.len() != obs || noise.shape() != (obs, obs) {
            return Err(MathError::WrongLength {
                what: "observed values",
                expected: obs,
                got: y.len(),
            });
        }
        if obs == 0 {
            return Ok(self.clone());
        }
        let sa = &self.cov * a.transpose(); // ΣAᵀ, dim×obs
        let mut s = a * &sa + noise;
        symmetrize(&mut s);
        let innovation = y - a * &self.mean - offset;
        // K = ΣAᵀ S⁻¹, computed as (S⁻¹ AΣ)ᵀ with S symmetric
        let sinv_as = match s.clone().cholesky() {
            Some(ch) => ch.solve(&sa.transpose()),
            None => s.lu().solve(&sa.transpose()).ok_or(MathError::Singular {
                what: "via-point conditioning (AΣA^T + Σ_y); give the via-point a variance > 0",
            })?,
        };
        let k = sinv_as.transpose();
        let mean = &self.mean + &k * innovation;
        let mut cov = &self.cov - &k * sa.transpose();
        symmetrize(&mut cov);
        Self::new(mean, cov).map_err(|e| match e {
            MathError::NonFiniteResult { .. } => MathError::NonFiniteResult {
                what: "the distribution conditioned on the via-points (a via-point's value or variance too large?)",
            },
            e => e,
        })
    }

    /// A factor L with L Lᵀ = Σ⁺, Σ⁺ = Σ with negative eigenvalues clipped to 0:
    /// L = V diag(√max(λ, 0)). Deterministic (Jacobi), so samples match across platforms.
    pub fn sampling_factor(&self) -> DMatrix<f64> {
        let (vals, vecs) = jacobi_eigen(&self.cov);
        let mut l = vecs;
        for (c, &lambda) in vals.iter().enumerate() {
            let s = lambda.max(0.0).sqrt();
            l.column_mut(c).iter_mut().for_each(|x| *x *= s);
        }
        l
    }

    /// `count` draws μ + Lε with ε ~ N(0, I) from `rng`, in order: draw i uses normals
    /// i·dim … (i+1)·dim − 1 of the stream.
    pub fn sample(&self, rng: &mut Rng, count: usize) -> Vec<DVector<f64>> {
        let l = self.sampling_factor();
        (0..count).map(|_| self.draw(&l, rng)).collect()
    }

    /// One sample μ + Lε with `factor` = [`Self::sampling_factor`] and ε ~ N(0, I) from `rng`:
    /// successive draws are the successive samples of [`Self::sample`].
    pub fn draw(&self, factor: &DMatrix<f64>, rng: &mut Rng) -> DVector<f64> {
        let eps = DVector::from_fn(self.dim(), |_, _| rng.normal());
        &self.mean + matvec(factor, eps.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> Gaussian {
        let cov = DMatrix::from_row_slice(3, 3, &[2.0, 0.5, 0.1, 0.5, 1.0, 0.3, 0.1, 0.3, 0.8]);
        Gaussian::new(DVector::from_vec(vec![1.0, -1.0, 0.5]), cov).unwrap()
    }

    #[test]
    fn conditioning_matches_information_form() {
        // Independent formula: posterior precision Σ⁻¹ + AᵀΣ_y⁻¹A,
        // posterior mean Σ'(Σ⁻¹μ + AᵀΣ_y⁻¹(y − offset)).
        let g = example();
        let a = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 2.0, 0.5, -1.0, 0.0]);
        let offset = DVector::from_vec(vec![0.1, -0.2]);
        let y = DVector::from_vec(vec![2.0, 0.3]);
        let noise = DMatrix::from_diagonal(&DVector::from_vec(vec![0.01, 0.05]));
        let post = g.condition(&a, &offset, &y, &noise).unwrap();
        let prec = g.cov.clone().try_inverse().unwrap();
        let ninv = noise.clone().try_inverse().unwrap();
        let post_prec = &prec + a.transpose() * &ninv * &a;
        let cov = post_prec.try_inverse().unwrap();
        let mean = &cov * (&prec * &g.mean + a.transpose() * &ninv * (&y - &offset));
        assert!((post.mean - mean).abs().max() < 1e-10);
        assert!((post.cov - cov).abs().max() < 1e-10);
    }

    #[test]
    fn conditioning_on_joint_gaussian_block_formula() {
        // Textbook joint Gaussian of (x, y): condition x on y = Ax exactly (tiny noise).
        let g = example();
        let a = DMatrix::from_row_slice(1, 3, &[0.0, 1.0, 0.0]);
        let post = g
            .condition(
                &a,
                &DVector::zeros(1),
                &DVector::from_vec(vec![0.0]),
                &DMatrix::zeros(1, 1),
            )
            .unwrap();
        // x₂ observed = 0: μ' = μ + Σ_{:,2}/Σ_22 (0 − μ₂)
        let s = g.cov.column(1) / g.cov[(1, 1)];
        let mean = &g.mean + &s * (0.0 - g.mean[1]);
        assert!((post.mean.clone() - mean).abs().max() < 1e-12);
        assert!(post.cov[(1, 1)].abs() < 1e-12);
    }

    #[test]
    fn samples_reproduce_moments_even_when_semidefinite() {
        // rank-2 covariance in 3D, plus a tiny negative eigenvalue from round-off
        let v = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 1.0, 1.0, 0.0, 2.0]);
        let mut cov = &v * v.transpose();
        cov[(2, 2)] -= 1e-14;
        let g = Gaussian::new(DVector::from_vec(vec![0.5, 0.0, -2.0]), cov.clone()).unwrap();
        let mut rng = Rng::new(3);
        let n = 40_000;
        let xs = g.sample(&mut rng, n);
        let mean = xs.iter().fold(DVector::zeros(3), |acc, x| acc + x) / n as f64;
        let mut emp = DMatrix::zeros(3, 3);
        for x in &xs {
            let c = x - &mean;
            emp += &c * c.transpose();
        }
        emp /= n as f64;
        assert!((mean - &g.mean).abs().max() < 0.05);
        assert!((emp - cov).abs().max() < 0.1);
        assert!(xs.iter().all(|x| x.iter().all(|v| v.is_finite())));
    }

    #[test]
    fn same_seed_same_samples() {
        let g = example();
        let a = g.sample(&mut Rng::new(11), 5);
        let b = g.sample(&mut Rng::new(11), 5);
        assert_eq!(a, b);
    }
}
