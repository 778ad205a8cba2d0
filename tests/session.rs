//! Session files: what the editor saves it reopens — the same editable state, the same
//! trajectories bit for bit — with demonstrations, with a model alone, with a URDF by path; a
//! newer or damaged file is reported and the session stays.

mod common;

use common::editor::harness;
use nalgebra::Vector3;
use primos::app::files::Picked;
use primos::app::{Action, PrimosApp};

fn open(h: &mut egui_kittest::Harness<'_, PrimosApp>, name: &str, text: &str) {
    h.state_mut()
        .apply(Action::OpenFiles(vec![Picked::from_bytes(
            name,
            text.as_bytes().to_vec(),
        )]));
}

/// Edits of every kind.
fn edit(app: &mut PrimosApp) {
    for action in [
        Action::SetSlider {
            component: 0,
            value: 1.2,
        },
        Action::AddVia {
            dof: 3,
            phase: 0.4,
            value: -1.9,
        },
        Action::DrawSamples {
            count: 6,
            seed: Some(4),
        },
        Action::SetDuration(6.0),
        Action::SetUsed {
            demo: 2,
            used: false,
        },
        Action::SetPhase(0.3),
    ] {
        app.apply(action);
    }
    let target = app.editor().handle_position().unwrap() + Vector3::new(0.0, 0.01, 0.0);
    app.apply(Action::PlaceTaskVia {
        phase: 0.3,
        target: target.into(),
    });
    assert_eq!(app.message(), None);
}

#[test]
fn a_saved_session_reopens_bit_for_bit() {
    let mut h = harness();
    edit(h.state_mut());
    let app = h.state();
    let text = app.session_text().unwrap();
    assert!(text.contains("\"format\": \"primos.session\""));
    let (state, q, samples) = (
        app.editor().edit_state(),
        app.editor().current().clone(),
        app.editor().samples().to_vec(),
    );
    let camera = app.state().arm.camera;
    let mut other = harness();
    open(&mut other, "session.json", &text);
    let app = other.state();
    assert_eq!(app.message(), None);
    assert_eq!(app.editor().edit_state(), state);
    assert_eq!(app.editor().current(), &q);
    assert_eq!(app.editor().samples(), &samples[..]);
    assert_eq!(app.editor().phase(), 0.3);
    assert_eq!(app.state().arm.camera, camera);
    assert_eq!(app.editor().dataset_name(), "built-in pouring set");
    // and saved again, the same text
    assert_eq!(app.session_text().unwrap(), text);
}

#[test]
fn a_model_session_and_a_robot_by_path_reopen() {
    let mut h = harness();
    let model = primos::io::model_to_json(h.state().editor().model()).unwrap();
    open(&mut h, "model.json", &model);
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/panda_primitive.urdf");
    h.state_mut().apply(Action::OpenRobotFile {
        urdf: urdf.into(),
        package_paths: Vec::new(),
    });
    h.state_mut().apply(Action::SetSlider {
        component: 1,
        value: -0.7,
    });
    assert!(h.state().editor().dataset().is_none());
    let text = h.state().session_text().unwrap();
    assert!(text.contains("panda_primitive.urdf"));
    let mut other = harness();
    open(&mut other, "session.json", &text);
    let app = other.state();
    assert_eq!(app.message(), None);
    assert!(app.editor().dataset().is_none());
    assert_eq!(app.editor().edit_state(), h.state().editor().edit_state());
    assert_eq!(app.editor().current(), h.state().editor().current());
}

#[test]
fn newer_or_damaged_sessions_are_reported_and_the_session_stays() {
    let mut h = harness();
    edit(h.state_mut());
    let text = h.state().session_text().unwrap();
    let mut other = harness();
    other.state_mut().apply(Action::SetSlider {
        component: 2,
        value: 0.5,
    });
    let before = other.state().editor().edit_state();
    let newer = text.replacen("\"version\": 1", "\"version\": 2", 1);
    open(&mut other, "newer.json", &newer);
    let msg = other.state().message().unwrap().to_string();
    assert!(msg.contains("newer") && msg.contains("newer.json"), "{msg}");
    assert_eq!(other.state().editor().edit_state(), before);
    let cut = &text[..text.len() / 2];
    open(&mut other, "cut.json", cut);
    let msg = other.state().message().unwrap().to_string();
    assert!(msg.contains("cut.json") && msg.contains("line"), "{msg}");
    assert_eq!(other.state().editor().edit_state(), before);
}

#[test]
fn the_command_line_takes_a_session_as_data_and_as_a_model() {
    use common::{primos, stderr};
    let mut h = harness();
    edit(h.state_mut());
    let dir = tempfile::tempdir().unwrap();
    let session = dir.path().join("s.json");
    std::fs::write(&session, h.state().session_text().unwrap()).unwrap();
    let s = session.to_str().unwrap();
    // as data: the demonstrations the session's fit used (one of the 16 was left out)
    let out = primos(&["eval", s]);
    assert!(out.status.success(), "{}", stderr(&out));
    let eval: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(eval["demos"], 15);
    // as a model: its data fitted with its settings — the editor's model
    let t = dir.path().join("t.json");
    let out = primos(&["sample", s, "--steps", "11", "-o", t.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let file = primos::io::parse_trajectories("t.json", &std::fs::read(&t).unwrap()).unwrap();
    let m = h.state().editor().model();
    let phases: Vec<f64> = (0..11).map(|k| k as f64 / 10.0).collect();
    let mean = m.weights(&m.alpha_distribution().mean).unwrap();
    let want = m.synthesizer(&phases).trajectory(&mean).unwrap();
    let got = &file.trajectories[0].q;
    assert!(
        (got - &want).abs().max() < 1e-9,
        "{}",
        (got - &want).abs().max()
    );
}
