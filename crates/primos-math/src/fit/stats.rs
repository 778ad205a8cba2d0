//! Sufficient statistics of a fit (SPEC §15): the fit is two reduces over the demonstrations, so
//! any engine that maps and reduces (a pool of processes, Dask, a cluster) can run it.
//!
//! - Pass 1, [`WeightStats`]: per chunk of demonstrations the count, mean and scatter of their
//!   ridge weights ω_i (Eq. 2); merged, they give μ_ω and Σ_ω (Eq. 4), whose eigenpairs give ω̄
//!   and Ω (Eq. 13, the same sign rule).
//! - Pass 2, [`AlphaStats`]: with ω̄ and Ω given to every worker, per chunk the count, mean and
//!   scatter of the α_i of Eq. 7; merged, they give μ_α and Σ_α (Eqs. 8–9), and with pass 1 the
//!   model ([`WeightStats::model`]).
//!
//! The members are a count, a mean and a scatter Σ(x_i − x̄)(x_i − x̄)ᵀ rather than SPEC's sums
//! (Σx_i, Σx_ix_iᵀ): the same statistics, merged by Chan, Golub and LeVeque's pairwise update
//! (x̄ = x̄_a + δ·m_b/m, S = S_a + S_b + δδᵀ·m_a·m_b/m, δ = x̄_b − x̄_a), which is exact to
//! round-off in any order of merges and has none of the cancellation of Σxxᵀ/m − x̄x̄ᵀ when the
//! weights' mean is large against their spread.

use nalgebra::{DMatrix, DVector};

use crate::data::dataset::Dataset;
use crate::data::params::FitParams;
use crate::error::{MathError, Result};
use crate::fit::primos::{PrincipalMovements, alphas_of, sorted_pairs};
use crate::fit::pro_primos::{ModelParts, ProPrimos};
use crate::fit::promp::ProMp;

/// A count, mean and scatter of vectors, merged pairwise.
#[derive(Debug, Clone, PartialEq)]
struct Moments {
    count: usize,
    mean: DVector<f64>,
    /// Σ (x_i − mean)(x_i − mean)ᵀ.
    scatter: DMatrix<f64>,
}

impl Moments {
    /// The moments of `xs`, each of length `dim`.
    fn of<'a>(xs: impl Iterator<Item = &'a DVector<f64>> + Clone, dim: usize) -> Self {
        let mut count = 0usize;
        let mut mean = DVector::zeros(dim);
        for x in xs.clone() {
            mean += x;
            count += 1;
        }
        mean /= count.max(1) as f64;
        let mut scatter = DMatrix::zeros(dim, dim);
        for x in xs {
            let c = x - &mean;
            scatter.ger(1.0, &c, &c, 1.0);
        }
        crate::numeric::linalg::symmetrize(&mut scatter);
        Self {
            count,
            mean,
            scatter,
        }
    }

    /// Both together (the pairwise update).
    fn merge(&self, other: &Self) -> Self {
        let (a, b) = (self.count as f64, other.count as f64);
        let m = a + b;
        if m == 0.0 {
            return self.clone();
        }
        let delta = &other.mean - &self.mean;
        let mean = &self.mean + &delta * (b / m);
        let mut scatter = &self.scatter + &other.scatter;
        scatter.ger(a * b / m, &delta, &delta, 1.0);
        crate::numeric::linalg::symmetrize(&mut scatter);
        Self {
            count: self.count + other.count,
            mean,
            scatter,
        }
    }

    /// The population covariance scatter / m.
    fn covariance(&self) -> DMatrix<f64> {
        &self.scatter / self.count.max(1) as f64
    }
}

/// Pass 1 of SPEC §15: the count, mean and scatter of the weights ω_i of some demonstrations
/// (Eq. 2), fitted with `params` on `dofs`, and the sum of their durations.
#[derive(Debug, Clone, PartialEq)]
pub struct WeightStats {
    params: FitParams,
    dofs: Vec<String>,
    weights: Moments,
    durations: f64,
}

