//! The editor's Context panel (SPEC §13): a folder with a contexts.csv opens conditioned on the
//! mean context; moving a context slider re-conditions the movement (the distribution is the
//! model's N(α̂(c), Σ_α|c), the band and trajectory follow); undo, the ridge, turning it off,
//! and a saved session keep it.

use eframe::egui;
use egui_kittest::kittest::Queryable;
use primos::app::Action;
use primos::app::action::Picked;

use crate::common::editor::{drag, harness};
use crate::common::write_reaches;

#[test]
fn a_context_slider_conditions_the_movement_and_undo_and_sessions_keep_it() {
    let dir = tempfile::tempdir().unwrap();
    write_reaches(dir.path());
    let mut h = harness();
    h.state_mut()
        .apply(Action::OpenPaths(vec![dir.path().to_path_buf()]));
    h.run();
    let e = h.state().editor();
    assert_eq!(e.dataset().unwrap().len(), 14);
    let cm = e
        .context_model()
        .expect("the contexts were read with the folder")
        .clone();
    assert_eq!(cm.kept, ["x", "y"]);
    assert!(e.context_active());
    assert_eq!(e.context_values(), cm.mean.as_slice());
    let at_mean = e.distribution().clone();
    // the panel's slider of column x
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "x")
        .set_value_accesskit(0.4);
    h.run();
    let e = h.state().editor();
    assert_eq!(e.context_values(), &[0.4, cm.mean[1]]);
    let expected = e
        .model()
        .context_distribution(&[0.4, cm.mean[1]], None)
        .unwrap();
    assert!((&e.distribution().mean - &expected.mean).abs().max() < 1e-12);
    assert!((&e.distribution().cov - &expected.cov).abs().max() < 1e-12);
    assert!(
        (&e.distribution().mean - &at_mean.mean).abs().max() > 1e-3,
        "the movement moved"
    );
    // the band's mean is the movement of α̂(c)
    let w = e.model().weights(&expected.mean).unwrap();
    let synth = e.model().synthesizer(&[0.0, 0.5, 1.0]);
    let q = synth.trajectory(&w).unwrap();
    let last = e.band().0.nrows() - 1;
    assert!((e.band().0[(last, 0)] - q[(2, 0)]).abs() < 1e-9);
    let moved = e.edit_state();
    assert_eq!(moved.context, Some(vec![0.4, cm.mean[1]]));
    // undo, redo
    h.state_mut().apply(Action::Undo);
    let e = h.state().editor();
    assert_eq!(e.context_values(), cm.mean.as_slice());
    assert!((&e.distribution().mean - &at_mean.mean).abs().max() < 1e-12);
    h.state_mut().apply(Action::Redo);
    assert_eq!(h.state().editor().edit_state(), moved);
    // another ridge, then the choice again; off and on
    h.state_mut().apply(Action::SetContextRidge(Some(100.0)));
    assert_eq!(h.state().editor().context_ridge(), Some(100.0));
    let strong = h.state().editor().distribution().mean.clone();
    assert!((&strong - &expected.mean).abs().max() > 1e-6);
    h.state_mut().apply(Action::SetContextRidge(None));
    h.state_mut().apply(Action::SetContextActive(false));
    let e = h.state().editor();
    assert!(!e.context_active());
    assert!(
        (&e.distribution().mean - &e.model().alpha_distribution().mean)
            .abs()
            .max()
            < 1e-15
    );
    h.state_mut().apply(Action::SetContextActive(true));
    // a refit (leaving a demonstration out) keeps the context; a session keeps everything
    h.state_mut().apply(Action::SetUsed {
        demo: 2,
        used: false,
    });
    assert_eq!(h.state().editor().context_values(), &[0.4, cm.mean[1]]);
    let state = h.state().editor().edit_state();
    let text = h.state().session_text().unwrap();
    // `primos sample SESSION --context`: the session's fit has the same context model
    let file = dir.path().join("s.primos.json");
    let out = dir.path().join("out.json");
    std::fs::write(&file, &text).unwrap();
    let o = crate::common::primos(&[
        "sample",
        file.to_str().unwrap(),
        "--context",
        &format!("x=0.4,y={}", cm.mean[1]),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", crate::common::stderr(&o));
    let t = primos::io::parse_trajectories("t", &std::fs::read(&out).unwrap()).unwrap();
    let want = h
        .state()
        .editor()
        .model()
        .context_distribution(&[0.4, cm.mean[1]], None)
        .unwrap();
    let got = t.trajectories[0].alpha.as_ref().unwrap();
    assert!(
        (got - &want.mean).abs().max() < 1e-9,
        "{got} vs {}",
        want.mean
    );
    let mut other = harness();
    other
        .state_mut()
        .apply(Action::OpenFiles(vec![Picked::from_bytes(
            "s.primos.json",
            text.into_bytes(),
        )]));
    let e = other.state().editor();
    assert!(
        e.context_table().is_some(),
        "the session embeds the contexts"
    );
    assert_eq!(e.edit_state(), state);
    assert_eq!(e.distribution(), h.state().editor().distribution());
}

#[test]
fn contexts_without_a_row_for_every_demonstration_are_said_and_the_data_stay() {
    let dir = tempfile::tempdir().unwrap();
    write_reaches(dir.path());
    let file = dir.path().join("contexts.csv");
    let text = std::fs::read_to_string(&file).unwrap();
    let short: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with("reach_04"))
        .collect();
    std::fs::write(&file, short.join("\n")).unwrap();
    let mut h = harness();
    h.state_mut()
        .apply(Action::OpenPaths(vec![dir.path().to_path_buf()]));
    h.run();
    let app = h.state();
    assert_eq!(app.editor().dataset().unwrap().len(), 14);
    assert!(app.editor().context_model().is_none());
    let said = app.message().unwrap_or_default();
    assert!(said.contains("'reach_04' has no row"), "{said}");
}

