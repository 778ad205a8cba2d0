//! The robot section: which DoF drives which URDF joint (SPEC §10, automatic and editable), the
//! joints nothing drives, and where `package://` meshes are looked for.

use eframe::egui;
use serde::{Deserialize, Serialize};

use crate::action::Action;
use crate::editor::Editor;

/// Label of the "no joint" choice.
const UNMAPPED: &str = "unmapped (stays at 0)";

/// The robot panel's own state: the package paths (persisted), and whether the joint mapping
/// held a warning at the last frame (it opens itself when one appears).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RobotPanel {
    /// Folders for `package://` URIs, one per line.
    pub package_paths: String,
    #[serde(skip)]
    warned: bool,
}

impl RobotPanel {
    /// The package folders, one per non-empty line.
    pub fn package_paths(&self) -> Vec<std::path::PathBuf> {
        self.package_paths
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .map(std::path::PathBuf::from)
            .collect()
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, editor: &Editor, actions: &mut Vec<Action>) {
        let mapped = editor.mapping().iter().filter(|m| m.is_some()).count();
        // values no revolute joint takes as radians: the unit is probably another
        let doubts = primos_robot::units::not_radians(
            editor.robot(),
            editor.mapping(),
            editor.dof_names(),
            editor.current(),
            editor.conversion(),
        );
        let header = egui::CollapsingHeader::new(format!(
            "Joint mapping ({mapped} of {} DoFs drive a joint)",
            editor.dofs()
        ))
        .id_salt("joint mapping")
        .default_open(false);
        // a warning that appears opens the section (the user may close it again)
        let header = match !doubts.is_empty() && !self.warned {
            true => header.open(Some(true)),
            false => header,
        };
        self.warned = !doubts.is_empty();
        header.show(ui, |ui| mapping_ui(ui, editor, &doubts, actions));
        #[cfg(not(target_arch = "wasm32"))]
        egui::CollapsingHeader::new("Package paths")
            .id_salt("package paths")
            .default_open(false)
            .show(ui, |ui| {
                ui.weak(
                    "folders that hold ROS packages: package://NAME/… is looked for as \
                     FOLDER/NAME/… here first, then in ROS_PACKAGE_PATH, AMENT_PREFIX_PATH and \
                     the folders above the URDF; folders that worked are added (one per line; \
                     used by the next robot you open)",
                );
                let edit = egui::TextEdit::multiline(&mut self.package_paths)
                    .desired_rows(2)
                    .hint_text("/opt/ros/share");
                ui.add(edit);
            });
    }
}

/// The unit of a DoF's values on its joint, chosen from the three (SPEC §11).
fn unit_ui(ui: &mut egui::Ui, editor: &Editor, dof: usize, actions: &mut Vec<Action>) {
    use primos_robot::units::Unit;
    let current = editor.units().get(dof).copied().unwrap_or_default();
    egui::ComboBox::from_id_salt(("unit", dof))
        .selected_text(current.name())
        .show_ui(ui, |ui| {
            for (unit, hint) in [
                (
                    Unit::Rad,
                    "radians (metres on a prismatic joint): the URDF's own unit",
                ),
                (Unit::Deg, "degrees"),
                (
                    Unit::Range,
                    "LeRobot's normalised range: −100…100 onto the joint's limits (0…100 for a \
                     gripper)",
                ),
            ] {
                if ui
                    .selectable_label(current == unit, unit.name())
                    .on_hover_text(hint)
                    .clicked()
                {
                    actions.push(Action::SetUnit { dof, unit });
                }
            }
        })
        .response
        .on_hover_text("the unit of this DoF's values, converted on the way to the robot only");
}

/// The DoF → joint table, the joints nothing drives, *Automatic mapping*.
fn mapping_ui(ui: &mut egui::Ui, editor: &Editor, doubts: &[String], actions: &mut Vec<Action>) {
    let robot = editor.robot();
    let active = robot.active_joints();
    let frame = editor.frame_at(editor.phase());
    egui::ScrollArea::vertical()
        .id_salt("mapping scroll")
        .max_height(220.0)
        .show(ui, |ui| {
            egui::Grid::new("mapping grid")
                .num_columns(4)
                .striped(true)
                .show(ui, |ui| {
                    ui.strong("DoF");
                    ui.strong("URDF joint");
                    ui.strong("unit");
                    ui.strong("value");
                    ui.end_row();
                    for (dof, name) in editor.dof_names().iter().enumerate() {
                        let l = ui.label(name);
                        let current = editor.mapping().get(dof).copied().flatten();
                        let text = current
                            .map(|j| robot.joints[j].name.as_str())
                            .unwrap_or(UNMAPPED);
                        egui::ComboBox::from_id_salt(("map", dof))
                            .selected_text(text)
                            .show_ui(ui, |ui| {
                                let choices = std::iter::once((None, UNMAPPED)).chain(
                                    active
                                        .iter()
                                        .map(|&j| (Some(j), robot.joints[j].name.as_str())),
                                );
                                for (joint, label) in choices {
                                    if ui.selectable_label(current == joint, label).clicked() {
                                        actions.push(Action::SetMapping { dof, joint });
                                    }
                                }
                            })
                            .response
                            .labelled_by(l.id);
                        unit_ui(ui, editor, dof, actions);
                        let v = frame.get(dof).copied().unwrap_or(0.0);
                        let on_joint = editor.conversion().to_robot(dof, v);
                        if current.is_some() && on_joint != v {
                            ui.label(format!("{v:.3} (joint {on_joint:.3})"));
                        } else if current.is_some() {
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
        .filter(|j| !editor.mapping().contains(&Some(**j)))
        .map(|&j| robot.joints[j].name.as_str())
        .collect();
    if !idle.is_empty() {
        ui.weak(format!(
            "joints no DoF drives stay at 0: {}",
            idle.join(", ")
        ));
    }
    for doubt in doubts {
        ui.colored_label(crate::theme::LIMIT, doubt);
    }
    if !robot.root_translation_joints().is_empty() {
        root_scale_ui(ui, editor, actions);
    }
    if ui.button("Automatic mapping").clicked() {
        actions.push(Action::AutoMapping);
    }
}

/// A skeleton's root translation scale (SPEC §12): the data's units per metre.
fn root_scale_ui(ui: &mut egui::Ui, editor: &Editor, actions: &mut Vec<Action>) {
    ui.horizontal(|ui| {
        let l = ui.label("Root scale").on_hover_text(
            "the root translation's values are multiplied by this on the way to the figure \
             (the paper's MoCap CSVs are not in metres); the data stay as they are",
        );
        let mut scale = editor.root_scale();
        let drag = egui::DragValue::new(&mut scale)
            .speed(0.01)
            .range(1e-3..=1e3)
            .max_decimals(4);
        if ui.add(drag).labelled_by(l.id).changed() {
            actions.push(Action::SetRootScale(scale));
        }
        if ui
            .button("Feet on the ground")
            .on_hover_text(
                "the scale that puts the figure's lowest point on the ground over the movement",
            )
            .clicked()
            && let Some(g) = editor.ground_scale()
        {
            actions.push(Action::SetRootScale(g));
        }
        if ui.button("As given").clicked() {
            actions.push(Action::SetRootScale(1.0));
        }
    });
}
