//! The editor's native window: what `primos editor` opens, with files, a robot and samples from
//! the command line, and a screenshot mode that writes a PNG of the window and quits.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use eframe::egui;

use crate::action::Action;
use crate::{PrimosApp, State};

/// What to open the editor with.
#[derive(Debug, Clone, PartialEq)]
pub struct Launch {
    /// Demonstrations (files, folders) or one saved model.
    pub files: Vec<PathBuf>,
    pub urdf: Option<PathBuf>,
    pub package_paths: Vec<PathBuf>,
    /// Samples drawn at start (seed 1).
    pub samples: Option<usize>,
    /// Write a PNG of the window once it has drawn, then quit (stored settings are not used).
    pub screenshot: Option<PathBuf>,
    /// Window size (logical pixels).
    pub size: [f32; 2],
    /// The LeRobot and bag readers' choices (`--lerobot-key`, `--episodes`, `--task`, `--topic`)
    /// for every dataset the session opens.
    pub read_options: primos_io::ReadOptions,
    /// Three context columns that are a world position (x, y, z): the 3D view's target.
    pub context_position: Option<Vec<String>>,
    /// The robot base's position in the contexts' frame (`--context-origin`; by default estimated
    /// from the demonstrations).
    pub context_origin: Option<[f64; 3]>,
    /// The data's units on the robot's joints (`--units`: one for every DoF, or `DOF=UNIT,…`),
    /// over what the data's recorder says.
    pub units: Option<String>,
}

impl Default for Launch {
    fn default() -> Self {
        Self {
            files: Vec::new(),
            urdf: None,
            package_paths: Vec::new(),
            samples: None,
            screenshot: None,
            size: [1400.0, 860.0],
            read_options: primos_io::ReadOptions::default(),
            context_position: None,
            units: None,
            context_origin: None,
        }
    }
}

/// Frames drawn before the screenshot (layout, plots and the 3D view settle).
const SETTLE_FRAMES: u32 = 12;

/// The screenshot's progress.
struct Shot {
    path: PathBuf,
    frames: u32,
    requested: bool,
    done: Arc<Mutex<Option<Result<(), String>>>>,
}

/// The app plus what only the native launch needs.
struct NativeApp {
    app: PrimosApp,
    shot: Option<Shot>,
}

impl PrimosApp {
    /// Applies a [`Launch`]: loads its files and robot, draws samples; problems go to the message
    /// bar like any other.
    pub fn apply_launch(&mut self, launch: &Launch) {
        self.read_options = launch.read_options.clone();
        if !launch.package_paths.is_empty() {
            self.state.robot.package_paths = launch
                .package_paths
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join("\n");
        }
        // the robot first: data then open on it (not on a built-in one picked for them)
        let mut actions = Vec::new();
        if let Some(urdf) = &launch.urdf {
            actions.push(Action::OpenRobotFile {
                urdf: urdf.clone(),
                package_paths: launch.package_paths.clone(),
            });
        }
        if !launch.files.is_empty() {
            actions.push(Action::OpenPaths(launch.files.clone()));
        }
        if let Some(count) = launch.samples {
            self.state.alpha.sample_count = count;
            actions.push(Action::DrawSamples {
                count,
                seed: Some(1),
            });
        }
        self.apply_all(actions);
        if let Some(spec) = &launch.units {
            let outcome = self.launch_units(spec);
            self.report(outcome);
        }
        if let Some(names) = &launch.context_position {
            self.launch_context_position(names);
        }
        if launch.context_origin.is_some() {
            self.editor.set_context_origin(launch.context_origin);
        }
    }

    /// `--units`: the data's units on the joints, said in the message bar.
    fn launch_units(&mut self, spec: &str) -> crate::error::Outcome {
        use primos_robot::units::{Conversion, Unit, parse_units, units_note};
        let editor = self.editor();
        let units = parse_units(spec, editor.dof_names())?;
        // a range on a joint without limits is an error when asked for
        Conversion::new(&units, editor.dof_names(), editor.robot(), editor.mapping())?;
        self.editor.set_units(&units)?;
        let editor = self.editor();
        Ok(crate::error::Feedback::Notice(
            match editor.units().iter().all(|u| *u == Unit::Rad) {
                true => format!("--units {spec}: the values drive the joints as they are"),
                false => units_note(
                    &format!("--units {spec}"),
                    editor.units(),
                    editor.dof_names(),
                ),
            },
        ))
    }

