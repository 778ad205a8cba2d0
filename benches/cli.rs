//! The command line as a user runs it, whole process (start-up, reading, the math, the JSON):
//! - `primos eval mocap_walk` (defaults; a synthetic set of the same shape without `../shared`),
//!   and with `--per-demo --loo` (the demonstration inspector);
//! - `primos eval` on 10 000 demonstrations × 8 DoF of ~40 frames, one CSV file each;
//! - `primos eval --loo` on the same 10 000;
//! - `primos experiment mocap_143 --reference paper-fig3b` (the paper's own MoCap set: 42 × ~720
//!   × 62, full CPCA grid, leave-one-out, the figures), when `../shared` has it.
//!
//! - SPEC §11: `primos eval` on a LeRobot v3.0 set of 1 000 episodes × 400 frames × 14 DoF (one
//!   Parquet file, snappy) against the same data as 1 000 CSV files, and on 200 ROS 2 bags × 2 000
//!   JointState messages × 9 joints (zstd chunks).
//!
//! - the stages of `eval mocap_walk` in one process (`cargo bench --bench cli -- stages`), and
//!   `eval` on 3 of its takes and `primos --version` whole process (the fixed cost).
//!
//! The 10 000 files are written once into a temporary folder (deterministic). Run:
//! `cargo bench --bench cli`.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use primos::math::rng::Rng;

/// The formats' fixtures of the tests (written by the `parquet` and `mcap` crates' writers).
#[path = "../tests/it/common/formats.rs"]
#[allow(dead_code)]
mod formats;

