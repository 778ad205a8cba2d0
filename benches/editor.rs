//! One frame of the editor, CPU only (UI + plots + FK + tessellation; the GPU work of the 3D view
//! runs elsewhere): the mocap walks (62 DoF, or a synthetic set of the same shape without
//! `../shared`), 50 samples, 6 joint plots, the meshed Panda playing. Also a slider move with its
//! redraw. Run: `cargo bench --bench editor`.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use eframe::egui;
use primos::app::native::Launch;
use primos::app::{Action, PrimosApp, State};

const SIZE: egui::Vec2 = egui::vec2(1400.0, 860.0);

fn app() -> PrimosApp {
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared");
    let mocap = shared.join("datasets/mocap_walk");
    let robots = shared.join("robots");
    let urdf = robots.join("example-robot-data/robots/panda_description/urdf/panda.urdf");
    let mut app = PrimosApp::new(State::default()).unwrap();
    if !mocap.is_dir() {
        eprintln!("no ../shared/datasets/mocap_walk: a synthetic set of the same shape");
        let ds = primos::math::synthetic::wave_dataset(18, 62, 600).unwrap();
        let json = primos::io::demos_to_json(&ds).unwrap();
        app.apply(Action::OpenFiles(vec![
            primos::app::files::Picked::from_bytes("synthetic.json", json.into_bytes()),
        ]));
    }
    app.apply_launch(&Launch {
        files: if mocap.is_dir() { vec![mocap] } else { vec![] },
        urdf: urdf.is_file().then_some(urdf),
        package_paths: vec![robots],
        samples: Some(50),
        ..Default::default()
    });
    if let Some(m) = app.message() {
        eprintln!("editor message: {m}");
    }
    app.apply(Action::TogglePlay);
    eprintln!(
        "{} DoF, {} samples, {} joints plotted, robot {}",
        app.editor().dofs(),
        app.editor().samples().len(),
        app.state().plot.shown_joints.iter().filter(|s| **s).count(),
        app.editor().robot().name
    );
    app
}

fn frame(ctx: &egui::Context, app: &mut PrimosApp, t: f64) -> usize {
    let input = egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, SIZE)),
        time: Some(t),
        predicted_dt: 1.0 / 60.0,
        ..Default::default()
    };
    let mut out = ctx.run_ui(input, |ui| app.show(ui));
    out.textures_delta.clear(); // no GPU here to upload the font atlas to
    ctx.tessellate(out.shapes, out.pixels_per_point).len()
}

fn editor_frame(c: &mut Criterion) {
    let ctx = egui::Context::default();
    let mut app = app();
    let mut t = 0.0;
    for _ in 0..5 {
        t += 1.0 / 60.0;
        frame(&ctx, &mut app, t);
    }
    let mut group = c.benchmark_group("editor");
    group.bench_function(
        "frame: mocap 62 DoF, 50 samples, 6 plots, Panda playing",
        |b| {
            b.iter(|| {
                t += 1.0 / 60.0;
                black_box(frame(&ctx, &mut app, t))
            })
        },
    );
    app.apply(Action::TogglePlay);
    let mut v = 0.5;
    group.bench_function("slider move + frame (no refit)", |b| {
        b.iter(|| {
            v = -v;
            app.apply(Action::SetSlider {
                component: 0,
                value: v,
            });
            t += 1.0 / 60.0;
            black_box(frame(&ctx, &mut app, t))
        })
    });
    group.finish();
}

criterion_group!(benches, editor_frame);
criterion_main!(benches);
