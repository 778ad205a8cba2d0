//! Files on disk. Dataset arguments (SPEC §1): a folder means every `*.csv` and `*.json` in it,
//! sorted by file name, except `contexts.csv`; files are read as given.
//!
//! Nothing is lost: every file primos reads goes through [`read_file`], which takes regular files
//! only, at most [`MAX_FILE_BYTES`], and notes the file's identity (device and inode, so a hard
//! link or another spelling of the path is the same file) in the [`Inputs`] the caller hands
//! it — a command's own set, or the editor's set of the files in use; every file primos writes
//! goes through [`write_bytes`], which refuses a target that is one of the [`Inputs`] it is
//! given and writes atomically — a temporary file in the same folder, flushed and synced, then
//! renamed over the target, so a failure (a full disk) leaves the old file as it was.

use std::collections::HashMap;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::amc::SkeletonText;
use super::demos::{
    Source, dataset_from_files, is_contexts_file, options_for, parse_file, parse_folder,
};
use super::error::{IoError, Location, Problem, Result};
use super::folder::Folder;
use super::read_options::ReadOptions;
use primos_math::Dataset;

/// The most bytes one input file may hold: 2 GiB, more than any recording of demonstrations,
/// a model or a robot; an endless file (`/dev/zero`) stops there instead of exhausting memory.
pub const MAX_FILE_BYTES: u64 = 2 << 30;

/// A file's identity on disk: (device, inode) where the system has them, else its canonical
/// path.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
struct FileId(u64, u64, Option<PathBuf>);

impl FileId {
    #[cfg(unix)]
    fn of(meta: &std::fs::Metadata, _path: &Path) -> Self {
        use std::os::unix::fs::MetadataExt;
        Self(meta.dev(), meta.ino(), None)
    }

    #[cfg(not(unix))]
    fn of(_meta: &std::fs::Metadata, path: &Path) -> Self {
        Self(
            0,
            0,
            Some(path.canonicalize().unwrap_or_else(|_| path.to_path_buf())),
        )
    }
}

/// The files a run has read, each with the name it was read by: what its outputs must not
/// replace. A command owns one for its whole run and hands it to every read and every write;
/// the editor keeps one for the files in use (its demonstrations), so a session or a model it
/// opened may be saved over, a demonstration file never. Shared by the threads that read files
/// side by side (a set: 10 000 files are noted in linear time).
#[derive(Debug, Default)]
pub struct Inputs(Mutex<std::collections::HashSet<(FileId, String)>>);

impl Inputs {
    /// No file read yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// The files at `paths` as they are now (each existing regular file noted by its identity):
    /// for bytes that were read before it was known what they are (the editor's picks).
    pub fn of_files<'a>(paths: impl IntoIterator<Item = &'a Path>) -> Self {
        let inputs = Self::new();
        for path in paths {
            if let Ok(meta) = std::fs::metadata(path)
                && meta.is_file()
            {
                inputs.note(FileId::of(&meta, path), path.display().to_string());
            }
        }
        inputs
    }

    fn note(&self, id: FileId, name: String) {
        if let Ok(mut seen) = self.0.lock() {
            seen.insert((id, name));
        }
    }

    /// Every input of `other` noted here too.
    pub fn extend(&self, other: Inputs) {
        let other = other.0.into_inner().unwrap_or_else(|e| e.into_inner());
        if let Ok(mut seen) = self.0.lock() {
            seen.extend(other);
        }
    }

    /// How many files have been noted.
    pub fn len(&self) -> usize {
        self.0.lock().map_or(0, |seen| seen.len())
    }

    /// `true` before any file is noted.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The input `path` is, if it is one: the name it was read by. An input counts while it is
    /// still there as it was read (a deleted file's inode may be given to a new one).
    fn input_at(&self, path: &Path) -> Option<String> {
        let meta = std::fs::metadata(path).ok()?;
        let id = FileId::of(&meta, path);
        let seen = self.0.lock().ok()?;
        seen.iter()
            .filter(|(known, _)| *known == id)
            .find(|(_, name)| {
                let read = Path::new(name);
                std::fs::metadata(read).is_ok_and(|m| FileId::of(&m, read) == id)
            })
            .map(|(_, name)| name.clone())
    }

    /// Refuses every one of `outputs` that is one of these inputs (the same file however
    /// named: another path, a link); call it before long work with every file a command will
    /// write.
    pub fn refuse_as_outputs<'a>(&self, outputs: impl IntoIterator<Item = &'a Path>) -> Result<()> {
        for output in outputs {
            if let Some(input) = self.input_at(output) {
                return Err(over_input(output, input));
            }
        }
        Ok(())
    }
}

impl Clone for Inputs {
    fn clone(&self) -> Self {
        let seen = self.0.lock().map(|s| s.clone()).unwrap_or_default();
        Self(Mutex::new(seen))
    }
}

