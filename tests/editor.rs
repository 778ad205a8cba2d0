//! The editor driven headless with egui_kittest, by labels: the built-in set, sliders, via-points,
//! export, bad files and refits.

use eframe::egui;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use primos::app::{Persisted, PrimosApp};
use primos::io::{Source, parse_trajectories};
use primos::math::conditioning::ViaPoint;

fn harness() -> Harness<'static, PrimosApp> {
    let app = PrimosApp::new(Persisted::default()).unwrap();
    let mut h = Harness::builder()
        .with_size([1400.0, 900.0])
        .build_ui_state(|ui, app: &mut PrimosApp| app.show(ui), app);
    h.run();
    h
}

#[test]
fn builtin_set_loads_and_fits() {
    let h = harness();
    let app = h.state();
    assert_eq!(app.editor.dataset.len(), 16);
    assert_eq!(app.editor.dofs(), 7);
    assert_eq!(app.editor.model.component_count(), 5);
    assert!(app.editor.explained.iter().sum::<f64>() > 0.9);
    h.get_by_label("Fit");
    h.get_by_label("Reset to mean");
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "α1");
}

#[test]
fn moving_a_slider_changes_the_trajectory_and_the_arm() {
    let mut h = harness();
    h.state_mut().editor.phase = 0.5;
    let before = h.state().editor.current.clone();
    let pose_before = h.state().editor.robot_pose();
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "α1")
        .set_value_accesskit(2.0);
    h.run();
    let app = h.state();
    assert!(
        (app.editor.sliders[0] - 2.0).abs() < 1e-9,
        "{:?}",
        app.editor.sliders
    );
    assert!((&app.editor.current - &before).abs().max() > 1e-3);
    let pose = app.editor.robot_pose();
    assert!(
        pose.iter()
            .zip(&pose_before)
            .any(|(a, b)| (a - b).abs() > 1e-4)
    );
    // reset brings back the mean
    h.get_by_label("Reset to mean").click();
    h.run();
    assert!((&h.state().editor.current - &before).abs().max() < 1e-12);
}

#[test]
fn via_points_pull_the_trajectory_and_follow_a_drag() {
    let mut h = harness();
    let (dof, target) = (6usize, 2.0);
    let via = ViaPoint::new(0.5, vec![(dof, target)], 1e-8).unwrap();
    h.state_mut().editor.add_via(via).unwrap();
    h.run();
    let row = |app: &PrimosApp, phase: f64| app.editor.frame_at(phase)[dof];
    assert!(
        (row(h.state(), 0.5) - target).abs() < 1e-3,
        "{}",
        row(h.state(), 0.5)
    );
    h.state_mut().editor.move_via(0, 0.45, 1.5).unwrap();
    h.run();
    assert!((row(h.state(), 0.45) - 1.5).abs() < 1e-3);
    // the via-point list shows it, with a delete button
    h.get_by_label("delete").click();
    h.run();
    assert!(h.state().editor.vias.is_empty());
}

#[test]
fn export_reads_back_with_the_same_numbers() {
    let mut h = harness();
    h.state_mut().editor.set_slider(1, -1.0).unwrap();
    h.state_mut().editor.draw_samples(3, 5).unwrap();
    let app = h.state();
    let text = app
        .editor
        .export_trajectories(primos::app::state::STEPS, app.editor.duration)
        .unwrap();
    let back = parse_trajectories("export.json", text.as_bytes()).unwrap();
    let names: Vec<&str> = back.trajectories.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(
        names,
        ["mean", "current", "sample_0", "sample_1", "sample_2"]
    );
    let current = &back.trajectories[1];
    assert_eq!(current.q, app.editor.current);
    assert_eq!(current.alpha.as_ref().unwrap(), &app.editor.alpha());
    assert_eq!(back.t, app.editor.times());
}

#[test]
fn a_malformed_file_shows_an_error_and_keeps_the_session() {
    let mut h = harness();
    let before = h.state().editor.dataset.clone();
    let bad = Source {
        file: "broken.csv".into(),
        bytes: b"t,a\n0,1\n1,x\n".to_vec(),
    };
    h.state_mut().load_sources(&[bad]);
    h.run();
    let msg = h.state().message.clone().unwrap();
    assert!(msg.contains("broken.csv: line 3, column 2"), "{msg}");
    assert_eq!(h.state().editor.dataset, before);
    h.get_by_label(&msg);
    // a good file replaces the data
    let good = Source {
        file: "good.csv".into(),
        bytes: b"t,x,y\n0,0,1\n0.5,1,2\n1,0,3\n".to_vec(),
    };
    h.state_mut().load_sources(&[
        good.clone(),
        Source {
            file: "good2.csv".into(),
            ..good
        },
    ]);
    h.run();
    assert_eq!(h.state().editor.dataset.len(), 2);
    assert!(h.state().message.is_none());
}

#[test]
fn changing_components_keeps_the_remaining_alphas() {
    let mut h = harness();
    h.state_mut().editor.set_slider(0, 1.5).unwrap();
    h.state_mut().editor.set_slider(1, -0.5).unwrap();
    h.state_mut().editor.set_slider(4, 2.0).unwrap();
    let mut s = h.state().prefs.settings.clone();
    s.components = 3;
    h.state_mut().apply_settings(s);
    h.run();
    let app = h.state();
    assert_eq!(app.editor.sliders, vec![1.5, -0.5, 0.0]);
    assert_eq!(app.editor.model.component_count(), 3);
}

#[test]
fn keyboard_toggles_playback() {
    let mut h = harness();
    assert!(!h.state().playing);
    h.key_press(eframe::egui::Key::Space);
    h.run_steps(3);
    assert!(h.state().playing);
    assert!(h.state().editor.phase > 0.0);
}

#[test]
fn loading_a_robot_replaces_the_arm_and_bad_ones_keep_it() {
    let mut h = harness();
    let urdf = r#"<robot name="two_link"><link name="a"><visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual></link>
        <link name="b"/><joint name="panda_joint1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    h.state_mut().load_robot(
        "two_link.urdf",
        urdf,
        primos::robot::MemoryMeshes::default(),
    );
    h.run();
    assert_eq!(h.state().editor.robot.name, "two_link");
    // panda_joint1 of the data drives the new robot's joint of that name
    assert_eq!(h.state().editor.mapping[0], Some(0));
    h.state_mut().load_robot(
        "bad.urdf",
        "<robot name='x'><link name='a'/><link name='b'/></robot>",
        primos::robot::MemoryMeshes::default(),
    );
    h.run();
    assert_eq!(h.state().editor.robot.name, "two_link");
    assert!(
        h.state()
            .message
            .as_deref()
            .unwrap_or_default()
            .contains("bad.urdf")
    );
}
