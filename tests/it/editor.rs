//! The editor driven headless with egui_kittest, by labels: the built-in set, sliders, via-points,
//! export, bad files and refits.

use crate::common::editor::{drag, harness, pointer};

use eframe::egui;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use primos::app::action::Picked;
use primos::app::{Action, ExportKind, PrimosApp};
use primos::io::{end_effector_to_json, parse_trajectories, trajectories_to_json};
use primos::math::conditioning::ViaPoint;

#[test]
fn builtin_set_loads_and_fits() {
    let h = harness();
    let app = h.state();
    assert_eq!(app.editor().dataset().unwrap().len(), 16);
    assert_eq!(app.editor().dofs(), 7);
    assert_eq!(app.editor().model().component_count(), 5);
    assert!(app.editor().explained().iter().sum::<f64>() > 0.9);
    h.get_by_label("Fit");
    h.get_by_label("Reset to mean");
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "α1");
}

#[test]
fn moving_a_slider_changes_the_trajectory_and_the_arm() {
    let mut h = harness();
    h.state_mut().apply(Action::SetPhase(0.5));
    let before = h.state().editor().current().clone();
    let pose_before = h.state().editor().robot_pose();
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "α1")
        .set_value_accesskit(2.0);
    h.run();
    let app = h.state();
    assert!(
        (app.editor().sliders()[0] - 2.0).abs() < 1e-9,
        "{:?}",
        app.editor().sliders()
    );
    assert!((app.editor().current() - &before).abs().max() > 1e-3);
    let pose = app.editor().robot_pose();
    assert!(
        pose.iter()
            .zip(&pose_before)
            .any(|(a, b)| (a - b).abs() > 1e-4)
    );
    // reset brings back the mean
    h.get_by_label("Reset to mean").click();
    h.run();
    assert!((h.state().editor().current() - &before).abs().max() < 1e-12);
}

#[test]
fn via_points_pull_the_trajectory_and_follow_a_drag() {
    let mut h = harness();
    let (dof, target) = (6usize, 2.0);
    let via = ViaPoint::new(0.5, vec![(dof, target)], 1e-8).unwrap();
    h.state_mut().editor_mut().add_via(via).unwrap();
    h.run();
    let row = |app: &PrimosApp, phase: f64| app.editor().frame_at(phase)[dof];
    assert!(
        (row(h.state(), 0.5) - target).abs() < 1e-3,
        "{}",
        row(h.state(), 0.5)
    );
    h.state_mut().editor_mut().move_via(0, 0.45, 1.5).unwrap();
    h.run();
    assert!((row(h.state(), 0.45) - 1.5).abs() < 1e-3);
    // the via-point list shows it, with a delete button
    h.get_by_label("delete").click();
    h.run();
    assert!(h.state().editor().vias().is_empty());
}

#[test]
fn export_reads_back_with_the_same_numbers() {
    let mut h = harness();
    // at the model's own duration the export's time stamps are the editor's grid (the
    // built-in example opens slower, at a duration its mean keeps within the limits)
    let recorded = h.state().editor().model().duration();
    h.state_mut().editor_mut().set_duration(recorded);
    h.state_mut().editor_mut().set_slider(1, -1.0).unwrap();
    h.state_mut().editor_mut().draw_samples(3, 5).unwrap();
    let app = h.state();
    let text = trajectories_to_json(
        &app.editor()
            .export_trajectories(primos::app::editor::STEPS, app.editor().duration())
            .unwrap(),
    )
    .unwrap();
    let back = parse_trajectories("export.json", text.as_bytes()).unwrap();
    let names: Vec<&str> = back.trajectories.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(
        names,
        ["mean", "current", "sample_0", "sample_1", "sample_2"]
    );
    let current = &back.trajectories[1];
    assert_eq!(&current.q, app.editor().current());
    assert_eq!(current.alpha.as_ref().unwrap(), &app.editor().alpha());
    assert_eq!(back.t, app.editor().times());
}

