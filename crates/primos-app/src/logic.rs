//! Per-frame work that is not layout: the playback and sweep clocks, a step of a running
//! analysis, files that arrived (drops, async dialogs), keyboard shortcuts and the window title.
//! It runs before the panels are laid out, so they draw this frame's state.

use eframe::egui;

use crate::PrimosApp;
use crate::action::{Action, ExportKind, Tab};
use crate::editor::Editor;
use crate::jobs::Job;
use primos_math::MathError;

/// Exports the trajectories file.
pub const EXPORT_SHORTCUT: egui::KeyboardShortcut =
    egui::KeyboardShortcut::new(egui::Modifiers::COMMAND, egui::Key::E);

/// Undo and redo (Ctrl+Y redoes too).
pub const UNDO_SHORTCUT: egui::KeyboardShortcut =
    egui::KeyboardShortcut::new(egui::Modifiers::COMMAND, egui::Key::Z);
pub const REDO_SHORTCUT: egui::KeyboardShortcut = egui::KeyboardShortcut::new(
    egui::Modifiers::COMMAND.plus(egui::Modifiers::SHIFT),
    egui::Key::Z,
);
const REDO_Y_SHORTCUT: egui::KeyboardShortcut =
    egui::KeyboardShortcut::new(egui::Modifiers::COMMAND, egui::Key::Y);

/// Seconds of one sweep of an animated component (−3 → 3 → −3).
const SWEEP_PERIOD: f64 = 4.0;

/// Largest slider value of a sweep (standardized units).
const SWEEP_AMPLITUDE: f64 = 3.0;

/// A component animating by itself, and its clock (seconds).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sweep {
    component: usize,
    seconds: f64,
}

/// What moves by itself: playback of the movement and a sweep of one component.
#[derive(Debug, Default)]
pub struct Clocks {
    playing: bool,
    sweep: Option<Sweep>,
}

impl Clocks {
    pub fn playing(&self) -> bool {
        self.playing
    }

    pub fn toggle_play(&mut self) {
        self.playing = !self.playing;
    }

    /// The component being swept.
    pub fn sweeping(&self) -> Option<usize> {
        self.sweep.map(|s| s.component)
    }

    pub fn stop_sweep(&mut self) {
        self.sweep = None;
    }

    /// Starts sweeping component `c` from its slider's value `from` (so it does not jump), or
    /// stops when it is already sweeping.
    pub fn toggle_sweep(&mut self, c: usize, from: Option<f64>) {
        if self.sweeping() == Some(c) {
            self.sweep = None;
            return;
        }
        let Some(s) = from else { return };
        let seconds =
            (s / SWEEP_AMPLITUDE).clamp(-1.0, 1.0).asin() * SWEEP_PERIOD / std::f64::consts::TAU;
        self.sweep = Some(Sweep {
            component: c,
            seconds,
        });
    }

    /// Advances by `dt` seconds; returns whether anything moved (then another frame is due).
    pub fn advance(
        &mut self,
        dt: f64,
        looping: bool,
        editor: &mut Editor,
    ) -> Result<bool, MathError> {
        let mut moved = false;
        if self.playing {
            let mut phase = editor.phase() + dt / editor.duration().max(1e-3);
            if phase > 1.0 {
                if looping {
                    phase -= phase.floor();
                } else {
                    phase = 1.0;
                    self.playing = false;
                }
            }
            editor.set_phase(phase);
            moved = true;
        }
        if let Some(sweep) = self.sweep.as_mut() {
            if sweep.component >= editor.sliders().len() {
                self.sweep = None;
                return Ok(moved);
            }
            sweep.seconds += dt;
            let value =
                SWEEP_AMPLITUDE * (std::f64::consts::TAU * sweep.seconds / SWEEP_PERIOD).sin();
            editor.set_slider(sweep.component, value)?;
            moved = true;
        }
        Ok(moved)
    }
}

