//! Nothing lost, nothing crashes: the hostile inputs of an outside audit, each built here as
//! small as it can be. Every case checks the exit code, the words, and that every input (and
//! every old output) is byte for byte as it was.

use std::path::{Path, PathBuf};

use proptest::prelude::*;

use crate::common::{primos, stderr, write_demos};

/// Runs `args`; asserts exit code 2, the words, and that nothing under `dir` changed.
fn refused(dir: &Path, args: &[&str], words: &[&str]) -> String {
    let before = crate::common::files_under(dir);
    let out = primos(args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    for w in words {
        assert!(err.contains(w), "{args:?}: {err:?} lacks {w:?}");
    }
    assert!(err.len() < 2000, "a message of {} bytes", err.len());
    assert_eq!(
        crate::common::files_under(dir),
        before,
        "{args:?} changed a file"
    );
    err
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A two-link URDF (with a mesh `part.stl` beside it when `mesh`), written into `dir`.
fn write_urdf(dir: &Path, mesh: bool) -> PathBuf {
    write_urdf_with(dir, mesh.then_some("part.stl"))
}

/// A two-link URDF whose base is drawn by the mesh file `mesh` (a box where `None`); a
/// `part.stl` of one triangle is written beside it when that is the mesh.
fn write_urdf_with(dir: &Path, mesh: Option<&str>) -> PathBuf {
    let visual = match mesh {
        Some(file) => format!(r#"<visual><geometry><mesh filename="{file}"/></geometry></visual>"#),
        None => r#"<visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>"#.into(),
    };
    let urdf = format!(
        r#"<robot name="two"><link name="base">{visual}</link><link name="tip"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="tip"/>
<origin xyz="0 0 0.5"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>"#
    );
    let path = dir.join("r.urdf");
    std::fs::write(&path, urdf).unwrap();
    if mesh == Some("part.stl") {
        // a binary STL of one triangle
        let mut stl = vec![0u8; 80];
        stl.extend(1u32.to_le_bytes());
        for v in [
            0.0f32, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0,
        ] {
            stl.extend(v.to_le_bytes());
        }
        stl.extend([0, 0]);
        std::fs::write(dir.join("part.stl"), stl).unwrap();
    }
    path
}

/// A model fitted to a small family, written to `dir/model.json`.
fn write_model(dir: &Path) -> PathBuf {
    let data = dir.join("data");
    std::fs::create_dir(&data).unwrap();
    write_demos(&data, 5);
    let model = dir.join("model.json");
    let out = primos(&["fit", s(&data), "--components", "2", "-o", s(&model)]);
    assert!(out.status.success(), "{}", stderr(&out));
    model
}

#[test]
fn outputs_are_never_an_input_however_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let urdf = write_urdf(d, true);
    // render over the URDF, over the mesh it read
    refused(
        d,
        &["render", s(&urdf), "-o", s(&urdf)],
        &["is the input", "r.urdf"],
    );
    let mesh = d.join("part.stl");
    refused(
        d,
        &["render", s(&urdf), "-o", s(&mesh)],
        &["is the input", "part.stl"],
    );
    // a recording over the trajectories it plays
    let model = write_model(d);
    let traj = d.join("t.json");
    let out = primos(&["sample", s(&model), "-o", s(&traj)]);
    assert!(out.status.success(), "{}", stderr(&out));
    refused(
        d,
        &[
            "render",
            s(&urdf),
            "--trajectory",
            s(&traj),
            "--gif",
            s(&traj),
        ],
        &["is the input", "t.json"],
    );
    // sample over the URDF it maps onto
    refused(
        d,
        &["sample", s(&model), "--urdf", s(&urdf), "-o", s(&urdf)],
        &["is the input", "r.urdf"],
    );
    // a hard link to a demonstration
    let data = d.join("data");
    let link = d.join("out.json");
    std::fs::hard_link(data.join("demo_002.csv"), &link).unwrap();
    refused(
        d,
        &["fit", s(&data), "-o", s(&link)],
        &["is the input", "demo_002.csv"],
    );
}

#[test]
fn folder_outputs_are_checked_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let data = d.join("data");
    std::fs::create_dir(&data).unwrap();
    write_demos(&data, 5);
    // experiment into its own data folder: the next run would read experiment.json as data
    refused(
        d,
        &[
            "experiment",
            s(&data),
            "--out",
            s(&data),
            "--no-loo",
            "--max-components",
            "2",
        ],
        &["is the input", "next run would read the outputs"],
    );
    // figures and experiment reading their own output back
    let f = d.join("f");
    let out = primos(&["figures", s(&data), "--out", s(&f), "--samples", "3"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let variance = f.join("variance.json");
    let words = primos(&["figures", s(&variance), "--out", s(&f)]);
    assert_eq!(words.status.code(), Some(2));
    assert!(
        stderr(&words).contains("a file primos wrote"),
        "{}",
        stderr(&words)
    );
    let e = d.join("e");
    let out = primos(&[
        "experiment",
        s(&data),
        "--out",
        s(&e),
        "--no-loo",
        "--max-components",
        "2",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    // experiment.json now says what it is when read as data
    let err = refused(
        d,
        &["experiment", s(&e.join("experiment.json")), "--out", s(&e)],
        &["primos.experiment", "a file primos wrote"],
    );
    assert!(!err.contains("missing member"), "{err}");
}

#[test]
fn deep_xml_is_refused_before_the_parser_recurses() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let deep = format!(
        "<robot name=\"deep\"><link name=\"a\"/>{}{}</robot>",
        "<x>".repeat(20_000),
        "</x>".repeat(20_000)
    );
    let urdf = d.join("deep.urdf");
    std::fs::write(&urdf, deep).unwrap();
    refused(
        d,
        &["fk", s(&urdf)],
        &["deep.urdf", "nests deeper than 1000"],
    );
    // a COLLADA mesh nested that deep costs only the mesh, with a warning
    let dae = format!(
        "<?xml version=\"1.0\"?><COLLADA>{}{}</COLLADA>",
        "<extra>".repeat(30_000),
        "</extra>".repeat(30_000)
    );
    std::fs::write(d.join("part.dae"), dae).unwrap();
    let small = d.join("small.urdf");
    std::fs::write(
        &small,
        r#"<robot name="s"><link name="a"><visual><geometry><mesh filename="part.dae"/></geometry></visual></link></robot>"#,
    )
    .unwrap();
    let out = primos(&["fk", s(&small)]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("nests deeper than 1000"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn what_a_mesh_reads_itself_is_an_input_and_checked() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let urdf = write_urdf_with(d, Some("part.obj"));
    let obj = |mtl: &str| format!("mtllib {mtl}\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    std::fs::write(d.join("part.obj"), obj("part.mtl")).unwrap();
    std::fs::write(d.join("part.mtl"), "newmtl red\nKd 1 0 0\n").unwrap();
    // the material file mesh-loader reads itself is an input: no output replaces it
    let mtl = d.join("part.mtl");
    refused(
        d,
        &["render", s(&urdf), "-o", s(&mtl)],
        &["is the input", "part.mtl"],
    );
    // and it is read as every input is: /dev/zero is not read until memory runs out
    std::fs::write(d.join("part.obj"), obj("/dev/zero")).unwrap();
    let e = refused(d, &["render", s(&urdf), "-o", s(&urdf)], &["is the input"]);
    assert!(
        e.contains("primos: warning: mesh") && e.contains("/dev/zero: not a regular file"),
        "{e}"
    );
}

#[test]
fn a_mesh_the_loader_panics_on_is_a_warning_without_a_trace() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let urdf = write_urdf_with(d, Some("part.dae"));
    std::fs::write(d.join("part.dae"), crate::common::PANICKING_DAE).unwrap();
    let e = refused(d, &["render", s(&urdf), "-o", s(&urdf)], &["is the input"]);
    assert!(
        e.contains("primos: warning: mesh") && e.contains("part.dae' could not be read"),
        "{e}"
    );
    assert!(!e.contains("panicked"), "{e}");
}

#[cfg(unix)]
#[test]
fn endless_and_odd_files_are_refused() {
    let out = primos(&["eval", "/dev/zero"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("/dev/zero: not a regular file"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn allocations_are_bounded_in_words() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let urdf = write_urdf(d, false);
    // a trajectory over 10⁹ s would ask for 240 GB of frames
    let traj = d.join("long.json");
    std::fs::write(
        &traj,
        r#"{"format":"primos.trajectories","version":1,"dofs":["j1"],"t":[0,1,1e9],
        "trajectories":[{"name":"mean","alpha":null,"q":[[0],[0.5],[0]]}]}"#,
    )
    .unwrap();
    let gif = d.join("long.gif");
    refused(
        d,
        &[
            "render",
            s(&urdf),
            "--trajectory",
            s(&traj),
            "--gif",
            s(&gif),
        ],
        &["1000000000 s at 30 fps", "36000 frames"],
    );
    // a cap on draws, said
    let model = write_model(d);
    refused(
        d,
        &[
            "sample",
            s(&model),
            "--urdf",
            s(&urdf),
            "--count",
            "2",
            "--within-limits",
            "--max-attempts",
            "1000000000",
            "-o",
            s(&d.join("x.json")),
        ],
        &["1000000", "--max-attempts"],
    );
    // the cap scales with a draw's work: a million draws of 100 steps of the built-in person
    // (62 DoFs, 35 s) is refused at once
    let person = write_person_model(d);
    refused(
        d,
        &[
            "sample",
            s(&person),
            "--urdf",
            "builtin:cmu",
            "--count",
            "2",
            "--within-limits",
            "--max-attempts",
            "1000000",
            "-o",
            s(&d.join("x.json")),
        ],
        &["computes 6200000000 values", "--max-attempts"],
    );
}

/// A model of the CMU channels (62 DoFs) fitted on smooth walks, in `dir/person.json`.
fn write_person_model(dir: &std::path::Path) -> std::path::PathBuf {
    let ds = crate::common::cmu_dataset(1.0);
    let params = primos::math::FitParams::new(8, None, 1e-6).unwrap();
    let model = primos::math::ProPrimos::fit(&ds, &params, 3).unwrap();
    let path = dir.join("person.json");
    std::fs::write(&path, primos::io::model_to_json(&model).unwrap()).unwrap();
    path
}

#[test]
fn cpca_over_thousands_of_dofs_is_refused_by_its_size() {
    // 8 000 DoFs: a covariance of 64 million values, past the 50 million bound
    let dir = tempfile::tempdir().unwrap();
    let names: Vec<String> = (0..8_000).map(|j| format!("c{j}")).collect();
    for i in 0..3 {
        let mut text = names.join(",");
        for r in 0..4 {
            text.push('\n');
            let row: Vec<String> = (0..names.len())
                .map(|j| format!("{}", (r * j + i) % 7))
                .collect();
            text.push_str(&row.join(","));
        }
        std::fs::write(dir.path().join(format!("w{i}.csv")), text).unwrap();
    }
    let started = std::time::Instant::now();
    let out = primos(&[
        "eval",
        s(dir.path()),
        "--components",
        "1",
        "--cpca-latent",
        "1",
        "--cpca-basis",
        "5",
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("8000 DoFs × 8000 DoFs (CPCA's covariance)"),
        "{}",
        stderr(&out)
    );
    assert!(started.elapsed() < std::time::Duration::from_secs(60));
}

#[test]
fn wide_files_are_read_and_matched() {
    // 20 000 columns in 3 files, the second in another order: matching by name stays linear
    let dir = tempfile::tempdir().unwrap();
    let names: Vec<String> = (0..20_000).map(|j| format!("c{j}")).collect();
    for (i, order) in [false, true, false].iter().enumerate() {
        let mut cols = names.clone();
        if *order {
            cols.reverse();
        }
        let mut text = cols.join(",");
        for r in 0..3 {
            text.push('\n');
            let row: Vec<String> = (0..cols.len())
                .map(|j| format!("{}", (r * j + i) % 7))
                .collect();
            text.push_str(&row.join(","));
        }
        std::fs::write(dir.path().join(format!("w{i}.csv")), text).unwrap();
    }
    let out = primos(&[
        "eval",
        s(dir.path()),
        "--columns",
        "c0,c19999",
        "--components",
        "1",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    // a header name of a megabyte is quoted shortly
    let long = "n".repeat(1 << 20);
    let file = dir.path().join("long.csv");
    std::fs::write(&file, format!("t,{long},{long}\n0,1,2\n1,2,3\n")).unwrap();
    let err = refused(dir.path(), &["eval", s(&file)], &["appears twice"]);
    assert!(err.len() < 500, "{err}");
    // a quoted header name across lines is named as such
    let file = dir.path().join("break.csv");
    std::fs::write(&file, "t,\"a\nb\"\n0,1\n1,2\n").unwrap();
    refused(dir.path(), &["eval", s(&file)], &["line break"]);
}

#[test]
fn results_are_numbers_or_refused_in_words() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // values whose squares overflow
    let big = d.join("big.csv");
    std::fs::write(&big, "t,a\n0,1e155\n1,-1e155\n2,3e155\n").unwrap();
    refused(
        d,
        &["eval", s(&big)],
        &["value 1e155", "DoF 'a'", "overflow"],
    );
    // a model whose width overflows when used
    let model = write_model(d);
    let text = std::fs::read_to_string(&model).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["basis"]["width"] = serde_json::json!(1e160);
    let wide = d.join("wide.json");
    std::fs::write(&wide, v.to_string()).unwrap();
    refused(
        d,
        &["sample", s(&wide), "-o", s(&d.join("x.json"))],
        &["wide.json", "too large to compute with"],
    );
    // a duration whose grid does not increase
    refused(
        d,
        &[
            "sample",
            s(&model),
            "--duration",
            "5e-324",
            "--steps",
            "5",
            "-o",
            s(&d.join("x.json")),
        ],
        &["not strictly increasing", "longer duration"],
    );
    // an α whose movement on the robot is huge: numbers in words, never null, never 300 digits
    let urdf = write_urdf(d, false);
    let x = d.join("x.json");
    let out = primos(&[
        "sample",
        s(&model),
        "--alpha",
        "1e300,1e300",
        "--urdf",
        s(&urdf),
        "-o",
        s(&x),
    ]);
    let err = stderr(&out);
    assert!(!err.contains("00000000000000000000"), "{err}");
    match out.status.code() {
        Some(0) => {
            let text = std::fs::read_to_string(&x).unwrap();
            assert!(!text.contains("\"excess\":null"), "{text}");
            assert!(err.contains("e30"), "{err}");
        }
        _ => assert!(err.contains("past any number"), "{err}"),
    }
    let out = primos(&[
        "sample",
        s(&model),
        "--alpha",
        "1e308,1e308",
        "--urdf",
        s(&urdf),
        "-o",
        s(&x),
    ]);
    let err = stderr(&out);
    assert!(!err.contains("00000000000000000000"), "{err}");
    if out.status.success() {
        let text = std::fs::read_to_string(&x).unwrap();
        assert!(!text.contains("\"excess\":null"), "{text}");
    } else {
        assert!(err.contains("past any number"), "{err}");
    }
    // a via-point value that overflows the conditioning, named
    refused(
        d,
        &[
            "sample",
            s(&model),
            "--via",
            "z=0.5,shoulder=1e308",
            "-o",
            s(&d.join("x.json")),
        ],
        &["via-point"],
    );
    // joint origins that add up past any number, named by link
    let urdf = d.join("far.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="far"><link name="a"/><link name="b"/><link name="c"/>
<joint name="j1" type="fixed"><parent link="a"/><child link="b"/><origin xyz="1e308 1e308 1e308"/></joint>
<joint name="j2" type="fixed"><parent link="b"/><child link="c"/><origin xyz="1e308 1e308 1e308"/></joint>
</robot>"#,
    )
    .unwrap();
    refused(
        d,
        &["fk", s(&urdf)],
        &["far.urdf", "link 'c'", "not a finite number"],
    );
    // a mesh scale that would make it vanish, said with the link and the mesh
    let odd = d.join("odd.urdf");
    std::fs::write(
        &odd,
        r#"<robot name="odd"><link name="a"><visual><geometry><mesh filename="m.stl" scale="nan 1 1"/></geometry></visual></link></robot>"#,
    )
    .unwrap();
    let out = primos(&["fk", s(&odd)]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("link 'a': mesh 'm.stl' has scale NaN"),
        "{}",
        stderr(&out)
    );
    // an empty demonstrations list says so
    let empty = d.join("empty.json");
    std::fs::write(
        &empty,
        r#"{"format":"primos.demonstrations","version":1,"dofs":["a"],"demonstrations":[]}"#,
    )
    .unwrap();
    refused(d, &["eval", s(&empty)], &["has no demonstrations"]);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// Random command lines over the commands that write, their outputs aimed at inputs
    /// (by path, by another spelling, by a hard link) or at other files: no input ever
    /// changes, and a command fails exactly when its output is one of its inputs.
    #[test]
    fn no_written_path_is_ever_an_input(command in 0usize..3, target in 0usize..4) {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let model = write_model(d);
        let data = d.join("data");
        let demo = data.join("demo_001.csv");
        let demo2 = data.join("demo_002.csv");
        let link = d.join("link.json");
        std::fs::hard_link(&demo, &link).unwrap();
        let output: PathBuf = match target {
            0 => demo.clone(),
            1 => link.clone(),
            2 => d.join(".").join("model.json"),
            _ => d.join("new.json"),
        };
        let (out, inputs) = match command {
            0 => {
                let inputs: Vec<PathBuf> = crate::common::files_under(&data).into_iter().map(|(p, _)| p).collect();
                (vec!["fit", s(&data)], inputs)
            }
            1 => (vec!["sample", s(&model)], vec![model.clone()]),
            _ => (
                vec!["fit", s(&demo), s(&demo2)],
                vec![demo.clone(), demo2.clone()],
            ),
        };
        let before: Vec<Vec<u8>> = inputs.iter().map(|p| std::fs::read(p).unwrap()).collect();
        let mut args = out;
        args.extend(["-o", s(&output)]);
        let run = primos(&args);
        let after: Vec<Vec<u8>> = inputs.iter().map(|p| std::fs::read(p).unwrap()).collect();
        prop_assert!(after == before, "{:?} changed an input", args);
        let is_input = match target {
            0 | 1 => command != 1, // demo_001.csv (and its link) is an input of fit
            2 => command == 1,     // the model is sample's input
            _ => false,
        };
        prop_assert_eq!(run.status.success(), !is_input, "{:?}: {}", args, stderr(&run));
    }
}
