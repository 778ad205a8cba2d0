//! The menu bar (File, View) and the message bar under it.

use eframe::egui;

use crate::action::{Action, ExportKind, FileKind};
use crate::logic::{EXPORT_SHORTCUT, REDO_SHORTCUT, UNDO_SHORTCUT};
use crate::{Tab, theme};

/// The menu bar and the message bar: the message whose details are open (a new message starts
/// with them closed).
#[derive(Debug, Default)]
pub struct MenuPanel {
    details_open: Option<String>,
}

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
/// The most height the message's details take before they scroll.
const DETAILS_HEIGHT: f32 = 160.0;

impl MenuPanel {
    /// The message bar: what went wrong (or a notice) on one line — its first; the other lines
    /// (every file, every place searched) behind *details*, in a scrolling box — and *dismiss*.
    /// However long the message, the bar takes a line (and the box when asked for).
    pub fn message_ui(&mut self, ui: &mut egui::Ui, message: &str, actions: &mut Vec<Action>) {
        let (summary, details) = message.split_once('\n').unwrap_or((message, ""));
        let details = details.trim();
        ui.horizontal(|ui| {
            // the buttons' room first, so that the summary is cut, not the buttons
            let buttons = if details.is_empty() { 70.0 } else { 170.0 };
            let width = (ui.available_width() - buttons).max(40.0);
            ui.allocate_ui_with_layout(
                egui::vec2(width, ui.spacing().interact_size.y),
                egui::Layout::left_to_right(egui::Align::Center),
                |ui| {
                    ui.add(
                        egui::Label::new(egui::RichText::new(summary).color(theme::ERROR))
                            .truncate(),
                    )
                    .on_hover_text(summary);
                },
            );
            let open = self.details_open.as_deref() == Some(message);
            if !details.is_empty() {
                let label = if open { "hide details" } else { "details" };
                if ui.small_button(label).clicked() {
                    self.details_open = (!open).then(|| message.to_string());
                }
            }
            if ui.small_button("dismiss").clicked() {
                self.details_open = None;
                actions.push(Action::DismissMessage);
            }
        });
        if self.details_open.as_deref() == Some(message) && !details.is_empty() {
            egui::ScrollArea::vertical()
                .id_salt("message details")
                .max_height(DETAILS_HEIGHT)
                .show(ui, |ui| {
                    for line in details.lines() {
                        ui.add(egui::Label::new(egui::RichText::new(line).small()).wrap());
                    }
                });
        }
    }
}
