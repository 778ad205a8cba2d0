//! The editor (eframe/egui): load demonstrations, fit principal movements, move α with sliders,
//! see the mean, the principal movements, samples, the ±2σ band and the robot arm, export JSON.
//!
//! Shaped like egui's `egui_demo_app`: a persisted [`State`] (the panels and what they keep)
//! apart from the runtime [`PrimosApp`]; each frame runs the [`logic`] (clocks, background
//! [`jobs`], files, shortcuts), lays out the [`panels`], which return [`Action`]s (plain data),
//! and applies them in [`PrimosApp::apply`] ([`apply`]), the one place where a failure becomes
//! the message bar. [`platform`] holds what differs natively and in a browser, [`launch`] the
//! entry points, [`view3d`] the 3D view; `docs/ARCHITECTURE.md` draws the whole house.

#![forbid(unsafe_code)]

pub mod action;
pub mod apply;
pub mod editor;
pub mod error;
pub mod history;
pub mod in_use;
pub mod jobs;
pub mod launch;
mod logic;
pub mod panels;
pub mod platform;
pub mod plots;
pub mod robot_ref;
pub mod theme;
pub mod timed_frame;
pub mod view3d;

use eframe::egui;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

pub use action::{Action, ExportKind, FileKind, Tab};
use editor::{Editor, FitSettings};
pub use error::AppError;
use jobs::analysis::AnalysisRun;
use jobs::recording::RecordingJob;
use logic::Clocks;
use panels::alpha::AlphaPanel;
use panels::analysis::AnalysisPanel;
use panels::arm::ArmPanel;
use panels::coactivation::CoactivationPanel;
use panels::context::ContextPanel;
use panels::data::DataPanel;
use panels::demos::DemosPanel;
use panels::export::ExportPanel;
use panels::fit::FitPanel;
use panels::menu::MenuPanel;
use panels::playback::PlaybackPanel;
use panels::prediction::PredictionPanel;
use panels::robot::RobotPanel;
use panels::vias::ViasPanel;
use plots::{JointPlots, PlotOptions};
use robot_ref::RobotRef;

use primos_math::rng::Rng;
use primos_robot::panda::builtin_panda;

/// What survives a restart (eframe storage): the fit settings new data start with, what the
/// plots show, and every panel with what it keeps (their runtime parts are not saved).
#[derive(Debug, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct State {
    pub settings: FitSettings,
    pub plot: PlotOptions,
    pub alpha: AlphaPanel,
    pub context: ContextPanel,
    pub playback: PlaybackPanel,
    pub export: ExportPanel,
    pub robot: RobotPanel,
    pub arm: ArmPanel,
    pub demos: DemosPanel,
    #[serde(skip)]
    pub menu: MenuPanel,
    #[serde(skip)]
    pub data: DataPanel,
    #[serde(skip)]
    pub fit: FitPanel,
    #[serde(skip)]
    pub vias: ViasPanel,
    #[serde(skip)]
    pub coactivation: CoactivationPanel,
    #[serde(skip)]
    pub prediction: PredictionPanel,
    #[serde(skip)]
    pub plots: JointPlots,
    #[serde(skip)]
    pub analysis: AnalysisPanel,
}

/// The application: the persisted state, the editor (the one source of what is shown), and
/// what runs between frames.
pub struct PrimosApp {
    state: State,
    editor: Editor,
    clocks: Clocks,
    /// The params-vs-NRMSE analysis, advanced one step per frame.
    analysis: Option<AnalysisRun>,
    /// A message for the user (bad file, singular conditioning…); written only by `report`.
    message: Option<String>,
    rng: Rng,
    /// Files from async dialogs and web drops.
    inbox: action::Inbox,
    tab: Tab,
    /// The title last set.
    title: String,
    /// The egui context of the last frame: async work and applied actions wake the UI with it.
    ctx: Option<egui::Context>,
    /// Undo and redo.
    history: history::History,
    /// Where the robot on show came from (what a session file records).
    robot_source: RobotRef,
    /// The address that opens the current session again, when it came from a link.
    link: Option<String>,
    /// A recording of the arm being rendered, a frame per UI frame.
    recording: Option<RecordingJob>,
    /// What the LeRobot and bag readers are asked for (`primos editor --lerobot-key …`).
    read_options: primos_io::ReadOptions,
    /// The files on disk the data and the robot on show came from: no save replaces them.
    in_use: in_use::FilesInUse,
    /// The page's GPU device (a browser has no other to record with).
    #[cfg(target_arch = "wasm32")]
    render_state: Option<eframe::egui_wgpu::RenderState>,
}

