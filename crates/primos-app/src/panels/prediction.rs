//! *Prediction* (SPEC §13, "Partial observation"), shown while a demonstration is completed from
//! its beginning: the fraction observed, the duration found against the demonstration's own,
//! and the log-likelihood over the durations of the grid. Started from the Demonstrations tab.

use eframe::egui;
use egui_plot::{Line, Plot, PlotPoints, VLine};

use crate::action::{Action, Tab};
use crate::editor::Editor;
use crate::theme;

/// The panel (no state of its own: the prediction is the editor's).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PredictionPanel;

impl PredictionPanel {
    pub fn ui(&mut self, ui: &mut egui::Ui, editor: &Editor, actions: &mut Vec<Action>) {
        let Some(view) = editor.prediction() else {
            return;
        };
        let Some(demo) = editor.dataset().and_then(|d| d.demos().get(view.demo)) else {
            return;
        };
        ui.horizontal(|ui| {
            ui.strong("Prediction");
            ui.colored_label(theme::SELECTED, demo.name());
            if ui.button("Stop predicting").clicked() {
                actions.push(Action::StopPrediction);
            }
        });
        let mut fraction = view.fraction;
        let slider = ui.add(
            egui::Slider::new(&mut fraction, 0.0..=1.0)
                .custom_formatter(|v, _| format!("{:.0} %", 100.0 * v))
                .custom_parser(|s| {
                    s.trim()
                        .trim_end_matches('%')
                        .trim()
                        .parse::<f64>()
                        .ok()
                        .map(|v| v / 100.0)
                })
                .text("observed"),
        );
        if slider.changed() {
            actions.push(Action::Predict {
                demo: view.demo,
                fraction,
            });
        }
        let seen = view.observed_span(demo.t());
        ui.label(format!(
            "{} of {} frames seen ({seen:.2} s)",
            view.observed,
            demo.frames()
        ));
        let Some(found) = &view.found else {
            ui.weak("nothing seen yet: the band is the prior");
            return;
        };
        let truth = view.true_duration;
        ui.label(format!(
            "duration {:.2} s, its own {truth:.2} s ({:+.1} %)",
            found.duration,
            100.0 * (found.duration - truth) / truth
        ))
        .on_hover_text(
            "the first most likely duration of the grid (0.5× to 2× the model's); the band is \
             the movement given the frames seen, the faint line the rest of the demonstration",
        );
        if !editor.used().get(view.demo).copied().unwrap_or(false) {
            ui.weak("left out of the fit: predicted unseen");
        } else if ui
            .small_button("predict it unseen")
            .on_hover_text("leave it out of the fit (untick it in the Demonstrations tab)")
            .clicked()
        {
            actions.push(Action::SetUsed {
                demo: view.demo,
                used: false,
            });
        }
        let points: Vec<[f64; 2]> = found
            .log_likelihood
            .iter()
            .map(|&(d, ll)| [d, ll])
            .collect();
        Plot::new("prediction log-likelihood")
            .height(110.0)
            .x_axis_label("duration (s)")
            .y_axis_label("log-likelihood")
            .allow_drag(false)
            .allow_scroll(false)
            .show(ui, |pu| {
                pu.line(Line::new("log-likelihood", PlotPoints::from(points)).color(theme::MEAN));
                pu.vline(VLine::new("found", found.duration).color(theme::CURRENT));
                pu.vline(VLine::new("its own", truth).color(theme::SELECTED));
            });
    }
}

/// The Demonstrations tab's button for the selected demonstration `demo`: predicts it from its
/// first half and shows the joint plots.
pub fn start_ui(ui: &mut egui::Ui, editor: &Editor, demo: usize, actions: &mut Vec<Action>) {
    let on = editor.prediction().is_some_and(|p| p.demo == demo);
    if on {
        if ui.button("Stop predicting").clicked() {
            actions.push(Action::StopPrediction);
        }
    } else if ui
        .button("Predict from its beginning")
        .on_hover_text(
            "observe its first frames, find how fast it goes and complete the rest with its \
             band (the fraction seen is set in the Prediction panel)",
        )
        .clicked()
    {
        actions.push(Action::Predict {
            demo,
            fraction: 0.5,
        });
        actions.push(Action::ShowTab(Tab::Plots));
    }
}
