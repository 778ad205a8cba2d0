//! Installing what replaces part of the session: a new editor (new data or a model) or a new
//! robot, with what each resets (views, history, analysis), and the settings new data start with.

use std::sync::Arc;

use crate::PrimosApp;
use crate::editor::{Editor, FitSettings};
use crate::error::{AppError, Feedback};
use crate::robot_ref::{RobotRef, warnings_message};
use primos_robot::Robot;

impl PrimosApp {
    /// The settings new demonstrations are fitted with: those in force, or, after a model
    /// loaded alone, those of the last demonstrations.
    pub(crate) fn fit_settings(&self) -> FitSettings {
        if self.editor.dataset().is_some() {
            self.editor.settings().clone()
        } else {
            self.state.settings.clone()
        }
    }

    /// A new editor (new data or a model): the views start afresh, indices into the old
    /// components, via-points or demonstrations are dropped, a running analysis stops.
    pub(crate) fn install_editor(&mut self, editor: Editor) {
        self.state.settings = self.fit_settings();
        self.editor = editor;
        // the data on show came with the editor; callers that read them from files say which
        self.in_use.data = primos_io::files::Inputs::new();
        self.history.clear();
        self.link = None;
        self.analysis = None;
        self.clocks.stop_sweep();
        self.state.plots.data_loaded();
        self.state.plot.fit_joints(self.editor.dofs());
    }

    /// Shows a robot (the data stay; the mapping is rebuilt and the view framed).
    pub(crate) fn install_robot(
        &mut self,
        robot: Robot,
        warnings: &[primos_robot::Warning],
        source: RobotRef,
    ) -> Feedback {
        self.robot_source = source;
        // the robot's files, if it has any, are said by the caller that read them
        self.in_use.robot = primos_io::files::Inputs::new();
        self.link = None;
        let meshes = warnings_message(&robot, warnings);
        let conditioned = self.editor.set_robot(Arc::new(robot));
        self.history.clear();
        // what needs doing first; the mesh message (one line, then its details) last
        let mut said: Vec<String> = Vec::new();
        if let Err(e) = conditioned {
            said.push(AppError::from(e).to_string());
        }
        if let Some(note) = self.editor.task_note() {
            said.push(note.to_string());
        }
        said.extend(meshes);
        said.extend(self.editor.fit_root_to_ground());
        // framed once the figure stands where it will be drawn (the root scale moves a person)
        self.state.arm.frame(&self.editor);
        if said.is_empty() {
            Feedback::Clear
        } else {
            Feedback::Notice(said.join("\n"))
        }
    }
}

#[cfg(not(target_arch = "wasm32"))]
impl PrimosApp {
    /// Shows a robot loaded from disk, and keeps the package folders its meshes were found in
    /// among the *Package paths* (the next robot from the same place finds its meshes at once).
    pub(crate) fn install_loaded(
        &mut self,
        loaded: primos_robot::LoadedUrdf,
        source: RobotRef,
    ) -> Feedback {
        let known = self.state.robot.package_paths();
        for root in loaded.package_roots {
            if !known.contains(&root) {
                let paths = &mut self.state.robot.package_paths;
                if !paths.is_empty() && !paths.ends_with('\n') {
                    paths.push('\n');
                }
                paths.push_str(&root.display().to_string());
            }
        }
        self.install_robot(loaded.robot, &loaded.warnings, source)
    }
}
