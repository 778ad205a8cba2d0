//! *Predict from its beginning* in the editor (SPEC §13, "Partial observation"): the selected
//! demonstration's first ⌈F·T⌉ frames observed, the duration and α found as `math::prediction`
//! finds them, the band, the bold line and the duration on show following; the fraction slider,
//! the selection, a refit without the demonstration and *Stop*.

use eframe::egui;
use egui_kittest::kittest::Queryable;
use primos::app::Action;
use primos::app::action::Tab;
use primos::math::prediction::{
    DEFAULT_NOISE, Observation, default_grid, observed_frames, predict,
};

use crate::common::editor::harness;

/// The prediction `math::prediction` makes of demonstration `i`'s first F with the editor's
/// model and prior.
fn expected(
    app: &primos::app::PrimosApp,
    prior: &primos::math::Gaussian,
    i: usize,
    f: f64,
) -> primos::math::prediction::Prediction {
    let e = app.editor();
    let demo = &e.dataset().unwrap().demos()[i];
    let seen = observed_frames(f, demo.frames());
    let y = demo.q().rows(0, seen).into_owned();
    let dofs: Vec<usize> = (0..e.dofs()).collect();
    let obs = Observation {
        t: &demo.t()[..seen],
        y: &y,
        dofs: &dofs,
    };
    let grid = default_grid(e.model().duration()).unwrap();
    predict(e.model(), prior, &obs, DEFAULT_NOISE, &grid).unwrap()
}

#[test]
fn a_demonstration_is_completed_from_its_beginning_and_the_view_follows() {
    let mut h = harness();
    let prior = h.state().editor().distribution().clone();
    let (duration, band) = {
        let e = h.state().editor();
        (e.duration(), e.band().clone())
    };
    // the Demonstrations tab's button on the selected demonstration
    h.state_mut().apply(Action::ShowTab(Tab::Demonstrations));
    h.state_mut().apply(Action::SelectDemo(Some(2)));
    // the tab computes a held-out error a frame: stepped until they are all known
    while h.state().editor().inspection_pending() {
        h.step();
    }
    h.run();
    h.get_by_label("Predict from its beginning").click();
    h.run_steps(2);
    assert!(
        h.state().editor().prediction().is_some(),
        "{:?}",
        h.state().message()
    );
    assert_eq!(h.state().tab(), Tab::Plots, "the joint plots are shown");
    h.run();
    let want = expected(h.state(), &prior, 2, 0.5);
    let e = h.state().editor();
    let view = e.prediction().expect("predicting");
    assert_eq!((view.demo, view.fraction), (2, 0.5));
    let frames = e.dataset().unwrap().demos()[2].frames();
    assert_eq!(view.observed, frames.div_ceil(2));
    let found = view.found.as_ref().unwrap();
    assert_eq!(found.duration, want.duration);
    assert_eq!(found.log_likelihood, want.log_likelihood);
    assert_eq!(
        e.duration(),
        want.duration,
        "the plots' time is the prediction's"
    );
    assert!((&e.distribution().mean - &want.alpha.mean).abs().max() < 1e-12);
    assert!((&e.distribution().cov - &want.alpha.cov).abs().max() < 1e-12);
    // the bold line is the prediction's mean (the sliders at 0), the band its ±σ
    let w = e.model().weights(&want.alpha.mean).unwrap();
    let q = e
        .model()
        .synthesizer(&[0.0, 0.5, 1.0])
        .trajectory(&w)
        .unwrap();
    let last = e.current().nrows() - 1;
    for j in 0..e.dofs() {
        assert!((e.current()[(last, j)] - q[(2, j)]).abs() < 1e-9);
        assert!((e.band().0[(0, j)] - q[(0, j)]).abs() < 1e-9);
    }
    assert!(
        (&e.band().1 - &band.1).abs().max() > 1e-6,
        "the band narrowed to the frames seen"
    );
    // the joint plots are on show and draw the frames seen
    assert!(!h.state().state().plots.selection_drawn().is_empty());

    // the panel's fraction slider (shown in percent)
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "observed")
        .set_value_accesskit(0.2);
    h.run();
    let want = expected(h.state(), &prior, 2, 0.2);
    let e = h.state().editor();
    let view = e.prediction().unwrap();
    assert!((view.fraction - 0.2).abs() < 1e-12);
    assert_eq!(view.observed, observed_frames(0.2, frames));
    assert_eq!(view.found.as_ref().unwrap().duration, want.duration);
    assert!((&e.distribution().mean - &want.alpha.mean).abs().max() < 1e-9);
    assert!(
        h.query_by_label_contains("frames seen").is_some(),
        "the panel says how much is seen"
    );

    // nothing seen: the prior, at the duration on show before
    h.state_mut().apply(Action::Predict {
        demo: 2,
        fraction: 0.0,
    });
    let e = h.state().editor();
    assert!(e.prediction().unwrap().found.is_none());
    assert_eq!(e.duration(), duration);
    assert!((&e.distribution().mean - &prior.mean).abs().max() < 1e-12);

    // another selection moves the prediction to it; clearing the selection stops it
    h.state_mut().apply(Action::Predict {
        demo: 2,
        fraction: 0.6,
    });
    h.state_mut().apply(Action::SelectDemo(Some(4)));
    let want = expected(h.state(), &prior, 4, 0.6);
    let e = h.state().editor();
    assert_eq!(e.prediction().unwrap().demo, 4);
    assert_eq!(e.duration(), want.duration);
    h.state_mut().apply(Action::SelectDemo(None));
    let e = h.state().editor();
    assert!(e.prediction().is_none());
    assert_eq!(e.duration(), duration, "the duration on show before");
    assert_eq!(e.band(), &band, "the prior's band again");
}

