//! The *Context* panel (SPEC §13), shown when the demonstrations came with contexts: whether the
//! movement is conditioned on the task's context, a slider per kept column (the columns that
//! move the movement most first, eight of them unless *all columns*), *Reset to mean*, and the
//! ridge ρ with its leave-one-out choice.

use eframe::egui;
use serde::{Deserialize, Serialize};

use crate::action::Action;
use crate::editor::Editor;
use primos_math::context::RIDGE_GRID;

/// The columns shown before *all columns*.
pub const SHOWN_COLUMNS: usize = 8;

/// The panel's own state: whether every column is shown (persisted).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ContextPanel {
    pub all_columns: bool,
}

impl ContextPanel {
    pub fn ui(&mut self, ui: &mut egui::Ui, editor: &Editor, actions: &mut Vec<Action>) {
        if !editor.has_contexts() {
            return;
        }
        ui.heading("Context");
        if let Some(note) = editor.context_note() {
            ui.colored_label(ui.visuals().warn_fg_color, note);
        }
        let Some(model) = editor.context_model() else {
            return;
        };
        let mut on = editor.context_active();
        if ui
            .checkbox(&mut on, "condition on the context")
            .on_hover_text(
                "the movement for this situation: α ~ N(μ_α|c, Σ_α|c), learnt from the \
                 demonstrations' contexts; via-points and samples start from it",
            )
            .changed()
        {
            actions.push(Action::SetContextActive(on));
        }
        let order = editor.context_influence();
        let shown = if self.all_columns {
            order.len()
        } else {
            order.len().min(SHOWN_COLUMNS)
        };
        ui.add_enabled_ui(on, |ui| {
            for &(column, _) in &order[..shown] {
                let mut v = editor.context_values()[column];
                let slider = egui::Slider::new(&mut v, editor.context_range(column))
                    .text(&model.kept[column]);
                if ui.add(slider).changed() {
                    actions.push(Action::SetContext { column, value: v });
                }
            }
        });
        ui.horizontal(|ui| {
            if ui
                .add_enabled(on, egui::Button::new("Reset to mean"))
                .clicked()
            {
                actions.push(Action::ResetContext);
            }
            if order.len() > SHOWN_COLUMNS {
                ui.checkbox(
                    &mut self.all_columns,
                    format!("all {} columns", order.len()),
                );
            }
        });
        if !model.dropped.is_empty() {
            ui.weak(format!(
                "constant, left out: {}",
                primos_io::error::name_list(model.dropped.iter().map(String::as_str))
            ));
        }
        ridge_ui(ui, editor, actions);
        position_ui(ui, editor, actions);
    }
}

/// Which three kept columns are a position in the robot's world (x, y, z): any three in the
/// model's order, drawn and dragged as the target in the 3D view.
fn position_ui(ui: &mut egui::Ui, editor: &Editor, actions: &mut Vec<Action>) {
    let Some(model) = editor.context_model() else {
        return;
    };
    let p = model.kept.len();
    if p < 3 {
        return;
    }
    let name = |c: Option<[usize; 3]>| match c {
        Some(c) => c.map(|j| model.kept[j].as_str()).join(", "),
        None => "none".to_string(),
    };
    let now = editor.context_position();
    ui.horizontal(|ui| {
        let l = ui.label("target in 3D").on_hover_text(
            "three columns that are x, y, z in the robot's world (metres): drag the target",
        );
        egui::ComboBox::from_id_salt("context position")
            .selected_text(name(now))
            .show_ui(ui, |ui| {
                let triples = (0..p - 2).map(|j| Some([j, j + 1, j + 2]));
                let other = now.filter(|c| c[1] != c[0] + 1 || c[2] != c[1] + 1);
                for c in std::iter::once(None).chain(triples).chain(other.map(Some)) {
                    if ui.selectable_label(now == c, name(c)).clicked() && now != c {
                        actions.push(Action::SetContextPosition(c));
                    }
                }
            })
            .response
            .labelled_by(l.id);
    });
    if let Some(origin) = editor.context_origin() {
        ui.weak(origin_words(&origin));
    }
}

/// Where the target's frame puts the robot's base, in words.
pub fn origin_words(origin: &crate::editor::ContextOrigin) -> String {
    let [x, y, z] = origin.at;
    let at = format!("target frame: base at ({x:.2}, {y:.2}, {z:.2}) m");
    match origin.estimated {
        Some((count, residual)) => format!(
            "{at} from the {count} demonstrations' final end-effector positions, mean residual {:.1} cm",
            100.0 * residual
        ),
        None => format!("{at}, as given"),
    }
}

/// ρ: the leave-one-out choice, or a value of the grid.
fn ridge_ui(ui: &mut egui::Ui, editor: &Editor, actions: &mut Vec<Action>) {
    let Some(model) = editor.context_model() else {
        return;
    };
    let label = |r: f64| format!("{r:e}");
    let chosen = match model.loo.is_empty() {
        true => format!("model's: {}", label(model.ridge)),
        false => format!("leave-one-out: {}", label(model.ridge)),
    };
    ui.horizontal(|ui| {
        let l = ui.label("ridge ρ");
        let text = match editor.context_ridge_set() {
            None => chosen.clone(),
            Some(r) => label(r),
        };
        egui::ComboBox::from_id_salt("context ridge")
            .selected_text(text)
            .show_ui(ui, |ui| {
                if ui
                    .selectable_label(editor.context_ridge_set().is_none(), &chosen)
                    .clicked()
                {
                    actions.push(Action::SetContextRidge(None));
                }
                for &r in &RIDGE_GRID {
                    let error = model.loo.iter().find(|l| l.0 == r).map(|l| l.1);
                    let text = match error {
                        Some(e) => format!("{} (held-out error {e:.4})", label(r)),
                        None => label(r),
                    };
                    if ui
                        .selectable_label(editor.context_ridge_set() == Some(r), text)
                        .clicked()
                    {
                        actions.push(Action::SetContextRidge(Some(r)));
                    }
                }
            })
            .response
            .labelled_by(l.id);
    });
}
