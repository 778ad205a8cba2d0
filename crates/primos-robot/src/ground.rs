//! A person on the ground (SPEC §12): the root translation of data not in metres (the paper's
//! preprocessed MoCap CSVs) is scaled so that the body's lowest point over the movement meets
//! the ground, z = 0 — a scale offered and said, never applied in silence.
//!
//! With the root translation scaled by s every link moves by s·T(t), so the lowest point at
//! frame t is s·h(t) + f(t), f the lowest point with no translation and h the translation's
//! height. The scale that brings the lowest point over all frames to 0 is max over frames with
//! h > 0 of −f(t)/h(t).

use super::model::{JointKind, Robot};
use super::units::Conversion;

/// How far (metres) the lowest point may be off the ground before the root scale is offered.
pub const OFF_GROUND: f64 = 0.05;

impl Robot {
    /// The joints of the root's translation: the prismatic joints above the first link of the
    /// body (a skeleton's `root0`…`root2` or `Hips.Xposition`…); none for a URDF.
    pub fn root_translation_joints(&self) -> Vec<usize> {
        let Some(first) = self.links.iter().position(|l| !l.frame_only) else {
            return Vec::new();
        };
        let mut out = Vec::new();
        let mut link = first;
        while let Some(j) = self.links[link].parent_joint {
            if self.joints[j].kind == JointKind::Prismatic {
                out.push(j);
            }
            link = self.joints[j].parent;
        }
        out.reverse();
        out
    }

    /// The lowest height (z) of a link of the body at joint values `q`.
    pub fn lowest_point(&self, q: &[f64], poses: &mut Vec<nalgebra::Isometry3<f64>>) -> f64 {
        self.forward_into(q, poses);
        self.links
            .iter()
            .zip(poses.iter())
            .filter(|(l, _)| !l.frame_only)
            .map(|(_, p)| p.translation.z)
            .fold(f64::INFINITY, f64::min)
    }

    /// The lowest point over frames of joint values, at root scale `scale` (the frames' root
    /// translation as given is scale 1).
    pub fn lowest_over(&self, frames: &[Vec<f64>], scale: f64) -> f64 {
        let root = self.root_translation_joints();
        let mut poses = Vec::new();
        let mut q = Vec::new();
        frames
            .iter()
            .map(|f| {
                q.clone_from(f);
                for &j in &root {
                    q[j] *= scale;
                }
                self.lowest_point(&q, &mut poses)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The root scale that puts the lowest point over `frames` on the ground; `None` without a
    /// root translation or a frame whose translation lifts the body.
    pub fn ground_scale(&self, frames: &[Vec<f64>]) -> Option<f64> {
        let root = self.root_translation_joints();
        if root.is_empty() {
            return None;
        }
        let mut poses = Vec::new();
        let mut best: Option<f64> = None;
        for f in frames {
            let mut q = f.clone();
            let at_one = self.lowest_point(&q, &mut poses);
            for &j in &root {
                q[j] = 0.0;
            }
            let f0 = self.lowest_point(&q, &mut poses);
            let h = at_one - f0;
            if h > 1e-9 {
                let s = -f0 / h;
                best = Some(best.map_or(s, |b: f64| b.max(s)));
            }
        }
        best.filter(|s| s.is_finite() && *s > 0.0)
    }
}

/// Frames of robot joint values from data frames: each DoF through the conversion onto its
/// joint, at most `most` frames evenly picked (a scale needs no more).
pub fn robot_frames(
    robot: &Robot,
    mapping: &[Option<usize>],
    conversion: &Conversion,
    frames: &[Vec<f64>],
    most: usize,
) -> Vec<Vec<f64>> {
    let step = frames.len().div_ceil(most.max(1)).max(1);
    frames
        .iter()
        .step_by(step)
        .map(|f| {
            let mut q = vec![0.0; robot.joints.len()];
            for (d, m) in mapping.iter().enumerate() {
                if let (Some(j), Some(v)) = (m, f.get(d)) {
                    q[*j] = conversion.to_robot(d, *v);
                }
            }
            robot.apply_mimics(&mut q);
            q
        })
        .collect()
}

impl Conversion {
    /// The root translation's DoFs scaled by `scale` on top of their units.
    pub fn scale_root(&mut self, robot: &Robot, mapping: &[Option<usize>], scale: f64) {
        let root = robot.root_translation_joints();
        for (d, m) in mapping.iter().enumerate() {
            if m.is_some_and(|j| root.contains(&j)) {
                self.scale[d] *= scale;
                self.offset[d] *= scale;
            }
        }
    }
}

/// What to tell the user of a root scale: `None` when the data stand on the ground as given.
pub fn root_scale_note(robot: &Robot, frames: &[Vec<f64>]) -> Option<(f64, String)> {
    let lowest = robot.lowest_over(frames, 1.0);
    if !lowest.is_finite() || lowest.abs() <= OFF_GROUND {
        return None;
    }
    let scale = robot.ground_scale(frames)?;
    let how = if lowest > 0.0 {
        format!("floats {lowest:.2} m above the ground")
    } else {
        format!("sinks {:.2} m into the ground", -lowest)
    };
    Some((
        scale,
        format!(
            "with the root translation as given the figure {how}: it is not in metres, so it is \
             scaled by {scale:.4} to put the feet on the ground"
        ),
    ))
}
