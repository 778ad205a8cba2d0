//! The editor's state without any UI: refits, via-points, sampling and exports, each checked
//! against an independent computation from the model.

use std::sync::Arc;

use nalgebra::DVector;

use super::{Editor, FitSettings, STEPS};
use primos_math::basis::uniform_phases;
use primos_math::conditioning::ViaPoint;
use primos_math::rng::Rng;
use primos_robot::panda::builtin_panda;

fn editor() -> Editor {
    let (robot, _) = builtin_panda().unwrap();
    Editor::builtin(Arc::new(robot), FitSettings::default()).unwrap()
}

/// Ψ(ω̄ + Ωα) on the editor's grid, computed from the model alone.
fn trajectory_of(e: &Editor, alpha: &DVector<f64>) -> nalgebra::DMatrix<f64> {
    let m = e.model();
    let w = m.mean_weights() + m.components() * alpha;
    m.synthesizer(&uniform_phases(STEPS))
        .trajectory(&w)
        .unwrap()
}

#[test]
fn the_current_trajectory_is_the_sliders_alpha() {
    let mut e = editor();
    e.set_slider(0, 1.5).unwrap();
    e.set_slider(2, -0.7).unwrap();
    // α = μ + L·s with L the sampling factor of the distribution
    let d = e.distribution();
    let s = DVector::from_column_slice(e.sliders());
    let alpha = &d.mean + d.sampling_factor() * s;
    assert!((e.alpha() - &alpha).abs().max() < 1e-12);
    assert!((e.current() - trajectory_of(&e, &alpha)).abs().max() < 1e-9);
    // out-of-range components and non-finite values change nothing
    let before = e.current().clone();
    e.set_slider(99, 1.0).unwrap();
    e.set_slider(1, f64::NAN).unwrap();
    assert_eq!(e.current(), &before);
}

#[test]
fn a_refit_keeps_the_alphas_of_the_remaining_components() {
    let mut e = editor();
    for (c, v) in [(0, 1.5), (1, -0.5), (4, 2.0)] {
        e.set_slider(c, v).unwrap();
    }
    e.set_duration(6.0);
    e.set_visible(3, false);
    let settings = FitSettings {
        components: 3,
        ..e.settings().clone()
    };
    e.refit(settings.clone()).unwrap();
    assert_eq!(e.sliders(), [1.5, -0.5, 0.0]);
    assert_eq!(e.model().component_count(), 3);
    assert_eq!(e.settings(), &settings);
    assert_eq!((e.duration(), e.visible()[3]), (6.0, false));
    // the trajectory is the new model's at those sliders, not a stale one
    assert!((e.current() - trajectory_of(&e, &e.alpha())).abs().max() < 1e-9);
}

#[test]
fn a_failed_refit_leaves_the_state_as_it_was() {
    let mut e = editor();
    e.set_slider(1, 0.8).unwrap();
    e.add_via(ViaPoint::new(0.5, vec![(6, 2.0)], 1e-8).unwrap())
        .unwrap();
    e.draw_samples(4, 2).unwrap();
    let (current, sliders, samples) = (
        e.current().clone(),
        e.sliders().to_vec(),
        e.samples().to_vec(),
    );
    let settings = e.settings().clone();
    let bad = FitSettings {
        width: Some(-1.0),
        components: 2,
        ..settings.clone()
    };
    assert!(e.refit(bad).is_err());
    assert_eq!(e.settings(), &settings);
    assert_eq!(e.model().component_count(), 5);
    assert_eq!(
        (e.current(), e.sliders(), e.samples()),
        (&current, &sliders[..], &samples[..])
    );
    assert_eq!(e.vias().len(), 1);
}

