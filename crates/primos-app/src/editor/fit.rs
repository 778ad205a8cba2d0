//! The fit the editor shows: the used demonstrations' ProMP, PCA and Pro-PriMos model, every
//! demonstration's α under it, and the inspector of the used ones.

use nalgebra::{DMatrix, DVector};

use serde::{Deserialize, Serialize};

use super::Editor;
use primos_math::inspect::Inspection;
use primos_math::{Dataset, FitParams, MathError, ProMp, ProPrimos};

/// Fit settings (persisted between runs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FitSettings {
    pub basis: usize,
    /// `None`: the default rule h(n).
    pub width: Option<f64>,
    pub ridge: f64,
    pub components: usize,
}

impl Default for FitSettings {
    fn default() -> Self {
        Self {
            basis: 20,
            width: None,
            ridge: 1e-6,
            components: 5,
        }
    }
}

/// A fit of the used demonstrations and what the editor shows of it.
pub(super) struct Fit {
    pub model: ProPrimos,
    pub explained: Vec<f64>,
    /// The full ProMP's mean and covariance factor (centred weights / √m).
    pub promp_mean: DVector<f64>,
    pub promp_factor: DMatrix<f64>,
    pub demo_alphas: Vec<DVector<f64>>,
    pub inspection: Inspection,
}

pub(super) fn fit(
    dataset: &Dataset,
    used: &[bool],
    settings: &FitSettings,
) -> Result<Fit, MathError> {
    let params = FitParams::new(settings.basis, settings.width, settings.ridge)?;
    // every demonstration's weights (they do not depend on the others), then the used ones'
    let all = ProMp::fit(dataset, &params)?;
    let keep: Vec<usize> = (0..dataset.len())
        .filter(|&i| used.get(i).copied().unwrap_or(true))
        .collect();
    let promp = all.subset(&keep).ok_or(MathError::NoDemonstrations)?;
    let fitted = Dataset::new(
        dataset.dofs().to_vec(),
        keep.iter().map(|&i| dataset.demos()[i].clone()).collect(),
    )?;
    let pm = primos_math::PrincipalMovements::fit(&promp);
    let nc = settings.components.clamp(1, promp.weight_dim());
    let model = ProPrimos::from_fits(&fitted, &promp, &pm, nc)?;
    let explained = (1..=nc)
        .map(|k| pm.explained_variance(k) - pm.explained_variance(k - 1))
        .collect();
    let demo_alphas =
        primos_math::primos::alphas_of(&all, model.components(), model.mean_weights())?;
    let promp_factor = promp.covariance_factor();
    let promp_mean = promp.mean().clone();
    let inspection = Inspection::from_fit(fitted, promp, &pm, nc)?;
    Ok(Fit {
        model,
        explained,
        promp_mean,
        promp_factor,
        demo_alphas,
        inspection,
    })
}

impl Editor {
    /// The same data fitted with other settings, keeping what the user chose: the sliders of the
    /// components that remain, the via-points, playback, visibility, mapping and samples. On
    /// failure `self` is unchanged.
    pub fn refit(&mut self, settings: FitSettings) -> Result<(), MathError> {
        self.refit_with(settings, self.used.clone())
    }

    /// [`Self::refit`] on the demonstrations marked in `used`.
    pub(super) fn refit_with(
        &mut self,
        settings: FitSettings,
        used: Vec<bool>,
    ) -> Result<(), MathError> {
        let Some(dataset) = &self.dataset else {
            return Err(MathError::NoDemonstrations);
        };
        let mut next = Self::fitted(
            dataset.clone(),
            used,
            self.dataset_name.clone(),
            self.robot.clone(),
            settings,
        )?;
        for (s, o) in next.sliders.iter_mut().zip(&self.sliders) {
            *s = *o;
        }
        next.vias = self
            .vias
            .iter()
            .filter(|v| v.values.iter().all(|(d, _)| *d < next.dofs()))
            .cloned()
            .collect();
        next.phase = self.phase;
        next.duration = self.duration;
        next.visible = self.visible.clone();
        next.demos_revision = self.demos_revision;
        next.mapping = self.mapping.clone();
        next.task.vias = self.task.vias.clone();
        next.samples.drawn = self.samples.drawn;
        next.samples.within_limits = self.samples.within_limits;
        next.context = self.context.clone();
        next.coactivation = self.coactivation.clone();
        next.prediction = self.prediction.clone();
        next.fit_context_model()?;
        next.refresh_limits();
        next.update_distribution()?;
        if let Some((c, _)) = self.principal {
            next.show_principal(Some(c));
        }
        next.select(self.selected_demo());
        *self = next;
        Ok(())
    }
}