#[test]
fn a_demonstration_left_out_of_the_fit_is_predicted_unseen_and_stop_restores_the_prior() {
    let mut h = harness();
    let (duration, band) = {
        let e = h.state().editor();
        (e.duration(), e.band().clone())
    };
    h.state_mut().apply(Action::Predict {
        demo: 3,
        fraction: 0.4,
    });
    assert_eq!(h.state().editor().selected_demo(), Some(3));
    h.run();
    let paths = primos::app::view3d::scene::scene_paths(h.state().editor());
    let observed = &h.state().editor().prediction().unwrap().observed_path;
    assert!(!observed.is_empty(), "the hand's path over the frames seen");
    assert!(paths.iter().any(|p| &p.points == observed), "drawn in 3D");
    // the panel's button: a refit without it, the prediction kept
    h.get_by_label("predict it unseen").click();
    h.run();
    let e = h.state().editor();
    assert!(!e.used()[3]);
    assert_eq!(e.model().demo_count(), e.dataset().unwrap().len() - 1);
    let prior = e.model().alpha_distribution().clone();
    let want = expected(h.state(), &prior, 3, 0.4);
    let e = h.state().editor();
    assert_eq!(
        e.prediction().unwrap().found.as_ref().unwrap().duration,
        want.duration
    );
    assert!((&e.distribution().mean - &want.alpha.mean).abs().max() < 1e-9);
    assert!(
        h.query_by_label("left out of the fit: predicted unseen")
            .is_some()
    );
    // Stop: the prior of the refitted model, at the duration before
    h.get_by_label("Stop predicting").click();
    h.run();
    let e = h.state().editor();
    assert!(e.prediction().is_none());
    assert_eq!(e.duration(), duration);
    assert!((&e.distribution().mean - &prior.mean).abs().max() < 1e-12);
    assert!(
        (&e.band().1 - &band.1).abs().max() > 0.0,
        "refitted without it"
    );
}

#[test]
fn a_bad_fraction_is_refused_in_words_and_nothing_changes() {
    let mut h = harness();
    let before = h.state().editor().band().clone();
    h.state_mut().apply(Action::Predict {
        demo: 1,
        fraction: 1.5,
    });
    let app = h.state();
    assert!(app.editor().prediction().is_none());
    assert_eq!(app.editor().band(), &before);
    let msg = app.message().expect("said in words");
    assert!(msg.contains("1.5"), "{msg}");
}
