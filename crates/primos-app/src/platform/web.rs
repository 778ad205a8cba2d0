//! The browser's side of the editor: downloads, the tab's title, fetching a link's file, the
//! inbox that asynchronous work (dialogs, drops, fetches) delivers into, and the self-test's
//! report of what the editor shows. Nothing below the editor's handlers imports this.

use eframe::wasm_bindgen::{JsCast, JsValue};

use crate::PrimosApp;
use crate::action::{Action, Fetched, Inbox};

/// Offers `bytes` as a file download named `name`, of type `mime`.
pub fn download(name: &str, bytes: &[u8], mime: &str) -> Result<(), String> {
    let js = |e: JsValue| format!("{e:?}");
    let window = web_sys::window().ok_or("no window")?;
    let document = window.document().ok_or("no document")?;
    let parts = js_sys::Array::of1(&js_sys::Uint8Array::from(bytes));
    let options = web_sys::BlobPropertyBag::new();
    options.set_type(mime);
    let blob =
        web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &options).map_err(js)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(js)?;
    let anchor: web_sys::HtmlAnchorElement = document
        .create_element("a")
        .map_err(js)?
        .dyn_into()
        .map_err(|_| "not an anchor".to_string())?;
    anchor.set_href(&url);
    anchor.set_download(name);
    anchor.style().set_property("display", "none").map_err(js)?;
    let body = document.body().ok_or("no body")?;
    body.append_child(&anchor).map_err(js)?;
    anchor.click();
    body.remove_child(&anchor).map_err(js)?;
    // the browser may still be reading this URL: free the previous download's instead
    LAST_DOWNLOAD.with(|last| {
        if let Some(old) = last.replace(Some(url)) {
            let _ = web_sys::Url::revoke_object_url(&old);
        }
    });
    Ok(())
}

thread_local! {
    static LAST_DOWNLOAD: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

/// The tab's title (eframe leaves it to the page on the web).
pub fn set_title(title: &str) {
    if let Some(document) = web_sys::window().and_then(|w| w.document()) {
        document.set_title(title);
    }
}

/// Puts what arrived asynchronously into the inbox and wakes the UI.
pub fn deliver(inbox: &Inbox, ctx: Option<&eframe::egui::Context>, action: Action) {
    if let Ok(mut q) = inbox.lock() {
        q.push(action);
    }
    if let Some(ctx) = ctx {
        ctx.request_repaint();
    }
}

/// The value of `name` in the page's query (`?open=PATH`), decoded.
pub fn query_param(name: &str) -> Option<String> {
    let search = web_sys::window()?.location().search().ok()?;
    web_sys::UrlSearchParams::new_with_str(&search)
        .ok()?
        .get(name)
        .filter(|v| !v.is_empty())
}

/// `path` as an absolute URL (relative to the page), and the page's address that opens it.
fn link_for(path: &str) -> (String, String) {
    let href = web_sys::window()
        .and_then(|w| w.location().href().ok())
        .unwrap_or_default();
    let url = web_sys::Url::new_with_base(path, &href)
        .map(|u| u.href())
        .unwrap_or_else(|_| path.to_string());
    let link = match web_sys::Url::new(&href) {
        Ok(page) => {
            page.set_hash("");
            page.set_search("");
            page.search_params().set("open", path);
            page.href()
        }
        Err(_) => format!("?open={}", js_sys::encode_uri_component(path)),
    };
    (url, link)
}

/// The bytes at `url`, or why not (the HTTP status, or the network error).
async fn fetch(url: &str) -> Result<Vec<u8>, String> {
    use wasm_bindgen_futures::JsFuture;
    let js = |e: JsValue| e.as_string().unwrap_or_else(|| format!("{e:?}"));
    let window = web_sys::window().ok_or("no window")?;
    let response: web_sys::Response = JsFuture::from(window.fetch_with_str(url))
        .await
        .map_err(|e| format!("the request failed ({})", js(e)))?
        .dyn_into()
        .map_err(|_| "the answer is not an HTTP response".to_string())?;
    if !response.ok() {
        return Err(format!(
            "HTTP {} {}",
            response.status(),
            response.status_text()
        ));
    }
    let buffer = JsFuture::from(response.array_buffer().map_err(js)?)
        .await
        .map_err(js)?;
    Ok(js_sys::Uint8Array::new(&buffer).to_vec())
}

/// Fetches `path` (relative to the page) and opens it at the next frame, through the inbox.
pub fn open_link(path: &str, inbox: &Inbox, ctx: Option<&eframe::egui::Context>) {
    let (url, link) = link_for(path);
    let (inbox, ctx) = (inbox.clone(), ctx.cloned());
    wasm_bindgen_futures::spawn_local(async move {
        let result = fetch(&url).await;
        let fetched = Fetched {
            link,
            url,
            result,
            files: Vec::new(),
        };
        deliver(&inbox, ctx.as_ref(), Action::OpenFetched(fetched));
    });
}

/// Fetches a LeRobot dataset by its `meta/info.json` (relative to the page): round after round
/// the files its metadata names (no folder listing), then opens them at the next frame.
pub fn open_dataset_link(path: &str, inbox: &Inbox, ctx: Option<&eframe::egui::Context>) {
    use primos_io::folder::MemoryFolder;
    let (url, link) = link_for(path);
    let base = url
        .split(['?', '#'])
        .next()
        .unwrap_or(&url)
        .strip_suffix(primos_io::lerobot::INFO)
        .unwrap_or(&url)
        .to_string();
    let (inbox, ctx) = (inbox.clone(), ctx.cloned());
    wasm_bindgen_futures::spawn_local(async move {
        let mut folder = MemoryFolder::default();
        let options = primos_io::ReadOptions::default();
        let result = 'rounds: loop {
            // a metadata error is the reader's to say, with the files fetched so far
            let wanted = primos_io::lerobot::wanted_files(&folder, &options).unwrap_or_default();
            if wanted.is_empty() {
                break Ok(Vec::new());
            }
            for rel in wanted {
                match fetch(&format!("{base}{rel}")).await {
                    Ok(bytes) => folder.insert(rel, bytes),
                    Err(e) => break 'rounds Err(format!("{rel}: {e}")),
                }
            }
        };
        let fetched = Fetched {
            link,
            url,
            result,
            files: folder.into_files(),
        };
        deliver(&inbox, ctx.as_ref(), Action::OpenFetched(fetched));
    });
}

