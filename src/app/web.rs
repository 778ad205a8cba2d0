//! The editor in a browser: the entry point that `trunk` calls, and the browser side of export
//! (a download). wgpu picks WebGPU where the browser has it and WebGL2 otherwise; settings live
//! in local storage through eframe's persistence.

use eframe::wasm_bindgen::{JsCast, JsValue};

use super::PrimosApp;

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

/// Shows a message in the page's status element (the loading text, or why the editor failed).
fn set_status(text: &str, failed: bool) {
    let Some(document) = web_sys::window().and_then(|w| w.document()) else {
        return;
    };
    if let Some(el) = document.get_element_by_id("status") {
        el.set_text_content(Some(text));
        let class = if failed {
            "status failed"
        } else {
            "status hidden"
        };
        el.set_class_name(class);
    }
}

/// With `?selftest` in the URL: the built-in set fitted and sampled here, in wasm, written into
/// `<pre id="selftest-model">` and `<pre id="selftest-samples">` so that a test can feed the
/// model to the native `primos sample` and compare the bits; and the set itself with its
/// demonstration inspector's table (`selftest-demos`, `selftest-per-demo`), for the native
/// `primos eval --per-demo` to be compared with; and 5 samples within the built-in Panda's
/// limits through an end-effector via-point (`selftest-task`), for the native
/// `primos sample --urdf … --via-ee … --within-limits` ([`SELFTEST_TASK`]).
fn selftest() -> Result<(), String> {
    use crate::io::{
        demos_to_json, model_to_json, sample_trajectories, to_json, trajectories_to_json,
    };
    use crate::math::evaluation::per_demo_report;
    use crate::math::synthetic::{POURING_DEMOS, pouring_dataset};
    use crate::math::{FitParams, ProPrimos};
    let dataset = pouring_dataset(POURING_DEMOS).map_err(|e| e.to_string())?;
    let model = ProPrimos::fit(&dataset, &FitParams::default(), 5).map_err(|e| e.to_string())?;
    let samples = sample_trajectories(&model, &SELFTEST_REQUEST).map_err(|e| e.to_string())?;
    let task = selftest_task(&model)?;
    let per_demo = per_demo_report(
        &dataset,
        &FitParams::default(),
        crate::math::inspect::DEFAULT_COMPONENTS,
    )
    .map_err(|e| e.to_string())?;
    for (id, text) in [
        (
            "selftest-model",
            model_to_json(&model).map_err(|e| e.to_string())?,
        ),
        (
            "selftest-samples",
            trajectories_to_json(&samples).map_err(|e| e.to_string())?,
        ),
        (
            "selftest-demos",
            demos_to_json(&dataset).map_err(|e| e.to_string())?,
        ),
        ("selftest-task", task),
        (
            "selftest-per-demo",
            to_json("per-demonstration table", &per_demo, false).map_err(|e| e.to_string())?,
        ),
    ] {
        write_pre(id, &text)?;
    }
    Ok(())
}

/// The draw of the self-test: `primos sample MODEL --count 5 --seed 7 --steps 100`.
const SELFTEST_REQUEST: crate::io::SampleRequest = crate::io::SampleRequest {
    steps: 100,
    duration: None,
    vias: Vec::new(),
    alpha: None,
    count: Some(5),
    seed: 7,
};

/// The task-space self-test: `primos sample MODEL --urdf assets/panda_primitive.urdf
/// --via-ee "phase=0.6,x=0.57,y=0,z=0.37" --count 5 --seed 7 --steps 100 --duration 5
/// --within-limits`.
pub const SELFTEST_TASK: ([f64; 3], f64, f64) = ([0.57, 0.0, 0.37], 0.6, 5.0);

fn selftest_task(model: &crate::math::ProPrimos) -> Result<String, String> {
    use crate::robot::mapping::map_dofs;
    use crate::robot::sample::{OnRobot, default_attempts, sample_on_robot};
    use crate::robot::task::{DEFAULT_TASK_VARIANCE, TaskVia};
    let (target, phase, duration) = SELFTEST_TASK;
    let (robot, _) = crate::robot::panda::builtin_panda().map_err(|e| e.to_string())?;
    let mapping = map_dofs(model.dofs(), &robot);
    let via = TaskVia {
        phase,
        link: robot.end_effector(),
        target: target.into(),
        variance: DEFAULT_TASK_VARIANCE,
    };
    let request = crate::io::SampleRequest {
        duration: Some(duration),
        ..SELFTEST_REQUEST
    };
    let sampled = sample_on_robot(
        model,
        &request,
        &OnRobot {
            robot: &robot,
            mapping: &mapping,
            task_vias: std::slice::from_ref(&via),
            within_limits: Some(default_attempts(5)),
        },
    )
    .map_err(|e| e.to_string())?;
    crate::io::trajectories_to_json(&sampled.trajectories).map_err(|e| e.to_string())
}

