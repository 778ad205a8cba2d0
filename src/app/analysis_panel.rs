//! The analysis tab: the paper's Fig. 3 for the loaded data — NRMSE against parameters per
//! movement for PriMos, its leave-one-out curve, the best CPCA (k, n) and the full ProMP. The
//! job runs one step per frame ([`Analysis::step`]) so the editor never freezes, in a browser too.

use eframe::egui;
use egui_plot::{Legend, Line, Plot, PlotPoints, Points};

use super::PrimosApp;
use crate::math::FitParams;
use crate::math::analysis::{Analysis, Curve, DEFAULT_CPCA_BASES};

/// A running or finished analysis and what it was run on.
pub struct AnalysisRun {
    pub job: Analysis,
    /// Dataset name and settings it was started with (shown; a refit does not stop it).
    pub label: String,
    pub error: Option<String>,
}

impl AnalysisRun {
    /// Whether steps remain (and no step failed).
    pub fn running(&self) -> bool {
        self.error.is_none() && !self.job.is_done()
    }
}

/// Largest n_c on the curve.
const MAX_COMPONENTS: usize = 30;

/// Plot points on a log10 axis of parameters.
fn points(curve: &Curve) -> PlotPoints<'static> {
    curve
        .iter()
        .map(|&(p, e)| [(p as f64).log10(), e])
        .collect()
}

impl PrimosApp {
    /// Starts the analysis on the current demonstrations and fit settings.
    pub fn start_analysis(&mut self) {
        let Some(dataset) = self.editor.dataset.clone() else {
            self.message = Some("the analysis needs demonstrations: load some first".into());
            return;
        };
        let s = &self.prefs.settings;
        let params = match FitParams::new(s.basis, s.width, s.ridge) {
            Ok(p) => p,
            Err(e) => {
                self.message = Some(e.to_string());
                return;
            }
        };
        let label = format!(
            "{}: {} demonstrations, {} DoFs, n = {}",
            self.editor.dataset_name,
            dataset.len(),
            dataset.dof_count(),
            s.basis
        );
        self.analysis = Some(AnalysisRun {
            job: Analysis::new(dataset, params, MAX_COMPONENTS, DEFAULT_CPCA_BASES.to_vec()),
            label,
            error: None,
        });
    }

    /// One step of a running analysis (called once per frame).
    pub(super) fn advance_analysis(&mut self, ctx: &egui::Context) {
        if let Some(run) = self.analysis.as_mut()
            && run.running()
        {
            if let Err(e) = run.job.step() {
                run.error = Some(e.to_string());
            }
            ctx.request_repaint();
        }
    }

    pub(super) fn analysis_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let running = self.analysis.as_ref().is_some_and(AnalysisRun::running);
            let start = ui.add_enabled(
                !running && self.editor.dataset.is_some(),
                egui::Button::new("Run analysis"),
            );
            if start.clicked() {
                self.start_analysis();
            }
            if running && ui.button("Stop").clicked() {
                self.analysis = None;
            }
            ui.weak("NRMSE against parameters per movement (the paper's Fig. 3)");
        });
        let Some(run) = self.analysis.as_ref() else {
            ui.label(
                "Compares PriMos with PCA in joint space (CPCA, every k and n) and the \
                 leave-one-out curve on the loaded demonstrations.",
            );
            return;
        };
        ui.label(&run.label);
        let (done, total) = (run.job.done_steps(), run.job.total_steps());
        if let Some(e) = &run.error {
            ui.colored_label(egui::Color32::from_rgb(200, 60, 40), e);
        } else if !run.job.is_done() {
            ui.add(
                egui::ProgressBar::new(done as f32 / total.max(1) as f32)
                    .text(format!("{done}/{total}: {}", run.job.next_step_label())),
            );
        }
        let report = run.job.report();
        let cpca = report.cpca_front();
        Plot::new("analysis plot")
            .legend(Legend::default())
            .x_axis_label("parameters per movement (log scale)")
            .x_axis_formatter(|mark, _| format!("{:.0}", 10f64.powf(mark.value)))
            .y_axis_label("NRMSE")
            .include_y(0.0)
            .show(ui, |pu| {
                let curves = [
                    ("PriMos", &report.primos, super::ACCENT),
                    (
                        "PriMos, leave-one-out",
                        &report.loo,
                        egui::Color32::from_rgb(44, 160, 44),
                    ),
                    (
                        "CPCA (best k, n)",
                        &cpca,
                        egui::Color32::from_rgb(255, 127, 14),
                    ),
                ];
                for (name, curve, color) in curves {
                    if !curve.is_empty() {
                        pu.line(Line::new(name, points(curve)).color(color).width(2.0));
                        pu.points(Points::new(name, points(curve)).color(color).radius(2.5));
                    }
                }
                if let Some((p, e)) = report.promp {
                    pu.points(
                        Points::new("ProMP", vec![[(p as f64).log10(), e]])
                            .color(egui::Color32::DARK_GRAY)
                            .shape(egui_plot::MarkerShape::Diamond)
                            .radius(5.0),
                    );
                }
            });
    }
}