/// Opens `path` for reading: a regular file (not a folder, a device or a pipe) of at most
/// [`MAX_FILE_BYTES`], noted in `inputs`; with the length it has now and its identity.
fn open_input(path: &Path, inputs: &Inputs) -> Result<(std::fs::File, u64, FileId)> {
    let file = path.display().to_string();
    let read_error = |source| IoError::Read {
        file: file.clone(),
        source,
    };
    // not opened unless a regular file: opening a FIFO (or a device) for reading waits for a
    // writer, and would hang here; checked again on what was opened (it may have changed)
    if !std::fs::metadata(path).map_err(read_error)?.is_file() {
        return Err(IoError::NotAFile { file });
    }
    let f = std::fs::File::open(path).map_err(read_error)?;
    let meta = f.metadata().map_err(read_error)?;
    if !meta.is_file() {
        return Err(IoError::NotAFile { file });
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(IoError::TooLarge {
            file,
            max: MAX_FILE_BYTES,
        });
    }
    let id = FileId::of(&meta, path);
    inputs.note(id.clone(), file);
    Ok((f, meta.len(), id))
}

/// Reads the whole of `f` into the start of `buffer`, refusing more than [`MAX_FILE_BYTES`]
/// however long the file claims to be (it may grow while read); returns how many bytes the
/// file had. `buffer` only grows: what lies past those bytes is left as it was, so a buffer
/// reused for many files is not zeroed again for each.
fn read_capped(
    (mut f, len): (std::fs::File, u64),
    path: &Path,
    buffer: &mut Vec<u8>,
) -> Result<usize> {
    let read_error = |source| IoError::Read {
        file: path.display().to_string(),
        source,
    };
    // the length it has and one byte more, in one go (not in chunks): a regular file's read
    // returns less than asked only at its end, so a file of the length it had is read by one
    // call, without a second one to see the end (10 000 system calls on 10 000 files)
    let len = len.min(MAX_FILE_BYTES) as usize;
    let asked = len + 1;
    if buffer.len() < asked {
        buffer.resize(asked, 0);
    }
    let mut filled = 0;
    while filled < asked {
        match f.read(&mut buffer[filled..asked]) {
            Ok(0) => break,
            Ok(n) => filled += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(read_error(e)),
        }
        if filled == len {
            break;
        }
    }
    // a file that grew while read (or claims no length, as /proc's do): the rest, up to the cap
    let mut rest = Vec::new();
    if filled == asked {
        f.take(MAX_FILE_BYTES + 1 - filled as u64)
            .read_to_end(&mut rest)
            .map_err(read_error)?;
    }
    if !rest.is_empty() {
        buffer.truncate(filled);
        buffer.extend_from_slice(&rest);
        filled += rest.len();
    }
    if filled as u64 > MAX_FILE_BYTES {
        return Err(IoError::TooLarge {
            file: path.display().to_string(),
            max: MAX_FILE_BYTES,
        });
    }
    Ok(filled)
}

/// Reads an input file: a regular file of at most [`MAX_FILE_BYTES`], noted in `inputs` so that
/// no output written with them replaces it.
pub fn read_file(path: &Path, inputs: &Inputs) -> Result<Vec<u8>> {
    let (f, len, _) = open_input(path, inputs)?;
    let mut bytes = Vec::new();
    let len = read_capped((f, len), path, &mut bytes)?;
    bytes.truncate(len);
    Ok(bytes)
}

/// [`read_file`] as text.
pub fn read_text(path: &Path, inputs: &Inputs) -> Result<String> {
    String::from_utf8(read_file(path, inputs)?).map_err(|_| {
        IoError::content(
            &path.display().to_string(),
            Location::default(),
            Problem::NotUtf8,
        )
    })
}

/// Reads a file into a [`Source`].
pub fn read_source(path: &Path, inputs: &Inputs) -> Result<Source> {
    Ok(Source {
        file: path.display().to_string(),
        bytes: read_file(path, inputs)?,
    })
}

/// The refusal of `output`, which is the input `input` (named as it was read); a JSON input
/// may be a file primos wrote into the demonstrations' folder.
fn over_input(output: &Path, input: String) -> IoError {
    IoError::OverInput {
        output: output.display().to_string(),
        hint: if input.to_ascii_lowercase().ends_with(".json") {
            " (a file primos wrote? keep outputs out of the demonstrations' folder)"
        } else {
            ""
        },
        input,
    }
}

thread_local! {
    /// The bytes of the file being read: one buffer per thread, reused, as fresh memory for
    /// every file costs more (page faults) than reading it.
    static BUFFER: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Reads an input file into the start of `buffer` (kept for the next), like [`read_file`]:
/// the file's bytes.
fn read_into<'b>(
    path: &Path,
    buffer: &'b mut Vec<u8>,
    inputs: &Inputs,
) -> Result<(&'b [u8], FileId)> {
    let (f, len, id) = open_input(path, inputs)?;
    let len = read_capped((f, len), path, buffer)?;
    Ok((&buffer[..len], id))
}

/// `true` for a file of demonstrations a folder contributes (SPEC §1, §11: bags too).
fn is_demonstration_file(name: &std::ffi::OsStr) -> bool {
    // a name that is not UTF-8 is read all the same (shown with U+FFFD where it is not)
    let name = name.to_string_lossy().to_ascii_lowercase();
    (name.ends_with(".csv")
        || name.ends_with(".json")
        || crate::rosbag::is_bag_file(&name)
        || crate::amc::is_amc_file(&name)
        || crate::bvh::is_bvh_file(&name))
        && !is_contexts_file(&name)
}

