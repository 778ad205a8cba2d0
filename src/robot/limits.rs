//! A trajectory against the robot's limits (URDF `<limit lower upper velocity>`): each DoF that
//! drives a joint is checked against the joint's range and velocity limit
//! ([`crate::math::limits`] does the check).

use nalgebra::DMatrix;

use super::model::Robot;
pub use crate::math::limits::{DofBounds, Excursion, LimitReport};

/// The bounds of each DoF: those of the joint it drives (`None` in the mapping: unbounded).
pub fn dof_bounds(robot: &Robot, mapping: &[Option<usize>]) -> Vec<DofBounds> {
    mapping
        .iter()
        .map(|j| match j.and_then(|j| robot.joints.get(j)) {
            Some(joint) => DofBounds {
                range: joint.limits,
                velocity: joint.velocity,
            },
            None => DofBounds::default(),
        })
        .collect()
}

/// Checks a trajectory `q` (T×d, rows at `times`) whose DoF `i` drives joint `mapping[i]`.
/// DoFs without a joint, and joints without a limit, are not checked.
pub fn check_limits(
    robot: &Robot,
    mapping: &[Option<usize>],
    times: &[f64],
    q: &DMatrix<f64>,
) -> LimitReport {
    crate::math::limits::check(&dof_bounds(robot, mapping), times, q)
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