#[test]
fn the_demonstrations_tab_shows_each_context_and_colours_the_map_by_a_column() {
    let dir = tempfile::tempdir().unwrap();
    write_reaches(dir.path());
    let mut h = harness();
    h.state_mut()
        .apply(Action::OpenPaths(vec![dir.path().to_path_buf()]));
    h.state_mut()
        .apply(Action::ShowTab(primos::app::Tab::Demonstrations));
    h.run_steps(20); // the held-out errors are computed a step per frame
    h.get_by_label("context");
    // reach_00's target: x = 0.3, y = −0.16, the table at 0.75
    h.get_by_label("0.300, -0.160, 0.750");
    h.get_by_label_contains("Colour: held-out error");
    h.state_mut().state_mut().demos.colour_by = Some(1);
    h.run_steps(2);
    h.get_by_label_contains("Colour: context y from -0.2364 (blue) to -0.1600");
}

#[test]
fn dragging_the_context_target_in_3d_moves_three_columns_and_the_movement_follows() {
    let dir = tempfile::tempdir().unwrap();
    write_reaches(dir.path());
    // the targets as x, y, z in the Panda's world
    let file = dir.path().join("contexts.csv");
    let text: String = std::fs::read_to_string(&file)
        .unwrap()
        .lines()
        .enumerate()
        .map(|(i, l)| match i {
            0 => "demo,x,y,z\n".to_string(),
            _ => {
                let cells: Vec<&str> = l.split(',').collect();
                format!(
                    "{},{},{},{}\n",
                    cells[0],
                    cells[1],
                    cells[2],
                    0.4 + 0.01 * i as f64
                )
            }
        })
        .collect();
    std::fs::write(&file, text).unwrap();
    let mut h = harness();
    h.state_mut()
        .apply(Action::OpenPaths(vec![dir.path().to_path_buf()]));
    h.state_mut()
        .apply(Action::SetContextPosition(Some([0, 1, 2])));
    h.run();
    let app = h.state();
    let before = app.editor().edit_state();
    let target = app
        .editor()
        .context_target()
        .expect("a target while conditioned");
    // drawn in the robot's world: the columns less the origin estimated from the demonstrations
    let origin = app.editor().context_origin().expect("an origin").at;
    let values = app.editor().context_values();
    for k in 0..3 {
        assert!((target[k] - (values[k] - origin[k])).abs() < 1e-12);
    }
    let view = *app.state().arm.view().expect("the 3D view is drawn");
    let (start, depth) = view.screen(target).unwrap();
    assert!(view.rect.contains(start), "the target is in the view");
    let end = start + egui::vec2(30.0, 20.0);
    drag(&mut h, start, end);
    let app = h.state();
    let dragged = view.world(end, depth).unwrap();
    let values = app.editor().context_values().to_vec();
    let origin = nalgebra::Vector3::from(origin);
    assert!(
        (nalgebra::Vector3::from_column_slice(&values) - origin - dragged).norm() < 1e-6,
        "{values:?} vs {dragged} + {origin}"
    );
    assert!(
        app.editor().task_vias().is_empty(),
        "no task-space via: the target moved"
    );
    let expected = app
        .editor()
        .model()
        .context_distribution(&values, None)
        .unwrap();
    assert!(
        (&app.editor().distribution().mean - &expected.mean)
            .abs()
            .max()
            < 1e-12
    );
    // the whole drag is one undo step
    h.state_mut().apply(Action::Undo);
    assert_eq!(h.state().editor().edit_state(), before);
}

