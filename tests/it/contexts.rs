//! Contexts (SPEC §13) end to end: `fit` reads the contexts.csv beside the data into the model
//! file, `sample --context` is the conditional of α on the context written out here with sums
//! and explicit inverses (then a via-point on top, by a Kalman update written out), and
//! `eval --context-loo` equals refitting everything from scratch per fold.

use std::path::Path;

use nalgebra::{DMatrix, DVector};
use primos::io::{parse_model, parse_trajectories};
use primos::math::basis::phases;
use primos::math::primos::alphas_of;
use primos::math::{Dataset, FitParams, PrincipalMovements, ProMp, ProPrimos};

use crate::common::{primos, stderr, stdout, write_reaches};

const PARAMS: (usize, f64) = (8, 1e-6);

fn params() -> FitParams {
    FitParams::new(PARAMS.0, None, PARAMS.1).unwrap()
}

/// α̂(c) and its covariance from the α_i and contexts, by the sums of SPEC §13 and an explicit
/// inverse.
fn by_hand(
    alphas: &[DVector<f64>],
    c: &[[f64; 2]],
    query: [f64; 2],
    rho: f64,
) -> (DVector<f64>, DMatrix<f64>) {
    let m = alphas.len() as f64;
    let nc = alphas[0].len();
    let mut mean = [0.0; 2];
    let mut sd = [0.0; 2];
    for j in 0..2 {
        mean[j] = c.iter().map(|r| r[j]).sum::<f64>() / m;
        sd[j] = (c.iter().map(|r| (r[j] - mean[j]).powi(2)).sum::<f64>() / m).sqrt();
    }
    let tilde = |r: &[f64; 2]| DVector::from_fn(2, |j, _| (r[j] - mean[j]) / sd[j]);
    let mu = alphas.iter().fold(DVector::zeros(nc), |acc, a| acc + a) / m;
    let (mut saa, mut sac, mut scc) = (
        DMatrix::zeros(nc, nc),
        DMatrix::zeros(nc, 2),
        DMatrix::zeros(2, 2),
    );
    for (a, r) in alphas.iter().zip(c) {
        let (d, ct) = (a - &mu, tilde(r));
        saa += &d * d.transpose() / m;
        sac += &d * ct.transpose() / m;
        scc += &ct * ct.transpose() / m;
    }
    let inv = (scc + DMatrix::identity(2, 2) * rho).try_inverse().unwrap();
    let mean = &mu + &sac * &inv * tilde(&query);
    let cov = saa - &sac * inv * sac.transpose();
    (mean, cov)
}

/// Runs `primos ARGS` (a `sample … -o FILE`), which must succeed, and reads FILE back.
fn sampled(args: &[&str]) -> primos::io::Trajectories {
    let o = primos(args);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = args
        .iter()
        .position(|a| *a == "-o")
        .map(|i| args[i + 1])
        .expect("an -o FILE");
    parse_trajectories("t", &std::fs::read(out).unwrap()).unwrap()
}

/// Ψ_z = I_d ⊗ φ(z)ᵀ.
fn psi(model: &ProPrimos, z: f64) -> DMatrix<f64> {
    let phi = model.basis().eval(z);
    let (n, d) = (phi.len(), model.dofs().len());
    DMatrix::from_fn(d, n * d, |j, k| if k / n == j { phi[k % n] } else { 0.0 })
}

