//! Snapshot images rendered with wgpu on whatever adapter exists (CI installs Mesa's lavapipe),
//! compared with the PNGs kept in `tests/snapshots/` with a tolerance: a broken layout or an
//! empty 3D view fails. `UPDATE_SNAPSHOTS=1 cargo test --test it snapshots::` writes new ones.
//! Without an adapter the tests say so and skip.

use std::path::PathBuf;

use crate::common::offscreen as adapter;

use egui_kittest::{Harness, SnapshotOptions};
use primos::app::{Action, PrimosApp, State};
use primos::render::OrbitCamera;
use primos::render::geometry::robot_bounds;
use primos::render::offscreen::{BACKGROUND, Image};

fn editor() -> PrimosApp {
    let mut app = PrimosApp::new(State::default()).unwrap();
    app.apply(Action::SetSlider {
        component: 0,
        value: 1.5,
    });
    app.apply(Action::DrawSamples {
        count: 8,
        seed: Some(4),
    });
    app.apply(Action::SetPhase(0.5));
    assert!(app.message().is_none(), "{:?}", app.message());
    app
}

/// The whole window (the 3D view is drawn by eframe's render pass, which the test renderer does
/// not have, so it is the arm snapshot below that covers it).
#[test]
fn editor_layout_matches_its_snapshot() {
    if adapter().is_none() {
        return;
    }
    let mut h = Harness::builder()
        .with_size([1400.0, 860.0])
        .wgpu()
        .build_ui_state(|ui, app: &mut PrimosApp| app.show(ui), editor());
    h.run();
    // text rasterizes a little differently across adapters: per-pixel tolerance, and a few
    // hundred pixels may differ before a layout change counts
    h.snapshot_options(
        "editor",
        &SnapshotOptions::new()
            .threshold(2.0)
            .max_failed_pixels(2000),
    );
}

/// The Demonstrations tab once every held-out error is known, one demonstration selected.
#[test]
fn demonstrations_tab_matches_its_snapshot() {
    if adapter().is_none() {
        return;
    }
    let mut app = editor();
    app.apply(Action::ShowTab(primos::app::Tab::Demonstrations));
    app.apply(Action::SelectDemo(Some(7)));
    let mut h = Harness::builder()
        .with_size([1400.0, 860.0])
        .wgpu()
        .build_ui_state(|ui, app: &mut PrimosApp| app.show(ui), app);
    h.run_steps(20);
    assert!(h.state().editor().inspection().unwrap().is_done());
    h.run();
    h.snapshot_options(
        "demonstrations",
        &SnapshotOptions::new()
            .threshold(2.0)
            .max_failed_pixels(2000),
    );
}

/// A demonstration completed from its first 40 % (SPEC §13): the frames seen bold, the rest
/// faint, the prediction's band over the duration found, the Prediction panel with its
/// log-likelihood plot.
#[test]
fn prediction_view_matches_its_snapshot() {
    if adapter().is_none() {
        return;
    }
    let mut app = editor();
    app.apply(Action::Predict {
        demo: 7,
        fraction: 0.4,
    });
    let mut h = Harness::builder()
        .with_size([1400.0, 860.0])
        .wgpu()
        .build_ui_state(|ui, app: &mut PrimosApp| app.show(ui), app);
    h.run();
    assert!(h.state().editor().prediction().is_some());
    h.snapshot_options(
        "prediction",
        &SnapshotOptions::new()
            .threshold(2.0)
            .max_failed_pixels(2000),
    );
}

fn snapshot_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots")
}

fn decode(bytes: &[u8]) -> Image {
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .unwrap();
    let mut rgba = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut rgba).unwrap();
    rgba.truncate(info.buffer_size());
    Image {
        width: info.width,
        height: info.height,
        rgba,
    }
}

/// The editor's 3D view: the arm at the playback phase with the end-effector paths of the
/// current trajectory and the samples, as the editor hands them to the renderer.
#[test]
fn arm_view_matches_its_snapshot() {
    let Some(mut off) = adapter() else { return };
    let app = editor();
    let robot = app.editor().robot();
    let poses = robot.forward(&app.editor().robot_pose());
    let (lo, hi) = robot_bounds(robot, &poses);
    let mut camera = OrbitCamera::framing(lo, hi);
    camera.frame_for_aspect(lo, hi, 4.0 / 3.0);
    // the paths exactly as the editor's view hands them to the renderer
    let paths = primos::app::view3d::scene::scene_paths(app.editor());
    off.set_robot(robot);
    let img = off.render(400, 300, &camera, &poses, &paths).unwrap();

    let bg = BACKGROUND.map(|c| (c * 255.0).round() as i32);
    let covered = img
        .rgba
        .chunks(4)
        .filter(|p| (0..3).any(|k| (p[k] as i32 - bg[k]).abs() > 40))
        .count();
    assert!(
        covered > 400 * 300 / 20,
        "the view is nearly empty: {covered} pixels"
    );

    compare("arm.png", &img);
}

/// A snapshot kept in `tests/snapshots/NAME`, written when missing or asked for.
fn compare(name: &str, img: &Image) {
    let file = snapshot_dir().join(name);
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() || !file.exists() {
        std::fs::create_dir_all(snapshot_dir()).unwrap();
        std::fs::write(&file, img.to_png().unwrap()).unwrap();
        eprintln!("wrote {}", file.display());
        return;
    }
    let want = decode(&std::fs::read(&file).unwrap());
    assert_eq!((want.width, want.height), (img.width, img.height));
    let differing = want
        .rgba
        .chunks(4)
        .zip(img.rgba.chunks(4))
        .filter(|(a, b)| (0..3).any(|k| (a[k] as i32 - b[k] as i32).abs() > 48))
        .count();
    // anti-aliased edges may differ between adapters; a moved or missing arm does not pass
    let allowed = (img.width * img.height) as usize / 100;
    if differing > allowed {
        let new = file.with_extension("new.png");
        std::fs::write(&new, img.to_png().unwrap()).unwrap();
        panic!(
            "{differing} pixels differ from {} (allowed {allowed}); this run drew {}",
            file.display(),
            new.display()
        );
    }
}

/// A person (issue 25): CMU-channel data on the built-in skeleton, its first principal movement
/// shown as two ghosts beside the mean, framed as the view frames it.
#[test]
fn person_view_matches_its_snapshot() {
    let Some(mut off) = adapter() else { return };
    let mut app = PrimosApp::new(State::default()).unwrap();
    let json = primos::io::demos_to_json(&crate::common::cmu_dataset(1.0)).unwrap();
    app.apply(Action::OpenFiles(vec![
        primos::app::action::Picked::from_bytes("walks.json", json.into_bytes()),
    ]));
    app.apply(Action::ShowPrincipal(Some(0)));
    app.apply(Action::SetPhase(0.3));
    let robot = app.editor().robot();
    assert_eq!(robot.name, "CMU skeleton (built in)");
    let figures = app.editor().figure_poses();
    let camera = primos::render::recording::framing(robot, std::slice::from_ref(&figures));
    off.set_robot(robot);
    let img = off.render(400, 300, &camera, &figures, &[]).unwrap();
    // the mean in its side colours, the ghosts pale
    let (mut strong, mut pale) = (0, 0);
    for p in img.rgba.chunks(4) {
        let (r, b) = (p[0] as i32, p[2] as i32);
        if b > r + 60 && b > 120 {
            strong += 1;
        } else if b > r + 15 && r > 150 {
            pale += 1;
        }
    }
    assert!(
        strong > 100 && pale > 100,
        "mean {strong} px, ghosts {pale} px"
    );
    compare("person.png", &img);
}
