//! A trajectory against the robot's limits (URDF `<limit lower upper velocity>`): where, and by
//! how much, each DoF that drives a joint leaves the joint's position range, and where its
//! finite-difference velocity (q_{k+1} − q_k)/(t_{k+1} − t_k) exceeds the joint's velocity limit —
//! which scales with 1/duration, so time modulation matters.

use nalgebra::DMatrix;
use serde::Serialize;

use super::model::Robot;

/// One excursion past a limit: a maximal run of consecutive steps (position) or intervals
/// (velocity) outside it, reported at its worst point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Excursion {
    /// The trajectory's DoF (column).
    pub dof: usize,
    /// When the excess is largest (for a velocity: the middle of its interval), seconds.
    pub t: f64,
    /// How far past the limit, in the joint's units (rad, m; rad/s, m/s for a velocity).
    pub excess: f64,
}

/// Every excursion of one trajectory, position and velocity, by DoF then time.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct LimitReport {
    pub position: Vec<Excursion>,
    pub velocity: Vec<Excursion>,
}

impl LimitReport {
    /// Whether the trajectory stays within every limit.
    pub fn within(&self) -> bool {
        self.position.is_empty() && self.velocity.is_empty()
    }

    /// The largest excess of each kind (0 where none).
    pub fn worst(&self) -> (f64, f64) {
        let max = |v: &[Excursion]| v.iter().map(|e| e.excess).fold(0.0, f64::max);
        (max(&self.position), max(&self.velocity))
    }
}

/// The excursions of `values` (one per step, at `times`) above 0: each maximal run of positive
/// values once, at its largest.
fn runs(
    dof: usize,
    times: impl Iterator<Item = f64>,
    values: impl Iterator<Item = f64>,
    out: &mut Vec<Excursion>,
) {
    let mut current: Option<Excursion> = None;
    for (t, v) in times.zip(values) {
        if v > 0.0 {
            match current.as_mut() {
                Some(e) if v > e.excess => {
                    e.excess = v;
                    e.t = t;
                }
                Some(_) => {}
                None => current = Some(Excursion { dof, t, excess: v }),
            }
        } else if let Some(e) = current.take() {
            out.push(e);
        }
    }
    out.extend(current);
}

/// Checks a trajectory `q` (T×d, rows at `times`) whose DoF `i` drives joint `mapping[i]`.
/// DoFs without a joint, and joints without a limit, are not checked.
pub fn check_limits(
    robot: &Robot,
    mapping: &[Option<usize>],
    times: &[f64],
    q: &DMatrix<f64>,
) -> LimitReport {
    let mut report = LimitReport::default();
    let steps = q.nrows().min(times.len());
    for (dof, joint) in mapping.iter().enumerate().take(q.ncols()) {
        let Some(joint) = joint.and_then(|j| robot.joints.get(j)) else {
            continue;
        };
        // column-major storage: the DoF's values are contiguous
        let column = &q.as_slice()[dof * q.nrows()..dof * q.nrows() + steps];
        if let Some((lo, hi)) = joint.limits {
            let excess = (0..steps).map(|k| (lo - column[k]).max(column[k] - hi));
            runs(
                dof,
                times[..steps].iter().copied(),
                excess,
                &mut report.position,
            );
        }
        if let Some(vmax) = joint.velocity
            && steps >= 2
        {
            let mid = (0..steps - 1).map(|k| 0.5 * (times[k] + times[k + 1]));
            let excess = (0..steps - 1).map(|k| {
                let dt = times[k + 1] - times[k];
                ((column[k + 1] - column[k]) / dt).abs() - vmax
            });
            runs(dof, mid, excess, &mut report.velocity);
        }
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::NoMeshes;

    const ARM: &str = r#"<robot name="two">
      <link name="base"/><link name="a"/><link name="b"/>
      <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="2"/></joint>
      <joint name="j2" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
        <limit effort="1" velocity="0.5"/></joint>
    </robot>"#;

    fn arm() -> Robot {
        Robot::from_urdf("two.urdf", ARM, &NoMeshes).unwrap().0
    }

    #[test]
    fn limits_are_read_from_the_urdf() {
        let r = arm();
        assert_eq!(r.joints[0].limits, Some((-1.0, 1.0)));
        assert_eq!(r.joints[0].velocity, Some(2.0));
        assert_eq!(r.joints[1].limits, None);
        assert_eq!(r.joints[1].velocity, Some(0.5));
    }

    #[test]
    fn a_bound_crossed_at_known_times() {
        let r = arm();
        // j1: 0, 0.5, 1.2, 1.5, 0.9, −1.3, 0 at t = 0…6 (velocity limit out of the way: slow)
        let times: Vec<f64> = (0..7).map(|k| 10.0 * k as f64).collect();
        let values = [0.0, 0.5, 1.2, 1.5, 0.9, -1.3, 0.0];
        let q = DMatrix::from_fn(7, 1, |k, _| values[k]);
        let report = check_limits(&r, &[Some(0)], &times, &q);
        assert_eq!(report.position.len(), 2);
        let (a, b) = (report.position[0], report.position[1]);
        assert_eq!((a.dof, a.t), (0, 30.0));
        assert!((a.excess - 0.5).abs() < 1e-12);
        assert_eq!(b.t, 50.0);
        assert!((b.excess - 0.3).abs() < 1e-12);
        assert!(report.velocity.is_empty());
        assert!(!report.within());
        // an unmapped DoF is not checked
        assert!(check_limits(&r, &[None], &times, &q).within());
    }

    #[test]
    fn velocity_scales_with_the_duration() {
        let r = arm();
        // j2 (continuous, 0.5 rad/s): a ramp of 2 rad
        let q = DMatrix::from_fn(11, 1, |k, _| 0.2 * k as f64);
        let over = |duration: f64| {
            let times: Vec<f64> = (0..11).map(|k| duration * k as f64 / 10.0).collect();
            check_limits(&r, &[Some(1)], &times, &q)
        };
        // 2 rad in 2 s is 1 rad/s: 0.5 over the limit, one run over the whole movement
        let fast = over(2.0);
        assert_eq!(fast.velocity.len(), 1);
        assert!((fast.velocity[0].excess - 0.5).abs() < 1e-12);
        assert!(fast.position.is_empty(), "a continuous joint has no range");
        // 2.2 times the duration: 1/2.2 rad/s, within it
        assert!(over(4.4).within());
        assert!((over(1.0).worst().1 - 1.5).abs() < 1e-12);
    }
}
