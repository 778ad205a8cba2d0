//! Why an action failed, and what a successful one says: the words the message bar shows.

use thiserror::Error;

use primos_io::IoError;
use primos_math::MathError;
use primos_robot::RobotError;
use primos_robot::task::TaskError;

/// Why an action failed, in the words the message bar shows.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum AppError {
    #[error(transparent)]
    Io(#[from] IoError),
    #[error(transparent)]
    Robot(#[from] RobotError),
    #[error(transparent)]
    Math(#[from] MathError),
    #[error(transparent)]
    Units(#[from] primos_robot::units::UnitsError),
    #[error("recording: {0}")]
    Render(#[from] primos_render::offscreen::RenderError),
    #[error("could not fit with these settings: {0}")]
    Settings(MathError),
    #[error("the demonstrations could not be fitted: {0}")]
    Fit(MathError),
    #[error("{file}: {source}")]
    Model { file: String, source: MathError },
    #[error("via-point on {dof}: {source}")]
    Via { dof: String, source: MathError },
    #[error("{file}: a mesh alone cannot be loaded; pick it together with its .urdf file")]
    LoneMesh { file: String },
    #[error("{file}: not a text file (UTF-8 expected)")]
    NotText { file: String },
    #[error("could not download {file}: {reason}")]
    Download { file: String, reason: String },
    #[error("{}", files_message(*.total, .errors))]
    Files { total: usize, errors: Vec<IoError> },
    #[error("could not open {url}: {reason}")]
    Fetch { url: String, reason: String },
    #[error(
        "this session was not opened from a link (open it with ?open=FILE in the page's address)"
    )]
    NoLink,
    #[error("the analysis needs demonstrations: load some first")]
    AnalysisNeedsData,
    #[error("could not refit without {name}: {source}")]
    LeaveOut { name: String, source: MathError },
    #[error("{file}: not a session primos can open: {reason}")]
    Session { file: String, reason: String },
    #[error("end-effector via-point: {0}")]
    Task(#[from] TaskError),
}

/// Bad files among `total`: the one error, or a line that counts them and then each (the
/// message bar shows the first line, the others as details).
fn files_message(total: usize, errors: &[IoError]) -> String {
    match errors {
        [one] => one.to_string(),
        many => {
            let each: Vec<String> = many.iter().map(ToString::to_string).collect();
            format!(
                "{} of {total} files could not be read — nothing was loaded, the session stays\n{}",
                many.len(),
                each.join("\n")
            )
        }
    }
}

/// What a successful action does to the message bar.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Feedback {
    /// Leaves it as it is.
    Quiet,
    /// Clears it (new data or a new robot loaded cleanly).
    Clear,
    /// Says something that is not a failure (meshes that were not found).
    Notice(String),
}

/// A change's outcome.
pub type Outcome = Result<Feedback, AppError>;

pub(super) fn quiet<E: Into<AppError>>(r: Result<(), E>) -> Outcome {
    r.map(|()| Feedback::Quiet).map_err(Into::into)
}