impl PrimosApp {
    /// Everything of a frame before the layout.
    pub(super) fn logic(&mut self, ctx: &egui::Context) {
        if self.ctx.is_none() {
            self.ctx = Some(ctx.clone());
        }
        if !ctx.input(|i| i.pointer.any_down()) {
            self.history.end_gesture();
        }
        self.take_dropped_files(ctx);
        self.take_inbox();
        self.shortcuts(ctx);
        let dt = ctx.input(|i| i.stable_dt).min(0.1) as f64;
        let looping = self.state.playback.looping;
        match self.clocks.advance(dt, looping, &mut self.editor) {
            Ok(true) => ctx.request_repaint(),
            Ok(false) => {}
            Err(e) => {
                self.clocks.stop_sweep();
                self.report(Err(e.into()));
            }
        }
        // the inspector's held-out errors: one per frame, like the analysis, while its tab is
        // open (nobody waits for them otherwise; an idle editor stays idle)
        if self.tab == Tab::Demonstrations && self.editor.inspection_pending() {
            if let Err(e) = self.editor.step_inspection() {
                self.report(Err(e.into()));
            }
            ctx.request_repaint();
        }
        if let Some(run) = self.analysis.as_mut()
            && run.running()
        {
            // a failed step is shown in the analysis tab, not the message bar
            let _ = run.advance();
            ctx.request_repaint();
        }
        self.step_recording(ctx);
        self.update_title(ctx);
    }

    /// One frame of a recording in progress; the GIF is saved (a download in a browser) when
    /// the last one is there.
    fn step_recording(&mut self, ctx: &egui::Context) {
        let Some(job) = self.recording.as_mut() else {
            return;
        };
        ctx.request_repaint();
        match job.advance() {
            Ok(false) => {}
            Ok(true) => {
                if let Some(job) = self.recording.take() {
                    let outcome = job
                        .finish()
                        .map_err(Into::into)
                        .and_then(|gif| self.save_bytes("recording.gif", &gif, "image/gif"));
                    self.report(outcome);
                }
            }
            Err(e) => {
                self.recording = None;
                self.report(Err(e));
            }
        }
    }

    fn shortcuts(&mut self, ctx: &egui::Context) {
        if !ctx.egui_wants_keyboard_input() {
            if ctx.input(|i| i.key_pressed(egui::Key::Space)) {
                self.apply(Action::TogglePlay);
            }
            if ctx.input(|i| i.key_pressed(egui::Key::R) && !i.modifiers.command) {
                self.apply(Action::ResetSliders);
            }
        }
        if ctx.input_mut(|i| i.consume_shortcut(&EXPORT_SHORTCUT)) {
            self.apply(Action::Export(ExportKind::Trajectories));
        }
        // text fields undo their own typing
        if !ctx.egui_wants_keyboard_input() {
            // the longer shortcut first: Ctrl+Shift+Z also matches Ctrl+Z logically
            if ctx.input_mut(|i| {
                i.consume_shortcut(&REDO_SHORTCUT) || i.consume_shortcut(&REDO_Y_SHORTCUT)
            }) {
                self.apply(Action::Redo);
            } else if ctx.input_mut(|i| i.consume_shortcut(&UNDO_SHORTCUT)) {
                self.apply(Action::Undo);
            }
        }
    }

    /// Files dropped on the window this frame: read at once natively, asynchronously (through
    /// the inbox) in a browser.
    fn take_dropped_files(&mut self, ctx: &egui::Context) {
        let dropped = ctx.input_mut(|i| std::mem::take(&mut i.raw.dropped_files));
        if dropped.is_empty() {
            return;
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            // natively a drop names files (or folders) on disk: read them like opened ones
            let paths = dropped.iter().map(|d| d.path().to_path_buf()).collect();
            self.apply(Action::OpenPaths(paths));
        }
        #[cfg(target_arch = "wasm32")]
        {
            let inbox = self.inbox.clone();
            let ctx = ctx.clone();
            wasm_bindgen_futures::spawn_local(async move {
                let mut files = Vec::with_capacity(dropped.len());
                for d in &dropped {
                    let name = d.path().display().to_string();
                    // a file the browser cannot read arrives empty and fails to parse, by name
                    let bytes = d.bytes_async().await.unwrap_or_default();
                    files.push(crate::action::Picked::from_bytes(name, bytes));
                }
                crate::platform::web::deliver(&inbox, Some(&ctx), Action::OpenFiles(files));
            });
        }
    }

    /// What arrived since the last frame (async dialogs, web drops and fetches).
    fn take_inbox(&mut self) {
        let arrived: Vec<Action> = match self.inbox.lock() {
            Ok(mut q) => std::mem::take(&mut *q),
            Err(_) => return,
        };
        if arrived.is_empty() {
            return;
        }
        for action in arrived {
            self.apply(action);
        }
        #[cfg(target_arch = "wasm32")]
        crate::platform::web::report_state(self);
    }

    /// The window (or browser tab) title names what is loaded.
    fn update_title(&mut self, ctx: &egui::Context) {
        let title = format!("primos — {}", self.editor.dataset_name());
        if self.title != title {
            #[cfg(target_arch = "wasm32")]
            crate::platform::web::set_title(&title);
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.title = title;
        }
    }
}
