//! Undo and redo in the editor, driven headless with egui_kittest: edits through the UI's
//! actions, the keys and the Edit menu.

use crate::common::editor::harness;

use eframe::egui;
use egui_kittest::kittest::Queryable;
use primos::app::Action;

#[test]
fn move_a_slider_add_a_via_undo_twice_then_redo() {
    let mut h = harness();
    let start = h.state().editor().edit_state();
    let start_q = h.state().editor().current().clone();
    h.state_mut().apply(Action::SetSlider {
        component: 0,
        value: 1.5,
    });
    h.state_mut().apply(Action::AddVia {
        dof: 3,
        phase: 0.4,
        value: -1.8,
    });
    h.run();
    let edited = h.state().editor().edit_state();
    let edited_q = h.state().editor().current().clone();
    assert_eq!(edited.vias.len(), 1);
    // Ctrl+Z twice: the state of before, the same trajectory bit for bit
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert_eq!(h.state().editor().edit_state().vias.len(), 0);
    assert_eq!(h.state().editor().edit_state().sliders[0], 1.5);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert_eq!(h.state().editor().edit_state(), start);
    assert_eq!(h.state().editor().current(), &start_q);
    // nothing more to undo: nothing happens
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run();
    assert_eq!(h.state().editor().edit_state(), start);
    // redo twice (Ctrl+Shift+Z, then Edit → Redo): back
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    h.run();
    h.get_by_label("Edit").click();
    h.run();
    h.get_by_label_contains("Redo").click();
    h.run();
    assert_eq!(h.state().editor().edit_state(), edited);
    assert_eq!(h.state().editor().current(), &edited_q);
    assert_eq!(h.state().message(), None);
}

#[test]
fn a_drag_is_one_step_and_new_data_starts_a_new_history() {
    let mut h = harness();
    let start = h.state().editor().edit_state();
    // a via dragged over five frames with the pointer held: one step
    h.state_mut().apply(Action::AddVia {
        dof: 1,
        phase: 0.5,
        value: 0.3,
    });
    h.event(egui::Event::PointerButton {
        pos: egui::pos2(5.0, 5.0),
        button: egui::PointerButton::Primary,
        pressed: true,
        modifiers: egui::Modifiers::NONE,
    });
    h.step();
    for k in 1..=5 {
        h.state_mut().apply(Action::MoveVia {
            index: 0,
            phase: 0.5,
            value: 0.3 + 0.02 * k as f64,
        });
        h.step();
    }
    h.event(egui::Event::PointerButton {
        pos: egui::pos2(5.0, 5.0),
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: egui::Modifiers::NONE,
    });
    h.step();
    assert!((h.state().editor().vias()[0].values[0].1 - 0.4).abs() < 1e-12);
    h.state_mut().apply(Action::Undo);
    assert!(
        (h.state().editor().vias()[0].values[0].1 - 0.3).abs() < 1e-12,
        "one undo takes back the whole drag"
    );
    h.state_mut().apply(Action::Undo);
    assert_eq!(h.state().editor().edit_state(), start);
    // new data: nothing to undo or redo
    h.state_mut().apply(Action::SetSlider {
        component: 1,
        value: -1.0,
    });
    assert_eq!(
        h.state().can_undo_redo(),
        (true, false),
        "a new edit drops the redo"
    );
    h.state_mut().apply(Action::LoadBuiltinSet);
    assert_eq!(h.state().can_undo_redo(), (false, false));
}
