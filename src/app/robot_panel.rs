//! The robot section: which DoF drives which URDF joint (SPEC §10, automatic and editable), the
//! joints nothing drives, and where `package://` meshes are looked for.

use eframe::egui;

use super::PrimosApp;

/// What the user chose in the table.
enum Choice {
    Auto,
    Set(usize, Option<usize>),
}

/// Label of the "no joint" choice.
const UNMAPPED: &str = "unmapped (stays at 0)";

impl PrimosApp {
    pub(super) fn robot_ui(&mut self, ui: &mut egui::Ui) {
        let editor = &self.editor;
        let active = editor.robot.active_joints();
        let mapped = editor.mapping.iter().filter(|m| m.is_some()).count();
        let mapping = egui::CollapsingHeader::new(format!(
            "Joint mapping ({mapped} of {} DoFs drive a joint)",
            editor.dofs()
        ))
        .id_salt("joint mapping")
        .default_open(false)
        .show(ui, |ui| {
            let editor = &self.editor;
            let mut change: Option<Choice> = None;
            let frame = editor.frame_at(editor.phase);
            egui::ScrollArea::vertical()
                .id_salt("mapping scroll")
                .max_height(220.0)
                .show(ui, |ui| {
                    egui::Grid::new("mapping grid")
                        .num_columns(3)
                        .striped(true)
                        .show(ui, |ui| {
                            ui.strong("DoF");
                            ui.strong("URDF joint");
                            ui.strong("value");
                            ui.end_row();
                            for (d, name) in editor.dof_names().iter().enumerate() {
                                let l = ui.label(name);
                                let current = editor.mapping.get(d).copied().flatten();
                                let text = current
                                    .map(|j| editor.robot.joints[j].name.as_str())
                                    .unwrap_or(UNMAPPED);
                                egui::ComboBox::from_id_salt(("map", d))
                                    .selected_text(text)
                                    .show_ui(ui, |ui| {
                                        if ui
                                            .selectable_label(current.is_none(), UNMAPPED)
                                            .clicked()
                                        {
                                            change = Some(Choice::Set(d, None));
                                        }
                                        for &j in &active {
                                            let label = &editor.robot.joints[j].name;
                                            if ui
                                                .selectable_label(current == Some(j), label)
                                                .clicked()
                                            {
                                                change = Some(Choice::Set(d, Some(j)));
                                            }
                                        }
                                    })
                                    .response
                                    .labelled_by(l.id);
                                let v = frame.get(d).copied().unwrap_or(0.0);
                                if current.is_some() {
                                    ui.label(format!("{v:.3}"));
                                } else {
                                    ui.weak(format!("{v:.3} (not shown)"));
                                }
                                ui.end_row();
                            }
                        });
                });
            let idle: Vec<&str> = active
                .iter()
                .filter(|j| !editor.mapping.contains(&Some(**j)))
                .map(|&j| editor.robot.joints[j].name.as_str())
                .collect();
            if !idle.is_empty() {
                ui.weak(format!(
                    "joints no DoF drives stay at 0: {}",
                    idle.join(", ")
                ));
            }
            if ui.button("Automatic mapping").clicked() {
                change = Some(Choice::Auto);
            }
            change
        });
        match mapping.body_returned.flatten() {
            Some(Choice::Auto) => self.editor.auto_mapping(),
            Some(Choice::Set(d, j)) => self.editor.set_mapping(d, j),
            None => {}
        }
        #[cfg(not(target_arch = "wasm32"))]
        egui::CollapsingHeader::new("Package paths")
            .id_salt("package paths")
            .default_open(false)
            .show(ui, |ui| {
                ui.weak(
                    "folders that hold ROS packages: package://NAME/… resolves to FOLDER/NAME/… \
                     (one folder per line; used by the next robot you open)",
                );
                let edit = egui::TextEdit::multiline(&mut self.prefs.package_paths)
                    .desired_rows(2)
                    .hint_text("/opt/ros/share");
                ui.add(edit);
            });
    }
}
