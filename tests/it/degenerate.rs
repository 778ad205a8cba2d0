//! Degenerate data gives a result or a clear error, never NaN or a panic.

use nalgebra::DMatrix;
use primos::math::evaluation::{EvalRequest, evaluate};
use primos::math::rng::Rng;
use primos::math::synthetic::wave_dataset;
use primos::math::trajectory::TimeGrid;
use primos::math::{Dataset, Demonstration, FitParams, MathError, ProPrimos};

fn all_finite(model: &ProPrimos) -> bool {
    let a = model.alpha_distribution();
    model
        .components()
        .iter()
        .chain(model.mean_weights().iter())
        .chain(a.mean.iter())
        .chain(a.cov.iter())
        .all(|v| v.is_finite())
}

fn sample_is_finite(model: &ProPrimos) -> bool {
    let grid = TimeGrid::uniform(1.0, 20).unwrap();
    let synth = model.synthesizer(grid.phases());
    model
        .sample(model.alpha_distribution(), &mut Rng::new(1), 3)
        .iter()
        .all(|a| {
            synth
                .trajectory(&model.weights(a).unwrap())
                .unwrap()
                .iter()
                .all(|v| v.is_finite())
        })
}

fn report_is_finite(ds: &Dataset, params: &FitParams, loo: bool) -> Result<(), MathError> {
    let ev = evaluate(
        ds,
        params,
        &EvalRequest {
            components: None,
            loo,
            cpca: Some((vec![1, 2], vec![3])),
            cpca_width: None,
            normalisation: Default::default(),
            bound: false,
            bound_grid: None,
        },
    )?;
    assert!(ev.promp.nrmse.is_finite());
    for r in &ev.primos {
        assert!(r.nrmse.is_finite() && r.explained_variance.is_finite());
        assert!(r.loo_nrmse.is_none_or(f64::is_finite));
    }
    assert!(ev.cpca.iter().all(|r| r.nrmse.is_finite()));
    Ok(())
}

#[test]
fn one_demonstration() {
    let ds = wave_dataset(1, 3, 25).unwrap();
    let m = ProPrimos::fit(&ds, &FitParams::default(), 3).unwrap();
    assert!(all_finite(&m) && sample_is_finite(&m));
    report_is_finite(&ds, &FitParams::default(), false).unwrap();
    assert!(matches!(
        report_is_finite(&ds, &FitParams::default(), true),
        Err(MathError::LooNeedsTwo(1))
    ));
}

#[test]
fn identical_demonstrations() {
    let d = wave_dataset(1, 2, 30).unwrap().demos()[0].clone();
    let ds = Dataset::new(vec!["a".into(), "b".into()], vec![d.clone(), d.clone(), d]).unwrap();
    let m = ProPrimos::fit(&ds, &FitParams::default(), 2).unwrap();
    assert!(all_finite(&m) && sample_is_finite(&m));
    assert_eq!(m.explained_variance(), 1.0);
    report_is_finite(&ds, &FitParams::default(), true).unwrap();
}

#[test]
fn constant_joint() {
    let base = wave_dataset(4, 2, 30).unwrap();
    let demos = base
        .demos()
        .iter()
        .map(|d| {
            let mut q = d.q().clone();
            q.column_mut(1).fill(0.7);
            Demonstration::new(d.name(), d.t().to_vec(), q).unwrap()
        })
        .collect();
    let ds = Dataset::new(base.dofs().to_vec(), demos).unwrap();
    let m = ProPrimos::fit(&ds, &FitParams::default(), 2).unwrap();
    assert!(all_finite(&m) && sample_is_finite(&m));
    report_is_finite(&ds, &FitParams::default(), true).unwrap();
}

#[test]
fn all_values_constant_is_a_clear_error() {
    let d = Demonstration::new("c", vec![0.0, 1.0, 2.0], DMatrix::from_element(3, 2, 1.0)).unwrap();
    let ds = Dataset::new(vec!["a".into(), "b".into()], vec![d.clone(), d]).unwrap();
    let e = report_is_finite(&ds, &FitParams::default(), false).unwrap_err();
    assert!(e.to_string().contains("NRMSE is undefined"), "{e}");
}

#[test]
fn more_components_than_rank() {
    let ds = wave_dataset(3, 2, 30).unwrap(); // rank ≤ 2
    let m = ProPrimos::fit(&ds, &FitParams::default(), 10).unwrap();
    assert_eq!(m.component_count(), 10);
    assert!(all_finite(&m) && sample_is_finite(&m));
    assert!(m.eigenvalues()[3..].iter().all(|&l| l == 0.0));
}

#[test]
fn zero_ridge() {
    let ds = wave_dataset(5, 2, 40).unwrap();
    let params = FitParams::new(8, None, 0.0).unwrap();
    let m = ProPrimos::fit(&ds, &params, 6).unwrap();
    assert!(all_finite(&m) && sample_is_finite(&m));
    report_is_finite(&ds, &params, true).unwrap();
    // λ = 0 with fewer frames than basis functions is singular: a clear error
    let short = wave_dataset(3, 1, 4).unwrap();
    let e = ProPrimos::fit(&short, &params, 2).unwrap_err();
    assert!(
        matches!(
            e,
            MathError::SingularFit {
                frames: 4,
                basis: 8,
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn two_frame_demonstrations() {
    let ds = wave_dataset(4, 3, 2).unwrap();
    let m = ProPrimos::fit(&ds, &FitParams::default(), 3).unwrap();
    assert!(all_finite(&m) && sample_is_finite(&m));
    report_is_finite(&ds, &FitParams::default(), true).unwrap();
}
