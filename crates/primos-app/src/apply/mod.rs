//! The dispatcher: [`PrimosApp::apply`] carries out an [`Action`] and is the one place where a
//! failure becomes the message bar (in plain words, the session kept as it was). `run` only
//! routes; each concern's handlers live beside it: `files` (open, pick, save, export),
//! `session`, `link`, `install` (what a new editor or robot resets), `edit` (sliders, samples,
//! via-points, demonstrations, playback, mapping) and `jobs` (recording, analysis).

mod edit;
mod files;
mod install;
mod jobs;
mod link;
mod save;
mod session;

pub use save::limits_warning;

use crate::PrimosApp;
use crate::action::Action;
use crate::error::{Feedback, Outcome, quiet};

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

    /// The message bar's one writer.
    pub(crate) fn report(&mut self, outcome: Outcome) {
        match outcome {
            Ok(Feedback::Quiet) => {}
            Ok(Feedback::Clear) => self.message = None,
            Ok(Feedback::Notice(text)) => self.message = Some(text),
            Err(e) => self.message = Some(e.to_string()),
        }
    }

    /// Routes an action to its handler (undo records around this, in `history`).
    pub(crate) fn run(&mut self, action: Action) -> Outcome {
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
            } => self.open_robot_file(&urdf, &package_paths),
            Action::PickFiles(kind) => self.pick_files(kind),
            #[cfg(not(target_arch = "wasm32"))]
            Action::PickFolder => self.pick_folder(),
            Action::LoadBuiltinSet => self.load_builtin_set(),
            Action::LoadBuiltinRobot => self.load_builtin_robot(),
            Action::ApplySettings(settings) => self.apply_settings(settings),
            Action::SetVisible { demo, shown } => self.set_visible(demo, shown),
            Action::SetSlider { component, value } => self.set_slider(component, value),
            Action::ResetSliders => self.reset_sliders(),
            Action::SampleSliders => self.sample_sliders(),
            Action::SetWithinLimits(on) => self.set_within_limits(on),
            Action::PlaceTaskVia { phase, target } => self.place_task_via(phase, target),
            Action::SetTaskTarget { index, target } => self.set_task_target(index, target),
            Action::SetTaskLink { index, link } => self.set_task_link(index, link),
            Action::RemoveTaskVia(i) => self.remove_task_via(i),
            Action::DrawSamples { count, seed } => self.draw_samples(count, seed),
            Action::ClearSamples => self.clear_samples(),
            Action::ToggleSweep(c) => self.toggle_sweep(c),
            Action::ShowPrincipal(c) => self.show_principal(c),
            Action::AddVia { dof, phase, value } => self.add_via(dof, phase, value),
            Action::MoveVia {
                index,
                phase,
                value,
            } => self.move_via(index, phase, value),
            Action::RemoveVia(i) => self.remove_via(i),
            Action::SetUsed { demo, used } => self.set_used(demo, used),
            Action::SelectDemo(demo) => self.select_demo(demo),
            Action::SlidersToDemo(demo) => self.sliders_to_demo(demo),
            Action::ReplayDemo(demo) => self.replay_demo(demo),
            Action::TogglePlay => self.toggle_play(),
            Action::SetPhase(p) => self.set_phase(p),
            Action::SetDuration(d) => self.set_duration(d),
            Action::SetMapping { dof, joint } => self.set_mapping(dof, joint),
            Action::SetUnit { dof, unit } => self.set_unit(dof, unit),
            Action::SetRootScale(s) => quiet(self.editor.set_root_scale(s)),
            Action::SetContext { column, value } => quiet(self.editor.set_context(column, value)),
            Action::ResetContext => quiet(self.editor.reset_context()),
            Action::SetContextActive(on) => quiet(self.editor.set_context_active(on)),
            Action::SetContextRidge(r) => quiet(self.editor.set_context_ridge(r)),
            Action::SetContextPosition(c) => {
                self.editor.set_context_position(c);
                Ok(Feedback::Quiet)
            }
            Action::MoveContextTarget(t) => quiet(self.editor.set_context_target(t)),
            Action::CoactivateWith(file) => self.coactivate_with(file),
            Action::SetActivation(a) => quiet(self.editor.set_activation(a)),
            Action::StopCoactivation => quiet(self.editor.stop_coactivation()),
            Action::Predict { demo, fraction } => self.predict(demo, fraction),
            Action::StopPrediction => quiet(self.editor.stop_prediction()),
            Action::AutoMapping => self.auto_mapping(),
            Action::FrameCamera => self.frame_camera(),
            Action::Export(kind) => self.export(kind),
            Action::SaveSession => self.save_session(),
            Action::RecordGif => self.record_gif(),
            Action::CancelRecording => self.cancel_recording(),
            Action::StartAnalysis => self.start_analysis(),
            Action::StopAnalysis => self.stop_analysis(),
            Action::ShowTab(tab) => self.show_tab(tab),
            Action::Undo => self.undo(),
            Action::Redo => self.redo(),
            Action::DismissMessage => Ok(Feedback::Clear),
        }
    }
}
