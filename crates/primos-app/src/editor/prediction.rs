//! A demonstration completed from its beginning in the editor (SPEC §13, "Partial observation"):
//! the first ⌈F·T⌉ frames of the selected demonstration observed, the duration D̂ found over the
//! default grid of the model's duration by the marginal likelihood, and α given those frames.
//! While on, the conditioned distribution is the one on show (the band, the bold line from the
//! sliders at 0, the samples, the arm), over D̂; the prior is what the via-points and the context
//! make it. Untick the demonstration in the table to predict it unseen (the fit leaves it out).

use nalgebra::DMatrix;

use super::Editor;
use primos_math::prediction::{
    DEFAULT_NOISE, Observation, Prediction, default_grid, observed_frames, predict,
};
use primos_math::{Gaussian, MathError};

/// The demonstration being predicted, how much of it is seen, and what was found.
#[derive(Debug, Clone)]
pub struct PredictionView {
    pub demo: usize,
    /// F, in [0, 1].
    pub fraction: f64,
    /// ⌈F·T⌉: the frames observed (0: nothing seen, the prior on show).
    pub observed: usize,
    /// D̂, the log-likelihood over the grid and α given the frames (`None` with no frame seen).
    pub found: Option<Prediction>,
    /// The demonstration's own duration.
    pub true_duration: f64,
    /// The hand's path over the observed frames (world; empty without a mapped robot).
    pub observed_path: Vec<[f32; 3]>,
    /// The duration on show before the prediction, given back when it stops.
    duration_before: f64,
}

impl PredictionView {
    /// t_K − t₁: how long the observed part lasts (0 with one frame or none).
    pub fn observed_span(&self, t: &[f64]) -> f64 {
        match self.observed {
            0 => 0.0,
            k => t[k - 1] - t[0],
        }
    }
}

impl Editor {
    /// The prediction on show, if any.
    pub fn prediction(&self) -> Option<&PredictionView> {
        self.prediction.as_ref()
    }

    /// Predicts demonstration `demo` from its first ⌈F·T⌉ frames (F = `fraction`, in [0, 1]),
    /// or moves the prediction on show to it; the sliders go to 0, so the bold line is the
    /// prediction's mean. On failure (a demonstration longer than every duration of the grid)
    /// nothing changes.
    pub fn predict_demo(&mut self, demo: usize, fraction: f64) -> Result<(), MathError> {
        if !(0.0..=1.0).contains(&fraction) {
            return Err(MathError::BadFraction(fraction));
        }
        let Some(d) = self.dataset.as_ref().and_then(|ds| ds.demos().get(demo)) else {
            return Err(MathError::NoDemonstrations);
        };
        let true_duration = d.duration();
        let before = self.prediction.take();
        let zeros = vec![0.0; self.sliders.len()];
        let sliders = std::mem::replace(&mut self.sliders, zeros);
        self.prediction = Some(PredictionView {
            demo,
            fraction,
            observed: 0,
            found: None,
            true_duration,
            observed_path: Vec::new(),
            duration_before: before.as_ref().map_or(self.duration, |p| p.duration_before),
        });
        if let Err(e) = self.update_distribution() {
            self.prediction = before;
            self.sliders = sliders;
            self.update_distribution()?;
            return Err(e);
        }
        Ok(())
    }

    /// Ends the prediction: the prior on show again, at the duration it had before.
    pub fn stop_prediction(&mut self) -> Result<(), MathError> {
        let Some(view) = self.prediction.take() else {
            return Ok(());
        };
        self.duration = view.duration_before;
        self.update_distribution()
    }

    /// `prior` given the observed frames of the demonstration being predicted (`prior` itself
    /// when none is, or no frame is seen); sets the duration on show to D̂.
    pub(super) fn predicted(&mut self, prior: Gaussian) -> Result<Gaussian, MathError> {
        let Some(view) = &self.prediction else {
            return Ok(prior);
        };
        let Some(demo) = self.dataset.as_ref().and_then(|d| d.demos().get(view.demo)) else {
            self.prediction = None;
            return Ok(prior);
        };
        let seen = observed_frames(view.fraction, demo.frames());
        let (found, path) = match seen {
            0 => (None, Vec::new()),
            _ => {
                let y: DMatrix<f64> = demo.q().rows(0, seen).into_owned();
                let dofs: Vec<usize> = (0..self.dofs.len()).collect();
                let obs = Observation {
                    t: &demo.t()[..seen],
                    y: &y,
                    dofs: &dofs,
                };
                let grid = default_grid(self.model.duration())?;
                let p = predict(&self.model, &prior, &obs, DEFAULT_NOISE, &grid)?;
                (Some(p), self.end_effector_path(&y))
            }
        };
        let Some(view) = self.prediction.as_mut() else {
            return Ok(prior);
        };
        view.observed = seen;
        view.observed_path = path;
        let (duration, dist) = match &found {
            Some(p) => (p.duration, p.alpha.clone()),
            None => (view.duration_before, prior),
        };
        view.found = found;
        self.duration =
            duration.clamp(*super::DURATION_RANGE.start(), *super::DURATION_RANGE.end());
        Ok(dist)
    }
}
