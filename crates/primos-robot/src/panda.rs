//! The built-in robot: the Franka Panda of `assets/panda_primitive.urdf`, compiled into the
//! binary so the editor and the web build need no files.

use super::error::{Result, Warning};
use super::mesh::NoMeshes;
use super::model::Robot;

/// The URDF text of the built-in Panda.
pub const PANDA_URDF: &str = include_str!("../../../assets/panda_primitive.urdf");

/// Loads the built-in Panda (primitive shapes only).
pub fn builtin_panda() -> Result<(Robot, Vec<Warning>)> {
    Robot::from_urdf("built-in panda", PANDA_URDF, &NoMeshes)
}

/// The link whose final position is a reach's target in the built-in reach set: the gripper's
/// tool centre point, the editor's end effector.
pub const REACH_LINK: &str = "panda_hand_tcp";

/// The target of every reach of `dataset` (DoFs named after the Panda's joints, as
/// [`primos_math::synthetic::reach_dataset`] makes them): the world position of
/// [`REACH_LINK`] at the demonstration's last frame, on the built-in Panda (joints not among
/// the DoFs at 0).
pub fn reach_targets(dataset: &primos_math::Dataset) -> Result<Vec<[f64; 3]>> {
    let (robot, _) = builtin_panda()?;
    let hand = robot
        .link(REACH_LINK)
        .expect("the built-in Panda has a panda_hand link");
    dataset
        .demos()
        .iter()
        .map(|demo| {
            let last = demo.q().nrows() - 1;
            let named: Vec<(String, f64)> = dataset
                .dofs()
                .iter()
                .enumerate()
                .map(|(c, dof)| (dof.clone(), demo.q()[(last, c)]))
                .collect();
            let q = robot.joint_values(&named)?;
            let p = robot.forward(&q)[hand].translation.vector;
            Ok([p.x, p.y, p.z])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reach_target_is_the_hand_at_the_last_frame_computed_joint_by_joint() {
        let set = primos_math::synthetic::reach_dataset(3).unwrap();
        let targets = reach_targets(&set).unwrap();
        // independently: the chain's transforms multiplied by hand from the URDF's origins
        let (robot, _) = builtin_panda().unwrap();
        for (demo, target) in set.demos().iter().zip(&targets) {
            let last = demo.q().nrows() - 1;
            let mut pose = nalgebra::Isometry3::identity();
            let mut link = robot.link(REACH_LINK).unwrap();
            let mut chain = Vec::new();
            while let Some(j) = robot.joints.iter().position(|j| j.child == link) {
                chain.push(j);
                link = robot.joints[j].parent;
            }
            for &j in chain.iter().rev() {
                let joint = &robot.joints[j];
                let q = match joint.name.strip_prefix("panda_joint") {
                    Some(n) if n != "8" => demo.q()[(last, n.parse::<usize>().unwrap() - 1)],
                    _ => 0.0,
                };
                pose = pose
                    * joint.parent_from_joint
                    * nalgebra::UnitQuaternion::from_axis_angle(&joint.axis, q);
            }
            let p = pose.translation.vector;
            for k in 0..3 {
                assert!((p[k] - target[k]).abs() < 1e-12, "{p:?} {target:?}");
            }
            // in front of the robot, above its base's floor, within the arm's 0.855 m reach
            assert!(p.z > 0.0 && p.norm() < 1.2, "{p:?}");
        }
    }
}