/// A folder on disk read as a [`Folder`]: every file through [`read_file`] (noted in `inputs`).
pub struct DiskFolder<'a> {
    root: PathBuf,
    name: String,
    inputs: &'a Inputs,
    /// The real paths of the entries whose names are not UTF-8, by the names they are listed
    /// under (U+FFFD for what is not): read all the same, not skipped without a word.
    unnamed: Mutex<HashMap<String, PathBuf>>,
}

impl<'a> DiskFolder<'a> {
    pub fn new(root: &Path, inputs: &'a Inputs) -> Self {
        Self {
            root: root.to_path_buf(),
            name: root.display().to_string(),
            inputs,
            unnamed: Mutex::default(),
        }
    }

    /// Where the entry `rel` is: each of its folders by its real name.
    fn path(&self, rel: &str) -> PathBuf {
        let Ok(unnamed) = self.unnamed.lock() else {
            return self.root.join(rel);
        };
        if unnamed.is_empty() {
            return self.root.join(rel);
        }
        let mut path = self.root.clone();
        for (end, _) in rel.match_indices('/').chain([(rel.len(), "")]) {
            let here = &rel[..end];
            path = match unnamed.get(here) {
                Some(real) => real.clone(),
                None => path.join(here.rsplit('/').next().unwrap_or(here)),
            };
        }
        path
    }

    fn entries(&self, rel: &str, folders: bool) -> Vec<String> {
        let Ok(entries) = std::fs::read_dir(self.path(rel)) else {
            return Vec::new();
        };
        let mut names: Vec<String> = entries
            .filter_map(|e| e.ok())
            .filter(|e| is_folder_entry(e) == folders)
            .map(|e| match e.file_name().into_string() {
                Ok(name) => name,
                Err(raw) => {
                    let shown = raw.to_string_lossy().into_owned();
                    let key = match rel {
                        "" => shown.clone(),
                        _ => format!("{rel}/{shown}"),
                    };
                    if let Ok(mut unnamed) = self.unnamed.lock() {
                        unnamed.insert(key, e.path());
                    }
                    shown
                }
            })
            .collect();
        names.sort();
        names
    }
}

impl Folder for DiskFolder<'_> {
    fn name(&self) -> &str {
        &self.name
    }
    fn read(&self, rel: &str) -> Result<Vec<u8>> {
        read_file(&self.path(rel), self.inputs)
    }
    fn parquet(&self, rel: &str) -> Result<crate::parquet_table::ParquetFile> {
        // its footer now, each column chunk asked for when read: never the whole file at once
        let path = self.path(rel);
        let (f, _, _) = open_input(&path, self.inputs)?;
        crate::parquet_table::ParquetFile::open_file(&path.display().to_string(), f)
    }
    fn has(&self, rel: &str) -> bool {
        self.path(rel).is_file()
    }
    fn files_in(&self, rel: &str) -> Vec<String> {
        self.entries(rel, false)
    }
    fn folders_in(&self, rel: &str) -> Vec<String> {
        self.entries(rel, true)
    }
}

/// `true` for a folder that is one dataset of SPEC §11 (a LeRobot dataset, a rosbag2 bag).
pub fn is_dataset_folder(path: &Path) -> bool {
    path.join(crate::lerobot::INFO).is_file() || path.join(crate::rosbag::METADATA).is_file()
}

/// `true` for a folder entry that is a folder, or a link to one: from the entry's own type
/// where the system gives it (no `stat` for each of 10 000 files), links followed.
fn is_folder_entry(e: &std::fs::DirEntry) -> bool {
    match e.file_type() {
        Ok(t) if t.is_dir() => true,
        Ok(t) if t.is_symlink() => e.path().is_dir(),
        Ok(_) => false,
        Err(_) => e.path().is_dir(),
    }
}

/// One input of a command: a file, or a dataset folder (SPEC §11).
#[derive(Debug, Clone, PartialEq)]
pub enum Input {
    File(PathBuf),
    Folder(PathBuf),
}

/// Expands DATA into inputs: a dataset folder is one; another folder gives its demonstration
/// files and the dataset folders in it (sorted by name).
pub fn expand_inputs(paths: &[PathBuf]) -> Result<Vec<Input>> {
    let has_bags = |p: &PathBuf| {
        std::fs::read_dir(p).is_ok_and(|entries| {
            entries
                .filter_map(|e| e.ok())
                .any(|e| is_folder_entry(&e) && is_dataset_folder(&e.path()))
        })
    };
    let folders = |p: &PathBuf| p.is_dir() && (is_dataset_folder(p) || has_bags(p));
    if !paths.iter().any(folders) {
        // files and plain folders alone: as SPEC §1 says
        return Ok(expand_paths(paths)?.into_iter().map(Input::File).collect());
    }
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() && is_dataset_folder(p) {
            out.push(Input::Folder(p.clone()));
        } else if p.is_dir() {
            // a folder of bags (and files): each bag folder one input, sorted with the files
            let mut all: Vec<Input> = expand_paths(std::slice::from_ref(p))
                .unwrap_or_default()
                .into_iter()
                .map(Input::File)
                .collect();
            if let Ok(entries) = std::fs::read_dir(p) {
                all.extend(
                    entries
                        .filter_map(|e| e.ok())
                        .filter(is_folder_entry)
                        .map(|e| e.path())
                        .filter(|d| is_dataset_folder(d))
                        .map(Input::Folder),
                );
            }
            all.sort_by(|a, b| input_path(a).file_name().cmp(&input_path(b).file_name()));
            out.extend(all);
        } else if !is_contexts_file(&p.display().to_string()) {
            out.push(Input::File(p.clone()));
        }
    }
    Ok(out)
}

