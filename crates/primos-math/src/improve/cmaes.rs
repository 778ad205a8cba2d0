//! CMA-ES, the search of SPEC §14 (Hansen, "The CMA Evolution Strategy: A Tutorial", 2016): a
//! search distribution N(m, σ²C) sampled λ times a generation (`ask`), moved towards the μ best
//! by log weights, C adapted by the rank-one (evolution path p_c) and rank-μ updates, σ by
//! cumulative step-size adaptation (path p_σ), with the tutorial's default constants. Draws come
//! from the seeded [`Rng`], C's eigenvectors from the Jacobi method and `exp`/`ln` from `libm`,
//! so a seed gives the same search natively and in WebAssembly.

use nalgebra::{DMatrix, DVector};

use crate::error::{MathError, Result};
use crate::numeric::linalg::{jacobi_eigen, symmetrize};
use crate::numeric::rng::Rng;

/// A CMA-ES search over ℝⁿ, minimising.
#[derive(Debug, Clone)]
pub struct CmaEs {
    n: usize,
    lambda: usize,
    weights: Vec<f64>,
    mueff: f64,
    cc: f64,
    cs: f64,
    c1: f64,
    cmu: f64,
    damps: f64,
    chi_n: f64,
    mean: DVector<f64>,
    sigma: f64,
    cov: DMatrix<f64>,
    pc: DVector<f64>,
    ps: DVector<f64>,
    /// C = B diag(d²) Bᵀ, refreshed lazily (every 1/(c₁+c_μ)/n/10 generations' evaluations).
    b: DMatrix<f64>,
    d: Vec<f64>,
    evaluations: usize,
    decomposed_at: usize,
    generation: usize,
    rng: Rng,
    /// The last generation's draws, z ~ N(0, I) and x = m + σ B D z, for `tell`.
    asked: Vec<DVector<f64>>,
}

