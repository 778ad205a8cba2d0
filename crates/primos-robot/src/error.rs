//! Errors of loading a robot description: each names the file and what is wrong in plain words.

use thiserror::Error;

/// Why a robot could not be loaded.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum RobotError {
    /// Reading the file (not a regular file, too large, unreadable, not UTF-8).
    #[error(transparent)]
    Io(#[from] primos_io::IoError),
    #[error(
        "{file}: line {line}: the XML nests deeper than {max} elements, past what primos reads (a generated or damaged file?)"
    )]
    TooDeep {
        file: String,
        line: usize,
        max: usize,
    },
    #[error(
        "{file}: the pose of link '{link}' is not a finite number (the joint origins above it add up past any number)"
    )]
    NotFinitePose { file: String, link: String },
    #[error("{file}: cannot read it: {source}")]
    Read {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error(
        "{file}: a xacro file, not a URDF yet: expand it first, e.g. `xacro {file} -o robot.urdf` \
         (ROS 2: `ros2 run xacro xacro …`, ROS 1: `rosrun xacro xacro …`), then open robot.urdf"
    )]
    Xacro { file: String },
    #[error("{file}: not a valid URDF: {reason}")]
    Parse { file: String, reason: String },
    #[error("{file}: joint '{joint}' has {what} \"{values}\": every value must be a finite number")]
    NotFinite {
        file: String,
        joint: String,
        what: &'static str,
        values: String,
    },
    #[error(
        "{file}: joint '{joint}' has {what} \"{value}\": a joint's limits are finite numbers, \
         lower ≤ upper, its velocity limit ≥ 0"
    )]
    BadLimit {
        file: String,
        joint: String,
        what: &'static str,
        value: String,
    },
    #[error("{file}: the robot has no links")]
    NoLinks { file: String },
    #[error("{file}: the link name '{link}' is used twice")]
    DuplicateLink { file: String, link: String },
    #[error("{file}: the joint name '{joint}' is used twice")]
    DuplicateJoint { file: String, joint: String },
    #[error("{file}: joint '{joint}' names the {role} link '{link}', which does not exist")]
    MissingLink {
        file: String,
        joint: String,
        role: &'static str,
        link: String,
    },
    #[error("{file}: link '{link}' is the child of two joints ('{first}' and '{second}')")]
    TwoParents {
        file: String,
        link: String,
        first: String,
        second: String,
    },
    #[error("{file}: the robot has {count} root links ({roots}); a URDF is one tree")]
    SeveralRoots {
        file: String,
        count: usize,
        roots: String,
    },
    #[error("{file}: the joints form a cycle (every link has a parent)")]
    Cycle { file: String },
    #[error(
        "{file}: joint '{joint}' mimics '{target}', which is not a movable joint of this robot"
    )]
    BadMimic {
        file: String,
        joint: String,
        target: String,
    },
    #[error("{file}: joint '{joint}' has a zero-length axis")]
    ZeroAxis { file: String, joint: String },
    #[error("'{name}' is not a joint of the robot (movable joints: {available})")]
    UnknownJoint { name: String, available: String },
    #[error("joint values must look like \"name=value,name=value\": {0}")]
    BadJointList(String),
}

/// A problem that does not stop the robot from loading (it is drawn without that part).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Warning(pub String);

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

pub type Result<T, E = RobotError> = std::result::Result<T, E>;
