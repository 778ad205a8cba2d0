//! The editor's recording export: the arm playing the current trajectory at 30 fps over the
//! editor's duration, seen through the 3D view's camera with its paths and targets, rendered
//! offscreen one frame per UI frame (the editor stays responsive and shows how far it got), then
//! encoded as a GIF and saved where the user picks — natively on a device of its own, waiting for
//! each frame; in a browser on the page's device, each frame's pixels read back at a later UI
//! frame (nothing blocks there), then offered as a download.

use crate::editor::Editor;
use crate::view3d::scene::scene_paths;
use primos_render::offscreen::{Image, Offscreen, PendingFrame, RenderError};
use primos_render::recording::{encode_gif, frame_times};
use primos_render::{OrbitCamera, Polyline};

/// Frames per second of an editor recording.
pub const FPS: f64 = 30.0;
/// Width of an editor recording in pixels (the height follows the 3D view's aspect).
pub const WIDTH: u32 = 640;

/// A recording in progress.
pub struct RecordingJob {
    off: Offscreen,
    /// Every frame's link poses (the robot, and ghosts beside it when a principal movement is
    /// shown), through the units and the root scale as the view draws them.
    figures: Vec<Vec<nalgebra::Isometry3<f64>>>,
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
        off.set_robot(editor.robot());
        let duration = editor.duration();
        let figures = frame_times(0.0, duration, FPS)?
            .into_iter()
            .map(|t| editor.figures_at(if duration > 0.0 { t / duration } else { 0.0 }))
            .collect();
        let height = ((WIDTH as f32 / aspect.max(0.1)).round() as u32).clamp(16, 4 * WIDTH);
        Ok(Self {
            off,
            figures,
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
            && let Some(poses) = self.figures.get(self.frames.len())
        {
            let (w, h) = self.size;
            self.pending = Some(
                self.off
                    .start_frame(w, h, &self.camera, poses, &self.paths)?,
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
        self.frames.len() >= self.figures.len()
    }

    /// Frames rendered and in all.
    pub fn progress(&self) -> (usize, usize) {
        (self.frames.len(), self.figures.len())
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
