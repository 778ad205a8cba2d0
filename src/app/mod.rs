//! The editor (eframe/egui): load demonstrations, fit principal movements, move α with sliders,
//! see the mean, the principal movements, samples, the ±2σ band and the robot arm, export JSON.

pub mod analysis_panel;
pub mod files;
#[cfg(not(target_arch = "wasm32"))]
pub mod native;
mod robot_panel;
pub mod state;
pub mod view3d;
#[cfg(target_arch = "wasm32")]
pub mod web;

use std::sync::Arc;

use eframe::egui;
use egui_plot::{FilledArea, Line, Plot, PlotPoints, Points, VLine};
use serde::{Deserialize, Serialize};

use crate::math::conditioning::{DEFAULT_VIA_VARIANCE, ViaPoint};
use crate::math::rng::Rng;
use crate::render::geometry::robot_bounds;
use crate::render::{OrbitCamera, Polyline};
use crate::robot::panda::builtin_panda;
use state::{Editor, FitSettings};
use view3d::RobotView;

/// What survives a restart (eframe storage).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default)]
pub struct Persisted {
    pub settings: FitSettings,
    /// `None` until the user has a view of their own: then the robot is framed.
    pub camera: Option<OrbitCamera>,
    pub shown_joints: Vec<bool>,
    pub sample_count: usize,
    pub show_band: bool,
    pub show_promp_band: bool,
    pub show_demos: bool,
    pub looping: bool,
    /// Folders for `package://` URIs, one per line.
    pub package_paths: String,
    /// Time steps of exported trajectories.
    pub export_steps: usize,
}

impl Default for Persisted {
    fn default() -> Self {
        Self {
            settings: FitSettings::default(),
            camera: None,
            shown_joints: Vec::new(),
            sample_count: 10,
            show_band: true,
            show_promp_band: false,
            show_demos: true,
            looping: true,
            package_paths: String::new(),
            export_steps: state::STEPS,
        }
    }
}

/// The application: the editor state plus what only the UI needs.
pub struct PrimosApp {
    pub editor: Editor,
    pub prefs: Persisted,
    view: RobotView,
    pub playing: bool,
    /// Component whose ω̄ ± Ω_i is drawn in the plots.
    pub principal_shown: Option<usize>,
    /// A message for the user (bad file, singular conditioning…); the session stays as it was.
    pub message: Option<String>,
    rng: Rng,
    dragging_via: Option<usize>,
    /// The params-vs-NRMSE analysis, advanced one step per frame.
    pub analysis: Option<analysis_panel::AnalysisRun>,
    /// Files from async dialogs.
    pub inbox: files::Inbox,
    /// Component whose slider sweeps −3…3 by itself, and the sweep's clock.
    pub animating: Option<usize>,
    sweep_clock: f64,
    pub tab: Tab,
    /// Screen transform of each joint plot drawn in the last frame (DoF, transform): lets tests
    /// and tools click at a (time, value).
    pub plot_frames: Vec<(usize, egui_plot::PlotTransform)>,
    /// The title last set.
    pub title: String,
    /// Counts loads of data: a new count gives the plots fresh bounds.
    data_generation: u64,
    /// The "open" path field (native).
    pub path_input: String,
    /// The egui context of the last frame: async work (web dialogs, drops) wakes the UI with it.
    ctx: Option<egui::Context>,
}

/// What the central panel shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tab {
    Plots,
    Analysis,
}

/// Exports the trajectories file.
const EXPORT_SHORTCUT: egui::KeyboardShortcut =
    egui::KeyboardShortcut::new(egui::Modifiers::COMMAND, egui::Key::E);

/// Seconds of one sweep of an animated component (−3 → 3 → −3).
const SWEEP_PERIOD: f64 = 4.0;

const ACCENT: egui::Color32 = egui::Color32::from_rgb(31, 119, 180);
const BAND: egui::Color32 = egui::Color32::from_rgba_unmultiplied_const(31, 119, 180, 45);
const DEMO: egui::Color32 = egui::Color32::from_rgba_unmultiplied_const(150, 150, 150, 70);
const SAMPLE: egui::Color32 = egui::Color32::from_rgba_unmultiplied_const(255, 127, 14, 120);
const VIA: egui::Color32 = egui::Color32::from_rgb(214, 39, 40);

