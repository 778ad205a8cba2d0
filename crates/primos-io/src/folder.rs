//! Datasets that are folders of files (a LeRobot dataset, a rosbag2 bag): their files read by
//! relative path, from a disk folder natively ([`crate::files::DiskFolder`]) or from files
//! held in memory (picked, dropped or fetched in a browser: [`MemoryFolder`]). The readers of
//! SPEC §11 see only this trait, so they work the same on both.

use std::collections::BTreeMap;

use super::error::{IoError, Result};

/// A folder's files by their paths relative to it (`/`-separated).
pub trait Folder: Sync {
    /// The folder as shown in messages (a path, or the name it was picked under).
    fn name(&self) -> &str;
    /// The file at `rel`; an error names it when it is missing or cannot be read.
    fn read(&self, rel: &str) -> Result<Vec<u8>>;
    /// `true` when there is a file at `rel`.
    fn has(&self, rel: &str) -> bool;
    /// The files directly in the folder `rel` ("" for the top), file names only, sorted.
    fn files_in(&self, rel: &str) -> Vec<String>;
    /// The folders directly in the folder `rel` ("" for the top), names only, sorted.
    fn folders_in(&self, rel: &str) -> Vec<String>;

    /// The Parquet file at `rel` (a folder on disk reads only the column chunks asked for).
    fn parquet(&self, rel: &str) -> Result<super::parquet_table::ParquetFile> {
        super::parquet_table::ParquetFile::open(&self.shown(rel), self.read(rel)?)
    }

    /// `rel` as shown in messages: the folder's name, then the relative path.
    fn shown(&self, rel: &str) -> String {
        match rel {
            "" => self.name().to_string(),
            rel => format!("{}/{rel}", self.name().trim_end_matches('/')),
        }
    }
}

/// `a/b` joined the way [`Folder`] paths are.
pub(crate) fn join(dir: &str, name: &str) -> String {
    match dir {
        "" => name.to_string(),
        dir => format!("{}/{name}", dir.trim_end_matches('/')),
    }
}

/// A folder held in memory: files by relative path (what a browser hands over).
#[derive(Debug, Clone, Default)]
pub struct MemoryFolder {
    name: String,
    files: BTreeMap<String, Vec<u8>>,
}

impl MemoryFolder {
    /// A folder named `name` (shown in messages) of `files` by their path relative to it.
    pub fn new(
        name: impl Into<String>,
        files: impl IntoIterator<Item = (String, Vec<u8>)>,
    ) -> Self {
        Self {
            name: name.into(),
            files: files
                .into_iter()
                .map(|(p, b)| (p.trim_start_matches("./").to_string(), b))
                .collect(),
        }
    }

    /// Adds (or replaces) the file at `rel`.
    pub fn insert(&mut self, rel: String, bytes: Vec<u8>) {
        self.files.insert(rel, bytes);
    }

    /// Its files by relative path, in path order.
    pub fn into_files(self) -> Vec<(String, Vec<u8>)> {
        self.files.into_iter().collect()
    }

    /// The entries directly in `rel`: (name, is a folder).
    fn entries(&self, rel: &str) -> impl Iterator<Item = (&str, bool)> {
        let prefix = match rel {
            "" => String::new(),
            rel => format!("{}/", rel.trim_end_matches('/')),
        };
        self.files
            .keys()
            .filter_map(move |k| k.strip_prefix(prefix.as_str()))
            .map(|rest| match rest.split_once('/') {
                Some((dir, _)) => (dir, true),
                None => (rest, false),
            })
    }
}

impl Folder for MemoryFolder {
    fn name(&self) -> &str {
        &self.name
    }
    fn read(&self, rel: &str) -> Result<Vec<u8>> {
        self.files.get(rel).cloned().ok_or_else(|| IoError::Read {
            file: self.shown(rel),
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "the dataset's metadata names this file, but it is not among the files given",
            ),
        })
    }
    fn has(&self, rel: &str) -> bool {
        self.files.contains_key(rel)
    }
    fn files_in(&self, rel: &str) -> Vec<String> {
        let mut names: Vec<String> = self
            .entries(rel)
            .filter(|(_, dir)| !dir)
            .map(|(n, _)| n.to_string())
            .collect();
        names.dedup();
        names
    }
    fn folders_in(&self, rel: &str) -> Vec<String> {
        let mut names: Vec<String> = self
            .entries(rel)
            .filter(|(_, dir)| *dir)
            .map(|(n, _)| n.to_string())
            .collect();
        names.dedup();
        names
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_memory_folder_lists_and_reads_by_relative_path() {
        let f = MemoryFolder::new(
            "set",
            [
                ("meta/info.json".to_string(), b"{}".to_vec()),
                ("./data/chunk-000/a.parquet".to_string(), vec![1]),
                ("data/chunk-000/b.parquet".to_string(), vec![2]),
                ("data/chunk-001/c.parquet".to_string(), vec![3]),
                ("top.txt".to_string(), vec![]),
            ],
        );
        assert_eq!(f.files_in(""), ["top.txt"]);
        assert_eq!(f.folders_in(""), ["data", "meta"]);
        assert_eq!(f.folders_in("data"), ["chunk-000", "chunk-001"]);
        assert_eq!(f.files_in("data/chunk-000"), ["a.parquet", "b.parquet"]);
        assert_eq!(f.read("data/chunk-001/c.parquet").unwrap(), [3]);
        assert!(f.has("meta/info.json") && !f.has("meta"));
        let e = f.read("meta/episodes.jsonl").unwrap_err().to_string();
        assert!(e.starts_with("set/meta/episodes.jsonl: "), "{e}");
        assert_eq!(join("", "x"), "x");
        assert_eq!(join("a/", "x"), "a/x");
    }
}
