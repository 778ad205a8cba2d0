//! The via-point list: each joint via's DoF, value, phase and σ, each end-effector via's target
//! (x, y, z to type exact values) and how close the conditioned mean comes, with *delete*; then
//! the robot's limits in words.

use eframe::egui;

use crate::action::Action;
use crate::editor::Editor;
use crate::theme;

/// The via-point list: no state of its own.
#[derive(Debug, Default)]
pub struct ViasPanel;

impl ViasPanel {
    pub fn ui(&mut self, ui: &mut egui::Ui, editor: &Editor, actions: &mut Vec<Action>) {
        ui.heading("Via-points");
        if editor.vias().is_empty() && editor.task_vias().is_empty() {
            ui.weak("click a joint's plot to add one, or drag the end effector in the 3D view");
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
        Self::task_ui(ui, editor, actions);
        Self::limits_ui(ui, editor);
    }

    /// The end-effector via-points.
    fn task_ui(ui: &mut egui::Ui, editor: &Editor, actions: &mut Vec<Action>) {
        for (i, v) in editor.task_vias().iter().enumerate() {
            let link = editor
                .robot()
                .links
                .get(v.link)
                .map_or("?", |l| l.name.as_str());
            ui.horizontal(|ui| {
                let mut chosen = v.link;
                let l = ui.label("link");
                egui::ComboBox::from_id_salt(("task via link", i))
                    .selected_text(link)
                    .show_ui(ui, |ui| {
                        // a skeleton's frames between the joints of a bone are not links to hold
                        for (k, l) in editor.robot().links.iter().enumerate() {
                            if !l.frame_only {
                                ui.selectable_value(&mut chosen, k, &l.name);
                            }
                        }
                    })
                    .response
                    .labelled_by(l.id);
                if chosen != v.link {
                    actions.push(Action::SetTaskLink {
                        index: i,
                        link: chosen,
                    });
                }
                ui.label(format!("at z = {:.2}", v.phase));
                if ui.small_button("delete").clicked() {
                    actions.push(Action::RemoveTaskVia(i));
                }
            });
            ui.horizontal(|ui| {
                let mut target: [f64; 3] = v.target.into();
                let mut changed = false;
                for (axis, value) in ["x", "y", "z"].iter().zip(target.iter_mut()) {
                    let l = ui.label(*axis);
                    changed |= ui
                        .add(
                            egui::DragValue::new(value)
                                .speed(0.001)
                                .fixed_decimals(3)
                                .suffix(" m"),
                        )
                        .labelled_by(l.id)
                        .changed();
                }
                if changed {
                    actions.push(Action::SetTaskTarget { index: i, target });
                }
            });
            if let Some(o) = editor.task_outcomes().get(i) {
                let text = format!("reached within {:.1} mm", 1000.0 * o.distance);
                if o.reached {
                    ui.weak(text);
                } else {
                    ui.colored_label(
                        theme::LIMIT,
                        format!(
                            "not reached: the mean stays {:.1} mm away — the demonstrations do \
                             not move that way (or the arm cannot reach it)",
                            1000.0 * o.distance
                        ),
                    );
                }
            }
        }
        if let Some(note) = editor.task_note() {
            ui.colored_label(theme::LIMIT, note);
        }
    }

    /// The robot's limits: the samples' and the current movement's, in words.
    fn limits_ui(ui: &mut egui::Ui, editor: &Editor) {
        ui.separator();
        ui.strong("Robot limits");
        let outside =
            !editor.current_limits().within() || editor.sample_limits().iter().any(|r| !r.within());
        for line in editor.limits_summary() {
            if outside {
                ui.colored_label(theme::LIMIT, line);
            } else {
                ui.weak(line);
            }
        }
    }
}
