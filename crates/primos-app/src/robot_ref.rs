//! Where the robot on show came from, as a session file records it: built in, a URDF on disk
//! (paths relative to the session file where they can be), or files the user picked — then the
//! URDF and the meshes it used are embedded (base64), so the session reopens anywhere, a browser
//! included.

use std::cell::RefCell;
use std::collections::BTreeMap;

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD;
use serde::{Deserialize, Serialize};

use crate::error::AppError;
use primos_robot::{MemoryMeshes, MeshSource, Robot, Warning};

/// Where the session's robot came from.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobotRef {
    /// The built-in Panda.
    #[default]
    Builtin,
    /// The built-in CMU skeleton (SPEC §12), for data on the CMU channels.
    BuiltinCmu,
    /// A URDF on disk, with the package paths it was opened with. In a saved session the paths
    /// are relative to the session file's folder when they share a folder with it, absolute
    /// otherwise.
    Urdf {
        urdf: String,
        package_paths: Vec<String>,
    },
    /// A URDF and meshes picked or dropped as files, carried whole.
    Embedded(EmbeddedRobot),
    /// What sessions before embedding wrote for picked files: the built-in Panda stands in.
    Picked { name: String },
}

/// A URDF's text and the mesh files it used, by file name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EmbeddedRobot {
    /// The URDF's file name.
    pub name: String,
    pub urdf: String,
    #[serde(default)]
    pub meshes: BTreeMap<String, Base64>,
}

/// Bytes written as a base64 string (RFC 4648, padded).
#[derive(Clone, PartialEq)]
pub struct Base64(pub Vec<u8>);

impl std::fmt::Debug for Base64 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Base64({} bytes)", self.0.len())
    }
}

impl Serialize for Base64 {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&STANDARD.encode(&self.0))
    }
}

impl<'de> Deserialize<'de> for Base64 {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        STANDARD
            .decode(text.as_bytes())
            .map(Base64)
            .map_err(|e| serde::de::Error::custom(format!("an embedded file is not base64: {e}")))
    }
}

/// A mesh source that keeps the files a URDF read (by file name, as [`MemoryMeshes`] finds them
/// again), so that exactly those are embedded.
struct Noting<'a> {
    inner: &'a dyn MeshSource,
    read: RefCell<BTreeMap<String, Base64>>,
}

impl MeshSource for Noting<'_> {
    fn read(&self, uri: &str) -> Result<(String, Vec<u8>), Warning> {
        let (name, bytes) = self.inner.read(uri)?;
        let file = name.rsplit(['/', '\\']).next().unwrap_or(&name).to_string();
        self.read.borrow_mut().insert(file, Base64(bytes.clone()));
        Ok((name, bytes))
    }
}

/// Files picked together first (by file name), then, for what they lack, a URDF's own folder
/// and package paths on disk.
pub struct PickedThenDisk<'a> {
    pub picked: &'a MemoryMeshes,
    pub disk: Option<&'a dyn MeshSource>,
}

impl MeshSource for PickedThenDisk<'_> {
    fn read(&self, uri: &str) -> Result<(String, Vec<u8>), Warning> {
        match (self.picked.read(uri), self.disk) {
            (Ok(found), _) => Ok(found),
            (Err(_), Some(disk)) => disk.read(uri),
            (Err(w), None) => Err(w),
        }
    }
}

impl EmbeddedRobot {
    /// The robot of a URDF's text with its meshes from `meshes`; the embedding keeps the URDF
    /// and the mesh files it read.
    pub fn load(
        name: &str,
        urdf: &str,
        meshes: &dyn MeshSource,
    ) -> Result<(Robot, Vec<Warning>, Self), AppError> {
        let noting = Noting {
            inner: meshes,
            read: RefCell::default(),
        };
        let (robot, warnings) = Robot::from_description(name, urdf, &noting)?;
        let embedded = Self {
            name: name.to_string(),
            urdf: urdf.to_string(),
            meshes: noting.read.into_inner(),
        };
        Ok((robot, warnings, embedded))
    }

    /// The robot again, from what is embedded.
    fn robot(&self) -> Result<(Robot, Vec<Warning>), AppError> {
        let meshes = MemoryMeshes {
            files: self
                .meshes
                .iter()
                .map(|(n, b)| (n.clone(), b.0.clone()))
                .collect(),
        };
        Ok(Robot::from_description(&self.name, &self.urdf, &meshes)?)
    }
}