#[test]
fn a_via_point_makes_the_current_trajectory_pass_through_it() {
    let mut e = editor();
    let (dof, target) = (6, 2.0);
    let free = e.frame_at(0.5)[dof];
    assert!(
        (free - target).abs() > 0.1,
        "the test needs a via away from the mean"
    );
    e.add_via(ViaPoint::new(0.5, vec![(dof, target)], 1e-8).unwrap())
        .unwrap();
    assert!((e.frame_at(0.5)[dof] - target).abs() < 1e-3);
    // the sliders move within the conditioned distribution: still through the via
    e.set_slider(0, 2.5).unwrap();
    e.set_slider(1, -2.0).unwrap();
    assert!((e.frame_at(0.5)[dof] - target).abs() < 1e-3);
    // the band narrows to the via's σ there
    let k = (STEPS - 1) / 2;
    assert!(e.band().1[(k, dof)] < 0.02, "{}", e.band().1[(k, dof)]);
    // moved far from the data: five components reach it to a few millimetres of a radian
    e.move_via(0, 0.3, 1.0).unwrap();
    assert!(
        (e.frame_at(0.3)[dof] - 1.0).abs() < 5e-3,
        "{}",
        e.frame_at(0.3)[dof]
    );
    e.remove_via(0).unwrap();
    assert!(e.vias().is_empty());
    assert_eq!(e.distribution(), e.model().alpha_distribution());
}

#[test]
fn samples_are_seeded_follow_the_distribution_and_map_to_trajectories() {
    let mut e = editor();
    e.draw_samples(5, 3).unwrap();
    let first = e.sample_alphas().to_vec();
    // independent: the model's sampler with the same seed
    let mut rng = Rng::new(3);
    let want = e
        .model()
        .sample(e.model().alpha_distribution(), &mut rng, 5);
    assert_eq!(first, want);
    for (a, s) in e.sample_alphas().iter().zip(e.samples()) {
        assert!((s - trajectory_of(&e, a)).abs().max() < 1e-9);
    }
    assert_eq!(e.ee_samples().len(), 5);
    // a via-point redraws them from the conditioned distribution, same count and seed
    e.add_via(ViaPoint::new(0.5, vec![(6, 2.0)], 1e-8).unwrap())
        .unwrap();
    assert_eq!(e.samples().len(), 5);
    assert_ne!(e.sample_alphas(), &first[..]);
    e.clear_samples();
    assert!(e.samples().is_empty() && e.ee_samples().is_empty());
    e.remove_via(0).unwrap();
    assert!(e.samples().is_empty(), "cleared samples stay cleared");
}

#[test]
fn exports_hold_the_movements_on_show() {
    let mut e = editor();
    e.set_slider(0, -1.0).unwrap();
    e.draw_samples(2, 8).unwrap();
    let t = e.export_trajectories(STEPS, e.model().duration()).unwrap();
    let names: Vec<&str> = t.trajectories.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["mean", "current", "sample_0", "sample_1"]);
    assert!((&t.trajectories[1].q - e.current()).abs().max() < 1e-12);
    assert_eq!(
        t.trajectories[2].alpha.as_ref(),
        Some(&e.sample_alphas()[0])
    );
    let ee = e.export_end_effector(11, 2.0).unwrap();
    assert_eq!((ee.t.len(), ee.paths.len()), (11, 4));
    assert!(ee.link.starts_with("panda_hand"), "{}", ee.link);
    // the current path's first point is forward kinematics of the trajectory's first frame
    let robot = e.robot();
    let q = primos_robot::mapping::pose_from_frame(robot, e.mapping(), &e.frame_at(0.0));
    let p = robot.forward(&q)[robot.end_effector()].translation.vector;
    let got = ee.paths[1].1[0];
    assert!((got[0] - p.x).abs() + (got[1] - p.y).abs() + (got[2] - p.z).abs() < 1e-12);
    assert!(e.export_trajectories(1_000_000, 1.0).is_err(), "too large");
}

#[test]
fn duration_and_phase_stay_in_range() {
    let mut e = editor();
    e.set_duration(-3.0);
    assert_eq!(e.duration(), 0.1);
    e.set_duration(f64::NAN);
    assert_eq!(e.duration(), 0.1);
    e.set_phase(1.7);
    assert_eq!(e.phase(), 1.0);
    e.set_phase(0.25);
    assert_eq!(e.robot_pose().len(), e.robot().joints.len());
}

#[test]
fn the_principal_movement_shown_is_the_mean_plus_and_minus_its_column() {
    let mut e = editor();
    e.show_principal(Some(1));
    let (plus, minus) = e.principal(1).unwrap();
    let mut unit = DVector::zeros(e.model().component_count());
    unit[1] = 1.0;
    assert!((plus - trajectory_of(&e, &unit)).abs().max() < 1e-9);
    assert!((minus - trajectory_of(&e, &(-unit))).abs().max() < 1e-9);
    assert_eq!(e.shown_principal(), Some(1));
    e.show_principal(Some(99));
    assert_eq!(e.shown_principal(), None);
}