fn input_path(i: &Input) -> &Path {
    match i {
        Input::File(p) | Input::Folder(p) => p,
    }
}

/// Expands folders into their demonstration files (sorted by file name); a `contexts.csv` in a
/// list is left out too (an error if it is all the list gives).
pub fn expand_paths(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let mut contexts = None;
    for p in paths {
        if p.is_dir() {
            let entries = std::fs::read_dir(p).map_err(|source| IoError::Read {
                file: p.display().to_string(),
                source,
            })?;
            // the entry's own type (no `stat` per file where the system tells it), links followed;
            // sorted by the names the entries carry (a path's name is parsed out of it anew at
            // every comparison: a third of listing 10 000 files)
            let mut files: Vec<(std::ffi::OsString, PathBuf)> = entries
                .filter_map(|e| e.ok())
                .map(|e| (e.file_name(), e))
                .filter(|(name, _)| is_demonstration_file(name))
                .filter(|(_, e)| match e.file_type() {
                    Ok(t) if t.is_file() => true,
                    Ok(t) if t.is_symlink() => e.path().is_file(),
                    _ => false,
                })
                .map(|(name, e)| (name, e.path()))
                .collect();
            files.sort_by(|a, b| a.0.cmp(&b.0));
            if files.is_empty() {
                return Err(IoError::content(
                    &p.display().to_string(),
                    Location::default(),
                    Problem::EmptyFolder,
                ));
            }
            out.extend(files.into_iter().map(|(_, path)| path));
        } else if is_contexts_file(&p.display().to_string()) {
            contexts.get_or_insert(p);
        } else {
            out.push(p.clone());
        }
    }
    match contexts {
        Some(p) if out.is_empty() => Err(IoError::content(
            &p.display().to_string(),
            Location::default(),
            Problem::OnlyContexts,
        )),
        _ => Ok(out),
    }
}

/// The one `robot_type` of the LeRobot dataset folders among `paths` (SPEC §11; see
/// [`crate::lerobot::robot_type`]): `None` when none is a LeRobot folder naming one, or when two
/// name different robots. A file that cannot be read names none (reading the data says why).
pub fn lerobot_robot_type(paths: &[PathBuf], inputs: &Inputs) -> Option<String> {
    let sources: Vec<crate::Source> = paths
        .iter()
        .map(|p| p.join(crate::lerobot::INFO))
        .filter(|info| info.is_file())
        .filter_map(|info| read_source(&info, inputs).ok())
        .collect();
    crate::lerobot::robot_type_of_sources(&sources)
}

/// The `contexts.csv` of the demonstrations `paths` (SPEC §13): one given in the list, else one
/// in a folder given, else one beside the first file given; `None` when there is none.
pub fn contexts_beside(paths: &[PathBuf]) -> Option<PathBuf> {
    let named = |dir: &Path| {
        std::fs::read_dir(dir)
            .ok()?
            .filter_map(|e| e.ok())
            .find_map(|e| {
                let p = e.path();
                (is_contexts_file(&p.display().to_string()) && p.is_file()).then_some(p)
            })
    };
    if let Some(p) = paths
        .iter()
        .find(|p| is_contexts_file(&p.display().to_string()))
    {
        return Some(p.clone());
    }
    if let Some(found) = paths.iter().filter(|p| p.is_dir()).find_map(|d| named(d)) {
        return Some(found);
    }
    let first = paths.iter().find(|p| p.is_file())?;
    named(
        first
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new(".")),
    )
}

/// Reads and parses a contexts file.
pub fn read_contexts(path: &Path, inputs: &Inputs) -> Result<crate::contexts::Contexts> {
    let src = read_source(path, inputs)?;
    crate::contexts::parse_contexts(&src.file, &src.bytes)
}

/// Loads a dataset from files and folders, restricted to `columns` when given; every file read
/// is noted in `inputs`.
pub fn load_dataset(
    paths: &[PathBuf],
    columns: Option<&[String]>,
    inputs: &Inputs,
) -> Result<Dataset> {
    load_dataset_with(paths, columns, &ReadOptions::default(), inputs)
}

