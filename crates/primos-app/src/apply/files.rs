//! Files in and out of the editor, the same way natively and in a browser: whatever arrives — a
//! dialog's pick, a drop, bytes from the web — becomes [`Picked`] files, sorted by kind
//! (demonstrations, a saved model, a URDF with its meshes); exports go through `save_text`. These
//! are the file actions' handlers: a bad file is an error for [`PrimosApp::apply`] to show, and
//! the session stays as it was.

use crate::PrimosApp;
use crate::action::{FileKind, Picked};
use crate::editor::Editor;
use crate::error::{AppError, Feedback, Outcome, quiet};
#[cfg(not(target_arch = "wasm32"))]
use crate::platform::dialogs;
use crate::robot_ref::{EmbeddedRobot, PickedThenDisk, RobotRef};
use primos_io::Source;
use primos_io::files::Inputs;
use primos_robot::MemoryMeshes;

/// Mesh extensions a robot pick may carry.
const MESH_EXTENSIONS: [&str; 3] = ["stl", "dae", "obj"];

impl PrimosApp {
    /// Loads what the user gave: a URDF (with any meshes picked alongside), a saved model, or
    /// demonstration files.
    pub(crate) fn open_files(&mut self, files: Vec<Picked>) -> Outcome {
        if files.is_empty() {
            return Ok(Feedback::Quiet);
        }
        if let Some(urdf) = files
            .iter()
            .position(|f| matches!(f.extension().as_str(), "urdf" | "xacro"))
        {
            return self.open_robot(&files, urdf);
        }
        // a skeleton (SPEC §12): an ASF alone is a robot; with its AMC motions, or a BVH, it is
        // the data's robot too
        if let Some(skeleton) = files
            .iter()
            .position(|f| matches!(f.extension().as_str(), "asf" | "bvh"))
        {
            let motions = files
                .iter()
                .any(|f| matches!(f.extension().as_str(), "amc" | "bvh"));
            if !motions {
                return self.open_robot(&files, skeleton);
            }
            let sources: Vec<Source> = files
                .iter()
                .map(|f| Source {
                    file: f.name.clone(),
                    bytes: f.bytes.clone(),
                })
                .collect();
            self.load_sources(&sources)?;
            self.in_use.data = picked_files(&files, |f| !matches!(f.extension().as_str(), "asf"));
            return self.open_robot(&files, skeleton);
        }
        // a session embeds a model or demonstrations: recognise it first
        if files.len() == 1 && primos_io::session::is_session(&files[0].bytes) {
            let dir = files[0].path.as_deref().and_then(std::path::Path::parent);
            return self.open_session(&files[0].name, &files[0].bytes, dir);
        }
        if files.len() == 1 && files[0].is_model() {
            return self.load_model(&files[0].name, &files[0].bytes);
        }
        if let Some(f) = files
            .iter()
            .find(|f| MESH_EXTENSIONS.contains(&f.extension().as_str()))
        {
            return Err(AppError::LoneMesh {
                file: f.name.clone(),
            });
        }
        let in_use = picked_files(&files, |_| true);
        let sources: Vec<Source> = files
            .into_iter()
            .map(|f| Source {
                file: f.name,
                bytes: f.bytes,
            })
            .collect();
        let installed = self.load_sources(&sources)?;
        self.in_use.data = in_use;
        Ok(installed)
    }

    /// Replaces the demonstrations (keeps the session when the files are bad).
    fn load_sources(&mut self, sources: &[Source]) -> Outcome {
        let dataset = primos_io::demos::dataset_from_every_source(sources, &self.read_options)
            .map_err(|errors| AppError::Files {
                total: sources.len(),
                errors,
            })?;
        // a dataset folder's files are named after the folder (`so101_pick/meta/info.json`)
        let roots: Vec<&str> = sources
            .iter()
            .filter_map(|s| {
                s.file
                    .strip_suffix(primos_io::lerobot::INFO)
                    .or_else(|| s.file.strip_suffix(primos_io::rosbag::METADATA))
            })
            .collect();
        let name = match (sources, roots.as_slice()) {
            ([one], _) => one.file.clone(),
            (_, [root]) if !root.is_empty() => root.trim_end_matches('/').to_string(),
            (many, _) => format!("{} files", many.len()),
        };
        let contexts = sources
            .iter()
            .find(|s| primos_io::demos::is_contexts_file(&s.file));
        let robot_type = primos_io::lerobot::robot_type_of_sources(sources);
        let installed = self.install_dataset(dataset, name, robot_type)?;
        match contexts {
            Some(c) => self.attach_contexts(c, installed),
            None => Ok(installed),
        }
    }