impl PrimosApp {
    /// The editor on the built-in Panda and pouring set.
    pub fn new(mut prefs: Persisted) -> Result<Self, String> {
        let (robot, _) = builtin_panda().map_err(|e| e.to_string())?;
        let mut startup_message = None;
        let editor = match Editor::builtin(robot.clone(), prefs.settings.clone()) {
            Ok(e) => e,
            Err(e) => {
                // settings stored by an older run that no longer fit: start on the defaults
                startup_message = Some(format!(
                    "the saved fit settings did not work ({e}); using the defaults"
                ));
                prefs.settings = FitSettings::default();
                Editor::builtin(robot.clone(), prefs.settings.clone()).map_err(|e| e.to_string())?
            }
        };
        let frame_request = prefs
            .camera
            .is_none()
            .then(|| robot_bounds(&robot, &robot.forward(&editor.robot_pose())));
        let camera = prefs.camera.unwrap_or_default();
        let mut view = RobotView::new(Arc::new(robot), camera);
        view.frame_request = frame_request;
        let mut app = Self {
            view,
            editor,
            prefs,
            playing: false,
            principal_shown: None,
            message: startup_message,
            rng: Rng::new(1),
            dragging_via: None,
            analysis: None,
            inbox: files::Inbox::default(),
            animating: None,
            sweep_clock: 0.0,
            tab: Tab::Plots,
            plot_frames: Vec::new(),
            title: String::new(),
            data_generation: 0,
            path_input: String::new(),
            ctx: None,
        };
        app.fix_joint_selection();
        Ok(app)
    }

    /// Creates the app inside eframe (installs the 3D renderer, restores settings).
    pub fn from_creation_context(
        cc: &eframe::CreationContext<'_>,
        sample_count: u32,
    ) -> Result<Self, String> {
        if let Some(rs) = cc.wgpu_render_state.as_ref() {
            view3d::install(rs, sample_count);
        }
        let prefs: Persisted = cc
            .storage
            .and_then(|s| eframe::get_value(s, eframe::APP_KEY))
            .unwrap_or_default();
        Self::new(prefs)
    }

    /// After new data or a model: the plots start afresh and indices into the old components
    /// or via-points are dropped.
    fn data_loaded(&mut self) {
        self.data_generation += 1;
        self.dragging_via = None;
        self.animating = None;
        self.principal_shown = None;
        self.fix_joint_selection();
    }

    fn fix_joint_selection(&mut self) {
        let d = self.editor.dofs();
        if self.prefs.shown_joints.len() != d {
            // a robot arm: every joint; motion capture (62 channels): the first six
            let shown = if d <= 8 { d } else { 6 };
            self.prefs.shown_joints = (0..d).map(|i| i < shown).collect();
        }
    }

    fn report(&mut self, r: Result<(), impl std::fmt::Display>) {
        if let Err(e) = r {
            self.message = Some(e.to_string());
        }
    }

    /// Refits after a settings change.
    pub fn apply_settings(&mut self, settings: FitSettings) {
        let r = self.editor.refit(None, settings.clone());
        match r {
            Ok(()) => self.prefs.settings = settings,
            Err(e) => self.message = Some(format!("could not fit with these settings: {e}")),
        }
    }

    /// Replaces the demonstrations (keeps the session when the files are bad).
    pub fn load_sources(&mut self, sources: &[crate::io::Source]) {
        match crate::io::dataset_from_sources(sources, None) {
            Ok(ds) => {
                self.analysis = None;
                let name = if sources.len() == 1 {
                    sources[0].file.clone()
                } else {
                    format!("{} files", sources.len())
                };
                match self
                    .editor
                    .refit(Some((ds, name)), self.prefs.settings.clone())
                {
                    Ok(()) => {
                        self.message = None;
                        self.data_loaded();
                    }
                    Err(e) => {
                        self.message = Some(format!("the demonstrations could not be fitted: {e}"))
                    }
                }
            }
            Err(e) => self.message = Some(e.to_string()),
        }
    }

    /// Loads a URDF with its meshes from memory (files picked together).
    pub fn load_robot(&mut self, urdf_name: &str, urdf: &str, meshes: crate::robot::MemoryMeshes) {
        match crate::robot::Robot::from_urdf(urdf_name, urdf, &meshes) {
            Ok((robot, warnings)) => {
                self.message = warnings_message(&warnings);
                self.install_robot(robot);
            }
            Err(e) => self.message = Some(e.to_string()),
        }
    }

    /// The built-in pouring set again.
    pub fn load_builtin_set(&mut self) {
        match crate::math::synthetic::pouring_dataset(crate::math::synthetic::POURING_DEMOS) {
            Ok(ds) => {
                let r = self.editor.refit(
                    Some((ds, "built-in pouring set".into())),
                    self.prefs.settings.clone(),
                );
                if r.is_ok() {
                    self.analysis = None;
                    self.data_loaded();
                }
                self.report(r);
            }
            Err(e) => self.message = Some(e.to_string()),
        }
    }