impl RobotRef {
    /// A URDF on disk and its package folders, as given.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn urdf(urdf: &std::path::Path, package_paths: &[std::path::PathBuf]) -> Self {
        Self::Urdf {
            urdf: urdf.display().to_string(),
            package_paths: package_paths
                .iter()
                .map(|p| p.display().to_string())
                .collect(),
        }
    }

    /// The reference as a session file in folder `dir` records it: paths relative to `dir`
    /// where they can be.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn relative_to(&self, dir: &std::path::Path) -> Self {
        let rel = |p: &String| {
            let path = std::path::Path::new(p);
            match relative_path(path, dir) {
                Some(r) => r.display().to_string(),
                // nothing in common: absolute, so that it means the same from the session's folder
                None => std::path::absolute(path)
                    .map_or_else(|_| p.clone(), |a| a.display().to_string()),
            }
        };
        match self {
            Self::Urdf {
                urdf,
                package_paths,
            } => Self::Urdf {
                urdf: rel(urdf),
                package_paths: package_paths.iter().map(rel).collect(),
            },
            other => other.clone(),
        }
    }

    /// The reference with relative paths taken from `dir` (the folder of the session it was
    /// read from), so that it means the same wherever it is saved next.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn resolved_in(&self, dir: Option<&std::path::Path>) -> Self {
        let (
            Some(dir),
            Self::Urdf {
                urdf,
                package_paths,
            },
        ) = (dir, self)
        else {
            return self.clone();
        };
        let at = |p: &String| dir.join(p).display().to_string();
        Self::Urdf {
            urdf: at(urdf),
            package_paths: package_paths.iter().map(at).collect(),
        }
    }

    /// The robot it names, with what the user should know (mesh warnings, a stand-in).
    /// Relative paths are taken from `dir`, the session file's folder (natively); the files
    /// read from disk are noted in `read`.
    pub fn load(
        &self,
        dir: Option<&std::path::Path>,
        read: &primos_io::files::Inputs,
    ) -> Result<(Robot, Vec<String>), AppError> {
        let builtin = || -> Result<Robot, AppError> { Ok(primos_robot::panda::builtin_panda()?.0) };
        let said = |robot: Robot, w: Vec<Warning>| {
            let notes = warnings_message(&robot, &w).into_iter().collect();
            (robot, notes)
        };
        match self {
            Self::Builtin => Ok((builtin()?, Vec::new())),
            Self::BuiltinCmu => Ok((primos_robot::cmu::builtin_cmu()?, Vec::new())),
            Self::Embedded(e) => {
                let (robot, warnings) = e.robot()?;
                Ok(said(robot, warnings))
            }
            Self::Picked { name } => Ok((
                builtin()?,
                vec![format!(
                    "the session's robot {name} was picked from files but not saved with it: \
                     showing the built-in Panda (open the URDF with its meshes again)"
                )],
            )),
            #[cfg(not(target_arch = "wasm32"))]
            Self::Urdf {
                urdf,
                package_paths,
            } => {
                let at = |p: &String| match dir {
                    Some(d) => d.join(p),
                    None => std::path::PathBuf::from(p),
                };
                let paths: Vec<_> = package_paths.iter().map(at).collect();
                match primos_robot::load_urdf_file(&at(urdf), &paths, read) {
                    Ok((robot, warnings)) => Ok(said(robot, warnings)),
                    // the data and edits are worth opening without their robot
                    Err(e) => Ok((
                        builtin()?,
                        vec![format!(
                            "the session's robot could not be loaded ({e}): showing the built-in \
                             Panda (open the URDF again, or move it back)"
                        )],
                    )),
                }
            }
            #[cfg(target_arch = "wasm32")]
            Self::Urdf { urdf, .. } => {
                let _ = (dir, read);
                Ok((
                    builtin()?,
                    vec![format!(
                        "the session's robot {urdf} is a file path, which a browser cannot \
                         open: showing the built-in Panda (open the URDF with its meshes)"
                    )],
                ))
            }
        }
    }
}

