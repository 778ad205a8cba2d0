//! Dataset arguments on disk (SPEC §1): a folder means every `*.csv` and `*.json` in it, sorted by
//! file name, except `contexts.csv`; files are read as given.

use std::path::{Path, PathBuf};

use super::demos::{Source, dataset_from_files, is_contexts_file, parse_file};
use super::error::{IoError, Location, Problem, Result};
use crate::math::Dataset;

/// Reads a file into a [`Source`].
pub fn read_source(path: &Path) -> Result<Source> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| IoError::Read {
        file: file.clone(),
        source,
    })?;
    Ok(Source { file, bytes })
}

thread_local! {
    /// The bytes of the file being read: one buffer per thread, reused, as fresh memory for
    /// every file costs more (page faults) than reading it.
    static BUFFER: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Reads the whole file into `bytes` (cleared first, its capacity kept).
fn read_into(path: &Path, bytes: &mut Vec<u8>) -> std::io::Result<()> {
    use std::io::Read;
    bytes.clear();
    std::fs::File::open(path)?.read_to_end(bytes)?;
    Ok(())
}

/// `true` for a file of demonstrations a folder contributes (SPEC §1).
fn is_demonstration_file(name: &std::ffi::OsStr) -> bool {
    let name = name.to_str().unwrap_or_default().to_ascii_lowercase();
    (name.ends_with(".csv") || name.ends_with(".json")) && !is_contexts_file(&name)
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
            // the entry's own type (no `stat` per file where the system tells it), links followed
            let mut files: Vec<PathBuf> = entries
                .filter_map(|e| e.ok())
                .filter(|e| is_demonstration_file(&e.file_name()))
                .filter(|e| match e.file_type() {
                    Ok(t) if t.is_file() => true,
                    Ok(t) if t.is_symlink() => e.path().is_file(),
                    _ => false,
                })
                .map(|e| e.path())
                .collect();
            files.sort_by(|a, b| a.file_name().cmp(&b.file_name()));
            if files.is_empty() {
                return Err(IoError::content(
                    &p.display().to_string(),
                    Location::default(),
                    Problem::EmptyFolder,
                ));
            }
            out.extend(files);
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

/// Loads a dataset from files and folders, restricted to `columns` when given.
pub fn load_dataset(paths: &[PathBuf], columns: Option<&[String]>) -> Result<Dataset> {
    // many small files: read them in parallel where threads exist
    // each file is read and parsed in one step, its bytes dropped before the next
    let paths = expand_paths(paths)?;
    let files = crate::math::parallel::map(&paths, |p| {
        BUFFER.with_borrow_mut(|bytes| {
            let file = p.display().to_string();
            read_into(p, bytes).map_err(|source| IoError::Read {
                file: file.clone(),
                source,
            })?;
            parse_file(&file, bytes)
        })
    })
    .into_iter()
    .collect::<Result<Vec<_>>>()?;
    dataset_from_files(files, columns)
}

/// Writes text to a file.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    write_bytes(path, text.as_bytes())
}

/// Writes bytes (an image, a recording) to a file; a failure names it.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).map_err(|source| IoError::Write {
        file: path.display().to_string(),
        source,
    })
}
