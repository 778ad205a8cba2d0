//! With `?selftest`: the CPU time of the editor's own work in each frame of the page, for the
//! browser test to set beside the native time of the same frames (`cargo bench --bench editor
//! -- "wasm twin"`).
//!
//! [`Timed`] wraps the editor and times each call of its `ui` (panels, plots, the arm's pose;
//! not egui's tessellation, the painting or the GPU) with the page's `performance.now()`.
//! `window.primosFrames()` hands the times since its last call over as JSON, with what the
//! frames showed (playing, samples, demonstrations, DoFs, joints plotted);
//! `window.primosSamples(n)` draws `n` samples (seed 1), as *Draw* does.

use std::cell::RefCell;
use std::rc::Rc;

use eframe::wasm_bindgen::JsValue;
use eframe::wasm_bindgen::closure::Closure;

use crate::app::PrimosApp;
use crate::app::action::Action;
use crate::app::platform::web::deliver;

/// The frames' times not yet handed over are capped: a page left open keeps the latest.
const KEPT: usize = 4096;

/// What the frames since the last hand-over took and showed.
#[derive(Default)]
struct FrameLog {
    ui_ms: Vec<f64>,
    playing: bool,
    samples: usize,
    demos: usize,
    dofs: usize,
    plotted: usize,
}

impl FrameLog {
    fn record(&mut self, ms: f64, app: &PrimosApp) {
        if self.ui_ms.len() == KEPT {
            self.ui_ms.drain(..KEPT / 2);
        }
        self.ui_ms.push(ms);
        let editor = app.editor();
        self.playing = app.playing();
        self.samples = editor.samples().len();
        self.demos = editor.dataset().map_or(0, |d| d.len());
        self.dofs = editor.dofs();
        self.plotted = app.state().plot.shown_joints.iter().filter(|s| **s).count();
    }

    /// The JSON the hook returns; the times are handed over (and forgotten here).
    fn take_json(&mut self) -> String {
        serde_json::json!({
            "ui_ms": std::mem::take(&mut self.ui_ms),
            "playing": self.playing,
            "samples": self.samples,
            "demos": self.demos,
            "dofs": self.dofs,
            "plotted": self.plotted,
        })
        .to_string()
    }
}

/// The editor, each `ui` call timed.
pub struct Timed {
    app: PrimosApp,
    log: Rc<RefCell<FrameLog>>,
}

/// The page's clock in milliseconds (0 where the page has none).
fn now_ms() -> f64 {
    web_sys::window()
        .and_then(|w| w.performance())
        .map_or(0.0, |p| p.now())
}

impl Timed {
    /// Wraps `app` and sets the page's `window.primosFrames` and `window.primosSamples` hooks.
    pub fn new(app: PrimosApp, ctx: &eframe::egui::Context) -> Self {
        let log = Rc::new(RefCell::new(FrameLog::default()));
        let frames = {
            let log = log.clone();
            Closure::<dyn Fn() -> String>::new(move || log.borrow_mut().take_json())
        };
        let samples = {
            let (inbox, ctx) = (app.inbox.clone(), ctx.clone());
            Closure::<dyn Fn(u32)>::new(move |count: u32| {
                let action = Action::DrawSamples {
                    count: count as usize,
                    seed: Some(1),
                };
                deliver(&inbox, Some(&ctx), action);
            })
        };
        if let Some(window) = web_sys::window() {
            for (name, hook) in [
                ("primosFrames", frames.as_ref()),
                ("primosSamples", samples.as_ref()),
            ] {
                let _ = js_sys::Reflect::set(&window, &JsValue::from_str(name), hook);
            }
        }
        // the page keeps the hooks for its lifetime
        frames.forget();
        samples.forget();
        Self { app, log }
    }
}

impl eframe::App for Timed {
    fn ui(&mut self, ui: &mut eframe::egui::Ui, frame: &mut eframe::Frame) {
        let start = now_ms();
        self.app.ui(ui, frame);
        self.log.borrow_mut().record(now_ms() - start, &self.app);
    }

    fn auto_save_interval(&self) -> std::time::Duration {
        self.app.auto_save_interval()
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        self.app.save(storage);
    }
}
