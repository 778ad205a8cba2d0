//! Whole editor frames, CPU only (UI, plots, FK, tessellation; the GPU work of the 3D view runs
//! elsewhere), at the sizes users have:
//! - the built-in pouring set, 7 plots, 10 samples;
//! - the mocap walks (18 × ~600 × 62), 6 plots, 50 samples, the meshed Panda playing;
//! - 200 demonstrations × 8 DoF (the `panda_reach_target` set), all 8 plots, 10 samples, the
//!   meshed Panda; and the same with a slider moved every frame, a context slider moved every
//!   frame, and the prediction's fraction seen moved every frame;
//! - the built-in set with 10 samples while the end-effector handle is dragged: a task-space
//!   via-point moved every frame (conditioning through the kinematics, band, samples, limits);
//! - undo and redo of a slider move with the mocap walks loaded (no frame);
//! - the Demonstrations tab on the mocap walks while its held-out errors are computed (a frame
//!   and one held-out step; restarted, untimed, when all are known).
//!
//! Without `../shared` the data sets are synthetic ones of the same shape (and the Panda the
//! built-in one). Run: `cargo bench --bench editor`.

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{Criterion, criterion_group, criterion_main};
use eframe::egui;
use primos::app::action::Picked;
use primos::app::launch::native::Launch;
use primos::app::timed_frame::{PAGE, timed_frame};
use primos::app::{Action, PrimosApp, State};

/// The native editor's allocator (the binary's, src/main.rs): frames free and reuse megabytes of
/// vertices, which is the allocator's work as much as the editor's.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

const SIZE: egui::Vec2 = egui::vec2(1400.0, 860.0);

fn shared() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared")
}

/// The editor on a shared dataset (or a synthetic one of `m` × `frames` × `d`), the meshed
/// Panda when it is there, `samples` samples and the first `plots` joints plotted.
fn app(set: &str, shape: (usize, usize, usize), plots: usize, samples: usize) -> PrimosApp {
    let urdf = shared()
        .join("robots")
        .join("example-robot-data/robots/panda_description/urdf/panda.urdf");
    app_on(set, shape, plots, samples, urdf)
}

/// [`app`] on the robot `urdf` (a file, or `builtin:cmu`).
fn app_on(
    set: &str,
    (m, d, frames): (usize, usize, usize),
    plots: usize,
    samples: usize,
    urdf: PathBuf,
) -> PrimosApp {
    let data = shared().join("datasets").join(set);
    let robots = shared().join("robots");
    let builtin = urdf.to_str().is_some_and(|u| u.starts_with("builtin:"));
    let mut app = PrimosApp::new(State::default()).unwrap();
    if !data.is_dir() {
        eprintln!("no ../shared/datasets/{set}: a synthetic set of the same shape");
        let ds = primos::math::synthetic::wave_dataset(m, d, frames).unwrap();
        let json = primos::io::demos_to_json(&ds).unwrap();
        app.apply(Action::OpenFiles(vec![Picked::from_bytes(
            "synthetic.json",
            json.into_bytes(),
        )]));
    }
    app.apply_launch(&Launch {
        files: if data.is_dir() { vec![data] } else { vec![] },
        urdf: (builtin || urdf.is_file()).then_some(urdf),
        package_paths: vec![robots],
        samples: Some(samples),
        ..Default::default()
    });
    let dofs = app.editor().dofs();
    app.state_mut().plot.shown_joints = (0..dofs).map(|i| i < plots).collect();
    if let Some(m) = app.message() {
        eprintln!("editor message: {m}");
    }
    eprintln!(
        "{} demonstrations, {} DoF, {} samples, {} joints plotted, robot {}",
        app.editor().dataset().map_or(0, |d| d.len()),
        app.editor().dofs(),
        app.editor().samples().len(),
        app.state().plot.shown_joints.iter().filter(|s| **s).count(),
        app.editor().robot().name
    );
    app
}

/// One frame with its tessellation; returns the number of primitives.
fn frame(ctx: &egui::Context, app: &mut PrimosApp, t: f64) -> usize {
    timed_frame(ctx, app, SIZE, t, &|| 0.0).primitives
}

/// Frames of `app`, playing, each after `before` (a slider move, or nothing).
fn bench_frames(
    c: &mut Criterion,
    name: &str,
    mut app: PrimosApp,
    mut before: impl FnMut(&mut PrimosApp),
) {
    let ctx = egui::Context::default();
    let mut t = 0.0;
    for _ in 0..5 {
        t += 1.0 / 60.0;
        frame(&ctx, &mut app, t);
    }
    c.bench_function(name, |b| {
        b.iter(|| {
            before(&mut app);
            t += 1.0 / 60.0;
            black_box(frame(&ctx, &mut app, t))
        })
    });
}

