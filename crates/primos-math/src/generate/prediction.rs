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

use crate::error::{MathError, Result};
use crate::fit::pro_primos::ProPrimos;
use crate::generate::gaussian::Gaussian;
use crate::numeric::linalg::symmetrize;

/// σ² of the observed frames unless given (SPEC §13).
pub const DEFAULT_NOISE: f64 = 1e-4;
/// Durations of the default grid, 0.5× to 2× the model's (SPEC §13).
pub const DEFAULT_DURATIONS: usize = 61;

pub use crate::numeric::sizes::MAX_DURATIONS;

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
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi >= lo) || n == 0 || n > MAX_DURATIONS {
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

/// The frames a fraction F of a demonstration of `frames` frames shows: ⌈F·T⌉ (SPEC §13), at
/// most T (0 for F = 0).
pub fn observed_frames(fraction: f64, frames: usize) -> usize {
    ((fraction.clamp(0.0, 1.0) * frames as f64).ceil() as usize).min(frames)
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

/// What no duration changes, per observed DoF j: B_j = Ω_j L (n × n_c) and the prior's mean
/// weights m_j = ω̄_j + Ω_j μ (column j of an n × d matrix), so that G = [Φ B_j]_j and
/// r_j = y_j − Φ m_j.
struct Fixed {
    b: Vec<DMatrix<f64>>,
    m: DMatrix<f64>,
}

impl Fixed {
    fn new(model: &ProPrimos, prior: &Gaussian, factor: &DMatrix<f64>, dofs: &[usize]) -> Self {
        let n = model.basis().len();
        let mut m = DMatrix::zeros(n, dofs.len());
        let b = dofs
            .iter()
            .enumerate()
            .map(|(c, &j)| {
                let omega = model.components().rows(j * n, n);
                m.set_column(
                    c,
                    &(model.mean_weights().rows(j * n, n) + omega * &prior.mean),
                );
                omega * factor
            })
            .collect();
        Self { b, m }
    }
}

/// The sums at duration `d`: with Φ (K × n) the frames' basis, GᵀG = Σ_j B_jᵀ(ΦᵀΦ)B_j and
/// Gᵀr = Σ_j B_jᵀ(Φᵀr_j), so a duration costs one K × n basis and one ΦᵀΦ, never Φ·Ω per DoF.
fn sums(model: &ProPrimos, fixed: &Fixed, obs: &Observation<'_>, d: f64) -> Sums {
    let t1 = obs.t[0];
    let phases: Vec<f64> = obs.t.iter().map(|&t| (t - t1) / d).collect();
    let phi = model.basis().matrix_by_recurrence(&phases); // K × n
    let ptp = phi.tr_mul(&phi); // n × n
    let r = obs.y - &phi * &fixed.m; // K × d
    let ptr = phi.tr_mul(&r); // n × d
    let nc = fixed.b.first().map_or(0, |b| b.ncols());
    let (mut gtg, mut gtr) = (DMatrix::zeros(nc, nc), DVector::zeros(nc));
    for (c, b) in fixed.b.iter().enumerate() {
        gtg += b.tr_mul(&(&ptp * b));
        gtr += b.tr_mul(&ptr.column(c));
    }
    Sums {
        gtg,
        gtr,
        rtr: r.norm_squared(),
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

/// Observed times: at least one, finite, strictly increasing.
pub fn check_times(t: &[f64]) -> Result<()> {
    if t.is_empty() {
        return Err(MathError::EmptyObservation);
    }
    if t.windows(2).any(|w| w[1].is_nan() || w[1] <= w[0]) || t.iter().any(|t| !t.is_finite()) {
        return Err(MathError::ObservationTimes);
    }
    Ok(())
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
    check_times(obs.t)?;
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
    let fixed = Fixed::new(model, prior, &factor, obs.dofs);
    log_likelihood_of(&sums(model, &fixed, obs, d), noise)
}

/// The durations of `durations` a movement seen at times `t` (from t₁ to t_K) can last: those
/// not shorter than t_K − t₁ (SPEC §13); none is an error.
pub fn tried_durations(t: &[f64], durations: &[f64]) -> Result<Vec<f64>> {
    let span = match (t.first(), t.last()) {
        (Some(a), Some(b)) => b - a,
        _ => return Err(MathError::EmptyObservation),
    };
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
    Ok(tried)
}

/// The first (D, score) of the highest score (SPEC §13's D̂); `scored` is not empty.
pub fn first_maximiser(scored: &[(f64, f64)]) -> (f64, f64) {
    scored
        .iter()
        .copied()
        .fold(scored[0], |b, x| if x.1 > b.1 { x } else { b })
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
    let tried = tried_durations(obs.t, durations)?;
    let factor = prior.sampling_factor();
    let fixed = Fixed::new(model, prior, &factor, obs.dofs);
    let scored = tried
        .iter()
        .map(|&d| Ok((d, log_likelihood_of(&sums(model, &fixed, obs, d), noise)?)))
        .collect::<Result<Vec<(f64, f64)>>>()?;
    let best = first_maximiser(&scored);
    let s = sums(model, &fixed, obs, best.0);
    Ok(Prediction {
        start: obs.t[0],
        duration: best.0,
        log_likelihood: scored,
        alpha: posterior(prior, &factor, &s, noise)?,
    })
}

/// α given the observation the sums belong to: μ + L(σ²I + GᵀG)⁻¹Gᵀr, σ²L(σ²I + GᵀG)⁻¹Lᵀ.
fn posterior(prior: &Gaussian, factor: &DMatrix<f64>, s: &Sums, noise: f64) -> Result<Gaussian> {
    let chol = inner(s, noise)?;
    let mean = &prior.mean + factor * chol.solve(&s.gtr);
    let mut cov = factor * chol.inverse() * factor.transpose() * noise;
    symmetrize(&mut cov);
    Gaussian::new(mean, cov)
}

/// Any linear observation of α, r = A(α − μ) + ε with ε ~ N(0, σ²I) and r = y − offset − Aμ
/// (m rows, A m × n_c; L = `factor`, LLᵀ = Σ_α): the log-likelihood of r and α given it, by
/// the same low-rank formulas (what a linearised task-space observation needs).
pub fn linear_gaussian(
    prior: &Gaussian,
    factor: &DMatrix<f64>,
    a: &DMatrix<f64>,
    r: &DVector<f64>,
    noise: f64,
) -> Result<(f64, Gaussian)> {
    if !(noise.is_finite() && noise > 0.0) {
        return Err(MathError::BadNoise(noise));
    }
    let g = a * factor;
    let s = Sums {
        gtg: g.tr_mul(&g),
        gtr: g.tr_mul(r),
        rtr: r.norm_squared(),
        count: r.len(),
    };
    Ok((
        log_likelihood_of(&s, noise)?,
        posterior(prior, factor, &s, noise)?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::params::FitParams;
    use crate::data::synthetic::wave_dataset;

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
    fn a_linear_observation_is_the_dense_normal_and_spec_5s_conditioning() {
        let m = model();
        let prior = m.alpha_distribution();
        let a = DMatrix::from_fn(5, 3, |i, j| ((i * 3 + j) as f64 * 0.7).sin());
        let r = DVector::from_fn(5, |i, _| 0.1 * i as f64 - 0.2);
        let noise = 0.05;
        let (ll, post) = linear_gaussian(prior, &prior.sampling_factor(), &a, &r, noise).unwrap();
        let s = &a * &prior.cov * a.transpose() + DMatrix::identity(5, 5) * noise;
        let chol = s.clone().cholesky().unwrap();
        let log_det: f64 = chol.l().diagonal().iter().map(|v| 2.0 * v.ln()).sum();
        let want =
            -0.5 * (5.0 * (2.0 * std::f64::consts::PI).ln() + log_det + r.dot(&chol.solve(&r)));
        assert!(
            (ll - want).abs() < 1e-9 * want.abs().max(1.0),
            "{ll} vs {want}"
        );
        // y = offset + Aμ + r with offset 0
        let y = &a * &prior.mean + &r;
        let cond = prior
            .condition(
                &a,
                &DVector::zeros(5),
                &y,
                &(DMatrix::identity(5, 5) * noise),
            )
            .unwrap();
        assert!((&post.mean - &cond.mean).abs().max() < 1e-10);
        assert!((&post.cov - &cond.cov).abs().max() < 1e-10);
        assert!(linear_gaussian(prior, &prior.sampling_factor(), &a, &r, 0.0).is_err());
    }

    #[test]
    fn a_fraction_shows_its_ceiling_of_frames() {
        assert_eq!(observed_frames(0.0, 40), 0);
        assert_eq!(observed_frames(0.5, 41), 21);
        assert_eq!(observed_frames(0.01, 40), 1);
        assert_eq!(observed_frames(1.0, 40), 40);
        assert_eq!(observed_frames(2.0, 40), 40);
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
