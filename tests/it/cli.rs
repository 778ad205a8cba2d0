//! The command line of SPEC §8, run as a user would: exit codes, JSON outputs, error messages.

use crate::common;

use crate::common::{primos, stderr, stdout, write_demos};
use primos::io::{parse_model, parse_trajectories};

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

#[test]
fn eval_prints_the_spec_report() {
    let dir = tempfile::tempdir().unwrap();
    write_demos(dir.path(), 6);
    let d = dir.path().to_str().unwrap();
    let out = primos(&[
        "eval",
        d,
        "--basis",
        "8",
        "--loo",
        "--cpca-latent",
        "1,2,3",
        "--cpca-basis",
        "4,6",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&stdout(&out));
    assert_eq!(v["demos"], 6);
    assert_eq!(v["dofs"], 2);
    assert_eq!(v["frames"], (0..6).map(|i| 30 + 5 * i).sum::<usize>());
    assert_eq!(v["basis"], 8);
    assert_eq!(v["promp"]["params"], 16);
    let comps: Vec<u64> = v["primos"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["components"].as_u64().unwrap())
        .collect();
    assert_eq!(comps, vec![1, 2, 3, 5, 8, 10]);
    assert!(v["primos"][0]["loo_nrmse"].is_f64());
    // k = 3 > d = 2 is left out of the grid
    assert_eq!(v["cpca"].as_array().unwrap().len(), 4);
    assert_eq!(v["cpca"][3]["params"], 12);
    // without --loo the field is null
    let out = primos(&["eval", d, "--components", "2"]);
    let v = json(&stdout(&out));
    assert!(v["primos"][0]["loo_nrmse"].is_null());
    assert_eq!(v["cpca"], serde_json::json!([]));
}

#[test]
fn fit_then_sample_mean_alpha_samples_and_via() {
    let dir = tempfile::tempdir().unwrap();
    write_demos(dir.path(), 8);
    let d = dir.path().to_str().unwrap();
    let model = dir.path().join("model.json");
    let m = model.to_str().unwrap();
    let out = primos(&["fit", d, "--components", "3", "--basis", "10", "-o", m]);
    assert!(out.status.success(), "{}", stderr(&out));
    let parsed = parse_model("model.json", &std::fs::read(&model).unwrap()).unwrap();
    assert_eq!(parsed.component_count(), 3);

    let traj = dir.path().join("t.json");
    let t = traj.to_str().unwrap();
    let read = || parse_trajectories("t.json", &std::fs::read(&traj).unwrap()).unwrap();

    assert!(
        primos(&["sample", m, "--steps", "11", "--duration", "2", "-o", t])
            .status
            .success()
    );
    let mean = read();
    assert_eq!(mean.t.len(), 11);
    assert_eq!(mean.t[10], 2.0);
    assert_eq!(mean.trajectories.len(), 1);
    assert_eq!(mean.trajectories[0].name, "mean");

    assert!(
        primos(&["sample", m, "--alpha", "-1,0.5,0", "-o", t])
            .status
            .success()
    );
    let a = read();
    assert_eq!(
        a.trajectories[0].alpha.as_ref().unwrap().as_slice(),
        &[-1.0, 0.5, 0.0]
    );
    assert_eq!(a.t.len(), 100);

    assert!(
        primos(&["sample", m, "--count", "4", "--seed", "9", "-o", t])
            .status
            .success()
    );
    let s1 = read();
    assert!(
        primos(&["sample", m, "--count", "4", "--seed", "9", "-o", t])
            .status
            .success()
    );
    let s2 = read();
    assert_eq!(s1, s2);
    assert_eq!(s1.trajectories.len(), 4);
    assert_ne!(s1.trajectories[0].q, s1.trajectories[1].q);

    let out = primos(&[
        "sample",
        m,
        "--via",
        "z=0.5,elbow=0.25,var=1e-8",
        "--steps",
        "101",
        "-o",
        t,
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = read();
    let elbow = v.trajectories[0].q[(50, 1)];
    assert!(
        (elbow - 0.25).abs() < 1e-3,
        "elbow at the via-point: {elbow}"
    );
}

#[test]
fn bad_input_exits_2_with_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "t,a\n0,1\n1,oops\n").unwrap();
    let out = primos(&["eval", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let e = stderr(&out);
    assert!(
        e.contains("bad.csv: line 3, column 2: 'oops' in column 'a' is not a number"),
        "{e}"
    );

    let out = primos(&["eval", dir.path().join("missing.csv").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("missing.csv: cannot read it"));

    let model = dir.path().join("m.json");
    std::fs::write(&model, r#"{"format":"primos.model","version":99}"#).unwrap();
    let out = primos(&["sample", model.to_str().unwrap(), "-o", "/dev/null"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("newer than this primos reads"),
        "{}",
        stderr(&out)
    );

    // usage errors are exit 2 as well
    assert_eq!(primos(&["eval"]).status.code(), Some(2));
    assert_eq!(
        primos(&["eval", "x", "--basis", "zero"]).status.code(),
        Some(2)
    );
}

#[test]
fn via_and_alpha_errors_are_plain_words() {
    let dir = tempfile::tempdir().unwrap();
    write_demos(dir.path(), 5);
    let model = dir.path().join("model.json");
    let m = model.to_str().unwrap();
    assert!(
        primos(&[
            "fit",
            dir.path().to_str().unwrap(),
            "--components",
            "2",
            "-o",
            m
        ])
        .status
        .success()
    );
    let out = primos(&["sample", m, "--via", "z=0.5,knee=1", "-o", "/dev/null"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("'knee' is not a DoF of the model (DoFs: shoulder, elbow)"),
        "{}",
        stderr(&out)
    );
    let out = primos(&["sample", m, "--alpha", "1,2,3", "-o", "/dev/null"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("expected 2 values"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn help_explains_every_command() {
    let out = primos(&["--help"]);
    assert!(out.status.success());
    let h = stdout(&out);
    for cmd in ["eval", "fit", "sample", "experiment", "figures"] {
        assert!(h.contains(cmd), "{h}");
    }
    let out = primos(&["sample", "--help"]);
    let h = stdout(&out);
    assert!(h.contains("--via") && h.contains("--seed") && h.contains("--duration"));
}

#[test]
fn experiment_writes_json_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    write_demos(dir.path(), 6);
    let out_dir = dir.path().join("out");
    let out = primos(&[
        "experiment",
        dir.path().to_str().unwrap(),
        "--basis",
        "8",
        "--cpca-basis",
        "3,5",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&std::fs::read_to_string(out_dir.join("experiment.json")).unwrap());
    assert_eq!(v["evaluation"]["cpca"].as_array().unwrap().len(), 4);
    assert!(!v["cpca_front"].as_array().unwrap().is_empty());
    let svg = std::fs::read_to_string(out_dir.join("fig3.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("PriMos") && svg.contains("CPCA"));
    let png = std::fs::read(out_dir.join("fig3.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    assert!(out_dir.join("components.png").is_file());
}

#[test]
fn experiment_draws_and_compares_the_papers_points() {
    let dir = tempfile::tempdir().unwrap();
    write_demos(dir.path(), 6);
    let out_dir = dir.path().join("out");
    let d = dir.path().to_str().unwrap();
    let o = out_dir.to_str().unwrap();
    let out = primos(&[
        "experiment",
        d,
        "--basis",
        "8",
        "--cpca-basis",
        "3",
        "--no-loo",
        "--reference",
        "paper-fig3b",
        "--out",
        o,
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&std::fs::read_to_string(out_dir.join("experiment.json")).unwrap());
    let rows = v["reference"]["rows"].as_array().unwrap();
    assert_eq!(v["reference"]["reference"], "paper-fig3b");
    assert_eq!(rows.len(), 8);
    assert_eq!(rows[7]["primos_reference"], 18);
    // "here": the fewest PriMos components on the curve with NRMSE ≤ the row's, by hand
    let curve: Vec<(u64, f64)> = v["evaluation"]["primos"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| (r["params"].as_u64().unwrap(), r["nrmse"].as_f64().unwrap()))
        .collect();
    for r in rows {
        let e = r["nrmse"].as_f64().unwrap();
        let fewest = curve.iter().filter(|p| p.1 <= e).map(|p| p.0).min();
        assert_eq!(r["primos"].as_u64(), fewest, "{r}");
    }
    let svg = std::fs::read_to_string(out_dir.join("fig3.svg")).unwrap();
    assert!(svg.contains("PriMos, paper-fig3b") && svg.contains("CPCA, paper-fig3b"));
    let bad = primos(&["experiment", d, "--reference", "fig9", "--out", o]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("paper-fig3b"), "{}", stderr(&bad));
}

#[test]
fn standardize_equals_evaluating_standardised_files() {
    let dir = tempfile::tempdir().unwrap();
    write_demos(dir.path(), 5);
    // the same demonstrations standardised here, per DoF over every file
    let files: Vec<Vec<Vec<f64>>> = (0..5)
        .map(|i| {
            std::fs::read_to_string(dir.path().join(format!("demo_{i:03}.csv")))
                .unwrap()
                .lines()
                .skip(1)
                .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
                .collect()
        })
        .collect();
    let all: Vec<&Vec<f64>> = files.iter().flatten().collect();
    let n = all.len() as f64;
    let stats: Vec<(f64, f64)> = (1..3)
        .map(|j| {
            let m = all.iter().map(|r| r[j]).sum::<f64>() / n;
            let v = all.iter().map(|r| (r[j] - m).powi(2)).sum::<f64>() / n;
            (m, v.sqrt())
        })
        .collect();
    let std_dir = dir.path().join("standardised");
    std::fs::create_dir(&std_dir).unwrap();
    for (i, rows) in files.iter().enumerate() {
        let mut text = String::from("t,shoulder,elbow\n");
        for r in rows {
            let z = |j: usize| (r[j] - stats[j - 1].0) / stats[j - 1].1;
            text.push_str(&format!("{},{},{}\n", r[0], z(1), z(2)));
        }
        std::fs::write(std_dir.join(format!("demo_{i:03}.csv")), text).unwrap();
    }
    let eval = |args: &[&str]| json(&stdout(&primos(args)));
    let flag = eval(&[
        "eval",
        dir.path().to_str().unwrap(),
        "--basis",
        "6",
        "--standardize",
    ]);
    let files = eval(&["eval", std_dir.to_str().unwrap(), "--basis", "6"]);
    let plain = eval(&["eval", dir.path().to_str().unwrap(), "--basis", "6"]);
    let close = |a: &serde_json::Value, b: &serde_json::Value| {
        (a.as_f64().unwrap() - b.as_f64().unwrap()).abs() < 1e-9
    };
    assert!(close(&flag["promp"]["nrmse"], &files["promp"]["nrmse"]));
    for (a, b) in flag["primos"]
        .as_array()
        .unwrap()
        .iter()
        .zip(files["primos"].as_array().unwrap())
    {
        assert!(close(&a["nrmse"], &b["nrmse"]), "{a} {b}");
    }
    assert!(!close(
        &flag["primos"][0]["nrmse"],
        &plain["primos"][0]["nrmse"]
    ));
}

#[test]
fn nrmse_per_dof_is_a_choice_and_pooled_stays_the_spec_output() {
    let dir = tempfile::tempdir().unwrap();
    write_demos(dir.path(), 5);
    let d = dir.path().to_str().unwrap();
    let eval = |args: &[&str]| json(&stdout(&primos(args)));
    let pooled = eval(&[
        "eval",
        d,
        "--basis",
        "6",
        "--loo",
        "--cpca-latent",
        "1",
        "--cpca-basis",
        "4",
    ]);
    assert!(
        pooled.get("nrmse").is_none(),
        "the SPEC's output has no such field"
    );
    let per_dof = eval(&[
        "eval",
        d,
        "--basis",
        "6",
        "--loo",
        "--cpca-latent",
        "1",
        "--cpca-basis",
        "4",
        "--nrmse",
        "per-dof",
    ]);
    assert_eq!(per_dof["nrmse"], "per-dof");
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    assert_ne!(
        f(&per_dof["primos"][0]["nrmse"]),
        f(&pooled["primos"][0]["nrmse"])
    );
    assert!(per_dof["primos"][0]["loo_nrmse"].as_f64().is_some());
    assert!(per_dof["cpca"][0]["nrmse"].as_f64().is_some());
    // with one DoF the two measures are one
    let one = |how: &str| {
        eval(&[
            "eval",
            d,
            "--basis",
            "6",
            "--columns",
            "elbow",
            "--loo",
            "--nrmse",
            how,
        ])
    };
    let (a, b) = (one("pooled"), one("per-dof"));
    for key in ["nrmse", "loo_nrmse"] {
        assert!(
            (f(&a["primos"][1][key]) - f(&b["primos"][1][key])).abs() < 1e-12,
            "{key}"
        );
    }
    assert!((f(&a["promp"]["nrmse"]) - f(&b["promp"]["nrmse"])).abs() < 1e-12);
    let bad = primos(&["eval", d, "--nrmse", "median"]);
    assert_eq!(bad.status.code(), Some(2));
    // --resample: every demonstration on T frames
    let r = eval(&["eval", d, "--basis", "6", "--resample", "20"]);
    assert_eq!(r["frames"], 5 * 20);
    let bad = primos(&["eval", d, "--resample", "1"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("--resample 1"), "{}", stderr(&bad));
}

#[test]
fn the_subspace_bound_is_asked_for_and_stays_below_primos() {
    let dir = tempfile::tempdir().unwrap();
    write_demos(dir.path(), 6);
    let d = dir.path().to_str().unwrap();
    let plain = json(&stdout(&primos(&["eval", d, "--basis", "6"])));
    assert!(plain["primos"][0].get("bound").is_none());
    let out = primos(&[
        "eval",
        d,
        "--basis",
        "6",
        "--resample",
        "30",
        "--components",
        "1,2,5",
        "--bound",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&stdout(&out));
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    let rows = v["primos"].as_array().unwrap();
    for r in rows {
        assert!(f(&r["bound"]) <= f(&r["nrmse"]) + 1e-9, "{r}");
    }
    assert!(f(&rows[0]["bound"]) > 0.0 && f(&rows[0]["bound"]) >= f(&rows[2]["bound"]));
    // six takes: five directions about their mean say everything
    assert_eq!(f(&rows[2]["bound"]), 0.0, "{}", rows[2]);
    let grid = primos(&[
        "eval",
        d,
        "--components",
        "1",
        "--bound",
        "--bound-grid",
        "1",
    ]);
    assert_eq!(grid.status.code(), Some(2));
    assert!(stderr(&grid).contains("--bound-grid"), "{}", stderr(&grid));
    let alone = primos(&["eval", d, "--bound-grid", "50"]);
    assert_eq!(alone.status.code(), Some(2), "--bound-grid needs --bound");
    let bad = primos(&["eval", d, "--bound", "--nrmse", "per-dof"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("pooled"), "{}", stderr(&bad));
    let out_dir = dir.path().join("out");
    let o = primos(&[
        "experiment",
        d,
        "--basis",
        "6",
        "--no-loo",
        "--bound",
        "--cpca-basis",
        "3",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc = std::fs::read_to_string(out_dir.join("experiment.json")).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&doc).unwrap();
    assert!(doc["evaluation"]["primos"][0]["bound"].as_f64().is_some());
    let svg = std::fs::read_to_string(out_dir.join("fig3.svg")).unwrap();
    assert!(svg.contains("least NRMSE of any n_c-movement model"));
}

#[test]
fn one_cpca_width_is_a_choice_written_in_the_output() {
    let dir = tempfile::tempdir().unwrap();
    write_demos(dir.path(), 5);
    let d = dir.path().to_str().unwrap();
    let eval = |extra: &[&str]| {
        let mut args = vec!["eval", d, "--cpca-latent", "1,2", "--cpca-basis", "4,8"];
        args.extend(extra);
        let out = primos(&args);
        assert!(out.status.success(), "{}", stderr(&out));
        json(&stdout(&out))
    };
    let rule = eval(&[]);
    assert!(rule.get("cpca_width").is_none());
    let fixed = eval(&["--cpca-width", "0.003"]);
    assert_eq!(fixed["cpca_width"], 0.003);
    assert_ne!(rule["cpca"], fixed["cpca"]);
    assert_eq!(
        rule["primos"], fixed["primos"],
        "PriMos keeps its own basis"
    );
    let bad = primos(&[
        "eval",
        d,
        "--cpca-latent",
        "1",
        "--cpca-basis",
        "4",
        "--cpca-width",
        "-1",
    ]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn fig3_on_the_papers_axes_cuts_off_what_lies_beyond() {
    let dir = tempfile::tempdir().unwrap();
    write_demos(dir.path(), 6);
    let d = dir.path().to_str().unwrap();
    let draw = |extra: &[&str]| {
        let out_dir = dir.path().join(format!("out{}", extra.len()));
        let mut args = vec![
            "experiment",
            d,
            "--basis",
            "70",
            "--no-loo",
            "--cpca-basis",
            "3,40",
            "--out",
            out_dir.to_str().unwrap(),
        ];
        args.extend(extra);
        let o = primos(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read_to_string(out_dir.join("fig3.svg")).unwrap()
    };
    let data = draw(&[]);
    let paper = draw(&["--paper-axes"]);
    // 140 ProMP weights: inside the fitted axes, above the paper's 125
    assert!(data.contains("ProMP (140 parameters)"));
    assert!(paper.contains("ProMP (140 parameters, NRMSE"), "{paper}");
    // tick labels are text lines of their own in plotters' SVG
    assert!(paper.contains("the paper&apos;s axes") && paper.contains("\n120\n"));
    assert!(!data.contains("\n120\n"), "a log axis has no tick at 120");
}

#[test]
fn a_reader_that_goes_away_ends_the_output_quietly() {
    // `primos eval … | head -1`: the pipe closes before the JSON is written
    let dir = tempfile::tempdir().unwrap();
    write_demos(dir.path(), 5);
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_primos"))
        .args(["eval", dir.path().to_str().unwrap(), "--basis", "6"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn figures_write_the_variance_figure_and_the_samples_comparison() {
    let dir = tempfile::tempdir().unwrap();
    write_demos(dir.path(), 6);
    let out_dir = dir.path().join("out");
    let d = dir.path().to_str().unwrap();
    let o = out_dir.to_str().unwrap();
    let out = primos(&[
        "figures",
        d,
        "--basis",
        "8",
        "--components",
        "1,3",
        "--samples",
        "12",
        "--steps",
        "50",
        "--out",
        o,
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("leave the demonstrations' envelope"));
    let v = json(&std::fs::read_to_string(out_dir.join("variance.json")).unwrap());
    let bands = v["bands"].as_array().unwrap();
    let names: Vec<&str> = bands.iter().map(|b| b["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        ["ProMP", "Pro-PriMos, n_c = 1", "Pro-PriMos, n_c = 3"]
    );
    let values: Vec<u64> = bands
        .iter()
        .map(|b| b["covariance_values"].as_u64().unwrap())
        .collect();
    assert_eq!(values, [16 * 16, 1, 9], "(n·d)², then n_c²");
    assert_eq!(v["dofs"].as_array().unwrap().len(), 2);
    assert_eq!(bands[0]["std"].as_array().unwrap().len(), 50);
    let s = json(&std::fs::read_to_string(out_dir.join("samples.json")).unwrap());
    let methods = s["methods"].as_array().unwrap();
    assert_eq!(methods.len(), 3);
    for m in methods {
        assert_eq!(m["trajectories"].as_array().unwrap().len(), 12);
        let outside: Vec<f64> = m["outside"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let any = m["outside_any"].as_f64().unwrap();
        assert!(outside.iter().all(|&x| (0.0..=any).contains(&x)) && any <= 1.0);
    }
    // the envelope at phase 0 and 1: the demonstrations' first and last rows, read here
    let (mut first, mut last) = (vec![], vec![]);
    for i in 0..6 {
        let text = std::fs::read_to_string(dir.path().join(format!("demo_{i:03}.csv"))).unwrap();
        let rows: Vec<Vec<f64>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').skip(1).map(|c| c.parse().unwrap()).collect())
            .collect();
        first.push(rows[0].clone());
        last.push(rows[rows.len() - 1].clone());
    }
    let dofs: Vec<&str> = s["dofs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    for (c, name) in dofs.iter().enumerate() {
        let j = ["shoulder", "elbow"]
            .iter()
            .position(|n| n == name)
            .unwrap();
        for (k, rows) in [(0, &first), (49, &last)] {
            let lo = rows.iter().map(|r| r[j]).fold(f64::INFINITY, f64::min);
            let hi = rows.iter().map(|r| r[j]).fold(f64::NEG_INFINITY, f64::max);
            assert_eq!(s["envelope_min"][k][c].as_f64().unwrap(), lo);
            assert_eq!(s["envelope_max"][k][c].as_f64().unwrap(), hi);
        }
    }
    for f in ["variance.svg", "variance.png", "samples.svg", "samples.png"] {
        assert!(out_dir.join(f).is_file(), "{f}");
    }
    let bad = primos(&["figures", d, "--dofs", "knee", "--out", o]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("'knee'") && stderr(&bad).contains("shoulder"));
}

#[test]
fn editor_rejects_a_bad_window_size_before_opening() {
    let out = common::primos(&["editor", "--size", "big", "--screenshot", "x.png"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("WIDTHxHEIGHT"), "{err}");
}

/// `write_demos` plus one take whose shoulder sits 15 units away from the others.
fn demos_with_a_bad_take(dir: &std::path::Path) {
    write_demos(dir, 10);
    let good = std::fs::read_to_string(dir.join("demo_004.csv")).unwrap();
    let mut bad = String::from("t,shoulder,elbow\n");
    for line in good.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        bad.push_str(&format!("{},{},{}\n", v[0], v[1] + 15.0, v[2]));
    }
    std::fs::write(dir.join("bad_take.csv"), bad).unwrap();
}

#[test]
fn eval_per_demo_flags_the_bad_take_and_exclude_leaves_it_out() {
    let dir = tempfile::tempdir().unwrap();
    demos_with_a_bad_take(dir.path());
    let d = dir.path().to_str().unwrap();
    let out = primos(&[
        "eval",
        d,
        "--basis",
        "8",
        "--per-demo",
        "--per-demo-components",
        "3",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&stdout(&out));
    assert_eq!(v["per_demo_components"], 3);
    assert!(v["per_demo_note"].is_null());
    let rows = v["per_demo"].as_array().unwrap();
    assert_eq!(rows.len(), 11);
    // files sorted by name: bad_take first, then demo_000…
    assert_eq!(rows[0]["name"], "bad_take");
    assert_eq!(rows[1]["name"], "demo_000");
    assert_eq!(rows[1]["frames"], 30);
    let flagged: Vec<&str> = rows
        .iter()
        .filter(|r| r["outlier"].as_bool().unwrap())
        .map(|r| r["name"].as_str().unwrap())
        .collect();
    assert_eq!(flagged, ["bad_take"]);
    for r in rows {
        assert!(r["nrmse"].is_f64() && r["loo_nrmse"].is_f64() && r["score"].is_f64());
        assert!(r["mahalanobis"].as_f64().unwrap() >= 0.0);
        assert_eq!(r["alpha"].as_array().unwrap().len(), 3);
    }
    // the same numbers without the flag have no table
    let plain = json(&stdout(&primos(&["eval", d, "--basis", "8"])));
    assert!(plain.get("per_demo").is_none());
    assert_eq!(plain["primos"], v["primos"]);

    let out = primos(&[
        "eval",
        d,
        "--basis",
        "8",
        "--per-demo",
        "--exclude",
        "bad_take",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&stdout(&out));
    assert_eq!(v["demos"], 10);
    let rows = v["per_demo"].as_array().unwrap();
    assert_eq!(rows[0]["name"], "demo_000");
    assert!(rows.iter().all(|r| r["name"] != "bad_take"));

    let out = primos(&["eval", d, "--exclude", "demo_000,nope"]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(
        err.contains("no demonstration is named 'nope'")
            && err.contains("bad_take, demo_000, demo_001"),
        "{err}"
    );
    // fewer than 4: the table says why there are no scores
    let out = primos(&[
        "eval",
        d,
        "--per-demo",
        "--exclude",
        "bad_take,demo_000,demo_001,demo_002,demo_003,demo_004,demo_005,demo_006",
    ]);
    let v = json(&stdout(&out));
    assert_eq!(v["demos"], 3);
    assert!(v["per_demo_note"].as_str().unwrap().contains("at least 4"));
    assert!(v["per_demo"][0]["score"].is_null());
}

#[test]
fn experiment_reports_the_flagged_take() {
    let dir = tempfile::tempdir().unwrap();
    demos_with_a_bad_take(dir.path());
    let out_dir = dir.path().join("out");
    let out = primos(&[
        "experiment",
        dir.path().to_str().unwrap(),
        "--basis",
        "8",
        "--cpca-basis",
        "3",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("1 demonstration(s) flagged") && err.contains("--exclude bad_take"),
        "{err}"
    );
    let v = json(&std::fs::read_to_string(out_dir.join("experiment.json")).unwrap());
    assert_eq!(v["per_demo"][0]["name"], "bad_take");
    assert_eq!(v["per_demo"][0]["outlier"], true);
}

#[test]
fn a_listed_contexts_file_is_skipped_and_lists_of_names_may_have_spaces() {
    let dir = tempfile::tempdir().unwrap();
    write_demos(dir.path(), 4);
    std::fs::write(
        dir.path().join("contexts.csv"),
        "demo,target\ndemo_000,1\ndemo_001,2\ndemo_002,4\ndemo_003,3\n",
    )
    .unwrap();
    // what a shell's `*.csv` gives: the contexts file among the demonstrations
    let mut files: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path().to_str().unwrap().to_string())
        .collect();
    files.sort();
    assert_eq!(files.len(), 5);
    let mut args = vec!["eval"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--basis", "6", "--columns", "elbow, shoulder"]);
    let out = primos(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&stdout(&out));
    assert_eq!(v["demos"], 4);
    assert_eq!(v["dofs"], 2);
    // the same as the folder, with the DoFs in the order --columns gives
    let d = dir.path().to_str().unwrap();
    let folder = primos(&["eval", d, "--basis", "6", "--columns", "elbow,shoulder"]);
    assert!(folder.status.success(), "{}", stderr(&folder));
    assert_eq!(json(&stdout(&folder))["primos"], v["primos"]);
    // contexts alone, an empty name, no samples: refused in words, exit 2
    let contexts = dir.path().join("contexts.csv");
    let only = primos(&["eval", contexts.to_str().unwrap()]);
    assert_eq!(only.status.code(), Some(2));
    assert!(
        stderr(&only).contains("contexts.csv holds contexts, not a demonstration"),
        "{}",
        stderr(&only)
    );
    let empty = primos(&["eval", d, "--columns", "elbow,,shoulder"]);
    assert_eq!(empty.status.code(), Some(2));
    assert!(
        stderr(&empty).contains("an empty name"),
        "{}",
        stderr(&empty)
    );
    let model = dir.path().join("model.json");
    let fit = primos(&["fit", d, "--basis", "6", "-o", model.to_str().unwrap()]);
    assert!(fit.status.success(), "{}", stderr(&fit));
    let out = dir.path().join("samples.json");
    let none = primos(&[
        "sample",
        model.to_str().unwrap(),
        "--count",
        "0",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(none.status.code(), Some(2));
    assert!(stderr(&none).contains("at least 1"), "{}", stderr(&none));
    assert!(!out.exists());
}

#[test]
fn requests_that_would_lose_files_or_exhaust_memory_are_refused_in_words() {
    let dir = tempfile::tempdir().unwrap();
    write_demos(dir.path(), 4);
    let d = dir.path().to_str().unwrap();
    let refused = |args: &[&str], says: &str| {
        let out = primos(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(says), "{args:?}: {}", stderr(&out));
        assert!(!stderr(&out).contains("panicked"), "{}", stderr(&out));
    };
    // fit over its own input: refused, the CSV kept
    let input = dir.path().join("demo_000.csv");
    let before = std::fs::read(&input).unwrap();
    refused(
        &["fit", d, "-o", input.to_str().unwrap()],
        "primos does not write over what it reads",
    );
    assert_eq!(std::fs::read(&input).unwrap(), before);
    // a model written into the data folder: the next load says what it is
    let model = dir.path().join("model.json");
    let fit = primos(&["fit", d, "--basis", "6", "-o", model.to_str().unwrap()]);
    assert!(fit.status.success(), "{}", stderr(&fit));
    refused(&["eval", d], "a file primos wrote: keep outputs out");
    let m = model.to_str().unwrap();
    refused(
        &["sample", m, "-o", m],
        "primos does not write over what it reads",
    );
    let out = dir.path().join("out.json");
    let o = out.to_str().unwrap();
    // sizes past what memory holds: refused before anything is allocated
    let demos = [0, 1, 2, 3].map(|i| format!("{d}/demo_{i:03}.csv"));
    let mut eval: Vec<&str> = vec!["eval"];
    eval.extend(demos.iter().map(String::as_str));
    refused(
        &[eval.as_slice(), &["--basis", "100000"]].concat(),
        "100000 basis functions are more than primos fits (at most 1000",
    );
    refused(
        &[eval.as_slice(), &["--resample", "100000000000"]].concat(),
        "4 takes × 100000000000 frames × 2 DoFs would be",
    );
    refused(
        &["sample", m, "--count", "1000000000", "-o", o],
        "1000000000 trajectories × 100 steps × 2 DoFs would be 200000000000 values",
    );
    refused(
        &["sample", m, "--steps", "100000000", "-o", o],
        "more than the 50000000 primos makes at once",
    );
    // numbers that would be written as null
    refused(
        &["sample", m, "--alpha", "1,NaN,0,0,0", "-o", o],
        "is not a finite number",
    );
    refused(
        &["sample", m, "--via", "z=0.5,z=0.7,elbow=1", "-o", o],
        "'z' is given twice",
    );
    assert!(!out.exists());
}

#[test]
fn lerobot_and_bags_evaluate_like_the_same_csv_and_convert_both_ways() {
    use crate::common::formats::*;
    let dir = tempfile::tempdir().unwrap();
    let eps = episodes(6, 50, 3);
    let names = ["shoulder_pan.pos", "elbow_flex.pos", "gripper.pos"];
    let set = dir.path().join("set");
    write_lerobot_v30(
        &set,
        &serde_json::json!(names),
        &eps,
        4,
        10,
        parquet::basic::Compression::SNAPPY,
    );
    let csv = dir.path().join("csv");
    std::fs::create_dir_all(&csv).unwrap();
    for e in &eps {
        std::fs::write(
            csv.join(format!("episode_{:06}.csv", e.index)),
            episode_csv(e, &names),
        )
        .unwrap();
    }
    let eval = |data: &std::path::Path, extra: &[&str]| {
        let mut args = vec!["eval", data.to_str().unwrap(), "--basis", "8", "--per-demo"];
        args.extend(extra);
        let out = primos(&args);
        assert!(out.status.success(), "{}", stderr(&out));
        json(&stdout(&out))
    };
    let (a, b) = (eval(&set, &[]), eval(&csv, &[]));
    assert_eq!(a["promp_nrmse"], b["promp_nrmse"]);
    assert_eq!(a["primos"], b["primos"]);
    let rows = a["per_demo"].as_array().unwrap();
    assert_eq!(rows[1]["task"], "place");
    assert_eq!(rows[1]["nrmse"], b["per_demo"][1]["nrmse"]);
    assert!(b["per_demo"][1].get("task").is_none());
    // --episodes and --task choose some
    let some = eval(&set, &["--episodes", "0-1,4", "--task", "pick"]);
    let chosen: Vec<&str> = some["per_demo"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["name"].as_str().unwrap())
        .collect();
    assert_eq!(chosen, ["episode_000000", "episode_000004"]);
    // convert: to CSV files, which evaluate alike; to JSON, which keeps the tasks
    let out_csv = dir.path().join("converted");
    let out = primos(&[
        "convert",
        set.to_str().unwrap(),
        "-o",
        out_csv.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(out_csv.join("episode_000005.csv").is_file());
    assert_eq!(eval(&out_csv, &[])["primos"], b["primos"]);
    let out_json = dir.path().join("set.json");
    let out = primos(&[
        "convert",
        set.to_str().unwrap(),
        "-o",
        out_json.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let back = eval(&out_json, &[]);
    assert_eq!(back["primos"], b["primos"]);
    assert_eq!(back["per_demo"][1]["task"], "place");
    // a bag folder converts too; a damaged input exits 2 with the file named
    let bags = dir.path().join("bags");
    write_bag_folder(
        &bags.join("run_1"),
        &write_mcap(
            &[("/joint_states", &joint_messages(90, &["j1", "j2"], 0.0))],
            Some(mcap::Compression::Lz4),
        ),
    );
    write_bag_folder(
        &bags.join("run_2"),
        &write_mcap(
            &[("/joint_states", &joint_messages(70, &["j1", "j2"], 0.3))],
            None,
        ),
    );
    // a target among the inputs is refused before any file is written
    let mixed = dir.path().join("mixed");
    std::fs::create_dir_all(&mixed).unwrap();
    std::fs::copy(out_csv.join("episode_000001.csv"), dir.path().join("a.csv")).unwrap();
    std::fs::copy(out_csv.join("episode_000002.csv"), mixed.join("b.csv")).unwrap();
    let out = primos(&[
        "convert",
        dir.path().join("a.csv").to_str().unwrap(),
        mixed.join("b.csv").to_str().unwrap(),
        "-o",
        mixed.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("b.csv"), "{}", stderr(&out));
    assert!(
        !mixed.join("a.csv").exists(),
        "nothing written before the refusal"
    );
    let out_bags = dir.path().join("bags.json");
    let out = primos(&[
        "convert",
        bags.to_str().unwrap(),
        "-o",
        out_bags.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let doc = json(&std::fs::read_to_string(&out_bags).unwrap());
    assert_eq!(doc["demonstrations"][1]["name"], "run_2");
    let cut = bags.join("run_2/run_2_0.mcap");
    let bytes = std::fs::read(&cut).unwrap();
    std::fs::write(&cut, &bytes[..bytes.len() - 40]).unwrap();
    let out = primos(&["eval", bags.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("run_2_0.mcap: not a readable MCAP file"),
        "{}",
        stderr(&out)
    );
}
