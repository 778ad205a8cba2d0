//! primos — principal movements: compact, editable, probabilistic movement primitives.
//!
//! Layers, one way: [`math`] (no UI, no filesystem) → [`io`] (CSV/JSON) → the command line.

pub mod app;
pub mod io;
pub mod math;
pub mod render;
pub mod robot;

#[cfg(not(target_arch = "wasm32"))]
pub mod cli;