    /// The demonstrations' contexts (SPEC §13) from a contexts file: the editor conditions on
    /// them. A bad file, or one without a row for every demonstration, is said and the data
    /// stay, without contexts; `installed` is what installing the data said.
    fn attach_contexts(&mut self, source: &Source, installed: Feedback) -> Outcome {
        let table =
            primos_io::contexts::parse_contexts(&source.file, &source.bytes).and_then(|c| {
                let names: Vec<&str> = self
                    .editor
                    .dataset()
                    .map(|d| d.demos().iter().map(|x| x.name()).collect())
                    .unwrap_or_default();
                c.for_demos(&names, None)
            });
        let said = match table {
            Ok((names, values)) => {
                let table = crate::editor::ContextTable {
                    file: source.file.clone(),
                    names,
                    values,
                };
                self.editor
                    .set_context_table(Some(table))
                    .map_err(AppError::Fit)?;
                self.editor.context_note().map(str::to_string)
            }
            Err(e) => Some(format!("the contexts are not used: {e}")),
        };
        Ok(match (said, installed) {
            (Some(note), Feedback::Notice(before)) => Feedback::Notice(format!("{before}\n{note}")),
            (Some(note), _) => Feedback::Notice(note),
            (None, installed) => installed,
        })
    }

    /// Replaces the demonstrations by `dataset`, named `name` (the session stays when its fit
    /// fails); a LeRobot `robot_type` that fixes the values' units sets them, and says so first.
    fn install_dataset(
        &mut self,
        dataset: primos_math::Dataset,
        name: String,
        robot_type: Option<String>,
    ) -> Outcome {
        let recorded = robot_type.and_then(|t| {
            let units = primos_robot::units::from_robot_type(&t, &dataset.largest_values())?;
            Some((format!("robot_type {t}"), units))
        });
        let installed = self.install_demonstrations(dataset, name)?;
        let Some((from, units)) = recorded else {
            return Ok(installed);
        };
        self.editor.set_units(&units)?;
        let note =
            primos_robot::units::units_note(&from, self.editor.units(), self.editor.dof_names());
        Ok(match installed {
            Feedback::Notice(before) => Feedback::Notice(format!("{note}\n{before}")),
            _ => Feedback::Notice(note),
        })
    }

    /// [`Self::install_dataset`] without units: the editor on `dataset`, and a built-in robot
    /// that follows the data.
    fn install_demonstrations(&mut self, dataset: primos_math::Dataset, name: String) -> Outcome {
        // a built-in robot follows the data: a person for the CMU channels, else the Panda
        let cmu = primos_robot::cmu::is_cmu_data(dataset.dofs());
        let builtin = match (&self.robot_source, cmu) {
            (RobotRef::Builtin, true) => Some(RobotRef::BuiltinCmu),
            (RobotRef::BuiltinCmu, false) => Some(RobotRef::Builtin),
            _ => None,
        };
        let editor = Editor::new(
            dataset,
            name,
            self.editor.robot().clone(),
            self.fit_settings(),
        )
        .map_err(AppError::Fit)?;
        self.install_editor(editor);
        if let Some(source) = builtin {
            let (robot, notes) = source.load(None, &Inputs::new())?;
            let said = self.install_robot(robot, &[], source);
            return Ok(match (said, notes.is_empty()) {
                (Feedback::Notice(n), _) => Feedback::Notice(n),
                (_, false) => Feedback::Notice(notes.join("\n")),
                (_, true) => Feedback::Clear,
            });
        }
        let note = self.editor.fit_root_to_ground();
        // the view frames the new movement (on the robot it stands on)
        self.state.arm.frame(&self.editor);
        Ok(match note {
            Some(note) => Feedback::Notice(note),
            None => Feedback::Clear,
        })
    }

