//! A movement completed from its beginning (SPEC §13, "Partial observation"): frames (t_k, y_k)
//! of some DoFs, k = 1…K, seen from the start t₁ of a movement that lasts D, so z_k = (t_k − t₁)/D
//! and y = Ψ_obs(ω̄ + Ωα) + ε, ε ~ N(0, σ²I). For each duration of a grid (those shorter than the
//! observation skipped) the score is log N(y; Ψ_obs(ω̄ + Ωμ_α), HΣ_αHᵀ + σ²I), H = Ψ_obsΩ; D̂ is the
//! first maximiser, and α given the frames at D̂ is SPEC §5's conditioning with Σ_y = σ²I.
//!
//! Never a dense (K·d)² solve: with Σ_α = LLᵀ and G = HL (K·d × n_c), Woodbury and the
//! determinant lemma give Σ_y⁻¹ = (I − G(σ²I + GᵀG)⁻¹Gᵀ)/σ² and
//! log det Σ_y = (K·d − n_c) log σ² + log det(σ²I + GᵀG); the posterior is
//! α̂ = μ + L(σ²I + GᵀG)⁻¹Gᵀr, Σ_α|y = σ²L(σ²I + GᵀG)⁻¹Lᵀ, r = y − Ψ_obs(ω̄ + Ωμ).

use nalgebra::{DMatrix, DVector};

use crate::math::error::{MathError, Result};
use crate::math::fit::pro_primos::ProPrimos;
use crate::math::generate::gaussian::Gaussian;
use crate::math::numeric::linalg::symmetrize;

/// σ² of the observed frames unless given (SPEC §13).
pub const DEFAULT_NOISE: f64 = 1e-4;
/// Durations of the default grid, 0.5× to 2× the model's (SPEC §13).
pub const DEFAULT_DURATIONS: usize = 61;

/// Observed frames of some of a model's DoFs: `t` (K, increasing) and `y` (K × `dofs.len()`),
/// column c the model's DoF `dofs[c]`.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    pub t: &'a [f64],
    pub y: &'a DMatrix<f64>,
    pub dofs: &'a [usize],
}

/// The duration grid D_j = lo + j(hi − lo)/(n − 1), j = 0…n−1 (one value when n = 1).
pub fn duration_grid(lo: f64, hi: f64, n: usize) -> Result<Vec<f64>> {
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi >= lo) || n == 0 {
        return Err(MathError::BadDurationGrid { lo, hi, n });
    }
    Ok(match n {
        1 => vec![lo],
        _ => (0..n)
            .map(|j| lo + j as f64 * (hi - lo) / (n - 1) as f64)
            .collect(),
    })
}

/// The default grid: 0.5× to 2× `duration`, [`DEFAULT_DURATIONS`] values.
pub fn default_grid(duration: f64) -> Result<Vec<f64>> {
    duration_grid(0.5 * duration, 2.0 * duration, DEFAULT_DURATIONS)
}

/// What a prediction found: D̂, the score of every duration tried, and α given the frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// t₁: where the movement starts.
    pub start: f64,
    pub duration: f64,
    /// (D, log-likelihood) of every duration of the grid not shorter than the observation.
    pub log_likelihood: Vec<(f64, f64)>,
    /// N(α̂, Σ_α|y) at D̂.
    pub alpha: Gaussian,
}

/// The sums one duration needs: GᵀG, Gᵀr, rᵀr and the count of observed values.
struct Sums {
    gtg: DMatrix<f64>,
    gtr: DVector<f64>,
    rtr: f64,
    count: usize,
}

/// The sums at duration `d`, with L the prior's factor.
fn sums(
    model: &ProPrimos,
    prior: &Gaussian,
    factor: &DMatrix<f64>,
    obs: &Observation<'_>,
    d: f64,
) -> Sums {
    let t1 = obs.t[0];
    let phases: Vec<f64> = obs.t.iter().map(|&t| (t - t1) / d).collect();
    let phi = model.basis().matrix(&phases); // K × n
    let n = phi.ncols();
    let nc = factor.ncols();
    let (mut gtg, mut gtr, mut rtr) = (DMatrix::zeros(nc, nc), DVector::zeros(nc), 0.0);
    for (c, &j) in obs.dofs.iter().enumerate() {
        let omega = model.components().rows(j * n, n); // n × n_c
        let mean = model.mean_weights().rows(j * n, n);
        let h = &phi * omega; // K × n_c
        let g = &h * factor;
        let r = obs.y.column(c) - &phi * mean - &h * &prior.mean;
        gtg += g.tr_mul(&g);
        gtr += g.tr_mul(&r);
        rtr += r.norm_squared();
    }
    Sums {
        gtg,
        gtr,
        rtr,
        count: obs.t.len() * obs.dofs.len(),
    }
}

/// σ²I + GᵀG, factored.
fn inner(s: &Sums, noise: f64) -> Result<nalgebra::Cholesky<f64, nalgebra::Dyn>> {
    let mut m = s.gtg.clone();
    for i in 0..m.nrows() {
        m[(i, i)] += noise;
    }
    symmetrize(&mut m);
    m.cholesky().ok_or(MathError::Singular {
        what: "the prediction's observation covariance (give --noise > 0)",
    })
}

