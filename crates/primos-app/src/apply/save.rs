//! Files out of the editor: the save dialog natively and downloads in a browser (`save_bytes`,
//! `save_text`), the session file, and the exports with their limit warning. Handlers of the
//! file actions, as `files.rs` is for what comes in.

use crate::PrimosApp;
use crate::action::ExportKind;
#[cfg(target_arch = "wasm32")]
use crate::error::AppError;
use crate::error::{Feedback, Outcome};
#[cfg(not(target_arch = "wasm32"))]
use crate::platform::dialogs;

impl PrimosApp {
    /// Saves a binary export: a save dialog natively, a download of type `mime` in a browser.
    pub(crate) fn save_bytes(&mut self, default_name: &str, bytes: &[u8], mime: &str) -> Outcome {
        #[cfg(not(target_arch = "wasm32"))]
        {
            let _ = mime;
            if let Some(path) = dialogs::save_file(default_name, None) {
                primos_io::files::write_bytes(&path, bytes, &self.in_use.all())?;
            }
            Ok(Feedback::Quiet)
        }
        #[cfg(target_arch = "wasm32")]
        {
            crate::platform::web::download(default_name, bytes, mime).map_err(|reason| {
                AppError::Download {
                    file: default_name.to_string(),
                    reason,
                }
            })?;
            Ok(Feedback::Quiet)
        }
    }

    /// Saves the session: natively where the user picks ([`Self::save_session_to`]), a
    /// download in the browser.
    pub(crate) fn save_session(&mut self) -> Outcome {
        #[cfg(not(target_arch = "wasm32"))]
        {
            match dialogs::save_file("session.json", Some(crate::action::FileKind::Session)) {
                Some(path) => self.save_session_to(&path),
                None => Ok(Feedback::Quiet),
            }
        }
        #[cfg(target_arch = "wasm32")]
        {
            let text = self.session_text()?;
            self.save_text("session.json", text)
        }
    }

    /// Saves a text export: a save dialog natively, a download in the browser.
    pub(crate) fn save_text(&mut self, default_name: &str, text: String) -> Outcome {
        #[cfg(not(target_arch = "wasm32"))]
        {
            if let Some(path) = dialogs::save_file(default_name, None) {
                primos_io::files::write_text(&path, &text, &self.in_use.all())?;
            }
            Ok(Feedback::Quiet)
        }
        #[cfg(target_arch = "wasm32")]
        {
            self.save_bytes(default_name, text.as_bytes(), "application/json")
        }
    }
}

#[cfg(not(target_arch = "wasm32"))]
impl PrimosApp {
    /// Writes the session to `path` (URDF paths relative to its folder where they can be),
    /// atomically: over any file but those in use (the demonstrations' and the robot's) — a
    /// session opened from `path` is saved back to it.
    pub fn save_session_to(&mut self, path: &std::path::Path) -> Outcome {
        let text = self.session_text_in(path.parent())?;
        primos_io::files::write_text(path, &text, &self.in_use.all())?;
        Ok(Feedback::Quiet)
    }
}

impl PrimosApp {
    /// Writes one export (SPEC §9) where the user picks; warns (does not refuse) when exported
    /// trajectories leave the robot's limits.
    pub(crate) fn export(&mut self, kind: ExportKind) -> Outcome {
        let (steps, duration) = (self.state.export.steps, self.editor.duration());
        let mut warning = None;
        let (file, text) = match kind {
            ExportKind::Trajectories => {
                let trajectories = self.editor.export_trajectories(steps, duration)?;
                warning = limits_warning(&trajectories);
                (
                    "trajectories.json",
                    primos_io::trajectories_to_json(&trajectories)?,
                )
            }
            ExportKind::EndEffector => (
                "end_effector.json",
                primos_io::end_effector_to_json(
                    &self.editor.export_end_effector(steps, duration)?,
                )?,
            ),
            ExportKind::Model => ("model.json", primos_io::model_to_json(self.editor.model())?),
        };
        let saved = self.save_text(file, text)?;
        Ok(warning.map_or(saved, Feedback::Notice))
    }
}

/// What an export of `t` should tell the user about the robot's limits (`None`: all within).
pub fn limits_warning(t: &primos_io::Trajectories) -> Option<String> {
    let outside = t.outside_limits();
    (!outside.is_empty()).then(|| {
        format!(
            "{} of {} trajectories of this export leave a joint limit of the robot ({}): the \
             file's \"limits\" say where",
            outside.len(),
            t.trajectories.len(),
            outside.join(", ")
        )
    })
}