impl CmaEs {
    /// A search from `mean` with step `sigma` and C = I; `lambda` candidates a generation (the
    /// tutorial's 4 + ⌊3 ln n⌋ when `None`), draws from `seed`.
    pub fn new(mean: DVector<f64>, sigma: f64, lambda: Option<usize>, seed: u64) -> Result<Self> {
        let n = mean.len();
        if n == 0 {
            return Err(MathError::NoComponents);
        }
        if !(sigma.is_finite() && sigma > 0.0) || mean.iter().any(|v| !v.is_finite()) {
            return Err(MathError::NonFiniteResult {
                what: "the search's start (its mean and step must be finite, the step above 0)",
            });
        }
        let nf = n as f64;
        let lambda = lambda
            .unwrap_or(4 + (3.0 * libm::log(nf)).floor() as usize)
            .max(2);
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=mu)
            .map(|i| libm::log((lambda as f64 + 1.0) / 2.0) - libm::log(i as f64))
            .collect();
        let total: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / total).collect();
        let mueff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
        let cs = (mueff + 2.0) / (nf + mueff + 5.0);
        let c1 = 2.0 / ((nf + 1.3).powi(2) + mueff);
        let cmu = (1.0 - c1).min(2.0 * (mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
        let damps = 1.0 + 2.0 * (((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Ok(Self {
            n,
            lambda,
            weights,
            mueff,
            cc,
            cs,
            c1,
            cmu,
            damps,
            chi_n,
            mean,
            sigma,
            cov: DMatrix::identity(n, n),
            pc: DVector::zeros(n),
            ps: DVector::zeros(n),
            b: DMatrix::identity(n, n),
            d: vec![1.0; n],
            evaluations: 0,
            decomposed_at: 0,
            generation: 0,
            rng: Rng::new(seed),
            asked: Vec::new(),
        })
    }

    /// λ candidates of this generation: x_k = m + σ B D z_k, z_k ~ N(0, I).
    pub fn ask(&mut self) -> &[DVector<f64>] {
        self.asked = (0..self.lambda)
            .map(|_| {
                let z = DVector::from_fn(self.n, |i, _| self.d[i] * self.rng.normal());
                &self.mean + &self.b * z * self.sigma
            })
            .collect();
        &self.asked
    }

    /// Moves the distribution by the costs of the candidates `ask` gave (in its order; lower is
    /// better). A cost that is not a number is refused.
    pub fn tell(&mut self, costs: &[f64]) -> Result<()> {
        if costs.len() != self.asked.len() {
            return Err(MathError::WrongLength {
                what: "costs (one per candidate asked for)",
                expected: self.asked.len(),
                got: costs.len(),
            });
        }
        if costs.iter().any(|c| c.is_nan()) {
            return Err(MathError::NonFiniteResult {
                what: "a cost (NaN)",
            });
        }
        let mut order: Vec<usize> = (0..costs.len()).collect();
        order.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]));
        self.evaluations += costs.len();
        self.generation += 1;
        let old = self.mean.clone();
        let ys: Vec<DVector<f64>> = order
            .iter()
            .take(self.weights.len())
            .map(|&k| (&self.asked[k] - &old) / self.sigma)
            .collect();
        let mut yw = DVector::zeros(self.n);
        for (w, y) in self.weights.iter().zip(&ys) {
            yw += y * *w;
        }
        self.mean = &old + &yw * self.sigma;
        // p_σ with C^{-1/2} y_w = B D⁻¹ Bᵀ y_w
        let mut by = self.b.tr_mul(&yw);
        for (v, d) in by.iter_mut().zip(&self.d) {
            *v /= d;
        }
        let inv_sqrt_y = &self.b * by;
        self.ps = &self.ps * (1.0 - self.cs)
            + inv_sqrt_y * (self.cs * (2.0 - self.cs) * self.mueff).sqrt();
        let done = 1.0 - libm::pow(1.0 - self.cs, 2.0 * self.generation as f64);
        let nf = self.n as f64;
        let hsig = self.ps.norm() / done.sqrt() / self.chi_n < 1.4 + 2.0 / (nf + 1.0);
        let h = if hsig { 1.0 } else { 0.0 };
        self.pc = &self.pc * (1.0 - self.cc)
            + &yw * (h * (self.cc * (2.0 - self.cc) * self.mueff).sqrt());
        // C: the rank-one update by p_c and the rank-μ update by the μ best steps
        let c1a = self.c1 * (1.0 - (1.0 - h * h) * self.cc * (2.0 - self.cc));
        self.cov *= 1.0 - c1a - self.cmu;
        self.cov.ger(self.c1, &self.pc, &self.pc, 1.0);
        for (w, y) in self.weights.iter().zip(&ys) {
            self.cov.ger(self.cmu * w, y, y, 1.0);
        }
        symmetrize(&mut self.cov);
        self.sigma *=
            libm::exp(((self.cs / self.damps) * (self.ps.norm() / self.chi_n - 1.0)).min(1.0));
        let every = self.lambda as f64 / (self.c1 + self.cmu) / nf / 10.0;
        if (self.evaluations - self.decomposed_at) as f64 > every {
            self.decompose();
        }
        if !self.sigma.is_finite() || self.mean.iter().any(|v| !v.is_finite()) {
            return Err(MathError::NonFiniteResult {
                what: "the search distribution",
            });
        }
        Ok(())
    }

    fn decompose(&mut self) {
        self.decomposed_at = self.evaluations;
        let (values, vectors) = jacobi_eigen(&self.cov);
        self.d = values.iter().map(|v| v.max(0.0).sqrt()).collect();
        self.b = vectors;
    }

    /// `true` once the search cannot move on: its steps σ·√C_ii all below 10⁻¹² of the
    /// mean's size, or C's condition number past 10¹⁴ (the tutorial's `tolx` and
    /// `conditioncov`). Asking on would divide by steps that underflow to zero.
    pub fn converged(&self) -> bool {
        let scale = 1.0 + self.mean.amax();
        let widest = self.cov.diagonal().iter().fold(0.0f64, |w, v| w.max(*v));
        let (lo, hi) = self.d.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), d| {
            (lo.min(*d), hi.max(*d))
        });
        self.sigma * widest.sqrt() < 1e-12 * scale || hi * hi > 1e14 * lo * lo
    }

    /// The distribution's mean m.
    pub fn mean(&self) -> &DVector<f64> {
        &self.mean
    }

    /// The step size σ.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// C (the distribution's covariance is σ²C).
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.cov
    }

    /// Candidates a generation, λ.
    pub fn population(&self) -> usize {
        self.lambda
    }

    /// Generations told so far.
    pub fn generation(&self) -> usize {
        self.generation
    }

    /// Costs told so far.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere(x: &DVector<f64>) -> f64 {
        x.norm_squared()
    }

    fn ellipsoid(x: &DVector<f64>) -> f64 {
        let n = x.len() as f64;
        x.iter()
            .enumerate()
            .map(|(i, v)| 1e6f64.powf(i as f64 / (n - 1.0)) * v * v)
            .sum()
    }

    fn rosenbrock(x: &DVector<f64>) -> f64 {
        (0..x.len() - 1)
            .map(|i| 100.0 * (x[i + 1] - x[i] * x[i]).powi(2) + (1.0 - x[i]).powi(2))
            .sum()
    }

    /// Evaluations until f < 1e-8 from (x0, …, x0) with σ = 1 (`None` past 100 000, or when the
    /// search converged elsewhere: a local minimum).
    fn evaluations(f: fn(&DVector<f64>) -> f64, n: usize, x0: f64, seed: u64) -> Option<usize> {
        let mut es = CmaEs::new(DVector::from_element(n, x0), 1.0, None, seed).unwrap();
        while es.evaluations() < 100_000 && !es.converged() {
            let xs = es.ask();
            let costs: Vec<f64> = xs.iter().map(f).collect();
            let best = costs.iter().copied().fold(f64::INFINITY, f64::min);
            if best < 1e-8 {
                return Some(es.evaluations() + costs.len());
            }
            es.tell(&costs).unwrap();
        }
        None
    }

    /// The median over the seeds 1…20 of the runs that reach 1e-8, and how many do (Rosenbrock
    /// from 0 in 5 and more dimensions has a local minimum a run may end in, for pycma too).
    fn median(f: fn(&DVector<f64>) -> f64, n: usize, x0: f64) -> (f64, usize) {
        let mut runs: Vec<usize> = (1..=20)
            .filter_map(|seed| evaluations(f, n, x0, seed))
            .collect();
        runs.sort_unstable();
        let k = runs.len();
        let middle = if k % 2 == 1 {
            runs[k / 2] as f64
        } else {
            (runs[k / 2 - 1] + runs[k / 2]) as f64 / 2.0
        };
        (middle, k)
    }

    /// pycma 4.x (`CMA_active=False`, the tutorial's algorithm), the same start, medians of
    /// 20 seeds of the evaluations to 1e-8: the implementation must be within 25 % of them.
    #[test]
    fn it_needs_as_many_evaluations_as_pycma() {
        for (name, f, n, x0, pycma) in [
            ("sphere", sphere as fn(&DVector<f64>) -> f64, 5, 1.0, 624),
            ("sphere", sphere, 10, 1.0, 1295),
            ("ellipsoid", ellipsoid, 5, 1.0, 1980),
            ("ellipsoid", ellipsoid, 10, 1.0, 5490),
            ("rosenbrock", rosenbrock, 5, 0.0, 1976),
            ("rosenbrock", rosenbrock, 10, 0.0, 5980),
        ] {
            let (ours, reached) = median(f, n, x0);
            let ratio = ours / pycma as f64;
            eprintln!(
                "{name} {n}-D: {ours} evaluations (pycma {pycma}), {reached} of 20 reach 1e-8"
            );
            assert!(
                (0.75..=1.25).contains(&ratio) && reached >= 16,
                "{name} {n}-D: {ours} evaluations, pycma {pycma} ({ratio:.2}×), {reached} of 20"
            );
        }
    }

    #[test]
    fn a_seed_gives_the_same_search_and_bad_costs_are_refused() {
        let run = |seed| {
            let mut es = CmaEs::new(DVector::from_element(4, 1.0), 0.5, Some(6), seed).unwrap();
            for _ in 0..30 {
                let costs: Vec<f64> = es.ask().iter().map(rosenbrock).collect();
                es.tell(&costs).unwrap();
            }
            (es.mean().clone(), es.sigma(), es.covariance().clone())
        };
        assert_eq!(run(7), run(7));
        assert_ne!(run(7).0, run(8).0);
        let mut es = CmaEs::new(DVector::zeros(3), 1.0, None, 1).unwrap();
        assert_eq!(es.population(), 7);
        let n = es.ask().len();
        assert!(es.tell(&vec![1.0; n - 1]).is_err());
        let mut nan = vec![1.0; n];
        nan[2] = f64::NAN;
        assert!(es.tell(&nan).is_err());
        assert!(CmaEs::new(DVector::zeros(3), 0.0, None, 1).is_err());
        // a search on a constant cost shrinks until it says it has converged, never NaN
        let mut flat = CmaEs::new(DVector::zeros(2), 1.0, None, 3).unwrap();
        let mut told = 0;
        while !flat.converged() && told < 100_000 {
            let n = flat.ask().len();
            flat.tell(&vec![0.0; n]).unwrap();
            told += 1;
        }
        assert!(flat.sigma().is_finite());
        assert!(CmaEs::new(DVector::zeros(0), 1.0, None, 1).is_err());
    }
}
