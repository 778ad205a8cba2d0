//! The fit section: basis n, width h, ridge λ and components n_c (the fit follows live), and the
//! explained variance per component and cumulative.

use eframe::egui;
use egui_plot::{Line, Plot, PlotPoints};

use crate::action::Action;
use crate::editor::Editor;
use crate::theme;
use primos_math::params::default_width;

/// Most components offered (the sliders must fit the panel).
const MAX_COMPONENTS: usize = 40;

/// The fit panel: its widgets edit a copy of the editor's settings.
#[derive(Debug, Default)]
pub struct FitPanel;

impl FitPanel {
    pub fn ui(&mut self, ui: &mut egui::Ui, editor: &Editor, actions: &mut Vec<Action>) {
        ui.heading("Fit");
        let mut s = editor.settings().clone();
        if editor.dataset().is_none() {
            ui.weak(format!(
                "from the model file: n = {}, h = {:.5}, λ = {:.1e}, n_c = {}",
                s.basis,
                s.width.unwrap_or_default(),
                s.ridge,
                s.components
            ));
            explained_ui(ui, editor.explained());
            return;
        }
        let max_components = (s.basis * editor.dofs()).min(MAX_COMPONENTS);
        let mut changed = false;
        egui::Grid::new("fit settings")
            .num_columns(2)
            .show(ui, |ui| {
                let l = ui.label("basis functions n");
                changed |= ui
                    .add(egui::DragValue::new(&mut s.basis).range(2..=80))
                    .labelled_by(l.id)
                    .changed();
                ui.end_row();
                let width_label = ui.label("width h");
                let mut custom = s.width.is_some();
                ui.horizontal(|ui| {
                    if ui.checkbox(&mut custom, "custom").changed() {
                        s.width = custom.then(|| default_width(s.basis));
                        changed = true;
                    }
                    if let Some(w) = s.width.as_mut() {
                        changed |= ui
                            .add(egui::DragValue::new(w).speed(0.0005).range(1e-5..=1.0))
                            .labelled_by(width_label.id)
                            .changed();
                    } else {
                        ui.weak(format!("{:.5} (1/(n√(2n)))", default_width(s.basis)));
                    }
                });
                ui.end_row();
                ui.label("ridge λ");
                let mut exp = s.ridge.max(1e-12).log10();
                let ridge = egui::Slider::new(&mut exp, -12.0..=0.0)
                    .text("log10 λ")
                    .step_by(0.5);
                if ui.add(ridge).changed() {
                    s.ridge = 10f64.powf(exp);
                    changed = true;
                }
                ui.end_row();
                let l = ui.label("components n_c");
                changed |= ui
                    .add(egui::DragValue::new(&mut s.components).range(1..=max_components.max(1)))
                    .labelled_by(l.id)
                    .changed();
                ui.end_row();
            });
        if changed {
            actions.push(Action::ApplySettings(s));
        }
        explained_ui(ui, editor.explained());
    }
}

/// Explained variance per component (bars) and cumulative (line).
fn explained_ui(ui: &mut egui::Ui, explained: &[f64]) {
    let total: f64 = explained.iter().sum();
    ui.label(format!(
        "explained variance: {:.1}% with {} components",
        100.0 * total,
        explained.len()
    ));
    let bars: Vec<egui_plot::Bar> = explained
        .iter()
        .enumerate()
        .map(|(i, &e)| egui_plot::Bar::new(i as f64 + 1.0, 100.0 * e).width(0.7))
        .collect();
    let cumulative: PlotPoints = explained
        .iter()
        .scan(0.0, |sum, &e| {
            *sum += e;
            Some(*sum)
        })
        .enumerate()
        .map(|(i, c)| [i as f64 + 1.0, 100.0 * c])
        .collect();
    Plot::new("explained variance")
        .height(90.0)
        .allow_drag(false)
        .allow_zoom(false)
        .allow_scroll(false)
        .show_axes([false, true])
        .include_y(0.0)
        .include_y(100.0)
        .show(ui, |pu| {
            pu.bar_chart(egui_plot::BarChart::new("per component %", bars).color(theme::CURRENT));
            pu.line(Line::new("cumulative %", cumulative).color(theme::MEAN));
        });
}
