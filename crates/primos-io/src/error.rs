//! Errors of reading and writing files: each names the file and, where it applies, the line and
//! column, and says in plain words what is wrong.

use std::fmt;

use thiserror::Error;

use primos_math::MathError;
use primos_math::error::shown;

/// Where in a file a problem is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Location {
    pub line: Option<usize>,
    pub column: Option<usize>,
}

impl Location {
    pub fn at(line: usize, column: usize) -> Self {
        Self {
            line: Some(line),
            column: Some(column),
        }
    }
    pub fn line(line: usize) -> Self {
        Self {
            line: Some(line),
            column: None,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.line, self.column) {
            (Some(l), Some(c)) => write!(f, ": line {l}, column {c}"),
            (Some(l), None) => write!(f, ": line {l}"),
            _ => Ok(()),
        }
    }
}

/// What is wrong with a file's contents.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Problem {
    #[error("the file is empty")]
    Empty,
    #[error("there is no header row (the first line looks like numbers: {first})")]
    MissingHeader { first: String },
    #[error("column {column} of the header has no name")]
    EmptyColumnName { column: usize },
    #[error("the column name '{name}' appears twice (columns {first} and {second})")]
    DuplicateColumn {
        name: String,
        first: usize,
        second: usize,
    },
    #[error("\"dofs\" is empty: at least one DoF is needed")]
    NoDofs,
    #[error(
        "two demonstrations are named '{name}' (the other from {first}), even named by their \
         folders: names pick demonstrations out (--exclude, contexts.csv); rename one"
    )]
    NameTwice { name: String, first: String },
    #[error("it is the same file as {first}: given twice, its demonstrations would count twice")]
    SameFileTwice { first: String },
    #[error("\"demonstrations\" has no demonstrations: at least one is needed")]
    NoDemonstrations,
    #[error("the name of column {column} holds a line break (a quoted header cell across lines?)")]
    LineBreakInName { column: usize },
    #[error("DoF {entry} of \"dofs\" has no name")]
    EmptyDofName { entry: usize },
    #[error("the DoF name '{name}' appears twice in \"dofs\" (entries {first} and {second})")]
    DuplicateDof {
        name: String,
        first: usize,
        second: usize,
    },
    #[error("\"{field}\" is {}: a variance cannot be negative", shown(.value))]
    NegativeVariance { field: String, value: f64 },
    #[error("\"{field}\" is not symmetric: [{row}][{column}] is {a} but [{column}][{row}] is {b}")]
    NotSymmetric {
        field: &'static str,
        row: usize,
        column: usize,
        a: f64,
        b: f64,
    },
    #[error("there are two time columns ('{first}' and '{second}')")]
    TwoTimeColumns { first: String, second: String },
    #[error("there is no DoF column, only the time column")]
    NoDofColumn,
    #[error("{rows} data row(s); a demonstration needs at least 2")]
    TooFewRows { rows: usize },
    #[error("this row has {got} value(s) but the header has {expected} columns")]
    Ragged { expected: usize, got: usize },
    #[error("'{cell}' in column '{column_name}' is not a number")]
    NotANumber { cell: String, column_name: String },
    #[error(
        "'{cell}' in column '{column_name}' is not a finite number (NaN and infinity are not allowed)"
    )]
    NotFinite { cell: String, column_name: String },
    #[error(
        "time is not strictly increasing: {} comes after {}",
        shown(.value),
        shown(.previous)
    )]
    TimeNotIncreasing { previous: f64, value: f64 },
    #[error("the DoF names differ from those of {first_file}: {details}")]
    DofMismatch { first_file: String, details: String },
    #[error("--columns names '{name}', which is not a DoF here (DoFs: {available})")]
    UnknownColumn { name: String, available: String },
    #[error("this is not UTF-8 text")]
    NotUtf8,
    #[error("invalid JSON: {0}")]
    Syntax(String),
    #[error(
        "\"format\" is '{found}' but '{expected}' is expected{}",
        format_hint(found, expected)
    )]
    WrongFormat {
        found: String,
        expected: &'static str,
    },
    #[error("version {found} of '{format}' is newer than this primos reads (up to {supported})")]
    NewerVersion {
        format: &'static str,
        found: f64,
        supported: u32,
    },
    #[error("\"version\" must be a whole number ≥ 1, found {found}")]
    BadVersion { found: String },
    #[error("missing member \"{0}\"")]
    MissingField(&'static str),
    #[error("\"{field}\" must be {expected}, found {found}")]
    WrongType {
        field: String,
        expected: &'static str,
        found: &'static str,
    },
    #[error("\"{field}\" has {got} value(s) but {expected} are expected")]
    WrongLength {
        field: String,
        expected: usize,
        got: usize,
    },
    #[error("'{name}' is not one of the file's DoFs ({available})")]
    UnknownDof { name: String, available: String },
    #[error("the folder has no .csv or .json demonstrations")]
    EmptyFolder,
    #[error(
        "a file named contexts.csv holds contexts, not a demonstration: give the demonstrations too"
    )]
    OnlyContexts,
    #[error("{0}")]
    Invalid(MathError),
    #[error("'{item}': {why}")]
    BadList { item: String, why: String },
    #[error("not a readable Parquet file: {0}")]
    Parquet(String),
    #[error("not a readable MCAP file: {0}")]
    Mcap(String),
    /// A table's or a bag's contents, in words.
    #[error("{0}")]
    Table(String),
    /// A motion-capture file's (ASF, AMC, BVH) contents, in words.
    #[error("{0}")]
    Motion(String),
    #[error(
        "there is no float vector feature '{key}' (the float vector features: {available}); \
         name one with --lerobot-key"
    )]
    UnknownFeature { key: String, available: String },
    #[error("codebase_version '{found}' is not a LeRobot version primos reads (v2.1, v3.0)")]
    LeRobotVersion { found: String },
    #[error("no episode is left to read: {why}")]
    NoEpisodes { why: String },
    #[error(
        "a ROS 2 bag in SQLite storage: primos reads MCAP bags. Convert it first: \
         `ros2 bag convert -i BAG -o out.yaml` (out.yaml: output_bags: [{{uri: BAG_mcap, \
         storage_id: mcap}}]) or `mcap convert FILE.db3 FILE.mcap`"
    )]
    SqliteBag,
    #[error(
        "a ROS 1 bag: primos reads ROS 2 bags (MCAP). Convert it first: \
         `mcap convert FILE.bag FILE.mcap` or `rosbags-convert --src FILE.bag --dst FOLDER`"
    )]
    Ros1Bag,
    #[error("there is no sensor_msgs/msg/JointState topic (the topics: {topics})")]
    NoJointState { topics: String },
    #[error("there are several JointState topics ({topics}): name one with --topic")]
    SeveralJointState { topics: String },
    #[error("--topic names '{topic}', which is not a JointState topic here (the topics: {topics})")]
    UnknownTopic { topic: String, topics: String },
    #[error("message {message}: {why}")]
    Message { message: usize, why: String },
}

