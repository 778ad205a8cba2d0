//! A trajectory against the robot's limits (URDF `<limit lower upper velocity>`): each DoF that
//! drives a joint is checked against the joint's range and velocity limit
//! ([`primos_math::limits`] does the check).

use nalgebra::DMatrix;

use super::model::Robot;
pub use primos_math::limits::{DofBounds, Excursion, LimitReport};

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

/// DoFs that look mapped to the wrong joint: the whole of `q` (T×d, e.g. the mean movement)
/// lies outside the joint's range, further from it than the range is wide — another unit
/// (a `gripper` of 1 = open on a finger joint of 0…0.04 m) more than a movement off its limits.
/// Each doubt in words, with the way out.
pub fn mapping_doubts(
    robot: &Robot,
    mapping: &[Option<usize>],
    dofs: &[String],
    q: &DMatrix<f64>,
) -> Vec<String> {
    let mut out = Vec::new();
    for (d, j) in mapping.iter().enumerate() {
        let Some(joint) = j.and_then(|j| robot.joints.get(j)) else {
            continue;
        };
        let (Some((lo, hi)), Some(name)) = (joint.limits, dofs.get(d)) else {
            continue;
        };
        if d >= q.ncols() || q.nrows() == 0 {
            continue;
        }
        let column = q.column(d);
        let gap = column
            .iter()
            .map(|&v| (lo - v).max(v - hi))
            .fold(f64::INFINITY, f64::min);
        if gap > (hi - lo).max(0.0) {
            out.push(format!(
                "DoF '{name}' stays at least {gap:.3} outside the range {lo}…{hi} of '{}', the \
                 joint it drives: if that is not its joint, --map {name}=none leaves it out",
                joint.name
            ));
        }
    }
    out
}

/// Checks a trajectory `q` (T×d, rows at `times`) whose DoF `i` drives joint `mapping[i]`.
/// DoFs without a joint, and joints without a limit, are not checked.
pub fn check_limits(
    robot: &Robot,
    mapping: &[Option<usize>],
    times: &[f64],
    q: &DMatrix<f64>,
) -> LimitReport {
    primos_math::limits::check(&dof_bounds(robot, mapping), times, q)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::NoMeshes;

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
    fn a_dof_in_another_unit_is_doubted_and_a_movement_off_its_limits_is_not() {
        let r = arm();
        let dofs = ["a".to_string(), "b".to_string(), "c".to_string()];
        let map = [Some(0), Some(1), Some(0)];
        // a: 3.5…4 is at least 2.5 past j1's −1…1 (wider than the range, 2): doubted;
        // b: j2 has no range; c: 1.5…2.5 is 0.5 past it, a movement off its limit
        let q = DMatrix::from_row_slice(2, 3, &[3.5, 9.0, 1.5, 4.0, 9.0, 2.5]);
        let doubts = mapping_doubts(&r, &map, &dofs, &q);
        assert_eq!(
            doubts,
            [
                "DoF 'a' stays at least 2.500 outside the range -1…1 of 'j1', the joint it drives: \
              if that is not its joint, --map a=none leaves it out"
            ]
        );
        // crossing into the range once clears the doubt
        let q = DMatrix::from_row_slice(2, 3, &[3.5, 9.0, 1.5, 0.0, 9.0, 2.5]);
        assert!(mapping_doubts(&r, &map, &dofs, &q).is_empty());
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
