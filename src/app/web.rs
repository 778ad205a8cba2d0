//! The editor in a browser: the entry point that `trunk` calls, and the browser side of export
//! (a download). wgpu picks WebGPU where the browser has it and WebGL2 otherwise; settings live
//! in local storage through eframe's persistence.

use eframe::wasm_bindgen::{JsCast, JsValue};

use super::PrimosApp;

/// Offers `text` as a file download named `name`.
pub fn download(name: &str, text: &str) -> Result<(), String> {
    let js = |e: JsValue| format!("{e:?}");
    let window = web_sys::window().ok_or("no window")?;
    let document = window.document().ok_or("no document")?;
    let parts = js_sys::Array::of1(&JsValue::from_str(text));
    let options = web_sys::BlobPropertyBag::new();
    options.set_type("application/json");
    let blob = web_sys::Blob::new_with_str_sequence_and_options(&parts, &options).map_err(js)?;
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
    let document = web_sys::window()
        .and_then(|w| w.document())
        .ok_or("no document")?;
    let body = document.body().ok_or("no body")?;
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
        let pre = document
            .create_element("pre")
            .map_err(|e| format!("{e:?}"))?;
        pre.set_id(id);
        pre.set_attribute("hidden", "")
            .map_err(|e| format!("{e:?}"))?;
        pre.set_text_content(Some(&text));
        body.append_child(&pre).map_err(|e| format!("{e:?}"))?;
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

/// Starts the editor in the page's `<canvas id="primos">` (the wasm binary's `main`).
pub fn start() {
    eframe::WebLogger::init(log::LevelFilter::Warn).ok();
    let wants_selftest = web_sys::window()
        .and_then(|w| w.location().search().ok())
        .is_some_and(|q| q.contains("selftest"));
    if wants_selftest && let Err(e) = selftest() {
        log::error!("primos self-test failed: {e}");
    }
    wasm_bindgen_futures::spawn_local(async {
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
                Box::new(|cc| {
                    PrimosApp::from_creation_context(cc, 1)
                        .map(|a| Box::new(a) as Box<dyn eframe::App>)
                        .map_err(|e| e.into())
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
