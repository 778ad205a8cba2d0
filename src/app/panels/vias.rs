//! The via-point list: each via's DoF, value, phase and σ, with *delete*.

use eframe::egui;

use crate::app::action::Action;
use crate::app::editor::Editor;

/// The via-point list: no state of its own.
#[derive(Debug, Default)]
pub struct ViasPanel;

impl ViasPanel {
    pub fn ui(&mut self, ui: &mut egui::Ui, editor: &Editor, actions: &mut Vec<Action>) {
        ui.heading("Via-points");
        if editor.vias().is_empty() {
            ui.weak("click a joint's plot to add one");
        }
        for (i, v) in editor.vias().iter().enumerate() {
            ui.horizontal(|ui| {
                let (dof, value) = v.values.first().copied().unwrap_or((0, 0.0));
                let name = editor
                    .dof_names()
                    .get(dof)
                    .map(String::as_str)
                    .unwrap_or("?");
                ui.label(format!(
                    "{name} = {value:.3} at z = {:.2} (σ = {:.1e})",
                    v.phase,
                    v.variance.sqrt()
                ));
                if ui.small_button("delete").clicked() {
                    actions.push(Action::RemoveVia(i));
                }
            });
        }
    }
}