/// [`load_dataset`] with the LeRobot and bag readers' options (SPEC §11).
pub fn load_dataset_with(
    paths: &[PathBuf],
    columns: Option<&[String]>,
    options: &ReadOptions,
    inputs: &Inputs,
) -> Result<Dataset> {
    // many small files: read them in parallel where threads exist
    // each file is read and parsed in one step, its bytes dropped before the next
    let (asf_paths, paths): (Vec<PathBuf>, Vec<PathBuf>) = paths
        .iter()
        .cloned()
        .partition(|p| p.is_file() && crate::amc::is_asf_file(&p.display().to_string()));
    let data = expand_inputs(&paths)?;
    let asfs = skeletons_beside(&data, &asf_paths, options, inputs)?;
    let files = primos_math::parallel::map(&data, |input| match input {
        Input::File(p) => {
            // taken out, not borrowed, while the file is parsed: a large file is parsed in
            // pieces on the pool, and the thread waiting for a piece may run another file
            // meanwhile, which then reads into a buffer of its own
            let mut buffer = BUFFER.take();
            let file = p.display().to_string();
            let parsed = read_into(p, &mut buffer, inputs).and_then(|(bytes, id)| {
                parse_file(&file, bytes, &options_for(&file, options, &asfs)).map(|f| (Some(id), f))
            });
            BUFFER.set(buffer);
            parsed
        }
        Input::Folder(p) => {
            let id = std::fs::metadata(p).ok().map(|m| FileId::of(&m, p));
            parse_folder(&DiskFolder::new(p, inputs), options).map(|f| (id, f))
        }
    })
    .into_iter()
    .collect::<Result<Vec<_>>>()?;
    // one file given twice (by two names, through a link) would count twice
    let mut seen: HashMap<&FileId, &Path> = HashMap::with_capacity(files.len());
    for ((id, _), input) in files.iter().zip(&data) {
        if let Some(id) = id
            && let Some(first) = seen.insert(id, input_path(input))
        {
            return Err(IoError::content(
                &input_path(input).display().to_string(),
                Location::default(),
                Problem::SameFileTwice {
                    first: first.display().to_string(),
                },
            ));
        }
    }
    dataset_from_files(files.into_iter().map(|(_, f)| f).collect(), columns)
}

/// The skeletons AMC motions may be on (SPEC §12), unless `--skeleton` names one: the ASF files
/// given as DATA and those in the folders of the AMC files.
fn skeletons_beside(
    data: &[Input],
    given: &[PathBuf],
    options: &ReadOptions,
    inputs: &Inputs,
) -> Result<Vec<SkeletonText>> {
    let amc_folders: std::collections::BTreeSet<PathBuf> = data
        .iter()
        .filter_map(|i| match i {
            Input::File(p) if crate::amc::is_amc_file(&p.display().to_string()) => {
                Some(p.parent().unwrap_or(Path::new("")).to_path_buf())
            }
            _ => None,
        })
        .collect();
    if options.skeleton.is_some() || amc_folders.is_empty() {
        return Ok(Vec::new());
    }
    let mut paths: Vec<PathBuf> = given.to_vec();
    for dir in &amc_folders {
        let listed = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        let mut found: Vec<PathBuf> = std::fs::read_dir(listed)
            .into_iter()
            .flatten()
            .filter_map(|e| e.ok())
            .map(|e| e.path())
            .filter(|p| p.is_file() && crate::amc::is_asf_file(&p.display().to_string()))
            .map(|p| {
                if dir.as_os_str().is_empty() {
                    PathBuf::from(p.file_name().unwrap_or_default())
                } else {
                    p
                }
            })
            .collect();
        found.sort();
        paths.extend(found);
    }
    paths
        .iter()
        .map(|p| {
            Ok(SkeletonText {
                file: p.display().to_string(),
                text: read_text(p, inputs)?,
            })
        })
        .collect()
}

/// Writes text to a file ([`write_bytes`]).
pub fn write_text(path: &Path, text: &str, inputs: &Inputs) -> Result<()> {
    write_bytes(path, text.as_bytes(), inputs)
}

/// Writes bytes (a model, an image, a recording) to a file: never over one of `inputs`, and
/// atomically (the old file stays whole when writing fails); a failure names it.
///
/// A symbolic link is followed: the file it names is replaced and the link stays a link. A
/// path that is not a regular file (`/dev/stdout`, a named pipe, `/dev/null`) is written into
/// as it is, since nothing can be renamed over it.
pub fn write_bytes(path: &Path, bytes: &[u8], inputs: &Inputs) -> Result<()> {
    inputs.refuse_as_outputs([path])?;
    let written = match std::fs::metadata(path) {
        Ok(m) if !m.is_file() && !m.is_dir() => std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .and_then(|mut f| f.write_all(bytes)),
        // a rename would replace what a plain write may not: a read-only file stays
        Ok(m) if m.is_file() && m.permissions().readonly() => Err(std::io::Error::new(
            std::io::ErrorKind::PermissionDenied,
            "it is read-only, and primos replaces no file it may not write",
        )),
        // a loop of links, a folder that cannot be searched: said, nothing replaced
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e),
        _ => write_atomic(&link_target(path), bytes, |f, b| f.write_all(b)),
    };
    written.map_err(|source| IoError::Write {
        file: path.display().to_string(),
        source,
    })
}

/// The file a chain of symbolic links at `path` ends on (whether it exists or not), relative
/// links read from the folder of the link; `path` itself when it is no link. Gives up after
/// 40 links (a loop), where the rename then fails with the system's own words.
fn link_target(path: &Path) -> PathBuf {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        let Ok(target) = std::fs::read_link(&p) else {
            return p;
        };
        p = match p.parent() {
            Some(dir) => dir.join(target),
            None => target,
        };
    }
    p
}

