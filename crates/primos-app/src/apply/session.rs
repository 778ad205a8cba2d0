//! Session files (`primos.session`, version 1): everything needed to reopen the editor as it was
//! — the editable state ([`EditState`]), the demonstrations embedded (or the model when there
//! are none), the robot (built in, or the URDF's path and package paths), the camera and the
//! playback phase. *File → Save session…* writes one; opening or dropping one replaces the
//! session (a bad one is reported and the current session stays).

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::PrimosApp;
use crate::editor::{EditState, Editor};
use crate::error::{AppError, Feedback, Outcome};
use crate::robot_ref::RobotRef;
use primos_io::session::{SESSION_FORMAT, SESSION_VERSION, parse_session_data};
use primos_render::OrbitCamera;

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

/// A member's value, pretty-printed.
fn pretty<T: Serialize + ?Sized>(value: &T) -> Result<String, AppError> {
    serde_json::to_string_pretty(value).map_err(|e| {
        AppError::Io(primos_io::IoError::Serialize {
            what: "session",
            reason: e.to_string(),
        })
    })
}

impl PrimosApp {
    /// The session as a file's text (URDF paths as given).
    pub fn session_text(&self) -> Result<String, AppError> {
        self.session_text_in(None)
    }

    /// The session as the text of a file in folder `dir`: URDF paths relative to it where they
    /// can be (natively).
    pub fn session_text_in(&self, dir: Option<&std::path::Path>) -> Result<String, AppError> {
        // the data as their own files write them (compact): a session stays a few times
        // the size of its demonstrations
        let (demonstrations, model) = match self.editor.dataset() {
            Some(d) => (primos_io::demos_to_json(d)?, "null".to_string()),
            None => (
                "null".to_string(),
                primos_io::model_to_json(self.editor.model())?,
            ),
        };
        #[cfg(not(target_arch = "wasm32"))]
        let robot = match dir {
            Some(dir) => self.robot_source.relative_to(dir),
            None => self.robot_source.clone(),
        };
        #[cfg(target_arch = "wasm32")]
        let robot = {
            let _ = dir;
            self.robot_source.clone()
        };
        let mut members = vec![
            ("format", pretty(&SESSION_FORMAT)?),
            ("version", pretty(&SESSION_VERSION)?),
            ("name", pretty(&self.editor.dataset_name())?),
            ("state", pretty(&self.editor.edit_state())?),
            ("robot", pretty(&robot)?),
            ("camera", pretty(&self.state.arm.camera)?),
            ("phase", pretty(&self.editor.phase())?),
            ("demonstrations", demonstrations.trim_end().to_string()),
            ("model", model.trim_end().to_string()),
        ];
        // the demonstrations' contexts (SPEC §13), when they have some
        if let Some(csv) = self.editor.contexts_csv() {
            members.insert(7, ("contexts", pretty(&csv)?));
        }
        let body: Vec<String> = members
            .iter()
            .map(|(key, value)| format!("  \"{key}\": {}", value.replace('\n', "\n  ")))
            .collect();
        Ok(format!("{{\n{}\n}}\n", body.join(",\n")))
    }

    /// Opens a session file's text, read in folder `dir` (where relative URDF paths start);
    /// on any error the current session stays.
    pub(crate) fn open_session(
        &mut self,
        file: &str,
        bytes: &[u8],
        dir: Option<&std::path::Path>,
    ) -> Outcome {
        let data = parse_session_data(file, bytes)?;
        let head: Head = serde_json::from_slice(bytes).map_err(|e| AppError::Session {
            file: file.to_string(),
            reason: e.to_string(),
        })?;
        let robot_read = primos_io::files::Inputs::new();
        let (robot, notices) = head.robot.load(dir, &robot_read)?;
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
        if let Some(contexts) = &data.contexts {
            let names: Vec<&str> = editor
                .dataset()
                .map(|d| d.demos().iter().map(|x| x.name()).collect())
                .unwrap_or_default();
            let (names, values) = contexts.for_demos(&names, None)?;
            let table = crate::editor::ContextTable {
                file: file.to_string(),
                names,
                values,
            };
            editor
                .set_context_table(Some(table))
                .map_err(AppError::Fit)?;
        }
        editor.restore(state)?;
        editor.set_phase(head.phase);
        self.install_editor(editor);
        // its data were in the session file; its robot may be files on disk
        self.in_use.robot = robot_read;
        #[cfg(not(target_arch = "wasm32"))]
        {
            self.robot_source = head.robot.resolved_in(dir);
        }
        #[cfg(target_arch = "wasm32")]
        {
            self.robot_source = head.robot;
        }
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