impl WeightStats {
    /// The statistics of the demonstrations of `dataset` (a chunk of the whole).
    pub fn of(dataset: &Dataset, params: &FitParams) -> Result<Self> {
        let promp = ProMp::fit(dataset, params)?;
        let weights = Moments::of(promp.fits().iter().map(|f| &f.weights), promp.weight_dim());
        Ok(Self {
            params: *params,
            dofs: dataset.dofs().to_vec(),
            weights,
            durations: dataset.demos().iter().map(|d| d.duration()).sum(),
        })
    }

    /// The statistics of both chunks; statistics of other fit parameters or DoFs are refused.
    pub fn merge(&self, other: &Self) -> Result<Self> {
        if self.params != other.params {
            return Err(MathError::StatsMismatch {
                what: "fit parameters (basis, width, ridge)",
            });
        }
        if self.dofs != other.dofs {
            return Err(MathError::StatsMismatch { what: "DoFs" });
        }
        Ok(Self {
            params: self.params,
            dofs: self.dofs.clone(),
            weights: self.weights.merge(&other.weights),
            durations: self.durations + other.durations,
        })
    }

    /// How many demonstrations the statistics hold.
    pub fn count(&self) -> usize {
        self.weights.count
    }

    /// The fit parameters.
    pub fn params(&self) -> &FitParams {
        &self.params
    }

    /// The DoF names.
    pub fn dofs(&self) -> &[String] {
        &self.dofs
    }

    /// μ_ω = (1/m) Σ ω_i (Eq. 4).
    pub fn mean(&self) -> &DVector<f64> {
        &self.weights.mean
    }

    /// Σ_ω = (1/m) Σ (ω_i − μ_ω)(ω_i − μ_ω)ᵀ (Eq. 4, population).
    pub fn covariance(&self) -> DMatrix<f64> {
        self.weights.covariance()
    }

    /// ω̄ and the principal movements (SPEC §4): the eigenpairs of Σ_ω, largest first, zero ones
    /// dropped, the sign rule applied — what [`PrincipalMovements::fit`] gives from the weights
    /// themselves (there through the m×m Gram matrix when m < n·d).
    pub fn principal_movements(&self) -> Result<PrincipalMovements> {
        if self.count() == 0 {
            return Err(MathError::NoDemonstrations);
        }
        let cov = self.covariance();
        let total = cov.trace();
        Ok(PrincipalMovements::from_eigenpairs(
            self.weights.mean.clone(),
            sorted_pairs(cov),
            total,
        ))
    }

    /// The model the one-process fit gives ([`ProPrimos::fit`]) from pass 1's statistics and
    /// pass 2's, which must have been computed with this pass's ω̄ and Ω of `alphas`' size.
    pub fn model(&self, alphas: &AlphaStats) -> Result<ProPrimos> {
        let pm = self.principal_movements()?;
        let nc = alphas.omega.ncols();
        let omega = pm.components(nc)?;
        if alphas.params != self.params || alphas.dofs != self.dofs {
            return Err(MathError::StatsMismatch {
                what: "fit parameters or DoFs (pass 2 against pass 1)",
            });
        }
        if alphas.omega != omega || &alphas.mean_weights != pm.mean_weights() {
            return Err(MathError::StatsMismatch {
                what: "mean weights and principal movements (pass 2 must use pass 1's)",
            });
        }
        if alphas.count() != self.count() {
            return Err(MathError::StatsMismatch {
                what: "demonstrations (pass 2 over other demonstrations than pass 1)",
            });
        }
        let eigenvalues = (0..nc)
            .map(|c| pm.eigenvalues().get(c).copied().unwrap_or(0.0))
            .collect();
        ProPrimos::from_parts(ModelParts {
            params: self.params,
            dofs: self.dofs.clone(),
            mean_weights: pm.mean_weights().clone(),
            components: omega,
            eigenvalues,
            total_variance: pm.total_variance(),
            mu_alpha: alphas.alphas.mean.clone(),
            sigma_alpha: alphas.alphas.covariance(),
            noise_var: 0.0,
            duration: self.durations / self.count() as f64,
            demos: self.count(),
            context: None,
            units: None,
        })
    }
}