/// Writes `bytes` to a temporary file beside `path` with `write`, syncs it and renames it over
/// `path` (keeping the old file's permissions); on any failure the temporary file is removed
/// and `path` is as it was.
fn write_atomic(
    path: &Path,
    bytes: &[u8],
    write: impl FnOnce(&mut std::fs::File, &[u8]) -> std::io::Result<()>,
) -> std::io::Result<()> {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let name = path.file_name().ok_or_else(|| {
        std::io::Error::new(std::io::ErrorKind::InvalidInput, "the path names no file")
    })?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = dir.join(format!(
        ".{}.primos-{}-{n}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let written = (|| {
        {
            // closed at the end of this block, before the rename
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&tmp)?;
            if let Ok(old) = std::fs::metadata(path) {
                f.set_permissions(old.permissions())?;
            }
            write(&mut f, bytes)?;
            f.sync_all()?;
        }
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// Refuses `output` when it is one of `inputs` — by identity, so a hard link or another
/// spelling of the path is the same file — before any of them is read (a long run then fails
/// at once rather than at the end).
pub fn refuse_output_over(output: &Path, inputs: &[PathBuf]) -> Result<()> {
    let Ok(out) = std::fs::metadata(output) else {
        return Ok(()); // not there yet: nothing to lose
    };
    let out = FileId::of(&out, output);
    match inputs
        .iter()
        .find(|p| std::fs::metadata(p).is_ok_and(|m| FileId::of(&m, p) == out))
    {
        Some(p) => {
            let input = p.display().to_string();
            Err(over_input(output, input))
        }
        None => Ok(()),
    }
}

/// Creates a folder for outputs (and its parents); a failure names it.
pub fn create_output_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|source| IoError::Write {
        file: dir.display().to_string(),
        source,
    })
}

