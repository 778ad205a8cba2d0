//! One editor frame run headless, its `ui` timed: the same frames natively (the editor bench's
//! "wasm twin") and in the browser's WASM (`window.primosUiBench` with `?selftest`), so that
//! the two times compare the same work on the same machine.

use eframe::egui;

/// The browser test's canvas (web/test/browser.mjs), CSS pixels at one per point.
pub const PAGE: egui::Vec2 = egui::vec2(1280.0, 800.0);

/// What one headless frame of the editor gave.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameRun {
    /// How long the editor's own `ui` took, in the caller's milliseconds.
    pub ui_ms: f64,
    /// The clipped primitives the frame tessellated to.
    pub primitives: usize,
}

/// Runs one frame of `app` on `ctx` at time `t` (seconds) on a screen of `size` points,
/// tessellated as the window would (the font atlas not uploaded: no GPU here). Its `ui_ms` is
/// how long the editor's own `ui` took (panels, plots, the arm's pose; not egui's own work nor
/// the tessellation) by `now_ms`, the caller's clock (`Instant` natively, `performance.now()`
/// in a page), summed over the frame's passes (egui runs the `ui` twice when it discards a
/// first pass).
pub fn timed_frame(
    ctx: &egui::Context,
    app: &mut super::PrimosApp,
    size: egui::Vec2,
    t: f64,
    now_ms: &dyn Fn() -> f64,
) -> FrameRun {
    let input = egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, size)),
        time: Some(t),
        predicted_dt: 1.0 / 60.0,
        ..Default::default()
    };
    let mut ui_ms = 0.0;
    let mut out = ctx.run_ui(input, |ui| {
        let start = now_ms();
        app.show(ui);
        ui_ms += now_ms() - start;
    });
    out.textures_delta.clear();
    let primitives = ctx.tessellate(out.shapes, out.pixels_per_point).len();
    FrameRun { ui_ms, primitives }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Action, PrimosApp, State};

    #[test]
    fn a_timed_frame_is_the_pages_size_and_counts_its_ui_alone() {
        let mut app = PrimosApp::new(State::default()).unwrap();
        app.apply(Action::TogglePlay);
        let ctx = egui::Context::default();
        // a clock that moves 1 ms at each reading: each pass of the ui reads it twice, before
        // and after, and counts 1 ms (the first frame takes two passes: egui sizes it first)
        let ticks = std::cell::Cell::new(0.0);
        let clock = || {
            ticks.set(ticks.get() + 1.0);
            ticks.get()
        };
        let run = timed_frame(&ctx, &mut app, PAGE, 0.5, &clock);
        assert!(run.primitives > 0);
        let first = run.ui_ms;
        assert!(first >= 1.0, "{first}");
        assert_eq!(ticks.get(), 2.0 * first);
        let before = ticks.get();
        let next = timed_frame(&ctx, &mut app, PAGE, 0.6, &clock).ui_ms;
        assert!(next >= 1.0, "{next}");
        assert_eq!(ticks.get() - before, 2.0 * next);
        // the frame was the page's size
        assert_eq!(ctx.viewport_rect().size(), PAGE);
    }
}
