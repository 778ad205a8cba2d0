//! Robot benchmarks: forward kinematics, loading the meshed Panda, an offscreen frame.
//! Run: `cargo bench --bench robot` (the meshed cases need `../shared/robots`).

use criterion::{Criterion, criterion_group, criterion_main};
use primos::render::OrbitCamera;
use primos::render::geometry::robot_bounds;
use primos::render::offscreen::Offscreen;
use primos::robot::panda::builtin_panda;
use std::hint::black_box;
use std::path::{Path, PathBuf};

fn shared_robots() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/robots");
    dir.is_dir().then_some(dir)
}

fn fk(c: &mut Criterion) {
    let (robot, _) = builtin_panda().unwrap();
    let q: Vec<f64> = (0..robot.joints.len()).map(|i| 0.1 * i as f64).collect();
    let mut poses = Vec::new();
    c.bench_function("fk panda (7 joints, 12 links)", |b| {
        b.iter(|| {
            robot.forward_into(black_box(&q), &mut poses);
            black_box(&poses);
        })
    });
}

fn load_and_render(c: &mut Criterion) {
    let Some(robots) = shared_robots() else {
        eprintln!("skipped: no ../shared/robots");
        return;
    };
    let urdf = robots.join("example-robot-data/robots/panda_description/urdf/panda.urdf");
    let mut group = c.benchmark_group("meshed panda");
    group.sample_size(10);
    group.bench_function("load URDF + DAE meshes", |b| {
        b.iter(|| {
            black_box(primos::robot::load_urdf_file(&urdf, std::slice::from_ref(&robots)).unwrap())
        })
    });
    let (robot, _) = primos::robot::load_urdf_file(&urdf, std::slice::from_ref(&robots)).unwrap();
    if let Ok(mut off) = Offscreen::new() {
        eprintln!(
            "adapter: {} (MSAA ×{})",
            off.adapter_name(),
            off.sample_count()
        );
        off.set_robot(&robot);
        let q = vec![0.3; robot.joints.len()];
        let poses = robot.forward(&q);
        let (lo, hi) = robot_bounds(&robot, &poses);
        let cam = OrbitCamera::framing(lo, hi);
        group.bench_function("offscreen frame 1280x720 with readback", |b| {
            b.iter(|| black_box(off.render(1280, 720, &cam, &poses, &[]).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, fk, load_and_render);
criterion_main!(benches);
