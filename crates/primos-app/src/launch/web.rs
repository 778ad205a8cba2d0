//! The editor in a browser: the entry point that `trunk` calls, and the page's self-test. wgpu
//! picks WebGPU where the browser has it and WebGL2 otherwise; settings live in local storage
//! through eframe's persistence.

use eframe::wasm_bindgen::JsCast;
use eframe::wasm_bindgen::JsValue;

use crate::PrimosApp;
use crate::action::{Action, Inbox};
use crate::platform::web::{deliver, open_link, query_param, set_selftest, write_pre};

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
    use primos_io::{
        demos_to_json, model_to_json, sample_trajectories, to_json, trajectories_to_json,
    };
    use primos_math::evaluation::per_demo_report;
    use primos_math::synthetic::{POURING_DEMOS, pouring_dataset};
    use primos_math::{FitParams, ProPrimos};
    let dataset = pouring_dataset(POURING_DEMOS).map_err(|e| e.to_string())?;
    let model = ProPrimos::fit(&dataset, &FitParams::default(), 5).map_err(|e| e.to_string())?;
    let samples = sample_trajectories(&model, &SELFTEST_REQUEST).map_err(|e| e.to_string())?;
    let task = selftest_task(&model)?;
    let per_demo = per_demo_report(
        &dataset,
        &FitParams::default(),
        primos_math::inspect::DEFAULT_COMPONENTS,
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
const SELFTEST_REQUEST: primos_io::SampleRequest = primos_io::SampleRequest {
    steps: 100,
    duration: None,
    vias: Vec::new(),
    alpha: None,
    count: Some(5),
    seed: 7,
    band: false,
};

/// The task-space self-test: `primos sample MODEL --urdf assets/panda_primitive.urdf
/// --via-ee "phase=0.6,x=0.57,y=0,z=0.37" --count 5 --seed 7 --steps 100 --duration 5
/// --within-limits`.
pub const SELFTEST_TASK: ([f64; 3], f64, f64) = ([0.57, 0.0, 0.37], 0.6, 5.0);

fn selftest_task(model: &primos_math::ProPrimos) -> Result<String, String> {
    use primos_robot::mapping::map_dofs;
    use primos_robot::sample::{OnRobot, default_attempts, sample_on_robot};
    use primos_robot::task::{DEFAULT_TASK_VARIANCE, TaskVia};
    let (target, phase, duration) = SELFTEST_TASK;
    let (robot, _) = primos_robot::panda::builtin_panda().map_err(|e| e.to_string())?;
    let mapping = map_dofs(model.dofs(), &robot);
    let via = TaskVia {
        phase,
        link: robot.end_effector(),
        target: target.into(),
        variance: DEFAULT_TASK_VARIANCE,
    };
    let request = primos_io::SampleRequest {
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
            conversion: &primos_robot::units::Conversion::identity(model.dofs().len()),
        },
    )
    .map_err(|e| e.to_string())?;
    primos_io::trajectories_to_json(&sampled.trajectories).map_err(|e| e.to_string())
}

/// With `?selftest`: `window.primosRecord()` asks for *File → Export recording (GIF)…* (the
/// test cannot find the menu entry on the canvas).
fn expose_record_hook(inbox: &Inbox, ctx: &eframe::egui::Context) {
    use eframe::wasm_bindgen::closure::Closure;
    let (inbox, ctx) = (inbox.clone(), ctx.clone());
    let hook = Closure::<dyn Fn()>::new(move || {
        deliver(&inbox, Some(&ctx), Action::RecordGif);
    });
    if let Some(window) = web_sys::window() {
        let _ = js_sys::Reflect::set(&window, &JsValue::from_str("primosRecord"), hook.as_ref());
    }
    // the page keeps the hook for its lifetime
    hook.forget();
}

/// Starts the editor in the page's `<canvas id="primos">` (the wasm binary's `main`).
/// The browser's fonts: egui's Ubuntu-Light for all text (monospace too) and egui's icons, as
/// egui's default fonts have them, but without Hack (a third of the fonts' bytes in the bundle).
fn fonts() -> eframe::egui::FontDefinitions {
    use eframe::egui::{self, FontData, FontFamily, FontTweak};
    use std::sync::Arc;
    let mut fonts = egui::FontDefinitions::empty();
    fonts.font_data.insert(
        "Ubuntu-Light".into(),
        Arc::new(FontData::from_static(epaint_default_fonts::UBUNTU_LIGHT)),
    );
    fonts.font_data.insert(
        "egui-icons".into(),
        Arc::new(
            FontData::from_static(epaint_default_fonts::EGUI_ICONS).tweak(FontTweak {
                scale: 0.90,
                ..Default::default()
            }),
        ),
    );
    for family in [FontFamily::Proportional, FontFamily::Monospace] {
        fonts
            .families
            .insert(family, vec!["Ubuntu-Light".into(), "egui-icons".into()]);
    }
    fonts
}

pub fn start() {
    eframe::WebLogger::init(log::LevelFilter::Warn).ok();
    let wants_selftest = web_sys::window()
        .and_then(|w| w.location().search().ok())
        .and_then(|q| web_sys::UrlSearchParams::new_with_str(&q).ok())
        .is_some_and(|p| p.has("selftest"));
    set_selftest(wants_selftest);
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
                    cc.egui_ctx.set_fonts(fonts());
                    let app = PrimosApp::from_creation_context(cc, 1)?;
                    match &open {
                        // a LeRobot dataset: the files its metadata names
                        Some(path) if path.ends_with(primos_io::lerobot::INFO) => {
                            crate::platform::web::open_dataset_link(
                                path,
                                &app.inbox,
                                Some(&cc.egui_ctx),
                            )
                        }
                        Some(path) => open_link(path, &app.inbox, Some(&cc.egui_ctx)),
                        None => {}
                    }
                    if wants_selftest {
                        expose_record_hook(&app.inbox, &cc.egui_ctx);
                        let timed = super::web_frames::Timed::new(app, &cc.egui_ctx);
                        return Ok(Box::new(timed) as Box<dyn eframe::App>);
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
