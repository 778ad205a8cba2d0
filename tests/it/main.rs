//! The integration tests, in one binary (each binary links egui, wgpu and eframe once: 15 of
//! them were most of a cold build's time and disk). One module per concern; the modules of the
//! optional parts are compiled when their feature is on (it is by default). Apart: `tests/idle.rs`
//! (its counting global allocator must see that test's allocations alone) and the browser test,
//! `web/test/run`.

#[cfg(all(feature = "cli", feature = "render"))]
mod cli;
#[cfg(all(feature = "cli", feature = "render"))]
mod cli_robot;
#[cfg(feature = "cli")]
mod coactivation;
mod common;
#[cfg(feature = "cli")]
mod contexts;
mod degenerate;
#[cfg(all(feature = "cli", feature = "render"))]
mod docs;
#[cfg(feature = "editor")]
mod editor;
#[cfg(feature = "editor")]
mod editor_coactivation;
#[cfg(feature = "editor")]
mod editor_context;
#[cfg(feature = "editor")]
mod editor_prediction;
#[cfg(feature = "editor")]
mod editor_robot;
mod formats;
mod glyphs;
#[cfg(feature = "cli")]
mod layout;
#[cfg(all(feature = "cli", feature = "render"))]
mod nothing_lost;
#[cfg(feature = "editor")]
mod panels;
#[cfg(feature = "cli")]
mod prediction;
mod properties;
mod real_data;
#[cfg(feature = "render")]
mod render;
#[cfg(feature = "cli")]
mod reproduction;
mod robot;
#[cfg(feature = "editor")]
mod session;
#[cfg(feature = "cli")]
mod skeletons;
#[cfg(feature = "editor")]
mod snapshots;
#[cfg(feature = "editor")]
mod undo;
