//! The built-in person: the CMU motion-capture skeleton of `assets/cmu.asf` (30 bones, the 62
//! channels of the CMU database's ASF/AMC data, SPEC §12), compiled into the binary like the
//! built-in Panda. Data whose DoFs are these channels opens on it.

use super::error::Result;
use super::model::Robot;

/// The ASF text of the built-in CMU skeleton.
pub const CMU_ASF: &str = include_str!("../../../assets/cmu.asf");

/// The name `--urdf` and `render` take for it.
pub const CMU_NAME: &str = "builtin:cmu";
/// The name `--urdf` and `render` take for the built-in Panda.
pub const PANDA_NAME: &str = "builtin:panda";

/// Loads the built-in CMU skeleton.
pub fn builtin_cmu() -> Result<Robot> {
    let mut robot = Robot::from_asf("built-in CMU skeleton", CMU_ASF)?;
    robot.name = "CMU skeleton (built in)".into();
    Ok(robot)
}

/// `true` when DoF names are the CMU channels: `root0`…`root5` and the channels of at least
/// half the skeleton's bones.
pub fn is_cmu_data(dofs: &[String]) -> bool {
    let has = |n: &str| dofs.iter().any(|d| d == n);
    let roots = (0..6).all(|k| has(&format!("root{k}")));
    let bones = [
        "lfemur0",
        "rfemur0",
        "ltibia0",
        "rtibia0",
        "lhumerus0",
        "rhumerus0",
        "thorax0",
        "head0",
    ];
    roots && bones.iter().filter(|b| has(b)).count() >= bones.len() / 2
}
