//! The editor's task-space via-points and limit reports, against forward kinematics and limit
//! checks computed here from the model, the robot and its URDF limits.

use std::sync::Arc;

use nalgebra::{DMatrix, DVector, Vector3};

use super::{Editor, FitSettings};
use primos_math::limits::{DofBounds, check};
use primos_math::rng::Rng;
use primos_robot::mapping::pose_from_frame;
use primos_robot::panda::builtin_panda;

fn editor() -> Editor {
    let (robot, _) = builtin_panda().unwrap();
    Editor::builtin(Arc::new(robot), FitSettings::default()).unwrap()
}

/// Where α's movement puts `link` at `phase`, from the model and FK alone.
fn link_position(e: &Editor, alpha: &DVector<f64>, phase: f64, link: usize) -> Vector3<f64> {
    let m = e.model();
    let q = m
        .synthesizer(&[phase])
        .trajectory(&m.weights(alpha).unwrap())
        .unwrap();
    let frame: Vec<f64> = q.row(0).iter().copied().collect();
    let pose = pose_from_frame(e.robot(), e.mapping(), &frame);
    e.robot().forward(&pose)[link].translation.vector
}

/// The end effector of α's movement at `phase`.
fn end_effector(e: &Editor, alpha: &DVector<f64>, phase: f64) -> Vector3<f64> {
    link_position(e, alpha, phase, e.robot().end_effector())
}

#[test]
fn placing_the_end_effector_conditions_the_mean_through_the_kinematics() {
    let mut e = editor();
    // a target a movement of the model meets: a sample's end effector at 0.6
    let sample = e
        .model()
        .sample(e.distribution(), &mut Rng::new(8), 1)
        .remove(0);
    let target = end_effector(&e, &sample, 0.6);
    let before = end_effector(&e, &e.distribution().mean.clone(), 0.6);
    assert!((before - target).norm() > 5e-3);
    e.place_task_via(0.6, target).unwrap();
    assert_eq!(e.task_vias().len(), 1);
    let mean = e.distribution().mean.clone();
    let got = end_effector(&e, &mean, 0.6);
    assert!((got - target).norm() < 1e-3, "{} m", (got - target).norm());
    let o = e.task_outcomes()[0];
    assert!(o.reached && (o.position - got).norm() < 1e-9);
    // the sliders at 0 are that mean: the current trajectory goes there too
    assert!((e.handle_position().is_some()));
    // placing again at the same phase moves the via, it does not add one
    let other = end_effector(&e, &sample, 0.6) + Vector3::new(0.0, 0.0, 0.01);
    e.place_task_via(0.6 + 0.5 * super::SAME_PHASE, other)
        .unwrap();
    assert_eq!(e.task_vias().len(), 1);
    assert_eq!(e.task_vias()[0].target, other);
    // typed coordinates, then delete
    e.set_task_target(0, target).unwrap();
    assert!((end_effector(&e, &e.distribution().mean.clone(), 0.6) - target).norm() < 1e-3);
    // a refit keeps it
    let mut settings = e.settings().clone();
    settings.components = 6;
    e.refit(settings).unwrap();
    assert_eq!(e.task_vias().len(), 1);
    assert!((end_effector(&e, &e.distribution().mean.clone(), 0.6) - target).norm() < 1e-3);
    e.remove_task_via(0).unwrap();
    assert!(e.task_vias().is_empty() && e.task_outcomes().is_empty());
    assert_eq!(e.distribution(), e.model().alpha_distribution());
}

#[test]
fn a_task_space_via_can_place_another_link() {
    let mut e = editor();
    let link7 = e.robot().link("panda_link7").unwrap();
    let sample = e
        .model()
        .sample(e.distribution(), &mut Rng::new(5), 1)
        .remove(0);
    let target = link_position(&e, &sample, 0.4, link7);
    e.place_task_via(0.4, target).unwrap();
    e.set_task_link(0, link7).unwrap();
    assert_eq!(e.task_vias()[0].link, link7);
    let got = link_position(&e, &e.distribution().mean.clone(), 0.4, link7);
    assert!((got - target).norm() < 1e-3, "{} m", (got - target).norm());
    assert_eq!(e.edit_state().task_vias[0].link, "panda_link7");
}

