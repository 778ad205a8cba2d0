//! The editor's recording export: the arm playing the current trajectory at 30 fps over the
//! editor's duration, seen through the 3D view's camera with its paths and targets, rendered
//! offscreen one frame per UI frame (the editor stays responsive and shows how far it got), then
//! encoded as a GIF and saved where the user picks — natively on a device of its own, waiting for
//! each frame; in a browser on the page's device, each frame's pixels read back at a later UI
//! frame (nothing blocks there), then offered as a download.

use std::sync::Arc;

use crate::app::editor::Editor;
use crate::app::view3d::scene::scene_paths;
use crate::render::offscreen::{Image, Offscreen, PendingFrame, RenderError};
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
    /// The frame whose pixels are on their way back.
    pending: Option<PendingFrame>,
}

impl RecordingJob {
    /// Starts recording the editor's current trajectory through `camera`, `aspect` = width /
    /// height of the picture, rendering with `off`.
    pub fn start(
        editor: &Editor,
        mut off: Offscreen,
        camera: OrbitCamera,
        aspect: f32,
    ) -> Result<Self, RenderError> {
        let robot = editor.robot().clone();
        off.set_robot(&robot);
        let steps = editor.current().nrows();
        let times: Vec<f64> = (0..steps)
            .map(|k| editor.duration() * k as f64 / (steps.max(2) - 1) as f64)
            .collect();
        let poses = frame_times(0.0, editor.duration(), FPS)?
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
            paths: scene_paths(editor),
            frames: Vec::new(),
            pending: None,
        })
    }

    /// Takes the frame that came back and starts the next one; `true` once every frame is
    /// there. Natively each step waits for its frame; in a browser a frame's pixels arrive
    /// at a later step.
    pub fn step(&mut self) -> Result<bool, RenderError> {
        self.take_pending()?;
        if self.pending.is_none()
            && let Some(q) = self.poses.get(self.frames.len())
        {
            let (w, h) = self.size;
            let poses = self.robot.forward(q);
            self.pending = Some(
                self.off
                    .start_frame(w, h, &self.camera, &poses, &self.paths)?,
            );
            #[cfg(not(target_arch = "wasm32"))]
            {
                self.off.wait()?;
                self.take_pending()?;
            }
        }
        Ok(self.done())
    }

    fn take_pending(&mut self) -> Result<(), RenderError> {
        if let Some(pending) = &self.pending
            && let Some(image) = pending.try_take(self.off.device())
        {
            self.pending = None;
            self.frames.push(image?);
        }
        Ok(())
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
