//! Benchmarks of the hot paths named in the core issue (data the size of `mocap_walk`).
//! Run: `cargo bench --bench core`.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, DVector};
use primos::math::rng::Rng;
use primos::math::synthetic::wave_dataset;
use primos::math::trajectory::TimeGrid;
use primos::math::{FitParams, PrincipalMovements, ProMp, ProPrimos};
use std::hint::black_box;

fn fit_and_pca(c: &mut Criterion) {
    // 18 demonstrations × 600 frames × 62 DoFs, n = 20 — the size of mocap_walk
    let ds = wave_dataset(18, 62, 600).unwrap();
    let params = FitParams::default();
    c.bench_function("fit+pca mocap-size (18x600x62, n=20)", |b| {
        b.iter(|| {
            let promp = ProMp::fit(black_box(&ds), &params).unwrap();
            black_box(PrincipalMovements::fit(&promp))
        })
    });
    c.bench_function("fit+pca+alpha model mocap-size (n_c=10)", |b| {
        b.iter(|| black_box(ProPrimos::fit(black_box(&ds), &params, 10).unwrap()))
    });
}

fn slider_and_sampling(c: &mut Criterion) {
    let ds = wave_dataset(18, 62, 600).unwrap();
    let model = ProPrimos::fit(&ds, &FitParams::default(), 10).unwrap();
    let grid = TimeGrid::uniform(5.0, 1000).unwrap();
    let synth = model.synthesizer(grid.phases());
    let alpha = DVector::from_fn(10, |i, _| (i as f64 * 0.3).sin());
    let mut out = DMatrix::zeros(1000, 62);
    c.bench_function("slider: alpha -> trajectory (n_c=10, d=62, T=1000)", |b| {
        b.iter(|| {
            let w = model.weights(black_box(&alpha)).unwrap();
            synth.trajectory_into(w.as_slice(), &mut out).unwrap();
            black_box(&out);
        })
    });
    c.bench_function("100 samples x 1000 steps x 62 DoF", |b| {
        b.iter(|| {
            let mut rng = Rng::new(7);
            for a in model.sample(model.alpha_distribution(), &mut rng, 100) {
                let w = model.weights(&a).unwrap();
                synth.trajectory_into(w.as_slice(), &mut out).unwrap();
                black_box(&out);
            }
        })
    });
}

fn many_demonstrations(c: &mut Criterion) {
    let ds = wave_dataset(10_000, 8, 100).unwrap();
    let params = FitParams::default();
    let mut group = c.benchmark_group("large");
    group.sample_size(10);
    group.bench_function("fit 10000 demos x 8 DoF x 100 frames", |b| {
        b.iter(|| black_box(ProMp::fit(black_box(&ds), &params).unwrap()))
    });
    group.bench_function("fit+pca+alpha 10000 demos x 8 DoF (n_c=5)", |b| {
        b.iter(|| black_box(ProPrimos::fit(black_box(&ds), &params, 5).unwrap()))
    });
    group.finish();
}

fn subspace_bound(c: &mut Criterion) {
    // the size of mocap_143 on its grid: 42 takes × 2 152 phases × 62 DoFs
    let ds = wave_dataset(42, 62, 2152).unwrap();
    let ks: Vec<usize> = (1..=30).collect();
    let mut group = c.benchmark_group("bound");
    group.sample_size(10);
    group.bench_function("subspace bound 42 x 2152 x 62, n_c = 1..30", |b| {
        b.iter(|| {
            black_box(primos::math::bound::subspace_bound(black_box(&ds), &ks, None).unwrap())
        })
    });
    // more takes than values per take: the covariance side
    let many = wave_dataset(10_000, 8, 100).unwrap();
    group.bench_function("subspace bound 10000 x 100 x 8, n_c = 1..30", |b| {
        b.iter(|| {
            black_box(primos::math::bound::subspace_bound(black_box(&many), &ks, None).unwrap())
        })
    });
    group.finish();
}

/// Choosing the context ridge ρ by leave-one-out (SPEC §13): 200 demonstrations, 94 context
/// columns, n_c = 5, the 9 values of the grid.
fn context_ridge(c: &mut Criterion) {
    let mut rng = primos::math::rng::Rng::new(3);
    let (m, p) = (200, 94);
    let contexts = nalgebra::DMatrix::from_fn(m, p, |_, _| rng.normal());
    let alphas: Vec<nalgebra::DVector<f64>> = (0..m)
        .map(|i| {
            nalgebra::DVector::from_fn(5, |r, _| {
                contexts[(i, r)] - 0.5 * contexts[(i, r + 5)] + 0.3 * rng.normal()
            })
        })
        .collect();
    let names: Vec<String> = (0..p).map(|j| format!("c{j}")).collect();
    let mut group = c.benchmark_group("contexts");
    group.sample_size(10);
    group.bench_function("context ridge by leave-one-out 200 x 94, n_c = 5", |b| {
        b.iter(|| {
            black_box(
                primos::math::context::ContextModel::fit(&names, &contexts, &alphas, None).unwrap(),
            )
        })
    });
    group.finish();
}

/// One prediction from a partial observation (SPEC §13): 61 durations, 5 components, 200
/// observed frames × 7 DoFs.
fn prediction(c: &mut Criterion) {
    use primos::math::prediction::{Observation, default_grid, predict};
    let ds = wave_dataset(40, 7, 400).unwrap();
    let model = ProPrimos::fit(&ds, &FitParams::default(), 5).unwrap();
    let demo = &ds.demos()[3];
    let y = demo.q().rows(0, 200).into_owned();
    let dofs: Vec<usize> = (0..7).collect();
    let grid = default_grid(model.duration()).unwrap();
    let mut group = c.benchmark_group("prediction");
    group.bench_function("predict: 61 durations, n_c = 5, 200 frames x 7 DoF", |b| {
        b.iter(|| {
            let obs = Observation {
                t: &demo.t()[..200],
                y: &y,
                dofs: &dofs,
            };
            black_box(predict(&model, model.alpha_distribution(), &obs, 1e-4, &grid).unwrap())
        })
    });
    group.finish();
}

criterion_group!(
    benches,
    context_ridge,
    prediction,
    fit_and_pca,
    slider_and_sampling,
    many_demonstrations,
    subspace_bound
);
criterion_main!(benches);
