//! Robots from URDF (SPEC §10): the kinematic tree, meshes, forward kinematics, the DoF → joint
//! mapping, and the built-in Franka Panda made of primitive shapes.

pub mod error;
pub mod fk;
pub mod jacobian;
pub mod limits;
pub mod mapping;
pub mod mesh;
pub mod model;
pub mod panda;
pub mod sample;
pub mod task;

pub use error::{RobotError, Warning};
pub use mesh::{FileMeshes, MemoryMeshes, MeshSource, NoMeshes, TriMesh};
pub use model::{Joint, JointKind, Link, Robot, Shape, Visual};

/// Loads a URDF file from disk, meshes resolved against its folder, the package paths and then
/// `ROS_PACKAGE_PATH`.
pub fn load_urdf_file(
    path: &std::path::Path,
    package_paths: &[std::path::PathBuf],
) -> Result<(Robot, Vec<Warning>), RobotError> {
    let (file, text) = read_urdf(path)?;
    let meshes = FileMeshes {
        base_dir: path.parent().map(|p| p.to_path_buf()).unwrap_or_default(),
        package_paths: package_paths.to_vec(),
        use_ros_package_path: true,
    };
    Robot::from_urdf(&file, &text, &meshes)
}

/// Loads only the kinematics of a URDF file (joints, links, limits): no mesh is read, so none
/// can be missing.
pub fn load_urdf_kinematics(path: &std::path::Path) -> Result<Robot, RobotError> {
    let (file, text) = read_urdf(path)?;
    // every warning is about a mesh, which kinematics do not need
    Robot::from_urdf(&file, &text, &NoMeshes).map(|(robot, _)| robot)
}

fn read_urdf(path: &std::path::Path) -> Result<(String, String), RobotError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| RobotError::Read {
        file: file.clone(),
        source,
    })?;
    Ok((file, text))
}
