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
                std: None,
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

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// Damaged motion-capture files (issue 25: the fuzz seeds cut anywhere and with bytes changed
    /// anywhere) give a skeleton, a motion or an error naming the file, never a panic.
    #[test]
    fn damaged_skeletons_and_motions_never_panic(
        which in 0usize..3,
        cut in 0usize..12000,
        edits in proptest::collection::vec((0usize..12000, prop::sample::select(b" 0123456789.-:(){}\nabcrxyzXYZ#inf".to_vec())), 0..8),
    ) {
        let (file, seed) = [
            ("cmu.asf", include_str!("../../fuzz/seeds/asf/cmu.asf")),
            ("two_frames.amc", include_str!("../../fuzz/seeds/amc/two_frames.amc")),
            ("arm.bvh", include_str!("../../fuzz/seeds/bvh/arm.bvh")),
        ][which];
        let mut bytes = seed.as_bytes().to_vec();
        for (at, b) in edits {
            let i = at % bytes.len();
            bytes[i] = b;
        }
        bytes.truncate(cut.min(bytes.len()));
        let text = String::from_utf8_lossy(&bytes);
        let named = |e: String| -> Result<(), TestCaseError> {
            prop_assert!(e.starts_with(file), "{}", e);
            Ok(())
        };
        match which {
            0 => match primos::robot::Robot::from_asf(file, &text) {
                Ok(robot) => {
                    let q = vec![0.3; robot.joints.len()];
                    prop_assert!(robot.forward(&q).iter().all(|p| p.translation.vector.iter().all(|v| v.is_finite())));
                }
                Err(e) => named(e.to_string())?,
            },
            1 => {
                let skeleton = primos::io::amc::SkeletonText {
                    file: "s.asf".into(),
                    text: AMC_SKELETON.into(),
                };
                if let Err(e) = primos::io::amc::parse_amc(file, &text, &skeleton, 120.0) {
                    named(e.to_string())?;
                }
            }
            _ => match primos::io::bvh::parse_bvh(file, &text) {
                Ok(bvh) => {
                    let _ = bvh.demonstration(file);
                    if let Err(e) = primos::robot::Robot::from_bvh_hierarchy(file, &bvh) {
                        named(e.to_string())?;
                    }
                }
                Err(e) => named(e.to_string())?,
            },
        }
    }
}

/// The skeleton the AMC seed is on (the AMC fuzz target's).
const AMC_SKELETON: &str = ":units\n  length 0.45\n  angle deg\n:root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n:bonedata\n  begin\n    name a\n    direction 0 1 0\n    length 2\n    axis 0 0 20 XYZ\n    dof rx rz\n    limits (-10 20)\n           (-inf inf)\n  end\n:hierarchy\n  begin\n    root a\n  end\n";
