//! `primos predict` and `eval --predict-loo` (SPEC §13, partial observation): the duration of a
//! movement made by the model at a duration of the grid is found exactly from its first half, the
//! rest predicted; a subset of DoFs conditions on those only; the leave-one-out equals refitting
//! every fold from scratch and predicting by hand; bad observations are refused in words.

use std::path::Path;

use nalgebra::DMatrix;
use primos::io::{model_to_json, parse_trajectories};
use primos::math::basis::phases;
use primos::math::prediction::{Observation, default_grid, predict};
use primos::math::{Dataset, FitParams, ProPrimos};

use crate::common::{primos, stderr, stdout, write_demos};

fn params() -> FitParams {
    FitParams::new(8, None, 1e-6).unwrap()
}

/// The model of `write_demos`' family, written to `dir/model.json`.
fn model_in(dir: &Path) -> ProPrimos {
    let data = tempfile::tempdir().unwrap();
    write_demos(data.path(), 7);
    let ds = primos::io::files::load_dataset(
        &[data.path().to_path_buf()],
        None,
        &primos::io::files::Inputs::new(),
    )
    .unwrap();
    let m = ProPrimos::fit(&ds, &params(), 3).unwrap();
    std::fs::write(dir.join("model.json"), model_to_json(&m).unwrap()).unwrap();
    m
}

/// The model's movement for α over `duration`, sampled at 40 frames from t = 2, as a CSV file;
/// the first `seen` frames written.
fn write_take(
    m: &ProPrimos,
    alpha: &[f64],
    duration: f64,
    seen: usize,
    file: &Path,
) -> DMatrix<f64> {
    let t: Vec<f64> = (0..40).map(|k| 2.0 + duration * k as f64 / 39.0).collect();
    let synth = m.synthesizer(&phases(&t));
    let q = synth
        .trajectory(
            &m.weights(&nalgebra::DVector::from_column_slice(alpha))
                .unwrap(),
        )
        .unwrap();
    let mut text = format!("t,{}\n", m.dofs().join(","));
    for (k, tk) in t.iter().enumerate().take(seen) {
        let row: Vec<String> = q.row(k).iter().map(|v| v.to_string()).collect();
        text.push_str(&format!("{tk},{}\n", row.join(",")));
    }
    std::fs::write(file, text).unwrap();
    q
}