impl PrimosApp {
    /// The editor on the built-in Panda and pouring set.
    pub fn new(mut state: State) -> Result<Self, String> {
        let (robot, _) = builtin_panda().map_err(|e| e.to_string())?;
        let robot = Arc::new(robot);
        let mut message = None;
        let editor = match Editor::builtin(robot.clone(), state.settings.clone()) {
            Ok(e) => e,
            Err(e) => {
                // settings stored by an older run that no longer fit: start on the defaults
                message = Some(format!(
                    "the saved fit settings did not work ({e}); using the defaults"
                ));
                state.settings = FitSettings::default();
                Editor::builtin(robot, state.settings.clone()).map_err(|e| e.to_string())?
            }
        };
        if state.arm.camera.is_none() {
            state.arm.frame(&editor);
        }
        state.plot.fit_joints(editor.dofs());
        Ok(Self {
            state,
            editor,
            clocks: Clocks::default(),
            analysis: None,
            message,
            rng: Rng::new(1),
            inbox: action::Inbox::default(),
            tab: Tab::Plots,
            title: String::new(),
            ctx: None,
            history: history::History::default(),
            robot_source: RobotRef::Builtin,
            link: None,
            recording: None,
            read_options: primos_io::ReadOptions::default(),
            in_use: in_use::FilesInUse::default(),
            #[cfg(target_arch = "wasm32")]
            render_state: None,
        })
    }

    /// Creates the app inside eframe (installs the 3D renderer, restores the state).
    pub fn from_creation_context(
        cc: &eframe::CreationContext<'_>,
        sample_count: u32,
    ) -> Result<Self, String> {
        if let Some(rs) = cc.wgpu_render_state.as_ref() {
            view3d::install(rs, sample_count);
        }
        let state: State = cc
            .storage
            .and_then(|s| eframe::get_value(s, eframe::APP_KEY))
            .unwrap_or_default();
        let app = Self::new(state)?;
        #[cfg(target_arch = "wasm32")]
        let app = Self {
            render_state: cc.wgpu_render_state.clone(),
            ..app
        };
        Ok(app)
    }

    pub fn editor(&self) -> &Editor {
        &self.editor
    }

    /// The editor itself, for tools and tests that script it (the UI goes through actions).
    pub fn editor_mut(&mut self) -> &mut Editor {
        &mut self.editor
    }

    pub fn state(&self) -> &State {
        &self.state
    }

    pub fn state_mut(&mut self) -> &mut State {
        &mut self.state
    }

    /// The files on disk the data and the robot on show came from: what no save replaces.
    pub fn files_in_use(&self) -> primos_io::files::Inputs {
        self.in_use.all()
    }

    /// What the message bar says.
    pub fn message(&self) -> Option<&str> {
        self.message.as_deref()
    }

    /// The tab the middle shows.
    pub fn tab(&self) -> Tab {
        self.tab
    }

    pub fn playing(&self) -> bool {
        self.clocks.playing()
    }

    /// The component sweeping by itself.
    pub fn sweeping(&self) -> Option<usize> {
        self.clocks.sweeping()
    }

    pub fn analysis(&self) -> Option<&AnalysisRun> {
        self.analysis.as_ref()
    }

    /// Frames rendered and in all of a recording in progress.
    pub fn recording_progress(&self) -> Option<(usize, usize)> {
        self.recording.as_ref().map(|r| r.progress())
    }

