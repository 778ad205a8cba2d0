//! `primos sample A --coactivate B` (SPEC §5, §13): the co-activated mean and per-step standard
//! deviations checked against the product of the two step Gaussians computed here with explicit
//! Ψ_z, covariances and inverses; (1, 0) and (0, 1) give each model alone.

use nalgebra::{DMatrix, DVector};
use primos::io::{model_to_json, parse_trajectories};
use primos::math::synthetic::wave_dataset;
use primos::math::{FitParams, ProPrimos};

use crate::common::{primos, stderr};

/// N(Ψ_z(ω̄ + Ωμ_α), Ψ_zΩΣ_αΩᵀΨ_zᵀ + V·I) with Ψ_z = I_d ⊗ φ(z)ᵀ written out.
fn step(m: &ProPrimos, z: f64, v: f64) -> (DVector<f64>, DMatrix<f64>) {
    let phi = m.basis().eval(z);
    let (n, d) = (phi.len(), m.dofs().len());
    let mut psi = DMatrix::zeros(d, n * d);
    for j in 0..d {
        for i in 0..n {
            psi[(j, j * n + i)] = phi[i];
        }
    }
    let a = m.alpha_distribution();
    let omega = m.components();
    let mean = &psi * (m.mean_weights() + omega * &a.mean);
    let cov =
        &psi * omega * &a.cov * omega.transpose() * psi.transpose() + DMatrix::identity(d, d) * v;
    (mean, cov)
}

fn product(
    (m1, s1): &(DVector<f64>, DMatrix<f64>),
    a1: f64,
    (m2, s2): &(DVector<f64>, DMatrix<f64>),
    a2: f64,
) -> (DVector<f64>, DMatrix<f64>) {
    let (p1, p2) = (
        s1.clone().try_inverse().unwrap(),
        s2.clone().try_inverse().unwrap(),
    );
    let cov = (&p1 * a1 + &p2 * a2).try_inverse().unwrap();
    let mean = &cov * (&p1 * m1 * a1 + &p2 * m2 * a2);
    (mean, cov)
}

struct Case {
    dir: tempfile::TempDir,
    a: ProPrimos,
    b: ProPrimos,
}

impl Case {
    fn new() -> Self {
        let dir = tempfile::tempdir().unwrap();
        let params = FitParams::new(8, None, 1e-6).unwrap();
        let a = ProPrimos::fit(&wave_dataset(7, 3, 40).unwrap(), &params, 3).unwrap();
        let b = ProPrimos::fit(&wave_dataset(11, 3, 40).unwrap(), &params, 2).unwrap();
        std::fs::write(dir.path().join("a.json"), model_to_json(&a).unwrap()).unwrap();
        std::fs::write(dir.path().join("b.json"), model_to_json(&b).unwrap()).unwrap();
        Self { dir, a, b }
    }

    fn run(&self, extra: &[&str]) -> primos::io::Trajectories {
        let p = |n: &str| self.dir.path().join(n).to_str().unwrap().to_string();
        let (a, b, out) = (p("a.json"), p("b.json"), p("c.json"));
        let mut args = vec!["sample", &a, "--coactivate", &b, "--steps", "9", "-o", &out];
        args.extend_from_slice(extra);
        let o = primos(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        parse_trajectories("c.json", &std::fs::read(&out).unwrap()).unwrap()
    }
}

fn check(t: &primos::io::Trajectories, want: impl Fn(usize, f64) -> (DVector<f64>, DMatrix<f64>)) {
    let c = &t.trajectories[0];
    assert_eq!(c.name, "coactivation");
    let std = c.std.as_ref().unwrap();
    for k in 0..t.t.len() {
        let z = k as f64 / (t.t.len() - 1) as f64;
        let (mean, cov) = want(k, z);
        for j in 0..mean.len() {
            let scale = mean[j].abs().max(1.0);
            assert!(
                (c.q[(k, j)] - mean[j]).abs() < 1e-6 * scale,
                "step {k} DoF {j}: {} vs {}",
                c.q[(k, j)],
                mean[j]
            );
            let sd = cov[(j, j)].sqrt();
            assert!(
                (std[(k, j)] - sd).abs() < 1e-6 * sd.max(1e-3),
                "step {k} DoF {j}: {} vs {sd}",
                std[(k, j)]
            );
        }
    }
}

#[test]
fn constant_and_blended_activations_are_the_product_of_the_step_gaussians() {
    let c = Case::new();
    let v = 1e-6;
    let t = c.run(&["--activation", "0.3,0.8"]);
    assert!(
        (t.t[8] - c.a.duration()).abs() < 1e-12,
        "the first model's duration"
    );
    check(&t, |_, z| {
        product(&step(&c.a, z, v), 0.3, &step(&c.b, z, v), 0.8)
    });
    let t = c.run(&[
        "--activation",
        "blend",
        "--noise",
        "1e-4",
        "--duration",
        "2",
    ]);
    assert!((t.t[8] - 2.0).abs() < 1e-12);
    check(&t, |_, z| {
        product(&step(&c.a, z, 1e-4), 1.0 - z, &step(&c.b, z, 1e-4), z)
    });
    // each alone: (1, 0) is A's own distribution, (0, 1) B's
    check(&c.run(&["--activation", "1,0"]), |_, z| step(&c.a, z, v));
    check(&c.run(&["--activation", "0,1"]), |_, z| step(&c.b, z, v));
}

#[test]
fn bad_activations_and_other_dofs_are_refused_in_words() {
    let c = Case::new();
    let p = |n: &str| c.dir.path().join(n).to_str().unwrap().to_string();
    let other = ProPrimos::fit(
        &wave_dataset(7, 2, 40).unwrap(),
        &FitParams::new(8, None, 1e-6).unwrap(),
        2,
    )
    .unwrap();
    std::fs::write(p("two.json"), model_to_json(&other).unwrap()).unwrap();
    for (b, act, words) in [
        ("b.json", "0,0", "not both 0"),
        ("b.json", "1.5,0", "in [0, 1]"),
        ("b.json", "half", "or blend"),
        ("two.json", "blend", "the same DoFs"),
    ] {
        let o = primos(&[
            "sample",
            &p("a.json"),
            "--coactivate",
            &p(b),
            "--activation",
            act,
            "-o",
            &p("x.json"),
        ]);
        assert_eq!(o.status.code(), Some(2), "{act}");
        assert!(stderr(&o).contains(words), "{}", stderr(&o));
    }
    // the grid is checked as sample's own: no null, equal or decreasing time stamps, no giant
    // request (each step a 3 × 3 covariance)
    for (option, value, words) in [
        ("--duration", "nan", "duration"),
        ("--duration", "inf", "duration"),
        ("--duration", "0", "duration"),
        ("--duration", "-1", "duration"),
        ("--duration", "5e-324", "increas"),
        ("--steps", "1000000000", "would be"),
        ("--steps", "18446744073709551615", "would be"),
    ] {
        let given = format!("{option}={value}");
        let o = primos(&[
            "sample",
            &p("a.json"),
            "--coactivate",
            &p("b.json"),
            "--activation",
            "blend",
            &given,
            "-o",
            &p("x.json"),
        ]);
        assert_eq!(o.status.code(), Some(2), "{option} {value}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(words),
            "{option} {value}: {}",
            stderr(&o)
        );
        assert!(!std::path::Path::new(&p("x.json")).exists());
    }
}
