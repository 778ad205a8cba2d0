//! The editor's side of the demonstration inspector: which demonstrations the fit uses, their α
//! and errors, the one selected (its reconstruction, its α on the sliders, its recorded joints on
//! the arm).

use nalgebra::{DMatrix, DVector};

use super::Editor;
use primos_math::MathError;
use primos_math::inspect::Inspection;

impl Editor {
    /// Which demonstrations the fit uses (dataset order; empty without demonstrations).
    pub fn used(&self) -> &[bool] {
        &self.used
    }

    /// Uses demonstration `i` in the fit or leaves it out, and refits; on failure (leaving out
    /// the last one, a fit that fails) nothing changes.
    pub fn set_used(&mut self, i: usize, use_it: bool) -> Result<(), MathError> {
        if self.used.get(i).is_none_or(|&u| u == use_it) {
            return Ok(());
        }
        let mut used = self.used.clone();
        used[i] = use_it;
        self.refit_with(self.settings.clone(), used)
    }

    /// The demonstrations the fit uses (all of them unless some were left out).
    pub fn fitted_dataset(&self) -> Option<&primos_math::Dataset> {
        self.inspection.as_ref().map(Inspection::dataset)
    }

    /// α of every demonstration under the model (used or not), n_c entries each.
    pub fn demo_alphas(&self) -> &[DVector<f64>] {
        &self.demo_alphas
    }

    /// Per-demonstration errors of the used demonstrations (`None` for a model alone).
    pub fn inspection(&self) -> Option<&Inspection> {
        self.inspection.as_ref()
    }

    /// The row of the inspection that belongs to demonstration `i` (`None` if it is not used).
    pub fn inspection_row(&self, i: usize) -> Option<&primos_math::inspect::DemoRow> {
        if !self.used.get(i).copied().unwrap_or(false) {
            return None;
        }
        let row = self.used[..i].iter().filter(|&&u| u).count();
        self.inspection.as_ref()?.rows().get(row)
    }

    /// Whether held-out errors remain to be computed (and none has failed).
    pub fn inspection_pending(&self) -> bool {
        self.inspection_error.is_none() && self.inspection.as_ref().is_some_and(|j| !j.is_done())
    }

    /// Why the held-out errors stopped, if one failed.
    pub fn inspection_error(&self) -> Option<&str> {
        self.inspection_error.as_deref()
    }

    /// Computes the next held-out error of the inspection (nothing once all are known). A
    /// failure stops the inspection where it is (the training errors stay) and is returned once.
    pub fn step_inspection(&mut self) -> Result<(), MathError> {
        if !self.inspection_pending() {
            return Ok(());
        }
        let Some(job) = self.inspection.as_mut() else {
            return Ok(());
        };
        job.step().inspect_err(|e| {
            self.inspection_error = Some(format!("held-out errors stopped: {e}"));
        })
    }

    /// The selected demonstration.
    pub fn selected_demo(&self) -> Option<usize> {
        self.selected.as_ref().map(|(i, _)| *i)
    }

    /// The selected demonstration's reconstruction Ψ(ω̄ + Ωα_i) on the editor's grid.
    pub fn selected_reconstruction(&self) -> Option<&DMatrix<f64>> {
        self.selected.as_ref().map(|(_, r)| r)
    }

    /// Selects demonstration `i` (`None`, or an index out of range: nothing selected).
    pub fn select(&mut self, i: Option<usize>) {
        self.selected = i.and_then(|i| {
            let alpha = self.demo_alphas.get(i)?;
            let w = self.model.weights(alpha).ok()?;
            let mut rec = DMatrix::zeros(0, 0);
            self.synth.trajectory_into(w.as_slice(), &mut rec).ok()?;
            Some((i, rec))
        });
        if self.replay.is_some() && self.replay != i {
            self.replay = None;
        }
    }

    /// Moves the sliders so that the current α is demonstration `i`'s: s = L⁺(α_i − μ). Returns
    /// how far the reachable α stays from it (0 up to round-off without via-points; via-points
    /// can keep the sliders from reaching it).
    pub fn sliders_to_demo(&mut self, i: usize) -> Result<f64, MathError> {
        let Some(target) = self.demo_alphas.get(i).cloned() else {
            return Ok(0.0);
        };
        let pinv = self
            .factor
            .clone()
            .pseudo_inverse(1e-12 * self.factor.abs().max().max(f64::MIN_POSITIVE))
            .map_err(|_| MathError::Singular {
                what: "the sliders' factor",
            })?;
        let s = pinv * (&target - &self.distribution.mean);
        if s.iter().any(|v| !v.is_finite()) {
            return Err(MathError::NonFiniteResult {
                what: "the sliders of the demonstration's α",
            });
        }
        self.sliders = s.iter().copied().collect();
        self.update_trajectory()?;
        Ok((self.alpha() - target).norm())
    }

    /// Plays demonstration `i`'s recorded joints on the arm, over its own duration, from the
    /// start; any change to the sliders' trajectory ends it.
    pub fn replay(&mut self, i: usize) {
        let Some(demo) = self.dataset.as_ref().and_then(|d| d.demos().get(i)) else {
            return;
        };
        self.set_duration(demo.duration());
        self.replay = Some(i);
        self.phase = 0.0;
    }

    /// The demonstration the arm plays, if any.
    pub fn replaying(&self) -> Option<usize> {
        self.replay
    }

    /// Ends a replay: the arm follows the sliders' trajectory again.
    pub(super) fn end_replay(&mut self) {
        self.replay = None;
    }

    /// The joints of the replayed demonstration at the playback phase (linear interpolation in
    /// its own time), `None` without a replay.
    pub(super) fn replay_pose(&self) -> Option<Vec<f64>> {
        let demo = self.dataset.as_ref()?.demos().get(self.replay?)?;
        let t = demo.t();
        let at = t[0] + self.phase * (t[t.len() - 1] - t[0]);
        let k = t.partition_point(|&x| x <= at).clamp(1, t.len() - 1);
        let (t0, t1) = (t[k - 1], t[k]);
        let f = ((at - t0) / (t1 - t0)).clamp(0.0, 1.0);
        let q = demo.q();
        let frame: Vec<f64> = (0..q.ncols())
            .map(|d| q[(k - 1, d)] * (1.0 - f) + q[(k, d)] * f)
            .collect();
        Some(self.pose(&frame))
    }
}
