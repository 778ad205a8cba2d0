//! The editor with a robot, driven headless with egui_kittest: dragging the end-effector handle
//! in the 3D view places a task-space via-point, the via list types its coordinates, and the
//! robot's limits are reported, shaded and marked.

use crate::common;

use crate::common::editor::{harness, pointer};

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
        primos::app::jobs::recording::RecordingJob::start(app.editor(), off, camera, 4.0 / 3.0)
            .unwrap();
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

/// Where the central panel's tabs are: what a growing message bar would push down.
fn tabs_top(h: &egui_kittest::Harness<'_, PrimosApp>) -> f32 {
    h.get_by_label("Analysis").rect().top()
}

#[test]
fn missing_meshes_say_so_in_one_line_with_the_details_one_click_away() {
    let mut h = harness();
    let before = tabs_top(&h);
    let visuals: String = (0..12)
        .map(|i| {
            format!(
                "<visual><geometry><mesh filename=\"package://arm/meshes/part_{i}.dae\"/></geometry></visual>"
            )
        })
        .collect();
    let urdf = format!("<robot name=\"many\"><link name=\"base\">{visuals}</link></robot>");
    h.state_mut().apply(Action::OpenFiles(vec![
        primos::app::action::Picked::from_bytes("many.urdf", urdf.into_bytes()),
    ]));
    h.run();
    let message = h.state().message().unwrap().to_string();
    let first = message.lines().next().unwrap();
    assert!(
        first.starts_with("12 of 12 meshes could not be loaded — the robot is drawn without them")
            && first.contains("Package paths"),
        "{first}"
    );
    assert_eq!(
        message.lines().count(),
        13,
        "a line per mesh behind the first"
    );
    // one line on screen: the layout below moves by one bar, the details are not shown
    h.get_by_label_contains("12 of 12 meshes");
    let shifted = tabs_top(&h) - before;
    assert!(
        shifted > 0.0 && shifted < 40.0,
        "the bar takes one line: {shifted}"
    );
    assert!(h.query_by_label_contains("part_7.dae").is_none());
    // details: every mesh and where it was looked for, in a box of bounded height
    h.get_by_label("details").click();
    h.run();
    h.get_by_label_contains("part_7.dae");
    let open = tabs_top(&h) - before;
    assert!(open > shifted && open < 40.0 + 160.0 + 20.0, "{open}");
    h.get_by_label("hide details").click();
    h.run();
    assert!(h.query_by_label_contains("part_7.dae").is_none());
    h.get_by_label("dismiss").click();
    h.run();
    assert_eq!(h.state().message(), None);
    assert_eq!(tabs_top(&h), before, "the layout is back as it was");
    assert_eq!(
        h.state().editor().robot().name,
        "many",
        "drawn without its meshes"
    );
}

#[test]
fn many_bad_files_dropped_at_once_are_one_line_and_a_list() {
    let mut h = harness();
    let before = tabs_top(&h);
    let name = h.state().editor().dataset_name().to_string();
    let mut files: Vec<_> = (0..6)
        .map(|i| {
            primos::app::action::Picked::from_bytes(
                format!("walk_{i}.csv"),
                format!("t,a\n0,1\n0.5,x{i}\n").into_bytes(),
            )
        })
        .collect();
    files.push(primos::app::action::Picked::from_bytes(
        "good.csv",
        b"t,a\n0,1\n0.5,2\n1,1\n".to_vec(),
    ));
    h.state_mut().apply(Action::OpenFiles(files));
    h.run();
    let message = h.state().message().unwrap().to_string();
    let mut lines = message.lines();
    assert_eq!(
        lines.next().unwrap(),
        "6 of 7 files could not be read — nothing was loaded, the session stays"
    );
    let each: Vec<&str> = lines.collect();
    assert_eq!(each.len(), 6);
    for (i, line) in each.iter().enumerate() {
        assert!(
            line.contains(&format!("walk_{i}.csv")) && line.contains("line 3"),
            "{line}"
        );
    }
    assert_eq!(h.state().editor().dataset_name(), name, "the session stays");
    assert!(tabs_top(&h) - before < 40.0);
    h.get_by_label("details").click();
    h.run();
    h.get_by_label_contains("walk_5.csv");
}