#[test]
fn fit_stores_the_context_model_and_sample_conditions_on_it() {
    let dir = tempfile::tempdir().unwrap();
    let (dataset, rows) = write_reaches(dir.path());
    let model_file = dir.path().join("model.json");
    let out = dir.path().join("out.json");
    let p = |s: &Path| s.to_str().unwrap().to_string();
    let o = primos(&[
        "fit",
        &p(dir.path()),
        "--basis",
        "8",
        "--ridge",
        "1e-6",
        "--components",
        "3",
        "-o",
        &p(&model_file),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("contexts from") && stderr(&o).contains("x, y"),
        "{}",
        stderr(&o)
    );
    let model = parse_model("m", &std::fs::read(&model_file).unwrap()).unwrap();
    let cm = model.context().expect("a context model");
    assert_eq!(
        (cm.kept.as_slice(), cm.dropped.as_slice()),
        (
            &["x".to_string(), "y".to_string()][..],
            &["table".to_string()][..]
        )
    );
    // the α_i of Eq. 7, then the regression by hand at the chosen ρ
    let promp = ProMp::fit(&dataset, &params()).unwrap();
    let pm = PrincipalMovements::fit(&promp);
    let alphas = alphas_of(&promp, &pm.components(3).unwrap(), pm.mean_weights()).unwrap();
    let c2: Vec<[f64; 2]> = rows.iter().map(|r| [r[0], r[1]]).collect();
    let query = [0.33, -0.17];
    let (mean, cov) = by_hand(&alphas, &c2, query, cm.ridge);
    let t = sampled(&[
        "sample",
        &p(&model_file),
        "--context",
        "x=0.33,y=-0.17,table=9",
        "--count",
        "2",
        "--steps",
        "11",
        "-o",
        &p(&out),
    ]);
    let names: Vec<&str> = t.trajectories.iter().map(|x| x.name.as_str()).collect();
    assert_eq!(names, ["mean", "sample_0", "sample_1"]);
    let got = &t.trajectories[0];
    assert!((got.alpha.as_ref().unwrap() - &mean).abs().max() < 1e-9);
    let omega = model.components();
    for k in 0..11 {
        let h = psi(&model, k as f64 / 10.0);
        let q = &h * (model.mean_weights() + omega * &mean);
        let var = &h * omega * &cov * omega.transpose() * h.transpose();
        for j in 0..2 {
            assert!((got.q[(k, j)] - q[j]).abs() < 1e-9, "step {k} DoF {j}");
            let std = got.std.as_ref().unwrap()[(k, j)];
            assert!(
                (std - var[(j, j)].max(0.0).sqrt()).abs() < 1e-7,
                "std at step {k}: {std} vs {}",
                var[(j, j)]
            );
        }
    }
    // a via-point after the context: the Kalman update of N(α̂, Σ_α|c), written out
    let t = sampled(&[
        "sample",
        &p(&model_file),
        "--context",
        "x=0.33,y=-0.17",
        "--via",
        "z=0.5,j0=0.4",
        "--steps",
        "11",
        "-o",
        &p(&out),
    ]);
    let h = psi(&model, 0.5).rows(0, 1) * omega;
    let offset = (psi(&model, 0.5).rows(0, 1) * model.mean_weights())[0];
    let s = (&h * &cov * h.transpose())[(0, 0)] + 1e-6;
    let gain = &cov * h.transpose() / s;
    let via_mean = &mean + gain * (0.4 - offset - (&h * &mean)[0]);
    assert!(
        (t.trajectories[0].alpha.as_ref().unwrap() - via_mean)
            .abs()
            .max()
            < 1e-8
    );
    assert!((t.trajectories[0].q[(5, 0)] - 0.4).abs() < 1e-3);
    // the same context from the file's row
    let t = sampled(&[
        "sample",
        &p(&model_file),
        "--context-from",
        &p(&dir.path().join("contexts.csv")),
        "--row",
        "reach_03",
        "--steps",
        "11",
        "-o",
        &p(&out),
    ]);
    let (mean3, _) = by_hand(&alphas, &c2, c2[3], cm.ridge);
    assert!(
        (t.trajectories[0].alpha.as_ref().unwrap() - mean3)
            .abs()
            .max()
            < 1e-9
    );
}

#[test]
fn the_context_leave_one_out_refits_everything_per_fold() {
    let dir = tempfile::tempdir().unwrap();
    let (dataset, rows) = write_reaches(dir.path());
    let o = primos(&[
        "eval",
        dir.path().to_str().unwrap(),
        "--basis",
        "8",
        "--ridge",
        "1e-6",
        "--components",
        "1,3",
        "--context-loo",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let got = doc["context_loo"].as_array().unwrap();
    assert_eq!(got.len(), 2);
    let names = vec!["x".to_string(), "y".to_string(), "table".to_string()];
    let all = DMatrix::from_fn(rows.len(), 3, |i, j| rows[i][j]);
    let std = dataset.value_std();
    for (row, nc) in got.iter().zip([1usize, 3]) {
        assert_eq!(row["components"], nc);
        // ρ chosen on all demonstrations at this n_c
        let full =
            ProPrimos::fit_with_contexts(&dataset, &params(), nc, &names, &all, None).unwrap();
        let rho = full.context().unwrap().ridge;
        assert_eq!(row["ridge"].as_f64().unwrap(), rho);
        let (mut err, mut mean_err, mut count) = (0.0, 0.0, 0usize);
        for (i, context) in rows.iter().enumerate() {
            let others: Vec<usize> = (0..dataset.len()).filter(|&k| k != i).collect();
            let sub = Dataset::new(
                dataset.dofs().to_vec(),
                others.iter().map(|&k| dataset.demos()[k].clone()).collect(),
            )
            .unwrap();
            let fold = ProPrimos::fit_with_contexts(
                &sub,
                &params(),
                nc,
                &names,
                &all.select_rows(&others),
                Some(rho),
            )
            .unwrap();
            let alpha = fold.context_distribution(&context[..2], None).unwrap().mean;
            let demo = &dataset.demos()[i];
            let phi = fold.basis().matrix(&phases(demo.t()));
            let n = phi.ncols();
            let w = fold.mean_weights() + fold.components() * alpha;
            let q = &phi * DMatrix::from_column_slice(n, 2, w.as_slice());
            let q0 = &phi * DMatrix::from_column_slice(n, 2, fold.mean_weights().as_slice());
            err += (q - demo.q()).norm_squared();
            mean_err += (q0 - demo.q()).norm_squared();
            count += demo.q().len();
        }
        let nrmse = (err / count as f64).sqrt() / std;
        let mean_nrmse = (mean_err / count as f64).sqrt() / std;
        let (a, b) = (
            row["nrmse"].as_f64().unwrap(),
            row["mean_nrmse"].as_f64().unwrap(),
        );
        assert!(
            (a - nrmse).abs() < 1e-9 && (b - mean_nrmse).abs() < 1e-9,
            "n_c {nc}: {a} vs {nrmse}, {b} vs {mean_nrmse}"
        );
        assert!(
            a < 0.5 * b,
            "the context explains the reaches: {a} vs the mean's {b}"
        );
    }
}

#[test]
fn bad_contexts_are_said_in_words() {
    let dir = tempfile::tempdir().unwrap();
    write_reaches(dir.path());
    let d = dir.path().to_str().unwrap();
    let outputs = tempfile::tempdir().unwrap();
    let model = outputs.path().join("m.json");
    let m = model.to_str().unwrap();
    let file = dir.path().join("contexts.csv");
    let good = std::fs::read_to_string(&file).unwrap();
    // a demonstration without a row
    std::fs::write(
        &file,
        good.lines()
            .filter(|l| !l.starts_with("reach_05"))
            .collect::<Vec<_>>()
            .join("\n"),
    )
    .unwrap();
    let o = primos(&["fit", d, "-o", m]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("contexts.csv") && stderr(&o).contains("'reach_05' has no row"),
        "{}",
        stderr(&o)
    );
    // a cell that is not a number: file, line and column
    std::fs::write(&file, good.replacen("reach_02,", "reach_02,abc", 1)).unwrap();
    let o = primos(&["fit", d, "-o", m]);
    assert!(
        stderr(&o).contains("contexts.csv: line 4, column 2"),
        "{}",
        stderr(&o)
    );
    // without contexts: a model without a context model, and --context refused in words
    std::fs::write(&file, &good).unwrap();
    let o = primos(&["fit", d, "--no-contexts", "-o", m]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        !std::fs::read_to_string(&model)
            .unwrap()
            .contains("\"context\"")
    );
    let out = outputs.path().join("o.json");
    let o = primos(&[
        "sample",
        m,
        "--context",
        "x=1,y=2",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("fitted without contexts"),
        "{}",
        stderr(&o)
    );
    let o = primos(&["eval", d, "--no-contexts", "--context-loo"]);
    assert!(
        stderr(&o).contains("--context-loo needs the demonstrations' contexts"),
        "{}",
        stderr(&o)
    );
    // an unknown column, a missing one
    let o = primos(&["fit", d, "-o", m]);
    assert!(o.status.success());
    let o = primos(&["sample", m, "--context", "x=1", "-o", out.to_str().unwrap()]);
    assert!(
        stderr(&o).contains("the column 'y' has no value"),
        "{}",
        stderr(&o)
    );
    let o = primos(&[
        "sample",
        m,
        "--context",
        "x=1,y=2,z=3",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(
        stderr(&o).contains("no context column 'z'"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn experiment_draws_the_context_curve_beside_the_leave_one_out() {
    let dir = tempfile::tempdir().unwrap();
    write_reaches(dir.path());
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
        "--out",
        out.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.path().join("experiment.json")).unwrap())
            .unwrap();
    let e = primos(&[
        "eval",
        d,
        "--basis",
        "8",
        "--components",
        "1,2,3",
        "--context-loo",
    ]);
    let eval: serde_json::Value = serde_json::from_str(&stdout(&e)).unwrap();
    assert_eq!(doc["context_loo"], eval["context_loo"]);
    let svg = std::fs::read_to_string(out.path().join("components.svg")).unwrap();
    assert!(
        svg.contains("from the context, leave-one-out"),
        "the curve is drawn"
    );
}
