//! The robot's limits in the editor: every trajectory on show (the current one, the samples)
//! checked against the joints its DoFs drive at the editor's duration, a summary in words, and
//! samples drawn *within limits*.

use nalgebra::DVector;

use super::Editor;
use primos_math::MathError;
use primos_math::limits::{DofBounds, LimitReport, check, draw_within};
use primos_math::rng::Rng;
use primos_robot::limits::dof_bounds;
use primos_robot::sample::{MIN_ATTEMPTS, default_attempts, describe};

/// Samples drawn within the limits: α's, trajectories, draws made.
pub(super) type WithinDraws = (Vec<DVector<f64>>, Vec<nalgebra::DMatrix<f64>>, usize);

/// The limit reports of what is on show.
#[derive(Debug, Clone, Default)]
pub(super) struct LimitState {
    /// Per DoF, the bounds of the joint it drives.
    pub bounds: Vec<DofBounds>,
    pub current: LimitReport,
    /// One per sample.
    pub samples: Vec<LimitReport>,
}

impl Editor {
    /// The editor's time stamps at its duration (velocities scale with 1/duration).
    fn limit_times(&self) -> Vec<f64> {
        self.grid
            .phases()
            .iter()
            .map(|z| z * self.duration)
            .collect()
    }

    /// Checks the current trajectory.
    pub(super) fn check_current_limits(&mut self) {
        self.limits.current = check(&self.limits.bounds, &self.limit_times(), &self.current);
    }

    /// Checks the samples.
    pub(super) fn check_sample_limits(&mut self) {
        let times = self.limit_times();
        self.limits.samples = self
            .samples
            .trajectories
            .iter()
            .map(|q| check(&self.limits.bounds, &times, q))
            .collect();
    }

    /// The bounds again (a new robot or mapping) and every check (also a new duration).
    pub(super) fn refresh_limits(&mut self) {
        self.limits.bounds = self
            .conversion
            .bounds_to_data(dof_bounds(&self.robot, &self.mapping));
        self.check_current_limits();
        self.check_sample_limits();
    }

    /// Per DoF, the position range and velocity limit of the joint it drives.
    pub fn dof_bounds(&self) -> &[DofBounds] {
        &self.limits.bounds
    }

    /// Where the current trajectory leaves a limit.
    pub fn current_limits(&self) -> &LimitReport {
        &self.limits.current
    }

    /// Where each sample leaves a limit.
    pub fn sample_limits(&self) -> &[LimitReport] {
        &self.limits.samples
    }

    /// Whether *Sample* and *Draw* keep only movements within the limits.
    pub fn samples_within_limits(&self) -> bool {
        self.samples.within_limits
    }

    /// Sets it; samples on show are drawn again.
    pub fn set_samples_within_limits(&mut self, on: bool) -> Result<(), MathError> {
        self.samples.within_limits = on;
        match self.samples.drawn {
            Some((count, seed)) => self.draw_samples(count, seed),
            None => Ok(()),
        }
    }

    /// `count` samples of the active distribution within the limits (seeded): the same draws
    /// as without the filter, the others skipped; (α's, trajectories, draws made).
    pub(super) fn draw_within_limits(
        &self,
        count: usize,
        seed: u64,
    ) -> Result<WithinDraws, MathError> {
        let draws = draw_within(
            &self.distribution,
            &mut Rng::new(seed),
            count,
            default_attempts(count),
            &self.limits.bounds,
            &self.limit_times(),
            |a| self.synth.trajectory(&self.model.weights(a)?),
        )?;
        let (alphas, trajectories) = draws.accepted.into_iter().unzip();
        Ok((alphas, trajectories, draws.attempts))
    }

    /// Slider values whose movement stays within the limits, drawn from N(0, I) (clamped to
    /// ±3): `None` when none of [`MIN_ATTEMPTS`] draws does.
    pub(super) fn sliders_within_limits(
        &self,
        rng: &mut Rng,
    ) -> Result<Option<Vec<f64>>, MathError> {
        let times = self.limit_times();
        for _ in 0..MIN_ATTEMPTS {
            let s: Vec<f64> = (0..self.sliders.len())
                .map(|_| rng.normal().clamp(-3.0, 3.0))
                .collect();
            let alpha = &self.distribution.mean + &self.factor * DVector::from_column_slice(&s);
            let q = self.synth.trajectory(&self.model.weights(&alpha)?)?;
            if check(&self.limits.bounds, &times, &q).within() {
                return Ok(Some(s));
            }
        }
        Ok(None)
    }

    /// Per DoF, the name of the joint it drives (the DoF's own name when unmapped).
    fn joint_names(&self) -> Vec<String> {
        self.mapping
            .iter()
            .zip(&self.dofs)
            .map(|(j, dof)| {
                j.and_then(|j| self.robot.joints.get(j))
                    .map_or_else(|| dof.clone(), |j| j.name.clone())
            })
            .collect()
    }

    /// The limits in words: the samples ("3 of 20 samples leave a joint limit; max velocity
    /// 1.4× the limit of panda_joint4 at this duration"), then the current movement.
    pub fn limits_summary(&self) -> Vec<String> {
        let names = self.joint_names();
        let mut lines = Vec::new();
        let n = self.limits.samples.len();
        if let Some(attempts) = self.samples.attempts {
            let asked = self.samples.drawn.map_or(n, |(c, _)| c);
            let rate = if attempts > 0 {
                100.0 * n as f64 / attempts as f64
            } else {
                0.0
            };
            lines.push(if n < asked {
                format!(
                    "only {n} of {asked} samples stay within the limits ({attempts} draws): \
                     try a longer duration"
                )
            } else {
                format!("{n} samples within the limits ({attempts} draws, {rate:.0} % accepted)")
            });
        } else if n > 0 {
            let outside = self.limits.samples.iter().filter(|r| !r.within()).count();
            let fastest = self
                .limits
                .samples
                .iter()
                .filter_map(LimitReport::fastest)
                .max_by(|a, b| a.ratio().total_cmp(&b.ratio()));
            let mut line = if outside == 0 {
                format!("all {n} samples stay within the limits")
            } else {
                format!("{outside} of {n} samples leave a joint limit")
            };
            if let Some(e) = fastest {
                line.push_str(&format!(
                    "; max velocity {:.1}× the limit of {} at this duration",
                    e.ratio(),
                    names.get(e.dof).map_or("?", String::as_str)
                ));
            }
            lines.push(line);
        }
        lines.push(format!(
            "current movement {}",
            describe(&self.limits.current, &names)
        ));
        lines
    }
}