#[test]
fn the_editor_keeps_the_package_folders_that_worked() {
    let tmp = tempfile::tempdir().unwrap();
    let arm = tmp.path().join("lab/arm");
    std::fs::create_dir_all(arm.join("urdf")).unwrap();
    std::fs::create_dir_all(arm.join("meshes")).unwrap();
    std::fs::write(
        arm.join("meshes/a.stl"),
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n",
    )
    .unwrap();
    std::fs::write(
        arm.join("urdf/arm.urdf"),
        r#"<robot name="arm"><link name="base"><visual><geometry><mesh filename="package://arm/meshes/a.stl"/></geometry></visual></link></robot>"#,
    )
    .unwrap();
    let mut h = harness();
    h.state_mut().state_mut().robot.package_paths = "/somewhere/else".into();
    h.state_mut()
        .apply(Action::OpenPaths(vec![arm.join("urdf/arm.urdf")]));
    assert_eq!(h.state().message(), None, "found without a flag");
    assert_eq!(
        h.state().state().robot.package_paths(),
        vec![
            std::path::PathBuf::from("/somewhere/else"),
            tmp.path().join("lab")
        ]
    );
    // opened again, nothing is added twice
    h.state_mut()
        .apply(Action::OpenPaths(vec![arm.join("urdf/arm.urdf")]));
    assert_eq!(h.state().state().robot.package_paths().len(), 2);
}

/// Every link origin of the figures on show over the whole movement (21 phases), projected
/// through the 3D view as last drawn: how many are outside the view, and the first few in words.
fn links_outside_the_view(app: &PrimosApp) -> (usize, Vec<String>) {
    let view = *app.state().arm.view().expect("the 3D view is drawn");
    let e = app.editor();
    let robot = e.robot();
    let mut outside = Vec::new();
    for k in 0..=20 {
        let phase = k as f64 / 20.0;
        for (i, pose) in e.figures_at(phase).iter().enumerate() {
            let p = pose.translation.vector;
            let inside = view.screen(p).is_some_and(|(s, _)| view.rect.contains(s));
            if !inside {
                let link = &robot.links[i % robot.links.len()].name;
                outside.push(format!("{link} at phase {phase}: {:?}", p.as_slice()));
            }
        }
    }
    let count = outside.len();
    outside.truncate(5);
    (count, outside)
}

/// No link outside the view.
const ALL_IN: (usize, Vec<String>) = (0, Vec::new());

#[test]
fn the_view_frames_every_link_over_the_movement_at_start_and_on_reset() {
    // the built-in Panda's pourings: the arm's whole reach
    let mut h = harness();
    h.run_steps(3);
    assert_eq!(links_outside_the_view(h.state()), ALL_IN);
    // the paper's MoCap walks, shipped with the repository, on the built-in person: head and
    // feet over the whole walk (the figure is scaled onto the ground after it is built)
    let walks = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/walk");
    h.state_mut().apply(Action::OpenPaths(vec![walks]));
    h.run_steps(3);
    let e = h.state().editor();
    assert_eq!(e.robot().name, "CMU skeleton (built in)");
    assert!(e.root_scale() != 1.0, "the walk is scaled onto the ground");
    assert_eq!(links_outside_the_view(h.state()), ALL_IN);
    // the user's own view loses the figure; *reset view* frames it again
    h.state_mut()
        .state_mut()
        .arm
        .camera
        .as_mut()
        .unwrap()
        .zoom(0.05);
    h.run_steps(2);
    assert!(links_outside_the_view(h.state()).0 > 0);
    h.state_mut().apply(Action::FrameCamera);
    h.run_steps(3);
    assert_eq!(links_outside_the_view(h.state()), ALL_IN);
}
