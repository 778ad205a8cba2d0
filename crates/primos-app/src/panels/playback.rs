//! The playback bar: play/pause, phase, duration, loop, and which joints to plot.

use eframe::egui;
use serde::{Deserialize, Serialize};

use crate::action::Action;
use crate::editor::Editor;
use crate::plots::PlotOptions;

/// The playback panel's own state: whether playback loops (persisted).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PlaybackPanel {
    pub looping: bool,
}

impl Default for PlaybackPanel {
    fn default() -> Self {
        Self { looping: true }
    }
}

impl PlaybackPanel {
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        editor: &Editor,
        playing: bool,
        plot: &mut PlotOptions,
        actions: &mut Vec<Action>,
    ) {
        ui.horizontal(|ui| {
            if ui
                .button(if playing { "Pause" } else { "Play" })
                .on_hover_text("space")
                .clicked()
            {
                actions.push(Action::TogglePlay);
            }
            let mut phase = editor.phase();
            if ui
                .add(egui::Slider::new(&mut phase, 0.0..=1.0).text("phase"))
                .changed()
            {
                actions.push(Action::SetPhase(phase));
            }
            let l = ui.label("duration");
            super::duration_ui(ui, editor.duration(), l.id, actions);
            ui.checkbox(&mut self.looping, "loop");
            ui.separator();
            ui.label("joints:");
            egui::ScrollArea::horizontal().show(ui, |ui| {
                for (name, shown) in editor.dof_names().iter().zip(plot.shown_joints.iter_mut()) {
                    ui.toggle_value(shown, name);
                }
            });
        });
    }
}
