//! Everything the editor can be asked to do, as plain data: panels, shortcuts, drops and the
//! launch describe a change as an [`Action`] (with its payload types: files picked or fetched,
//! the tab to show); `apply` carries it out, and is the one place where a failure becomes the
//! message bar. Nothing here runs anything, so every layer of the editor may import it.

use std::sync::{Arc, Mutex};

use crate::editor::FitSettings;

/// What a dialog asks the user for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    Demonstrations,
    Model,
    /// A session file.
    Session,
    /// A URDF with its meshes.
    Robot,
    /// A second primitive to co-activate with: a model or a session (SPEC §13).
    Coactivation,
}

impl FileKind {
    /// The dialog's filter: a name and the extensions.
    pub fn filter(self) -> (&'static str, &'static [&'static str]) {
        match self {
            Self::Demonstrations => (
                "demonstrations (CSV, JSON, ROS 2 bags, AMC with its ASF, BVH)",
                &["csv", "json", "txt", "tsv", "mcap", "amc", "asf", "bvh"],
            ),
            Self::Model => ("primos model (JSON)", &["json"]),
            Self::Session => ("primos session (JSON)", &["json"]),
            Self::Coactivation => ("primos model or session (JSON)", &["json"]),
            Self::Robot => (
                "URDF and meshes, ASF or BVH skeletons",
                &["urdf", "xacro", "stl", "dae", "obj", "asf", "bvh"],
            ),
        }
    }
}

/// What an export writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportKind {
    /// The trajectories file (SPEC §9): mean, current α, samples.
    Trajectories,
    /// The end effector's path along the same movements.
    EndEffector,
    /// The model file.
    Model,
}

/// One change asked of the editor.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Files picked, dropped or fetched: a URDF with meshes, a model, or demonstrations.
    OpenFiles(Vec<Picked>),
    /// Files or folders on disk.
    #[cfg(not(target_arch = "wasm32"))]
    OpenPaths(Vec<std::path::PathBuf>),
    /// A URDF on disk, with folders for its `package://` meshes.
    #[cfg(not(target_arch = "wasm32"))]
    OpenRobotFile {
        urdf: std::path::PathBuf,
        package_paths: Vec<std::path::PathBuf>,
    },
    /// A file fetched for a link (the page's `?open=`, the example session).
    OpenFetched(Fetched),
    /// The example session (the built-in pouring set with a via-point).
    OpenExample,
    /// The link that opens the current session, to the clipboard.
    CopyLink,
    /// Ask for files with a dialog.
    PickFiles(FileKind),
    /// Ask for a folder of demonstrations.
    #[cfg(not(target_arch = "wasm32"))]
    PickFolder,
    LoadBuiltinSet,
    LoadBuiltinRobot,
    /// Refit the demonstrations with these settings.
    ApplySettings(FitSettings),
    SetVisible {
        demo: usize,
        shown: bool,
    },
    SetSlider {
        component: usize,
        value: f64,
    },
    ResetSliders,
    /// The sliders drawn from the active distribution.
    SampleSliders,
    /// `count` samples; `None`: a fresh seed.
    DrawSamples {
        count: usize,
        seed: Option<u64>,
    },
    ClearSamples,
    /// Start or stop animating a component from −3 to 3.
    ToggleSweep(usize),
    /// Draw ω̄ ± Ω_c in the plots (or nothing).
    ShowPrincipal(Option<usize>),
    AddVia {
        dof: usize,
        phase: f64,
        value: f64,
    },
    MoveVia {
        index: usize,
        phase: f64,
        value: f64,
    },
    RemoveVia(usize),
    /// The end effector at `target` (world, metres) at `phase`: moves the task-space via-point
    /// at that phase or adds one (the 3D view's handle).
    PlaceTaskVia {
        phase: f64,
        target: [f64; 3],
    },
    /// Typed coordinates of task-space via-point `index`.
    SetTaskTarget {
        index: usize,
        target: [f64; 3],
    },
    /// Task-space via-point `index` on link `link` (an index into the robot's links).
    SetTaskLink {
        index: usize,
        link: usize,
    },
    RemoveTaskVia(usize),
    /// *Sample* and *Draw* keep only movements within the robot's limits (or all).
    SetWithinLimits(bool),
    TogglePlay,
    SetPhase(f64),
    SetDuration(f64),
    SetMapping {
        dof: usize,
        joint: Option<usize>,
    },
    /// The unit of a DoF's values on its joint (rad, deg, LeRobot's range).
    SetUnit {
        dof: usize,
        unit: primos_robot::units::Unit,
    },
    /// A skeleton's root translation scale (SPEC §12).
    SetRootScale(f64),
    /// The context of kept column `column` (SPEC §13): the movement conditioned on it.
    SetContext {
        column: usize,
        value: f64,
    },
    /// Every context column back at its mean.
    ResetContext,
    /// Condition on the context, or not.
    SetContextActive(bool),
    /// The context ridge ρ (`None`: the model's leave-one-out choice).
    SetContextRidge(Option<f64>),
    /// Three kept context columns that are a world position (x, y, z), or none.
    SetContextPosition(Option<[usize; 3]>),
    /// The context's target moved in the 3D view (world, metres): the three position columns.
    MoveContextTarget([f64; 3]),
    /// Co-activate the movement with the model or session in this file (SPEC §13).
    CoactivateWith(Picked),
    /// The co-activation's activations.
    SetActivation(crate::editor::Activation),
    /// Back to the movement alone.
    StopCoactivation,
    /// Complete demonstration `demo` from its first fraction `fraction` of frames (SPEC §13).
    Predict {
        demo: usize,
        fraction: f64,
    },
    /// The prior on show again.
    StopPrediction,
    AutoMapping,
    /// Frame the robot in the 3D view.
    FrameCamera,
    Export(ExportKind),
    /// Write the session (state, data, robot, view) to a file the editor reopens.
    SaveSession,
    /// Record the arm playing the current trajectory through the 3D view's camera, as a GIF.
    RecordGif,
    CancelRecording,
    StartAnalysis,
    StopAnalysis,
    /// Use demonstration `demo` in the fit or leave it out (refits).
    SetUsed {
        demo: usize,
        used: bool,
    },
    /// Select a demonstration in the inspector (or none).
    SelectDemo(Option<usize>),
    /// The sliders to a demonstration's α.
    SlidersToDemo(usize),
    /// Play a demonstration's recorded joints on the arm.
    ReplayDemo(usize),
    ShowTab(Tab),
    /// Back to the state before the last edit (a drag is one), or forward again.
    Undo,
    Redo,
    DismissMessage,
}