fn primos(args: &[&Path]) {
    let out = Command::new(env!("CARGO_BIN_EXE_primos"))
        .args(args)
        .output()
        .expect("primos runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `m` demonstrations × 8 DoF, 35 – 45 frames at 100 Hz: smooth reaches plus noise.
fn write_many(dir: &Path, m: usize) {
    let mut rng = Rng::new(42);
    for i in 0..m {
        let frames = 35 + (i % 11);
        let mut text = String::from("t,d0,d1,d2,d3,d4,d5,d6,gripper\n");
        let gains: Vec<f64> = (0..8).map(|_| rng.normal()).collect();
        for k in 0..frames {
            let z = k as f64 / (frames - 1) as f64;
            text.push_str(&format!("{}", k as f64 * 0.01));
            for (d, g) in gains.iter().enumerate() {
                let v = g * (3.0 * z + d as f64).sin() + 0.3 * z * z + 0.01 * rng.normal();
                text.push_str(&format!(",{v}"));
            }
            text.push('\n');
        }
        std::fs::write(dir.join(format!("demo_{i:05}.csv")), text).unwrap();
    }
}

/// `mocap_walk`'s folder, or without `../shared` a synthetic set of the same shape as CSV files.
fn mocap() -> (PathBuf, Option<tempfile::TempDir>) {
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/datasets/mocap_walk");
    if shared.is_dir() {
        return (shared, None);
    }
    eprintln!("no ../shared/datasets/mocap_walk: a synthetic set of the same shape");
    let dir = tempfile::tempdir().unwrap();
    let ds = primos::math::synthetic::wave_dataset(18, 62, 600).unwrap();
    for (i, d) in ds.demos().iter().enumerate() {
        let text = primos::io::csv::demo_to_csv(ds.dofs(), d);
        std::fs::write(dir.path().join(format!("demo_{i:03}.csv")), text).unwrap();
    }
    (dir.path().to_path_buf(), Some(dir))
}

/// The stages of `primos eval mocap_walk` in this process, one at a time (run with
/// `RAYON_NUM_THREADS=1` for one thread): reading the bytes, what a UTF-8 check of them would
/// cost, the numbers alone by `f64::from_str` and by the reader's parser, the CSV reader
/// (records, numbers, the matrix), the dataset's checks, the fit, the PCA, and the whole
/// evaluation of the defaults.
fn stages(c: &mut Criterion) {
    use primos::math::evaluation::{EvalRequest, evaluate};
    use primos::math::{FitParams, PrincipalMovements, ProMp};
    use std::hint::black_box;
    let (walk, _keep) = mocap();
    let paths = primos::io::files::expand_paths(std::slice::from_ref(&walk)).unwrap();
    let files: Vec<Vec<u8>> = paths.iter().map(|p| std::fs::read(p).unwrap()).collect();
    // every cell after the header, as the reader's fast path sees them
    let cells: Vec<&[u8]> = files
        .iter()
        .flat_map(|f| f.split(|&b| b == b'\n').skip(1))
        .flat_map(|line| {
            line.strip_suffix(b"\r")
                .unwrap_or(line)
                .split(|&b| b == b',')
        })
        .filter(|c| !c.is_empty())
        .collect();
    let mut group = c.benchmark_group("stages of eval mocap_walk");
    group.sample_size(20);
    group.bench_function("read the files' bytes", |b| {
        b.iter(|| {
            paths
                .iter()
                .map(|p| std::fs::read(p).unwrap().len())
                .sum::<usize>()
        })
    });
    group.bench_function("UTF-8 check of the bytes (not done)", |b| {
        b.iter(|| {
            files
                .iter()
                .all(|f| std::str::from_utf8(black_box(f)).is_ok())
        })
    });
    group.bench_function(format!("{} numbers by f64::from_str", cells.len()), |b| {
        b.iter(|| {
            cells
                .iter()
                .map(|c| {
                    let text = std::str::from_utf8(c).unwrap();
                    text.parse::<f64>()
                        .unwrap_or_else(|e| panic!("{text:?}: {e}"))
                })
                .sum::<f64>()
        })
    });
    group.bench_function(format!("{} numbers by io::decimal", cells.len()), |b| {
        b.iter(|| {
            cells
                .iter()
                .map(|c| primos::io::decimal::parse_f64(c).unwrap())
                .sum::<f64>()
        })
    });
    group.bench_function("parse_csv of every file (in memory)", |b| {
        b.iter(|| {
            files
                .iter()
                .map(|f| primos::io::csv::parse_csv("x.csv", "x", f).unwrap().demo)
                .collect::<Vec<_>>()
        })
    });
    let dataset = primos::io::files::load_dataset(
        std::slice::from_ref(&walk),
        None,
        &primos::io::files::Inputs::new(),
    )
    .unwrap();
    group.bench_function("Dataset::new (the checks and spreads)", |b| {
        b.iter_batched(
            || dataset.demos().to_vec(),
            |demos| primos::math::Dataset::new(dataset.dofs().to_vec(), demos).unwrap(),
            criterion::BatchSize::LargeInput,
        )
    });
    group.bench_function("load_dataset (read, parse, check)", |b| {
        b.iter(|| {
            primos::io::files::load_dataset(
                std::slice::from_ref(&walk),
                None,
                &primos::io::files::Inputs::new(),
            )
            .unwrap()
        })
    });
    let params = FitParams::default();
    group.bench_function("fit the ProMP (basis, ridge per take)", |b| {
        b.iter(|| ProMp::fit(black_box(&dataset), &params).unwrap())
    });
    let promp = ProMp::fit(&dataset, &params).unwrap();
    group.bench_function("PCA of the weights", |b| {
        b.iter(|| PrincipalMovements::fit(black_box(&promp)))
    });
    let request = EvalRequest {
        components: None,
        loo: false,
        cpca: None,
        cpca_width: None,
        normalisation: Default::default(),
        bound: false,
        bound_grid: None,
    };
    group.bench_function("evaluate the defaults (fit, PCA, every error)", |b| {
        b.iter(|| evaluate(black_box(&dataset), &params, &request).unwrap())
    });
    group.finish();
}

fn cli(c: &mut Criterion) {
    let eval = Path::new("eval");
    let (walk, _keep) = mocap();
    let mut group = c.benchmark_group("cli");
    group.sample_size(10);
    group.bench_function("eval mocap_walk", |b| b.iter(|| primos(&[eval, &walk])));
    // a small set: what a script calling primos in a loop pays, start-up included
    let three = tempfile::tempdir().unwrap();
    for p in primos::io::files::expand_paths(std::slice::from_ref(&walk))
        .unwrap()
        .iter()
        .take(3)
    {
        std::fs::copy(p, three.path().join(p.file_name().unwrap())).unwrap();
    }
    group.bench_function("eval 3 takes of mocap_walk", |b| {
        b.iter(|| primos(&[eval, three.path()]))
    });
    group.bench_function("primos --version (start-up alone)", |b| {
        b.iter(|| primos(&[Path::new("--version")]))
    });
    let (per_demo, loo) = (Path::new("--per-demo"), Path::new("--loo"));
    group.bench_function("eval mocap_walk --per-demo --loo", |b| {
        b.iter(|| primos(&[eval, &walk, per_demo, loo]))
    });

    let m143 = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/datasets/mocap_143");
    if m143.is_dir() {
        let out = tempfile::tempdir().unwrap();
        let args = [
            Path::new("experiment"),
            &m143,
            Path::new("--reference"),
            Path::new("paper-fig3b"),
            Path::new("--out"),
            out.path(),
        ];
        group.bench_function("experiment mocap_143 --reference paper-fig3b", |b| {
            b.iter(|| primos(&args))
        });
    } else {
        eprintln!("no ../shared/datasets/mocap_143: the experiment benchmark is skipped");
    }

    let many = tempfile::tempdir().unwrap();
    write_many(many.path(), 10_000);
    group.measurement_time(Duration::from_secs(20));
    group.bench_function("eval 10 000 demonstrations × 8 DoF", |b| {
        b.iter(|| primos(&[eval, many.path()]))
    });
    group.measurement_time(Duration::from_secs(60));
    group.bench_function("eval --loo 10 000 demonstrations × 8 DoF", |b| {
        b.iter(|| primos(&[eval, many.path(), Path::new("--loo")]))
    });
    group.finish();
}

/// SPEC §11's readers against CSV, whole process.
fn readers(c: &mut Criterion) {
    use formats::*;
    let eval = Path::new("eval");
    // written once into target/bench-fixtures/readers (kept for profiling: `perf record
    // target/release/primos eval target/bench-fixtures/readers/lerobot`)
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-fixtures/readers");
    let (set, csv, bags) = (dir.join("lerobot"), dir.join("csv"), dir.join("bags"));
    if !dir.join("done").is_file() {
        let _ = std::fs::remove_dir_all(&dir);
        let names: Vec<String> = (0..14).map(|j| format!("joint_{j}.pos")).collect();
        let eps = episodes(1000, 400, 14);
        write_lerobot_v30(
            &set,
            &serde_json::json!(names),
            &eps,
            1000,
            1000,
            parquet::basic::Compression::SNAPPY,
        );
        std::fs::create_dir_all(&csv).unwrap();
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        for e in &eps {
            std::fs::write(
                csv.join(format!("episode_{:06}.csv", e.index)),
                episode_csv(e, &refs),
            )
            .unwrap();
        }
        drop(eps);
        let joints: Vec<String> = (0..9).map(|j| format!("j{j}")).collect();
        let joints: Vec<&str> = joints.iter().map(String::as_str).collect();
        std::fs::create_dir_all(&bags).unwrap();
        for b in 0..200 {
            let msgs = joint_messages(2000, &joints, b as f64 * 0.01);
            let bytes = write_mcap(&[("/joint_states", &msgs)], Some(mcap::Compression::Zstd));
            std::fs::write(bags.join(format!("take_{b:03}.mcap")), bytes).unwrap();
        }
        std::fs::write(dir.join("done"), b"").unwrap();
    }
    let mut group = c.benchmark_group("readers");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    group.bench_function(
        "eval LeRobot v3.0 1 000 episodes × 400 × 14 (one parquet)",
        |b| b.iter(|| primos(&[eval, &set])),
    );
    group.bench_function("eval the same 1 000 episodes as CSV files", |b| {
        b.iter(|| primos(&[eval, &csv]))
    });
    group.bench_function(
        "eval 200 bags × 2 000 JointState × 9 joints (zstd)",
        |b| b.iter(|| primos(&[eval, &bags])),
    );
    group.finish();
}

criterion_group!(benches, cli, readers, stages);
criterion_main!(benches);
