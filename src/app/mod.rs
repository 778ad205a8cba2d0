//! The editor (eframe/egui): load demonstrations, fit principal movements, move α with sliders,
//! see the mean, the principal movements, samples, the ±2σ band and the robot arm, export JSON.

pub mod state;
pub mod view3d;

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
}

const ACCENT: egui::Color32 = egui::Color32::from_rgb(31, 119, 180);
const BAND: egui::Color32 = egui::Color32::from_rgba_unmultiplied_const(31, 119, 180, 45);
const DEMO: egui::Color32 = egui::Color32::from_rgba_unmultiplied_const(150, 150, 150, 70);
const SAMPLE: egui::Color32 = egui::Color32::from_rgba_unmultiplied_const(255, 127, 14, 120);
const VIA: egui::Color32 = egui::Color32::from_rgb(214, 39, 40);

impl PrimosApp {
    /// The editor on the built-in Panda and pouring set.
    pub fn new(prefs: Persisted) -> Result<Self, String> {
        let (robot, _) = builtin_panda().map_err(|e| e.to_string())?;
        let editor =
            Editor::builtin(robot.clone(), prefs.settings.clone()).map_err(|e| e.to_string())?;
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
            message: None,
            rng: Rng::new(1),
            dragging_via: None,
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
                        self.fix_joint_selection();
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

    fn menu_ui(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Built-in pouring set").clicked() {
                    match crate::math::synthetic::pouring_dataset(
                        crate::math::synthetic::POURING_DEMOS,
                    ) {
                        Ok(ds) => {
                            let r = self.editor.refit(
                                Some((ds, "built-in pouring set".into())),
                                self.prefs.settings.clone(),
                            );
                            self.report(r);
                            self.fix_joint_selection();
                        }
                        Err(e) => self.message = Some(e.to_string()),
                    }
                    ui.close();
                }
                #[cfg(not(target_arch = "wasm32"))]
                {
                    if ui.button("Open demonstrations…").clicked() {
                        ui.close();
                        if let Some(files) = rfd::FileDialog::new()
                            .add_filter("demonstrations", &["csv", "json"])
                            .pick_files()
                        {
                            self.open_paths(&files);
                        }
                    }
                    if ui.button("Open robot (URDF and meshes)…").clicked() {
                        ui.close();
                        if let Some(files) = rfd::FileDialog::new()
                            .add_filter("URDF and meshes", &["urdf", "stl", "dae", "obj"])
                            .pick_files()
                        {
                            self.open_robot_paths(&files);
                        }
                    }
                    ui.separator();
                    if ui.button("Export trajectories…").clicked() {
                        ui.close();
                        match self
                            .editor
                            .export_trajectories(crate::app::state::STEPS, self.editor.duration)
                        {
                            Ok(text) => self.save_text("trajectories.json", &text),
                            Err(e) => self.message = Some(e.to_string()),
                        }
                    }
                    if ui.button("Export model…").clicked() {
                        ui.close();
                        let text = crate::io::model_to_json(&self.editor.model);
                        self.save_text("model.json", &text);
                    }
                }
            });
            ui.menu_button("View", |ui| {
                if ui.button("Reset 3D view").clicked() {
                    self.frame_robot();
                    ui.close();
                }
            });
        });
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn open_paths(&mut self, paths: &[std::path::PathBuf]) {
        let sources: Result<Vec<_>, _> = crate::io::files::expand_paths(paths)
            .and_then(|p| p.iter().map(|f| crate::io::files::read_source(f)).collect());
        match sources {
            Ok(s) => self.load_sources(&s),
            Err(e) => self.message = Some(e.to_string()),
        }
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn open_robot_paths(&mut self, paths: &[std::path::PathBuf]) {
        let Some(urdf) = paths.iter().find(|p| {
            p.extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("urdf"))
        }) else {
            self.message = Some(
                "pick a .urdf file (and its meshes, or keep them where its package:// paths point)"
                    .into(),
            );
            return;
        };
        match crate::robot::load_urdf_file(urdf, &[]) {
            Ok((robot, warnings)) if warnings.is_empty() || paths.len() == 1 => {
                self.message = warnings_message(&warnings);
                self.install_robot(robot);
            }
            Ok(_) | Err(_) => {
                // resolve the meshes among the files picked together, by file name
                let mut meshes = crate::robot::MemoryMeshes::default();
                for p in paths {
                    if let (Some(name), Ok(bytes)) =
                        (p.file_name().and_then(|n| n.to_str()), std::fs::read(p))
                    {
                        meshes.files.insert(name.to_string(), bytes);
                    }
                }
                match std::fs::read_to_string(urdf) {
                    Ok(text) => self.load_robot(&urdf.display().to_string(), &text, meshes),
                    Err(e) => {
                        self.message = Some(format!("{}: cannot read it: {e}", urdf.display()))
                    }
                }
            }
        }
    }

    fn install_robot(&mut self, robot: crate::robot::Robot) {
        self.editor.set_robot(robot.clone());
        self.view.set_robot(Arc::new(robot));
        self.frame_robot();
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn save_text(&mut self, default_name: &str, text: &str) {
        if let Some(path) = rfd::FileDialog::new()
            .set_file_name(default_name)
            .save_file()
        {
            let r = crate::io::files::write_text(&path, text);
            self.report(r);
        }
    }

    fn frame_robot(&mut self) {
        let robot = &self.view.robot;
        let poses = robot.forward(&self.editor.robot_pose());
        self.view.frame_request = Some(robot_bounds(robot, &poses));
    }

    fn data_ui(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new(format!("Demonstrations ({})", self.editor.dataset.len()))
            .default_open(false)
            .show(ui, |ui| {
                ui.label(&self.editor.dataset_name);
                egui::ScrollArea::vertical()
                    .max_height(160.0)
                    .show(ui, |ui| {
                        let demos = self.editor.dataset.demos();
                        for (i, d) in demos.iter().enumerate() {
                            let mut v = self.editor.visible[i];
                            if ui
                                .checkbox(
                                    &mut v,
                                    format!(
                                        "{} — {} frames, {:.2} s",
                                        d.name(),
                                        d.frames(),
                                        d.duration()
                                    ),
                                )
                                .changed()
                            {
                                self.editor.visible[i] = v;
                            }
                        }
                    });
            });
    }

    fn fit_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Fit");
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
                    let r = self.editor.set_slider(i, v);
                    self.report(r);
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
            if ui.button("Reset to mean").clicked() {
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
                self.editor.samples.clear();
            }
        });
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.prefs.show_band, "±2σ band");
            ui.checkbox(&mut self.prefs.show_promp_band, "ProMP ±2σ");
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
                    .dataset
                    .dofs()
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
            ui.add(
                egui::DragValue::new(&mut self.editor.duration)
                    .speed(0.05)
                    .range(0.1..=600.0)
                    .suffix(" s"),
            )
            .labelled_by(l.id);
            ui.checkbox(&mut self.prefs.looping, "loop");
            ui.separator();
            ui.label("joints:");
            let names = self.editor.dataset.dofs().to_vec();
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
        let height = (ui.available_height() / shown.len() as f32 - 6.0).max(60.0);
        let t = self.editor.times().to_vec();
        let scale = self.editor.duration / t.last().copied().unwrap_or(1.0).max(1e-9);
        let xs: Vec<f64> = t.iter().map(|x| x * scale).collect();
        let now = self.editor.phase * self.editor.duration;
        egui::ScrollArea::vertical().show(ui, |ui| {
            for &d in &shown {
                let name = self.editor.dataset.dofs()[d].clone();
                let col = |m: &nalgebra::DMatrix<f64>| -> Vec<f64> {
                    m.column(d).iter().copied().collect()
                };
                let current = col(&self.editor.current);
                let (mean, sd) = (col(&self.editor.band.0), col(&self.editor.band.1));
                let response = Plot::new(("joint plot", d))
                    .height(height)
                    .y_axis_label(name.clone())
                    .link_axis(egui::Id::unique("joint plots"), [true, false])
                    .link_cursor(egui::Id::unique("joint plots"), [true, false])
                    .allow_drag(self.dragging_via.is_none())
                    .show(ui, |pu| {
                        if self.prefs.show_demos {
                            for (i, demo) in self.editor.dataset.demos().iter().enumerate() {
                                if !self.editor.visible[i] {
                                    continue;
                                }
                                let dt = demo.t();
                                let span = (dt[dt.len() - 1] - dt[0]).max(1e-12);
                                let pts: PlotPoints = dt
                                    .iter()
                                    .zip(demo.q().column(d).iter())
                                    .map(|(&tk, &v)| {
                                        [(tk - dt[0]) / span * self.editor.duration, v]
                                    })
                                    .collect();
                                pu.line(Line::new("demonstrations", pts).color(DEMO).width(1.0));
                            }
                        }
                        if self.prefs.show_promp_band {
                            let (pm, ps) = (
                                col(&self.editor.promp_band.0),
                                col(&self.editor.promp_band.1),
                            );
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
                            pu.line(
                                Line::new("samples", series(&xs, s.column(d).iter().copied()))
                                    .color(SAMPLE)
                                    .width(1.0),
                            );
                        }
                        pu.line(
                            Line::new("mean", series(&xs, mean.iter().copied()))
                                .color(egui::Color32::DARK_GRAY)
                                .style(egui_plot::LineStyle::dashed_loose()),
                        );
                        if let Some(c) = self.principal_shown
                            && let Some(pc) = self.principal_curves(c, d)
                        {
                            for (label, ys) in [("ω̄ + Ω_i", pc.0), ("ω̄ − Ω_i", pc.1)] {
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
                            pu.pointer_coordinate(),
                            pu.response().clicked(),
                            pu.response().drag_started(),
                            pu.response().dragged(),
                            pu.response().drag_stopped(),
                        )
                    });
                let (pointer, clicked, drag_start, dragged, drag_stop) = response.inner;
                let Some(p) = pointer else { continue };
                let phase = (p.x / self.editor.duration).clamp(0.0, 1.0);
                let near = self.editor.vias.iter().position(|v| {
                    v.values.iter().any(|(dd, y)| {
                        *dd == d
                            && (v.phase - phase).abs() < 0.02
                            && (y - p.y).abs() < 0.05 * (1.0 + y.abs())
                    })
                });
                if drag_start && let Some(i) = near {
                    self.dragging_via = Some(i);
                }
                if dragged && let Some(i) = self.dragging_via {
                    let r = self.editor.move_via(i, phase, p.y);
                    self.report(r);
                }
                if drag_stop {
                    self.dragging_via = None;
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

    /// ω̄ ± Ω_c for DoF d on the editor's grid.
    fn principal_curves(&self, c: usize, d: usize) -> Option<(Vec<f64>, Vec<f64>)> {
        let m = &self.editor.model;
        let omega = m.components().column(c).into_owned();
        let synth = m.synthesizer(&crate::math::basis::uniform_phases(state::STEPS));
        let plus = synth.trajectory(&(m.mean_weights() + &omega)).ok()?;
        let minus = synth.trajectory(&(m.mean_weights() - &omega)).ok()?;
        Some((
            plus.column(d).iter().copied().collect(),
            minus.column(d).iter().copied().collect(),
        ))
    }

    fn view_ui(&mut self, ui: &mut egui::Ui) {
        let q = self.editor.robot_pose();
        let mut paths = vec![Polyline {
            points: self.editor.end_effector_path(&self.editor.current),
            color: [0.12, 0.47, 0.71, 1.0],
        }];
        for s in self.editor.samples.iter().take(20) {
            paths.push(Polyline {
                points: self.editor.end_effector_path(s),
                color: [1.0, 0.5, 0.05, 0.6],
            });
        }
        let mapped = self.editor.mapping.iter().filter(|m| m.is_some()).count();
        ui.horizontal(|ui| {
            ui.label(format!(
                "{} — {mapped} of {} DoFs drive joints",
                self.view.robot.name,
                self.editor.dofs()
            ));
            if ui.small_button("reset view").clicked() {
                self.frame_robot();
            }
        });
        self.view.ui(ui, &q, paths);
    }

    /// One frame of the whole editor (also what the UI tests drive).
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        if ctx.input(|i| i.key_pressed(egui::Key::Space)) {
            self.playing = !self.playing;
        }
        if ctx.input(|i| i.key_pressed(egui::Key::R)) {
            let r = self.editor.reset_sliders();
            self.report(r);
        }
        if self.playing {
            let dt = ctx.input(|i| i.stable_dt).min(0.1) as f64;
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
                });
            });
        egui::Panel::right("arm")
            .default_size(420.0)
            .show(ui, |ui| self.view_ui(ui));
        egui::CentralPanel::default().show(ui, |ui| self.plots_ui(ui));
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

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        self.prefs.camera = Some(self.view.camera);
        eframe::set_value(storage, eframe::APP_KEY, &self.prefs);
    }
}

/// Opens the editor window (native).
#[cfg(not(target_arch = "wasm32"))]
pub fn run_native() -> eframe::Result {
    const SAMPLES: u16 = 4;
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1400.0, 860.0])
            .with_title("primos — principal movements"),
        depth_buffer: 32,
        multisampling: SAMPLES,
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    eframe::run_native(
        "primos",
        options,
        Box::new(|cc| {
            PrimosApp::from_creation_context(cc, SAMPLES as u32)
                .map(|a| Box::new(a) as Box<dyn eframe::App>)
                .map_err(|e| e.into())
        }),
    )
}
