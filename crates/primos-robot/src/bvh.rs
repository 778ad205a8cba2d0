//! BVH hierarchy → the robot model (SPEC §12): a joint's frame is
//! parent · T(OFFSET) · T(position channels) · R(rotation channels, in the order listed), a
//! single-axis joint `JOINT.CHANNEL` per channel, links named by joint (an End Site
//! `PARENT_end`), metres by `io::bvh`'s unit rule, the Y-up world turned to Z up.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::error::Result;
use super::model::Robot;
use super::skeleton::{Builder, Step, z_up};
use primos_io::bvh::{Bvh, BvhChannel, parse_bvh};

impl Robot {
    /// Parses a BVH file's hierarchy into a robot (its motion is a demonstration: `io::bvh`).
    pub fn from_bvh(file: &str, text: &str) -> Result<Self> {
        let bvh = parse_bvh(file, text)?;
        Self::from_bvh_hierarchy(file, &bvh)
    }

    /// The robot of a parsed BVH hierarchy.
    pub fn from_bvh_hierarchy(file: &str, bvh: &Bvh) -> Result<Self> {
        let mut b = Builder::new(0.025);
        let base = b.fixed(
            0,
            Isometry3::from_parts(Translation3::identity(), z_up()),
            "bvh#world".into(),
            true,
        );
        let mut links = Vec::with_capacity(bvh.joints.len());
        for j in &bvh.joints {
            let parent = j.parent.map_or(base, |p| links[p]);
            let offset = Isometry3::from_parts(
                Translation3::from(Vector3::from(j.offset)),
                UnitQuaternion::identity(),
            );
            let link = if j.channels.is_empty() {
                b.fixed(parent, offset, j.name.clone(), false)
            } else {
                let mut at = b.fixed(parent, offset, format!("{}#offset", j.name), true);
                for (k, c) in j.channels.iter().enumerate() {
                    let step = match *c {
                        BvhChannel::Position(a) => Step::Prismatic(a),
                        BvhChannel::Rotation(a) => Step::Revolute(a, None),
                    };
                    let last = k + 1 == j.channels.len();
                    let child = if last {
                        j.name.clone()
                    } else {
                        format!("{}#{}", j.name, c.name())
                    };
                    at = b.movable(at, format!("{}.{}", j.name, c.name()), &step, child, !last);
                }
                at
            };
            links.push(link);
        }
        for (ji, j) in bvh.joints.iter().enumerate() {
            let children: Vec<Vector3<f64>> = bvh
                .joints
                .iter()
                .filter(|c| c.parent == Some(ji))
                .map(|c| Vector3::from(c.offset))
                .chain(j.end_sites.iter().map(|e| Vector3::from(*e)))
                .collect();
            if children.is_empty() {
                b.draw_bone(links[ji], Vector3::zeros(), &j.name);
            }
            for to in children {
                b.draw_bone(links[ji], to, &j.name);
            }
            for (k, e) in j.end_sites.iter().enumerate() {
                let name = match k {
                    0 => format!("{}_end", j.name),
                    k => format!("{}_end{k}", j.name),
                };
                let pose = Isometry3::from_parts(
                    Translation3::from(Vector3::from(*e)),
                    UnitQuaternion::identity(),
                );
                b.fixed(links[ji], pose, name, false);
            }
        }
        let name = bvh
            .joints
            .first()
            .map_or("bvh".to_string(), |j| j.name.clone());
        b.finish(file, name)
    }
}
