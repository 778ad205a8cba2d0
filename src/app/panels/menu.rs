//! The menu bar (File, View) and the message bar under it.

use eframe::egui;

use crate::app::action::{Action, ExportKind, FileKind};
use crate::app::logic::{EXPORT_SHORTCUT, REDO_SHORTCUT, UNDO_SHORTCUT};
use crate::app::{Tab, theme};

/// The menu bar: no state of its own.
#[derive(Debug, Default)]
pub struct MenuPanel;

/// What the menu shows as enabled.
#[derive(Debug, Clone, Copy)]
pub struct MenuFacts<'a> {
    pub can_undo: bool,
    pub can_redo: bool,
    /// The link that opens the current session, when it was opened from one.
    pub link: Option<&'a str>,
}

impl MenuPanel {
    pub fn ui(&mut self, ui: &mut egui::Ui, facts: &MenuFacts<'_>, actions: &mut Vec<Action>) {
        let MenuFacts {
            can_undo,
            can_redo,
            link,
        } = *facts;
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
                item(
                    ui,
                    "Example session (pouring, a via-point)",
                    Action::OpenExample,
                    actions,
                );
                let copy = ui
                    .add_enabled(link.is_some(), egui::Button::new("Copy link"))
                    .on_hover_text(link.unwrap_or_default())
                    .on_disabled_hover_text(
                        "the session was not opened from a link: host it next to the page and \
                         open index.html?open=FILE",
                    );
                if copy.clicked() {
                    ui.close();
                    actions.push(Action::CopyLink);
                }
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
