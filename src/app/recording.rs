//! The editor's recording export (native): the arm playing the current trajectory at 30 fps over
//! the editor's duration, seen through the 3D view's camera with its paths and targets, rendered
//! offscreen one frame per UI frame (the editor stays responsive and shows how far it got), then
//! encoded as a GIF and saved where the user picks.

use std::sync::Arc;

use super::editor::Editor;
use super::panels::arm::ArmPanel;
use crate::render::offscreen::{Image, Offscreen, RenderError};
use crate::render::recording::{encode_gif, frame_times, pose_at};
use crate::render::{OrbitCamera, Polyline};
use crate::robot::Robot;

/// Frames per second of an editor recording.
pub const FPS: f64 = 30.0;
/// Width of an editor recording in pixels (the height follows the 3D view's aspect).
pub const WIDTH: u32 = 640;

/// A recording in progress.
pub struct RecordingJob {
    off: Offscreen,
    robot: Arc<Robot>,
    poses: Vec<Vec<f64>>,
    camera: OrbitCamera,
    size: (u32, u32),
    paths: Vec<Polyline>,
    frames: Vec<Image>,
}

impl RecordingJob {
    /// Starts recording the editor's current trajectory through `camera`, `aspect` = width /
    /// height of the picture.
    pub fn start(editor: &Editor, camera: OrbitCamera, aspect: f32) -> Result<Self, RenderError> {
        let mut off = Offscreen::new()?;
        let robot = editor.robot().clone();
        off.set_robot(&robot);
        let steps = editor.current().nrows();
        let times: Vec<f64> = (0..steps)
            .map(|k| editor.duration() * k as f64 / (steps.max(2) - 1) as f64)
            .collect();
        let poses = frame_times(0.0, editor.duration(), FPS)
            .into_iter()
            .map(|t| pose_at(&robot, editor.mapping(), &times, editor.current(), t))
            .collect();
        let height = ((WIDTH as f32 / aspect.max(0.1)).round() as u32).clamp(16, 4 * WIDTH);
        Ok(Self {
            off,
            robot,
            poses,
            camera,
            size: (WIDTH, height),
            paths: ArmPanel::paths(editor),
            frames: Vec::new(),
        })
    }

    /// Renders the next frame; `true` once every frame is there.
    pub fn step(&mut self) -> Result<bool, RenderError> {
        if let Some(q) = self.poses.get(self.frames.len()) {
            let (w, h) = self.size;
            let image = self
                .off
                .render(w, h, &self.camera, &self.robot.forward(q), &self.paths)?;
            self.frames.push(image);
        }
        Ok(self.done())
    }

    pub fn done(&self) -> bool {
        self.frames.len() >= self.poses.len()
    }

    /// Frames rendered and in all.
    pub fn progress(&self) -> (usize, usize) {
        (self.frames.len(), self.poses.len())
    }

    /// The picture's size.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// The GIF of the frames rendered.
    pub fn finish(self) -> Result<Vec<u8>, RenderError> {
        encode_gif(&self.frames, FPS)
    }
}