/// A slider moved to and fro, one step per frame.
fn slider_mover() -> impl FnMut(&mut PrimosApp) {
    let mut v = 0.5;
    move |app: &mut PrimosApp| {
        v = -v;
        app.apply(Action::SetSlider {
            component: 0,
            value: v,
        });
    }
}

fn editor_frames(c: &mut Criterion) {
    let mut builtin = PrimosApp::new(State::default()).unwrap();
    builtin.apply(Action::DrawSamples {
        count: 10,
        seed: Some(1),
    });
    builtin.apply(Action::TogglePlay);
    bench_frames(
        c,
        "editor/frame: built-in pouring set, 7 plots, 10 samples",
        builtin,
        |_| {},
    );

    let mut dragged = PrimosApp::new(State::default()).unwrap();
    dragged.apply(Action::DrawSamples {
        count: 10,
        seed: Some(1),
    });
    dragged.apply(Action::SetPhase(0.6));
    let start = dragged.editor().handle_position().unwrap();
    let mut k = 0u32;
    bench_frames(
        c,
        "editor/handle drag + frame: built-in set, 10 samples",
        dragged,
        move |app: &mut PrimosApp| {
            // circles of 2 cm around where the gripper was
            k += 1;
            let a = f64::from(k) * 0.1;
            let target = start + nalgebra::Vector3::new(0.02 * a.cos(), 0.02 * a.sin(), 0.0);
            app.apply(Action::PlaceTaskVia {
                phase: 0.6,
                target: target.into(),
            });
        },
    );

    let mut mocap = app("mocap_walk", (18, 62, 600), 6, 50);
    mocap.apply(Action::TogglePlay);
    bench_frames(
        c,
        "editor/frame: mocap 62 DoF, 50 samples, 6 plots, Panda playing",
        mocap,
        |_| {},
    );

    // the paper's own takes on the built-in CMU person (issue 25)
    let mut person = app_on(
        "mocap_143",
        (42, 62, 600),
        6,
        50,
        PathBuf::from("builtin:cmu"),
    );
    person.apply(Action::TogglePlay);
    bench_frames(
        c,
        "editor/frame: mocap_143 42 takes × 62 DoF, 50 samples, 6 plots, CMU skeleton playing",
        person,
        |_| {},
    );

    let mocap = app("mocap_walk", (18, 62, 600), 6, 50);
    bench_frames(
        c,
        "editor/slider move + frame (no refit)",
        mocap,
        slider_mover(),
    );

    let mut reach = app("panda_reach_target", (200, 8, 40), 8, 10);
    reach.apply(Action::TogglePlay);
    bench_frames(
        c,
        "editor/frame: 200 demonstrations, 8 DoF, 8 plots, 10 samples, Panda",
        reach,
        |_| {},
    );

    let reach = app("panda_reach_target", (200, 8, 40), 8, 10);
    bench_frames(
        c,
        "editor/slider move + frame: 200 demonstrations, 8 plots",
        reach,
        slider_mover(),
    );

    // the reaches conditioned on their target (contexts.csv, issue 26): a context slider
    // moved to and fro, the movement conditioned again each frame (band, 10 samples, arm)
    let reach = app("panda_reach_target", (200, 8, 40), 8, 10);
    if let Some(mean) = reach.editor().context_model().map(|c| c.mean[0]) {
        let mut v = 0.05;
        bench_frames(
            c,
            "editor/context slider move + frame: 200 demonstrations, 8 plots, 10 samples",
            reach,
            move |app: &mut PrimosApp| {
                v = -v;
                app.apply(Action::SetContext {
                    column: 0,
                    value: mean + v,
                });
            },
        );
    }

    // a reach completed from its beginning (issue 27): the fraction seen moved to and fro, the
    // prediction made again each frame (61 durations; band, 10 samples, the arm)
    let mut reach = app("panda_reach_target", (200, 8, 40), 8, 10);
    reach.apply(Action::Predict {
        demo: 3,
        fraction: 0.5,
    });
    let mut f = 0.5;
    bench_frames(
        c,
        "editor/prediction slider move + frame: 200 demonstrations, 8 plots, 10 samples",
        reach,
        move |app: &mut PrimosApp| {
            f = if f == 0.5 { 0.55 } else { 0.5 };
            app.apply(Action::Predict {
                demo: 3,
                fraction: f,
            });
        },
    );
}

