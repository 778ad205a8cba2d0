//! Where a ROS `package://PKG/PATH` URI may live, the way ROS users lay packages out, in the
//! order tried: the package paths given (`--package-path`, the editor's *Package paths*), each
//! folder of `ROS_PACKAGE_PATH` (ROS 1), `<prefix>/share/PKG` for each prefix of
//! `AMENT_PREFIX_PATH` (ROS 2), then the folders above the URDF, nearest first: a folder that
//! *is* the package (named PKG, or with a `package.xml` whose `<name>` is PKG) or that *contains*
//! it (has a sub-folder PKG).

use std::path::{Path, PathBuf};

use primos_io::files::Inputs;

/// One place a URI may be, and the folder holding the package there when there is one (a
/// folder that works as a package path, for the editor to remember).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Candidate {
    pub path: PathBuf,
    pub root: Option<PathBuf>,
}

/// Where packages are looked for.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PackageSearch {
    /// Folders holding packages as sub-folders, searched first.
    pub package_paths: Vec<PathBuf>,
    /// The folders of `ROS_PACKAGE_PATH`, also holding packages as sub-folders.
    pub ros_package_path: Vec<PathBuf>,
    /// The prefixes of `AMENT_PREFIX_PATH`: package PKG is `<prefix>/share/PKG`.
    pub ament_prefix_path: Vec<PathBuf>,
    /// Where the walk up starts (the URDF's folder); `None`: no walk.
    pub walk_from: Option<PathBuf>,
}

impl PackageSearch {
    /// The given package paths, the environment's, and the walk up from `urdf_dir`.
    pub fn from_env(package_paths: &[PathBuf], urdf_dir: &Path) -> Self {
        Self::from_vars(
            package_paths,
            urdf_dir,
            std::env::var_os("ROS_PACKAGE_PATH").as_deref(),
            std::env::var_os("AMENT_PREFIX_PATH").as_deref(),
        )
    }

    /// [`Self::from_env`] with the values of `ROS_PACKAGE_PATH` and `AMENT_PREFIX_PATH` given
    /// (lists in the platform's `PATH` form).
    pub fn from_vars(
        package_paths: &[PathBuf],
        urdf_dir: &Path,
        ros_package_path: Option<&std::ffi::OsStr>,
        ament_prefix_path: Option<&std::ffi::OsStr>,
    ) -> Self {
        let split = |v: Option<&std::ffi::OsStr>| -> Vec<PathBuf> {
            v.map(|v| {
                std::env::split_paths(v)
                    .filter(|p| !p.as_os_str().is_empty())
                    .collect()
            })
            .unwrap_or_default()
        };
        Self {
            package_paths: package_paths.to_vec(),
            ros_package_path: split(ros_package_path),
            ament_prefix_path: split(ament_prefix_path),
            walk_from: Some(urdf_dir.to_path_buf()),
        }
    }

    /// Every place `package://pkg/path` may be, in the order tried (no duplicates).
    pub fn candidates(&self, pkg: &str, path: &str) -> Vec<Candidate> {
        let mut out: Vec<Candidate> = Vec::new();
        let mut push = |path: PathBuf, root: Option<PathBuf>| {
            if !out.iter().any(|c| c.path == path) {
                out.push(Candidate { path, root });
            }
        };
        for root in self.package_paths.iter().chain(&self.ros_package_path) {
            push(root.join(pkg).join(path), Some(root.clone()));
        }
        for prefix in &self.ament_prefix_path {
            let share = prefix.join("share");
            push(share.join(pkg).join(path), Some(share));
        }
        if let Some(start) = &self.walk_from {
            for dir in absolute(start).ancestors() {
                let named = dir.file_name().is_some_and(|n| n == pkg);
                if named || package_xml_name(dir).as_deref() == Some(pkg) {
                    let root = named.then(|| dir.parent().map(Path::to_path_buf)).flatten();
                    push(dir.join(path), root);
                }
                push(dir.join(pkg).join(path), Some(dir.to_path_buf()));
            }
        }
        out
    }
}

