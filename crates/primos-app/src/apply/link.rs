//! Sharing by link: in a browser the page opens the file its address names
//! (`index.html?open=PATH`, fetched without threads, relative to the page) and the example
//! session it ships; *Copy link* then gives the address that opens the same file again. A failed
//! fetch says the URL and the HTTP status, and the session stays.

use crate::PrimosApp;
use crate::action::{Fetched, Picked};
use crate::error::{AppError, Feedback, Outcome};

/// The example session `dist/` ships (from `web/examples/`), relative to the page.
pub const EXAMPLE_SESSION: &str = "examples/pouring.session.json";

/// The example session's text (the same file the page fetches).
#[cfg(not(target_arch = "wasm32"))]
pub const EXAMPLE_SESSION_TEXT: &str =
    include_str!("../../../../web/examples/pouring.session.json");

impl PrimosApp {
    /// The link that opens the current session again, when it was opened from one.
    pub fn link(&self) -> Option<&str> {
        self.link.as_deref()
    }

    /// Opens what a link fetched, like a picked file; the link is kept for *Copy link*.
    pub(crate) fn open_fetched(&mut self, fetched: Fetched) -> Outcome {
        let name = fetched.file_name();
        let root = fetched.dataset_name();
        let bytes = fetched.result.map_err(|reason| AppError::Fetch {
            url: fetched.url.clone(),
            reason,
        })?;
        let said = match fetched.files.is_empty() {
            true => self.open_files(vec![Picked::from_bytes(name, bytes)])?,
            // a dataset: its files under its folder's name, as a picked folder keeps them
            false => {
                let files = fetched
                    .files
                    .into_iter()
                    .map(|(rel, bytes)| Picked::from_bytes(format!("{root}/{rel}"), bytes))
                    .collect();
                self.open_files(files)?
            }
        };
        self.link = Some(fetched.link);
        Ok(said)
    }

    /// Puts the link on the clipboard.
    pub(crate) fn copy_link(&mut self) -> Outcome {
        let link = self.link.clone().ok_or(AppError::NoLink)?;
        if let Some(ctx) = &self.ctx {
            ctx.copy_text(link.clone());
        }
        Ok(Feedback::Notice(format!(
            "copied the link {link} (it opens the file as it was opened: save a session to \
             share your edits since)"
        )))
    }

    /// Opens the example session: fetched next to the page in a browser (so it has a link),
    /// from the binary natively.
    pub(crate) fn open_example(&mut self) -> Outcome {
        #[cfg(target_arch = "wasm32")]
        {
            crate::platform::web::open_link(EXAMPLE_SESSION, &self.inbox, self.ctx.as_ref());
            Ok(Feedback::Quiet)
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            let name = EXAMPLE_SESSION
                .rsplit('/')
                .next()
                .unwrap_or(EXAMPLE_SESSION);
            self.open_files(vec![Picked::from_bytes(
                name,
                EXAMPLE_SESSION_TEXT.as_bytes().to_vec(),
            )])
        }
    }
}
