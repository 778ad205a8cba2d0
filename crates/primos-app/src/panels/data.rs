//! The data section: a path field for machines without a file dialog, and the demonstrations
//! (each with a visibility toggle, frames and duration).

use eframe::egui;

use crate::action::Action;
use crate::editor::Editor;

/// The data panel's own state: the typed path.
#[derive(Debug, Default)]
pub struct DataPanel {
    /// The "open" path field (native).
    pub path_input: String,
}

impl DataPanel {
    pub fn ui(&mut self, ui: &mut egui::Ui, editor: &Editor, actions: &mut Vec<Action>) {
        #[cfg(not(target_arch = "wasm32"))]
        self.open_path_ui(ui, actions);
        let Some(dataset) = editor.dataset() else {
            ui.label(format!("model: {}", editor.dataset_name()));
            ui.weak(format!(
                "fitted on {} demonstrations; load demonstrations to refit or analyse",
                editor.model().demo_count()
            ));
            return;
        };
        egui::CollapsingHeader::new(format!("Demonstrations ({})", dataset.len()))
            .id_salt("demonstrations")
            .default_open(false)
            .show(ui, |ui| {
                ui.label(editor.dataset_name());
                ui.weak("drop CSV/JSON files or a folder on the window to load others");
                egui::ScrollArea::vertical()
                    .id_salt("demo list")
                    .max_height(160.0)
                    .show(ui, |ui| {
                        for (i, d) in dataset.demos().iter().enumerate() {
                            let mut shown = editor.visible().get(i).copied().unwrap_or(false);
                            let text = format!(
                                "{} — {} frames, {:.2} s",
                                d.name(),
                                d.frames(),
                                d.duration()
                            );
                            if ui.checkbox(&mut shown, text).changed() {
                                actions.push(Action::SetVisible { demo: i, shown });
                            }
                        }
                    });
            });
    }

    /// Native: a path typed or pasted (where no file dialog is available, e.g. a bare X server).
    #[cfg(not(target_arch = "wasm32"))]
    fn open_path_ui(&mut self, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
        let (open, enter) = ui
            .horizontal(|ui| {
                let l = ui.label("open");
                // right to left: the button keeps its size, the field takes what is left
                ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                    let open = ui.button("Open").clicked();
                    let edit = ui
                        .add(
                            egui::TextEdit::singleline(&mut self.path_input)
                                .hint_text("path: CSV/JSON files or folder, a model, a URDF")
                                .desired_width(f32::INFINITY),
                        )
                        .labelled_by(l.id);
                    let enter = edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                    (open, enter)
                })
                .inner
            })
            .inner;
        let path = self.path_input.trim();
        if (open || enter) && !path.is_empty() {
            actions.push(Action::OpenPaths(vec![std::path::PathBuf::from(path)]));
        }
    }
}
