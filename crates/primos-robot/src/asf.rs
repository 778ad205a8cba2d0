//! ASF skeleton → the robot model (SPEC §12), beside `urdf`: the root a 6-DoF base (prismatic
//! `root0`… along the ASF's axes, then its rotations), each bone a chain
//! C_b · Rz · Ry · Rx · C_b⁻¹ of revolute joints `BONEk` (those of its `dof` line), links `BONE`
//! at the bone's start and `BONE_end` at its end, metres, the Y-up world turned to Z up.
//!
//! R_b = R_p · C_b · M_b · C_b⁻¹, start(b) = end(p), end(b) = start(b) + length_b · R_b · direction_b.
//! The root's `position` line is not added: an AMC's root translation is its position.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::error::Result;
use super::model::Robot;
use super::skeleton::{Builder, Step, rotation, z_up};
use primos_io::asf::{Axis, Channel, Skeleton, parse_asf};

/// C of an `axis` line: the angles applied in the letters' order (value k about letter k), so
/// `XYZ` is Rz·Ry·Rx.
pub fn axis_rotation(angles: [f64; 3], order: [Axis; 3]) -> UnitQuaternion<f64> {
    order
        .iter()
        .zip(angles)
        .fold(UnitQuaternion::identity(), |acc, (&a, v)| {
            rotation(a, v) * acc
        })
}

/// The rotation axes in chain order z, y, x (M = Rz·Ry·Rx), each with its DoF index.
fn zyx(dofs: &[Axis]) -> Vec<(usize, Axis)> {
    [Axis::Z, Axis::Y, Axis::X]
        .into_iter()
        .filter_map(|a| dofs.iter().position(|&d| d == a).map(|k| (k, a)))
        .collect()
}

fn limited((lo, hi): (f64, f64)) -> Option<(f64, f64)> {
    (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
}

impl Robot {
    /// Parses ASF text into a robot.
    pub fn from_asf(file: &str, text: &str) -> Result<Self> {
        let sk = parse_asf(file, text)?;
        Self::from_skeleton(file, &sk)
    }

    /// The robot of a parsed ASF skeleton.
    pub fn from_skeleton(file: &str, sk: &Skeleton) -> Result<Self> {
        let metres = sk.metres_per_unit();
        let mut b = Builder::new(0.025);
        let mut at = b.fixed(
            0,
            Isometry3::from_parts(Translation3::identity(), z_up()),
            "root#asf".into(),
            true,
        );
        // the root: its translations, then C · Rz · Ry · Rx · C⁻¹
        for (k, c) in sk.root.order.iter().enumerate() {
            if let Channel::Translation(a) = c {
                at = b.movable(
                    at,
                    format!("root{k}"),
                    &Step::Prismatic(*a),
                    format!("root#t{k}"),
                    true,
                );
            }
        }
        let c_root = axis_rotation(sk.root.orientation, sk.root.axis_order);
        at = b.fixed(
            at,
            Isometry3::from_parts(Translation3::identity(), c_root),
            "root#c".into(),
            true,
        );
        for a in [Axis::Z, Axis::Y, Axis::X] {
            if let Some(k) = sk
                .root
                .order
                .iter()
                .position(|c| *c == Channel::Rotation(a))
            {
                at = b.movable(
                    at,
                    format!("root{k}"),
                    &Step::Revolute(a, None),
                    format!("root#r{k}"),
                    true,
                );
            }
        }
        let root = b.fixed(
            at,
            Isometry3::from_parts(Translation3::identity(), c_root.inverse()),
            "root".into(),
            false,
        );
        b.draw_bone(root, Vector3::zeros(), "root");
        // the bones, parents first: each hangs from its parent's end (the root for the root's)
        let mut ends = vec![root; sk.bones.len()];
        for &bi in &sk.order {
            let bone = &sk.bones[bi];
            let parent = bone.parent.map_or(root, |p| ends[p]);
            let c = axis_rotation(bone.axis, bone.axis_order);
            let name = &bone.name;
            let mut at = b.fixed(
                parent,
                Isometry3::from_parts(Translation3::identity(), c),
                format!("{name}#c"),
                true,
            );
            for (k, a) in zyx(&bone.dofs) {
                let step = Step::Revolute(a, limited(bone.limits[k]));
                at = b.movable(
                    at,
                    format!("{name}{k}"),
                    &step,
                    format!("{name}#r{k}"),
                    true,
                );
            }
            let link = b.fixed(
                at,
                Isometry3::from_parts(Translation3::identity(), c.inverse()),
                name.clone(),
                false,
            );
            let along = Vector3::from(bone.direction) * (bone.length * metres);
            b.draw_bone(link, along, name);
            ends[bi] = b.fixed(
                link,
                Isometry3::from_parts(Translation3::from(along), UnitQuaternion::identity()),
                format!("{name}_end"),
                false,
            );
        }
        let title = if sk.name.is_empty() {
            "skeleton".to_string()
        } else {
            sk.name.clone()
        };
        b.finish(file, title)
    }
}
