//! Files in and out of the editor, the same way natively and in a browser: whatever arrives — a
//! dialog's pick, a drop, bytes from the web — becomes [`Picked`] files, sorted by kind
//! (demonstrations, a saved model, a URDF with its meshes); exports go through [`save_text`].
//! A bad file only sets the message: the session stays as it was.

use std::sync::{Arc, Mutex};

use super::PrimosApp;
use crate::io::Source;
use crate::io::model::MODEL_FORMAT;
use crate::robot::MemoryMeshes;

/// One file the user gave the editor.
#[derive(Debug, Clone)]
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

    fn extension(&self) -> String {
        std::path::Path::new(&self.name)
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or_default()
            .to_ascii_lowercase()
    }

    fn file_name(&self) -> &str {
        self.name.rsplit(['/', '\\']).next().unwrap_or(&self.name)
    }

    fn is_model(&self) -> bool {
        self.extension() == "json"
            && self
                .bytes
                .windows(MODEL_FORMAT.len() + 2)
                .any(|w| w[0] == b'"' && &w[1..w.len() - 1] == MODEL_FORMAT.as_bytes())
    }
}

/// Files that arrive later (an async dialog on the web), picked up at the next frame.
pub type Inbox = Arc<Mutex<Vec<Vec<Picked>>>>;

/// Mesh extensions a robot pick may carry.
const MESH_EXTENSIONS: [&str; 3] = ["stl", "dae", "obj"];

impl PrimosApp {
    /// Loads what the user gave: a URDF (with any meshes picked alongside), a saved model, or
    /// demonstration files.
    pub fn open_files(&mut self, files: Vec<Picked>) {
        if files.is_empty() {
            return;
        }
        if let Some(urdf) = files.iter().position(|f| f.extension() == "urdf") {
            self.open_robot(&files, urdf);
        } else if files.len() == 1 && files[0].is_model() {
            self.load_model(&files[0].name, &files[0].bytes);
        } else if let Some(f) = files
            .iter()
            .find(|f| MESH_EXTENSIONS.contains(&f.extension().as_str()))
        {
            self.message = Some(format!(
                "{}: a mesh alone cannot be loaded; pick it together with its .urdf file",
                f.name
            ));
        } else {
            let sources: Vec<Source> = files
                .into_iter()
                .map(|f| Source {
                    file: f.name,
                    bytes: f.bytes,
                })
                .collect();
            self.load_sources(&sources);
        }
    }

    fn open_robot(&mut self, files: &[Picked], urdf: usize) {
        let file = &files[urdf];
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(path) = &file.path {
            // on disk: package:// and relative paths resolve around the file and the package paths
            let package_paths: Vec<std::path::PathBuf> = self
                .prefs
                .package_paths
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .map(std::path::PathBuf::from)
                .collect();
            match crate::robot::load_urdf_file(path, &package_paths) {
                Ok((robot, warnings)) if warnings.is_empty() || files.len() == 1 => {
                    self.message = super::warnings_message(&warnings);
                    self.install_robot(robot);
                    return;
                }
                // meshes missing on disk: try the files picked together
                Ok(_) => {}
                Err(e) => {
                    self.message = Some(e.to_string());
                    return;
                }
            }
        }
        let Ok(text) = std::str::from_utf8(&file.bytes) else {
            self.message = Some(format!("{}: not a text file (UTF-8 expected)", file.name));
            return;
        };
        let mut meshes = MemoryMeshes::default();
        for f in files.iter().filter(|f| f.extension() != "urdf") {
            meshes
                .files
                .insert(f.file_name().to_string(), f.bytes.clone());
        }
        self.load_robot(&file.name, text, meshes);
    }

    /// Replaces the session by a saved model (SPEC model file); keeps it when the file is bad.
    pub fn load_model(&mut self, name: &str, bytes: &[u8]) {
        let result = crate::io::parse_model(name, bytes)
            .map_err(|e| e.to_string())
            .and_then(|model| {
                super::state::Editor::from_model(model, name.to_string(), self.editor.robot.clone())
                    .map_err(|e| format!("{name}: {e}"))
            });
        match result {
            Ok(editor) => {
                self.editor = editor;
                self.message = None;
                self.analysis = None;
                self.data_loaded();
            }
            Err(e) => self.message = Some(e),
        }
    }

