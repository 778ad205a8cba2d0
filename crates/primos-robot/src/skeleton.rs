//! What ASF and BVH skeletons (SPEC §12) build robots with: a chain of single-axis joints per
//! bone through frame-only links, bones drawn as capsules (a cylinder and a sphere at the joint)
//! in a colour per side, the Y-up world turned to Z up, the right hand as end effector.

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use super::error::Result;
use super::model::{Joint, JointKind, Link, Robot, Shape, Visual};
use primos_io::asf::Axis;

/// The unit vector of an axis.
pub fn unit(axis: Axis) -> Unit<Vector3<f64>> {
    match axis {
        Axis::X => Vector3::x_axis(),
        Axis::Y => Vector3::y_axis(),
        Axis::Z => Vector3::z_axis(),
    }
}

/// A rotation about an axis.
pub fn rotation(axis: Axis, angle: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&unit(axis), angle)
}

/// Y up turned to Z up: (x, y, z) → (x, −z, y), a quarter turn about x.
pub fn z_up() -> UnitQuaternion<f64> {
    rotation(Axis::X, std::f64::consts::FRAC_PI_2)
}

/// A joint of a skeleton's chain.
pub enum Step {
    /// A rotation about the axis, (lower, upper) when limited.
    Revolute(Axis, Option<(f64, f64)>),
    /// A translation along the axis.
    Prismatic(Axis),
}

/// Links and joints as a skeleton adds them.
pub struct Builder {
    links: Vec<Link>,
    joints: Vec<Joint>,
    /// Bone radius in metres (scaled to the figure's size).
    pub radius: f64,
}

impl Builder {
    /// A builder with the base link `world`, a frame.
    pub fn new(radius: f64) -> Self {
        Self {
            links: vec![Link {
                name: "world".into(),
                visuals: Vec::new(),
                parent_joint: None,
                frame_only: true,
            }],
            joints: Vec::new(),
            radius,
        }
    }

    /// A new link (index), a frame only or a part of the body.
    pub fn link(&mut self, name: String, frame_only: bool) -> usize {
        self.links.push(Link {
            name,
            visuals: Vec::new(),
            parent_joint: None,
            frame_only,
        });
        self.links.len() - 1
    }

    /// A fixed joint from `parent` to a new link at `pose` in the parent's frame.
    pub fn fixed(
        &mut self,
        parent: usize,
        pose: Isometry3<f64>,
        child: String,
        frame_only: bool,
    ) -> usize {
        let c = self.link(child.clone(), frame_only);
        self.joints.push(Joint {
            name: format!("{child}#fixed"),
            kind: JointKind::Fixed,
            parent,
            child: c,
            parent_from_joint: pose,
            axis: Vector3::z_axis(),
            limits: None,
            velocity: None,
            mimic: None,
        });
        c
    }

    /// A movable joint named `name` from `parent` to a new link `child`.
    pub fn movable(
        &mut self,
        parent: usize,
        name: String,
        step: &Step,
        child: String,
        frame_only: bool,
    ) -> usize {
        let c = self.link(child, frame_only);
        let (kind, axis, limits) = match *step {
            Step::Revolute(a, Some(l)) => (JointKind::Revolute, a, Some(l)),
            Step::Revolute(a, None) => (JointKind::Continuous, a, None),
            Step::Prismatic(a) => (JointKind::Prismatic, a, None),
        };
        self.joints.push(Joint {
            name,
            kind,
            parent,
            child: c,
            parent_from_joint: Isometry3::identity(),
            axis: unit(axis),
            limits,
            velocity: None,
            mimic: None,
        });
        c
    }

    /// A bone drawn on `link` from its origin to `to` (in the link's frame): a cylinder, and a
    /// sphere at the joint, in the colour of the bone's side.
    pub fn draw_bone(&mut self, link: usize, to: Vector3<f64>, name: &str) {
        let color = side_color(name);
        let r = self.radius;
        let visuals = &mut self.links[link].visuals;
        // one sphere at the joint, however many bones leave it (a BVH's hips, a thorax)
        if !visuals
            .iter()
            .any(|v| matches!(v.shape, Shape::Sphere { .. }))
        {
            visuals.push(Visual {
                link_from_visual: Isometry3::identity(),
                shape: Shape::Sphere { radius: r * 1.25 },
                color: Some(primos_theme::BONE_JOINT.to_f32()),
            });
        }
        let length = to.norm();
        if length > 1e-9 {
            let along = UnitQuaternion::rotation_between(&Vector3::z(), &to)
                .unwrap_or_else(|| rotation(Axis::X, std::f64::consts::PI));
            visuals.push(Visual {
                link_from_visual: Isometry3::from_parts(Translation3::from(to / 2.0), along),
                shape: Shape::Cylinder { radius: r, length },
                color: Some(color),
            });
        }
    }

    /// The robot, checked to be one tree, its right hand the end effector when it has one.
    pub fn finish(self, file: &str, name: String) -> Result<Robot> {
        let mut robot = Robot::assemble(file, name, self.links, self.joints)?;
        let names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
        robot.end_effector_hint = right_hand(&names);
        Ok(robot)
    }
}

/// Which side a bone is on by its name: `l…`/`Left…` (not `lower…`), `r…`/`Right…` (not
/// `root`), else the spine.
pub fn side_color(name: &str) -> [f32; 4] {
    let n = name.to_ascii_lowercase();
    let left = n.contains("left") || (n.starts_with('l') && !n.starts_with("lower"));
    let right = n.contains("right") || (n.starts_with('r') && !n.starts_with("root"));
    let c = if left {
        primos_theme::BONE_LEFT
    } else if right {
        primos_theme::BONE_RIGHT
    } else {
        primos_theme::BONE_SPINE
    };
    c.to_f32()
}

/// The right hand among link names: `rhand`, else a name with "right" and "hand", else "right"
/// and "wrist" (any case).
pub fn right_hand(names: &[&str]) -> Option<usize> {
    let lower: Vec<String> = names.iter().map(|n| n.to_ascii_lowercase()).collect();
    let find = |f: &dyn Fn(&str) -> bool| lower.iter().position(|n| f(n));
    find(&|n| n == "rhand")
        .or_else(|| find(&|n| n.contains("right") && n.contains("hand") && !n.ends_with("_end")))
        .or_else(|| find(&|n| n.contains("right") && n.contains("wrist") && !n.ends_with("_end")))
        .or_else(|| find(&|n| n == "r_hand" || n == "rwrist"))
}
