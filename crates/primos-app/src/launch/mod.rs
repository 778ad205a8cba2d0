//! Where the editor starts: natively (`native`: a window, the command line's launch options,
//! the screenshot tool) or in a browser (`web`: the page's canvas and its self-test).

#[cfg(not(target_arch = "wasm32"))]
pub mod native;
#[cfg(target_arch = "wasm32")]
pub mod web;
#[cfg(target_arch = "wasm32")]
mod web_frames;