/// log N(y; Ψ_obs(ω̄ + Ωμ), HΣHᵀ + σ²I) from the sums.
fn log_likelihood_of(s: &Sums, noise: f64) -> Result<f64> {
    let chol = inner(s, noise)?;
    let nc = s.gtg.nrows();
    let log_det_inner: f64 = chol.l().diagonal().iter().map(|v| 2.0 * v.ln()).sum();
    let log_det = (s.count as f64 - nc as f64) * noise.ln() + log_det_inner;
    let quad = (s.rtr - s.gtr.dot(&chol.solve(&s.gtr))) / noise;
    Ok(-0.5 * (s.count as f64 * (2.0 * std::f64::consts::PI).ln() + log_det + quad))
}

/// Checks the observation and σ².
fn check(model: &ProPrimos, obs: &Observation<'_>, noise: f64) -> Result<()> {
    if !(noise.is_finite() && noise > 0.0) {
        return Err(MathError::BadNoise(noise));
    }
    if obs.t.is_empty() || obs.dofs.is_empty() {
        return Err(MathError::EmptyObservation);
    }
    if obs.y.shape() != (obs.t.len(), obs.dofs.len()) {
        return Err(MathError::WrongLength {
            what: "observed values (frames × DoFs)",
            expected: obs.t.len() * obs.dofs.len(),
            got: obs.y.len(),
        });
    }
    if let Some(&j) = obs.dofs.iter().find(|&&j| j >= model.dofs().len()) {
        return Err(MathError::BadDof {
            index: j,
            dofs: model.dofs().len(),
        });
    }
    if obs.t.windows(2).any(|w| w[1].is_nan() || w[1] <= w[0])
        || obs.t.iter().any(|t| !t.is_finite())
    {
        return Err(MathError::ObservationTimes);
    }
    if obs.y.iter().any(|v| !v.is_finite()) {
        return Err(MathError::NonFiniteResult {
            what: "an observed value",
        });
    }
    Ok(())
}

/// The log-likelihood of the frames at duration `d` (SPEC §13), for the prior `prior`.
pub fn log_likelihood(
    model: &ProPrimos,
    prior: &Gaussian,
    obs: &Observation<'_>,
    noise: f64,
    d: f64,
) -> Result<f64> {
    check(model, obs, noise)?;
    let factor = prior.sampling_factor();
    log_likelihood_of(&sums(model, prior, &factor, obs, d), noise)
}

