//! Everything the editor can be asked to do. Panels, shortcuts, drops and the native launch
//! describe a change as an [`Action`]; [`PrimosApp::apply`] carries it out, and is the one
//! place where a failure becomes the message bar (in plain words, the session kept as it was).

use super::editor::{Editor, FitSettings};
use super::files::Picked;
use super::panels::analysis::AnalysisRun;
use super::{PrimosApp, Tab};
use crate::math::conditioning::{DEFAULT_VIA_VARIANCE, ViaPoint};

/// What a dialog asks the user for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    Demonstrations,
    Model,
    /// A session file.
    Session,
    /// A URDF with its meshes.
    Robot,
}

/// What an export writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportKind {
    /// The trajectories file (SPEC §9): mean, current α, samples.
    Trajectories,
    /// The end effector's path along the same movements.
    EndEffector,
    /// The model file.
    Model,
}

/// One change asked of the editor.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Files picked, dropped or fetched: a URDF with meshes, a model, or demonstrations.
    OpenFiles(Vec<Picked>),
    /// Files or folders on disk.
    #[cfg(not(target_arch = "wasm32"))]
    OpenPaths(Vec<std::path::PathBuf>),
    /// A URDF on disk, with folders for its `package://` meshes.
    #[cfg(not(target_arch = "wasm32"))]
    OpenRobotFile {
        urdf: std::path::PathBuf,
        package_paths: Vec<std::path::PathBuf>,
    },
    /// A file fetched for a link (the page's `?open=`, the example session).
    OpenFetched(super::link::Fetched),
    /// The example session (the built-in pouring set with a via-point).
    OpenExample,
    /// The link that opens the current session, to the clipboard.
    CopyLink,
    /// Ask for files with a dialog.
    PickFiles(FileKind),
    /// Ask for a folder of demonstrations.
    #[cfg(not(target_arch = "wasm32"))]
    PickFolder,
    LoadBuiltinSet,
    LoadBuiltinRobot,
    /// Refit the demonstrations with these settings.
    ApplySettings(FitSettings),
    SetVisible {
        demo: usize,
        shown: bool,
    },
    SetSlider {
        component: usize,
        value: f64,
    },
    ResetSliders,
    /// The sliders drawn from the active distribution.
    SampleSliders,
    /// `count` samples; `None`: a fresh seed.
    DrawSamples {
        count: usize,
        seed: Option<u64>,
    },
    ClearSamples,
    /// Start or stop animating a component from −3 to 3.
    ToggleSweep(usize),
    /// Draw ω̄ ± Ω_c in the plots (or nothing).
    ShowPrincipal(Option<usize>),
    AddVia {
        dof: usize,
        phase: f64,
        value: f64,
    },
    MoveVia {
        index: usize,
        phase: f64,
        value: f64,
    },
    RemoveVia(usize),
    /// The end effector at `target` (world, metres) at `phase`: moves the task-space via-point
    /// at that phase or adds one (the 3D view's handle).
    PlaceTaskVia {
        phase: f64,
        target: [f64; 3],
    },
    /// Typed coordinates of task-space via-point `index`.
    SetTaskTarget {
        index: usize,
        target: [f64; 3],
    },
    /// Task-space via-point `index` on link `link` (an index into the robot's links).
    SetTaskLink {
        index: usize,
        link: usize,
    },
    RemoveTaskVia(usize),
    /// *Sample* and *Draw* keep only movements within the robot's limits (or all).
    SetWithinLimits(bool),
    TogglePlay,
    SetPhase(f64),
    SetDuration(f64),
    SetMapping {
        dof: usize,
        joint: Option<usize>,
    },
    AutoMapping,
    /// Frame the robot in the 3D view.
    FrameCamera,
    Export(ExportKind),
    /// Write the session (state, data, robot, view) to a file the editor reopens.
    SaveSession,
    /// Record the arm playing the current trajectory through the 3D view's camera, as a GIF.
    RecordGif,
    CancelRecording,
    StartAnalysis,
    StopAnalysis,
    /// Use demonstration `demo` in the fit or leave it out (refits).
    SetUsed {
        demo: usize,
        used: bool,
    },
    /// Select a demonstration in the inspector (or none).
    SelectDemo(Option<usize>),
    /// The sliders to a demonstration's α.
    SlidersToDemo(usize),
    /// Play a demonstration's recorded joints on the arm.
    ReplayDemo(usize),
    ShowTab(Tab),
    /// Back to the state before the last edit (a drag is one), or forward again.
    Undo,
    Redo,
    DismissMessage,
}

use super::error::quiet;
pub use super::error::{AppError, Feedback, Outcome};

