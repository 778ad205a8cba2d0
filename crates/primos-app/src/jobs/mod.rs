//! Background work, stepped a little each frame from the frame's logic (a browser has no
//! threads, and the editor must never freeze): the paper's analysis and a recording of the arm.
//! Every job has the same small shape, [`Job`]: a step, its progress, and cancelling by dropping
//! it (the *Stop* and *cancel* actions). The inspector's held-out errors are the editor's own
//! (its table is editor state) and are stepped in the same place.

pub mod analysis;
pub mod recording;

use crate::error::AppError;

/// A piece of work done one step per frame.
pub trait Job {
    /// One step of work; `Ok(true)` once nothing is left to do.
    fn advance(&mut self) -> Result<bool, AppError>;
    /// Steps done and in all, for a progress bar.
    fn progress(&self) -> (usize, usize);
}

impl Job for analysis::AnalysisRun {
    /// A failed step ends the run and is shown in its tab (not the message bar): done.
    fn advance(&mut self) -> Result<bool, AppError> {
        if self.running() {
            self.step();
        }
        Ok(!self.running())
    }

    fn progress(&self) -> (usize, usize) {
        (self.job.done_steps(), self.job.total_steps())
    }
}

impl Job for recording::RecordingJob {
    fn advance(&mut self) -> Result<bool, AppError> {
        Ok(self.step()?)
    }

    fn progress(&self) -> (usize, usize) {
        recording::RecordingJob::progress(self)
    }
}
