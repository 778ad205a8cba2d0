//! Session files: what the editor saves it reopens — the same editable state, the same
//! trajectories bit for bit — with demonstrations, with a model alone, with a URDF by path; a
//! newer or damaged file is reported and the session stays.

use crate::common::editor::harness;
use eframe::egui;
use egui_kittest::kittest::Queryable;
use nalgebra::Vector3;
use primos::app::action::Picked;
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

/// A binary STL of one triangle (not UTF-8: the embedding must carry bytes).
fn binary_stl(size: f32) -> Vec<u8> {
    let mut b = vec![0xFFu8; 80];
    b.extend(1u32.to_le_bytes());
    for v in [
        0.0, 0.0, 1.0, 0.0, 0.0, 0.0, size, 0.0, 0.0, 0.0, size, 0.0f32,
    ] {
        b.extend(v.to_le_bytes());
    }
    b.extend([0, 0]);
    b
}

const MESHED_ARM: &str = r#"<robot name="meshed"><link name="base">
    <visual><geometry><mesh filename="package://arm/meshes/base.stl"/></geometry></visual></link>
  <link name="tip"><visual><geometry><mesh filename="package://arm/meshes/tip.stl"/></geometry></visual></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="tip"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="2"/></joint>
</robot>"#;

#[test]
fn a_robot_picked_as_files_is_embedded_and_reopens_anywhere() {
    let mut h = harness();
    let (base, tip) = (binary_stl(0.2), binary_stl(0.05));
    h.state_mut().apply(Action::OpenFiles(vec![
        Picked::from_bytes("arm.urdf", MESHED_ARM.as_bytes().to_vec()),
        Picked::from_bytes("base.stl", base.clone()),
        Picked::from_bytes("tip.stl", tip.clone()),
        Picked::from_bytes("unused.stl", binary_stl(9.0)),
    ]));
    assert_eq!(h.state().message(), None);
    assert_eq!(h.state().editor().robot().name, "meshed");
    edit_sliders(h.state_mut());
    let text = h.state().session_text().unwrap();
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let embedded = &doc["robot"]["embedded"];
    assert_eq!(embedded["name"], "arm.urdf");
    assert_eq!(embedded["urdf"], MESHED_ARM);
    // the meshes the URDF used, as base64 of their bytes (decoded here by hand)
    let meshes = embedded["meshes"].as_object().unwrap();
    assert_eq!(meshes.len(), 2, "{meshes:?}");
    assert_eq!(decode_base64(meshes["base.stl"].as_str().unwrap()), base);
    assert_eq!(decode_base64(meshes["tip.stl"].as_str().unwrap()), tip);
    let mut other = harness();
    open(&mut other, "session.json", &text);
    let app = other.state();
    assert_eq!(app.message(), None);
    let (a, b) = (app.editor().robot(), h.state().editor().robot());
    assert_eq!(a.name, "meshed");
    for (la, lb) in a.links.iter().zip(&b.links) {
        assert_eq!(bounds(la), bounds(lb));
        assert!(bounds(la).is_some(), "{} has its mesh", la.name);
    }
    assert_eq!(app.editor().edit_state(), h.state().editor().edit_state());
    assert_eq!(app.editor().current(), h.state().editor().current());
    // a damaged embedding is an error naming the session, which stays
    let bad = text.replacen(meshes["tip.stl"].as_str().unwrap(), "not*base64", 1);
    open(&mut other, "bad.json", &bad);
    let msg = other.state().message().unwrap().to_string();
    assert!(msg.contains("bad.json") && msg.contains("base64"), "{msg}");
    assert_eq!(other.state().editor().robot().name, "meshed");
}

fn edit_sliders(app: &mut PrimosApp) {
    app.apply(Action::SetSlider {
        component: 0,
        value: 0.8,
    });
}

fn bounds(link: &primos::robot::Link) -> Option<([f32; 3], [f32; 3])> {
    link.visuals.iter().find_map(|v| match &v.shape {
        primos::robot::Shape::Mesh { mesh: Some(m), .. } => m.bounds(),
        _ => None,
    })
}

