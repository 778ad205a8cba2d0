//! A movement completed from where its hand was seen (SPEC §13, `primos predict --observed-ee`):
//! frames (t_k, x*_k), k = 1…K, of a link's world position. For each duration D of the grid the
//! frames are task-space observations at z_k = (t_k − t₁)/D with variance σ²·I, conditioned
//! through the kinematics as `--via-ee` is: x_L(q(α)) linearised at the current mean,
//! x_L(q(α)) ≈ x_L(q(α_i)) + A_i(α − α_i), one 3 × n_c block per frame, the prior conditioned
//! again at each new mean (Gauss–Newton on the MAP objective, a step that does not lower it
//! halved). The score of D is the log-likelihood of the frames under the last linearisation,
//! log N(x*; x_L(q(α_i)) + A(μ − α_i), AΣAᵀ + σ²I), by the low-rank formulas of
//! [`primos_math::prediction`]; D̂ is the first maximiser and α given the frames is the last
//! iterate's posterior there.

use nalgebra::{DMatrix, DVector, Vector3};

use super::model::Robot;
use super::task::{BACKTRACKS, LatentModel, MAX_ITERATIONS, PriorMetric, TaskError, chain};
use primos_math::prediction::{
    Prediction, check_times, first_maximiser, linear_gaussian, tried_durations,
};
use primos_math::{Gaussian, MathError};

/// Where link `link`'s origin was seen (world, metres) at the times `t`.
#[derive(Debug, Clone, Copy)]
pub struct HandFrames<'a> {
    pub t: &'a [f64],
    pub positions: &'a [Vector3<f64>],
    pub link: usize,
}

/// One duration's problem: the frames' basis rows and ∂q/∂α.
struct AtDuration<'a> {
    latent: &'a LatentModel<'a>,
    robot: &'a Robot,
    mapping: &'a [Option<usize>],
    frames: &'a HandFrames<'a>,
    phis: Vec<Vec<f64>>,
    rows: Vec<DMatrix<f64>>,
}

/// A linearisation at α_i: the link's positions and A (3K × n_c).
struct Linearised {
    positions: Vec<Vector3<f64>>,
    a: DMatrix<f64>,
}

impl AtDuration<'_> {
    fn linearise(&self, x: &DVector<f64>, poses: &mut Vec<nalgebra::Isometry3<f64>>) -> Linearised {
        let k = self.phis.len();
        let mut a = DMatrix::zeros(3 * k, x.len());
        let mut positions = Vec::with_capacity(k);
        for (f, (phi, dq)) in self.phis.iter().zip(&self.rows).enumerate() {
            let q = self.latent.joints(self.robot, self.mapping, phi, x);
            self.robot.forward_into(&q, poses);
            let (pos, jac) = self.robot.position_jacobian_at(poses, self.frames.link);
            a.rows_mut(3 * f, 3)
                .copy_from(&chain(&jac, dq, self.mapping));
            positions.push(pos);
        }
        Linearised { positions, a }
    }

    /// r = x* − x_L(q(α_i)) − A(μ − α_i): the frames against the linearisation, from μ.
    fn residual(&self, lin: &Linearised, x: &DVector<f64>, mean: &DVector<f64>) -> DVector<f64> {
        let shift = &lin.a * (mean - x);
        DVector::from_fn(3 * lin.positions.len(), |i, _| {
            self.frames.positions[i / 3][i % 3] - lin.positions[i / 3][i % 3] - shift[i]
        })
    }

    fn objective(
        &self,
        metric: &PriorMetric,
        x: &DVector<f64>,
        lin: &Linearised,
        noise: f64,
    ) -> f64 {
        let misses: f64 = lin
            .positions
            .iter()
            .zip(self.frames.positions)
            .map(|(p, y)| (p - y).norm_squared())
            .sum();
        metric.squared(x) + misses / noise
    }
}

