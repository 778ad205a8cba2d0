//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

#[cfg(feature = "editor")]
pub mod editor;
pub mod formats;
use std::process::{Command, Output};

/// The folder of real datasets (`../shared/datasets` next to the checkout, or
/// `PRIMOS_DATASETS`), if present.
pub fn datasets() -> Option<PathBuf> {
    let dir = std::env::var_os("PRIMOS_DATASETS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/datasets"));
    if dir.join("mocap_walk").is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "skipped: no real datasets at {} (set PRIMOS_DATASETS to run this test)",
            dir.display()
        );
        None
    }
}

/// Runs the `primos` binary.
pub fn primos(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_primos"))
        .args(args)
        .output()
        .expect("the primos binary runs")
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Writes a CSV demonstration family of `m` smooth movements (different lengths and rates).
pub fn write_demos(dir: &Path, m: usize) {
    for i in 0..m {
        let frames = 30 + 5 * i;
        let dt = 0.01 * (1.0 + 0.1 * i as f64);
        let mut text = String::from("t,shoulder,elbow\n");
        for k in 0..frames {
            let z = k as f64 / (frames - 1) as f64;
            let a = 1.0 + 0.2 * i as f64;
            let s = a * (3.0 * z).sin() + 0.1 * (i as f64).cos() * z;
            let e = (0.5 + 0.05 * i as f64) * (2.0 * z + 1.0).cos() - 0.3 * z * z * a;
            text.push_str(&format!("{},{s},{e}\n", k as f64 * dt));
        }
        std::fs::write(dir.join(format!("demo_{i:03}.csv")), text).unwrap();
    }
}

/// 14 reaches whose shape follows the target (x, y); `table` is the same for all (dropped).
pub fn write_reaches(dir: &Path) -> (primos::math::Dataset, Vec<[f64; 3]>) {
    let mut contexts = String::from("demo,x,y,table\n");
    let mut demos = Vec::new();
    let mut rows = Vec::new();
    for i in 0..14 {
        let x = 0.3 + 0.05 * (i as f64 * 1.7).sin() + 0.01 * i as f64;
        let y = -0.2 + 0.04 * (i as f64 * 0.9).cos();
        let wobble = 0.02 * (i as f64 * 2.3).sin();
        let frames = 25 + 3 * i;
        let mut text = String::from("t,j0,j1\n");
        let (mut t, mut q) = (Vec::new(), Vec::new());
        for k in 0..frames {
            let z = k as f64 / (frames - 1) as f64;
            let j0 = x * 3.0 * z * z + wobble * (5.0 * z).sin();
            let j1 = y * (std::f64::consts::PI * z).sin() + 0.5 * x * z + wobble * z;
            let tk = k as f64 * 0.02;
            text.push_str(&format!("{tk},{j0},{j1}\n"));
            t.push(tk);
            q.extend([j0, j1]);
        }
        let name = format!("reach_{i:02}");
        std::fs::write(dir.join(format!("{name}.csv")), text).unwrap();
        contexts.push_str(&format!("{name},{x},{y},0.75\n"));
        demos.push(
            primos::math::Demonstration::new(
                name,
                t,
                nalgebra::DMatrix::from_row_slice(frames, 2, &q),
            )
            .unwrap(),
        );
        rows.push([x, y, 0.75]);
    }
    std::fs::write(dir.join("contexts.csv"), contexts).unwrap();
    (
        primos::math::Dataset::new(vec!["j0".into(), "j1".into()], demos).unwrap(),
        rows,
    )
}

#[cfg(feature = "render")]
/// An offscreen renderer on whatever adapter exists; `None` (and a `skipped: …` line) without one.
pub fn offscreen() -> Option<primos::render::offscreen::Offscreen> {
    use primos::render::offscreen::{Offscreen, RenderError};
    match Offscreen::new() {
        Ok(o) => Some(o),
        Err(RenderError::NoAdapter(e)) => {
            eprintln!(
                "skipped: no graphics adapter ({e}); install mesa-vulkan-drivers to run this test"
            );
            None
        }
        Err(e) => panic!("{e}"),
    }
}

/// A COLLADA file mesh-loader panics on (an accessor that counts more positions than its array
/// holds: an assertion in the loader), small enough to pass primos's own count checks.
pub const PANICKING_DAE: &str = r##"<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<library_geometries><geometry id="g"><mesh>
<source id="p"><float_array id="pa" count="9">0 0 0 1 0 0 0 1 0</float_array>
<technique_common><accessor source="#pa" count="4" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="s"><node><instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"##;

/// An SO-101-like arm: its joints named like LeRobot's motors, limits in radians.
pub const SO101_LIKE: &str = r#"<robot name="so101_like">
  <link name="base"/><link name="shoulder"/><link name="upper_arm"/><link name="jaw"/><link name="tip"/>
  <joint name="shoulder_pan" type="revolute"><parent link="base"/><child link="shoulder"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-1.9" upper="1.9" effort="5" velocity="20"/></joint>
  <joint name="elbow_flex" type="revolute"><parent link="shoulder"/><child link="upper_arm"/>
    <origin xyz="0.1 0 0.02"/><axis xyz="0 1 0"/><limit lower="-1.7" upper="1.6" effort="5" velocity="20"/></joint>
  <joint name="gripper" type="revolute"><parent link="upper_arm"/><child link="jaw"/>
    <origin xyz="0.12 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="1.7" effort="5" velocity="20"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="jaw"/><child link="tip"/><origin xyz="0.03 0.02 0"/></joint>
</robot>"#;

/// The bytes of every file under `dir` (its paths, sorted): to compare before and after a
/// command, or with what a writer makes.
pub fn files_under(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((p.clone(), std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

/// A LeRobot v2.1 set of `count` episodes × `frames` on the SO-101-like arm's motors
/// (`shoulder_pan.pos`, `elbow_flex.pos`, `gripper.pos`) in `dir/set`, and that arm's URDF in
/// `dir/so101.urdf`.
pub fn so101_set(
    dir: &std::path::Path,
    count: usize,
    frames: usize,
) -> (std::path::PathBuf, std::path::PathBuf) {
    let names = ["shoulder_pan.pos", "elbow_flex.pos", "gripper.pos"];
    let set = dir.join("set");
    formats::write_lerobot_v21(
        &set,
        &serde_json::json!(names),
        &formats::episodes(count, frames, 3),
        parquet::basic::Compression::SNAPPY,
    );
    let urdf = dir.join("so101.urdf");
    std::fs::write(&urdf, SO101_LIKE).unwrap();
    (set, urdf)
}

/// Smooth walks on the CMU channels (angles within ±0.3 rad, the hips 0.9 m up), the root
/// translation in metres × `root_unit` (0.3: like the paper's preprocessed CSVs).
pub fn cmu_dataset(root_unit: f64) -> primos::math::Dataset {
    use primos::math::{Dataset, Demonstration};
    let sk = primos::io::asf::parse_asf("cmu.asf", primos::robot::cmu::CMU_ASF).unwrap();
    let dofs = sk.dof_names();
    let demos = (0..6)
        .map(|i| {
            let frames = 60;
            let t: Vec<f64> = (0..frames).map(|k| k as f64 / 30.0).collect();
            let q = nalgebra::DMatrix::from_fn(frames, dofs.len(), |k, d| {
                let z = k as f64 / (frames - 1) as f64;
                let phase = 0.3 * d as f64 + 0.2 * i as f64;
                match dofs[d].as_str() {
                    "root0" => 0.5 * z * root_unit,
                    "root1" => 0.9 * root_unit,
                    "root2" => 0.1 * i as f64 * z * root_unit,
                    _ => 0.3 * (std::f64::consts::TAU * z + phase).sin() * (1.0 + 0.1 * i as f64),
                }
            });
            Demonstration::new(format!("walk{i}"), t, q).unwrap()
        })
        .collect();
    Dataset::new(dofs, demos).unwrap()
}