impl PrimosApp {
    /// Carries out an action; a failure is shown in the message bar and changes nothing else.
    pub fn apply(&mut self, action: Action) {
        let outcome = self.run_recorded(action);
        self.report(outcome);
        if let Some(ctx) = &self.ctx {
            // the frame that asked was laid out before the change: draw it
            ctx.request_repaint();
        }
    }

    /// Carries out several actions as one step (the native launch): every failure and notice
    /// among them is shown, none hides another.
    pub fn apply_all(&mut self, actions: Vec<Action>) {
        let mut said = Vec::new();
        let mut clear = false;
        for action in actions {
            match self.run(action) {
                Ok(Feedback::Quiet) => {}
                Ok(Feedback::Clear) => clear = true,
                Ok(Feedback::Notice(text)) => said.push(text),
                Err(e) => said.push(e.to_string()),
            }
        }
        let outcome = if said.is_empty() {
            Ok(if clear {
                Feedback::Clear
            } else {
                Feedback::Quiet
            })
        } else {
            Ok(Feedback::Notice(said.join("\n")))
        };
        self.report(outcome);
    }

    /// The name of demonstration `i` for messages.
    fn demo_name(&self, i: usize) -> String {
        self.editor
            .dataset()
            .and_then(|d| d.demos().get(i))
            .map_or_else(
                || format!("demonstration {}", i + 1),
                |d| d.name().to_string(),
            )
    }

    /// The message bar's one writer.
    pub(super) fn report(&mut self, outcome: Outcome) {
        match outcome {
            Ok(Feedback::Quiet) => {}
            Ok(Feedback::Clear) => self.message = None,
            Ok(Feedback::Notice(text)) => self.message = Some(text),
            Err(e) => self.message = Some(e.to_string()),
        }
    }