    fn open_robot(&mut self, files: &[Picked], urdf: usize) -> Outcome {
        let file = &files[urdf];
        let mut meshes = MemoryMeshes::default();
        for f in files
            .iter()
            .filter(|f| MESH_EXTENSIONS.contains(&f.extension().as_str()))
        {
            meshes
                .files
                .insert(f.file_name().to_string(), f.bytes.clone());
        }
        #[cfg(not(target_arch = "wasm32"))]
        let disk = file.path.as_ref().map(|path| {
            let dir = path.parent().unwrap_or(std::path::Path::new(""));
            primos_robot::FileMeshes::new(dir, &self.state.robot.package_paths())
        });
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(path) = &file.path
            && meshes.files.is_empty()
        {
            // on disk alone: package:// and relative paths resolve around the file
            let package_paths = self.state.robot.package_paths();
            let read = Inputs::new();
            let loaded = primos_robot::load_urdf_found(path, &package_paths, &read)?;
            let source = RobotRef::urdf(path, &package_paths);
            let installed = self.install_loaded(loaded, source);
            self.in_use.robot = read;
            return Ok(installed);
        }
        let text = std::str::from_utf8(&file.bytes).map_err(|_| AppError::NotText {
            file: file.name.clone(),
        })?;
        // meshes picked together first, then (natively) what the URDF's folder and the package
        // paths hold; the session embeds every mesh read
        let source = PickedThenDisk {
            picked: &meshes,
            #[cfg(not(target_arch = "wasm32"))]
            disk: disk.as_ref().map(|d| d as &dyn primos_robot::MeshSource),
            #[cfg(target_arch = "wasm32")]
            disk: None,
        };
        let (robot, warnings, mut embedded) = EmbeddedRobot::load(&file.name, text, &source)?;
        embedded.name = file.file_name().to_string();
        let installed = self.install_robot(robot, &warnings, RobotRef::Embedded(embedded));
        self.in_use.robot = picked_files(files, |_| true);
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(disk) = disk {
            self.in_use.robot.extend(disk.inputs);
        }
        Ok(installed)
    }

    /// Replaces the session by a saved model (SPEC model file); keeps it when the file is bad.
    fn load_model(&mut self, name: &str, bytes: &[u8]) -> Outcome {
        let model = primos_io::parse_model(name, bytes)?;
        let recorded = model.units().cloned();
        let editor = Editor::from_model(model, name.to_string(), self.editor.robot().clone())
            .map_err(|source| AppError::Model {
                file: name.to_string(),
                source,
            })?;
        self.install_editor(editor);
        // the units its data were recorded in, as the data themselves would set them
        let Some(recorded) = recorded else {
            return Ok(Feedback::Clear);
        };
        let units: Vec<primos_robot::units::Unit> = recorded
            .dofs
            .iter()
            .map(|u| primos_robot::units::Unit::parse(u).unwrap_or_default())
            .collect();
        self.editor.set_units(&units)?;
        let note = primos_robot::units::units_note(
            &format!("{} (the model's data)", recorded.from),
            self.editor.units(),
            self.editor.dof_names(),
        );
        Ok(Feedback::Notice(note))
    }

    /// Files or folders on disk: folders expand to their CSV/JSON files (SPEC §1); a LeRobot
    /// dataset or a bag folder (SPEC §11), or a folder of bags, is read from disk as it is.
    #[cfg(not(target_arch = "wasm32"))]
    pub(crate) fn open_paths(&mut self, paths: &[std::path::PathBuf]) -> Outcome {
        use primos_io::files::{Input, expand_inputs, load_dataset_with};
        // dataset folders, and AMC motions (their ASF is found beside them), are read from disk
        let amc = |p: &std::path::Path| primos_io::amc::is_amc_file(&p.display().to_string());
        if expand_inputs(paths)?.iter().any(|i| match i {
            Input::Folder(_) => true,
            Input::File(p) => amc(p),
        }) {
            let read = Inputs::new();
            let dataset = load_dataset_with(paths, None, &self.read_options, &read)?;
            let name = match paths {
                [one] => one.display().to_string(),
                many => format!("{} folders", many.len()),
            };
            let robot_type = primos_io::files::lerobot_robot_type(paths, &read);
            let mut installed = self.install_dataset(dataset, name, robot_type)?;
            if let Some(file) = primos_io::files::contexts_beside(paths) {
                let source = primos_io::files::read_source(&file, &read)?;
                installed = self.attach_contexts(&source, installed)?;
            }
            self.in_use.data = read;
            // an ASF picked with its motions is their robot too
            let asf =
                |p: &&std::path::PathBuf| primos_io::amc::is_asf_file(&p.display().to_string());
            if let Some(skeleton) = paths.iter().find(asf) {
                return self.open_robot_file(skeleton, &[]);
            }
            return Ok(installed);
        }
        let mut expanded = primos_io::files::expand_paths(paths)?;
        // the contexts beside the files come with them (SPEC §13)
        if !expanded.is_empty()
            && let Some(file) = primos_io::files::contexts_beside(paths)
        {
            expanded.push(file);
        }
        let files = expanded
            .into_iter()
            .map(|path| {
                // what they are is known once read: `open_files` notes the data among them
                let source = primos_io::files::read_source(&path, &Inputs::new())?;
                Ok(Picked {
                    name: source.file,
                    path: Some(path),
                    bytes: source.bytes,
                })
            })
            .collect::<Result<Vec<_>, AppError>>()?;
        self.open_files(files)
    }

