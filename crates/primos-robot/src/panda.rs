//! The built-in robot: the Franka Panda of `assets/panda_primitive.urdf`, compiled into the
//! binary so the editor and the web build need no files.

use super::error::{Result, Warning};
use super::mesh::NoMeshes;
use super::model::Robot;

/// The URDF text of the built-in Panda.
pub const PANDA_URDF: &str = include_str!("../../../assets/panda_primitive.urdf");

/// Loads the built-in Panda (primitive shapes only).
pub fn builtin_panda() -> Result<(Robot, Vec<Warning>)> {
    Robot::from_urdf("built-in panda", PANDA_URDF, &NoMeshes)
}