/// `p` made absolute from the working folder (as it is when that fails); `""` is the working
/// folder.
fn absolute(p: &Path) -> PathBuf {
    let p = if p.as_os_str().is_empty() {
        Path::new(".")
    } else {
        p
    };
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

/// The `<name>` in `dir/package.xml`, when there is one.
fn package_xml_name(dir: &Path) -> Option<String> {
    // a look for a name, not an input of the run (nothing primos writes goes into a package)
    let text = primos_io::files::read_text(&dir.join("package.xml"), &Inputs::new()).ok()?;
    let start = text.find("<name>")? + "<name>".len();
    let end = start + text[start..].find("</name>")?;
    let name = text[start..end].trim();
    (!name.is_empty()).then(|| name.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paths(c: &[Candidate]) -> Vec<PathBuf> {
        c.iter().map(|c| c.path.clone()).collect()
    }

    #[test]
    fn given_paths_then_the_environment_in_order() {
        let search = PackageSearch {
            package_paths: vec!["/given".into()],
            ros_package_path: vec!["/ros1".into()],
            ament_prefix_path: vec!["/opt/ros/jazzy".into()],
            walk_from: None,
        };
        let c = search.candidates("arm", "meshes/a.stl");
        assert_eq!(
            paths(&c),
            [
                "/given/arm/meshes/a.stl",
                "/ros1/arm/meshes/a.stl",
                "/opt/ros/jazzy/share/arm/meshes/a.stl"
            ]
            .map(PathBuf::from)
        );
        assert_eq!(c[2].root, Some(PathBuf::from("/opt/ros/jazzy/share")));
    }

    #[test]
    fn the_walk_up_finds_the_package_by_name_by_package_xml_or_containing() {
        let tmp = tempfile::tempdir().unwrap();
        let t = tmp.path();
        // is the package by its name: t/arm/urdf/x.urdf
        std::fs::create_dir_all(t.join("arm/urdf")).unwrap();
        let by_name = PackageSearch {
            walk_from: Some(t.join("arm/urdf")),
            ..Default::default()
        }
        .candidates("arm", "meshes/a.stl");
        assert_eq!(by_name[0].path, t.join("arm/urdf/arm/meshes/a.stl"));
        assert_eq!(by_name[1].path, t.join("arm/meshes/a.stl"));
        assert_eq!(by_name[1].root, Some(t.to_path_buf()));
        // is the package by its package.xml (the folder named otherwise: a git checkout)
        std::fs::create_dir_all(t.join("arm_ros-main/urdf")).unwrap();
        std::fs::write(
            t.join("arm_ros-main/package.xml"),
            "<?xml version=\"1.0\"?>\n<package format=\"3\">\n  <name> arm2 </name>\n</package>\n",
        )
        .unwrap();
        let by_xml = PackageSearch {
            walk_from: Some(t.join("arm_ros-main/urdf")),
            ..Default::default()
        }
        .candidates("arm2", "m.dae");
        let hit = by_xml
            .iter()
            .position(|c| c.path == t.join("arm_ros-main/m.dae"))
            .unwrap();
        assert_eq!(by_xml[hit].root, None, "not usable as a package path");
        assert!(hit <= 2, "{by_xml:?}");
        // contains it: every folder above is asked, nearest first
        let containing = PackageSearch {
            walk_from: Some(t.join("x/y")),
            ..Default::default()
        }
        .candidates("arm", "m.stl");
        assert_eq!(
            paths(&containing[..3]),
            [
                t.join("x/y/arm/m.stl"),
                t.join("x/arm/m.stl"),
                t.join("arm/m.stl")
            ]
        );
        assert_eq!(containing[2].root, Some(t.to_path_buf()));
        assert_eq!(containing.last().unwrap().path, Path::new("/arm/m.stl"));
    }
}