/// Pass 2 of SPEC §15: the count, mean and scatter of the α_i (Eq. 7) of some demonstrations
/// for a given ω̄ and Ω (pass 1's, handed to every worker).
#[derive(Debug, Clone, PartialEq)]
pub struct AlphaStats {
    params: FitParams,
    dofs: Vec<String>,
    mean_weights: DVector<f64>,
    omega: DMatrix<f64>,
    alphas: Moments,
}

impl AlphaStats {
    /// The statistics of the α of the demonstrations of `dataset` (a chunk) for ω̄ = `mean` and
    /// Ω = `omega` (from [`WeightStats::principal_movements`] of the whole).
    pub fn of(
        dataset: &Dataset,
        params: &FitParams,
        mean: &DVector<f64>,
        omega: &DMatrix<f64>,
    ) -> Result<Self> {
        let promp = ProMp::fit(dataset, params)?;
        if mean.len() != promp.weight_dim() || omega.nrows() != promp.weight_dim() {
            return Err(MathError::WrongLength {
                what: "mean weights and principal movements (basis × DoFs)",
                expected: promp.weight_dim(),
                got: omega.nrows(),
            });
        }
        let alphas = alphas_of(&promp, omega, mean)?;
        Ok(Self {
            params: *params,
            dofs: dataset.dofs().to_vec(),
            mean_weights: mean.clone(),
            omega: omega.clone(),
            alphas: Moments::of(alphas.iter(), omega.ncols()),
        })
    }

    /// The statistics of both chunks; statistics of another fit, DoFs, ω̄ or Ω are refused.
    pub fn merge(&self, other: &Self) -> Result<Self> {
        if self.params != other.params || self.dofs != other.dofs {
            return Err(MathError::StatsMismatch {
                what: "fit parameters or DoFs",
            });
        }
        if self.omega != other.omega || self.mean_weights != other.mean_weights {
            return Err(MathError::StatsMismatch {
                what: "mean weights and principal movements",
            });
        }
        Ok(Self {
            alphas: self.alphas.merge(&other.alphas),
            ..self.clone()
        })
    }

    /// How many demonstrations the statistics hold.
    pub fn count(&self) -> usize {
        self.alphas.count
    }

    /// μ_α = (1/m) Σ α_i.
    pub fn mean(&self) -> &DVector<f64> {
        &self.alphas.mean
    }