/// Predicts the movement the frames begin (SPEC §13): D̂ over `durations` (those shorter than
/// t_K − t₁ skipped) and α given the frames at D̂, from `prior`.
pub fn predict(
    model: &ProPrimos,
    prior: &Gaussian,
    obs: &Observation<'_>,
    noise: f64,
    durations: &[f64],
) -> Result<Prediction> {
    check(model, obs, noise)?;
    let span = obs.t[obs.t.len() - 1] - obs.t[0];
    let tried: Vec<f64> = durations
        .iter()
        .copied()
        .filter(|&d| d.is_finite() && d > 0.0 && d >= span)
        .collect();
    if tried.is_empty() {
        return Err(MathError::DurationsTooShort {
            observed: span,
            longest: durations.iter().copied().fold(f64::NAN, f64::max),
        });
    }
    let factor = prior.sampling_factor();
    let scored = tried
        .iter()
        .map(|&d| {
            Ok((
                d,
                log_likelihood_of(&sums(model, prior, &factor, obs, d), noise)?,
            ))
        })
        .collect::<Result<Vec<(f64, f64)>>>()?;
    // the first maximiser
    let best = scored
        .iter()
        .copied()
        .fold(scored[0], |b, x| if x.1 > b.1 { x } else { b });
    let s = sums(model, prior, &factor, obs, best.0);
    let chol = inner(&s, noise)?;
    let mean = &prior.mean + &factor * chol.solve(&s.gtr);
    let mut cov = &factor * chol.inverse() * factor.transpose() * noise;
    symmetrize(&mut cov);
    Ok(Prediction {
        start: obs.t[0],
        duration: best.0,
        log_likelihood: scored,
        alpha: Gaussian::new(mean, cov)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::data::params::FitParams;
    use crate::math::data::synthetic::wave_dataset;

    fn model() -> ProPrimos {
        let ds = wave_dataset(9, 3, 40).unwrap();
        ProPrimos::fit(&ds, &FitParams::new(7, None, 1e-6).unwrap(), 3).unwrap()
    }

    /// The observation matrix H and offset of frames at duration d, written out per entry:
    /// rows ordered (DoF, frame).
    fn dense(m: &ProPrimos, t: &[f64], dofs: &[usize], d: f64) -> (DMatrix<f64>, DVector<f64>) {
        let n = m.basis().len();
        let nc = m.component_count();
        let rows = t.len() * dofs.len();
        let mut h = DMatrix::zeros(rows, nc);
        let mut off = DVector::zeros(rows);
        for (c, &j) in dofs.iter().enumerate() {
            for (k, &tk) in t.iter().enumerate() {
                let phi = m.basis().eval((tk - t[0]) / d);
                let r = c * t.len() + k;
                for (i, p) in phi.iter().enumerate() {
                    off[r] += p * m.mean_weights()[j * n + i];
                    for a in 0..nc {
                        h[(r, a)] += p * m.components()[(j * n + i, a)];
                    }
                }
            }
        }
        (h, off)
    }

    fn frames(
        m: &ProPrimos,
        alpha: &DVector<f64>,
        d: f64,
        t: &[f64],
        dofs: &[usize],
    ) -> DMatrix<f64> {
        let (h, off) = dense(m, t, dofs, d);
        let y = h * alpha + off;
        DMatrix::from_column_slice(t.len(), dofs.len(), y.as_slice())
    }

    #[test]
    fn the_log_likelihood_is_the_dense_normal_density() {
        let m = model();
        let prior = m.alpha_distribution();
        let t: Vec<f64> = (0..6).map(|k| 0.3 + 0.05 * k as f64).collect();
        let dofs = [0, 2];
        let alpha = DVector::from_vec(vec![0.5, -0.2, 0.1]);
        let mut y = frames(&m, &alpha, 0.4, &t, &dofs);
        y[(2, 1)] += 0.01;
        let obs = Observation {
            t: &t,
            y: &y,
            dofs: &dofs,
        };
        for (d, noise) in [(0.4, 1e-3), (0.9, 1e-2), (0.26, 0.5)] {
            let got = log_likelihood(&m, prior, &obs, noise, d).unwrap();
            let (h, off) = dense(&m, &t, &dofs, d);
            let s =
                &h * &prior.cov * h.transpose() + DMatrix::identity(h.nrows(), h.nrows()) * noise;
            let yv = DVector::from_column_slice(y.as_slice());
            let r = yv - &h * &prior.mean - off;
            let chol = s.clone().cholesky().unwrap();
            let log_det: f64 = chol.l().diagonal().iter().map(|v| 2.0 * v.ln()).sum();
            let want = -0.5
                * (h.nrows() as f64 * (2.0 * std::f64::consts::PI).ln()
                    + log_det
                    + r.dot(&chol.solve(&r)));
            assert!(
                (got - want).abs() < 1e-8 * want.abs().max(1.0),
                "D = {d}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn the_posterior_is_spec_5s_conditioning_and_the_duration_is_recovered() {
        let m = model();
        let prior = m.alpha_distribution();
        let grid = duration_grid(0.2, 0.8, 13).unwrap();
        let truth = grid[6]; // 0.5
        let alpha = DVector::from_vec(vec![0.8, 0.3, -0.4]);
        // the first 60 % of the movement, 15 frames
        let t: Vec<f64> = (0..15)
            .map(|k| 1.0 + k as f64 * 0.6 * truth / 14.0)
            .collect();
        let dofs = [0, 1, 2];
        let y = frames(&m, &alpha, truth, &t, &dofs);
        let obs = Observation {
            t: &t,
            y: &y,
            dofs: &dofs,
        };
        let p = predict(&m, prior, &obs, 1e-6, &grid).unwrap();
        assert_eq!(p.duration, truth);
        assert_eq!(p.start, 1.0);
        // durations shorter than the 0.3 s seen are skipped
        assert_eq!(p.log_likelihood.first().unwrap().0, grid[2]);
        let (h, off) = dense(&m, &t, &dofs, truth);
        let yv = DVector::from_column_slice(y.as_slice());
        let want = prior
            .condition(
                &h,
                &off,
                &yv,
                &(DMatrix::identity(h.nrows(), h.nrows()) * 1e-6),
            )
            .unwrap();
        assert!((&p.alpha.mean - &want.mean).abs().max() < 1e-8);
        assert!((&p.alpha.cov - &want.cov).abs().max() < 1e-10);
        assert!(
            (&p.alpha.mean - &alpha).abs().max() < 1e-3,
            "{} vs {alpha}",
            p.alpha.mean
        );
    }

    #[test]
    fn bad_observations_are_refused() {
        let m = model();
        let prior = m.alpha_distribution();
        let t = [0.0, 0.1, 0.2];
        let y = DMatrix::zeros(3, 1);
        let obs = Observation {
            t: &t,
            y: &y,
            dofs: &[0],
        };
        let e = predict(&m, prior, &obs, 1e-4, &[0.05, 0.1]).unwrap_err();
        assert!(matches!(e, MathError::DurationsTooShort { .. }), "{e}");
        let empty = DMatrix::zeros(0, 1);
        let none = Observation {
            t: &[],
            y: &empty,
            dofs: &[0],
        };
        assert!(matches!(
            predict(&m, prior, &none, 1e-4, &[1.0]),
            Err(MathError::EmptyObservation)
        ));
        assert!(duration_grid(1.0, 0.5, 3).is_err());
    }
}
