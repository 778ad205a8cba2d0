//! The position Jacobian of a link, J = ∂x/∂q (3 × joints), analytic from the joint axes: a
//! revolute or continuous joint on the link's chain, with world axis a through the world point p,
//! contributes a × (x − p); a prismatic one contributes a. A mimic joint (q_k = m·q_j + c) adds m
//! times its column to its target's and has none of its own, so the columns are the derivatives
//! with mimic joints following their targets. Checked against finite differences on the Panda and a
//! UR-like arm (`tests/robot.rs`).

use nalgebra::{Isometry3, Matrix3xX, Vector3};

use super::model::{JointKind, Robot};

impl Robot {
    /// The world position of `link` at the joint values `q` (one per joint, mimics applied) and
    /// its Jacobian. Joints off the link's chain and fixed joints have zero columns.
    pub fn position_jacobian(&self, q: &[f64], link: usize) -> (Vector3<f64>, Matrix3xX<f64>) {
        let mut poses = Vec::new();
        self.forward_into(q, &mut poses);
        self.position_jacobian_at(&poses, link)
    }

    /// [`Self::position_jacobian`] from the poses of [`Self::forward_into`].
    pub fn position_jacobian_at(
        &self,
        poses: &[Isometry3<f64>],
        link: usize,
    ) -> (Vector3<f64>, Matrix3xX<f64>) {
        let mut jac = Matrix3xX::zeros(self.joints.len());
        let Some(world_from_link) = poses.get(link) else {
            return (Vector3::zeros(), jac);
        };
        let x = world_from_link.translation.vector;
        let mut at = link;
        while let Some(ji) = self.links.get(at).and_then(|l| l.parent_joint) {
            let j = &self.joints[ji];
            let joint_frame = poses[j.parent] * j.parent_from_joint;
            let axis = joint_frame.rotation * j.axis.into_inner();
            let column = match j.kind {
                JointKind::Revolute | JointKind::Continuous => {
                    axis.cross(&(x - joint_frame.translation.vector))
                }
                JointKind::Prismatic => axis,
                JointKind::Fixed => Vector3::zeros(),
            };
            match j.mimic {
                Some(m) => {
                    let mut target = jac.column_mut(m.joint);
                    target += column * m.multiplier;
                }
                None => {
                    let mut own = jac.column_mut(ji);
                    own += column;
                }
            }
            at = j.parent;
        }
        (x, jac)
    }
}
