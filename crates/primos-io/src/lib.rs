//! Files in and out (SPEC §1, §9, §11): CSV and JSON demonstrations, LeRobot datasets and ROS 2
//! bags, model and trajectory JSON.
//! Parsing works on bytes (the browser has no filesystem); `files` adds paths and folders.

#![forbid(unsafe_code)]

pub mod amc;
pub mod asf;
pub mod bvh;
pub mod cdr;
pub mod checks;
pub mod contexts;
pub mod csv;
pub mod decimal;
pub mod demos;
pub mod demos_json;
pub mod end_effector;
pub mod error;
pub mod file_demos;
pub mod files;
pub mod folder;
pub mod json;
pub mod lerobot;
pub mod mcap_file;
pub mod model;
pub mod parquet_table;
pub mod read_options;
pub mod rosbag;
mod schema;
pub mod session;
pub mod thrift;
pub mod trajectories;

pub use demos::{Source, dataset_from_sources, dataset_from_sources_with};
pub use demos_json::{demos_to_json, parse_demos_json};
pub use end_effector::{EndEffectorPaths, end_effector_to_json, parse_end_effector};
pub use error::{IoError, Location, Problem};
pub use folder::{Folder, MemoryFolder};
pub use model::{model_to_json, parse_model};
pub use read_options::{EpisodeSet, ReadOptions};
pub use trajectories::{
    NamedTrajectory, PredictionReport, SampleRequest, Trajectories, parse_trajectories,
    sample_trajectories, trajectories_to_json,
};

use nalgebra::DMatrix;
use serde::Serialize;

/// A document as JSON text, compact or pretty-printed; a failure names what was being written.
pub fn to_json<T: Serialize>(what: &'static str, doc: &T, pretty: bool) -> Result<String, IoError> {
    let text = if pretty {
        serde_json::to_string_pretty(doc)
    } else {
        serde_json::to_string(doc)
    };
    text.map_err(|e| IoError::Serialize {
        what,
        reason: e.to_string(),
    })
}

/// A matrix as a list of rows (the JSON layout of SPEC §9).
pub(crate) fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| m.row(r).iter().copied().collect())
        .collect()
}
