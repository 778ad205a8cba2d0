//! A robot as a kinematic tree (SPEC §10): links with their visual shapes, joints with origin,
//! axis, limits and mimic, parsed from URDF with `urdf-rs` and checked to be a single tree.

use std::collections::HashMap;
use std::sync::Arc;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use super::error::{Result, RobotError, Warning};
use super::mesh::{MeshSource, TriMesh, load_mesh};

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
    /// Parses URDF text. Mesh files are read through `meshes`; a mesh that cannot be found or
    /// read leaves that visual empty and adds a warning naming the file.
    pub fn from_urdf(
        file: &str,
        text: &str,
        meshes: &dyn MeshSource,
    ) -> Result<(Self, Vec<Warning>)> {
        // xacro macros left in: the file needs expanding (an expanded one may still declare
        // the xacro namespace, so only its elements count)
        if text.contains("<xacro:") {
            return Err(RobotError::Xacro {
                file: file.to_string(),
            });
        }
        let urdf = urdf_rs::read_from_string(text).map_err(|e| RobotError::Parse {
            file: file.to_string(),
            reason: e.to_string(),
        })?;
        Self::from_parsed(file, &urdf, meshes)
    }

    fn from_parsed(
        file: &str,
        urdf: &urdf_rs::Robot,
        meshes: &dyn MeshSource,
    ) -> Result<(Self, Vec<Warning>)> {
        let f = || file.to_string();
        if urdf.links.is_empty() {
            return Err(RobotError::NoLinks { file: f() });
        }
        let mut link_index = HashMap::new();
        for (i, l) in urdf.links.iter().enumerate() {
            if link_index.insert(l.name.as_str(), i).is_some() {
                return Err(RobotError::DuplicateLink {
                    file: f(),
                    link: l.name.clone(),
                });
            }
        }
        // named materials defined at the top level
        let named: HashMap<&str, [f32; 4]> = urdf
            .materials
            .iter()
            .filter_map(|m| m.color.as_ref().map(|c| (m.name.as_str(), rgba(&c.rgba.0))))
            .collect();
        let mut warnings = Vec::new();
        let mut mesh_cache: HashMap<String, Option<Arc<TriMesh>>> = HashMap::new();
        let links = urdf
            .links
            .iter()
            .map(|l| Link {
                name: l.name.clone(),
                visuals: l
                    .visual
                    .iter()
                    .map(|v| visual(v, &named, meshes, &mut mesh_cache, &mut warnings))
                    .collect(),
                parent_joint: None,
            })
            .collect::<Vec<_>>();
        let mut robot = Robot {
            name: urdf.name.clone(),
            links,
            joints: Vec::with_capacity(urdf.joints.len()),
            root: 0,
            order: Vec::new(),
        };
        let mut joint_index = HashMap::new();
        for (ji, j) in urdf.joints.iter().enumerate() {
            if joint_index.insert(j.name.as_str(), ji).is_some() {
                return Err(RobotError::DuplicateJoint {
                    file: f(),
                    joint: j.name.clone(),
                });
            }
            let find = |role: &'static str, name: &str| {
                link_index
                    .get(name)
                    .copied()
                    .ok_or_else(|| RobotError::MissingLink {
                        file: f(),
                        joint: j.name.clone(),
                        role,
                        link: name.to_string(),
                    })
            };
            let parent = find("parent", &j.parent.link)?;
            let child = find("child", &j.child.link)?;
            if let Some(prev) = robot.links[child].parent_joint {
                return Err(RobotError::TwoParents {
                    file: f(),
                    link: j.child.link.clone(),
                    first: urdf.joints[prev].name.clone(),
                    second: j.name.clone(),
                });
            }
            robot.links[child].parent_joint = Some(ji);
            let kind = match j.joint_type {
                urdf_rs::JointType::Revolute => JointKind::Revolute,
                urdf_rs::JointType::Continuous => JointKind::Continuous,
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                urdf_rs::JointType::Fixed
                | urdf_rs::JointType::Floating
                | urdf_rs::JointType::Planar
                | urdf_rs::JointType::Spherical => JointKind::Fixed,
            };
            // NaN or ±inf in a joint's frame would turn every pose below it into NaN
            for (what, values) in [
                ("<origin xyz>", j.origin.xyz.0),
                ("<origin rpy>", j.origin.rpy.0),
                ("<axis xyz>", j.axis.xyz.0),
            ] {
                if values.iter().any(|v| !v.is_finite()) {
                    return Err(RobotError::NotFinite {
                        file: f(),
                        joint: j.name.clone(),
                        what,
                        values: format!("{} {} {}", values[0], values[1], values[2]),
                    });
                }
            }
            let axis_v = Vector3::from(j.axis.xyz.0);
            let axis = if kind.is_movable() {
                Unit::try_new(axis_v, 1e-12).ok_or_else(|| RobotError::ZeroAxis {
                    file: f(),
                    joint: j.name.clone(),
                })?
            } else {
                Unit::try_new(axis_v, 1e-12).unwrap_or(Vector3::x_axis())
            };
            let limits = matches!(kind, JointKind::Revolute | JointKind::Prismatic)
                .then_some((j.limit.lower, j.limit.upper))
                .filter(|(lo, hi)| lo.is_finite() && hi.is_finite() && lo <= hi);
            let velocity =
                (kind.is_movable() && j.limit.velocity.is_finite() && j.limit.velocity > 0.0)
                    .then_some(j.limit.velocity);
            robot.joints.push(Joint {
                name: j.name.clone(),
                kind,
                parent,
                child,
                parent_from_joint: pose(j.origin.xyz.0, j.origin.rpy.0),
                axis,
                limits,
                velocity,
                mimic: None,
            });
        }
        for (ji, j) in urdf.joints.iter().enumerate() {
            if let Some(m) = &j.mimic {
                let target = joint_index
                    .get(m.joint.as_str())
                    .copied()
                    .filter(|&t| robot.joints[t].kind.is_movable() && t != ji)
                    .ok_or_else(|| RobotError::BadMimic {
                        file: f(),
                        joint: j.name.clone(),
                        target: m.joint.clone(),
                    })?;
                let (multiplier, offset) = (m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0));
                if !(multiplier.is_finite() && offset.is_finite()) {
                    return Err(RobotError::NotFinite {
                        file: f(),
                        joint: j.name.clone(),
                        what: "<mimic multiplier offset>",
                        values: format!("{multiplier} {offset}"),
                    });
                }
                robot.joints[ji].mimic = Some(Mimic {
                    joint: target,
                    multiplier,
                    offset,
                });
            }
        }
        let roots: Vec<usize> = (0..robot.links.len())
            .filter(|&i| robot.links[i].parent_joint.is_none())
            .collect();
        match roots.len() {
            0 => return Err(RobotError::Cycle { file: f() }),
            1 => robot.root = roots[0],
            count => {
                return Err(RobotError::SeveralRoots {
                    file: f(),
                    count,
                    roots: roots
                        .iter()
                        .map(|&i| robot.links[i].name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                });
            }
        }
        // breadth-first from the root; joints not reached sit on a cycle
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
        for (ji, j) in robot.joints.iter().enumerate() {
            children[j.parent].push(ji);
        }
        let mut queue = std::collections::VecDeque::from([robot.root]);
        while let Some(link) = queue.pop_front() {
            for &ji in &children[link] {
                robot.order.push(ji);
                queue.push_back(robot.joints[ji].child);
            }
        }
        if robot.order.len() != robot.joints.len() {
            return Err(RobotError::Cycle { file: f() });
        }
        // a mimic chain must not loop: resolve targets that are themselves mimics
        for ji in 0..robot.joints.len() {
            let mut seen = 0;
            let mut cur = ji;
            while let Some(m) = robot.joints[cur].mimic {
                cur = m.joint;
                seen += 1;
                if seen > robot.joints.len() {
                    return Err(RobotError::BadMimic {
                        file: f(),
                        joint: robot.joints[ji].name.clone(),
                        target: robot.joints[cur].name.clone(),
                    });
                }
            }
        }
        Ok((robot, warnings))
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

fn rgba(c: &[f64; 4]) -> [f32; 4] {
    [c[0] as f32, c[1] as f32, c[2] as f32, c[3] as f32]
}

fn visual(
    v: &urdf_rs::Visual,
    named: &HashMap<&str, [f32; 4]>,
    meshes: &dyn MeshSource,
    cache: &mut HashMap<String, Option<Arc<TriMesh>>>,
    warnings: &mut Vec<Warning>,
) -> Visual {
    let material_color = v.material.as_ref().and_then(|m| {
        m.color
            .as_ref()
            .map(|c| rgba(&c.rgba.0))
            .or_else(|| named.get(m.name.as_str()).copied())
    });
    let shape = match &v.geometry {
        urdf_rs::Geometry::Box { size } => Shape::Box { size: size.0 },
        urdf_rs::Geometry::Cylinder { radius, length }
        | urdf_rs::Geometry::Capsule { radius, length } => Shape::Cylinder {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: *radius },
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let scale = scale.map_or([1.0; 3], |s| s.0);
            let key = format!("{filename}|{scale:?}");
            let mesh = cache
                .entry(key)
                .or_insert_with(|| match load_mesh(meshes, filename, scale) {
                    Ok(m) => Some(Arc::new(m)),
                    Err(w) => {
                        warnings.push(w);
                        None
                    }
                })
                .clone();
            Shape::Mesh {
                source: filename.clone(),
                mesh,
            }
        }
    };
    Visual {
        link_from_visual: pose(v.origin.xyz.0, v.origin.rpy.0),
        shape,
        color: material_color,
    }
}
