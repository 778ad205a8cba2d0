//! Forward kinematics on nalgebra isometries: the world pose of every link for a set of joint
//! values, and the end-effector path of a trajectory.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};

use super::error::{Result, RobotError};
use super::model::{JointKind, Robot};

impl Robot {
    /// Joint values (one per joint, by index) from `name=value` pairs; joints not named are 0
    /// and mimic joints follow their targets.
    pub fn joint_values(&self, named: &[(String, f64)]) -> Result<Vec<f64>> {
        let mut q = vec![0.0; self.joints.len()];
        for (name, value) in named {
            let Some(j) = self
                .joint(name)
                .filter(|&j| self.joints[j].kind.is_movable())
            else {
                return Err(RobotError::UnknownJoint {
                    name: name.clone(),
                    available: self
                        .active_joints()
                        .iter()
                        .map(|&j| self.joints[j].name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                });
            };
            q[j] = *value;
        }
        self.apply_mimics(&mut q);
        Ok(q)
    }

    /// Sets every mimic joint from its target: q = multiplier · q_target + offset (targets first,
    /// so chains of mimics resolve).
    pub fn apply_mimics(&self, q: &mut [f64]) {
        for _ in 0..self.joints.len() {
            let mut changed = false;
            for (j, joint) in self.joints.iter().enumerate() {
                if let Some(m) = joint.mimic {
                    let v = m.multiplier * q[m.joint] + m.offset;
                    if q[j] != v {
                        q[j] = v;
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
        }
    }

    /// `world_from_link` of every link (the root link is the world frame), written into `out`.
    pub fn forward_into(&self, q: &[f64], out: &mut Vec<Isometry3<f64>>) {
        out.clear();
        out.resize(self.links.len(), Isometry3::identity());
        for &ji in &self.order {
            let j = &self.joints[ji];
            let v = q.get(ji).copied().unwrap_or(0.0);
            let joint_from_child = match j.kind {
                JointKind::Revolute | JointKind::Continuous => Isometry3::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_axis_angle(&j.axis, v),
                ),
                JointKind::Prismatic => Isometry3::from_parts(
                    Translation3::from(j.axis.into_inner() * v),
                    UnitQuaternion::identity(),
                ),
                JointKind::Fixed => Isometry3::identity(),
            };
            out[j.child] = out[j.parent] * j.parent_from_joint * joint_from_child;
        }
    }

    /// `world_from_link` of every link.
    pub fn forward(&self, q: &[f64]) -> Vec<Isometry3<f64>> {
        let mut out = Vec::new();
        self.forward_into(q, &mut out);
        out
    }

    /// World position of `link` along a sequence of joint configurations.
    pub fn link_path(&self, link: usize, configurations: &[Vec<f64>]) -> Vec<Point3<f64>> {
        let mut poses = Vec::new();
        configurations
            .iter()
            .map(|q| {
                self.forward_into(q, &mut poses);
                Point3::from(poses[link].translation.vector)
            })
            .collect()
    }

    /// The end effector: the deepest link whose name contains `tcp`, else `hand` (any case),
    /// else the deepest link of the tree (for an arm, its last link); ties: the first in the URDF.
    pub fn end_effector(&self) -> usize {
        if let Some(hint) = self.end_effector_hint {
            return hint;
        }
        let mut depth = vec![0usize; self.links.len()];
        for &ji in &self.order {
            let j = &self.joints[ji];
            depth[j.child] = depth[j.parent] + 1;
        }
        let deepest = |named: &dyn Fn(&str) -> bool| {
            let mut best: Option<usize> = None;
            for (i, link) in self.links.iter().enumerate() {
                if named(&link.name.to_ascii_lowercase())
                    && best.is_none_or(|b| depth[i] > depth[b])
                {
                    best = Some(i);
                }
            }
            best
        };
        deepest(&|n| n.contains("tcp"))
            .or_else(|| deepest(&|n| n.contains("hand")))
            .or_else(|| deepest(&|_| true))
            .unwrap_or(self.root)
    }
}

/// Parses `"name=value,name=value"` (SPEC §8 `--joints`).
pub fn parse_joint_list(text: &str) -> Result<Vec<(String, f64)>> {
    text.split(',')
        .map(str::trim)
        .filter(|p| !p.is_empty())
        .map(|part| {
            let (name, value) = part
                .split_once('=')
                .ok_or_else(|| RobotError::BadJointList(format!("'{part}' is not name=value")))?;
            let v: f64 = value
                .trim()
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| {
                    RobotError::BadJointList(format!("'{}' is not a finite number", value.trim()))
                })?;
            Ok((name.trim().to_string(), v))
        })
        .collect::<Result<Vec<_>>>()
        .and_then(|pairs| {
            // a joint named twice: which value was meant? (the last would win silently)
            let mut seen = std::collections::HashSet::new();
            match pairs.iter().find(|(n, _)| !seen.insert(n.as_str())) {
                Some((twice, _)) => Err(RobotError::BadJointList(format!(
                    "'{twice}' is given twice"
                ))),
                None => Ok(pairs),
            }
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_joint_list_names_each_joint_once() {
        assert_eq!(
            parse_joint_list("a=1, b=-0.5").unwrap(),
            [("a".to_string(), 1.0), ("b".to_string(), -0.5)]
        );
        let e = parse_joint_list("a=1,b=2,a=3").unwrap_err().to_string();
        assert!(e.contains("'a' is given twice"), "{e}");
        assert!(parse_joint_list("a=nan").is_err());
    }
}
