//! Installing what replaces part of the session: a new editor (new data or a model) or a new
//! robot, with what each resets (views, history, analysis), and the settings new data start with.

use std::sync::Arc;

use super::PrimosApp;
use super::action::{AppError, Feedback};
use super::editor::{Editor, FitSettings};
use crate::robot::Robot;

impl PrimosApp {
    /// The settings new demonstrations are fitted with: those in force, or, after a model
    /// loaded alone, those of the last demonstrations.
    pub(super) fn fit_settings(&self) -> FitSettings {
        if self.editor.dataset().is_some() {
            self.editor.settings().clone()
        } else {
            self.state.settings.clone()
        }
    }

    /// A new editor (new data or a model): the views start afresh, indices into the old
    /// components, via-points or demonstrations are dropped, a running analysis stops.
    pub(super) fn install_editor(&mut self, editor: Editor) {
        self.state.settings = self.fit_settings();
        self.editor = editor;
        self.history.clear();
        self.link = None;
        self.analysis = None;
        self.clocks.stop_sweep();
        self.state.plots.data_loaded();
        self.state.plot.fit_joints(self.editor.dofs());
    }

    /// Shows a robot (the data stay; the mapping is rebuilt and the view framed).
    pub(super) fn install_robot(
        &mut self,
        robot: Robot,
        warnings: &[crate::robot::Warning],
        source: super::session::RobotRef,
    ) -> Feedback {
        self.robot_source = source;
        self.link = None;
        let conditioned = self.editor.set_robot(Arc::new(robot));
        self.history.clear();
        self.state.arm.frame(&self.editor);
        let mut said: Vec<String> = warnings_message(warnings).into_iter().collect();
        if let Err(e) = conditioned {
            said.push(AppError::from(e).to_string());
        }
        if let Some(note) = self.editor.task_note() {
            said.push(note.to_string());
        }
        if said.is_empty() {
            Feedback::Clear
        } else {
            Feedback::Notice(said.join("\n"))
        }
    }
}

/// The mesh warnings of a robot as one message (`None` when there are none).
pub(super) fn warnings_message(warnings: &[crate::robot::Warning]) -> Option<String> {
    (!warnings.is_empty()).then(|| {
        warnings
            .iter()
            .map(|w| w.0.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    })
}