/// Refuses an output folder that holds demonstrations this process read from it (`experiment
/// DATA --out DATA`: its next run would read the outputs as data).
pub fn refuse_data_folder_as_output(dir: &Path, data: &[PathBuf]) -> Result<()> {
    let Ok(out) = dir.canonicalize() else {
        return Ok(()); // not there yet
    };
    // a folder argument only: a file given by name is guarded by its identity when written
    for p in data.iter().filter(|p| p.is_dir()) {
        if p.canonicalize().is_ok_and(|f| f == out) {
            return Err(IoError::OverInput {
                output: dir.display().to_string(),
                input: p.display().to_string(),
                hint: " (the folder of the demonstrations: the next run would read the outputs as data)",
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_write_that_fails_midway_leaves_the_old_file_and_no_temporary_one() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("keep.json");
        std::fs::write(&target, b"{\"old\":1}").unwrap();
        // a full disk: the first bytes go out, then the device refuses
        let failed = write_atomic(&target, &[b'x'; 100_000], |f, b| {
            f.write_all(&b[..65_536])?;
            Err(std::io::Error::other("No space left on device"))
        });
        assert!(failed.is_err());
        assert_eq!(std::fs::read(&target).unwrap(), b"{\"old\":1}");
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["keep.json"]);
        // and a write that works replaces it whole
        write_atomic(&target, b"new", |f, b| f.write_all(b)).unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
    }

    #[cfg(unix)]
    #[test]
    fn an_input_is_refused_as_an_output_by_identity() {
        let dir = tempfile::tempdir().unwrap();
        let data = dir.path().join("demo.csv");
        std::fs::write(&data, "t,a\n0,1\n1,2\n").unwrap();
        let link = dir.path().join("out.json");
        std::fs::hard_link(&data, &link).unwrap();
        let inputs = Inputs::new();
        read_file(&data, &inputs).unwrap();
        let e = write_bytes(&link, b"{}", &inputs).unwrap_err().to_string();
        assert!(e.contains("is the input") && e.contains("demo.csv"), "{e}");
        assert_eq!(std::fs::read(&data).unwrap(), b"t,a\n0,1\n1,2\n");
        // another file is written as asked
        write_bytes(&dir.path().join("other.json"), b"{}", &inputs).unwrap();
    }

    #[test]
    fn the_inputs_refused_are_those_of_the_set_handed_to_the_writer() {
        let dir = tempfile::tempdir().unwrap();
        let (session, data) = (dir.path().join("a.session.json"), dir.path().join("d.csv"));
        std::fs::write(&session, b"{}").unwrap();
        std::fs::write(&data, b"t,a\n0,1\n").unwrap();
        // the session read into a set of its own, the demonstrations into the one kept
        let (opened, in_use) = (Inputs::new(), Inputs::new());
        read_file(&session, &opened).unwrap();
        read_file(&data, &in_use).unwrap();
        assert_eq!((opened.len(), in_use.len()), (1, 1));
        assert!(write_bytes(&session, b"x", &opened).is_err());
        assert!(write_bytes(&data, b"lost", &in_use).is_err());
        // one set taken into another refuses both
        let both = in_use.clone();
        both.extend(opened.clone());
        assert_eq!(both.len(), 2);
        assert!(both.refuse_as_outputs([session.as_path()]).is_err());
        // the set handed over decides: the session is written over, the data are not
        write_bytes(&session, b"{\"saved\":1}", &in_use).unwrap();
        assert_eq!(std::fs::read(&session).unwrap(), b"{\"saved\":1}");
        assert_eq!(std::fs::read(&data).unwrap(), b"t,a\n0,1\n");
        // a file replaced since it was read (a new inode) is no longer that input
        opened.refuse_as_outputs([session.as_path()]).unwrap();
        assert!(
            Inputs::of_files([data.as_path()])
                .refuse_as_outputs([data.as_path()])
                .is_err()
        );
        assert!(Inputs::new().is_empty());
    }

    #[cfg(unix)]
    #[test]
    fn only_regular_files_are_read() {
        let e = read_file(Path::new("/dev/zero"), &Inputs::new())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("/dev/zero") && e.contains("not a regular file"),
            "{e}"
        );
        let dir = tempfile::tempdir().unwrap();
        let e = read_file(dir.path(), &Inputs::new())
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a regular file"), "{e}");
    }

    #[test]
    fn a_file_longer_or_shorter_than_its_length_said_is_read_to_its_end() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("grows.csv");
        let text: Vec<u8> = (0..5000u32).map(|i| b'a' + (i % 26) as u8).collect();
        std::fs::write(&path, &text).unwrap();
        // the length the file had when opened, then one it grew past or shrank below since
        for claimed in [5000, 0, 1, 4999, 5001, 9000] {
            let mut buffer = vec![7; 3];
            let f = std::fs::File::open(&path).unwrap();
            let n = read_capped((f, claimed), &path, &mut buffer).unwrap();
            assert_eq!(&buffer[..n], &text[..], "{claimed}");
        }
        let empty = dir.path().join("empty.csv");
        std::fs::write(&empty, b"").unwrap();
        assert_eq!(read_file(&empty, &Inputs::new()).unwrap(), Vec::<u8>::new());
        assert_eq!(read_file(&path, &Inputs::new()).unwrap(), text);
    }

    #[test]
    fn loads_side_by_side_of_files_read_in_pieces_each_get_their_own_bytes() {
        // files large enough to be parsed in pieces on the pool, loaded by two threads at once
        // many times: a thread waiting for a piece runs another file's read meanwhile, which
        // must not find the thread's buffer in use (it once panicked: already borrowed)
        let dir = tempfile::tempdir().unwrap();
        let mut expected = Vec::new();
        for f in 0..4 {
            let mut text = String::from("t,a,b\n");
            for k in 0..12_000 {
                text.push_str(&format!("{k},{},{}\n", f * 100_000 + k, 0.5 * k as f64));
            }
            std::fs::write(dir.path().join(format!("demo_{f}.csv")), text).unwrap();
            expected.push((0..12_000).map(|k| (f * 100_000 + k) as f64).sum::<f64>());
        }
        let folder = [dir.path().to_path_buf()];
        std::thread::scope(|s| {
            for _ in 0..2 {
                s.spawn(|| {
                    for _ in 0..15 {
                        let ds = load_dataset(&folder, None, &Inputs::new()).unwrap();
                        let sums: Vec<f64> =
                            ds.demos().iter().map(|d| d.q().column(0).sum()).collect();
                        assert_eq!(sums, expected);
                    }
                });
            }
        });
    }

    #[test]
    fn a_reused_buffer_gives_each_file_its_own_bytes() {
        let dir = tempfile::tempdir().unwrap();
        let (long, short) = (dir.path().join("long.csv"), dir.path().join("short.csv"));
        std::fs::write(&long, "t,x\n0,1\n1,2\n2,3\n").unwrap();
        std::fs::write(&short, "t,y\n0,9\n").unwrap();
        let mut buffer = Vec::new();
        assert_eq!(
            read_into(&long, &mut buffer, &Inputs::new()).unwrap().0,
            b"t,x\n0,1\n1,2\n2,3\n"
        );
        // the short file after the long one: its bytes only, not the long one's tail
        assert_eq!(
            read_into(&short, &mut buffer, &Inputs::new()).unwrap().0,
            b"t,y\n0,9\n"
        );
        assert_eq!(
            read_into(&long, &mut buffer, &Inputs::new()).unwrap().0,
            b"t,x\n0,1\n1,2\n2,3\n"
        );
        let empty = dir.path().join("empty.csv");
        std::fs::write(&empty, "").unwrap();
        assert_eq!(
            read_into(&empty, &mut buffer, &Inputs::new()).unwrap().0,
            b""
        );
        assert_eq!(read_file(&short, &Inputs::new()).unwrap(), b"t,y\n0,9\n");
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn names_that_are_not_utf8_are_read_not_skipped() {
        use std::os::unix::ffi::OsStrExt;
        let dir = tempfile::tempdir().unwrap();
        let name = std::ffi::OsStr::from_bytes(b"caf\xe9.csv");
        std::fs::write(dir.path().join(name), "t,x\n0,1\n1,2\n").unwrap();
        let files = expand_paths(&[dir.path().to_path_buf()]).unwrap();
        assert_eq!(files, [dir.path().join(name)]);
        let inputs = Inputs::new();
        let folder = DiskFolder::new(dir.path(), &inputs);
        let listed = folder.files_in("");
        assert_eq!(listed, ["caf\u{fffd}.csv"]);
        assert_eq!(folder.read(&listed[0]).unwrap(), b"t,x\n0,1\n1,2\n");
        assert!(folder.has(&listed[0]));
        // a file in a folder whose name is not UTF-8
        let inner = dir.path().join(std::ffi::OsStr::from_bytes(b"d\xfc"));
        std::fs::create_dir(&inner).unwrap();
        std::fs::write(inner.join("x.csv"), "t,x\n0,1\n1,2\n").unwrap();
        let folder = DiskFolder::new(dir.path(), &inputs);
        assert_eq!(folder.folders_in(""), ["d\u{fffd}"]);
        assert_eq!(folder.files_in("d\u{fffd}"), ["x.csv"]);
        assert!(folder.has("d\u{fffd}/x.csv"));
    }

    #[cfg(unix)]
    #[test]
    fn one_file_given_twice_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.csv");
        std::fs::write(&a, "t,x\n0,1\n1,2\n").unwrap();
        let link = dir.path().join("b.csv");
        std::fs::hard_link(&a, &link).unwrap();
        let e = load_dataset(&[a.clone(), link.clone()], None, &Inputs::new())
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            format!(
                "{}: it is the same file as {}: given twice, its demonstrations would count twice",
                link.display(),
                a.display()
            )
        );
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_is_refused_without_waiting_for_a_writer() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("demo.csv");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if !made.is_ok_and(|s| s.success()) {
            eprintln!("skipped: no mkfifo here");
            return;
        }
        // opening it would block this thread until a writer came: the test would hang
        let e = read_file(&fifo, &Inputs::new()).unwrap_err();
        assert!(matches!(e, IoError::NotAFile { .. }), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn a_read_only_output_or_a_loop_of_links_is_refused_and_left_as_it_is() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let locked = dir.path().join("model.json");
        std::fs::write(&locked, b"kept").unwrap();
        std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o444)).unwrap();
        let e = write_bytes(&locked, b"new", &Inputs::new()).unwrap_err();
        assert!(e.to_string().contains("read-only"), "{e}");
        assert_eq!(std::fs::read(&locked).unwrap(), b"kept");
        let (a, b) = (dir.path().join("a.json"), dir.path().join("b.json"));
        std::os::unix::fs::symlink(&b, &a).unwrap();
        std::os::unix::fs::symlink(&a, &b).unwrap();
        assert!(write_bytes(&a, b"new", &Inputs::new()).is_err());
        assert!(a.symlink_metadata().unwrap().file_type().is_symlink());
        assert!(b.symlink_metadata().unwrap().file_type().is_symlink());
    }

    #[cfg(unix)]
    #[test]
    fn a_symbolic_link_is_written_through_and_stays_a_link() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("models");
        std::fs::create_dir(&real).unwrap();
        std::fs::write(real.join("model.json"), b"old").unwrap();
        let link = dir.path().join("model.json");
        std::os::unix::fs::symlink("models/model.json", &link).unwrap();
        // a link to that link, by an absolute path
        let link2 = dir.path().join("latest.json");
        std::os::unix::fs::symlink(&link, &link2).unwrap();
        write_bytes(&link2, b"new", &Inputs::new()).unwrap();
        assert!(link.symlink_metadata().unwrap().file_type().is_symlink());
        assert!(link2.symlink_metadata().unwrap().file_type().is_symlink());
        assert_eq!(std::fs::read(real.join("model.json")).unwrap(), b"new");
        // a link to a file not there yet: the file is made, the link kept
        let dangling = dir.path().join("next.json");
        std::os::unix::fs::symlink("models/next.json", &dangling).unwrap();
        write_bytes(&dangling, b"first", &Inputs::new()).unwrap();
        assert!(
            dangling
                .symlink_metadata()
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(real.join("next.json")).unwrap(), b"first");
        // no temporary file left anywhere
        for d in [dir.path(), real.as_path()] {
            for e in std::fs::read_dir(d).unwrap() {
                let name = e.unwrap().file_name().to_string_lossy().to_string();
                assert!(!name.ends_with(".tmp"), "{name}");
            }
        }
    }

    #[cfg(unix)]
    #[test]
    fn a_device_or_pipe_is_written_into_not_replaced() {
        write_bytes(Path::new("/dev/null"), b"gone", &Inputs::new()).unwrap();
        let m = std::fs::symlink_metadata("/dev/null").unwrap();
        assert!(!m.is_file() && !m.is_dir(), "/dev/null is still a device");
        // a named pipe with a reader on the other end gets the bytes
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("out.pipe");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if !made.is_ok_and(|s| s.success()) {
            eprintln!("skipped the named pipe: no mkfifo here");
            return;
        }
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(fifo).unwrap())
        };
        write_bytes(&fifo, b"through the pipe", &Inputs::new()).unwrap();
        assert_eq!(reader.join().unwrap(), b"through the pipe");
        assert!(!std::fs::symlink_metadata(&fifo).unwrap().is_file());
    }
}