/// Frames of the Demonstrations tab, each computing one held-out error; when all are known the
/// inspection starts again (a refit, not timed).
fn inspector_frames(c: &mut Criterion) {
    let mut app = app("mocap_walk", (18, 62, 600), 6, 50);
    app.apply(Action::ShowTab(primos::app::Tab::Demonstrations));
    let ctx = egui::Context::default();
    let mut t = 0.0;
    c.bench_function(
        "editor/frame: Demonstrations tab, mocap, one held-out error per frame",
        |b| {
            b.iter_custom(|iters| {
                let mut spent = std::time::Duration::ZERO;
                for _ in 0..iters {
                    if !app.editor().inspection_pending() {
                        let settings = app.editor().settings().clone();
                        app.editor_mut().refit(settings).expect("refits");
                    }
                    t += 1.0 / 60.0;
                    let start = std::time::Instant::now();
                    black_box(frame(&ctx, &mut app, t));
                    spent += start.elapsed();
                }
                spent
            })
        },
    );
}

/// One undo and one redo of a slider move, the mocap walks loaded (no frame drawn).
fn undo_redo(c: &mut Criterion) {
    let mut app = app("mocap_walk", (18, 62, 600), 6, 50);
    app.apply(Action::SetSlider {
        component: 0,
        value: 1.0,
    });
    c.bench_function(
        "editor/undo + redo of a slider move, mocap, 50 samples",
        |b| {
            b.iter(|| {
                app.apply(Action::Undo);
                app.apply(Action::Redo);
                black_box(app.editor().current()[(0, 0)])
            })
        },
    );
}

/// The editor's own work in a frame, as the page times it (`primos::app::timed_frame`).
fn ui_time(ctx: &egui::Context, app: &mut PrimosApp, t: f64) -> std::time::Duration {
    let epoch = std::time::Instant::now();
    let now_ms = || epoch.elapsed().as_secs_f64() * 1e3;
    std::time::Duration::from_secs_f64(timed_frame(ctx, app, PAGE, t, &now_ms).ui_ms / 1e3)
}

/// The native twins of the frames the browser test times in the page (`?selftest`,
/// `window.primosFrames()` while it plays, `window.primosUiBench(n)` headless in the page, the
/// same frames as here): the built-in set playing, and `mocap_walk`'s files dropped on the
/// editor (no robot given: the editor's own pick), 50 samples (seed 1), playing. The browser
/// test reads their medians (`target/criterion/wasm twin/…/new/estimates.json`) for the ratio
/// of the page's time to the native one. Run: `cargo bench --bench editor -- "wasm twin"`.
fn wasm_twin(c: &mut Criterion) {
    let mut builtin = PrimosApp::new(State::default()).unwrap();
    builtin.apply(Action::TogglePlay);
    let mut apps = vec![("built-in set playing", builtin)];
    let walk = shared().join("datasets/mocap_walk");
    match primos::io::files::expand_paths(std::slice::from_ref(&walk)) {
        Ok(paths) => {
            let dropped = paths
                .iter()
                .map(|p| {
                    let name = p.file_name().unwrap().to_string_lossy();
                    Picked::from_bytes(name, std::fs::read(p).unwrap())
                })
                .collect();
            let mut mocap = PrimosApp::new(State::default()).unwrap();
            mocap.apply(Action::OpenFiles(dropped));
            mocap.apply(Action::DrawSamples {
                count: 50,
                seed: Some(1),
            });
            mocap.apply(Action::TogglePlay);
            apps.push(("mocap_walk 50 samples playing", mocap));
        }
        Err(e) => eprintln!("wasm twin: no mocap_walk ({e}), as the browser test skips it"),
    }
    let mut group = c.benchmark_group("wasm twin");
    for (name, mut app) in apps {
        let ctx = egui::Context::default();
        let mut t = 0.0;
        for _ in 0..5 {
            t += 1.0 / 60.0;
            ui_time(&ctx, &mut app, t);
        }
        group.bench_function(name, |b| {
            b.iter_custom(|iters| {
                (0..iters)
                    .map(|_| {
                        t += 1.0 / 60.0;
                        ui_time(&ctx, &mut app, t)
                    })
                    .sum()
            })
        });
    }
    group.finish();
}

criterion_group!(
    benches,
    editor_frames,
    undo_redo,
    inspector_frames,
    wasm_twin
);
criterion_main!(benches);
