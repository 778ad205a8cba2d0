//! Robots from URDF (SPEC §10) and motion-capture skeletons (ASF, BVH: SPEC §12): the kinematic tree, meshes, forward kinematics, the DoF → joint
//! mapping, and the built-in Franka Panda made of primitive shapes.

#![forbid(unsafe_code)]

pub mod asf;
pub mod bvh;
pub mod cmu;
pub mod collada;
pub mod error;
pub mod figures;
pub mod fk;
pub mod ground;
pub mod hand;
pub mod jacobian;
pub mod limits;
pub mod mapping;
pub mod mesh;
pub mod model;
pub mod packages;
pub mod panda;
pub mod sample;
pub mod skeleton;
pub mod task;
pub mod units;
pub mod urdf;
mod urdf_missing;
pub mod xml_depth;

use primos_io::files::Inputs;

pub use error::{RobotError, Warning};
pub use mesh::{FileMeshes, MemoryMeshes, MeshSource, NoMeshes, TriMesh};
pub use model::{Joint, JointKind, Link, Robot, Shape, Visual};

impl Robot {
    /// A robot description by its file name: an ASF or BVH skeleton (SPEC §12), else a URDF.
    pub fn from_description(
        file: &str,
        text: &str,
        meshes: &dyn MeshSource,
    ) -> Result<(Self, Vec<Warning>), RobotError> {
        let lower = file.to_ascii_lowercase();
        if primos_io::amc::is_asf_file(&lower) {
            Ok((Self::from_asf(file, text)?, Vec::new()))
        } else if primos_io::bvh::is_bvh_file(&lower) {
            Ok((Self::from_bvh(file, text)?, Vec::new()))
        } else {
            Self::from_urdf(file, text, meshes)
        }
    }
}

/// A built-in robot by the name `--urdf` takes (`builtin:cmu`, `builtin:panda`).
pub fn builtin(path: &std::path::Path) -> Option<Result<Robot, RobotError>> {
    match path.to_str()? {
        cmu::CMU_NAME => Some(cmu::builtin_cmu()),
        cmu::PANDA_NAME => Some(panda::builtin_panda().map(|(r, _)| r)),
        _ => None,
    }
}

/// Loads a URDF file from disk, meshes resolved against its folder, the package paths, the
/// environment and the folders above it ([`packages`]); the files read are noted in `inputs`.
pub fn load_urdf_file(
    path: &std::path::Path,
    package_paths: &[std::path::PathBuf],
    inputs: &Inputs,
) -> Result<(Robot, Vec<Warning>), RobotError> {
    load_urdf_found(path, package_paths, inputs).map(|l| (l.robot, l.warnings))
}

/// A robot loaded from disk, and the package-holding folders its meshes were found in.
#[derive(Debug)]
pub struct LoadedUrdf {
    pub robot: Robot,
    pub warnings: Vec<Warning>,
    pub package_roots: Vec<std::path::PathBuf>,
}

/// [`load_urdf_file`], saying where `package://` meshes were found too.
pub fn load_urdf_found(
    path: &std::path::Path,
    package_paths: &[std::path::PathBuf],
    inputs: &Inputs,
) -> Result<LoadedUrdf, RobotError> {
    if let Some(robot) = builtin(path) {
        return Ok(LoadedUrdf {
            robot: robot?,
            warnings: Vec::new(),
            package_roots: Vec::new(),
        });
    }
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("xacro"))
    {
        return Err(RobotError::Xacro {
            file: path.display().to_string(),
        });
    }
    let (file, text) = read_urdf(path, inputs)?;
    let dir = path.parent().unwrap_or(std::path::Path::new(""));
    let meshes = FileMeshes::new(dir, package_paths);
    let loaded = Robot::from_description(&file, &text, &meshes);
    let FileMeshes {
        found_roots,
        inputs: meshes_read,
        ..
    } = meshes;
    inputs.extend(meshes_read);
    let (robot, warnings) = loaded?;
    Ok(LoadedUrdf {
        robot,
        warnings,
        package_roots: found_roots.into_inner().into_iter().collect(),
    })
}

/// Loads only the kinematics of a URDF file (joints, links, limits): no mesh is read, so none
/// can be missing.
pub fn load_urdf_kinematics(path: &std::path::Path, inputs: &Inputs) -> Result<Robot, RobotError> {
    if let Some(robot) = builtin(path) {
        return robot;
    }
    let (file, text) = read_urdf(path, inputs)?;
    // every warning is about a mesh, which kinematics do not need
    Robot::from_description(&file, &text, &NoMeshes).map(|(robot, _)| robot)
}

fn read_urdf(path: &std::path::Path, inputs: &Inputs) -> Result<(String, String), RobotError> {
    let file = path.display().to_string();
    let text = primos_io::files::read_text(path, inputs)?;
    Ok((file, text))
}
