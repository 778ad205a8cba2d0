//! URDF → the robot model (SPEC §10): `urdf-rs` parses the XML; this converts its links
//! (visuals with materials and meshes), joints (kind, origin, axis, limits) and mimics into a
//! [`Robot`], which `Robot::assemble` checks to be one tree.

use std::collections::HashMap;
use std::sync::Arc;

use nalgebra::{Unit, Vector3};

use super::error::{Result, RobotError, Warning};
use super::mesh::{MeshSource, TriMesh, load_mesh};
use super::model::{Joint, JointKind, Link, Mimic, Robot, Shape, Visual, pose};
use super::xml_depth::{MAX_XML_DEPTH, too_deep};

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
        // the parser recurses per element: a document nested past the limit would overflow
        // the stack, so it is refused before parsing
        if let Some(line) = too_deep(text.as_bytes(), MAX_XML_DEPTH) {
            return Err(RobotError::TooDeep {
                file: file.to_string(),
                line,
                max: MAX_XML_DEPTH,
            });
        }
        let urdf = urdf_rs::read_from_string(text).map_err(|e| RobotError::Parse {
            file: file.to_string(),
            reason: super::urdf_missing::explain(text, &e.to_string()),
        })?;
        from_parsed(file, &urdf, meshes)
    }
}

/// The largest magnitude of a mesh's `scale` drawn (a mesh a million times its size is a typo).
const MAX_MESH_SCALE: f64 = 1e6;

fn from_parsed(
    file: &str,
    urdf: &urdf_rs::Robot,
    meshes: &dyn MeshSource,
) -> Result<(Robot, Vec<Warning>)> {
    if urdf.links.is_empty() {
        return Err(RobotError::NoLinks {
            file: file.to_string(),
        });
    }
    let mut link_index = HashMap::new();
    for (i, l) in urdf.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(RobotError::DuplicateLink {
                file: file.to_string(),
                link: l.name.clone(),
            });
        }
    }
    let (links, warnings) = links(urdf, meshes);
    let mut joint_index = HashMap::new();
    let mut joints = Vec::with_capacity(urdf.joints.len());
    for (ji, j) in urdf.joints.iter().enumerate() {
        if joint_index.insert(j.name.as_str(), ji).is_some() {
            return Err(RobotError::DuplicateJoint {
                file: file.to_string(),
                joint: j.name.clone(),
            });
        }
        joints.push(joint(file, j, &link_index)?);
    }
    for (ji, j) in urdf.joints.iter().enumerate() {
        if let Some(m) = &j.mimic {
            joints[ji].mimic = Some(mimic(file, j, m, ji, &joint_index, &joints)?);
        }
    }
    let robot = Robot::assemble(file, urdf.name.clone(), links, joints)?;
    Ok((robot, warnings))
}

/// Every link with its visuals (named materials defined at the top level; each mesh file
/// loaded once), and the warnings of meshes that could not be loaded.
fn links(urdf: &urdf_rs::Robot, meshes: &dyn MeshSource) -> (Vec<Link>, Vec<Warning>) {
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
                .map(|v| visual(&l.name, v, &named, meshes, &mut mesh_cache, &mut warnings))
                .collect(),
            parent_joint: None,
            frame_only: false,
        })
        .collect();
    (links, warnings)
}