#[test]
fn task_vias_that_cannot_apply_say_why_and_leave_the_joint_vias() {
    let mut e = editor();
    let target = e.handle_position().unwrap() + Vector3::new(0.02, 0.0, 0.0);
    e.place_task_via(0.5, target).unwrap();
    for d in 0..e.dofs() {
        e.set_mapping(d, None).unwrap();
    }
    assert!(e.task_note().unwrap().contains("no DoF drives a joint"));
    assert_eq!(e.distribution(), e.model().alpha_distribution());
    // adding one now is refused and changes nothing
    let err = e.place_task_via(0.2, target).unwrap_err();
    assert!(err.to_string().contains("no DoF drives"));
    assert_eq!(e.task_vias().len(), 1);
    e.auto_mapping().unwrap();
    assert!(e.task_note().is_none());
    assert!(e.task_outcomes()[0].reached);
}

/// The bounds of each DoF from the URDF's joints by name (the pouring set's DoFs are named
/// after the Panda's joints).
fn bounds_by_name(e: &Editor) -> Vec<DofBounds> {
    e.dof_names()
        .iter()
        .map(|name| {
            let j = &e.robot().joints[e.robot().joint(name).unwrap()];
            DofBounds {
                range: j.limits,
                velocity: j.velocity,
            }
        })
        .collect()
}

fn times(e: &Editor) -> Vec<f64> {
    let n = e.times().len();
    (0..n)
        .map(|k| e.duration() * k as f64 / (n - 1) as f64)
        .collect()
}

#[test]
fn every_trajectory_on_show_is_checked_at_the_editor_duration() {
    let mut e = editor();
    e.set_duration(5.0);
    e.draw_samples(30, 4).unwrap();
    let bounds = bounds_by_name(&e);
    let check_all = |e: &Editor| -> (bool, Vec<bool>) {
        let t = times(e);
        (
            check(&bounds, &t, e.current()).within(),
            e.samples()
                .iter()
                .map(|q: &DMatrix<f64>| check(&bounds, &t, q).within())
                .collect(),
        )
    };
    let (current, samples) = check_all(&e);
    assert_eq!(e.current_limits().within(), current);
    let reported: Vec<bool> = e.sample_limits().iter().map(|r| r.within()).collect();
    assert_eq!(reported, samples);
    let outside = samples.iter().filter(|w| !**w).count();
    assert!(
        outside > 0 && outside < 30,
        "{outside} of 30 outside at 5 s"
    );
    let summary = e.limits_summary();
    assert!(
        summary[0].starts_with(&format!(
            "{outside} of 30 samples leave a joint limit; max velocity"
        )),
        "{summary:?}"
    );
    assert!(summary[0].contains("at this duration"));
    // slower: velocities scale with 1/duration, fewer leave
    e.set_duration(12.0);
    let fewer = e.sample_limits().iter().filter(|r| !r.within()).count();
    assert!(fewer < outside, "{fewer} vs {outside}");
    assert_eq!(
        e.sample_limits()
            .iter()
            .map(|r| r.within())
            .collect::<Vec<_>>(),
        check_all(&e).1
    );
    // within limits: the same draws, the others skipped
    e.set_duration(5.0);
    let all = e.sample_alphas().to_vec();
    e.set_samples_within_limits(true).unwrap();
    assert_eq!(e.samples().len(), 30);
    assert!(e.sample_limits().iter().all(|r| r.within()));
    assert!(check_all(&e).1.iter().all(|w| *w));
    let kept: Vec<_> = all
        .iter()
        .zip(&samples)
        .filter(|(_, w)| **w)
        .map(|(a, _)| a.clone())
        .collect();
    assert_eq!(e.sample_alphas()[..kept.len()], kept[..]);
    assert!(e.limits_summary()[0].contains("30 samples within the limits"));
    // the sliders too
    assert!(e.sample_sliders(&mut Rng::new(2)).unwrap());
    assert!(e.current_limits().within());
    // an export says which trajectories leave a limit
    e.set_samples_within_limits(false).unwrap();
    let exported = e.export_trajectories(200, e.duration()).unwrap();
    let names = exported.outside_limits();
    let mean = e
        .model()
        .synthesizer(&primos_math::basis::uniform_phases(super::STEPS))
        .trajectory(&e.model().weights(&e.distribution().mean).unwrap())
        .unwrap();
    let mean_out = !check(&bounds, &times(&e), &mean).within();
    let current_out = !e.current_limits().within();
    assert_eq!(
        names.len(),
        outside + usize::from(mean_out) + usize::from(current_out)
    );
    let warning = crate::apply::limits_warning(&exported).unwrap();
    assert!(
        warning.contains(&format!("{} of 32 trajectories", names.len())),
        "{warning}"
    );
}