#[test]
fn the_duration_is_found_on_the_grid_and_the_rest_predicted() {
    let dir = tempfile::tempdir().unwrap();
    let m = model_in(dir.path());
    let grid = default_grid(m.duration()).unwrap();
    let truth = grid[25];
    let alpha =
        m.alpha_distribution().mean.clone() + nalgebra::DVector::from_vec(vec![0.3, -0.1, 0.05]);
    let take = dir.path().join("take.csv");
    let q = write_take(&m, alpha.as_slice(), truth, 20, &take);
    let out = dir.path().join("p.json");
    let p = |s: &Path| s.to_str().unwrap().to_string();
    let o = primos(&[
        "predict",
        &p(&dir.path().join("model.json")),
        "--observed",
        &p(&take),
        "--noise",
        "1e-8",
        "--steps",
        "40",
        "--count",
        "3",
        "-o",
        &p(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = parse_trajectories("p", &std::fs::read(&out).unwrap()).unwrap();
    let report = t.prediction.as_ref().expect("a prediction member");
    assert_eq!(report.duration, truth);
    assert_eq!(report.observed_frames, 20);
    // durations shorter than the half seen are skipped
    let seen = truth * 19.0 / 39.0;
    let first = grid.iter().copied().find(|&d| d >= seen).unwrap();
    assert_eq!(report.log_likelihood[0][0], first);
    let names: Vec<&str> = t.trajectories.iter().map(|x| x.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "prediction",
            "prediction_std",
            "sample_0",
            "sample_1",
            "sample_2"
        ]
    );
    assert!((t.t[0] - 2.0).abs() < 1e-12 && (t.t[39] - 2.0 - truth).abs() < 1e-12);
    // the whole movement, the unseen half too, from its first half
    let got = &t.trajectories[0].q;
    assert!((got - &q).abs().max() < 1e-4, "{}", (got - &q).abs().max());
    assert_eq!(
        t.trajectories[1].q,
        *t.trajectories[0].std.as_ref().unwrap()
    );
    // α against the library's prediction
    let y = q.rows(0, 20).into_owned();
    let times: Vec<f64> = (0..20).map(|k| 2.0 + truth * k as f64 / 39.0).collect();
    let dofs: Vec<usize> = (0..m.dofs().len()).collect();
    let obs = Observation {
        t: &times,
        y: &y,
        dofs: &dofs,
    };
    let lib = predict(&m, m.alpha_distribution(), &obs, 1e-8, &grid).unwrap();
    assert!(
        (t.trajectories[0].alpha.as_ref().unwrap() - &lib.alpha.mean)
            .abs()
            .max()
            < 1e-9
    );
    // one DoF seen: conditioned on it only, still the same duration
    let o = primos(&[
        "predict",
        &p(&dir.path().join("model.json")),
        "--observed",
        &p(&take),
        "--observed-dofs",
        "elbow",
        "--noise",
        "1e-8",
        "-o",
        &p(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = parse_trajectories("p", &std::fs::read(&out).unwrap()).unwrap();
    assert_eq!(t.prediction.unwrap().duration, truth);
}

#[test]
fn bad_observations_are_said_in_words() {
    let dir = tempfile::tempdir().unwrap();
    let m = model_in(dir.path());
    let model = dir.path().join("model.json");
    let out = dir.path().join("p.json");
    let take = dir.path().join("take.csv");
    write_take(
        &m,
        m.alpha_distribution().mean.as_slice(),
        m.duration(),
        30,
        &take,
    );
    let run = |extra: &[&str]| {
        let mut args = vec![
            "predict",
            model.to_str().unwrap(),
            "--observed",
            take.to_str().unwrap(),
        ];
        args.extend(extra);
        args.extend(["-o", out.to_str().unwrap()]);
        let o = primos(&args);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        stderr(&o)
    };
    let e = run(&["--durations", "0.01:0.05:5"]);
    assert!(e.contains("is shorter than the"), "{e}");
    let e = run(&["--observed-dofs", "knee"]);
    assert!(e.contains("'knee' is not a DoF of the model"), "{e}");
    let e = run(&["--durations", "2:1:5"]);
    assert!(e.contains("is not LO:HI:N"), "{e}");
    // a count past the bound: refused at once, in words (10⁷ hung, 10⁹ aborted, u64::MAX panicked)
    for n in ["10001", "1000000000", "18446744073709551615"] {
        let started = std::time::Instant::now();
        let e = run(&["--durations", &format!("1:2:{n}")]);
        assert!(e.contains("a count from 1 to 10000"), "{e}");
        assert!(started.elapsed() < std::time::Duration::from_secs(10));
    }
    std::fs::write(&take, "t,shoulder\n0,1\n0.1,2\n").unwrap();
    let e = run(&[]);
    assert!(e.contains("it has no DoF 'elbow'"), "{e}");
}

#[test]
fn the_prediction_leave_one_out_equals_refitting_every_fold() {
    let dir = tempfile::tempdir().unwrap();
    write_demos(dir.path(), 6);
    let o = primos(&[
        "eval",
        dir.path().to_str().unwrap(),
        "--basis",
        "8",
        "--components",
        "1,3",
        "--predict-loo",
        "0.3,0.6",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let rows = doc["predict_loo"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    let ds = primos::io::files::load_dataset(
        &[dir.path().to_path_buf()],
        None,
        &primos::io::files::Inputs::new(),
    )
    .unwrap();
    let std = ds.value_std();
    for row in rows {
        let nc = row["components"].as_u64().unwrap() as usize;
        let f = row["observed"].as_f64().unwrap();
        let (mut err, mut mean_err, mut count, mut dur) = (0.0, 0.0, 0usize, 0.0);
        for i in 0..ds.len() {
            let rest: Vec<_> = (0..ds.len())
                .filter(|&k| k != i)
                .map(|k| ds.demos()[k].clone())
                .collect();
            let sub = Dataset::new(ds.dofs().to_vec(), rest).unwrap();
            let fold = ProPrimos::fit(&sub, &params(), nc).unwrap();
            let demo = &ds.demos()[i];
            let seen = (f * demo.frames() as f64).ceil() as usize;
            let y = demo.q().rows(0, seen).into_owned();
            let obs = Observation {
                t: &demo.t()[..seen],
                y: &y,
                dofs: &[0, 1],
            };
            let grid = default_grid(sub.mean_duration()).unwrap();
            let p = predict(&fold, fold.alpha_distribution(), &obs, 1e-4, &grid).unwrap();
            dur += (p.duration - demo.duration()).abs() / demo.duration() / ds.len() as f64;
            let z: Vec<f64> = demo.t()[seen..]
                .iter()
                .map(|&t| ((t - demo.t()[0]) / p.duration).clamp(0.0, 1.0))
                .collect();
            let phi = fold.basis().matrix(&z);
            let n = phi.ncols();
            let w = fold.weights(&p.alpha.mean).unwrap();
            let truth = demo.q().rows(seen, demo.frames() - seen).into_owned();
            err += (&phi * DMatrix::from_column_slice(n, 2, w.as_slice()) - &truth).norm_squared();
            let w0 = fold.mean_weights();
            mean_err +=
                (&phi * DMatrix::from_column_slice(n, 2, w0.as_slice()) - &truth).norm_squared();
            count += truth.len();
        }
        let close = |a: f64, b: f64| (a - b).abs() < 1e-7 * b.abs().max(1e-3);
        let got = |k: &str| row[k].as_f64().unwrap();
        assert!(
            close(got("nrmse"), (err / count as f64).sqrt() / std),
            "{row}"
        );
        assert!(
            close(got("mean_nrmse"), (mean_err / count as f64).sqrt() / std),
            "{row}"
        );
        assert!(close(got("duration_error"), dur), "{row} vs {dur}");
    }
}

#[test]
fn experiment_draws_the_prediction_against_the_fraction_seen() {
    let dir = tempfile::tempdir().unwrap();
    write_demos(dir.path(), 6);
    let out = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let o = primos(&[
        "experiment",
        d,
        "--basis",
        "8",
        "--max-components",
        "3",
        "--cpca-basis",
        "5",
        "--predict-fractions",
        "0.3,0.6",
        "--out",
        out.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.path().join("experiment.json")).unwrap())
            .unwrap();
    // n_c 1, 3 and 5 asked by default: 5 is past the curve's 3
    let e = primos(&[
        "eval",
        d,
        "--basis",
        "8",
        "--components",
        "1,3",
        "--predict-loo",
        "0.3,0.6",
    ]);
    assert!(e.status.success(), "{}", stderr(&e));
    let eval: serde_json::Value = serde_json::from_str(&stdout(&e)).unwrap();
    assert_eq!(doc["predict_loo"], eval["predict_loo"]);
    assert_eq!(doc["predict_loo"].as_array().unwrap().len(), 4);
    let svg = std::fs::read_to_string(out.path().join("prediction.svg")).unwrap();
    for label in [
        "prediction, n_c = 3",
        "mean movement, n_c = 1",
        "duration error",
    ] {
        assert!(svg.contains(label), "{label} drawn");
    }
    assert!(out.path().join("prediction.png").is_file());
    // --no-loo: no prediction curve either
    let out2 = tempfile::tempdir().unwrap();
    let o = primos(&[
        "experiment",
        d,
        "--basis",
        "8",
        "--max-components",
        "2",
        "--cpca-basis",
        "5",
        "--no-loo",
        "--out",
        out2.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!out2.path().join("prediction.svg").exists());
}

/// A reach of the pouring model on the Panda at a duration of the grid: the hand's positions
/// (forward kinematics) over its first 60 % are enough to find the duration, and the joints
/// predicted over the whole movement follow the truth.
#[test]
fn the_hand_seen_is_enough_to_find_the_duration_through_the_kinematics() {
    const URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/panda_primitive.urdf");
    let dir = tempfile::tempdir().unwrap();
    let ds = primos::math::synthetic::pouring_dataset(9).unwrap();
    let m = ProPrimos::fit(&ds, &FitParams::default(), 3).unwrap();
    std::fs::write(dir.path().join("model.json"), model_to_json(&m).unwrap()).unwrap();
    let robot =
        primos::robot::load_urdf_kinematics(Path::new(URDF), &primos::io::files::Inputs::new())
            .unwrap();
    let mapping = primos::robot::mapping::map_dofs(m.dofs(), &robot);
    assert!(mapping.iter().all(Option::is_some));
    // α at 0.8σ of each component, 4.4 s (grid 2:6:21), 30 frames over its first 60 %
    let sd = m.alpha_distribution().cov.diagonal().map(f64::sqrt);
    let alpha = &m.alpha_distribution().mean + sd * 0.8;
    let truth = 4.4;
    let t: Vec<f64> = (0..30)
        .map(|k| 1.0 + k as f64 * 0.6 * truth / 29.0)
        .collect();
    let z: Vec<f64> = t.iter().map(|tk| (tk - 1.0) / truth).collect();
    let q = m
        .synthesizer(&z)
        .trajectory(&m.weights(&alpha).unwrap())
        .unwrap();
    let configs: Vec<Vec<f64>> = (0..q.nrows())
        .map(|k| {
            let frame: Vec<f64> = q.row(k).iter().copied().collect();
            primos::robot::mapping::pose_from_frame(&robot, &mapping, &frame)
        })
        .collect();
    let hand = robot.link_path(robot.end_effector(), &configs);
    let mut text = String::from("t,x,y,z\n");
    for (tk, p) in t.iter().zip(&hand) {
        text.push_str(&format!("{tk},{},{},{}\n", p.x, p.y, p.z));
    }
    std::fs::write(dir.path().join("hand.csv"), text).unwrap();
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let out = dir.path().join("p.json");
    let o = primos(&[
        "predict",
        &s(&dir.path().join("model.json")),
        "--observed-ee",
        &s(&dir.path().join("hand.csv")),
        "--urdf",
        URDF,
        "--durations",
        "2:6:21",
        "--noise",
        "1e-8",
        "--steps",
        "11",
        "-o",
        &s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc = parse_trajectories("p", &std::fs::read(&out).unwrap()).unwrap();
    let report = doc.prediction.as_ref().unwrap();
    assert!(
        (report.duration - truth).abs() < 1e-9,
        "{}",
        report.duration
    );
    assert_eq!(report.observed_frames, 30);
    assert_eq!(
        report.log_likelihood.len(),
        21 - 4,
        "durations under 2.64 s skipped"
    );
    // the whole movement, the unseen 40 % too, within 1 mrad of the truth
    let whole: Vec<f64> = (0..11).map(|k| k as f64 / 10.0).collect();
    let want = m
        .synthesizer(&whole)
        .trajectory(&m.weights(&alpha).unwrap())
        .unwrap();
    let got = &doc.trajectories[0];
    assert_eq!(got.name, "prediction");
    assert!(
        (&got.q - &want).abs().max() < 1e-3,
        "{}",
        (&got.q - &want).abs().max()
    );
    // without --urdf, or with a file lacking z: said in words
    let o = primos(&[
        "predict",
        &s(&dir.path().join("model.json")),
        "--observed-ee",
        &s(&dir.path().join("hand.csv")),
        "-o",
        &s(&out),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--urdf"), "{}", stderr(&o));
    std::fs::write(dir.path().join("xy.csv"), "t,x,y\n0,0.1,0.2\n0.1,0.1,0.2\n").unwrap();
    let o = primos(&[
        "predict",
        &s(&dir.path().join("model.json")),
        "--observed-ee",
        &s(&dir.path().join("xy.csv")),
        "--urdf",
        URDF,
        "-o",
        &s(&dir.path().join("q.json")),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("no column 'z'"), "{}", stderr(&o));
}

/// A take far longer than the others: its fold's grid (twice their mean duration at most)
/// cannot hold what is seen of it. `eval --predict-loo` names it and says what to do;
/// `experiment` says so and draws the rest.
#[test]
fn a_take_too_long_for_its_folds_grid_is_named() {
    let dir = tempfile::tempdir().unwrap();
    write_demos(dir.path(), 5);
    // demo_001 at 10× its time scale
    let file = dir.path().join("demo_001.csv");
    let text = std::fs::read_to_string(&file).unwrap();
    let mut slow = String::from("t,shoulder,elbow\n");
    for line in text.lines().skip(1) {
        let (t, rest) = line.split_once(',').unwrap();
        slow.push_str(&format!("{},{rest}\n", t.parse::<f64>().unwrap() * 10.0));
    }
    std::fs::write(&file, slow).unwrap();
    let d = dir.path().to_str().unwrap();
    let o = primos(&[
        "eval",
        d,
        "--basis",
        "8",
        "--components",
        "2",
        "--predict-loo",
        "0.5",
    ]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("demo_001") && e.contains("first 50 %"), "{e}");
    assert!(e.contains("--exclude"), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    let out = tempfile::tempdir().unwrap();
    let o = primos(&[
        "experiment",
        d,
        "--basis",
        "8",
        "--max-components",
        "2",
        "--cpca-basis",
        "5",
        "--out",
        out.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("no prediction curve"), "{}", stderr(&o));
    assert!(out.path().join("fig3.svg").is_file());
    assert!(!out.path().join("prediction.svg").exists());
}
