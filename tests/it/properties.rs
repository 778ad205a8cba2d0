//! Invariants checked on random inputs (proptest).

use nalgebra::DVector;
use primos::io::{NamedTrajectory, Trajectories, parse_trajectories, trajectories_to_json};
use primos::math::basis::phases;
use primos::math::conditioning::ViaPoint;
use primos::math::primos::{alpha, weights_of};
use primos::math::synthetic::wave_dataset;
use primos::math::trajectory::Synthesizer;
use primos::math::{FitParams, PrincipalMovements, ProMp, ProPrimos};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// With every component (n_c = rank) and no regularization, PriMos reproduces the ProMP's
    /// own reconstruction of each demonstration.
    #[test]
    fn full_rank_reproduces_promp(m in 2usize..8, d in 1usize..4, n in 2usize..7, frames in 12usize..40) {
        let ds = wave_dataset(m, d, frames.max(n + 2)).unwrap();
        let params = FitParams::new(n, None, 0.0).unwrap();
        let promp = ProMp::fit(&ds, &params).unwrap();
        let pm = PrincipalMovements::fit(&promp);
        prop_assume!(pm.rank() > 0);
        let omega = pm.components(pm.rank()).unwrap();
        for (demo, fit) in ds.demos().iter().zip(promp.fits()) {
            let a = alpha(&omega, pm.mean_weights(), fit, 0.0).unwrap();
            let synth = Synthesizer::new(promp.basis(), &phases(demo.t()), d);
            let via = synth.trajectory(&weights_of(pm.mean_weights(), &omega, &a)).unwrap();
            let direct = synth.trajectory(&fit.weights).unwrap();
            let scale = direct.abs().max().max(1.0);
            prop_assert!((via - direct).abs().max() < 1e-6 * scale);
        }
    }

    /// Conditioning never increases the variance at the via-point, for any DoF and phase.
    #[test]
    fn conditioning_never_increases_variance(z in 0.0f64..=1.0, dof in 0usize..3, target in -2.0f64..2.0, var in 1e-8f64..1.0, nc in 1usize..5) {
        let ds = wave_dataset(9, 3, 30).unwrap();
        let model = ProPrimos::fit(&ds, &FitParams::new(7, None, 1e-6).unwrap(), nc).unwrap();
        let via = ViaPoint::new(z, vec![(dof, target)], var).unwrap();
        let cond = model.condition(model.alpha_distribution(), &[via]).unwrap();
        let synth = model.synthesizer(&[z]);
        let (_, before) = model.band(model.alpha_distribution(), &synth).unwrap();
        let (_, after) = model.band(&cond, &synth).unwrap();
        for k in 0..3 {
            prop_assert!(after[(0, k)] <= before[(0, k)] * (1.0 + 1e-9) + 1e-12);
        }
    }

    /// Whatever floats are written, reading the file back gives the same bits.
    #[test]
    fn trajectories_round_trip_bit_exact(values in proptest::collection::vec(any::<f64>().prop_filter("finite", |v| v.is_finite()), 6), alpha in proptest::collection::vec(-1e300f64..1e300, 2)) {
        let t = Trajectories {
            dofs: vec!["a".into(), "b".into()],
            t: vec![0.0, 0.5, 1.0],
            trajectories: vec![NamedTrajectory {
                name: "x".into(),
                alpha: Some(DVector::from_vec(alpha)),
                q: nalgebra::DMatrix::from_row_slice(3, 2, &values),
                limits: None,
            }],
            ..Trajectories::default()
        };
        let back = parse_trajectories("t.json", trajectories_to_json(&t).unwrap().as_bytes()).unwrap();
        let bits = |t: &Trajectories| t.trajectories[0].q.iter().chain(t.trajectories[0].alpha.as_ref().unwrap().iter()).map(|v| v.to_bits()).collect::<Vec<_>>();
        prop_assert_eq!(bits(&back), bits(&t));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    /// A damaged COLLADA file (cut anywhere, bytes changed anywhere, around its `<asset>` in
    /// particular) gives a mesh or a warning, never a panic.
    #[test]
    fn damaged_collada_never_panics(
        cut in 0usize..2000,
        edits in proptest::collection::vec((0usize..2000, any::<u8>()), 0..6),
    ) {
        let mut bytes = std::fs::read(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/fuzz/seeds/mesh/triangle_mm_yup.dae"
        ))
        .unwrap()
        .split_off(1);
        for (at, b) in edits {
            let i = at % bytes.len();
            bytes[i] = b;
        }
        bytes.truncate(cut.min(bytes.len()));
        if let Ok(mesh) = primos::robot::mesh::parse_mesh("x.dae", &bytes, [1.0; 3]) {
            prop_assert!(mesh.indices.iter().all(|&i| (i as usize) < mesh.positions.len()));
        }
    }
}
