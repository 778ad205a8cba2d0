//! Robot benchmarks: forward kinematics, the end-effector Jacobian, the limit check of 100
//! samples × 200 steps × 7 joints, one task-space conditioning (Panda, n_c = 10), loading the
//! meshed Panda, an offscreen frame, a 3 s 30 fps 640×480 recording as a GIF.
//! Run: `cargo bench --bench robot` (the meshed cases need `../shared/robots`).

use criterion::{Criterion, criterion_group, criterion_main};
use primos::render::OrbitCamera;
use primos::render::geometry::robot_bounds;
use primos::render::offscreen::Offscreen;
use primos::robot::limits::check_limits;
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

fn fk_skeleton(c: &mut Criterion) {
    let robot = primos::robot::cmu::builtin_cmu().unwrap();
    let q: Vec<f64> = (0..robot.joints.len())
        .map(|i| 0.05 * (i % 7) as f64)
        .collect();
    let mut poses = Vec::new();
    c.bench_function(
        &format!(
            "fk cmu skeleton (30 bones, 62 DoF, {} joints, {} links)",
            robot.joints.len(),
            robot.links.len()
        ),
        |b| {
            b.iter(|| {
                robot.forward_into(black_box(&q), &mut poses);
                black_box(&poses);
            })
        },
    );
}

fn jacobian_and_limits(c: &mut Criterion) {
    let (robot, _) = builtin_panda().unwrap();
    let q: Vec<f64> = (0..robot.joints.len()).map(|i| 0.1 * i as f64).collect();
    let ee = robot.end_effector();
    c.bench_function("position jacobian panda end effector", |b| {
        b.iter(|| black_box(robot.position_jacobian(black_box(&q), ee)))
    });
    // 100 trajectories of 200 steps over 4 s on the 7 arm joints, some leaving their ranges
    let mapping: Vec<Option<usize>> = (1..=7)
        .map(|k| robot.joint(&format!("panda_joint{k}")))
        .collect();
    let times: Vec<f64> = (0..200).map(|k| 4.0 * k as f64 / 199.0).collect();
    let samples: Vec<nalgebra::DMatrix<f64>> = (0..100)
        .map(|s| {
            nalgebra::DMatrix::from_fn(200, 7, |k, d| {
                (1.0 + 0.02 * s as f64) * (k as f64 / 30.0 + d as f64).sin() * 2.5
            })
        })
        .collect();
    c.bench_function("limit check 100 samples x 200 steps x 7 joints", |b| {
        b.iter(|| {
            for q in &samples {
                black_box(check_limits(&robot, &mapping, &times, q));
            }
        })
    });
}

fn task_space(c: &mut Criterion) {
    use primos::math::synthetic::{POURING_DEMOS, pouring_dataset};
    use primos::math::{FitParams, ProPrimos};
    use primos::robot::task::{DEFAULT_TASK_VARIANCE, LatentModel, TaskVia, condition_task};
    let (robot, _) = builtin_panda().unwrap();
    let ds = pouring_dataset(POURING_DEMOS).unwrap();
    let model = ProPrimos::fit(&ds, &FitParams::default(), 10).unwrap();
    let mapping = primos::robot::mapping::map_dofs(model.dofs(), &robot);
    let latent = LatentModel {
        basis: model.basis(),
        dofs: model.dofs().len(),
        offset: model.mean_weights(),
        map: model.components(),
    };
    let prior = model.alpha_distribution();
    let ee = robot.end_effector();
    // 3 cm from where the mean puts the end effector at 0.6
    let q = primos::robot::mapping::pose_from_frame(
        &robot,
        &mapping,
        &model
            .synthesizer(&[0.6])
            .trajectory(&model.weights(&prior.mean).unwrap())
            .unwrap()
            .row(0)
            .iter()
            .copied()
            .collect::<Vec<_>>(),
    );
    let x = robot.forward(&q)[ee].translation.vector;
    let via = TaskVia {
        phase: 0.6,
        link: ee,
        target: x + nalgebra::Vector3::new(0.02, -0.01, 0.02),
        variance: DEFAULT_TASK_VARIANCE,
    };
    let vias = [via];
    let out = condition_task(&latent, prior, &[], &vias, &robot, &mapping).unwrap();
    eprintln!(
        "task-space conditioning: {} iteration(s), {:.2e} m from the target",
        out.iterations, out.distances[0]
    );
    c.bench_function("task-space via on the Panda end effector, n_c = 10", |b| {
        b.iter(|| black_box(condition_task(&latent, prior, &[], &vias, &robot, &mapping).unwrap()))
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
            black_box(
                primos::robot::load_urdf_file(
                    &urdf,
                    std::slice::from_ref(&robots),
                    &primos::io::files::Inputs::new(),
                )
                .unwrap(),
            )
        })
    });
    let (robot, _) = primos::robot::load_urdf_file(
        &urdf,
        std::slice::from_ref(&robots),
        &primos::io::files::Inputs::new(),
    )
    .unwrap();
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
        // a recording: 3 s at 30 fps, 640×480, rendered and encoded as a GIF
        let moves: Vec<_> = (0..91)
            .map(|k| {
                let q: Vec<f64> = (0..robot.joints.len())
                    .map(|j| 0.3 + 0.5 * (k as f64 / 30.0 + j as f64).sin())
                    .collect();
                robot.forward(&q)
            })
            .collect();
        let cam = primos::render::recording::framing(&robot, &moves);
        group.bench_function("recording 91 frames 640x480 + GIF", |b| {
            b.iter(|| {
                let frames = primos::render::recording::record(
                    &mut off,
                    &robot,
                    &moves,
                    &cam,
                    (640, 480),
                    &[],
                    |_, _| {},
                )
                .unwrap();
                black_box(primos::render::recording::encode_gif(&frames, 30.0).unwrap())
            })
        });
    }
    group.finish();
}

criterion_group!(
    benches,
    fk,
    fk_skeleton,
    jacobian_and_limits,
    task_space,
    load_and_render
);
criterion_main!(benches);