    /// A URDF on disk, with folders for its `package://` meshes.
    #[cfg(not(target_arch = "wasm32"))]
    pub(crate) fn open_robot_file(
        &mut self,
        urdf: &std::path::Path,
        package_paths: &[std::path::PathBuf],
    ) -> Outcome {
        let read = Inputs::new();
        let loaded = primos_robot::load_urdf_found(urdf, package_paths, &read)?;
        let source = match urdf.to_str() {
            Some(primos_robot::cmu::CMU_NAME) => RobotRef::BuiltinCmu,
            Some(primos_robot::cmu::PANDA_NAME) => RobotRef::Builtin,
            _ => RobotRef::urdf(urdf, package_paths),
        };
        let installed = self.install_loaded(loaded, source);
        self.in_use.robot = read;
        Ok(installed)
    }

    /// A second primitive to co-activate with (SPEC §13): a model file, or a session standing
    /// for its fit; the session stays as it was when the file is bad or its DoFs differ.
    pub(crate) fn coactivate_with(&mut self, file: Picked) -> Outcome {
        let second = if primos_io::session::is_session(&file.bytes) {
            primos_io::session::parse_session_data(&file.name, &file.bytes)?
                .fitted_model()
                .map_err(|source| AppError::Model {
                    file: file.name.clone(),
                    source,
                })?
        } else {
            primos_io::parse_model(&file.name, &file.bytes)?
        };
        let name = file.file_name().to_string();
        quiet(
            self.editor
                .start_coactivation(name, second, crate::editor::Activation::Blend),
        )
    }

    /// Asks for files of a kind and loads them: at once natively, through the inbox on the web.
    pub(crate) fn pick_files(&mut self, kind: FileKind) -> Outcome {
        let (what, extensions) = kind.filter();
        #[cfg(not(target_arch = "wasm32"))]
        if kind == FileKind::Coactivation {
            let Some(path) =
                dialogs::pick_files(what, extensions).and_then(|p| p.into_iter().next())
            else {
                return Ok(Feedback::Quiet);
            };
            // a model to co-activate with: read, not in use (the session does not keep it)
            let source = primos_io::files::read_source(&path, &Inputs::new())?;
            return self.coactivate_with(Picked {
                name: source.file,
                path: Some(path),
                bytes: source.bytes,
            });
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            match dialogs::pick_files(what, extensions) {
                Some(paths) => self.open_paths(&paths),
                None => Ok(Feedback::Quiet),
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
                    let action = match (kind, files.pop()) {
                        (FileKind::Coactivation, Some(file)) => {
                            crate::action::Action::CoactivateWith(file)
                        }
                        (_, last) => {
                            files.extend(last);
                            crate::action::Action::OpenFiles(files)
                        }
                    };
                    crate::platform::web::deliver(&inbox, ctx.as_ref(), action);
                }
            });
            Ok(Feedback::Quiet)
        }
    }

    /// Asks for a folder of demonstrations (native).
    #[cfg(not(target_arch = "wasm32"))]
    pub(crate) fn pick_folder(&mut self) -> Outcome {
        match dialogs::pick_folder() {
            Some(dir) => self.open_paths(&[dir]),
            None => Ok(Feedback::Quiet),
        }
    }
}

/// The files on disk among `files` that `keep` takes: what a pick puts in use.
fn picked_files(files: &[Picked], keep: impl Fn(&Picked) -> bool) -> Inputs {
    Inputs::of_files(
        files
            .iter()
            .filter(|f| keep(f))
            .filter_map(|f| f.path.as_deref()),
    )
}
