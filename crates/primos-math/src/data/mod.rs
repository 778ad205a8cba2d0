//! The data the pipeline starts from: demonstrations and datasets, the checked fit settings, and
//! the built-in synthetic sets.

pub mod dataset;
pub mod params;
pub mod synthetic;
pub mod time;
