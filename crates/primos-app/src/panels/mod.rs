//! The editor's panels. Each owns its widget state (what it persists is part of
//! [`super::State`]), reads the editor and returns what the user asked for as
//! [`Action`](super::action::Action)s; none changes the editor itself.

pub mod alpha;
pub mod analysis;
pub mod arm;
pub mod coactivation;
pub mod context;
pub mod data;
mod demo_colours;
pub mod demos;
pub mod export;
pub mod fit;
pub mod menu;
pub mod playback;
pub mod prediction;
pub mod robot;
pub mod vias;

use eframe::egui;

use super::action::Action;
use super::editor::DURATION_RANGE;

/// The duration of the movement (time modulation), labelled by `label`: a change is an action.
fn duration_ui(ui: &mut egui::Ui, seconds: f64, label: egui::Id, actions: &mut Vec<Action>) {
    let mut d = seconds;
    let changed = ui
        .add(
            egui::DragValue::new(&mut d)
                .speed(0.05)
                .range(DURATION_RANGE)
                .max_decimals(2)
                .suffix(" s"),
        )
        .labelled_by(label)
        .changed();
    if changed {
        actions.push(Action::SetDuration(d));
    }
}
