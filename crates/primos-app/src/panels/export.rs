//! The export section: the grid (steps, duration) and what to write.

use eframe::egui;
use serde::{Deserialize, Serialize};

use crate::action::{Action, ExportKind};
use crate::editor::{Editor, STEPS};

/// The export panel's own state: the time steps of exported trajectories (persisted).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ExportPanel {
    pub steps: usize,
}

impl Default for ExportPanel {
    fn default() -> Self {
        Self { steps: STEPS }
    }
}

impl ExportPanel {
    pub fn ui(&mut self, ui: &mut egui::Ui, editor: &Editor, actions: &mut Vec<Action>) {
        ui.heading("Export");
        ui.horizontal(|ui| {
            let l = ui.label("steps");
            ui.add(egui::DragValue::new(&mut self.steps).range(2..=100_000))
                .labelled_by(l.id);
            let l = ui.label("duration");
            super::duration_ui(ui, editor.duration(), l.id, actions);
        });
        ui.horizontal_wrapped(|ui| {
            if ui
                .button("Trajectories")
                .on_hover_text("mean, current α, samples (SPEC §9)")
                .clicked()
            {
                actions.push(Action::Export(ExportKind::Trajectories));
            }
            if ui.button("End-effector path").clicked() {
                actions.push(Action::Export(ExportKind::EndEffector));
            }
            if ui.button("Model").clicked() {
                actions.push(Action::Export(ExportKind::Model));
            }
        });
    }
}