/// A word on a file of primos's own where demonstrations were expected: a model or samples
/// written into the demonstrations' folder are read back with them.
fn format_hint(found: &str, expected: &str) -> &'static str {
    if expected == "primos.demonstrations" && found.starts_with("primos.") {
        " (a file primos wrote: keep outputs out of the demonstrations' folder, or list the \
         demonstration files)"
    } else {
        ""
    }
}

/// Names for a message, each quoted at most 40 characters, at most 12 of them ("…, and 99 988
/// more"): a file of 10⁵ columns must not make a message of megabytes.
pub fn name_list<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    const MOST: usize = 12;
    let names: Vec<&str> = names.into_iter().collect();
    let mut shown: Vec<String> = names
        .iter()
        .take(MOST)
        .map(|n| {
            let mut s: String = n.chars().take(40).collect();
            if n.chars().nth(40).is_some() {
                s.push('…');
            }
            s
        })
        .collect();
    if names.len() > MOST {
        shown.push(format!("and {} more", names.len() - MOST));
    }
    shown.join(", ")
}

/// A file's name for a message: control characters (a line break, an escape sequence that
/// would restyle the terminal) written as escapes, everything else as it is.
pub fn printable(name: &str) -> String {
    match name.chars().any(char::is_control) {
        false => name.to_string(),
        true => name
            .chars()
            .map(|c| match c.is_control() {
                true => c.escape_default().to_string(),
                false => c.to_string(),
            })
            .collect(),
    }
}

/// Every error of the io layer.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum IoError {
    #[error("{}: cannot read it: {source}", printable(.file))]
    Read {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: cannot write it: {source}", printable(.file))]
    Write {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot write the {what} as JSON: {reason}")]
    Serialize { what: &'static str, reason: String },
    #[error(
        "{}: not a regular file (a folder, a device or a pipe): primos reads files",
        printable(.file)
    )]
    NotAFile { file: String },
    #[error(
        "{}: larger than {max} bytes, more than primos reads from one file",
        printable(.file)
    )]
    TooLarge { file: String, max: u64 },
    #[error(
        "the output {} is the input {}: primos does not write over what it reads{hint}",
        printable(.output),
        printable(.input)
    )]
    OverInput {
        output: String,
        input: String,
        hint: &'static str,
    },
    #[error("{}{location}: {problem}", printable(.file))]
    Content {
        file: String,
        location: Location,
        problem: Problem,
    },
}

impl IoError {
    /// A content problem at a location of a file.
    pub fn content(file: &str, location: Location, problem: Problem) -> Self {
        Self::Content {
            file: file.to_string(),
            location,
            problem,
        }
    }
}

pub type Result<T, E = IoError> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_name_with_control_characters_is_shown_escaped() {
        assert_eq!(printable("a b/ü.csv"), "a b/ü.csv");
        assert_eq!(printable("x\n\u{1b}[31mred.csv"), "x\\n\\u{1b}[31mred.csv");
        let e = IoError::NotAFile {
            file: "take\r.csv".into(),
        };
        assert!(
            e.to_string().starts_with("take\\r.csv: not a regular file"),
            "{e}"
        );
    }
}