#[test]
fn a_malformed_file_shows_an_error_and_keeps_the_session() {
    let mut h = harness();
    let before = h.state().editor().dataset().cloned();
    let bad = Picked::from_bytes("broken.csv", b"t,a\n0,1\n1,x\n".to_vec());
    h.state_mut().apply(Action::OpenFiles(vec![bad]));
    h.run();
    let msg = h.state().message().unwrap().to_string();
    assert!(msg.contains("broken.csv: line 3, column 2"), "{msg}");
    assert_eq!(h.state().editor().dataset(), before.as_ref());
    h.get_by_label(&msg);
    // a good file replaces the data
    let good = b"t,x,y\n0,0,1\n0.5,1,2\n1,0,3\n".to_vec();
    h.state_mut().apply(Action::OpenFiles(vec![
        Picked::from_bytes("good.csv", good.clone()),
        Picked::from_bytes("good2.csv", good),
    ]));
    h.run();
    assert_eq!(h.state().editor().dataset().unwrap().len(), 2);
    assert!(h.state().message().is_none());
}

#[test]
fn changing_components_keeps_the_remaining_alphas() {
    let mut h = harness();
    h.state_mut().editor_mut().set_slider(0, 1.5).unwrap();
    h.state_mut().editor_mut().set_slider(1, -0.5).unwrap();
    h.state_mut().editor_mut().set_slider(4, 2.0).unwrap();
    let mut s = h.state().editor().settings().clone();
    s.components = 3;
    h.state_mut().apply(Action::ApplySettings(s));
    h.run();
    let app = h.state();
    assert_eq!(app.editor().sliders(), vec![1.5, -0.5, 0.0]);
    assert_eq!(app.editor().model().component_count(), 3);
}

#[test]
fn keyboard_toggles_playback() {
    let mut h = harness();
    assert!(!h.state().playing());
    h.key_press(eframe::egui::Key::Space);
    h.run_steps(3);
    assert!(h.state().playing());
    assert!(h.state().editor().phase() > 0.0);
}

#[test]
fn loading_a_robot_replaces_the_arm_and_bad_ones_keep_it() {
    let mut h = harness();
    let urdf = r#"<robot name="two_link"><link name="a"><visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual></link>
        <link name="b"/><joint name="panda_joint1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    h.state_mut()
        .apply(Action::OpenFiles(vec![Picked::from_bytes(
            "two_link.urdf",
            urdf.as_bytes().to_vec(),
        )]));
    h.run();
    assert_eq!(h.state().editor().robot().name, "two_link");
    // panda_joint1 of the data drives the new robot's joint of that name
    assert_eq!(h.state().editor().mapping()[0], Some(0));
    h.state_mut()
        .apply(Action::OpenFiles(vec![Picked::from_bytes(
            "bad.urdf",
            b"<robot name='x'><link name='a'/><link name='b'/></robot>".to_vec(),
        )]));
    h.run();
    assert_eq!(h.state().editor().robot().name, "two_link");
    assert!(h.state().message().unwrap_or_default().contains("bad.urdf"));
}

/// Screen position of (time, value) in the plot of DoF `dof` drawn in the last frame.
fn plot_pos(app: &PrimosApp, dof: usize, time: f64, value: f64) -> egui::Pos2 {
    let (_, tr) = app
        .state()
        .plots
        .frames()
        .iter()
        .find(|(d, _)| *d == dof)
        .expect("the joint's plot is drawn");
    tr.position_from_point(&egui_plot::PlotPoint::new(time, value))
}