/// The value of `name` in the page's query (`?open=PATH`), decoded.
fn query_param(name: &str) -> Option<String> {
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
pub(super) fn open_link(
    path: &str,
    inbox: &super::files::Inbox,
    ctx: Option<&eframe::egui::Context>,
) {
    let (url, link) = link_for(path);
    let (inbox, ctx) = (inbox.clone(), ctx.cloned());
    wasm_bindgen_futures::spawn_local(async move {
        let result = fetch(&url).await;
        let fetched = super::link::Fetched { link, url, result };
        super::files::deliver(&inbox, ctx.as_ref(), super::Action::OpenFetched(fetched));
    });
}

thread_local! {
    static SELFTEST: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// With `?selftest`: what the editor shows after files arrived (a fetch, a pick, a drop),
/// written into `<pre id="selftest-state">` as JSON — the title, the message, the via-point
/// counts, the link and the trajectories an export would write (100 steps) — for a test to read.
pub(super) fn report_state(app: &PrimosApp) {
    if !SELFTEST.with(|s| s.get()) {
        return;
    }
    let editor = &app.editor;
    let trajectories = editor
        .export_trajectories(100, editor.duration())
        .map_err(|e| e.to_string())
        .and_then(|t| crate::io::trajectories_to_json(&t).map_err(|e| e.to_string()));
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

/// With `?selftest`: `window.primosRecord()` asks for *File → Export recording (GIF)…* (the
/// test cannot find the menu entry on the canvas).
fn expose_record_hook(inbox: &super::files::Inbox, ctx: &eframe::egui::Context) {
    use eframe::wasm_bindgen::closure::Closure;
    let (inbox, ctx) = (inbox.clone(), ctx.clone());
    let hook = Closure::<dyn Fn()>::new(move || {
        super::files::deliver(&inbox, Some(&ctx), super::Action::RecordGif);
    });
    if let Some(window) = web_sys::window() {
        let _ = js_sys::Reflect::set(&window, &JsValue::from_str("primosRecord"), hook.as_ref());
    }
    // the page keeps the hook for its lifetime
    hook.forget();
}

/// Writes `text` into the hidden `<pre id=ID>` (made when missing).
fn write_pre(id: &str, text: &str) -> Result<(), String> {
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

/// Starts the editor in the page's `<canvas id="primos">` (the wasm binary's `main`).
pub fn start() {
    eframe::WebLogger::init(log::LevelFilter::Warn).ok();
    let wants_selftest = web_sys::window()
        .and_then(|w| w.location().search().ok())
        .and_then(|q| web_sys::UrlSearchParams::new_with_str(&q).ok())
        .is_some_and(|p| p.has("selftest"));
    SELFTEST.with(|s| s.set(wants_selftest));
    if wants_selftest && let Err(e) = selftest() {
        log::error!("primos self-test failed: {e}");
    }
    let open = query_param("open");
    wasm_bindgen_futures::spawn_local(async move {
        let Some(canvas) = web_sys::window()
            .and_then(|w| w.document())
            .and_then(|d| d.get_element_by_id("primos"))
            .and_then(|c| c.dyn_into::<web_sys::HtmlCanvasElement>().ok())
        else {
            set_status("primos: the page has no <canvas id=\"primos\">", true);
            return;
        };
        let options = eframe::WebOptions {
            depth_buffer: 32,
            ..Default::default()
        };
        let result = eframe::WebRunner::new()
            .start(
                canvas,
                options,
                Box::new(move |cc| {
                    let app = PrimosApp::from_creation_context(cc, 1)?;
                    if let Some(path) = &open {
                        open_link(path, &app.inbox, Some(&cc.egui_ctx));
                    }
                    if wants_selftest {
                        expose_record_hook(&app.inbox, &cc.egui_ctx);
                    }
                    Ok(Box::new(app) as Box<dyn eframe::App>)
                }),
            )
            .await;
        match result {
            Ok(()) => set_status("", false),
            Err(e) => {
                let detail = e.as_string().unwrap_or_else(|| format!("{e:?}"));
                set_status(
                    &format!(
                        "primos could not start: {detail}. It needs a browser with WebGPU or \
                         WebGL2 (a recent Chrome, Firefox, Safari or Edge, with hardware \
                         acceleration or WebGL enabled)."
                    ),
                    true,
                );
            }
        }
    });
}