    /// One frame of the whole editor (also what the UI tests drive): the logic, the layout,
    /// then the actions the panels asked for.
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        self.logic(&ctx);
        let actions = self.layout(ui);
        for action in actions {
            self.apply(action);
        }
        drop_hint(&ctx);
    }

    /// Lays out every panel; returns what they asked for. Changes nothing but widget state.
    fn layout(&mut self, ui: &mut egui::Ui) -> Vec<Action> {
        let mut actions = Vec::new();
        let Self {
            state,
            editor,
            clocks,
            analysis,
            message,
            tab,
            history,
            link,
            ..
        } = self;
        let a = &mut actions;
        let facts = panels::menu::MenuFacts {
            can_undo: history.can_undo(),
            can_redo: history.can_redo(),
            link: link.as_deref(),
        };
        let recording = self.recording.as_ref().map(|r| r.progress());
        egui::Panel::top("menu").show(ui, |ui| state.menu.ui(ui, &facts, a));
        if let Some(msg) = message.as_deref() {
            egui::Panel::top("message").show(ui, |ui| state.menu.message_ui(ui, msg, a));
        }
        egui::Panel::bottom("playback").show(ui, |ui| {
            state
                .playback
                .ui(ui, editor, clocks.playing(), &mut state.plot, a)
        });
        egui::Panel::left("controls")
            .default_size(320.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    state.data.ui(ui, editor, a);
                    ui.separator();
                    state.fit.ui(ui, editor, a);
                    ui.separator();
                    state
                        .alpha
                        .ui(ui, editor, clocks.sweeping(), &mut state.plot, a);
                    ui.separator();
                    if editor.prediction().is_some() {
                        state.prediction.ui(ui, editor, a);
                        ui.separator();
                    }
                    if editor.has_contexts() {
                        state.context.ui(ui, editor, a);
                        ui.separator();
                    }
                    state.vias.ui(ui, editor, a);
                    ui.separator();
                    state.coactivation.ui(ui, editor, a);
                    ui.separator();
                    state.export.ui(ui, editor, a);
                });
            });
        egui::Panel::right("arm")
            .default_size(420.0)
            .show(ui, |ui| {
                state.arm.header_ui(ui, editor, recording, a);
                state.robot.ui(ui, editor, a);
                state.arm.view_ui(ui, editor, a);
            });
        egui::CentralPanel::default().show(ui, |ui| {
            ui.horizontal(|ui| {
                for (t, label) in [
                    (Tab::Plots, "Joint plots"),
                    (Tab::Demonstrations, "Demonstrations"),
                    (Tab::Analysis, "Analysis"),
                ] {
                    if ui.selectable_label(*tab == t, label).clicked() {
                        a.push(Action::ShowTab(t));
                    }
                }
                panels::analysis::progress_ui(ui, analysis.as_ref());
            });
            ui.separator();
            match tab {
                Tab::Plots => state.plots.ui(ui, editor, &state.plot, a),
                Tab::Demonstrations => state.demos.ui(ui, editor, a),
                Tab::Analysis => state.analysis.ui(ui, editor, analysis.as_ref(), a),
            }
        });
        actions
    }
}

/// A veil while files hover over the window.
fn drop_hint(ctx: &egui::Context) {
    let hovering = ctx.input(|i| i.raw.hovered_files.len());
    if hovering == 0 {
        return;
    }
    let rect = ctx.content_rect();
    let painter = ctx.layer_painter(egui::LayerId::new(
        egui::Order::Foreground,
        egui::Id::unique("drop hint"),
    ));
    painter.rect_filled(rect, 0.0, theme::DROP_VEIL);
    painter.text(
        rect.center(),
        egui::Align2::CENTER_CENTER,
        format!(
            "drop {hovering} file(s): demonstrations (CSV/JSON), a model, or a URDF with its meshes"
        ),
        egui::FontId::proportional(20.0),
        theme::DROP_TEXT,
    );
}

impl eframe::App for PrimosApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }

    fn auto_save_interval(&self) -> std::time::Duration {
        std::time::Duration::from_secs(5)
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        // the settings in force become the next run's, unless a model alone is on show
        self.state.settings = self.fit_settings();
        eframe::set_value(storage, eframe::APP_KEY, &self.state);
    }
}
