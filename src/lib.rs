//! primos — principal movements: compact, editable, probabilistic movement primitives.
//!
//! Layers, one way: [`math`] (no UI, no filesystem) → [`io`] (CSV/JSON) → [`robot`] (URDF, FK,
//! meshes) → `render` (wgpu) → `app` (the egui editor) and the command line. The core (math, io,
//! robot, [`theme`], [`allocator`]) builds without default features: `render`, `editor` and
//! `cli` are cargo features, on by default.

pub mod allocator;
pub mod io;
pub mod math;
pub mod robot;
pub mod theme;

#[cfg(feature = "editor")]
pub mod app;
#[cfg(feature = "render")]
pub mod render;

#[cfg(all(feature = "cli", not(target_arch = "wasm32")))]
pub mod cli;
