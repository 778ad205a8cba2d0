//! The editor with a robot, driven headless with egui_kittest: dragging the end-effector handle
//! in the 3D view places a task-space via-point, the via list types its coordinates, and the
//! robot's limits are reported, shaded and marked.

mod common;

use common::editor::{harness, pointer};

use eframe::egui;
use egui_kittest::kittest::Queryable;
use nalgebra::Vector3;
use primos::app::{Action, PrimosApp};
use primos::robot::mapping::pose_from_frame;

/// The end effector of the conditioned mean at `phase`: the model's mean α through FK.
fn conditioned_end_effector(app: &PrimosApp, phase: f64) -> Vector3<f64> {
    let e = app.editor();
    let m = e.model();
    let q = m
        .synthesizer(&[phase])
        .trajectory(&m.weights(&e.distribution().mean).unwrap())
        .unwrap();
    let frame: Vec<f64> = q.row(0).iter().copied().collect();
    let pose = pose_from_frame(e.robot(), e.mapping(), &frame);
    e.robot().forward(&pose)[e.robot().end_effector()]
        .translation
        .vector
}

#[test]
fn dragging_the_end_effector_handle_places_a_task_space_via() {
    let mut h = harness();
    h.state_mut().apply(Action::SetPhase(0.6));
    h.run();
    let app = h.state();
    let view = *app.state().arm.view().expect("the 3D view is drawn");
    let handle = app.editor().handle_position().unwrap();
    let (start, depth) = view.screen(handle).unwrap();
    assert!(view.rect.contains(start), "the handle is in the view");
    let camera_before = app.state().arm.camera;
    // drag it 40 px right and 25 px up, in small moves
    let end = start + egui::vec2(40.0, -25.0);
    pointer(&h, start, None);
    h.run();
    pointer(&h, start, Some(true));
    h.run();
    for k in 1..=10 {
        pointer(&h, start + (end - start) * (k as f32 / 10.0), None);
        h.run();
    }
    assert!(h.state().state().arm.dragging_handle());
    pointer(&h, end, Some(false));
    h.run();
    let app = h.state();
    assert_eq!(app.message(), None);
    assert_eq!(
        app.state().arm.camera,
        camera_before,
        "a handle drag does not turn the view"
    );
    assert_eq!(
        app.editor().task_vias().len(),
        1,
        "one via: the drag moved it"
    );
    let via = &app.editor().task_vias()[0];
    assert!((via.phase - 0.6).abs() < 1e-9);
    // the dragged point: the screen offset on the plane facing the camera through the handle
    let dragged = view.world(end, depth).unwrap();
    assert!(
        (via.target - dragged).norm() < 1e-6,
        "{} vs {dragged}",
        via.target
    );
    let got = conditioned_end_effector(app, 0.6);
    let moved = (dragged - handle).norm();
    assert!(moved > 0.02, "the drag covers {moved} m");
    assert!(
        (got - dragged).norm() < 0.25 * moved,
        "the conditioned end effector {got} comes toward {dragged} (from {handle})"
    );
    // the via list shows it with its coordinates and how close the mean came
    h.get_by_label_contains("at z = 0.60");
    assert!(
        h.query_all_by_label("link").count() >= 1,
        "the via's link picker"
    );
    assert_eq!(app.editor().robot().links[via.link].name, "panda_hand_tcp");
    h.get_by_label_contains("reached within");
    // a press elsewhere turns the view and places nothing
    let elsewhere = view.rect.center() + egui::vec2(0.0, view.rect.height() * 0.4);
    pointer(&h, elsewhere, None);
    h.run();
    pointer(&h, elsewhere, Some(true));
    h.run();
    pointer(&h, elsewhere + egui::vec2(30.0, 0.0), None);
    h.run();
    pointer(&h, elsewhere + egui::vec2(30.0, 0.0), Some(false));
    h.run();
    assert_eq!(h.state().editor().task_vias().len(), 1);
    assert_ne!(h.state().state().arm.camera, camera_before);
    // delete
    h.state_mut().apply(Action::RemoveTaskVia(0));
    h.run();
    assert!(h.state().editor().task_vias().is_empty());
}

#[test]
fn samples_outside_a_limit_are_reported_shaded_and_marked() {
    let mut h = harness();
    // the pouring movement in 5 s: some samples tilt the wrist faster than the Panda may
    h.state_mut().apply(Action::SetDuration(5.0));
    h.state_mut().apply(Action::DrawSamples {
        count: 20,
        seed: Some(3),
    });
    h.run();
    let outside = h
        .state()
        .editor()
        .sample_limits()
        .iter()
        .filter(|r| !r.within())
        .count();
    assert!(outside > 0 && outside < 20, "{outside}");
    h.get_by_label_contains(&format!("{outside} of 20 samples leave a joint limit"));
    h.get_by_label_contains("× the limit of panda_joint");
    // joints whose range is in view are shaded beyond it
    let shaded = h.state().state().plots.shaded().to_vec();
    assert!(!shaded.is_empty(), "some plot shows a joint's range");
    // within limits: every sample inside, and the summary says so
    h.get_by_label("within limits").click();
    h.run();
    let app = h.state();
    assert!(app.editor().samples_within_limits());
    assert_eq!(app.editor().samples().len(), 20);
    assert!(app.editor().sample_limits().iter().all(|r| r.within()));
    h.get_by_label_contains("20 samples within the limits");
}

#[test]
fn a_recording_renders_a_frame_per_ui_frame_and_encodes_the_movement() {
    if common::offscreen().is_none() {
        return;
    }
    let mut h = harness();
    // 0.5 s at 30 fps: 16 frames
    h.state_mut().apply(Action::SetDuration(0.5));
    h.state_mut().apply(Action::RecordGif);
    assert_eq!(h.state().message(), None);
    assert_eq!(h.state().recording_progress(), Some((0, 16)));
    for k in 1..=3 {
        h.step();
        assert_eq!(h.state().recording_progress(), Some((k, 16)));
    }
    h.step();
    h.get_by_label_contains("recording");
    h.get_by_label("cancel").click();
    h.step();
    h.step();
    assert_eq!(h.state().recording_progress(), None, "cancelled");

    // the job itself, to the end: a GIF of the movement through the view's camera
    let app = h.state();
    let (camera, _) = app.state().arm.camera_and_aspect();
    let off = primos::render::offscreen::Offscreen::new().unwrap();
    let mut job =
        primos::app::recording::RecordingJob::start(app.editor(), off, camera, 4.0 / 3.0).unwrap();
    while !job.step().unwrap() {}
    assert_eq!(job.size(), (640, 480));
    let gif = job.finish().unwrap();
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = options.read_info(gif.as_slice()).unwrap();
    assert_eq!((dec.width(), dec.height()), (640, 480));
    let mut frames = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        frames.push(f.buffer.to_vec());
    }
    assert_eq!(frames.len(), 16);
    assert_ne!(frames[0], frames[8], "the arm moves");
}
