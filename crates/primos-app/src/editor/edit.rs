//! The editor's changes: sliders, samples, via-points, the principal movement shown (the robot
//! side is `robot.rs`). Each method updates everything that depends on what it changes.

use nalgebra::{DMatrix, DVector};

use super::{Band, Editor, Samples};
use primos_math::conditioning::ViaPoint;
use primos_math::rng::Rng;
use primos_math::{Gaussian, MathError};

impl Editor {
    /// Recomputes the distribution (joint and task-space via-points), its band, the samples
    /// and the current trajectory.
    pub(super) fn update_distribution(&mut self) -> Result<(), MathError> {
        let dist = self.lenient_condition()?;
        let dist = self.predicted(dist)?;
        self.refresh_distribution(dist)
    }

    /// Makes `dist` the active distribution: its factor, band, samples, current trajectory.
    pub(super) fn refresh_distribution(&mut self, dist: Gaussian) -> Result<(), MathError> {
        self.distribution = dist;
        self.factor = self.distribution.sampling_factor();
        self.band = self.model.band(&self.distribution, &self.synth)?;
        self.refresh_coactivation()?;
        if let Some((count, seed)) = self.samples.drawn {
            self.draw_samples(count, seed)?;
        }
        self.update_trajectory()
    }

    /// α of the current sliders: μ + L·s.
    pub fn alpha(&self) -> DVector<f64> {
        let s = DVector::from_column_slice(&self.sliders);
        &self.distribution.mean + &self.factor * s
    }

    /// Only Ψ(ω̄ + Ωα): what a slider move costs.
    pub(super) fn update_trajectory(&mut self) -> Result<(), MathError> {
        self.end_replay();
        let w = self.model.weights(&self.alpha())?;
        self.synth
            .trajectory_into(w.as_slice(), &mut self.current)?;
        if let Some(mean) = self.coactivated_mean() {
            self.current = mean.clone();
        }
        self.ee_current = self.end_effector_path(&self.current);
        self.check_current_limits();
        Ok(())
    }

    /// Moves one slider (standardized units); other indices are ignored.
    pub fn set_slider(&mut self, component: usize, value: f64) -> Result<(), MathError> {
        match self.sliders.get_mut(component) {
            Some(s) if value.is_finite() => *s = value,
            _ => return Ok(()),
        }
        self.update_trajectory()
    }

    /// All sliders to 0: the mean of the active distribution.
    pub fn reset_sliders(&mut self) -> Result<(), MathError> {
        self.sliders.iter_mut().for_each(|s| *s = 0.0);
        self.update_trajectory()
    }

    /// Draws the sliders from N(0, I), i.e. α from the active distribution — within the limits
    /// when [`Self::samples_within_limits`]; `false` (sliders unchanged) when no draw was.
    pub fn sample_sliders(&mut self, rng: &mut Rng) -> Result<bool, MathError> {
        let drawn = if self.samples.within_limits {
            self.sliders_within_limits(rng)?
        } else {
            Some(
                (0..self.sliders.len())
                    .map(|_| rng.normal().clamp(-3.0, 3.0))
                    .collect(),
            )
        };
        let Some(s) = drawn else {
            return Ok(false);
        };
        self.sliders = s;
        self.update_trajectory()?;
        Ok(true)
    }

    /// `count` samples of the active distribution (seeded), within the limits when
    /// [`Self::samples_within_limits`].
    pub fn draw_samples(&mut self, count: usize, seed: u64) -> Result<(), MathError> {
        let within_limits = self.samples.within_limits;
        let (alphas, trajectories, attempts) = if within_limits {
            let (a, t, attempts) = self.draw_within_limits(count, seed)?;
            (a, t, Some(attempts))
        } else {
            let alphas = self
                .model
                .sample(&self.distribution, &mut Rng::new(seed), count);
            let trajectories = alphas
                .iter()
                .map(|a| self.synth.trajectory(&self.model.weights(a)?))
                .collect::<Result<Vec<_>, _>>()?;
            (alphas, trajectories, None)
        };
        let paths = trajectories
            .iter()
            .map(|s| self.end_effector_path(s))
            .collect();
        self.samples = Samples {
            drawn: (count > 0).then_some((count, seed)),
            alphas,
            trajectories,
            paths,
            revision: super::fresh_revision(),
            within_limits,
            attempts: attempts.filter(|_| count > 0),
        };
        self.check_sample_limits();
        Ok(())
    }

    /// Removes the samples.
    pub fn clear_samples(&mut self) {
        self.samples = Samples {
            revision: super::fresh_revision(),
            within_limits: self.samples.within_limits,
            ..Samples::default()
        };
        self.check_sample_limits();
    }