    fn menu_ui(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Built-in pouring set").clicked() {
                    ui.close();
                    self.load_builtin_set();
                }
                if ui.button("Open demonstrations…").clicked() {
                    ui.close();
                    self.pick_files("demonstrations (CSV, JSON)", &["csv", "json", "txt", "tsv"]);
                }
                #[cfg(not(target_arch = "wasm32"))]
                if ui.button("Open folder of demonstrations…").clicked() {
                    ui.close();
                    self.pick_folder();
                }
                if ui.button("Open model…").clicked() {
                    ui.close();
                    self.pick_files("primos model (JSON)", &["json"]);
                }
                ui.separator();
                if ui.button("Open robot (URDF and meshes)…").clicked() {
                    ui.close();
                    self.pick_files("URDF and meshes", &["urdf", "stl", "dae", "obj"]);
                }
                if ui.button("Built-in Panda").clicked() {
                    ui.close();
                    match builtin_panda() {
                        Ok((robot, _)) => self.install_robot(robot),
                        Err(e) => self.message = Some(e.to_string()),
                    }
                }
                ui.separator();
                if ui
                    .add(
                        egui::Button::new("Export trajectories…")
                            .shortcut_text(ui.ctx().format_shortcut(&EXPORT_SHORTCUT)),
                    )
                    .clicked()
                {
                    ui.close();
                    self.export_trajectories();
                }
                if ui.button("Export end-effector path…").clicked() {
                    ui.close();
                    self.export_end_effector();
                }
                if ui.button("Export model…").clicked() {
                    ui.close();
                    self.export_model();
                }
            });
            ui.menu_button("View", |ui| {
                if ui.button("Reset 3D view").clicked() {
                    self.frame_robot();
                    ui.close();
                }
                if ui.button("Joint plots").clicked() {
                    self.tab = Tab::Plots;
                    ui.close();
                }
                if ui.button("Analysis").clicked() {
                    self.tab = Tab::Analysis;
                    ui.close();
                }
            });
        });
    }

    /// The trajectories file (SPEC §9) with the chosen steps and duration.
    pub fn export_trajectories(&mut self) {
        self.export("trajectories.json", Editor::export_trajectories);
    }

    /// The end-effector paths with the chosen steps and duration.
    pub fn export_end_effector(&mut self) {
        self.export("end_effector.json", Editor::export_end_effector);
    }

    /// The model file.
    pub fn export_model(&mut self) {
        let text = crate::io::model_to_json(&self.editor.model);
        self.save_text("model.json", text);
    }

    fn export(
        &mut self,
        file: &str,
        make: fn(&Editor, usize, f64) -> Result<String, crate::math::MathError>,
    ) {
        match make(&self.editor, self.prefs.export_steps, self.editor.duration) {
            Ok(text) => self.save_text(file, text),
            Err(e) => self.message = Some(e.to_string()),
        }
    }

    fn export_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Export");
        ui.horizontal(|ui| {
            let l = ui.label("steps");
            ui.add(egui::DragValue::new(&mut self.prefs.export_steps).range(2..=100_000))
                .labelled_by(l.id);
            let l = ui.label("duration");
            duration_ui(ui, &mut self.editor.duration, l.id);
        });
        ui.horizontal_wrapped(|ui| {
            if ui
                .button("Trajectories")
                .on_hover_text("mean, current α, samples (SPEC §9)")
                .clicked()
            {
                self.export_trajectories();
            }
            if ui.button("End-effector path").clicked() {
                self.export_end_effector();
            }
            if ui.button("Model").clicked() {
                self.export_model();
            }
        });
    }

    fn install_robot(&mut self, robot: crate::robot::Robot) {
        self.editor.set_robot(robot.clone());
        self.view.set_robot(Arc::new(robot));
        self.frame_robot();
    }

    fn frame_robot(&mut self) {
        let robot = &self.view.robot;
        let poses = robot.forward(&self.editor.robot_pose());
        self.view.frame_request = Some(robot_bounds(robot, &poses));
    }

    /// Native: a path typed or pasted (where no file dialog is available, e.g. a bare X server).
    #[cfg(not(target_arch = "wasm32"))]
    fn open_path_ui(&mut self, ui: &mut egui::Ui) {
        let (open, enter) = ui
            .horizontal(|ui| {
                let l = ui.label("open");
                // right to left: the button keeps its size, the field takes what is left
                ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                    let open = ui.button("Open").clicked();
                    let edit = ui
                        .add(
                            egui::TextEdit::singleline(&mut self.path_input)
                                .hint_text("path: CSV/JSON files or folder, a model, a URDF")
                                .desired_width(f32::INFINITY),
                        )
                        .labelled_by(l.id);
                    let enter = edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                    (open, enter)
                })
                .inner
            })
            .inner;
        if (open || enter) && !self.path_input.trim().is_empty() {
            let path = std::path::PathBuf::from(self.path_input.trim());
            self.open_paths(&[path]);
        }
    }

    fn data_ui(&mut self, ui: &mut egui::Ui) {
        #[cfg(not(target_arch = "wasm32"))]
        self.open_path_ui(ui);
        let Some(dataset) = self.editor.dataset.as_ref() else {
            ui.label(format!("model: {}", self.editor.dataset_name));
            ui.weak(format!(
                "fitted on {} demonstrations; load demonstrations to refit or analyse",
                self.editor.model.demo_count()
            ));
            return;
        };
        egui::CollapsingHeader::new(format!("Demonstrations ({})", dataset.len()))
            .id_salt("demonstrations")
            .default_open(false)
            .show(ui, |ui| {
                ui.label(&self.editor.dataset_name);
                ui.weak("drop CSV/JSON files or a folder on the window to load others");
                egui::ScrollArea::vertical()
                    .id_salt("demo list")
                    .max_height(160.0)
                    .show(ui, |ui| {
                        for (i, d) in dataset.demos().iter().enumerate() {
                            if let Some(v) = self.editor.visible.get_mut(i) {
                                ui.checkbox(
                                    v,
                                    format!(
                                        "{} — {} frames, {:.2} s",
                                        d.name(),
                                        d.frames(),
                                        d.duration()
                                    ),
                                );
                            }
                        }
                    });
            });
    }

    fn fit_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Fit");
        if self.editor.dataset.is_none() {
            let s = &self.editor.settings;
            ui.weak(format!(
                "from the model file: n = {}, h = {:.5}, λ = {:.1e}, n_c = {}",
                s.basis,
                s.width.unwrap_or_default(),
                s.ridge,
                s.components
            ));
            self.explained_ui(ui);
            return;
        }
        let mut s = self.prefs.settings.clone();
        let max_components = (s.basis * self.editor.dofs()).min(40);
        let mut changed = false;
        egui::Grid::new("fit settings")
            .num_columns(2)
            .show(ui, |ui| {
                let l = ui.label("basis functions n");
                changed |= ui
                    .add(egui::DragValue::new(&mut s.basis).range(2..=80))
                    .labelled_by(l.id)
                    .changed();
                ui.end_row();
                let width_label = ui.label("width h");
                let mut custom = s.width.is_some();
                ui.horizontal(|ui| {
                    if ui.checkbox(&mut custom, "custom").changed() {
                        s.width = custom.then(|| crate::math::params::default_width(s.basis));
                        changed = true;
                    }
                    if let Some(w) = s.width.as_mut() {
                        changed |= ui
                            .add(egui::DragValue::new(w).speed(0.0005).range(1e-5..=1.0))
                            .labelled_by(width_label.id)
                            .changed();
                    } else {
                        ui.weak(format!(
                            "{:.5} (1/(n√(2n)))",
                            crate::math::params::default_width(s.basis)
                        ));
                    }
                });
                ui.end_row();
                ui.label("ridge λ");
                let mut exp = s.ridge.max(1e-12).log10();
                if ui
                    .add(
                        egui::Slider::new(&mut exp, -12.0..=0.0)
                            .text("log10 λ")
                            .step_by(0.5),
                    )
                    .changed()
                {
                    s.ridge = 10f64.powf(exp);
                    changed = true;
                }
                ui.end_row();
                let l = ui.label("components n_c");
                changed |= ui
                    .add(egui::DragValue::new(&mut s.components).range(1..=max_components.max(1)))
                    .labelled_by(l.id)
                    .changed();
                ui.end_row();
            });
        if changed {
            self.apply_settings(s);
        }
        self.explained_ui(ui);
    }

    /// Explained variance per component (bars) and cumulative (line).
    fn explained_ui(&mut self, ui: &mut egui::Ui) {
        let explained = &self.editor.explained;
        let total: f64 = explained.iter().sum();
        ui.label(format!(
            "explained variance: {:.1}% with {} components",
            100.0 * total,
            explained.len()
        ));
        let bars: Vec<egui_plot::Bar> = explained
            .iter()
            .enumerate()
            .map(|(i, &e)| egui_plot::Bar::new(i as f64 + 1.0, 100.0 * e).width(0.7))
            .collect();
        let mut cumulative = 0.0;
        let cum: PlotPoints = explained
            .iter()
            .enumerate()
            .map(|(i, &e)| {
                cumulative += e;
                [i as f64 + 1.0, 100.0 * cumulative]
            })
            .collect();
        Plot::new("explained variance")
            .height(90.0)
            .allow_drag(false)
            .allow_zoom(false)
            .allow_scroll(false)
            .show_axes([false, true])
            .include_y(0.0)
            .include_y(100.0)
            .show(ui, |pu| {
                pu.bar_chart(egui_plot::BarChart::new("per component %", bars).color(ACCENT));
                pu.line(Line::new("cumulative %", cum).color(egui::Color32::DARK_GRAY));
            });
    }

    fn sliders_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Principal movements α");
        ui.weak(if self.editor.vias.is_empty() {
            "standardized: 0 is the mean, ±3 covers the data"
        } else {
            "within the distribution conditioned on the via-points"
        });
        for i in 0..self.editor.sliders.len() {
            ui.horizontal(|ui| {
                let mut v = self.editor.sliders[i];
                let slider = egui::Slider::new(&mut v, -3.0..=3.0).text(format!("α{}", i + 1));
                if ui.add(slider).changed() {
                    if self.animating == Some(i) {
                        self.animating = None;
                    }
                    let r = self.editor.set_slider(i, v);
                    self.report(r);
                }
                let sweeping = self.animating == Some(i);
                if ui
                    .selectable_label(sweeping, "sweep")
                    .on_hover_text("animate this component from −3 to 3")
                    .clicked()
                {
                    self.toggle_sweep(i);
                }
                let shown = self.principal_shown == Some(i);
                if ui
                    .selectable_label(shown, "show")
                    .on_hover_text("draw ω̄ ± Ω_i in the plots")
                    .clicked()
                {
                    self.principal_shown = if shown { None } else { Some(i) };
                }
            });
        }
        ui.horizontal(|ui| {
            if ui.button("Reset to mean").on_hover_text("R").clicked() {
                self.animating = None;
                let r = self.editor.reset_sliders();
                self.report(r);
            }
            if ui
                .button("Sample")
                .on_hover_text("draw α from N(μ_α, Σ_α)")
                .clicked()
            {
                let r = self.editor.sample_sliders(&mut self.rng);
                self.report(r);
            }
        });
        ui.horizontal(|ui| {
            let l = ui.label("samples");
            ui.add(egui::DragValue::new(&mut self.prefs.sample_count).range(0..=200))
                .labelled_by(l.id);
            if ui.button("Draw").clicked() {
                let seed = self.rng.next_u64();
                let r = self.editor.draw_samples(self.prefs.sample_count, seed);
                self.report(r);
            }
            if ui.button("Clear").clicked() {
                self.editor.clear_samples();
            }
        });
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.prefs.show_band, "±2σ band");
            if self.editor.promp_band.is_some() {
                ui.checkbox(&mut self.prefs.show_promp_band, "ProMP ±2σ");
            }
            ui.checkbox(&mut self.prefs.show_demos, "demonstrations");
        });
    }

    fn vias_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Via-points");
        if self.editor.vias.is_empty() {
            ui.weak("click a joint's plot to add one");
        }
        let mut remove = None;
        for (i, v) in self.editor.vias.iter().enumerate() {
            ui.horizontal(|ui| {
                let (dof, value) = v.values.first().copied().unwrap_or((0, 0.0));
                let name = self
                    .editor
                    .dof_names()
                    .get(dof)
                    .cloned()
                    .unwrap_or_default();
                ui.label(format!(
                    "{name} = {value:.3} at z = {:.2} (σ = {:.1e})",
                    v.phase,
                    v.variance.sqrt()
                ));
                if ui.small_button("delete").clicked() {
                    remove = Some(i);
                }
            });
        }
        if let Some(i) = remove {
            let r = self.editor.remove_via(i);
            self.report(r);
        }
    }

    fn playback_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            if ui
                .button(if self.playing { "Pause" } else { "Play" })
                .on_hover_text("space")
                .clicked()
            {
                self.playing = !self.playing;
            }
            ui.add(egui::Slider::new(&mut self.editor.phase, 0.0..=1.0).text("phase"));
            let l = ui.label("duration");
            duration_ui(ui, &mut self.editor.duration, l.id);
            ui.checkbox(&mut self.prefs.looping, "loop");
            ui.separator();
            ui.label("joints:");
            let names = self.editor.dof_names().to_vec();
            egui::ScrollArea::horizontal().show(ui, |ui| {
                for (i, n) in names.iter().enumerate() {
                    if let Some(s) = self.prefs.shown_joints.get_mut(i) {
                        ui.toggle_value(s, n);
                    }
                }
            });
        });
    }

    fn plots_ui(&mut self, ui: &mut egui::Ui) {
        let shown: Vec<usize> = (0..self.editor.dofs())
            .filter(|&i| self.prefs.shown_joints.get(i).copied().unwrap_or(false))
            .collect();
        if shown.is_empty() {
            ui.weak("no joint selected: pick some below");
            return;
        }
        let previous = std::mem::take(&mut self.plot_frames);
        if let Some(c) = self.principal_shown {
            self.editor.prepare_principal(c);
        }
        let height = (ui.available_height() / shown.len() as f32 - 6.0).max(60.0);
        let t = self.editor.times().to_vec();
        let scale = self.editor.duration / t.last().copied().unwrap_or(1.0).max(1e-9);
        let xs: Vec<f64> = t.iter().map(|x| x * scale).collect();
        let now = self.editor.phase * self.editor.duration;
        egui::ScrollArea::vertical().show(ui, |ui| {
            for &d in &shown {
                let name = self.editor.dof_names()[d].clone();
                let col = |m: &nalgebra::DMatrix<f64>| -> Vec<f64> {
                    m.column(d).iter().copied().collect()
                };
                let press_on_via =
                    previous
                        .iter()
                        .find(|(dd, _)| *dd == d)
                        .is_some_and(|(_, tr)| {
                            ui.input(|i| i.pointer.press_origin())
                                .and_then(|pos| self.via_at(d, tr, pos))
                                .is_some()
                        });
                let current = col(&self.editor.current);
                let (mean, sd) = (col(&self.editor.band.0), col(&self.editor.band.1));
                let response = Plot::new(("joint plot", d, self.data_generation))
                    .height(height)
                    .y_axis_label(name.clone())
                    .link_axis(egui::Id::unique("joint plots"), [true, false])
                    .link_cursor(egui::Id::unique("joint plots"), [true, false])
                    .allow_drag(self.dragging_via.is_none() && !press_on_via)
                    .show(ui, |pu| {
                        if self.prefs.show_demos
                            && let Some(dataset) = self.editor.dataset.as_ref()
                        {
                            for (i, demo) in dataset.demos().iter().enumerate() {
                                if !self.editor.visible.get(i).copied().unwrap_or(false) {
                                    continue;
                                }
                                let dt = demo.t();
                                let span = (dt[dt.len() - 1] - dt[0]).max(1e-12);
                                let column = demo.q().column(d);
                                let pts: PlotPoints = thinned(dt.len(), FAINT_POINTS)
                                    .map(|k| {
                                        [(dt[k] - dt[0]) / span * self.editor.duration, column[k]]
                                    })
                                    .collect();
                                pu.line(Line::new("demonstrations", pts).color(DEMO).width(1.0));
                            }
                        }
                        if self.prefs.show_promp_band
                            && let Some((pm, ps)) = self.editor.promp_band.as_ref()
                        {
                            let (pm, ps) = (col(pm), col(ps));
                            let (lo, hi) = two_sigma(&pm, &ps);
                            pu.line(
                                Line::new("ProMP ±2σ", series(&xs, lo))
                                    .color(egui::Color32::GRAY)
                                    .style(egui_plot::LineStyle::dashed_dense()),
                            );
                            pu.line(
                                Line::new("ProMP ±2σ", series(&xs, hi))
                                    .color(egui::Color32::GRAY)
                                    .style(egui_plot::LineStyle::dashed_dense()),
                            );
                        }
                        if self.prefs.show_band {
                            let (lo, hi) = two_sigma(&mean, &sd);
                            pu.add(
                                FilledArea::new("Pro-PriMos ±2σ", &xs, &lo, &hi).fill_color(BAND),
                            );
                        }
                        for s in &self.editor.samples {
                            let column = s.column(d);
                            let pts: PlotPoints = thinned(xs.len(), FAINT_POINTS)
                                .map(|k| [xs[k], column[k]])
                                .collect();
                            pu.line(Line::new("samples", pts).color(SAMPLE).width(1.0));
                        }
                        pu.line(
                            Line::new("mean", series(&xs, mean.iter().copied()))
                                .color(egui::Color32::DARK_GRAY)
                                .style(egui_plot::LineStyle::dashed_loose()),
                        );
                        if let Some((plus, minus)) =
                            self.principal_shown.and_then(|c| self.editor.principal(c))
                        {
                            for (label, ys) in [("ω̄ + Ω_i", col(plus)), ("ω̄ − Ω_i", col(minus))]
                            {
                                pu.line(
                                    Line::new(label, series(&xs, ys))
                                        .color(egui::Color32::from_rgb(148, 103, 189)),
                                );
                            }
                        }
                        pu.line(
                            Line::new("current α", series(&xs, current.iter().copied()))
                                .color(ACCENT)
                                .width(2.5),
                        );
                        pu.vline(
                            VLine::new("playback", now).color(egui::Color32::from_rgb(44, 160, 44)),
                        );
                        let vias: Vec<[f64; 2]> = self
                            .editor
                            .vias
                            .iter()
                            .filter_map(|v| {
                                v.values
                                    .iter()
                                    .find(|(dd, _)| *dd == d)
                                    .map(|(_, y)| [v.phase * self.editor.duration, *y])
                            })
                            .collect();
                        if !vias.is_empty() {
                            pu.points(Points::new("via-points", vias).radius(5.0).color(VIA));
                        }
                        (
                            *pu.transform(),
                            pu.pointer_coordinate(),
                            pu.response().clicked(),
                            pu.response().drag_started(),
                            pu.response().dragged(),
                            pu.response().drag_stopped(),
                        )
                    });
                let (transform, pointer, clicked, drag_start, dragged, drag_stop) = response.inner;
                self.plot_frames.push((d, transform));
                if drag_stop {
                    self.dragging_via = None;
                }
                let Some(p) = pointer else { continue };
                let phase = (p.x / self.editor.duration).clamp(0.0, 1.0);
                let near = ui
                    .input(|i| i.pointer.latest_pos())
                    .and_then(|pos| self.via_at(d, &transform, pos));
                if drag_start {
                    self.dragging_via = ui
                        .input(|i| i.pointer.press_origin())
                        .and_then(|pos| self.via_at(d, &transform, pos));
                }
                if dragged && let Some(i) = self.dragging_via {
                    let r = self.editor.move_via(i, phase, p.y);
                    self.report(r);
                }
                if clicked && near.is_none() {
                    let r = ViaPoint::new(phase, vec![(d, p.y)], DEFAULT_VIA_VARIANCE)
                        .map_err(|e| e.to_string())
                        .and_then(|v| self.editor.add_via(v).map_err(|e| e.to_string()));
                    if let Err(e) = r {
                        self.message = Some(format!("via-point on {name}: {e}"));
                    }
                }
            }
        });
    }

    /// The via-point of DoF `d` drawn within a few pixels of `pos`, if any.
    fn via_at(&self, d: usize, tr: &egui_plot::PlotTransform, pos: egui::Pos2) -> Option<usize> {
        const HIT_PIXELS: f32 = 10.0;
        self.editor.vias.iter().position(|v| {
            v.values.iter().any(|(dd, y)| {
                let at = egui_plot::PlotPoint::new(v.phase * self.editor.duration, *y);
                *dd == d && tr.position_from_point(&at).distance(pos) < HIT_PIXELS
            })
        })
    }

    /// Sample paths drawn in 3D (more would hide the arm).
    const SHOWN_SAMPLE_PATHS: usize = 20;

    fn view_ui(&mut self, ui: &mut egui::Ui) {
        let q = self.editor.robot_pose();
        let mut paths = Vec::with_capacity(1 + Self::SHOWN_SAMPLE_PATHS);
        paths.push(Polyline {
            points: self.editor.ee_current.clone(),
            color: [0.12, 0.47, 0.71, 1.0],
        });
        for p in self.editor.ee_samples.iter().take(Self::SHOWN_SAMPLE_PATHS) {
            paths.push(Polyline {
                points: p.clone(),
                color: [1.0, 0.5, 0.05, 0.6],
            });
        }
        ui.horizontal(|ui| {
            ui.strong(&self.view.robot.name);
            ui.weak("drag: turn · right-drag: pan · scroll: zoom");
            if ui.small_button("reset view").clicked() {
                self.frame_robot();
            }
        });
        self.robot_ui(ui);
        self.view.ui(ui, &q, paths);
    }

    /// Advances the playback phase and a component sweep by the frame time.
    fn animate(&mut self, ctx: &egui::Context) {
        let dt = ctx.input(|i| i.stable_dt).min(0.1) as f64;
        if self.playing {
            self.editor.phase += dt / self.editor.duration.max(1e-3);
            if self.editor.phase > 1.0 {
                if self.prefs.looping {
                    self.editor.phase -= self.editor.phase.floor();
                } else {
                    self.editor.phase = 1.0;
                    self.playing = false;
                }
            }
            ctx.request_repaint();
        }
        if let Some(c) = self.animating {
            if c >= self.editor.sliders.len() {
                self.animating = None;
                return;
            }
            self.sweep_clock += dt;
            let value = 3.0 * (std::f64::consts::TAU * self.sweep_clock / SWEEP_PERIOD).sin();
            let r = self.editor.set_slider(c, value);
            self.report(r);
            ctx.request_repaint();
        }
    }

    /// Starts or stops the sweep of component `c`.
    pub fn toggle_sweep(&mut self, c: usize) {
        if self.animating == Some(c) {
            self.animating = None;
        } else {
            self.animating = Some(c);
            // start from the slider's value so the sweep does not jump
            let s = self.editor.sliders.get(c).copied().unwrap_or(0.0);
            self.sweep_clock =
                (s / 3.0).clamp(-1.0, 1.0).asin() * SWEEP_PERIOD / std::f64::consts::TAU;
        }
    }

    /// One frame of the whole editor (also what the UI tests drive).
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        if self.ctx.is_none() {
            self.ctx = Some(ctx.clone());
        }
        self.take_dropped_files(&ctx);
        self.take_inbox();
        if !ctx.egui_wants_keyboard_input() {
            if ctx.input(|i| i.key_pressed(egui::Key::Space)) {
                self.playing = !self.playing;
            }
            if ctx.input(|i| i.key_pressed(egui::Key::R) && !i.modifiers.command) {
                self.animating = None;
                let r = self.editor.reset_sliders();
                self.report(r);
            }
        }
        if ctx.input_mut(|i| i.consume_shortcut(&EXPORT_SHORTCUT)) {
            self.export_trajectories();
        }
        self.update_title(&ctx);
        self.animate(&ctx);
        self.advance_analysis(&ctx);
        egui::Panel::top("menu").show(ui, |ui| self.menu_ui(ui));
        if let Some(msg) = self.message.clone() {
            egui::Panel::top("message").show(ui, |ui| {
                ui.horizontal(|ui| {
                    ui.colored_label(egui::Color32::from_rgb(200, 60, 40), msg);
                    if ui.small_button("dismiss").clicked() {
                        self.message = None;
                    }
                });
            });
        }
        egui::Panel::bottom("playback").show(ui, |ui| self.playback_ui(ui));
        egui::Panel::left("controls")
            .default_size(320.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    self.data_ui(ui);
                    ui.separator();
                    self.fit_ui(ui);
                    ui.separator();
                    self.sliders_ui(ui);
                    ui.separator();
                    self.vias_ui(ui);
                    ui.separator();
                    self.export_ui(ui);
                });
            });
        egui::Panel::right("arm")
            .default_size(420.0)
            .show(ui, |ui| self.view_ui(ui));
        egui::CentralPanel::default().show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.selectable_value(&mut self.tab, Tab::Plots, "Joint plots");
                ui.selectable_value(&mut self.tab, Tab::Analysis, "Analysis");
                if let Some(run) = &self.analysis
                    && run.running()
                {
                    ui.spinner();
                    ui.weak(format!(
                        "analysis {}/{}",
                        run.job.done_steps(),
                        run.job.total_steps()
                    ));
                }
            });
            ui.separator();
            match self.tab {
                Tab::Plots => self.plots_ui(ui),
                Tab::Analysis => self.analysis_ui(ui),
            }
        });
        self.drop_hint(&ctx);
    }

    /// The window (or browser tab) title names what is loaded.
    fn update_title(&mut self, ctx: &egui::Context) {
        let title = format!("primos — {}", self.editor.dataset_name);
        if self.title != title {
            #[cfg(target_arch = "wasm32")]
            web::set_title(&title);
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.title = title;
        }
    }

    /// A veil while files hover over the window.
    fn drop_hint(&self, ctx: &egui::Context) {
        let hovering = ctx.input(|i| i.raw.hovered_files.len());
        if hovering == 0 {
            return;
        }
        let rect = ctx.content_rect();
        let painter = ctx.layer_painter(egui::LayerId::new(
            egui::Order::Foreground,
            egui::Id::unique("drop hint"),
        ));
        painter.rect_filled(rect, 0.0, egui::Color32::from_black_alpha(160));
        painter.text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            format!(
                "drop {hovering} file(s): demonstrations (CSV/JSON), a model, or a URDF with its meshes"
            ),
            egui::FontId::proportional(20.0),
            egui::Color32::WHITE,
        );
    }
}