/// `path` relative to the folder `dir` (both made absolute from the working folder, `..` and
/// links resolved where they exist), when they share a named folder; `None` otherwise.
#[cfg(not(target_arch = "wasm32"))]
pub fn relative_path(path: &std::path::Path, dir: &std::path::Path) -> Option<std::path::PathBuf> {
    use std::path::Component;
    let full = |p: &std::path::Path| std::fs::canonicalize(p).or_else(|_| std::path::absolute(p));
    let path = full(path).ok()?;
    let dir = full(dir).ok()?;
    let p: Vec<_> = path.components().collect();
    let d: Vec<_> = dir.components().collect();
    let common = p.iter().zip(&d).take_while(|(a, b)| a == b).count();
    if !p[..common]
        .iter()
        .any(|c| matches!(c, Component::Normal(_)))
    {
        return None;
    }
    let mut out = std::path::PathBuf::new();
    for _ in common..d.len() {
        out.push("..");
    }
    for c in &p[common..] {
        out.push(c);
    }
    if out.as_os_str().is_empty() {
        out.push(".");
    }
    Some(out)
}

/// The mesh warnings of a robot as one message (`None` when there are none): a first line that
/// says how many of its meshes are missing and what to do, then each warning (every place
/// searched) on a line of its own — the message bar shows the first and the rest on demand.
pub fn warnings_message(
    robot: &primos_robot::Robot,
    warnings: &[primos_robot::Warning],
) -> Option<String> {
    if warnings.is_empty() {
        return None;
    }
    // each mesh file once (links may share one)
    let mut meshes = std::collections::BTreeMap::new();
    for v in robot.links.iter().flat_map(|l| &l.visuals) {
        if let primos_robot::Shape::Mesh { source, mesh } = &v.shape {
            *meshes.entry(source.as_str()).or_insert(true) &= mesh.is_some();
        }
    }
    let missing = meshes.values().filter(|loaded| !**loaded).count();
    let hint = if cfg!(target_arch = "wasm32") {
        "pick the mesh files together with the URDF"
    } else {
        "add the folder that holds the package under Package paths (robot panel), or pick the meshes with the URDF"
    };
    let summary = if missing > 0 {
        format!(
            "{missing} of {} meshes could not be loaded — the robot is drawn without them; {hint}",
            meshes.len()
        )
    } else {
        let n = warnings.len();
        format!(
            "the robot loaded with {n} warning{}",
            if n == 1 { "" } else { "s" }
        )
    };
    let details: Vec<&str> = warnings.iter().map(|w| w.0.as_str()).collect();
    Some(format!("{summary}\n{}", details.join("\n")))
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;
    use std::path::{Path, PathBuf};

    #[test]
    fn paths_relative_to_a_folder() {
        let r = |p: &str, d: &str| relative_path(Path::new(p), Path::new(d));
        assert_eq!(
            r("/lab/robots/panda.urdf", "/lab/sessions"),
            Some(PathBuf::from("../robots/panda.urdf"))
        );
        assert_eq!(
            r("/lab/s/panda.urdf", "/lab/s"),
            Some(PathBuf::from("panda.urdf"))
        );
        assert_eq!(
            r("/lab/a/b/c.urdf", "/lab/x/y/z"),
            Some(PathBuf::from("../../../a/b/c.urdf"))
        );
        assert_eq!(r("/lab/s", "/lab/s"), Some(PathBuf::from(".")));
        // only the root in common: kept as it is
        assert_eq!(r("/opt/ros/panda.urdf", "/home/me"), None);
    }

    #[test]
    fn embedded_bytes_round_trip_through_base64() {
        let e = EmbeddedRobot {
            name: "r.urdf".into(),
            urdf: "<robot name=\"r\"/>".into(),
            meshes: [("m.stl".to_string(), Base64((0..=255).collect()))].into(),
        };
        let text = serde_json::to_string(&RobotRef::Embedded(e.clone())).unwrap();
        // the 256 bytes 0…255 in base64 start so (RFC 4648 alphabet)
        assert!(
            text.contains("\"AAECAwQFBgcICQoLDA0ODxAREhMUFRYXGBkaGxwdHh8g"),
            "{text}"
        );
        let back: RobotRef = serde_json::from_str(&text).unwrap();
        assert_eq!(back, RobotRef::Embedded(e));
        let bad = text.replace("AAEC", "A@EC");
        let err = serde_json::from_str::<RobotRef>(&bad).unwrap_err();
        assert!(err.to_string().contains("not base64"), "{err}");
    }
}