#[test]
fn leaving_a_demonstration_out_refits_on_the_others_and_keeps_its_alpha_shown() {
    let mut e = editor();
    let before = e.model().mean_weights().clone();
    e.set_used(3, false).unwrap();
    assert_eq!(e.model().demo_count(), 15);
    assert_eq!(e.used().iter().filter(|u| !**u).count(), 1);
    assert_eq!(e.fitted_dataset().unwrap().len(), 15);
    // the model is the one of the other 15, fitted from scratch
    let ds = e.dataset().unwrap();
    let others = primos_math::Dataset::new(
        ds.dofs().to_vec(),
        (0..16)
            .filter(|&i| i != 3)
            .map(|i| ds.demos()[i].clone())
            .collect(),
    )
    .unwrap();
    let s = FitSettings::default();
    let params = primos_math::FitParams::new(s.basis, s.width, s.ridge).unwrap();
    let direct = primos_math::ProPrimos::fit(&others, &params, s.components).unwrap();
    assert!(
        (e.model().mean_weights() - direct.mean_weights())
            .abs()
            .max()
            < 1e-9
    );
    assert!((e.model().mean_weights() - &before).abs().max() > 1e-6);
    // every demonstration keeps an α under the model, the left-out one too
    assert_eq!(e.demo_alphas().len(), 16);
    assert!(e.inspection_row(3).is_none() && e.inspection_row(4).is_some());
    // the last demonstration cannot be left out; the editor stays as it was
    let mut one = editor();
    for i in 0..15 {
        one.set_used(i, false).unwrap();
    }
    assert!(one.set_used(15, false).is_err());
    assert_eq!(one.model().demo_count(), 1);
}

#[test]
fn a_selected_demonstration_is_reconstructed_and_the_sliders_reach_its_alpha() {
    let mut e = editor();
    e.select(Some(5));
    let alpha = e.demo_alphas()[5].clone();
    // its α is Eq. 7's for its own fit
    let fit = primos_math::ridge::fit_demo(
        e.model().basis(),
        e.model().params().ridge(),
        &e.dataset().unwrap().demos()[5],
    )
    .unwrap();
    let m = e.model();
    let direct =
        primos_math::primos::alpha(m.components(), m.mean_weights(), &fit, m.params().ridge())
            .unwrap();
    assert!((&alpha - &direct).abs().max() < 1e-9);
    let rec = e.selected_reconstruction().unwrap().clone();
    assert!((&rec - trajectory_of(&e, &alpha)).abs().max() < 1e-9);
    let missed = e.sliders_to_demo(5).unwrap();
    assert!(missed < 1e-9, "{missed}");
    assert!((e.current() - &rec).abs().max() < 1e-8);
    assert_eq!(e.selected_demo(), Some(5));
}

#[test]
fn replay_plays_the_recorded_joints_over_the_demonstrations_duration() {
    let mut e = editor();
    let demo = e.dataset().unwrap().demos()[2].clone();
    e.replay(2);
    assert_eq!(e.replaying(), Some(2));
    assert_eq!(e.duration(), demo.duration());
    // at phase 1 the arm is at the last recorded frame
    e.set_phase(1.0);
    let last: Vec<f64> = demo.q().row(demo.frames() - 1).iter().copied().collect();
    let want = primos_robot::mapping::pose_from_frame(e.robot(), e.mapping(), &last);
    assert!(
        e.robot_pose()
            .iter()
            .zip(&want)
            .all(|(a, b)| (a - b).abs() < 1e-12)
    );
    // a slider move hands the arm back to the sliders' trajectory
    e.set_slider(0, 1.0).unwrap();
    assert_eq!(e.replaying(), None);
}

#[test]
fn held_out_errors_come_one_step_at_a_time() {
    let mut e = editor();
    assert!(e.inspection_pending());
    let total = e.inspection().unwrap().total_steps();
    assert_eq!(total, 16);
    e.step_inspection().unwrap();
    assert_eq!(e.inspection().unwrap().done_steps(), 1);
    for _ in 1..total {
        e.step_inspection().unwrap();
    }
    assert!(!e.inspection_pending());
    assert!(e.inspection_row(0).unwrap().loo_nrmse.is_some());
}
