//! What the 3D view draws besides the robot, in one place for the view, its snapshots and the
//! recordings alike: the end-effector path of the current trajectory, those of the first
//! samples, a prediction's observed part, and the task-space targets.

use crate::editor::Editor;
use crate::theme;
use crate::view3d::handle::target_lines;
use primos_render::Polyline;

/// Sample paths drawn in 3D (more would hide the arm).
pub const SHOWN_SAMPLE_PATHS: usize = 20;

/// The end-effector paths the view draws (what a snapshot or a recording of it shows too).
pub fn scene_paths(editor: &Editor) -> Vec<Polyline> {
    let mut paths = Vec::with_capacity(2 + SHOWN_SAMPLE_PATHS);
    paths.push(Polyline {
        points: editor.ee_current().to_vec(),
        color: theme::current_path(),
    });
    for p in editor.ee_samples().iter().take(SHOWN_SAMPLE_PATHS) {
        paths.push(Polyline {
            points: p.clone(),
            color: theme::sample_path(),
        });
    }
    if let Some(view) = editor.prediction() {
        paths.push(Polyline {
            points: view.observed_path.clone(),
            color: theme::observed_path(),
        });
    }
    paths.extend(target_lines(editor));
    paths
}
