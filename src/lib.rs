//! primos — principal movements: compact, editable, probabilistic movement primitives.
//!
//! This package is the `primos` command line (and, in a browser, the editor); its library
//! gathers the layers' crates under one name: [`math`] (`primos-math`: no UI, no filesystem) →
//! [`io`] (`primos-io`: files) → [`robot`] (`primos-robot`: URDF, FK, meshes) → `render`
//! (`primos-render`, wgpu) → `app` (`primos-app`, the egui editor) and the command line. The
//! core (math, io, robot, [`theme`]) builds without default features: `render`, `editor` and
//! `cli` are cargo features, on by default.

#![forbid(unsafe_code)]

pub use primos_io as io;
pub use primos_math as math;
pub use primos_robot as robot;
pub use primos_theme as theme;

#[cfg(feature = "editor")]
pub use primos_app as app;
#[cfg(feature = "render")]
pub use primos_render as render;

#[cfg(all(feature = "cli", not(target_arch = "wasm32")))]
pub mod cli;
