//! The handlers that start and stop background work (`app::jobs`): a recording of the arm and
//! the paper's analysis. The frame's logic steps them; these only create or drop them.

use crate::PrimosApp;
use crate::error::{AppError, Feedback, Outcome};
use crate::jobs::analysis::AnalysisRun;
use crate::jobs::recording::RecordingJob;
use primos_render::offscreen::Offscreen;

impl PrimosApp {
    /// Starts recording the arm through the 3D view's camera: natively on a device of its own,
    /// in a browser on the page's.
    pub(super) fn record_gif(&mut self) -> Outcome {
        let (camera, aspect) = self.state.arm.camera_and_aspect();
        #[cfg(not(target_arch = "wasm32"))]
        let off = Offscreen::new()?;
        #[cfg(target_arch = "wasm32")]
        let off = {
            let rs = self.render_state.as_ref().ok_or(AppError::Render(
                primos_render::offscreen::RenderError::Device(
                    "the page draws without a GPU device".into(),
                ),
            ))?;
            Offscreen::with_device(&rs.adapter, rs.device.clone(), rs.queue.clone())
        };
        self.recording = Some(RecordingJob::start(&self.editor, off, camera, aspect)?);
        Ok(Feedback::Quiet)
    }

    pub(super) fn cancel_recording(&mut self) -> Outcome {
        self.recording = None;
        Ok(Feedback::Quiet)
    }

    pub(super) fn start_analysis(&mut self) -> Outcome {
        let run = AnalysisRun::start(&self.editor).ok_or(AppError::AnalysisNeedsData)??;
        self.analysis = Some(run);
        Ok(Feedback::Quiet)
    }

    pub(super) fn stop_analysis(&mut self) -> Outcome {
        self.analysis = None;
        Ok(Feedback::Quiet)
    }
}