    /// `--context-position c0,c1,c2`: those kept context columns as the 3D view's target, or a
    /// message naming the columns there are.
    fn launch_context_position(&mut self, names: &[String]) {
        let kept = self
            .editor()
            .context_model()
            .map(|c| c.kept.clone())
            .unwrap_or_default();
        let found: Vec<Option<usize>> = names
            .iter()
            .map(|n| kept.iter().position(|k| k == n))
            .collect();
        match found[..] {
            [Some(x), Some(y), Some(z)] => self.apply(Action::SetContextPosition(Some([x, y, z]))),
            _ => self.report(Ok(crate::error::Feedback::Notice(format!(
                "--context-position {}: give three of the context columns ({})",
                names.join(","),
                if kept.is_empty() {
                    "the data have none".to_string()
                } else {
                    kept.join(", ")
                }
            )))),
        }
    }
}

impl eframe::App for NativeApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.app.show(ui);
        let Some(shot) = self.shot.as_mut() else {
            return;
        };
        let ctx = ui.ctx().clone();
        ctx.request_repaint();
        if shot.frames > 0 {
            shot.frames -= 1;
            return;
        }
        if !shot.requested {
            shot.requested = true;
            let (path, done) = (shot.path.clone(), shot.done.clone());
            let in_use = self.app.files_in_use();
            ctx.request_screenshot(move |image| {
                let result = write_png(&path, &image, &in_use);
                if let Ok(mut d) = done.lock() {
                    *d = Some(result);
                }
            });
            return;
        }
        let finished = shot.done.lock().ok().and_then(|mut d| d.take());
        if let Some(result) = finished {
            match result {
                Ok(()) => eprintln!("primos: wrote {}", shot.path.display()),
                Err(e) => eprintln!("primos: error: {e}"),
            }
            if let Some(msg) = self.app.message() {
                eprintln!("primos: the editor said: {msg}");
            }
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }

    fn auto_save_interval(&self) -> std::time::Duration {
        self.app.auto_save_interval()
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        if self.shot.is_none() {
            self.app.save(storage);
        }
    }
}

fn write_png(
    path: &std::path::Path,
    image: &egui::ColorImage,
    in_use: &primos_io::files::Inputs,
) -> Result<(), String> {
    let [w, h] = image.size;
    let rgba: Vec<u8> = image
        .pixels
        .iter()
        .flat_map(|c| c.to_srgba_unmultiplied())
        .collect();
    let png = primos_render::offscreen::Image {
        width: w as u32,
        height: h as u32,
        rgba,
    }
    .to_png()
    .map_err(|e| e.to_string())?;
    primos_io::files::write_bytes(path, &png, in_use).map_err(|e| e.to_string())
}

/// Opens the editor window.
pub fn run(launch: Launch) -> eframe::Result {
    const SAMPLES: u16 = 4;
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size(launch.size)
            .with_title("primos — principal movements"),
        depth_buffer: 32,
        multisampling: SAMPLES,
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    eframe::run_native(
        "primos",
        options,
        Box::new(move |cc| {
            let mut app = if launch.screenshot.is_some() {
                if let Some(rs) = cc.wgpu_render_state.as_ref() {
                    crate::view3d::install(rs, SAMPLES as u32);
                }
                PrimosApp::new(State::default())
            } else {
                PrimosApp::from_creation_context(cc, SAMPLES as u32)
            }?;
            app.apply_launch(&launch);
            let shot = launch.screenshot.clone().map(|path| Shot {
                path,
                frames: SETTLE_FRAMES,
                requested: false,
                done: Arc::default(),
            });
            Ok(Box::new(NativeApp { app, shot }) as Box<dyn eframe::App>)
        }),
    )
}