    /// Σ_α = (1/m) Σ (α_i − μ_α)(α_i − μ_α)ᵀ.
    pub fn covariance(&self) -> DMatrix<f64> {
        self.alphas.covariance()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::synthetic::wave_dataset;

    fn chunk(ds: &Dataset, range: std::ops::Range<usize>) -> Dataset {
        Dataset::new(ds.dofs().to_vec(), ds.demos()[range].to_vec()).unwrap()
    }

    /// ‖a − b‖ / ‖b‖ (max norms).
    fn rel(a: &[f64], b: &[f64]) -> f64 {
        let scale = b
            .iter()
            .fold(0.0f64, |s, v| s.max(v.abs()))
            .max(f64::MIN_POSITIVE);
        a.iter()
            .zip(b)
            .fold(0.0f64, |s, (x, y)| s.max((x - y).abs()))
            / scale
    }

    #[test]
    fn the_pairwise_merge_is_the_moments_of_the_union() {
        // by hand: {1, 3} and {6}: mean 10/3, scatter (1 − 10/3)² + (3 − 10/3)² + (6 − 10/3)²
        let one = |v: f64| DVector::from_vec(vec![v]);
        let a = Moments::of([one(1.0), one(3.0)].iter(), 1);
        let b = Moments::of([one(6.0)].iter(), 1);
        let ab = a.merge(&b);
        assert_eq!(ab.count, 3);
        assert!((ab.mean[0] - 10.0 / 3.0).abs() < 1e-15);
        let by_hand: f64 = [1.0f64, 3.0, 6.0]
            .iter()
            .map(|x| (x - 10.0 / 3.0).powi(2))
            .sum();
        assert!(
            (ab.scatter[(0, 0)] - by_hand).abs() < 1e-13,
            "{}",
            ab.scatter
        );
        assert_eq!(b.merge(&a).count, 3);
        let empty = Moments::of(std::iter::empty(), 1);
        assert_eq!(empty.merge(&a), a.merge(&empty));
    }

    #[test]
    fn chunks_merged_in_any_order_give_the_one_process_fit() {
        let ds = wave_dataset(11, 3, 60).unwrap();
        let params = FitParams::new(8, None, 1e-6).unwrap();
        let nc = 3;
        let whole = ProPrimos::fit(&ds, &params, nc).unwrap().to_parts();
        let parts = [0..4, 4..5, 5..11];
        let stats: Vec<WeightStats> = parts
            .iter()
            .map(|r| WeightStats::of(&chunk(&ds, r.clone()), &params).unwrap())
            .collect();
        let forward = stats[0].merge(&stats[1]).unwrap().merge(&stats[2]).unwrap();
        let backward = stats[2].merge(&stats[1].merge(&stats[0]).unwrap()).unwrap();
        for w in [&forward, &backward] {
            assert_eq!(w.count(), 11);
            let pm = w.principal_movements().unwrap();
            let omega = pm.components(nc).unwrap();
            let alphas: Vec<AlphaStats> = parts
                .iter()
                .map(|r| {
                    AlphaStats::of(&chunk(&ds, r.clone()), &params, pm.mean_weights(), &omega)
                        .unwrap()
                })
                .collect();
            let a = alphas[1]
                .merge(&alphas[0])
                .unwrap()
                .merge(&alphas[2])
                .unwrap();
            let model = w.model(&a).unwrap().to_parts();
            let close = |what: &str, x: &[f64], y: &[f64]| {
                let r = rel(x, y);
                assert!(r < 1e-12, "{what}: {r:e}");
            };
            close(
                "mean weights",
                model.mean_weights.as_slice(),
                whole.mean_weights.as_slice(),
            );
            close(
                "Ω",
                model.components.as_slice(),
                whole.components.as_slice(),
            );
            close("λ", &model.eigenvalues, &whole.eigenvalues);
            // μ_α is about 0 (ω̄ is the weights' mean): its error against the α's own spread
            let spread = whole.sigma_alpha.diagonal().max().sqrt();
            let off = rel(model.mu_alpha.as_slice(), whole.mu_alpha.as_slice())
                * whole.mu_alpha.amax().max(f64::MIN_POSITIVE)
                / spread;
            assert!(off < 1e-12, "μ_α: {off:e} of the spread");
            close(
                "Σ_α",
                model.sigma_alpha.as_slice(),
                whole.sigma_alpha.as_slice(),
            );
            close("trace", &[model.total_variance], &[whole.total_variance]);
            close("duration", &[model.duration], &[whole.duration]);
            assert_eq!(model.demos, whole.demos);
        }
    }

    #[test]
    fn statistics_of_another_fit_are_refused() {
        let ds = wave_dataset(6, 2, 40).unwrap();
        let p8 = FitParams::new(8, None, 1e-6).unwrap();
        let p9 = FitParams::new(9, None, 1e-6).unwrap();
        let a = WeightStats::of(&chunk(&ds, 0..3), &p8).unwrap();
        let b = WeightStats::of(&chunk(&ds, 3..6), &p9).unwrap();
        assert!(matches!(a.merge(&b), Err(MathError::StatsMismatch { .. })));
        let whole = WeightStats::of(&ds, &p8).unwrap();
        let pm = whole.principal_movements().unwrap();
        let omega = pm.components(2).unwrap();
        let alphas = AlphaStats::of(&ds, &p8, pm.mean_weights(), &omega).unwrap();
        let other = AlphaStats::of(&ds, &p8, pm.mean_weights(), &(&omega * 2.0)).unwrap();
        assert!(alphas.merge(&other).is_err());
        // pass 2 over some of the demonstrations only
        let some = AlphaStats::of(&chunk(&ds, 0..3), &p8, pm.mean_weights(), &omega).unwrap();
        let e = whole.model(&some).unwrap_err().to_string();
        assert!(e.contains("other demonstrations"), "{e}");
        assert!(whole.model(&alphas).is_ok());
    }
}
