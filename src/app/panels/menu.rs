//! The menu bar (File, View) and the message bar under it.

use eframe::egui;

use crate::app::action::{Action, ExportKind, FileKind};
use crate::app::logic::{EXPORT_SHORTCUT, REDO_SHORTCUT, UNDO_SHORTCUT};
use crate::app::{Tab, theme};

/// The menu bar: no state of its own.
#[derive(Debug, Default)]
pub struct MenuPanel;

impl MenuPanel {
    /// `(can_undo, can_redo)`: whether the Edit menu's entries are enabled.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        (can_undo, can_redo): (bool, bool),
        actions: &mut Vec<Action>,
    ) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                item(ui, "Built-in pouring set", Action::LoadBuiltinSet, actions);
                item(
                    ui,
                    "Open demonstrations…",
                    Action::PickFiles(FileKind::Demonstrations),
                    actions,
                );
                #[cfg(not(target_arch = "wasm32"))]
                item(
                    ui,
                    "Open folder of demonstrations…",
                    Action::PickFolder,
                    actions,
                );
                item(
                    ui,
                    "Open model…",
                    Action::PickFiles(FileKind::Model),
                    actions,
                );
                item(
                    ui,
                    "Open session…",
                    Action::PickFiles(FileKind::Session),
                    actions,
                );
                item(ui, "Save session…", Action::SaveSession, actions);
                ui.separator();
                item(
                    ui,
                    "Open robot (URDF and meshes)…",
                    Action::PickFiles(FileKind::Robot),
                    actions,
                );
                item(ui, "Built-in Panda", Action::LoadBuiltinRobot, actions);
                ui.separator();
                let export = egui::Button::new("Export trajectories…")
                    .shortcut_text(ui.ctx().format_shortcut(&EXPORT_SHORTCUT));
                if ui.add(export).clicked() {
                    ui.close();
                    actions.push(Action::Export(ExportKind::Trajectories));
                }
                item(
                    ui,
                    "Export end-effector path…",
                    Action::Export(ExportKind::EndEffector),
                    actions,
                );
                item(
                    ui,
                    "Export model…",
                    Action::Export(ExportKind::Model),
                    actions,
                );
                #[cfg(not(target_arch = "wasm32"))]
                item(ui, "Export recording (GIF)…", Action::RecordGif, actions);
            });
            ui.menu_button("Edit", |ui| {
                for (label, shortcut, enabled, action) in [
                    ("Undo", UNDO_SHORTCUT, can_undo, Action::Undo),
                    ("Redo", REDO_SHORTCUT, can_redo, Action::Redo),
                ] {
                    let button =
                        egui::Button::new(label).shortcut_text(ui.ctx().format_shortcut(&shortcut));
                    if ui.add_enabled(enabled, button).clicked() {
                        ui.close();
                        actions.push(action);
                    }
                }
            });
            ui.menu_button("View", |ui| {
                item(ui, "Reset 3D view", Action::FrameCamera, actions);
                item(ui, "Joint plots", Action::ShowTab(Tab::Plots), actions);
                item(
                    ui,
                    "Demonstrations",
                    Action::ShowTab(Tab::Demonstrations),
                    actions,
                );
                item(ui, "Analysis", Action::ShowTab(Tab::Analysis), actions);
            });
        });
    }
}

/// A menu entry: clicked, it closes the menu and asks for `action`.
fn item(ui: &mut egui::Ui, label: &str, action: Action, actions: &mut Vec<Action>) {
    if ui.button(label).clicked() {
        ui.close();
        actions.push(action);
    }
}
/// The message bar: what went wrong (or a notice), with a button to dismiss it.
pub fn message_ui(ui: &mut egui::Ui, message: &str, actions: &mut Vec<Action>) {
    ui.horizontal(|ui| {
        ui.colored_label(theme::ERROR, message);
        if ui.small_button("dismiss").clicked() {
            actions.push(Action::DismissMessage);
        }
    });
}
