//! The principal movements α: a slider per component (standardized within the active
//! distribution) with *sweep* and *show*, *Reset to mean*, *Sample*, the samples drawn, and what
//! the plots show of the distribution.

use eframe::egui;
use serde::{Deserialize, Serialize};

use crate::action::Action;
use crate::editor::Editor;
use crate::plots::PlotOptions;
use crate::plots::spread::SPREAD_ABOVE;

/// Slider range: ±3 standard deviations covers the data.
pub const SLIDER_RANGE: std::ops::RangeInclusive<f64> = -3.0..=3.0;

/// The α panel's own state: how many samples *Draw* draws (persisted).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct AlphaPanel {
    pub sample_count: usize,
}

impl Default for AlphaPanel {
    fn default() -> Self {
        Self { sample_count: 10 }
    }
}

impl AlphaPanel {
    /// `sweeping`: the component animating by itself; `plot`: what the plots draw.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        editor: &Editor,
        sweeping: Option<usize>,
        plot: &mut PlotOptions,
        actions: &mut Vec<Action>,
    ) {
        ui.heading("Principal movements α");
        ui.weak(if editor.vias().is_empty() {
            "standardized: 0 is the mean, ±3 covers the data"
        } else {
            "within the distribution conditioned on the via-points"
        });
        for (component, &value) in editor.sliders().iter().enumerate() {
            ui.horizontal(|ui| {
                let mut v = value;
                let slider =
                    egui::Slider::new(&mut v, SLIDER_RANGE).text(format!("α{}", component + 1));
                if ui.add(slider).changed() {
                    actions.push(Action::SetSlider {
                        component,
                        value: v,
                    });
                }
                if ui
                    .selectable_label(sweeping == Some(component), "sweep")
                    .on_hover_text("animate this component from −3 to 3")
                    .clicked()
                {
                    actions.push(Action::ToggleSweep(component));
                }
                let shown = editor.shown_principal() == Some(component);
                if ui
                    .selectable_label(shown, "show")
                    .on_hover_text("draw the mean ± Ω_i in the plots")
                    .clicked()
                {
                    actions.push(Action::ShowPrincipal((!shown).then_some(component)));
                }
            });
        }
        ui.horizontal(|ui| {
            if ui.button("Reset to mean").on_hover_text("R").clicked() {
                actions.push(Action::ResetSliders);
            }
            if ui
                .button("Sample")
                .on_hover_text("draw α from N(μ_α, Σ_α)")
                .clicked()
            {
                actions.push(Action::SampleSliders);
            }
        });
        ui.horizontal(|ui| {
            let l = ui.label("samples");
            ui.add(egui::DragValue::new(&mut self.sample_count).range(0..=200))
                .labelled_by(l.id);
            if ui.button("Draw").clicked() {
                actions.push(Action::DrawSamples {
                    count: self.sample_count,
                    seed: None,
                });
            }
            if ui.button("Clear").clicked() {
                actions.push(Action::ClearSamples);
            }
            let mut within = editor.samples_within_limits();
            if ui
                .checkbox(&mut within, "within limits")
                .on_hover_text(
                    "Sample and Draw keep only movements inside every joint range and velocity \
                     limit of the robot, at this duration",
                )
                .changed()
            {
                actions.push(Action::SetWithinLimits(within));
            }
        });
        ui.horizontal(|ui| {
            ui.checkbox(&mut plot.show_band, "±2σ band");
            if editor.promp_band().is_some() {
                ui.checkbox(&mut plot.show_promp_band, "ProMP ±2σ");
            }
            ui.checkbox(&mut plot.show_demos, "demonstrations");
            if editor.dataset().is_some_and(|d| d.len() > SPREAD_ABOVE) {
                ui.checkbox(&mut plot.spread, "as spread")
                    .on_hover_text(format!(
                        "above {SPREAD_ABOVE} demonstrations, draw their 5–95 % and 25–75 % \
                     envelopes and median instead of every curve"
                    ));
            }
        });
    }
}