    /// Files dropped on the window this frame: read at once natively, asynchronously (through
    /// the inbox) in a browser.
    pub(super) fn take_dropped_files(&mut self, ctx: &eframe::egui::Context) {
        let dropped = ctx.input_mut(|i| std::mem::take(&mut i.raw.dropped_files));
        if dropped.is_empty() {
            return;
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            // natively a drop names files (or folders) on disk: read them like opened ones
            let paths: Vec<std::path::PathBuf> =
                dropped.iter().map(|d| d.path().to_path_buf()).collect();
            self.open_paths(&paths);
        }
        #[cfg(target_arch = "wasm32")]
        {
            let inbox = self.inbox.clone();
            let ctx = ctx.clone();
            wasm_bindgen_futures::spawn_local(async move {
                let mut files = Vec::with_capacity(dropped.len());
                for d in &dropped {
                    let name = d.path().display().to_string();
                    // a file the browser cannot read arrives empty and fails to parse, by name
                    let bytes = d.bytes_async().await.unwrap_or_default();
                    files.push(Picked::from_bytes(name, bytes));
                }
                if let Ok(mut q) = inbox.lock() {
                    q.push(files);
                }
                ctx.request_repaint();
            });
        }
    }

    /// Files or folders on disk: folders expand to their CSV/JSON files (SPEC §1).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn open_paths(&mut self, paths: &[std::path::PathBuf]) {
        let expanded = if paths.iter().any(|p| p.is_dir()) {
            match crate::io::files::expand_paths(paths) {
                Ok(p) => p,
                Err(e) => {
                    self.message = Some(e.to_string());
                    return;
                }
            }
        } else {
            paths.to_vec()
        };
        let mut files = Vec::with_capacity(expanded.len());
        for path in expanded {
            match std::fs::read(&path) {
                Ok(bytes) => files.push(Picked {
                    name: path.display().to_string(),
                    path: Some(path),
                    bytes,
                }),
                Err(e) => {
                    self.message = Some(format!("{}: cannot read it: {e}", path.display()));
                    return;
                }
            }
        }
        self.open_files(files);
    }

    /// Files that arrived since the last frame (async dialogs).
    pub(super) fn take_inbox(&mut self) {
        let batches: Vec<Vec<Picked>> = match self.inbox.lock() {
            Ok(mut q) => std::mem::take(&mut *q),
            Err(_) => return,
        };
        for files in batches {
            self.open_files(files);
        }
    }

    /// Asks for files of the given extensions and loads them.
    pub(super) fn pick_files(&mut self, what: &str, extensions: &[&str]) {
        #[cfg(not(target_arch = "wasm32"))]
        {
            if let Some(paths) = rfd::FileDialog::new()
                .add_filter(what, extensions)
                .pick_files()
            {
                self.open_paths(&paths);
            }
        }
        #[cfg(target_arch = "wasm32")]
        {
            let inbox = self.inbox.clone();
            let ctx = self.ctx.clone();
            let dialog = rfd::AsyncFileDialog::new().add_filter(what, extensions);
            wasm_bindgen_futures::spawn_local(async move {
                if let Some(handles) = dialog.pick_files().await {
                    let mut files = Vec::with_capacity(handles.len());
                    for h in handles {
                        files.push(Picked::from_bytes(h.file_name(), h.read().await));
                    }
                    if let Ok(mut q) = inbox.lock() {
                        q.push(files);
                    }
                    if let Some(ctx) = ctx {
                        ctx.request_repaint();
                    }
                }
            });
        }
    }

    /// Asks for a folder of demonstrations (native).
    #[cfg(not(target_arch = "wasm32"))]
    pub(super) fn pick_folder(&mut self) {
        if let Some(dir) = rfd::FileDialog::new().pick_folder() {
            self.open_paths(&[dir]);
        }
    }

    /// Saves a text export: a save dialog natively, a download in the browser.
    pub(super) fn save_text(&mut self, default_name: &str, text: String) {
        #[cfg(not(target_arch = "wasm32"))]
        {
            if let Some(path) = rfd::FileDialog::new()
                .set_file_name(default_name)
                .save_file()
            {
                let r = crate::io::files::write_text(&path, &text);
                self.report(r);
            }
        }
        #[cfg(target_arch = "wasm32")]
        {
            if let Err(e) = super::web::download(default_name, &text) {
                self.message = Some(format!("could not download {default_name}: {e}"));
            }
        }
    }
}
