//! Drawing robots with wgpu (WGSL in `shaders/`): primitives and meshes, an orbit camera, and one
//! renderer used offscreen (CLI, tests) and inside the editor.

#![forbid(unsafe_code)]

pub mod camera;
pub mod geometry;
pub mod offscreen;
pub mod recording;
pub mod renderer;

pub use camera::OrbitCamera;
pub use renderer::{Frame, Polyline, RobotRenderer};