/// RFC 4648 base64, decoded independently of the crate the editor uses.
fn decode_base64(text: &str) -> Vec<u8> {
    const ALPHABET: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = Vec::new();
    let (mut acc, mut bits) = (0u32, 0);
    for c in text.bytes().take_while(|&c| c != b'=') {
        let v = ALPHABET.iter().position(|&a| a == c).unwrap() as u32;
        acc = (acc << 6) | v;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    out
}

#[test]
fn a_robot_by_path_is_saved_relative_to_the_session_and_moves_with_it() {
    let tmp = tempfile::tempdir().unwrap();
    let lab = tmp.path().join("lab");
    std::fs::create_dir_all(lab.join("robots")).unwrap();
    std::fs::create_dir_all(lab.join("sessions")).unwrap();
    let urdf = lab.join("robots/arm.urdf");
    std::fs::copy(
        concat!(env!("CARGO_MANIFEST_DIR"), "/assets/panda_primitive.urdf"),
        &urdf,
    )
    .unwrap();
    let mut h = harness();
    h.state_mut().apply(Action::OpenPaths(vec![urdf.clone()]));
    assert_eq!(h.state().message(), None);
    edit_sliders(h.state_mut());
    // as given when no folder is known; relative to the session's folder when saved there
    let absolute = h.state().session_text().unwrap();
    assert!(absolute.contains(&format!("{:?}", urdf.display().to_string())));
    let text = h
        .state()
        .session_text_in(Some(&lab.join("sessions")))
        .unwrap();
    assert!(text.contains("\"urdf\": \"../robots/arm.urdf\""), "{text}");
    std::fs::write(lab.join("sessions/s.json"), &text).unwrap();
    // the lab moves: the session still finds its robot
    let moved = tmp.path().join("moved");
    std::fs::rename(&lab, &moved).unwrap();
    let mut other = harness();
    other
        .state_mut()
        .apply(Action::OpenPaths(vec![moved.join("sessions/s.json")]));
    let app = other.state();
    assert_eq!(app.message(), None);
    assert_eq!(app.editor().robot().name, h.state().editor().robot().name);
    assert_eq!(app.editor().current(), h.state().editor().current());
    // saved again somewhere else, the path is relative to the new place (not the old one)
    let deeper = moved.join("runs/today");
    std::fs::create_dir_all(&deeper).unwrap();
    let again = app.session_text_in(Some(&deeper)).unwrap();
    assert!(
        again.contains("\"urdf\": \"../../robots/arm.urdf\""),
        "{again}"
    );
    // opened from elsewhere (no folder), the relative path is not found: the data and edits
    // open on the built-in Panda, and the message says why
    let mut third = harness();
    open(&mut third, "s.json", &text);
    let msg = third.state().message().unwrap().to_string();
    assert!(
        msg.contains("arm.urdf") && msg.contains("built-in Panda"),
        "{msg}"
    );
    assert_eq!(
        third.state().editor().edit_state(),
        h.state().editor().edit_state()
    );
    // a relative path with nothing in common with the session's folder is saved absolute
    let given = primos::app::robot_ref::RobotRef::Urdf {
        urdf: "robots/arm.urdf".into(),
        package_paths: vec![],
    };
    let primos::app::robot_ref::RobotRef::Urdf { urdf, .. } =
        given.relative_to(std::path::Path::new("/"))
    else {
        panic!()
    };
    assert!(std::path::Path::new(&urdf).is_absolute(), "{urdf}");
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
    use crate::common::{primos, stderr};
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

/// The example session `dist/` ships (`web/examples/`): the built-in pouring set with one
/// via-point, as the editor saves it.
fn example_session() -> String {
    let mut h = harness();
    let app = h.state_mut();
    let q = app.editor().current();
    let (dof, phase) = (1, 0.6);
    let k = (phase * (q.nrows() - 1) as f64).round() as usize;
    let value = ((q[(k, dof)] + 0.3) * 100.0).round() / 100.0;
    app.apply(Action::AddVia { dof, phase, value });
    app.apply(Action::SetPhase(phase));
    assert_eq!(app.message(), None);
    app.session_text().unwrap()
}

const EXAMPLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/web/examples/pouring.session.json"
);

#[test]
fn the_example_session_is_what_the_editor_saves() {
    let text = example_session();
    if std::env::var_os("PRIMOS_BLESS").is_some() {
        std::fs::write(EXAMPLE, &text).unwrap();
    }
    let shipped = std::fs::read_to_string(EXAMPLE).unwrap();
    assert!(
        shipped == text,
        "web/examples/pouring.session.json is not what the editor saves now: \
         PRIMOS_BLESS=1 cargo test --test it session:: rewrites it"
    );
}

#[test]
fn the_example_session_opens_from_the_menu() {
    let mut h = harness();
    h.get_by_label("File").click();
    h.run();
    h.get_by_label_contains("Example session").click();
    h.run();
    let app = h.state();
    assert_eq!(app.message(), None);
    assert_eq!(app.editor().dataset_name(), "built-in pouring set");
    assert_eq!(app.editor().vias().len(), 1);
    assert_eq!(app.editor().phase(), 0.6);
    // natively it comes from the binary, not from a link
    assert_eq!(app.link(), None);
}

#[test]
fn a_session_from_a_link_keeps_the_link_and_a_failed_fetch_says_its_status() {
    use primos::app::action::Fetched;
    let mut h = harness();
    let link = "http://lab.example/primos/index.html?open=runs%2Fs.json";
    h.state_mut().apply(Action::OpenFetched(Fetched {
        link: link.into(),
        url: "http://lab.example/primos/runs/s.json".into(),
        result: Ok(example_session().into_bytes()),
        files: Vec::new(),
    }));
    assert_eq!(h.state().message(), None);
    assert_eq!(h.state().editor().vias().len(), 1);
    assert_eq!(h.state().link(), Some(link));
    // File → Copy link puts it on the clipboard and says so
    h.get_by_label("File").click();
    h.run();
    h.get_by_label("Copy link").click();
    h.step();
    let copied = h
        .output()
        .platform_output
        .commands
        .iter()
        .any(|c| matches!(c, egui::OutputCommand::CopyText(t) if t == link));
    assert!(copied, "{:?}", h.output().platform_output.commands);
    assert!(h.state().message().unwrap().contains(link));
    h.run();
    // a missing file: its URL and status, and the session stays
    let before = h.state().editor().edit_state();
    h.state_mut().apply(Action::OpenFetched(Fetched {
        link: "http://lab.example/primos/index.html?open=gone.json".into(),
        url: "http://lab.example/primos/gone.json".into(),
        result: Err("HTTP 404 Not Found".into()),
        files: Vec::new(),
    }));
    let msg = h.state().message().unwrap().to_string();
    assert_eq!(
        msg,
        "could not open http://lab.example/primos/gone.json: HTTP 404 Not Found"
    );
    assert_eq!(h.state().editor().edit_state(), before);
    assert_eq!(h.state().link(), Some(link));
    // other data: no link any more, and Copy link says why
    h.state_mut().apply(Action::LoadBuiltinSet);
    assert_eq!(h.state().link(), None);
    h.state_mut().apply(Action::CopyLink);
    assert!(
        h.state()
            .message()
            .unwrap()
            .contains("not opened from a link")
    );
}

#[test]
fn a_session_with_settings_no_fit_takes_or_a_flag_per_demonstration_off_is_refused_naming_it() {
    let text = std::fs::read_to_string(EXAMPLE).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(primos::io::session::parse_session_data("s.json", text.as_bytes()).is_ok());
    let refused = |doc: &serde_json::Value| {
        let pretty = serde_json::to_string_pretty(doc).unwrap();
        primos::io::session::parse_session_data("s.json", pretty.as_bytes())
            .unwrap_err()
            .to_string()
    };
    let used = doc["state"]["used"].as_array().unwrap().len();
    doc["state"]["used"].as_array_mut().unwrap().pop();
    let e = refused(&doc);
    assert!(
        e.starts_with("s.json: line ")
            && e.contains(&format!(
                "\"state.used (one per demonstration)\" has {} value(s) but {used} are expected",
                used - 1
            )),
        "{e}"
    );
    doc["state"]["used"]
        .as_array_mut()
        .unwrap()
        .push(true.into());
    doc["state"]["settings"]["basis"] = 0.into();
    let e = refused(&doc);
    assert!(
        e.starts_with("s.json: line ")
            && e.contains("the number of basis functions must be at least 1 (got 0)"),
        "{e}"
    );
    doc["state"]["settings"]["basis"] = 20.into();
    doc["state"]["settings"]["ridge"] = (-1.0).into();
    assert!(refused(&doc).contains("ridge"), "{}", refused(&doc));
}

#[test]
fn lerobot_sets_and_bags_open_from_disk_and_from_a_link_with_their_tasks() {
    use crate::common::formats::*;
    use primos::app::action::Fetched;
    let dir = tempfile::tempdir().unwrap();
    let eps = episodes(5, 30, 3);
    let names = serde_json::json!(["a.pos", "b.pos", "c.pos"]);
    let set = dir.path().join("so101_pick");
    write_lerobot_v30(
        &set,
        &names,
        &eps,
        2,
        10,
        parquet::basic::Compression::SNAPPY,
    );
    let mut h = harness();
    h.state_mut().apply(Action::OpenPaths(vec![set.clone()]));
    // the fixture's robot_type (so101_follower) fixes its units, and is said: nothing else is
    assert!(
        says_only_units(h.state().message()),
        "{:?}",
        h.state().message()
    );
    assert_eq!(h.state().editor().dataset().unwrap().len(), 5);
    // the Demonstrations tab shows each episode's task (the message bar drawn first: the tabs
    // move down by its line)
    h.run();
    h.get_by_label("Demonstrations").click();
    h.run_steps(12);
    assert!(h.query_by_label("task").is_some());
    assert!(h.query_all_by_label("place").count() >= 2);
    // the same set fetched by a page from its meta/info.json: opened from the files it named
    let mut files = Vec::new();
    for rel in [
        "meta/info.json",
        "meta/episodes/chunk-000/file-000.parquet",
        "data/chunk-000/file-000.parquet",
        "data/chunk-000/file-001.parquet",
        "data/chunk-000/file-002.parquet",
    ] {
        files.push((rel.to_string(), std::fs::read(set.join(rel)).unwrap()));
    }
    let mut h = harness();
    h.state_mut().apply(Action::OpenFetched(Fetched {
        link: "http://lab/primos/?open=sets/so101_pick/meta/info.json".into(),
        url: "http://lab/primos/sets/so101_pick/meta/info.json".into(),
        result: Ok(Vec::new()),
        files: files.clone(),
    }));
    // the fetched metadata's robot_type fixes the units as on disk
    assert!(
        h.state()
            .message()
            .is_some_and(|m| says_only_units(Some(m))),
        "{:?}",
        h.state().message()
    );
    let ds = h.state().editor().dataset().unwrap();
    assert_eq!(ds.len(), 5);
    assert_eq!(ds.demos()[1].task(), Some("place"));
    // a file the metadata names, missing: the file named, the session kept
    let before = h.state().editor().edit_state();
    files.pop();
    h.state_mut().apply(Action::OpenFetched(Fetched {
        link: String::new(),
        url: "http://lab/primos/sets/so101_pick/meta/info.json".into(),
        result: Ok(Vec::new()),
        files,
    }));
    let msg = h.state().message().unwrap().to_string();
    assert!(
        msg.contains("so101_pick/data/chunk-000/file-002.parquet"),
        "{msg}"
    );
    assert_eq!(h.state().editor().edit_state(), before);
    // a bag on disk, picked as a file
    let bag = dir.path().join("take.mcap");
    std::fs::write(
        &bag,
        write_mcap(
            &[("/joint_states", &joint_messages(80, &["j1", "j2"], 0.0))],
            None,
        ),
    )
    .unwrap();
    h.state_mut().apply(Action::OpenPaths(vec![bag]));
    assert_eq!(h.state().message(), None);
    assert_eq!(h.state().editor().dataset().unwrap().dofs(), ["j1", "j2"]);
}

#[test]
fn units_per_dof_drive_the_arm_undo_and_stay_in_the_session() {
    use primos::robot::units::Unit;
    let dir = tempfile::tempdir().unwrap();
    let (set, urdf) = crate::common::so101_set(dir.path(), 6, 40);
    let mut h = harness();
    h.state_mut().apply(Action::OpenPaths(vec![set]));
    h.state_mut().apply(Action::OpenRobotFile {
        urdf: urdf.clone(),
        package_paths: Vec::new(),
    });
    assert_eq!(h.state().message(), None);
    // the set's robot_type fixed the units (range); taken back to radians, one DoF at a time
    assert_eq!(h.state().editor().units(), [Unit::Range; 3]);
    for dof in 0..3 {
        h.state_mut().apply(Action::SetUnit {
            dof,
            unit: Unit::Rad,
        });
    }
    // LeRobot's ranges are no radians: the mapping section opens itself and says so
    h.run_steps(4);
    assert!(
        h.query_by_label_contains("cannot be radians on 'shoulder_pan'")
            .is_some()
    );
    let before = h.state().editor().edit_state();
    for dof in 0..3 {
        h.state_mut().apply(Action::SetUnit {
            dof,
            unit: Unit::Range,
        });
    }
    assert_eq!(h.state().message(), None);
    let e = h.state().editor();
    assert_eq!(e.units(), [Unit::Range; 3]);
    // the pose: lower + (v + 100)/200·(upper − lower), the gripper's 0…100 onto 0…1.7
    let frame = e.frame_at(e.phase());
    let pose = e.robot_pose();
    let robot = e.robot();
    let on = |name: &str| pose[robot.joint(name).unwrap()];
    let expect = |v: f64, lo: f64, hi: f64| (lo + (v + 100.0) / 200.0 * (hi - lo)).clamp(lo, hi);
    assert!((on("shoulder_pan") - expect(frame[0], -1.9, 1.9)).abs() < 1e-12);
    assert!((on("elbow_flex") - expect(frame[1], -1.7, 1.6)).abs() < 1e-12);
    assert!((on("gripper") - (frame[2] / 100.0 * 1.7).clamp(0.0, 1.7)).abs() < 1e-12);
    // the limits the plots shade are the joints' in the data's units
    assert_eq!(e.dof_bounds()[0].range, Some((-100.0, 100.0)));
    // a session keeps the units; undo goes back to radians, one step per change
    let text = h.state().session_text().unwrap();
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(
        doc["state"]["units"],
        serde_json::json!(["range", "range", "range"])
    );
    let mut other = harness();
    open(&mut other, "session.json", &text);
    assert_eq!(other.state().message(), None);
    assert_eq!(other.state().editor().units(), [Unit::Range; 3]);
    assert_eq!(
        other.state().editor().robot_pose(),
        h.state().editor().robot_pose()
    );
    for _ in 0..3 {
        h.state_mut().apply(Action::Undo);
    }
    assert_eq!(h.state().editor().edit_state(), before);
    assert_eq!(h.state().editor().units(), [Unit::Rad; 3]);
}

#[test]
fn a_lerobot_robot_type_sets_the_units_and_says_so_and_units_rad_keeps_radians() {
    use primos::app::launch::native::Launch;
    use primos::robot::units::Unit;
    let dir = tempfile::tempdir().unwrap();
    let (set, urdf) = crate::common::so101_set(dir.path(), 6, 40);
    let launch = |units: Option<&str>| Launch {
        files: vec![set.clone()],
        urdf: Some(urdf.clone()),
        units: units.map(str::to_string),
        ..Launch::default()
    };
    // by default: the convention of so101_follower, said in the message bar, no warning
    let mut h = harness();
    h.state_mut().apply_launch(&launch(None));
    let said = h.state().message().unwrap_or_default().to_string();
    assert!(
        said.starts_with(
            "units from robot_type so101_follower: range (−100…100 onto the joint's limits"
        ),
        "{said}"
    );
    assert!(said.contains("--units rad to keep radians"), "{said}");
    assert_eq!(h.state().editor().units(), [Unit::Range; 3]);
    h.run_steps(4);
    assert!(h.query_by_label_contains("cannot be radians").is_none());
    // the limits shaded are the joints' in the data's units: −100…100 for the body
    assert_eq!(
        h.state().editor().dof_bounds()[0].range,
        Some((-100.0, 100.0))
    );
    // --units rad: taken as radians, which they cannot be; the mapping opens to say so unasked
    let mut h = harness();
    h.state_mut().apply_launch(&launch(Some("rad")));
    assert_eq!(h.state().editor().units(), [Unit::Rad; 3]);
    let said = h.state().message().unwrap_or_default().to_string();
    assert!(said.contains("--units rad"), "{said}");
    h.run_steps(4);
    assert!(
        h.query_by_label_contains("cannot be radians on 'shoulder_pan'")
            .is_some(),
        "the Joint mapping section is open"
    );
}

#[test]
fn the_editor_reads_the_feature_and_episodes_it_was_launched_with() {
    use crate::common::formats::*;
    use primos::app::launch::native::Launch;
    let dir = tempfile::tempdir().unwrap();
    let eps = episodes(5, 30, 3);
    let set = dir.path().join("set");
    write_lerobot_v30(
        &set,
        &serde_json::json!(["a", "b", "c"]),
        &eps,
        2,
        10,
        parquet::basic::Compression::SNAPPY,
    );
    let mut h = harness();
    h.state_mut().apply_launch(&Launch {
        files: vec![set.clone()],
        read_options: primos::io::ReadOptions {
            lerobot_key: Some("action".into()),
            episodes: Some(primos::io::EpisodeSet::parse("1-3").unwrap()),
            ..Default::default()
        },
        ..Launch::default()
    });
    // the fixture's robot_type (so101_follower) fixes its units, and is said: nothing else is
    assert!(
        says_only_units(h.state().message()),
        "{:?}",
        h.state().message()
    );
    let ds = h.state().editor().dataset().unwrap();
    assert_eq!(ds.len(), 3);
    assert_eq!(ds.demos()[0].name(), "episode_000001");
    assert_eq!(ds.demos()[0].q()[(4, 1)], f64::from(eps[1].action()[4][1]));
    // a feature the set does not have: the features it has, in the message, the session kept
    let before = h.state().editor().edit_state();
    h.state_mut().apply_launch(&Launch {
        files: vec![set],
        read_options: primos::io::ReadOptions {
            lerobot_key: Some("effort".into()),
            ..Default::default()
        },
        ..Launch::default()
    });
    let msg = h.state().message().unwrap().to_string();
    assert!(
        msg.contains("no float vector feature 'effort'")
            && msg.contains("action, observation.state"),
        "{msg}"
    );
    assert_eq!(h.state().editor().edit_state(), before);
}

#[test]
fn a_session_saves_over_the_file_it_was_opened_from_never_over_its_demonstrations() {
    let data = tempfile::tempdir().unwrap();
    crate::common::write_demos(data.path(), 4);
    let place = tempfile::tempdir().unwrap();
    let session = place.path().join("reach.session.json");
    let mut h = harness();
    let app = h.state_mut();
    app.apply(Action::OpenPaths(vec![data.path().to_path_buf()]));
    assert_eq!(app.message(), None);
    app.save_session_to(&session).unwrap();
    // a demonstration file in use is never replaced, and stays as it was
    let demo = data.path().join("demo_000.csv");
    let before = std::fs::read(&demo).unwrap();
    let refused = app.save_session_to(&demo).unwrap_err().to_string();
    assert!(
        refused.contains("is the input") && refused.contains("demo_000.csv"),
        "{refused}"
    );
    assert_eq!(std::fs::read(&demo).unwrap(), before);
    // the session opened from its file, edited and saved back to it: the ordinary Save
    app.apply(Action::OpenPaths(vec![session.clone()]));
    assert_eq!(app.message(), None);
    app.apply(Action::SetSlider {
        component: 0,
        value: 1.3,
    });
    app.save_session_to(&session).unwrap();
    let saved = std::fs::read_to_string(&session).unwrap();
    assert_eq!(saved, app.session_text_in(Some(place.path())).unwrap());
    assert!(saved.contains("1.3"), "the edit is in the file");
    // written atomically: nothing left beside it
    let names: Vec<String> = std::fs::read_dir(place.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["reach.session.json"]);
    // its data came with the session file: a demonstration file it once came from is no
    // longer in use
    app.save_session_to(&demo).unwrap();
}

/// What the editor says after opening the LeRobot fixture, whose robot_type fixes its units:
/// nothing, or those units alone.
fn says_only_units(message: Option<&str>) -> bool {
    message
        .is_none_or(|m| m.starts_with("units from robot_type so101_follower:") && !m.contains('\n'))
}
