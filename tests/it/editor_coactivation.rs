//! *Co-activate with…* in the editor (SPEC §5, §13): a second model of the same DoFs; at
//! activations (1, 0) and (0, 1) the plots show each primitive alone, a cross-fade goes from one
//! to the other, the arm's trajectory and the export follow; other DoFs are refused in words.

use primos::app::Action;
use primos::app::action::Picked;
use primos::app::editor::Activation;
use primos::io::model_to_json;
use primos::math::synthetic::pouring_dataset;
use primos::math::{FitParams, ProPrimos};

use crate::common::editor::harness;

fn second_model() -> ProPrimos {
    let ds = pouring_dataset(9).unwrap();
    // the pourings of 4 s, at 1.5 s: another primitive of the same joints
    let slow: Vec<_> = ds
        .demos()
        .iter()
        .map(|d| {
            let t: Vec<f64> = d.t().iter().map(|t| t * 0.5 + 0.2).collect();
            primos::math::Demonstration::new(d.name(), t, d.q().map(|v| 0.8 * v - 0.1)).unwrap()
        })
        .collect();
    let ds = primos::math::Dataset::new(ds.dofs().to_vec(), slow).unwrap();
    ProPrimos::fit(&ds, &FitParams::default(), 3).unwrap()
}

#[test]
fn co_activation_shows_each_primitive_alone_at_the_ends_and_blends_between() {
    let mut h = harness();
    let second = second_model();
    let bytes = model_to_json(&second).unwrap().into_bytes();
    let alone = h.state().editor().band().clone();
    h.state_mut()
        .apply(Action::CoactivateWith(Picked::from_bytes("b.json", bytes)));
    h.run();
    let e = h.state().editor();
    assert_eq!(e.coactivation(), Some(("b.json", Activation::Blend)));
    assert_eq!(
        e.current(),
        &e.band().0,
        "the arm plays the co-activated mean"
    );
    // the cross-fade: the first primitive at the start, the second at the end
    let last = e.band().0.nrows() - 1;
    let synth = second.synthesizer(&[1.0]);
    let end = synth
        .trajectory(&second.weights(&second.alpha_distribution().mean).unwrap())
        .unwrap();
    for j in 0..7 {
        assert!((e.band().0[(0, j)] - alone.0[(0, j)]).abs() < 1e-6);
        assert!((e.band().0[(last, j)] - end[(0, j)]).abs() < 1e-6);
    }
    // (1, 0): the movement alone
    h.state_mut()
        .apply(Action::SetActivation(Activation::Constant(1.0, 0.0)));
    let e = h.state().editor();
    assert!((&e.band().0 - &alone.0).abs().max() < 1e-9);
    // the export writes it first, with its σ
    let t = e.export_trajectories(50, 2.0).unwrap();
    assert_eq!(t.trajectories[0].name, "coactivation");
    assert!(t.trajectories[0].std.is_some());
    // stop: the movement alone again
    h.state_mut().apply(Action::StopCoactivation);
    let e = h.state().editor();
    assert!(e.coactivation().is_none());
    assert_eq!(e.band(), &alone);
}

#[test]
fn a_second_primitive_of_other_dofs_is_refused_and_nothing_changes() {
    let mut h = harness();
    let ds = primos::math::synthetic::wave_dataset(5, 2, 30).unwrap();
    let other = ProPrimos::fit(&ds, &FitParams::default(), 2).unwrap();
    let bytes = model_to_json(&other).unwrap().into_bytes();
    let before = h.state().editor().band().clone();
    h.state_mut()
        .apply(Action::CoactivateWith(Picked::from_bytes("w.json", bytes)));
    let app = h.state();
    assert!(app.editor().coactivation().is_none());
    assert_eq!(app.editor().band(), &before);
    let said = app.message().unwrap_or_default();
    assert!(said.contains("the same DoFs in the same order"), "{said}");
}
