//! With `?selftest`: the CPU time of the editor's own work in each frame of the page, for the
//! browser test to set beside the native time of the same frames (`cargo bench --bench editor
//! -- "wasm twin"`).
//!
//! [`Timed`] wraps the editor and times each call of its `ui` (panels, plots, the arm's pose;
//! not egui's tessellation, the painting or the GPU) with the page's `performance.now()`.
//! `window.primosFrames()` hands the times since its last call over as JSON, with what the
//! frames showed (playing, samples, demonstrations, DoFs, joints plotted);
//! `window.primosSamples(n)` draws `n` samples (seed 1), as *Draw* does;
//! `window.primosUiBench(n)` runs `n` frames of the editor as it stands headless in the page,
//! between two of the page's frames (after 5 to warm up; [`timed_frame`], the frames the native
//! bench runs), and returns their `ui` times as JSON: the same work natively and in WASM, without
//! the page's painting on the same cores.

use std::cell::RefCell;
use std::rc::Rc;

use eframe::wasm_bindgen::JsValue;
use eframe::wasm_bindgen::closure::Closure;

use crate::PrimosApp;
use crate::action::Action;
use crate::platform::web::deliver;
use crate::timed_frame::{PAGE, timed_frame};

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

/// The editor, each `ui` call timed. The page's hooks share it: they run between frames, on
/// the page's one thread.
pub struct Timed {
    app: Rc<RefCell<PrimosApp>>,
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
        let app = Rc::new(RefCell::new(app));
        let bench = {
            let app = app.clone();
            Closure::<dyn Fn(u32) -> String>::new(move |frames: u32| match app.try_borrow_mut() {
                Ok(mut app) => bench_json(&mut app, frames),
                Err(_) => String::from(r#"{"error":"the editor is in a frame"}"#),
            })
        };
        if let Some(window) = web_sys::window() {
            for (name, hook) in [
                ("primosFrames", frames.as_ref()),
                ("primosSamples", samples.as_ref()),
                ("primosUiBench", bench.as_ref()),
            ] {
                let _ = js_sys::Reflect::set(&window, &JsValue::from_str(name), hook);
            }
        }
        // the page keeps the hooks for its lifetime
        frames.forget();
        samples.forget();
        bench.forget();
        Self { app, log }
    }
}

/// `frames` headless frames of `app` at 60 fps on a context of its own, after 5 to warm up:
/// their `ui` times in ms, as JSON.
fn bench_json(app: &mut PrimosApp, frames: u32) -> String {
    let ctx = eframe::egui::Context::default();
    let mut t = 0.0;
    let mut ui_ms = Vec::with_capacity(frames as usize);
    for i in 0..5 + frames {
        t += 1.0 / 60.0;
        let ms = timed_frame(&ctx, app, PAGE, t, &now_ms).ui_ms;
        if i >= 5 {
            ui_ms.push(ms);
        }
    }
    serde_json::json!({ "ui_ms": ui_ms }).to_string()
}

impl eframe::App for Timed {
    fn ui(&mut self, ui: &mut eframe::egui::Ui, frame: &mut eframe::Frame) {
        // the hooks run between frames: the editor is free here
        let Ok(mut app) = self.app.try_borrow_mut() else {
            return;
        };
        let start = now_ms();
        app.ui(ui, frame);
        self.log.borrow_mut().record(now_ms() - start, &app);
    }

    fn auto_save_interval(&self) -> std::time::Duration {
        self.app
            .try_borrow()
            .map_or(std::time::Duration::from_secs(30), |app| {
                app.auto_save_interval()
            })
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        if let Ok(mut app) = self.app.try_borrow_mut() {
            app.save(storage);
        }
    }
}