    pub(super) fn run(&mut self, action: Action) -> Outcome {
        match action {
            Action::OpenFiles(files) => self.open_files(files),
            Action::OpenFetched(fetched) => self.open_fetched(fetched),
            Action::OpenExample => self.open_example(),
            Action::CopyLink => self.copy_link(),
            #[cfg(not(target_arch = "wasm32"))]
            Action::OpenPaths(paths) => self.open_paths(&paths),
            #[cfg(not(target_arch = "wasm32"))]
            Action::OpenRobotFile {
                urdf,
                package_paths,
            } => {
                let loaded = crate::robot::load_urdf_found(&urdf, &package_paths)?;
                let source = super::session::RobotRef::urdf(&urdf, &package_paths);
                Ok(self.install_loaded(loaded, source))
            }
            Action::PickFiles(kind) => self.pick_files(kind),
            #[cfg(not(target_arch = "wasm32"))]
            Action::PickFolder => self.pick_folder(),
            Action::LoadBuiltinSet => {
                let editor = Editor::builtin(self.editor.robot().clone(), self.fit_settings())
                    .map_err(AppError::Fit)?;
                self.install_editor(editor);
                Ok(Feedback::Clear)
            }
            Action::LoadBuiltinRobot => {
                let (robot, warnings) = crate::robot::panda::builtin_panda()?;
                Ok(self.install_robot(robot, &warnings, super::session::RobotRef::Builtin))
            }
            Action::ApplySettings(settings) => {
                self.editor.refit(settings).map_err(AppError::Settings)?;
                Ok(Feedback::Quiet)
            }
            Action::SetVisible { demo, shown } => {
                self.editor.set_visible(demo, shown);

                Ok(Feedback::Quiet)
            }
            Action::SetSlider { component, value } => {
                if self.clocks.sweeping() == Some(component) {
                    self.clocks.stop_sweep();
                }
                quiet(self.editor.set_slider(component, value))
            }
            Action::ResetSliders => {
                self.clocks.stop_sweep();
                quiet(self.editor.reset_sliders())
            }
            Action::SampleSliders => {
                if self.editor.sample_sliders(&mut self.rng)? {
                    Ok(Feedback::Quiet)
                } else {
                    Ok(Feedback::Notice(format!(
                        "none of {} draws of the sliders stays within the robot's limits: \
                         the sliders are unchanged (try a longer duration)",
                        crate::robot::sample::MIN_ATTEMPTS
                    )))
                }
            }
            Action::SetWithinLimits(on) => quiet(self.editor.set_samples_within_limits(on)),
            Action::PlaceTaskVia { phase, target } => quiet(
                self.editor
                    .place_task_via(phase, nalgebra::Vector3::from(target)),
            ),
            Action::SetTaskTarget { index, target } => quiet(
                self.editor
                    .set_task_target(index, nalgebra::Vector3::from(target)),
            ),
            Action::SetTaskLink { index, link } => quiet(self.editor.set_task_link(index, link)),
            Action::RemoveTaskVia(i) => quiet(self.editor.remove_task_via(i)),
            Action::DrawSamples { count, seed } => {
                let seed = seed.unwrap_or_else(|| self.rng.next_u64());
                quiet(self.editor.draw_samples(count, seed))
            }
            Action::ClearSamples => {
                self.editor.clear_samples();

                Ok(Feedback::Quiet)
            }
            Action::ToggleSweep(c) => {
                let from = self.editor.sliders().get(c).copied();
                self.clocks.toggle_sweep(c, from);
                Ok(Feedback::Quiet)
            }
            Action::ShowPrincipal(c) => {
                self.editor.show_principal(c);

                Ok(Feedback::Quiet)
            }
            Action::AddVia { dof, phase, value } => {
                let dof_name = self
                    .editor
                    .dof_names()
                    .get(dof)
                    .cloned()
                    .unwrap_or_default();
                ViaPoint::new(phase, vec![(dof, value)], DEFAULT_VIA_VARIANCE)
                    .and_then(|via| self.editor.add_via(via))
                    .map_err(|source| AppError::Via {
                        dof: dof_name,
                        source,
                    })?;
                Ok(Feedback::Quiet)
            }
            Action::MoveVia {
                index,
                phase,
                value,
            } => quiet(self.editor.move_via(index, phase, value)),
            Action::RemoveVia(i) => quiet(self.editor.remove_via(i)),
            Action::SetUsed { demo, used } => {
                let name = self.demo_name(demo);
                self.editor
                    .set_used(demo, used)
                    .map(|()| Feedback::Quiet)
                    .map_err(|source| match used {
                        true => AppError::Fit(source),
                        false => AppError::LeaveOut { name, source },
                    })
            }
            Action::SelectDemo(demo) => {
                self.editor.select(demo);
                Ok(Feedback::Quiet)
            }
            Action::SlidersToDemo(demo) => {
                self.clocks.stop_sweep();
                let missed = self.editor.sliders_to_demo(demo)?;
                let scale = 1.0
                    + self
                        .editor
                        .demo_alphas()
                        .get(demo)
                        .map_or(0.0, |a| a.norm());
                Ok(if missed > 1e-6 * scale {
                    Feedback::Notice(format!(
                        "the via-points keep the sliders from reaching the α of {}: they are as close as the via-points allow",
                        self.demo_name(demo)
                    ))
                } else {
                    Feedback::Quiet
                })
            }
            Action::ReplayDemo(demo) => {
                self.editor.replay(demo);
                if !self.clocks.playing() {
                    self.clocks.toggle_play();
                }
                Ok(Feedback::Quiet)
            }
            Action::TogglePlay => {
                self.clocks.toggle_play();

                Ok(Feedback::Quiet)
            }
            Action::SetPhase(p) => {
                self.editor.set_phase(p);

                Ok(Feedback::Quiet)
            }
            Action::SetDuration(d) => {
                self.editor.set_duration(d);

                Ok(Feedback::Quiet)
            }
            Action::SetMapping { dof, joint } => quiet(self.editor.set_mapping(dof, joint)),
            Action::AutoMapping => quiet(self.editor.auto_mapping()),
            Action::FrameCamera => {
                self.state.arm.frame(&self.editor);

                Ok(Feedback::Quiet)
            }
            Action::Export(kind) => self.export(kind),
            Action::SaveSession => self.save_session(),
            Action::RecordGif => {
                let (camera, aspect) = self.state.arm.camera_and_aspect();
                #[cfg(not(target_arch = "wasm32"))]
                let off = crate::render::offscreen::Offscreen::new()?;
                #[cfg(target_arch = "wasm32")]
                let off = {
                    let rs = self.render_state.as_ref().ok_or(AppError::Render(
                        crate::render::offscreen::RenderError::Device(
                            "the page draws without a GPU device".into(),
                        ),
                    ))?;
                    crate::render::offscreen::Offscreen::with_device(
                        &rs.adapter,
                        rs.device.clone(),
                        rs.queue.clone(),
                    )
                };
                let job = super::recording::RecordingJob::start(&self.editor, off, camera, aspect)?;
                self.recording = Some(job);
                Ok(Feedback::Quiet)
            }
            Action::CancelRecording => {
                self.recording = None;
                Ok(Feedback::Quiet)
            }
            Action::StartAnalysis => {
                let run = AnalysisRun::start(&self.editor).ok_or(AppError::AnalysisNeedsData)??;
                self.analysis = Some(run);
                Ok(Feedback::Quiet)
            }
            Action::StopAnalysis => {
                self.analysis = None;
                Ok(Feedback::Quiet)
            }
            Action::ShowTab(tab) => {
                self.tab = tab;
                Ok(Feedback::Quiet)
            }
            Action::Undo => self.undo(),
            Action::Redo => self.redo(),
            Action::DismissMessage => Ok(Feedback::Clear),
        }
    }
}