/// The score of one duration and α given the frames there.
fn at_duration(
    problem: &AtDuration<'_>,
    prior: &Gaussian,
    factor: &DMatrix<f64>,
    metric: &PriorMetric,
    noise: f64,
) -> Result<(f64, Gaussian), TaskError> {
    let mut poses = Vec::new();
    let mut x = prior.mean.clone();
    let mut lin = problem.linearise(&x, &mut poses);
    let mut cost = problem.objective(metric, &x, &lin, noise);
    let mut scored = linear_gaussian(
        prior,
        factor,
        &lin.a,
        &problem.residual(&lin, &x, &prior.mean),
        noise,
    )?;
    for _ in 0..MAX_ITERATIONS {
        let step = &scored.1.mean - &x;
        let mut moved = None;
        let mut size = 1.0;
        for _ in 0..BACKTRACKS {
            let next = &x + &step * size;
            let next_lin = problem.linearise(&next, &mut poses);
            let next_cost = problem.objective(metric, &next, &next_lin, noise);
            if next_cost < cost {
                moved = Some((next, next_lin, next_cost));
                break;
            }
            size *= 0.5;
        }
        let Some((next, next_lin, next_cost)) = moved else {
            break;
        };
        let relative = (cost - next_cost) / cost.max(f64::MIN_POSITIVE);
        (x, lin, cost) = (next, next_lin, next_cost);
        let r = problem.residual(&lin, &x, &prior.mean);
        scored = linear_gaussian(prior, factor, &lin.a, &r, noise)?;
        if relative <= 1e-12 {
            break;
        }
    }
    Ok(scored)
}

/// Predicts the movement whose hand `frames` saw (module docs): D̂ over `durations` (those
/// shorter than t_K − t₁ skipped) and α given the frames at D̂, from `prior` over the latent of
/// `latent` (the model's α, its weights in the robot's units).
pub fn predict_hand(
    latent: &LatentModel<'_>,
    prior: &Gaussian,
    frames: &HandFrames<'_>,
    robot: &Robot,
    mapping: &[Option<usize>],
    noise: f64,
    durations: &[f64],
) -> Result<Prediction, TaskError> {
    if !(noise.is_finite() && noise > 0.0) {
        return Err(MathError::BadNoise(noise).into());
    }
    check_times(frames.t)?;
    if frames.positions.len() != frames.t.len() {
        return Err(MathError::WrongLength {
            what: "observed hand positions",
            expected: frames.t.len(),
            got: frames.positions.len(),
        }
        .into());
    }
    if frames
        .positions
        .iter()
        .any(|p| p.iter().any(|v| !v.is_finite()))
    {
        return Err(MathError::NonFiniteResult {
            what: "an observed hand position",
        }
        .into());
    }
    if frames.link >= robot.links.len() {
        return Err(TaskError::UnknownLink { index: frames.link });
    }
    let tried = tried_durations(frames.t, durations)?;
    let factor = prior.sampling_factor();
    let metric = PriorMetric::new(prior)?;
    let t1 = frames.t[0];
    let mut scored = Vec::with_capacity(tried.len());
    let mut posteriors = Vec::with_capacity(tried.len());
    for &d in &tried {
        let phis: Vec<Vec<f64>> = frames
            .t
            .iter()
            .map(|&t| latent.basis.eval((t - t1) / d))
            .collect();
        let rows = phis.iter().map(|p| latent.joint_rows(p)).collect();
        let problem = AtDuration {
            latent,
            robot,
            mapping,
            frames,
            phis,
            rows,
        };
        let (ll, alpha) = at_duration(&problem, prior, &factor, &metric, noise)?;
        if d == tried[0] {
            let lin = problem.linearise(&prior.mean, &mut Vec::new());
            if lin.a.iter().all(|&v| v == 0.0) {
                return Err(TaskError::NotDriven {
                    link: robot.links[frames.link].name.clone(),
                });
            }
        }
        scored.push((d, ll));
        posteriors.push(alpha);
    }
    let best = first_maximiser(&scored);
    let at = scored.iter().position(|s| s.0 == best.0).unwrap_or(0);
    Ok(Prediction {
        start: t1,
        duration: best.0,
        log_likelihood: scored,
        alpha: posteriors.swap_remove(at),
    })
}