#[test]
fn clicking_a_plot_adds_a_via_point_and_dragging_moves_it() {
    let mut h = harness();
    let dof = 3;
    let duration = h.state().editor().duration();
    let (time, value) = (0.4 * duration, h.state().editor().frame_at(0.4)[dof] + 0.15);
    let at = plot_pos(h.state(), dof, time, value);
    pointer(&h, at, None);
    h.run();
    pointer(&h, at, Some(true));
    h.run();
    pointer(&h, at, Some(false));
    h.run();
    let app = h.state();
    assert_eq!(
        app.editor().vias().len(),
        1,
        "{:?} {at:?} {:?}",
        app.message(),
        app.state()
            .plots
            .frames()
            .iter()
            .map(|(d, t)| (*d, *t.frame()))
            .collect::<Vec<_>>()
    );
    let via = &app.editor().vias()[0];
    assert_eq!(via.values[0].0, dof);
    assert!((via.phase - 0.4).abs() < 0.01, "{}", via.phase);
    // the conditioned trajectory passes through the clicked value
    let clicked = via.values[0].1;
    assert!((clicked - value).abs() < 0.02, "{clicked} vs {value}");
    assert!((app.editor().frame_at(via.phase)[dof] - clicked).abs() < 1e-3);

    // drag it to a later time and a lower value, in small moves
    let phase0 = via.phase;
    let start = plot_pos(app, dof, phase0 * duration, clicked);
    let end = plot_pos(app, dof, 0.6 * duration, clicked - 0.2);
    drag(&mut h, start, end);
    let app = h.state();
    assert_eq!(
        app.editor().vias().len(),
        1,
        "a drag moves, it does not add"
    );
    let via = &app.editor().vias()[0];
    assert!((via.phase - 0.6).abs() < 0.02, "{}", via.phase);
    assert!((via.values[0].1 - (clicked - 0.2)).abs() < 0.03);
    assert!((app.editor().frame_at(via.phase)[dof] - via.values[0].1).abs() < 1e-3);
}

#[test]
fn sweep_animates_one_component_until_stopped() {
    let mut h = harness();
    h.get_all_by_label("sweep").nth(1).unwrap().click();
    h.step();
    assert_eq!(h.state().sweeping(), Some(1));
    let mut seen = Vec::new();
    for _ in 0..12 {
        h.step();
        seen.push(h.state().editor().sliders()[1]);
    }
    assert!(seen.windows(2).any(|w| w[0] != w[1]), "{seen:?}");
    assert!(seen.iter().all(|s| s.abs() <= 3.0));
    assert_eq!(
        h.state().editor().sliders()[0],
        0.0,
        "only the swept component moves"
    );
    h.get_all_by_label("sweep").nth(1).unwrap().click();
    h.step();
    h.step();
    let stopped = h.state().editor().sliders()[1];
    h.run_steps(3);
    assert_eq!(h.state().sweeping(), None);
    assert_eq!(h.state().editor().sliders()[1], stopped);
}

#[test]
fn analysis_runs_over_frames_without_blocking() {
    let mut h = harness();
    h.get_by_label("Analysis").click();
    h.run();
    h.get_by_label("Run analysis").click();
    h.step();
    h.step();
    let run = h.state().analysis().expect("started");
    let total = run.job.total_steps();
    assert_eq!(
        total,
        1 + 16 + 12,
        "fit, one per held-out demonstration, one per CPCA n"
    );
    assert!(
        run.job.done_steps() < total,
        "one step per frame, not all at once"
    );
    h.run_steps(total + 2);
    let run = h.state().analysis().unwrap();
    assert!(run.job.is_done() && run.error.is_none(), "{:?}", run.error);
    let r = run.job.report();
    assert_eq!(r.primos.len(), 30);
    assert!(r.primos.windows(2).all(|w| w[1].1 <= w[0].1 + 1e-12));
    for (p, l) in r.primos.iter().zip(&r.loo) {
        assert!(
            l.1 >= p.1 - 1e-12,
            "held-out error below the training error"
        );
    }
    assert!(!r.cpca_front().is_empty());
}