#[test]
fn the_edit_state_restores_every_edit_bit_for_bit() {
    let mut e = editor();
    let start = e.edit_state();
    let start_q = e.current().clone();
    // edit everything there is
    e.set_slider(1, 0.8).unwrap();
    e.add_via(primos_math::conditioning::ViaPoint::new(0.3, vec![(2, 0.1)], 1e-6).unwrap())
        .unwrap();
    let target = e.handle_position().unwrap() + Vector3::new(0.01, 0.0, 0.0);
    e.place_task_via(0.5, target).unwrap();
    e.set_samples_within_limits(true).unwrap();
    e.draw_samples(5, 9).unwrap();
    e.set_duration(7.0);
    e.set_mapping(6, None).unwrap();
    let mut used = vec![true; 16];
    used[3] = false;
    e.set_used(3, false).unwrap();
    let mut settings = e.settings().clone();
    settings.components = 4;
    e.refit(settings).unwrap();
    let edited = e.edit_state();
    let (edited_q, edited_samples) = (e.current().clone(), e.samples().to_vec());
    assert_eq!(edited.used, used);
    assert_eq!(edited.task_vias[0].link, "panda_hand_tcp");
    assert_eq!(edited.mapping[6], None);
    // back to the start: the same state and trajectory
    e.restore(&start).unwrap();
    assert_eq!(e.edit_state(), start);
    assert_eq!(e.current(), &start_q);
    assert!(e.samples().is_empty() && e.task_vias().is_empty());
    // and forward again: the same bits, samples included
    e.restore(&edited).unwrap();
    assert_eq!(e.edit_state(), edited);
    assert_eq!(e.current(), &edited_q);
    assert_eq!(e.samples(), &edited_samples[..]);
}

#[test]
fn the_built_in_example_opens_at_a_duration_its_mean_can_keep() {
    let e = editor();
    let recorded = e.dataset().unwrap().mean_duration();
    // at the pourings' own duration the mean is too fast for the wrist…
    let (rows, dofs) = (e.current().nrows(), e.current().ncols());
    let bounds = e.dof_bounds().to_vec();
    let times = |d: f64| -> Vec<f64> {
        (0..rows)
            .map(|k| d * k as f64 / (rows - 1) as f64)
            .collect()
    };
    let at_recorded = check(&bounds, &times(recorded), e.current());
    let fastest = at_recorded
        .fastest()
        .expect("too fast at the recorded duration");
    assert_eq!(
        e.robot().joints[e.mapping()[fastest.dof].unwrap()].name,
        "panda_joint7"
    );
    assert!(fastest.ratio() > 1.3, "{}", fastest.ratio());
    // …so the editor opens at the next half second that keeps every limit, checked here by
    // finite differences against the URDF's own numbers
    let d = e.duration();
    assert_eq!(d, (recorded * fastest.ratio() / 0.5).ceil() * 0.5);
    assert!(e.current_limits().within(), "{:?}", e.current_limits());
    let t = times(d);
    for (j, b) in bounds.iter().enumerate().take(dofs) {
        for k in 0..rows {
            let q = e.current()[(k, j)];
            if let Some((lo, hi)) = b.range {
                assert!(lo <= q && q <= hi, "DoF {j} at {q}");
            }
            if let (Some(v), true) = (b.velocity, k + 1 < rows) {
                let speed = (e.current()[(k + 1, j)] - q).abs() / (t[k + 1] - t[k]);
                assert!(speed <= v, "DoF {j} at {speed} rad/s (limit {v})");
            }
        }
    }
    // and half a second less would not
    assert!(!check(&bounds, &times(d - 0.5), e.current()).within());
}
