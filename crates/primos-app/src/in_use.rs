//! The files on disk the session on show is made of: what no save of the editor may replace.
//!
//! Its demonstrations (with their contexts) and its robot (the URDF or skeleton and the meshes
//! read). A session or a model the editor opened is not among them — its contents were taken
//! in whole — so saving the session over the file it came from is the ordinary *Save*.

use primos_io::files::Inputs;

/// The files of the data and of the robot on show, each replaced when new data or a new robot
/// is installed.
#[derive(Debug, Default)]
pub struct FilesInUse {
    pub(crate) data: Inputs,
    pub(crate) robot: Inputs,
}

impl FilesInUse {
    /// Every file in use: what a save hands to the writer to refuse.
    pub fn all(&self) -> Inputs {
        let all = self.data.clone();
        all.extend(self.robot.clone());
        all
    }
}