#[test]
fn joint_mapping_can_be_edited_and_says_what_is_unmapped() {
    let mut h = harness();
    h.get_by_label("Joint mapping (7 of 7 DoFs drive a joint)")
        .click();
    h.run();
    h.state_mut().apply(Action::SetPhase(0.5));
    h.state_mut().editor_mut().set_mapping(0, None).unwrap();
    h.run();
    h.get_by_label("Joint mapping (6 of 7 DoFs drive a joint)");
    let note = h.get_by_label_contains("joints no DoF drives stay at 0: ");
    assert!(format!("{note:?}").contains("panda_joint1"));
    let app = h.state();
    let j = app.editor().robot().joint("panda_joint1").unwrap();
    assert_eq!(app.editor().robot_pose()[j], 0.0);
    let path_unmapped = app.editor().ee_current().to_vec();
    h.get_by_label("Automatic mapping").click();
    h.run();
    let app = h.state();
    assert_eq!(app.editor().mapping()[0], Some(j));
    assert_ne!(
        app.editor().ee_current(),
        path_unmapped,
        "the cached path follows the mapping"
    );
}

#[test]
fn end_effector_export_is_forward_kinematics_of_the_exported_trajectories() {
    let mut h = harness();
    h.state_mut().editor_mut().set_slider(0, 1.0).unwrap();
    h.state_mut().editor_mut().draw_samples(2, 9).unwrap();
    let app = h.state();
    let (steps, duration) = (37, 2.5);
    let ee: serde_json::Value = serde_json::from_str(
        &end_effector_to_json(&app.editor().export_end_effector(steps, duration).unwrap()).unwrap(),
    )
    .unwrap();
    // the exported file read back, as a user would
    let text =
        trajectories_to_json(&app.editor().export_trajectories(steps, duration).unwrap()).unwrap();
    let traj = parse_trajectories("t.json", text.as_bytes()).unwrap();
    let link = ee["link"].as_str().unwrap();
    assert!(link.starts_with("panda_hand"), "{link}");
    assert_eq!(ee["t"].as_array().unwrap().len(), steps);
    let paths = ee["paths"].as_array().unwrap();
    assert_eq!(paths.len(), traj.trajectories.len());
    let robot = &app.editor().robot();
    let hand = robot.link(link).unwrap();
    for (p, t) in paths.iter().zip(&traj.trajectories) {
        assert_eq!(p["name"], t.name.as_str());
        for k in [0, steps / 2, steps - 1] {
            // independent: joint values by name, then forward kinematics
            let named: Vec<(String, f64)> = traj
                .dofs
                .iter()
                .cloned()
                .zip(t.q.row(k).iter().copied())
                .collect();
            let q = robot.joint_values(&named).unwrap();
            let want = robot.forward(&q)[hand].translation.vector;
            let got = &p["xyz"][k];
            for (c, w) in [want.x, want.y, want.z].iter().enumerate() {
                assert!((got[c].as_f64().unwrap() - w).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn a_saved_model_loads_alone_and_a_bad_one_keeps_the_session() {
    let mut h = harness();
    let model = primos::io::model_to_json(h.state().editor().model()).unwrap();
    let mean = h.state().editor().current().clone();
    h.state_mut()
        .apply(Action::OpenFiles(vec![Picked::from_bytes(
            "bad.json",
            b"{\"format\": \"primos.model\", \"version\": 1}".to_vec(),
        )]));
    h.run();
    assert!(h.state().message().unwrap().contains("bad.json"));
    assert!(h.state().editor().dataset().is_some());
    h.state_mut()
        .apply(Action::OpenFiles(vec![Picked::from_bytes(
            "saved.json",
            model.into_bytes(),
        )]));
    h.run();
    let app = h.state();
    assert!(app.message().is_none(), "{:?}", app.message());
    assert!(app.editor().dataset().is_none());
    assert_eq!(app.editor().sliders().len(), 5);
    assert!((app.editor().current() - &mean).abs().max() < 1e-9);
    h.get_by_label("model: saved.json");
    // sliders still work on a model alone
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "α1")
        .set_value_accesskit(1.0);
    h.run();
    assert!((h.state().editor().current() - &mean).abs().max() > 1e-3);
}

/// A file dropped on the native window: a path on disk.
#[derive(Debug)]
struct DroppedPath(std::path::PathBuf);

impl egui::DroppedFile for DroppedPath {
    fn path(&self) -> &std::path::Path {
        &self.0
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

#[test]
fn dropped_files_load_like_opened_ones() {
    let mut h = harness();
    let dir = tempfile::tempdir().unwrap();
    let csv = "t,panda_joint1,panda_joint2\n0,0,1\n0.5,0.3,1.2\n1,0.1,0.9\n";
    for name in ["a.csv", "b.csv"] {
        let path = dir.path().join(name);
        std::fs::write(&path, csv).unwrap();
        h.input_mut()
            .dropped_files
            .push(std::sync::Arc::new(DroppedPath(path)));
    }
    h.run();
    let app = h.state();
    assert!(app.message().is_none(), "{:?}", app.message());
    assert_eq!(app.editor().dataset().unwrap().len(), 2);
    assert_eq!(app.editor().dofs(), 2);
    // a folder dropped loads every demonstration in it
    std::fs::write(dir.path().join("c.csv"), csv).unwrap();
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(DroppedPath(dir.path().to_path_buf())));
    h.run();
    assert_eq!(h.state().editor().dataset().unwrap().len(), 3);
    // a dropped mesh alone says what to do, and the session stays
    let mesh = dir.path().join("link0.stl");
    std::fs::write(&mesh, [0u8; 10]).unwrap();
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(DroppedPath(mesh)));
    h.run();
    assert!(h.state().message().unwrap().contains("with its .urdf"));
    assert_eq!(h.state().editor().dataset().unwrap().len(), 3);
}

#[test]
fn export_uses_the_chosen_steps() {
    let mut h = harness();
    h.state_mut().state_mut().export.steps = 50;
    h.run();
    let app = h.state();
    let text = trajectories_to_json(
        &app.editor()
            .export_trajectories(app.state().export.steps, 3.0)
            .unwrap(),
    )
    .unwrap();
    let back = parse_trajectories("e.json", text.as_bytes()).unwrap();
    assert_eq!(back.t.len(), 50);
    assert!((back.t[49] - 3.0).abs() < 1e-12);
}

#[test]
fn a_settings_change_keeps_what_the_user_chose_and_a_failed_one_keeps_everything() {
    let mut h = harness();
    let via = ViaPoint::new(0.5, vec![(6, 2.0)], 1e-8).unwrap();
    h.state_mut().editor_mut().add_via(via).unwrap();
    h.state_mut().apply(Action::SetDuration(6.0));
    h.state_mut().apply(Action::SetVisible {
        demo: 0,
        shown: false,
    });
    let mut s = h.state().editor().settings().clone();
    s.components = 3;
    h.state_mut().apply(Action::ApplySettings(s.clone()));
    h.run();
    let e = h.state().editor();
    assert_eq!(
        (e.duration(), e.visible()[0], e.vias().len()),
        (6.0, false, 1)
    );
    // an impossible setting is refused and nothing is lost
    s.width = Some(-1.0);
    h.state_mut().apply(Action::ApplySettings(s));
    h.run();
    let app = h.state();
    assert!(app.message().unwrap().contains("could not fit"));
    assert_eq!(app.editor().vias().len(), 1);
    assert_eq!(app.editor().model().component_count(), 3);
    assert!((app.editor().frame_at(0.5)[6] - 2.0).abs() < 1e-3);
}

#[test]
fn samples_follow_the_via_points() {
    let mut h = harness();
    h.state_mut().editor_mut().draw_samples(6, 11).unwrap();
    let via = ViaPoint::new(0.5, vec![(6, 2.0)], 1e-8).unwrap();
    h.state_mut().editor_mut().add_via(via).unwrap();
    h.run();
    let e = h.state().editor();
    assert_eq!(e.samples().len(), 6);
    // phase 0.5 lies halfway between grid points k and k + 1 of the 200-step grid
    let k = (e.times().len() - 1) / 2;
    for s in e.samples() {
        let at_half = 0.5 * (s[(k, 6)] + s[(k + 1, 6)]);
        assert!(
            (at_half - 2.0).abs() < 1e-2,
            "a sample misses the via-point: {at_half}"
        );
    }
    assert_eq!(e.ee_samples().len(), 6, "the 3D paths follow too");
}

#[test]
fn an_export_too_large_for_memory_is_refused_in_words() {
    let mut h = harness();
    h.state_mut().editor_mut().draw_samples(200, 1).unwrap();
    h.state_mut().state_mut().export.steps = 100_000;
    h.state_mut()
        .apply(Action::Export(ExportKind::Trajectories));
    h.run();
    let msg = h.state().message().unwrap_or_default().to_string();
    assert!(msg.contains("too large"), "{msg}");
}

#[test]
fn a_typed_path_opens_files_where_no_dialog_exists() {
    let mut h = harness();
    let dir = tempfile::tempdir().unwrap();
    for (name, peak) in [("one.csv", 0.4), ("two.csv", 0.7)] {
        let csv = format!("t,a,b\n0,0,1\n0.5,{peak},1.2\n1,0.1,0.9\n");
        std::fs::write(dir.path().join(name), csv).unwrap();
    }
    h.state_mut().state_mut().data.path_input =
        dir.path().join("missing.csv").display().to_string();
    h.run();
    h.get_by_label("Open").click();
    h.run();
    let msg = h.state().message().unwrap_or_default().to_string();
    assert!(
        msg.contains("missing.csv") && msg.contains("cannot read"),
        "{msg}"
    );
    assert_eq!(h.state().editor().dofs(), 7, "the session stays");
    h.state_mut().state_mut().data.path_input = dir.path().display().to_string();
    h.run();
    h.get_by_label("Open").click();
    h.run();
    let app = h.state();
    assert!(app.message().is_none(), "{:?}", app.message());
    assert_eq!(app.editor().dataset().unwrap().len(), 2);
    assert_eq!(app.editor().dof_names(), ["a", "b"]);
}

#[test]
fn show_draws_the_principal_movement_around_the_mean() {
    let mut h = harness();
    h.get_all_by_label("show").next().unwrap().click();
    h.run();
    let e = h.state().editor();
    let (plus, minus) = e.principal(0).expect("computed for the plots");
    // independently: Ψ(ω̄ ± Ω_1) on the editor's uniform grid
    let m = e.model();
    let synth = m.synthesizer(&primos::math::basis::uniform_phases(
        primos::app::editor::STEPS,
    ));
    let omega = m.components().column(0).into_owned();
    let want_plus = synth.trajectory(&(m.mean_weights() + &omega)).unwrap();
    let want_minus = synth.trajectory(&(m.mean_weights() - &omega)).unwrap();
    assert!((plus - want_plus).abs().max() < 1e-12);
    assert!((minus - want_minus).abs().max() < 1e-12);
    assert!((plus - minus).abs().max() > 1e-3);
    assert!(e.principal(1).is_none(), "only the shown component is kept");
}

/// How many demonstration lines the plot of `dof` holds.
fn demo_lines_drawn(app: &PrimosApp, dof: usize) -> usize {
    let faint = app.state().plots.faint(dof).expect("the plot was drawn");
    faint.demos.borrow().lines().len()
}

/// The lines a plot's cached layer holds against the same lines made afresh.
fn assert_layers_fresh(app: &PrimosApp, dof: usize) {
    use primos::app::plots::layers::{demo_lines, sample_lines};
    let faint = app.state().plots.faint(dof).expect("the plot was drawn");
    let e = app.editor();
    assert_eq!(faint.demos.borrow().lines(), demo_lines(e, dof).as_slice());
    let scale = e.duration() / e.times().last().unwrap();
    let xs: Vec<f64> = e.times().iter().map(|t| t * scale).collect();
    assert_eq!(
        faint.samples.borrow().lines(),
        sample_lines(e, dof, &xs).as_slice()
    );
}

#[test]
fn faint_layers_are_reused_until_their_content_or_place_changes() {
    let mut h = harness();
    let dof = 2;
    h.state_mut().apply(Action::DrawSamples {
        count: 5,
        seed: Some(3),
    });
    h.run();
    let made = |h: &Harness<'_, PrimosApp>| {
        let f = h.state().state().plots.faint(dof).unwrap();
        (
            f.demos.borrow().tessellations,
            f.samples.borrow().tessellations,
        )
    };
    let before = made(&h);
    h.run_steps(5);
    assert_eq!(made(&h), before, "idle frames reuse the meshes");
    assert_layers_fresh(h.state(), dof);
    assert_eq!(
        h.state()
            .state()
            .plots
            .faint(dof)
            .unwrap()
            .samples
            .borrow()
            .lines()
            .len(),
        5
    );

    // hiding a demonstration: one line fewer, the same as made afresh
    h.state_mut().apply(Action::SetVisible {
        demo: 0,
        shown: false,
    });
    h.run();
    assert_layers_fresh(h.state(), dof);
    assert_eq!(demo_lines_drawn(h.state(), dof), 15);
    // a via-point redraws the samples; a longer duration stretches every line
    h.state_mut().apply(Action::AddVia {
        dof,
        phase: 0.5,
        value: 0.3,
    });
    h.state_mut().apply(Action::SetDuration(7.0));
    h.run();
    assert_layers_fresh(h.state(), dof);
    let after = made(&h);
    assert!(
        after.0 > before.0 && after.1 > before.1,
        "{before:?} → {after:?}"
    );
    // other data: other lines
    let csv = b"t,a,b,c\n0,0,1,2\n0.5,1,2,0\n1,0,3,1\n".to_vec();
    h.state_mut().apply(Action::OpenFiles(vec![
        Picked::from_bytes("x.csv", csv.clone()),
        Picked::from_bytes("y.csv", csv),
    ]));
    h.run();
    assert_layers_fresh(h.state(), dof);
    assert_eq!(demo_lines_drawn(h.state(), dof), 2);
}

#[test]
fn many_demonstrations_are_drawn_as_their_spread() {
    let mut h = harness();
    // 60 demonstrations, each flat at its own value i for DoF a, a ramp for b
    let files = (0..60)
        .map(|i| {
            let csv = format!("t,a,b\n0,{i},0\n0.5,{i},1\n1,{i},2\n");
            Picked::from_bytes(format!("d{i:02}.csv"), csv.into_bytes())
        })
        .collect();
    h.state_mut().apply(Action::OpenFiles(files));
    h.run();
    assert!(h.state().message().is_none(), "{:?}", h.state().message());
    let app = h.state();
    assert!(app.state().plot.draws_spread(app.editor()));
    let faint = app.state().plots.faint(0).unwrap();
    // quantiles of 0…59 by hand: position p·59 between order statistics
    let [p5, p25, p50, p75, p95] = &faint.spread.curves;
    for (curve, want) in [
        (p5, 2.95),
        (p25, 14.75),
        (p50, 29.5),
        (p75, 44.25),
        (p95, 56.05),
    ] {
        assert!(
            curve.iter().all(|v| (v - want).abs() < 1e-9),
            "{want}: {:?}",
            &curve[..3]
        );
    }
    assert_eq!(faint.demos.borrow().tessellations, 0, "no curve was drawn");
    // another duration (a prediction sets one as its fraction moves) stretches the grid; the
    // quantiles, over phase, stay as they are
    let curves = faint.spread.curves.clone();
    h.state_mut().apply(Action::SetDuration(3.0));
    h.run();
    let faint = h.state().state().plots.faint(0).unwrap();
    assert_eq!(faint.spread.xs.last().copied(), Some(3.0));
    assert_eq!(faint.spread.curves, curves);
    // hiding demonstrations 40…59 leaves 40: every curve again
    for demo in 40..60 {
        h.state_mut()
            .apply(Action::SetVisible { demo, shown: false });
    }
    h.run();
    let app = h.state();
    assert!(!app.state().plot.draws_spread(app.editor()));
    assert_layers_fresh(app, 0);
    assert_eq!(
        app.state()
            .plots
            .faint(0)
            .unwrap()
            .demos
            .borrow()
            .lines()
            .len(),
        40
    );
}

/// Clicks at `pos` (move, press, release).
fn click_at(h: &mut Harness<'_, PrimosApp>, pos: egui::Pos2) {
    pointer(h, pos, None);
    h.run();
    pointer(h, pos, Some(true));
    h.run();
    pointer(h, pos, Some(false));
    h.run();
}

#[test]
fn unticking_a_demonstration_refits_without_it() {
    let mut h = harness();
    h.get_by_label("Demonstrations").click();
    h.run_steps(3);
    let mean_before = h.state().editor().band().0.clone();
    h.get_by_label("use pour_04").click();
    h.run_steps(3);
    let app = h.state();
    assert_eq!(app.editor().model().demo_count(), 15, "{:?}", app.message());
    assert!(!app.editor().used()[4]);
    let mean_after = &app.editor().band().0;
    assert!(
        (mean_after - &mean_before).abs().max() > 1e-6,
        "the plotted mean follows"
    );
    // the held-out errors start again for the 15, a step per frame
    let job = app.editor().inspection().unwrap();
    assert_eq!(job.total_steps(), 15);
    assert!(job.done_steps() < 15);
    h.get_by_label("use pour_04").click();
    h.run_steps(3);
    assert_eq!(h.state().editor().model().demo_count(), 16);
}

#[test]
fn held_out_errors_fill_in_over_frames_and_clicking_the_alpha_map_selects() {
    let mut h = harness();
    assert_eq!(
        h.state().editor().inspection().unwrap().done_steps(),
        0,
        "nothing runs while the tab is closed"
    );
    h.get_by_label("Demonstrations").click();
    h.run_steps(2);
    let job = h.state().editor().inspection().unwrap();
    assert!(
        job.done_steps() < job.total_steps(),
        "one held-out step per frame"
    );
    h.get_by_label_contains("held-out errors");
    h.run_steps(20);
    assert!(h.state().editor().inspection().unwrap().is_done());
    h.run();
    h.get_by_label("No demonstration stands out.");

    // the point of pour_07 in the α map (α1, α2)
    let a = h.state().editor().demo_alphas()[7].clone();
    let tr = h
        .state()
        .state()
        .demos
        .map_transform
        .expect("the map is drawn");
    let pos = tr.position_from_point(&egui_plot::PlotPoint::new(a[0], a[1]));
    click_at(&mut h, pos);
    assert_eq!(
        h.state().editor().selected_demo(),
        Some(7),
        "{:?}",
        h.state().message()
    );
    h.get_by_label("Selected: pour_07");

    // the joint plots draw it (and its reconstruction) in every plot
    h.get_by_label("Joint plots").click();
    h.run();
    let drawn = h.state().state().plots.selection_drawn().to_vec();
    assert_eq!(drawn.len(), h.state().state().plots.frames().len());
    assert!(!drawn.is_empty());

    // set the sliders to its α: the current trajectory is its reconstruction
    h.get_by_label("Demonstrations").click();
    h.run();
    h.get_by_label("Set sliders to its α").click();
    h.run();
    let e = h.state().editor();
    let rec = e.selected_reconstruction().unwrap();
    assert!((e.current() - rec).abs().max() < 1e-8);
    // play it on the arm
    h.get_by_label("Play on the arm").click();
    h.step();
    assert_eq!(h.state().editor().replaying(), Some(7));
    assert!(h.state().playing());
}
