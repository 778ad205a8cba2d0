//! Session files (`primos.session`, version 1): everything needed to reopen the editor as it was
//! — the editable state ([`EditState`]), the demonstrations embedded (or the model when there
//! are none), the robot (built in, or the URDF's path and package paths), the camera and the
//! playback phase. *File → Save session…* writes one; opening or dropping one replaces the
//! session (a bad one is reported and the current session stays).

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::PrimosApp;
use super::action::{AppError, Feedback, Outcome};
use super::editor::{EditState, Editor};
use crate::io::session::{SESSION_FORMAT, SESSION_VERSION, parse_session_data};
use crate::render::OrbitCamera;

/// Where the session's robot came from.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobotRef {
    /// The built-in Panda.
    #[default]
    Builtin,
    /// A URDF on disk, with the folders its `package://` meshes were found in.
    Urdf {
        urdf: String,
        package_paths: Vec<String>,
    },
    /// Files picked or dropped (not reopened from the session: the built-in Panda stands in).
    Picked { name: String },
}

impl RobotRef {
    /// A URDF on disk and its package folders.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn urdf(urdf: &std::path::Path, package_paths: &[std::path::PathBuf]) -> Self {
        Self::Urdf {
            urdf: urdf.display().to_string(),
            package_paths: package_paths
                .iter()
                .map(|p| p.display().to_string())
                .collect(),
        }
    }
}

/// The session file's members other than its data (which `io::session` reads).
#[derive(Debug, Serialize, Deserialize)]
struct Head {
    state: EditState,
    #[serde(default)]
    robot: RobotRef,
    #[serde(default)]
    camera: Option<OrbitCamera>,
    #[serde(default)]
    phase: f64,
}

pub use crate::io::session::is_session;

impl PrimosApp {
    /// The session as a file's text.
    pub fn session_text(&self) -> Result<String, AppError> {
        let json = |text: String| {
            serde_json::from_str::<serde_json::Value>(&text).map_err(|e| {
                AppError::Io(crate::io::IoError::Serialize {
                    what: "session",
                    reason: e.to_string(),
                })
            })
        };
        let (demonstrations, model) = match self.editor.dataset() {
            Some(d) => (Some(json(crate::io::demos_to_json(d)?)?), None),
            None => (
                None,
                Some(json(crate::io::model_to_json(self.editor.model())?)?),
            ),
        };
        let doc = serde_json::json!({
            "format": SESSION_FORMAT,
            "version": SESSION_VERSION,
            "name": self.editor.dataset_name(),
            "state": self.editor.edit_state(),
            "robot": self.robot_source,
            "camera": self.state.arm.camera,
            "phase": self.editor.phase(),
            "demonstrations": demonstrations,
            "model": model,
        });
        serde_json::to_string_pretty(&doc).map_err(|e| {
            AppError::Io(crate::io::IoError::Serialize {
                what: "session",
                reason: e.to_string(),
            })
        })
    }

    /// Opens a session file's text; on any error the current session stays.
    pub(super) fn open_session(&mut self, file: &str, bytes: &[u8]) -> Outcome {
        let data = parse_session_data(file, bytes)?;
        let head: Head = serde_json::from_slice(bytes).map_err(|e| AppError::Session {
            file: file.to_string(),
            reason: e.to_string(),
        })?;
        let mut notices = Vec::new();
        let robot = match &head.robot {
            RobotRef::Builtin => crate::robot::panda::builtin_panda()?.0,
            #[cfg(not(target_arch = "wasm32"))]
            RobotRef::Urdf {
                urdf,
                package_paths,
            } => {
                let paths: Vec<std::path::PathBuf> =
                    package_paths.iter().map(std::path::PathBuf::from).collect();
                let (robot, warnings) =
                    crate::robot::load_urdf_file(std::path::Path::new(urdf), &paths)?;
                notices.extend(warnings.into_iter().map(|w| w.0));
                robot
            }
            #[cfg(target_arch = "wasm32")]
            RobotRef::Urdf { urdf, .. } => {
                notices.push(format!(
                    "the session's robot {urdf} is a file path, which a browser cannot open: \
                     showing the built-in Panda (open the URDF with its meshes)"
                ));
                crate::robot::panda::builtin_panda()?.0
            }
            RobotRef::Picked { name } => {
                notices.push(format!(
                    "the session's robot {name} was picked from files: showing the built-in \
                     Panda (open the URDF with its meshes again)"
                ));
                crate::robot::panda::builtin_panda()?.0
            }
        };
        let robot = Arc::new(robot);
        let state = &head.state;
        let mut editor = match (data.dataset, data.model) {
            (Some(dataset), _) => Editor::fitted(
                dataset,
                state.used.clone(),
                data.name,
                robot,
                state.settings.clone(),
            )
            .map_err(AppError::Fit)?,
            (None, Some(model)) => {
                Editor::from_model(model, data.name, robot).map_err(|source| AppError::Model {
                    file: file.to_string(),
                    source,
                })?
            }
            (None, None) => {
                return Err(AppError::Session {
                    file: file.to_string(),
                    reason: "it has neither demonstrations nor a model".into(),
                });
            }
        };
        editor.restore(state)?;
        editor.set_phase(head.phase);
        self.install_editor(editor);
        self.robot_source = head.robot;
        if let Some(camera) = head.camera {
            self.state.arm.camera = Some(camera);
        }
        Ok(if notices.is_empty() {
            Feedback::Clear
        } else {
            Feedback::Notice(notices.join("\n"))
        })
    }
}
