//! Platform code, kept apart so that nothing below the handlers depends on where the editor
//! runs: the browser's downloads, title, fetches and inbox (`web`) and the native file dialogs
//! (`dialogs`).

#[cfg(not(target_arch = "wasm32"))]
pub mod dialogs;
#[cfg(target_arch = "wasm32")]
pub mod web;
