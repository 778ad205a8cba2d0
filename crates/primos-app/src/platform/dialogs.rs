//! The native file dialogs (rfd, through the desktop's portal): what the user picked, or `None`
//! when they cancelled. The browser's dialogs are asynchronous and deliver through the inbox.

use std::path::PathBuf;

use crate::action::FileKind;

/// Files to open, filtered by a name and extensions.
pub fn pick_files(what: &str, extensions: &[&str]) -> Option<Vec<PathBuf>> {
    rfd::FileDialog::new()
        .add_filter(what, extensions)
        .pick_files()
}

/// A folder to open.
pub fn pick_folder() -> Option<PathBuf> {
    rfd::FileDialog::new().pick_folder()
}

/// Where to save a file suggested as `default_name` (with the filter of `kind`, if any).
pub fn save_file(default_name: &str, kind: Option<FileKind>) -> Option<PathBuf> {
    let dialog = rfd::FileDialog::new().set_file_name(default_name);
    let dialog = match kind {
        Some(kind) => {
            let (what, extensions) = kind.filter();
            dialog.add_filter(what, extensions)
        }
        None => dialog,
    };
    dialog.save_file()
}
