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
        let meshes = warnings_message(&robot, warnings);
        let conditioned = self.editor.set_robot(Arc::new(robot));
        self.history.clear();
        self.state.arm.frame(&self.editor);
        // what needs doing first; the mesh message (one line, then its details) last
        let mut said: Vec<String> = Vec::new();
        if let Err(e) = conditioned {
            said.push(AppError::from(e).to_string());
        }
        if let Some(note) = self.editor.task_note() {
            said.push(note.to_string());
        }
        said.extend(meshes);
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
    pub(super) fn install_loaded(
        &mut self,
        loaded: crate::robot::LoadedUrdf,
        source: super::session::RobotRef,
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

/// The mesh warnings of a robot as one message (`None` when there are none): a first line that
/// says how many of its meshes are missing and what to do, then each warning (every place
/// searched) on a line of its own — the message bar shows the first and the rest on demand.
pub(super) fn warnings_message(
    robot: &crate::robot::Robot,
    warnings: &[crate::robot::Warning],
) -> Option<String> {
    if warnings.is_empty() {
        return None;
    }
    // each mesh file once (links may share one)
    let mut meshes = std::collections::BTreeMap::new();
    for v in robot.links.iter().flat_map(|l| &l.visuals) {
        if let crate::robot::Shape::Mesh { source, mesh } = &v.shape {
            *meshes.entry(source.as_str()).or_insert(true) &= mesh.is_some();
        }
    }
    let missing = meshes.values().filter(|loaded| !**loaded).count();
    let hint = if cfg!(target_arch = "wasm32") {
        "pick the mesh files together with the URDF"
    } else {
        "add the folder that holds the package under Package paths (robot panel), or pick the meshes with the URDF"
    };
    let summary = if missing > 0 {
        format!(
            "{missing} of {} meshes could not be loaded — the robot is drawn without them; {hint}",
            meshes.len()
        )
    } else {
        let n = warnings.len();
        format!(
            "the robot loaded with {n} warning{}",
            if n == 1 { "" } else { "s" }
        )
    };
    let details: Vec<&str> = warnings.iter().map(|w| w.0.as_str()).collect();
    Some(format!("{summary}\n{}", details.join("\n")))
}
