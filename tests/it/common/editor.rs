//! The editor headless in egui_kittest, as the UI tests drive it.

use eframe::egui;
use egui_kittest::Harness;
use primos::app::{PrimosApp, State};

/// The editor on its defaults (built-in Panda and pouring set) in a 1400×900 window, one frame
/// run.
pub fn harness() -> Harness<'static, PrimosApp> {
    let app = PrimosApp::new(State::default()).unwrap();
    let mut h = Harness::builder()
        .with_size([1400.0, 900.0])
        .build_ui_state(|ui, app: &mut PrimosApp| app.show(ui), app);
    h.run();
    h
}

/// Moves the pointer to `pos` (`None`), or presses or releases the primary button there.
pub fn pointer(h: &Harness<'_, PrimosApp>, pos: egui::Pos2, pressed: Option<bool>) {
    match pressed {
        None => h.event(egui::Event::PointerMoved(pos)),
        Some(pressed) => h.event(egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        }),
    }
}

/// A drag with the primary button from `start` to `end` in ten small moves, a frame each.
pub fn drag(h: &mut Harness<'_, PrimosApp>, start: egui::Pos2, end: egui::Pos2) {
    pointer(h, start, None);
    h.run();
    pointer(h, start, Some(true));
    h.run();
    for k in 1..=10 {
        pointer(h, start + (end - start) * (k as f32 / 10.0), None);
        h.run();
    }
    pointer(h, end, Some(false));
    h.run();
}