    pub(super) fn refresh_paths(&mut self) {
        self.ee_current = self.end_effector_path(&self.current);
        self.samples.paths = self
            .samples
            .trajectories
            .iter()
            .map(|s| self.end_effector_path(s))
            .collect();
    }

    /// Draws principal movement c in the plots as Ψ(ω̄ + Ω_c) and Ψ(ω̄ − Ω_c), or none.
    pub fn show_principal(&mut self, component: Option<usize>) {
        let Some(c) = component.filter(|&c| c < self.model.component_count()) else {
            self.principal = None;
            return;
        };
        if self.principal.as_ref().is_some_and(|(k, _)| *k == c) {
            return;
        }
        let omega = self.model.components().column(c);
        let mean = self.model.mean_weights();
        let plus = self.synth.trajectory(&(mean + omega));
        let minus = self.synth.trajectory(&(mean - omega));
        self.principal = plus.ok().zip(minus.ok()).map(|band| (c, band));
    }

    /// The link poses the 3D view draws: the robot at the playback phase, and when a principal
    /// movement is shown, Ψ(ω̄ ± Ω_c) at the same phase as ghosts beside it (SPEC §12).
    pub fn figure_poses(&self) -> Vec<nalgebra::Isometry3<f64>> {
        self.figures_with(self.robot_pose(), self.phase)
    }

    /// [`Self::figure_poses`] of the trajectory on show at `phase` (what a recording draws).
    pub fn figures_at(&self, phase: f64) -> Vec<nalgebra::Isometry3<f64>> {
        self.figures_with(self.pose(&self.frame_at(phase)), phase)
    }

    fn figures_with(&self, pose: Vec<f64>, phase: f64) -> Vec<nalgebra::Isometry3<f64>> {
        let Some((_, (plus, minus))) = &self.principal else {
            return self.robot.forward(&pose);
        };
        let at = |m: &DMatrix<f64>| self.pose(&row_at(m, phase));
        let spacing = primos_robot::figures::spacing(&self.robot, &self.robot.forward(&pose));
        primos_robot::figures::beside(&self.robot, &pose, [&at(plus), &at(minus)], spacing)
    }

    /// The component whose principal movement is shown.
    pub fn shown_principal(&self) -> Option<usize> {
        self.principal.as_ref().map(|(c, _)| *c)
    }

    /// The curves of component c, when it is the one shown.
    pub fn principal(&self, c: usize) -> Option<&Band> {
        self.principal
            .as_ref()
            .filter(|(k, _)| *k == c)
            .map(|(_, band)| band)
    }

    /// Adds a via-point and conditions on it; on failure nothing changes.
    pub fn add_via(&mut self, via: ViaPoint) -> Result<(), MathError> {
        self.vias.push(via);
        if let Err(e) = self.update_distribution() {
            self.vias.pop();
            self.update_distribution()?;
            return Err(e);
        }
        Ok(())
    }

    /// Changes a via-point (dragging it) and conditions again; on failure nothing changes.
    pub fn move_via(&mut self, index: usize, phase: f64, value: f64) -> Result<(), MathError> {
        let Some(v) = self.vias.get_mut(index) else {
            return Ok(());
        };
        let old = v.clone();
        v.phase = phase.clamp(0.0, 1.0);
        if let Some(first) = v.values.first_mut() {
            first.1 = value;
        }
        if let Err(e) = self.update_distribution() {
            self.vias[index] = old;
            self.update_distribution()?;
            return Err(e);
        }
        Ok(())
    }

    /// Removes a via-point.
    pub fn remove_via(&mut self, index: usize) -> Result<(), MathError> {
        if index < self.vias.len() {
            self.vias.remove(index);
        }
        self.update_distribution()
    }

    /// Current trajectory values at a phase (linear interpolation on the grid).
    pub fn frame_at(&self, phase: f64) -> Vec<f64> {
        if self.current.nrows() == 0 {
            return vec![0.0; self.dofs()];
        }
        row_at(&self.current, phase)
    }
}

/// A trajectory's row at `phase` in [0, 1], linear between grid steps (at least one row).
fn row_at(m: &DMatrix<f64>, phase: f64) -> Vec<f64> {
    let t = m.nrows();
    let x = phase.clamp(0.0, 1.0) * (t - 1) as f64;
    let k = (x.floor() as usize).min(t - 1);
    let k1 = (k + 1).min(t - 1);
    let f = x - k as f64;
    (0..m.ncols())
        .map(|d| m[(k, d)] * (1.0 - f) + m[(k1, d)] * f)
        .collect()
}
