//! The handlers of the actions that edit what is shown: the fit settings, the sliders, the
//! samples, joint and end-effector via-points, which demonstrations are used and selected, the
//! playback, the joint mapping and the view. Each changes the editor (or the clocks) and says
//! how it went; `apply` shows the failures.

use crate::PrimosApp;
use crate::action::Tab;
use crate::editor::{Editor, FitSettings};
use crate::error::{AppError, Feedback, Outcome, quiet};
use primos_math::conditioning::{DEFAULT_VIA_VARIANCE, ViaPoint};

impl PrimosApp {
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

    pub(super) fn load_builtin_set(&mut self) -> Outcome {
        let editor = Editor::builtin(self.editor.robot().clone(), self.fit_settings())
            .map_err(AppError::Fit)?;
        self.install_editor(editor);
        Ok(Feedback::Clear)
    }

    pub(super) fn load_builtin_robot(&mut self) -> Outcome {
        let (robot, warnings) = primos_robot::panda::builtin_panda()?;
        Ok(self.install_robot(robot, &warnings, crate::robot_ref::RobotRef::Builtin))
    }

    pub(super) fn apply_settings(&mut self, settings: FitSettings) -> Outcome {
        self.editor.refit(settings).map_err(AppError::Settings)?;
        Ok(Feedback::Quiet)
    }

    pub(super) fn set_visible(&mut self, demo: usize, shown: bool) -> Outcome {
        self.editor.set_visible(demo, shown);
        Ok(Feedback::Quiet)
    }

    pub(super) fn set_slider(&mut self, component: usize, value: f64) -> Outcome {
        if self.clocks.sweeping() == Some(component) {
            self.clocks.stop_sweep();
        }
        quiet(self.editor.set_slider(component, value))
    }

    pub(super) fn reset_sliders(&mut self) -> Outcome {
        self.clocks.stop_sweep();
        quiet(self.editor.reset_sliders())
    }

    pub(super) fn sample_sliders(&mut self) -> Outcome {
        if self.editor.sample_sliders(&mut self.rng)? {
            Ok(Feedback::Quiet)
        } else {
            Ok(Feedback::Notice(format!(
                "none of {} draws of the sliders stays within the robot's limits: \
                 the sliders are unchanged (try a longer duration)",
                primos_robot::sample::MIN_ATTEMPTS
            )))
        }
    }

    pub(super) fn set_within_limits(&mut self, on: bool) -> Outcome {
        quiet(self.editor.set_samples_within_limits(on))
    }

    pub(super) fn place_task_via(&mut self, phase: f64, target: [f64; 3]) -> Outcome {
        quiet(
            self.editor
                .place_task_via(phase, nalgebra::Vector3::from(target)),
        )
    }

    pub(super) fn set_task_target(&mut self, index: usize, target: [f64; 3]) -> Outcome {
        quiet(
            self.editor
                .set_task_target(index, nalgebra::Vector3::from(target)),
        )
    }

    pub(super) fn set_task_link(&mut self, index: usize, link: usize) -> Outcome {
        quiet(self.editor.set_task_link(index, link))
    }

    pub(super) fn remove_task_via(&mut self, index: usize) -> Outcome {
        quiet(self.editor.remove_task_via(index))
    }

    pub(super) fn draw_samples(&mut self, count: usize, seed: Option<u64>) -> Outcome {
        let seed = seed.unwrap_or_else(|| self.rng.next_u64());
        quiet(self.editor.draw_samples(count, seed))
    }

    pub(super) fn clear_samples(&mut self) -> Outcome {
        self.editor.clear_samples();
        Ok(Feedback::Quiet)
    }

    pub(super) fn toggle_sweep(&mut self, component: usize) -> Outcome {
        let from = self.editor.sliders().get(component).copied();
        self.clocks.toggle_sweep(component, from);
        Ok(Feedback::Quiet)
    }

    pub(super) fn show_principal(&mut self, component: Option<usize>) -> Outcome {
        self.editor.show_principal(component);
        Ok(Feedback::Quiet)
    }

    pub(super) fn add_via(&mut self, dof: usize, phase: f64, value: f64) -> Outcome {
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

    pub(super) fn move_via(&mut self, index: usize, phase: f64, value: f64) -> Outcome {
        quiet(self.editor.move_via(index, phase, value))
    }

    pub(super) fn remove_via(&mut self, index: usize) -> Outcome {
        quiet(self.editor.remove_via(index))
    }

    pub(super) fn set_used(&mut self, demo: usize, used: bool) -> Outcome {
        let name = self.demo_name(demo);
        self.editor
            .set_used(demo, used)
            .map(|()| Feedback::Quiet)
            .map_err(|source| match used {
                true => AppError::Fit(source),
                false => AppError::LeaveOut { name, source },
            })
    }

    /// Selects a demonstration; a prediction on show follows the selection (or ends with it).
    pub(super) fn select_demo(&mut self, demo: Option<usize>) -> Outcome {
        self.editor.select(demo);
        let Some(view) = self.editor.prediction() else {
            return Ok(Feedback::Quiet);
        };
        match demo {
            Some(i) if i != view.demo => self.predict(i, view.fraction),
            Some(_) => Ok(Feedback::Quiet),
            None => quiet(self.editor.stop_prediction()),
        }
    }

    /// Predicts demonstration `demo` from its first fraction `fraction` (and selects it).
    pub(super) fn predict(&mut self, demo: usize, fraction: f64) -> Outcome {
        if self.editor.selected_demo() != Some(demo) {
            self.editor.select(Some(demo));
        }
        self.clocks.stop_sweep();
        quiet(self.editor.predict_demo(demo, fraction))
    }

    pub(super) fn sliders_to_demo(&mut self, demo: usize) -> Outcome {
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

    pub(super) fn replay_demo(&mut self, demo: usize) -> Outcome {
        self.editor.replay(demo);
        if !self.clocks.playing() {
            self.clocks.toggle_play();
        }
        Ok(Feedback::Quiet)
    }

    pub(super) fn toggle_play(&mut self) -> Outcome {
        self.clocks.toggle_play();
        Ok(Feedback::Quiet)
    }

    pub(super) fn set_phase(&mut self, phase: f64) -> Outcome {
        self.editor.set_phase(phase);
        Ok(Feedback::Quiet)
    }

    pub(super) fn set_duration(&mut self, seconds: f64) -> Outcome {
        self.editor.set_duration(seconds);
        Ok(Feedback::Quiet)
    }

    pub(super) fn set_mapping(&mut self, dof: usize, joint: Option<usize>) -> Outcome {
        quiet(self.editor.set_mapping(dof, joint))
    }

    pub(super) fn set_unit(&mut self, dof: usize, unit: primos_robot::units::Unit) -> Outcome {
        self.editor.set_unit(dof, unit)?;
        Ok(Feedback::Quiet)
    }

    pub(super) fn auto_mapping(&mut self) -> Outcome {
        quiet(self.editor.auto_mapping())
    }

    pub(super) fn frame_camera(&mut self) -> Outcome {
        self.state.arm.frame(&self.editor);
        Ok(Feedback::Quiet)
    }

    pub(super) fn show_tab(&mut self, tab: Tab) -> Outcome {
        self.tab = tab;
        Ok(Feedback::Quiet)
    }
}
