//! A robot as a kinematic tree (SPEC §10): links with their visual shapes, joints with origin,
//! axis, limits and mimic, checked to be a single tree. The description formats build it
//! (`urdf`, like openrr/k keeps its URDF conversion apart from the joint and link model).

use std::sync::Arc;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use super::error::{Result, RobotError};
use super::mesh::TriMesh;

/// What kind of motion a joint allows. Floating and planar joints are treated as fixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
}

impl JointKind {
    /// Whether the joint has a position of its own.
    pub fn is_movable(self) -> bool {
        !matches!(self, Self::Fixed)
    }
}

/// A joint that copies another: value = multiplier · q_target + offset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mimic {
    pub joint: usize,
    pub multiplier: f64,
    pub offset: f64,
}

/// One joint of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    pub parent: usize,
    pub child: usize,
    /// The joint frame in the parent link's frame (the URDF `<origin>`).
    pub parent_from_joint: Isometry3<f64>,
    pub axis: Unit<Vector3<f64>>,
    /// (lower, upper) for revolute and prismatic joints.
    pub limits: Option<(f64, f64)>,
    /// The URDF `<limit velocity>` (rad/s or m/s) where it is given, finite and positive.
    pub velocity: Option<f64>,
    pub mimic: Option<Mimic>,
}

/// The geometry of a visual.
#[derive(Debug, Clone)]
pub enum Shape {
    Box {
        size: [f64; 3],
    },
    Cylinder {
        radius: f64,
        length: f64,
    },
    Sphere {
        radius: f64,
    },
    /// A triangle mesh, already scaled; `None` when it could not be loaded (see the warnings).
    Mesh {
        source: String,
        mesh: Option<Arc<TriMesh>>,
    },
}

/// One visual element of a link.
#[derive(Debug, Clone)]
pub struct Visual {
    pub link_from_visual: Isometry3<f64>,
    pub shape: Shape,
    /// RGBA from the URDF `<material>` (inline or named); `None` lets a mesh keep its own
    /// colours and gives other shapes [`DEFAULT_COLOR`].
    pub color: Option<[f32; 4]>,
}

/// One link: a name and what it looks like.
#[derive(Debug, Clone)]
pub struct Link {
    pub name: String,
    pub visuals: Vec<Visual>,
    /// The joint whose child this link is (`None` for the root).
    pub parent_joint: Option<usize>,
    /// A frame between the joints of one bone (a skeleton's `lfemur#rz`), not a part of the body:
    /// left out of the links `fk` prints and the editor offers.
    pub frame_only: bool,
}

/// A robot: links, joints in an order where every parent comes before its children.
#[derive(Debug, Clone)]
pub struct Robot {
    pub name: String,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    pub root: usize,
    /// Joint indices sorted from the root outwards.
    pub order: Vec<usize>,
    /// The link a description names as the end effector (a skeleton's right hand), if any.
    pub end_effector_hint: Option<usize>,
}

/// Default colour of a link without a material: a light grey.
pub const DEFAULT_COLOR: [f32; 4] = [0.75, 0.75, 0.78, 1.0];

/// `<origin xyz rpy>` as an isometry (URDF: fixed-axis roll, pitch, yaw).
pub fn pose(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

impl Robot {
    /// A robot from its links and joints (a joint's `parent`/`child` index `links`), checked to
    /// be a single tree: every link has at most one parent joint, one root, no cycle, no mimic
    /// chain that loops. What every description format (URDF, skeletons) builds through.
    pub fn assemble(
        file: &str,
        name: String,
        mut links: Vec<Link>,
        joints: Vec<Joint>,
    ) -> Result<Self> {
        let f = || file.to_string();
        for (ji, j) in joints.iter().enumerate() {
            if let Some(prev) = links[j.child].parent_joint {
                return Err(RobotError::TwoParents {
                    file: f(),
                    link: links[j.child].name.clone(),
                    first: joints[prev].name.clone(),
                    second: j.name.clone(),
                });
            }
            links[j.child].parent_joint = Some(ji);
        }
        let mut robot = Robot {
            name,
            links,
            joints,
            root: 0,
            order: Vec::new(),
            end_effector_hint: None,
        };
        robot.root = robot.single_root(file)?;
        robot.order = robot.breadth_first(file)?;
        robot.check_mimic_chains(file)?;
        robot.check_finite_poses(file)?;
        Ok(robot)
    }

    /// Finite origins can still overflow as they add up (three joints at 1e308): every link
    /// must have a finite pose with the joints at 0.
    fn check_finite_poses(&self, file: &str) -> Result<()> {
        let poses = self.forward(&vec![0.0; self.joints.len()]);
        for (link, pose) in self.links.iter().zip(&poses) {
            let finite = pose.translation.vector.iter().all(|v| v.is_finite())
                && pose.rotation.coords.iter().all(|v| v.is_finite());
            if !finite {
                return Err(RobotError::NotFinitePose {
                    file: file.to_string(),
                    link: link.name.clone(),
                });
            }
        }
        Ok(())
    }

    /// The one link without a parent joint.
    fn single_root(&self, file: &str) -> Result<usize> {
        let roots: Vec<usize> = (0..self.links.len())
            .filter(|&i| self.links[i].parent_joint.is_none())
            .collect();
        match roots.len() {
            0 => Err(RobotError::Cycle {
                file: file.to_string(),
            }),
            1 => Ok(roots[0]),
            count => Err(RobotError::SeveralRoots {
                file: file.to_string(),
                count,
                roots: roots
                    .iter()
                    .map(|&i| self.links[i].name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            }),
        }
    }

    /// The joints breadth-first from the root; joints not reached sit on a cycle.
    fn breadth_first(&self, file: &str) -> Result<Vec<usize>> {
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); self.links.len()];
        for (ji, j) in self.joints.iter().enumerate() {
            children[j.parent].push(ji);
        }
        let mut order = Vec::with_capacity(self.joints.len());
        let mut queue = std::collections::VecDeque::from([self.root]);
        while let Some(link) = queue.pop_front() {
            for &ji in &children[link] {
                order.push(ji);
                queue.push_back(self.joints[ji].child);
            }
        }
        if order.len() != self.joints.len() {
            return Err(RobotError::Cycle {
                file: file.to_string(),
            });
        }
        Ok(order)
    }

    /// A mimic chain must not loop (targets that are themselves mimics are followed).
    fn check_mimic_chains(&self, file: &str) -> Result<()> {
        for ji in 0..self.joints.len() {
            let mut seen = 0;
            let mut cur = ji;
            while let Some(m) = self.joints[cur].mimic {
                cur = m.joint;
                seen += 1;
                if seen > self.joints.len() {
                    return Err(RobotError::BadMimic {
                        file: file.to_string(),
                        joint: self.joints[ji].name.clone(),
                        target: self.joints[cur].name.clone(),
                    });
                }
            }
        }
        Ok(())
    }

    /// Index of a link by name.
    pub fn link(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Index of a joint by name.
    pub fn joint(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Movable joints that are not mimics, in tree order: the robot's degrees of freedom.
    pub fn active_joints(&self) -> Vec<usize> {
        self.order
            .iter()
            .copied()
            .filter(|&j| self.joints[j].kind.is_movable() && self.joints[j].mimic.is_none())
            .collect()
    }
}