thread_local! {
    static SELFTEST: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// The page runs its self-test (`?selftest`): [`report_state`] writes what the editor shows.
pub fn set_selftest(on: bool) {
    SELFTEST.with(|s| s.set(on));
}

/// With `?selftest`: what the editor shows after files arrived (a fetch, a pick, a drop),
/// written into `<pre id="selftest-state">` as JSON — the title, the message, the via-point
/// counts, the link and the trajectories an export would write (100 steps) — for a test to read.
pub fn report_state(app: &PrimosApp) {
    if !SELFTEST.with(|s| s.get()) {
        return;
    }
    let editor = &app.editor;
    let trajectories = editor
        .export_trajectories(100, editor.duration())
        .map_err(|e| e.to_string())
        .and_then(|t| primos_io::trajectories_to_json(&t).map_err(|e| e.to_string()));
    let state = serde_json::json!({
        "title": app.title,
        "name": editor.dataset_name(),
        "message": app.message,
        "vias": editor.vias().len(),
        "task_vias": editor.task_vias().len(),
        "link": app.link,
        "duration": editor.duration(),
        "trajectories": trajectories.unwrap_or_else(|e| format!("error: {e}")),
    });
    if let Err(e) = write_pre("selftest-state", &state.to_string()) {
        log::error!("primos self-test: {e}");
    }
}

/// Writes `text` into the hidden `<pre id=ID>` (made when missing).
pub fn write_pre(id: &str, text: &str) -> Result<(), String> {
    let document = web_sys::window()
        .and_then(|w| w.document())
        .ok_or("no document")?;
    let pre = match document.get_element_by_id(id) {
        Some(pre) => pre,
        None => {
            let pre = document
                .create_element("pre")
                .map_err(|e| format!("{e:?}"))?;
            pre.set_id(id);
            pre.set_attribute("hidden", "")
                .map_err(|e| format!("{e:?}"))?;
            document
                .body()
                .ok_or("no body")?
                .append_child(&pre)
                .map_err(|e| format!("{e:?}"))?;
            pre
        }
    };
    pre.set_text_content(Some(text));
    Ok(())
}
