//! The command line as a user runs it, whole process (start-up, reading, the math, the JSON):
//! - `primos eval mocap_walk` (defaults; a synthetic set of the same shape without `../shared`),
//!   and with `--per-demo --loo` (the demonstration inspector);
//! - `primos eval` on 10 000 demonstrations × 8 DoF of ~40 frames, one CSV file each;
//! - `primos eval --loo` on the same 10 000;
//! - `primos experiment mocap_143 --reference paper-fig3b` (the paper's own MoCap set: 42 × ~720
//!   × 62, full CPCA grid, leave-one-out, the figures), when `../shared` has it.
//!
//! The 10 000 files are written once into a temporary folder (deterministic). Run:
//! `cargo bench --bench cli`.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use primos::math::rng::Rng;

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

fn mocap() -> (PathBuf, Option<tempfile::TempDir>) {
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/datasets/mocap_walk");
    if shared.is_dir() {
        return (shared, None);
    }
    eprintln!("no ../shared/datasets/mocap_walk: a synthetic set of the same shape");
    let dir = tempfile::tempdir().unwrap();
    let ds = primos::math::synthetic::wave_dataset(18, 62, 600).unwrap();
    let path = dir.path().join("mocap.json");
    std::fs::write(&path, primos::io::demos_to_json(&ds).unwrap()).unwrap();
    (path, Some(dir))
}

fn cli(c: &mut Criterion) {
    let eval = Path::new("eval");
    let (walk, _keep) = mocap();
    let mut group = c.benchmark_group("cli");
    group.sample_size(10);
    group.bench_function("eval mocap_walk", |b| b.iter(|| primos(&[eval, &walk])));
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

criterion_group!(benches, cli);
criterion_main!(benches);