/// One URDF joint: its links by name, its kind (floating, planar and spherical as fixed), a
/// finite frame, a unit axis for a movable joint, and its limits where they are usable.
fn joint(file: &str, j: &urdf_rs::Joint, link_index: &HashMap<&str, usize>) -> Result<Joint> {
    let find = |role: &'static str, name: &str| {
        link_index
            .get(name)
            .copied()
            .ok_or_else(|| RobotError::MissingLink {
                file: file.to_string(),
                joint: j.name.clone(),
                role,
                link: name.to_string(),
            })
    };
    let parent = find("parent", &j.parent.link)?;
    let child = find("child", &j.child.link)?;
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
                file: file.to_string(),
                joint: j.name.clone(),
                what,
                values: format!("{} {} {}", values[0], values[1], values[2]),
            });
        }
    }
    let axis_v = Vector3::from(j.axis.xyz.0);
    let axis = if kind.is_movable() {
        Unit::try_new(axis_v, 1e-12).ok_or_else(|| RobotError::ZeroAxis {
            file: file.to_string(),
            joint: j.name.clone(),
        })?
    } else {
        Unit::try_new(axis_v, 1e-12).unwrap_or(Vector3::x_axis())
    };
    // a limit that is not a number would switch its check off without a word
    let l = &j.limit;
    let ranged = matches!(kind, JointKind::Revolute | JointKind::Prismatic);
    let bad = if ranged && !(l.lower.is_finite() && l.upper.is_finite() && l.lower <= l.upper) {
        Some(("<limit lower upper>", format!("{} {}", l.lower, l.upper)))
    } else if kind.is_movable() && !(l.velocity.is_finite() && l.velocity >= 0.0) {
        Some(("<limit velocity>", l.velocity.to_string()))
    } else {
        None
    };
    if let Some((what, value)) = bad {
        return Err(RobotError::BadLimit {
            file: file.to_string(),
            joint: j.name.clone(),
            what,
            value,
        });
    }
    let limits = matches!(kind, JointKind::Revolute | JointKind::Prismatic)
        .then_some((j.limit.lower, j.limit.upper))
        .filter(|(lo, hi)| lo.is_finite() && hi.is_finite() && lo <= hi);
    let velocity = (kind.is_movable() && j.limit.velocity.is_finite() && j.limit.velocity > 0.0)
        .then_some(j.limit.velocity);
    Ok(Joint {
        name: j.name.clone(),
        kind,
        parent,
        child,
        parent_from_joint: pose(j.origin.xyz.0, j.origin.rpy.0),
        axis,
        limits,
        velocity,
        mimic: None,
    })
}

/// Joint `ji`'s `<mimic>`: another movable joint, with a finite multiplier and offset.
fn mimic(
    file: &str,
    j: &urdf_rs::Joint,
    m: &urdf_rs::Mimic,
    ji: usize,
    joint_index: &HashMap<&str, usize>,
    joints: &[Joint],
) -> Result<Mimic> {
    let target = joint_index
        .get(m.joint.as_str())
        .copied()
        .filter(|&t| joints[t].kind.is_movable() && t != ji)
        .ok_or_else(|| RobotError::BadMimic {
            file: file.to_string(),
            joint: j.name.clone(),
            target: m.joint.clone(),
        })?;
    let (multiplier, offset) = (m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0));
    if !(multiplier.is_finite() && offset.is_finite()) {
        return Err(RobotError::NotFinite {
            file: file.to_string(),
            joint: j.name.clone(),
            what: "<mimic multiplier offset>",
            values: format!("{multiplier} {offset}"),
        });
    }
    Ok(Mimic {
        joint: target,
        multiplier,
        offset,
    })
}

fn rgba(c: &[f64; 4]) -> [f32; 4] {
    [c[0] as f32, c[1] as f32, c[2] as f32, c[3] as f32]
}

fn visual(
    link: &str,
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
            // a scale of NaN, inf or 1e300 would make the mesh vanish (or fill the view): said
            if scale
                .iter()
                .any(|s| !s.is_finite() || s.abs() > MAX_MESH_SCALE)
            {
                warnings.push(Warning(format!(
                    "link '{link}': mesh '{filename}' has scale {} {} {}, which primos does not draw (a finite scale up to {MAX_MESH_SCALE:e} is)",
                    scale[0], scale[1], scale[2]
                )));
                return Visual {
                    link_from_visual: pose(v.origin.xyz.0, v.origin.rpy.0),
                    shape: Shape::Mesh {
                        source: filename.clone(),
                        mesh: None,
                    },
                    color: material_color,
                };
            }
            let key = format!("{filename}|{scale:?}");
            let mesh = cache
                .entry(key)
                .or_insert_with(|| match load_mesh(meshes, filename, scale) {
                    Ok((m, said)) => {
                        warnings.extend(said);
                        Some(Arc::new(m))
                    }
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
