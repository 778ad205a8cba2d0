//! Dataset arguments on disk (SPEC §1): a folder means every `*.csv` and `*.json` in it, sorted by
//! file name, except `contexts.csv`; files are read as given.

use std::path::{Path, PathBuf};

use super::demos::{Source, dataset_from_sources};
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

/// Expands folders into their demonstration files (sorted by file name).
pub fn expand_paths(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let entries = std::fs::read_dir(p).map_err(|source| IoError::Read {
                file: p.display().to_string(),
                source,
            })?;
            let mut files: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| {
                    let name = f
                        .file_name()
                        .and_then(|n| n.to_str())
                        .unwrap_or_default()
                        .to_ascii_lowercase();
                    f.is_file()
                        && (name.ends_with(".csv") || name.ends_with(".json"))
                        && name != "contexts.csv"
                })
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
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

/// Loads a dataset from files and folders, restricted to `columns` when given.
pub fn load_dataset(paths: &[PathBuf], columns: Option<&[String]>) -> Result<Dataset> {
    // many small files: read them in parallel where threads exist
    let paths = expand_paths(paths)?;
    let sources = crate::math::parallel::map(&paths, |p| read_source(p))
        .into_iter()
        .collect::<Result<Vec<_>>>()?;
    dataset_from_sources(&sources, columns)
}

/// Writes text to a file.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|source| IoError::Write {
        file: path.display().to_string(),
        source,
    })
}