/// The mesh warnings of a robot as one message (`None` when there are none).
fn warnings_message(warnings: &[crate::robot::Warning]) -> Option<String> {
    (!warnings.is_empty()).then(|| {
        warnings
            .iter()
            .map(|w| w.0.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    })
}

/// The duration of the movement (time modulation), labelled by `label`.
fn duration_ui(ui: &mut egui::Ui, duration: &mut f64, label: egui::Id) {
    ui.add(
        egui::DragValue::new(duration)
            .speed(0.05)
            .range(0.1..=600.0)
            .max_decimals(2)
            .suffix(" s"),
    )
    .labelled_by(label);
}

/// Points drawn per faint line (a demonstration, a sample): enough for a smooth curve at plot
/// widths, few enough that 18 demonstrations and 50 samples in 6 plots stay within a frame.
const FAINT_POINTS: usize = 100;

/// Indices 0..n thinned to about `max`, always keeping the first and the last.
fn thinned(n: usize, max: usize) -> impl Iterator<Item = usize> {
    let stride = n.div_ceil(max.max(2)).max(1);
    (0..n)
        .step_by(stride)
        .chain((n > 0 && !(n - 1).is_multiple_of(stride)).then(|| n - 1))
}

/// Plot points from x values and y values.
fn series<'a>(xs: &[f64], ys: impl IntoIterator<Item = f64>) -> PlotPoints<'a> {
    xs.iter().copied().zip(ys).map(|(x, y)| [x, y]).collect()
}

/// Mean ∓ 2σ.
fn two_sigma(mean: &[f64], sd: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let lo = mean.iter().zip(sd).map(|(m, s)| m - 2.0 * s).collect();
    let hi = mean.iter().zip(sd).map(|(m, s)| m + 2.0 * s).collect();
    (lo, hi)
}

impl eframe::App for PrimosApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }

    fn auto_save_interval(&self) -> std::time::Duration {
        std::time::Duration::from_secs(5)
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        self.prefs.camera = Some(self.view.camera);
        eframe::set_value(storage, eframe::APP_KEY, &self.prefs);
    }
}

#[cfg(test)]
mod tests {
    use super::thinned;

    #[test]
    fn thinning_keeps_both_ends_and_caps_the_count() {
        assert_eq!(thinned(5, 100).collect::<Vec<_>>(), vec![0, 1, 2, 3, 4]);
        assert_eq!(thinned(10, 4).collect::<Vec<_>>(), vec![0, 3, 6, 9]);
        assert_eq!(thinned(11, 4).collect::<Vec<_>>(), vec![0, 3, 6, 9, 10]);
        let long: Vec<usize> = thinned(600, 100).collect();
        assert!(long.len() <= 101 && long[0] == 0 && *long.last().unwrap() == 599);
        assert_eq!(thinned(0, 10).count(), 0);
        assert_eq!(thinned(1, 10).collect::<Vec<_>>(), vec![0]);
    }
}
