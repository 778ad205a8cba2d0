//! The analysis tab: the paper's Fig. 3 for the loaded data — NRMSE against parameters per
//! movement for PriMos, its leave-one-out curve, the best CPCA (k, n) and the full ProMP. The
//! job (`jobs::analysis`) runs one step per frame, from the frame's logic, so the editor never
//! freezes, in a browser too; this panel only shows it.

use eframe::egui;
use egui_plot::{Legend, Line, Plot, PlotPoints, Points};

use crate::action::Action;
use crate::editor::Editor;
use crate::jobs::analysis::AnalysisRun;
use crate::theme;
use primos_math::analysis::Curve;

/// Plot points on a log10 axis of parameters.
fn points(curve: &Curve) -> PlotPoints<'static> {
    curve
        .iter()
        .map(|&(p, e)| [(p as f64).log10(), e])
        .collect()
}

/// The analysis tab: no state of its own.
#[derive(Debug, Default)]
pub struct AnalysisPanel;

impl AnalysisPanel {
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        editor: &Editor,
        run: Option<&AnalysisRun>,
        actions: &mut Vec<Action>,
    ) {
        ui.horizontal(|ui| {
            let running = run.is_some_and(AnalysisRun::running);
            let start = ui.add_enabled(
                !running && editor.dataset().is_some(),
                egui::Button::new("Run analysis"),
            );
            if start.clicked() {
                actions.push(Action::StartAnalysis);
            }
            if running && ui.button("Stop").clicked() {
                actions.push(Action::StopAnalysis);
            }
            ui.weak("NRMSE against parameters per movement (the paper's Fig. 3)");
        });
        let Some(run) = run else {
            ui.label(
                "Compares PriMos with PCA in joint space (CPCA, every k and n) and the \
                 leave-one-out curve on the loaded demonstrations.",
            );
            return;
        };
        ui.label(&run.label);
        let (done, total) = (run.job.done_steps(), run.job.total_steps());
        if let Some(e) = &run.error {
            ui.colored_label(theme::ERROR, e);
        } else if !run.job.is_done() {
            ui.add(
                egui::ProgressBar::new(done as f32 / total.max(1) as f32)
                    .text(format!("{done}/{total}: {}", run.job.next_step_label())),
            );
        }
        curves_ui(ui, run);
    }
}

/// The tab-bar hint of a running analysis: a spinner and its progress.
pub fn progress_ui(ui: &mut egui::Ui, run: Option<&AnalysisRun>) {
    if let Some(run) = run
        && run.running()
    {
        ui.spinner();
        ui.weak(format!(
            "analysis {}/{}",
            run.job.done_steps(),
            run.job.total_steps()
        ));
    }
}

fn curves_ui(ui: &mut egui::Ui, run: &AnalysisRun) {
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
                ("PriMos", &report.primos, theme::CURRENT),
                ("PriMos, leave-one-out", &report.loo, theme::LEAVE_ONE_OUT),
                ("CPCA (best k, n)", &cpca, theme::CPCA),
            ];
            for (name, curve, color) in curves {
                if !curve.is_empty() {
                    pu.line(
                        Line::new(name, points(curve))
                            .color(color)
                            .width(primos_theme::CURVE_WIDTH),
                    );
                    pu.points(Points::new(name, points(curve)).color(color).radius(2.5));
                }
            }
            if let Some((p, e)) = report.promp {
                pu.points(
                    Points::new("ProMP", vec![[(p as f64).log10(), e]])
                        .color(theme::MEAN)
                        .shape(egui_plot::MarkerShape::Diamond)
                        .radius(5.0),
                );
            }
        });
}