/// What the central panel shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tab {
    Plots,
    Demonstrations,
    Analysis,
}

/// One file the user gave the editor.
#[derive(Debug, Clone, PartialEq)]
pub struct Picked {
    /// Shown in messages; a file name on the web, a path natively.
    pub name: String,
    /// Where it is on disk, when it is (native): lets a URDF resolve `package://` paths.
    pub path: Option<std::path::PathBuf>,
    pub bytes: Vec<u8>,
}

impl Picked {
    /// A file from memory (web).
    pub fn from_bytes(name: impl Into<String>, bytes: Vec<u8>) -> Self {
        Self {
            name: name.into(),
            path: None,
            bytes,
        }
    }

    pub(crate) fn extension(&self) -> String {
        std::path::Path::new(&self.name)
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default()
    }

    pub(crate) fn file_name(&self) -> &str {
        self.name.rsplit(['/', '\\']).next().unwrap_or(&self.name)
    }

    pub(crate) fn is_model(&self) -> bool {
        self.extension() == "json" && primos_io::model::looks_like_model(&self.bytes)
    }
}

/// A file fetched for a link.
#[derive(Debug, Clone, PartialEq)]
pub struct Fetched {
    /// The page's address that opens this file (`…/index.html?open=PATH`).
    pub link: String,
    /// The URL fetched, for messages.
    pub url: String,
    /// The file's bytes, or why there are none (`HTTP 404 Not Found`, a network error).
    pub result: Result<Vec<u8>, String>,
    /// For a dataset's `meta/info.json` (SPEC §11): every file it names, by its path relative to
    /// the dataset (the metadata among them); empty for a file of its own.
    pub files: Vec<(String, Vec<u8>)>,
}

impl Fetched {
    /// The name of the dataset folder a `…/NAME/meta/info.json` URL names (`dataset` else).
    pub(crate) fn dataset_name(&self) -> String {
        let path = self.url.split(['?', '#']).next().unwrap_or(&self.url);
        path.strip_suffix(primos_io::lerobot::INFO)
            .and_then(|base| base.trim_end_matches('/').rsplit('/').next())
            .filter(|n| !n.is_empty())
            .unwrap_or("dataset")
            .to_string()
    }

    /// The file name the URL ends in (its path's last part), else the URL.
    pub(crate) fn file_name(&self) -> String {
        let path = self.url.split(['?', '#']).next().unwrap_or(&self.url);
        match path.rsplit('/').next() {
            Some(name) if !name.is_empty() => name.to_string(),
            _ => self.url.clone(),
        }
    }
}

/// What arrives later (an async dialog, a drop or a fetch on the web): actions applied at the
/// next frame.
pub type Inbox = Arc<Mutex<Vec<Action>>>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fetched_file_is_named_by_its_path() {
        let f = |url: &str| Fetched {
            link: String::new(),
            url: url.into(),
            result: Ok(Vec::new()),
            files: Vec::new(),
        };
        assert_eq!(
            f("http://lab/p/examples/s.json?x=1#y").file_name(),
            "s.json"
        );
        assert_eq!(f("http://lab/").file_name(), "http://lab/");
    }
}
