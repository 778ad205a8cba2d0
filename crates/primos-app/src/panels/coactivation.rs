//! *Co-activate with…* (SPEC §5, §13): the movement on show with a second primitive — a model
//! or a session of the same DoFs — each step the product of their Gaussians raised to the
//! activations: two sliders for constant (a₁, a₂), or a cross-fade from the first to the second.

use eframe::egui;

use crate::action::{Action, FileKind};
use crate::editor::{Activation, Editor};

/// The panel (no state of its own: the activations are the editor's).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CoactivationPanel;

impl CoactivationPanel {
    pub fn ui(&mut self, ui: &mut egui::Ui, editor: &Editor, actions: &mut Vec<Action>) {
        ui.horizontal(|ui| {
            ui.strong("Co-activation");
            if ui
                .button("Co-activate with…")
                .on_hover_text(
                    "a second model or session of the same DoFs: the plots, the arm and Export \
                     then show both primitives active at once",
                )
                .clicked()
            {
                actions.push(Action::PickFiles(FileKind::Coactivation));
            }
        });
        let Some((name, activation)) = editor.coactivation() else {
            return;
        };
        ui.horizontal(|ui| {
            ui.label(format!("with {name}"));
            if ui.button("Stop").clicked() {
                actions.push(Action::StopCoactivation);
            }
        });
        let mut blend = activation == Activation::Blend;
        if ui
            .checkbox(&mut blend, "cross-fade from this movement to the second")
            .changed()
        {
            actions.push(Action::SetActivation(match blend {
                true => Activation::Blend,
                false => Activation::Constant(1.0, 1.0),
            }));
        }
        if let Activation::Constant(a1, a2) = activation {
            let (mut b1, mut b2) = (a1, a2);
            let first = ui.add(egui::Slider::new(&mut b1, 0.0..=1.0).text("a₁ this movement"));
            let second = ui.add(egui::Slider::new(&mut b2, 0.0..=1.0).text("a₂ the second"));
            if (first.changed() || second.changed()) && b1 + b2 > 0.0 {
                actions.push(Action::SetActivation(Activation::Constant(b1, b2)));
            }
        }
        ui.weak("the band and the bold line are the co-activated mean ± 2σ");
    }
}