/// The built-in reach set on the built-in Panda with its contexts in a frame whose origin is the
/// robot's base moved by `base`: contexts = the end effector's final position + `base`.
fn write_reaches_moved(dir: &std::path::Path, base: [f64; 3]) -> usize {
    let set = primos::math::synthetic::reach_dataset(primos::math::synthetic::REACH_DEMOS).unwrap();
    // the built-in Panda's end effector where each reach ends (panda_hand_tcp)
    let (robot, _) = primos::robot::panda::builtin_panda().unwrap();
    assert_eq!(
        robot.links[robot.end_effector()].name,
        primos::robot::panda::REACH_LINK
    );
    let targets = primos::robot::panda::reach_targets(&set).unwrap();
    let mut contexts = String::from("demo,x,y,z\n");
    for (demo, p) in set.demos().iter().zip(&targets) {
        std::fs::write(
            dir.join(format!("{}.csv", demo.name())),
            primos::io::csv::demo_to_csv(set.dofs(), demo),
        )
        .unwrap();
        contexts.push_str(&format!(
            "{},{},{},{}\n",
            demo.name(),
            p[0] + base[0],
            p[1] + base[1],
            p[2] + base[2]
        ));
    }
    std::fs::write(dir.join("contexts.csv"), contexts).unwrap();
    set.len()
}

#[test]
fn the_target_frame_is_estimated_from_the_demonstrations_or_given_and_sessions_keep_it() {
    let dir = tempfile::tempdir().unwrap();
    let base = [-0.25, -0.01, 0.64];
    let count = write_reaches_moved(dir.path(), base);
    let mut h = harness();
    h.state_mut()
        .apply(Action::OpenPaths(vec![dir.path().to_path_buf()]));
    assert!(
        h.state().editor().context_origin().is_none(),
        "no position columns yet"
    );
    h.state_mut()
        .apply(Action::SetContextPosition(Some([0, 1, 2])));
    h.run();
    let e = h.state().editor();
    let origin = e.context_origin().expect("estimated");
    for (at, want) in origin.at.iter().zip(base) {
        assert!((at - want).abs() < 1e-9, "{:?}", origin.at);
    }
    let (used, residual) = origin.estimated.expect("estimated, not given");
    assert_eq!(used, count);
    assert!(residual < 1e-9, "{residual}");
    // the target drawn at the mean context is the mean of the hands' final positions
    let target = e.context_target().unwrap();
    let mean = e.context_model().unwrap().mean.clone();
    for k in 0..3 {
        assert!((target[k] - (mean[k] - base[k])).abs() < 1e-9);
    }
    assert!(
        h.query_by_label_contains(&format!(
            "target frame: base at (-0.25, -0.01, 0.64) m from the {count} demonstrations' final end-effector positions, mean residual 0.0 cm"
        ))
        .is_some()
    );
    // given (--context-origin), said so; a session keeps the given origin
    use primos::app::launch::native::Launch;
    let mut h = harness();
    h.state_mut().apply_launch(&Launch {
        files: vec![dir.path().to_path_buf()],
        context_position: Some(vec!["x".into(), "y".into(), "z".into()]),
        context_origin: Some([0.0, 0.0, 0.5]),
        ..Launch::default()
    });
    h.run();
    let e = h.state().editor();
    assert_eq!(e.context_origin().unwrap().at, [0.0, 0.0, 0.5]);
    assert_eq!(e.context_origin().unwrap().estimated, None);
    assert!(
        h.query_by_label_contains("target frame: base at (0.00, 0.00, 0.50) m, as given")
            .is_some()
    );
    let text = h.state().session_text().unwrap();
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(
        doc["state"]["context_origin"],
        serde_json::json!([0.0, 0.0, 0.5])
    );
    let mut other = harness();
    other
        .state_mut()
        .apply(Action::OpenFiles(vec![Picked::from_bytes(
            "reach.session.json",
            text.into_bytes(),
        )]));
    assert_eq!(
        other.state().editor().context_origin().unwrap().at,
        [0.0, 0.0, 0.5]
    );
}
