//! Mesh files of a robot description (STL, COLLADA, OBJ through `mesh-loader`) and where to find
//! them: ROS `package://` URIs, `file://` URIs and paths relative to the URDF (SPEC §10), or a set
//! of files in memory (the browser picks files, it has no filesystem).

use std::cell::RefCell;
use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};

use primos_io::files::Inputs;

use super::collada::{Asset, read_asset};
use super::error::Warning;
use super::packages::{Candidate, PackageSearch};

/// A triangle mesh ready for drawing: positions, unit normals, optional per-vertex colours.
#[derive(Debug, Clone, PartialEq)]
pub struct TriMesh {
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    /// Per-vertex RGBA from the file's own materials, when it has any.
    pub colors: Option<Vec<[f32; 4]>>,
    /// 32-bit indices: big meshes keep every vertex addressable.
    pub indices: Vec<u32>,
}

impl TriMesh {
    /// Axis-aligned bounds (min, max); `None` for an empty mesh.
    pub fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        let first = *self.positions.first()?;
        let mut lo = first;
        let mut hi = first;
        for p in &self.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        Some((lo, hi))
    }
}

/// Where mesh files come from.
pub trait MeshSource {
    /// The bytes of the file a URDF `filename` refers to, and the name to show (and to take the
    /// extension from); a [`Warning`] that says where it looked when it is not found.
    fn read(&self, uri: &str) -> Result<(String, Vec<u8>), Warning>;

    /// A file a mesh names itself (an OBJ's `mtllib`), at `path` beside it; `NotFound` where
    /// there is none. A loader's own reads come here, so that they are checked and counted as
    /// inputs like every other read.
    fn read_beside(&self, path: &Path) -> std::io::Result<Vec<u8>> {
        let _ = path;
        Err(std::io::ErrorKind::NotFound.into())
    }
}

/// No mesh files at all (robots made of primitive shapes).
pub struct NoMeshes;

impl MeshSource for NoMeshes {
    fn read(&self, uri: &str) -> Result<(String, Vec<u8>), Warning> {
        Err(Warning(format!(
            "mesh '{uri}' was not loaded: no mesh files are available"
        )))
    }
}

/// Mesh files on disk, resolved the ROS way ([`PackageSearch`] for `package://`).
#[derive(Debug, Clone, Default)]
pub struct FileMeshes {
    /// Folder of the URDF file (relative paths and `file://` without a leading slash).
    pub base_dir: PathBuf,
    /// Where `package://` URIs are looked for.
    pub packages: PackageSearch,
    /// The package-holding folders that resolved a URI (for the editor to remember).
    pub found_roots: RefCell<BTreeSet<PathBuf>>,
    /// The mesh files read, for the caller's [`Inputs`] (outputs must not replace them).
    pub inputs: Inputs,
}

impl FileMeshes {
    /// Meshes of the URDF in `base_dir`: the package paths given, then the environment's
    /// (`ROS_PACKAGE_PATH`, `AMENT_PREFIX_PATH`), then the folders above `base_dir`.
    pub fn new(base_dir: &Path, package_paths: &[PathBuf]) -> Self {
        Self {
            base_dir: base_dir.to_path_buf(),
            packages: PackageSearch::from_env(package_paths, base_dir),
            found_roots: RefCell::default(),
            inputs: Inputs::new(),
        }
    }

    /// Every place a URI may live, in the order they are tried.
    pub fn candidates(&self, uri: &str) -> Vec<PathBuf> {
        self.located(uri).into_iter().map(|c| c.path).collect()
    }

    fn located(&self, uri: &str) -> Vec<Candidate> {
        let at = |p: &Path| Candidate {
            path: if p.is_absolute() {
                p.to_path_buf()
            } else {
                self.base_dir.join(p)
            },
            root: None,
        };
        if let Some(rest) = uri.strip_prefix("package://") {
            let (pkg, path) = rest.split_once('/').unwrap_or((rest, ""));
            self.packages.candidates(pkg, path)
        } else if let Some(rest) = uri.strip_prefix("file://") {
            vec![at(Path::new(rest))]
        } else {
            vec![at(Path::new(uri))]
        }
    }
}

/// Why a `package://PKG/PATH` URI names no file inside a package (an empty or `..` package,
/// a path that climbs out or is absolute); `None` for a sound one or another kind of URI.
fn unsound_package_uri(uri: &str) -> Option<&'static str> {
    let rest = uri.strip_prefix("package://")?;
    let (pkg, path) = rest.split_once('/').unwrap_or((rest, ""));
    if pkg.is_empty() || pkg == "." || pkg == ".." {
        return Some("it names no package");
    }
    let climbs = Path::new(path).components().any(|c| {
        !matches!(
            c,
            std::path::Component::Normal(_) | std::path::Component::CurDir
        )
    });
    climbs.then_some("its path leaves the package")
}

impl MeshSource for FileMeshes {
    fn read(&self, uri: &str) -> Result<(String, Vec<u8>), Warning> {
        if let Some(why) = unsound_package_uri(uri) {
            return Err(Warning(format!("mesh '{uri}' was not loaded: {why}")));
        }
        let candidates = self.located(uri);
        for c in &candidates {
            if c.path.is_file() {
                if let Some(root) = &c.root {
                    self.found_roots.borrow_mut().insert(root.clone());
                }
                return primos_io::files::read_file(&c.path, &self.inputs)
                    .map(|b| (c.path.display().to_string(), b))
                    .map_err(|e| Warning(format!("mesh '{uri}': {e}")));
            }
        }
        let looked = if candidates.is_empty() {
            "no package path was given (use --package-path)".to_string()
        } else {
            format!(
                "looked in {}",
                candidates
                    .iter()
                    .map(|c| c.path.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        Err(Warning(format!("mesh '{uri}' was not found: {looked}")))
    }

    fn read_beside(&self, path: &Path) -> std::io::Result<Vec<u8>> {
        if !path.try_exists()? {
            return Err(std::io::ErrorKind::NotFound.into());
        }
        primos_io::files::read_file(path, &self.inputs)
            .map_err(|e| std::io::Error::other(e.to_string()))
    }
}

/// Files held in memory, found by file name (what a user picked together with the URDF).
#[derive(Debug, Clone, Default)]
pub struct MemoryMeshes {
    pub files: HashMap<String, Vec<u8>>,
}

impl MeshSource for MemoryMeshes {
    fn read(&self, uri: &str) -> Result<(String, Vec<u8>), Warning> {
        let name = uri.rsplit(['/', '\\']).next().unwrap_or(uri);
        self.files
            .get(name)
            .map(|b| (name.to_string(), b.clone()))
            .ok_or_else(|| {
                Warning(format!(
                    "mesh '{uri}' was not among the files given (looked for '{name}')"
                ))
            })
    }

    fn read_beside(&self, path: &Path) -> std::io::Result<Vec<u8>> {
        path.file_name()
            .and_then(|n| self.files.get(&*n.to_string_lossy()))
            .cloned()
            .ok_or_else(|| std::io::ErrorKind::NotFound.into())
    }
}

/// Reads and scales one mesh, with what it names beside it (an OBJ's materials): the mesh and
/// the warnings about what it named that could not be read (a missing file is not one); a mesh
/// that cannot be read is a warning naming the file.
pub fn load_mesh(
    source: &dyn MeshSource,
    uri: &str,
    scale: [f64; 3],
) -> Result<(TriMesh, Vec<Warning>), Warning> {
    let (name, bytes) = source.read(uri)?;
    let mut said = Vec::new();
    let mesh = parse_mesh_with(&name, &bytes, scale, &mut |path| {
        source.read_beside(path).inspect_err(|e| {
            if e.kind() != std::io::ErrorKind::NotFound {
                said.push(Warning(format!(
                    "mesh '{name}': the file it names, {}, was not read: {e}",
                    primos_io::error::printable(&path.display().to_string())
                )));
            }
        })
    })?;
    Ok((mesh, said))
}

/// Runs `f`; a panic inside it is caught and not printed (the caller says it in words, with no
/// Rust trace before them). A panic elsewhere is printed by the hook there was before.
fn caught<T>(f: impl FnOnce() -> T) -> Option<T> {
    thread_local! {
        static QUIET: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    }
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let before = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(std::cell::Cell::get) {
                before(info);
            }
        }));
    });
    let was = QUIET.with(|q| q.replace(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    QUIET.with(|q| q.set(was));
    result.ok()
}

/// Why a binary STL (an `.stl` that does not start with `solid`) cannot be drawn whole: its header
/// counts more triangles (50 bytes each, after 84) than its bytes hold — a cut file, which a
/// loader would draw in part without a word.
fn binary_stl_short(name: &str, bytes: &[u8]) -> Option<String> {
    let stl = name.to_ascii_lowercase().ends_with(".stl");
    if !stl || bytes.starts_with(b"solid") || bytes.len() < 84 {
        return None;
    }
    let count = u64::from(u32::from_le_bytes(bytes[80..84].try_into().ok()?));
    let held = (bytes.len() as u64 - 84) / 50;
    (count > held).then(|| {
        format!(
            "its header counts {count} triangles but its {} bytes hold {held} (a cut file?)",
            bytes.len()
        )
    })
}

/// Parses STL, COLLADA or OBJ bytes (the type from the name's extension or the contents).
/// COLLADA files are brought to metres and Z up as their `<asset>` says ([`super::collada`]),
/// before the URDF's `scale`.
pub fn parse_mesh(name: &str, bytes: &[u8], scale: [f64; 3]) -> Result<TriMesh, Warning> {
    parse_mesh_with(name, bytes, scale, &mut |_| {
        Err(std::io::ErrorKind::NotFound.into())
    })
}

/// [`parse_mesh`], with `beside` reading the files the mesh names itself.
fn parse_mesh_with(
    name: &str,
    bytes: &[u8],
    scale: [f64; 3],
    beside: &mut dyn FnMut(&Path) -> std::io::Result<Vec<u8>>,
) -> Result<TriMesh, Warning> {
    let looks_collada = name.to_ascii_lowercase().ends_with(".dae")
        || memchr::memmem::find(&bytes[..bytes.len().min(1024)], b"<COLLADA").is_some();
    let (asset, neutral) = match looks_collada.then(|| read_asset(bytes)).flatten() {
        Some((asset, neutral)) => (asset, Some(neutral)),
        None => (Asset::default(), None),
    };
    let bytes = neutral.as_deref().unwrap_or(bytes);
    // COLLADA's parser recurses per element: refuse a document nested past the limit (this
    // mesh only, with a warning) before it can overflow the stack
    if looks_collada
        && let Some(line) = super::xml_depth::too_deep(bytes, super::xml_depth::MAX_XML_DEPTH)
    {
        return Err(Warning(format!(
            "mesh '{name}' could not be read: line {line}: its XML nests deeper than {} elements",
            super::xml_depth::MAX_XML_DEPTH
        )));
    }
    if let Some(why) = binary_stl_short(name, bytes) {
        return Err(Warning(format!("mesh '{name}' could not be read: {why}")));
    }
    if looks_collada && let Some((line, count)) = super::collada::count_past_the_file(bytes) {
        return Err(Warning(format!(
            "mesh '{name}' could not be read: line {line}: it counts {count} elements, more than \
             its {} bytes hold (a damaged file?)",
            bytes.len()
        )));
    }
    let loader = mesh_loader::Loader::default();
    let scene = caught(|| loader.load_from_slice_with_reader(bytes, name, beside))
        .ok_or_else(|| {
            Warning(format!(
                "mesh '{name}' could not be read: the file is corrupt"
            ))
        })?
        .map_err(|e| {
            // mesh-loader's own words for an unknown type name a `{path:?}` it never fills in
            let why = match e.to_string() {
                w if w.contains("unrecognized file type") => {
                    "it is not STL, COLLADA (.dae) or OBJ".to_string()
                }
                w => w,
            };
            Warning(format!("mesh '{name}' could not be read: {why}"))
        })?;
    let s = [scale[0] as f32, scale[1] as f32, scale[2] as f32];
    let mut out = TriMesh {
        positions: Vec::new(),
        normals: Vec::new(),
        colors: None,
        indices: Vec::new(),
    };
    let any_color = scene.materials.iter().any(|m| m.color.diffuse.is_some());
    let mut colors = Vec::new();
    for (mi, mesh) in scene.meshes.iter().enumerate() {
        let base = out.positions.len() as u32;
        let nv = mesh.vertices.len();
        let color = scene
            .materials
            .get(mi)
            .and_then(|m| m.color.diffuse)
            .unwrap_or([0.75, 0.75, 0.78, 1.0]);
        for v in &mesh.vertices {
            let v = asset.point(*v);
            out.positions.push([v[0] * s[0], v[1] * s[1], v[2] * s[2]]);
        }
        if any_color {
            colors.extend(std::iter::repeat_n(color, nv));
        }
        let valid = |f: &[u32; 3]| f.iter().all(|&i| (i as usize) < nv);
        out.indices.extend(
            mesh.faces
                .iter()
                .filter(|f| valid(f))
                .flat_map(|f| f.map(|i| i + base)),
        );
        if mesh.normals.len() == nv {
            // normals transform with the inverse scale
            for n in &mesh.normals {
                let n = asset.turn(*n);
                out.normals
                    .push(normalize([n[0] / s[0], n[1] / s[1], n[2] / s[2]]));
            }
        } else {
            let start = out.normals.len();
            out.normals.resize(start + nv, [0.0; 3]);
            let faces: Vec<[u32; 3]> = mesh.faces.iter().filter(|f| valid(f)).copied().collect();
            accumulate_normals(
                &out.positions[base as usize..],
                &faces,
                &mut out.normals[start..],
            );
        }
    }
    if out.indices.is_empty() {
        return Err(Warning(format!("mesh '{name}' has no triangles")));
    }
    if any_color {
        out.colors = Some(colors);
    }
    Ok(out)
}

fn normalize(v: [f32; 3]) -> [f32; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if l > 0.0 && l.is_finite() {
        [v[0] / l, v[1] / l, v[2] / l]
    } else {
        [0.0, 0.0, 1.0]
    }
}

/// Area-weighted vertex normals from the faces.
fn accumulate_normals(positions: &[[f32; 3]], faces: &[[u32; 3]], normals: &mut [[f32; 3]]) {
    for f in faces {
        let [a, b, c] = f.map(|i| positions[i as usize]);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        for &i in f {
            let t = &mut normals[i as usize];
            for k in 0..3 {
                t[k] += n[k];
            }
        }
    }
    for n in normals.iter_mut() {
        *n = normalize(*n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_binary_stl_cut_short_is_said_not_drawn_in_part() {
        let mut stl = vec![0u8; 80];
        stl.extend(3u32.to_le_bytes());
        stl.extend(vec![0u8; 2 * 50]);
        let e = parse_mesh("part.stl", &stl, [1.0; 3]).unwrap_err();
        assert!(
            e.0.contains("counts 3 triangles but its 184 bytes hold 2"),
            "{}",
            e.0
        );
        assert_eq!(binary_stl_short("part.stl", b"solid part\nendsolid"), None);
    }

    const ASCII_STL: &str = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";

    #[test]
    fn reads_stl_and_scales() {
        let m = parse_mesh("t.stl", ASCII_STL.as_bytes(), [2.0, 3.0, 1.0]).unwrap();
        assert_eq!(m.indices.len(), 3);
        let (lo, hi) = m.bounds().unwrap();
        assert_eq!(lo, [0.0, 0.0, 0.0]);
        assert_eq!(hi, [2.0, 3.0, 0.0]);
        assert!((m.normals[0][2] - 1.0).abs() < 1e-6);
    }

    #[test]
    fn reads_obj() {
        let obj = "v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\n";
        let m = parse_mesh("t.obj", obj.as_bytes(), [1.0; 3]).unwrap();
        assert_eq!(m.indices.len(), 3);
        // normal of the xz triangle (0,0,0),(1,0,0),(0,0,1) is −y
        assert!((m.normals[0][1] + 1.0).abs() < 1e-6, "{:?}", m.normals[0]);
    }

    #[test]
    fn a_file_of_another_type_is_named_in_words() {
        let e = parse_mesh("notes", b"not a mesh at all\n", [1.0; 3]).unwrap_err();
        assert_eq!(
            e.0,
            "mesh 'notes' could not be read: it is not STL, COLLADA (.dae) or OBJ"
        );
    }

    #[test]
    fn corrupt_and_missing_files_are_warnings() {
        let e = parse_mesh("x.stl", b"solid broken\nfacet normal", [1.0; 3]).unwrap_err();
        assert!(e.0.contains("x.stl"), "{e}");
        let src = FileMeshes {
            base_dir: PathBuf::from("/nonexistent"),
            packages: PackageSearch {
                package_paths: vec![PathBuf::from("/a"), PathBuf::from("/b")],
                ..Default::default()
            },
            ..Default::default()
        };
        let e = load_mesh(&src, "package://pkg/meshes/m.stl", [1.0; 3]).unwrap_err();
        assert!(
            e.0.contains("/a/pkg/meshes/m.stl") && e.0.contains("/b/pkg/meshes/m.stl"),
            "{e}"
        );
        let mem = MemoryMeshes::default();
        assert!(
            load_mesh(&mem, "package://p/m.dae", [1.0; 3])
                .unwrap_err()
                .0
                .contains("'m.dae'")
        );
    }

    #[test]
    fn package_uris_stay_inside_their_package() {
        let src = FileMeshes::default();
        for (uri, why) in [
            ("package:///etc/passwd", "names no package"),
            ("package://../x.stl", "names no package"),
            ("package://pkg/../../x.stl", "leaves the package"),
            ("package://pkg//abs/x.stl", "leaves the package"),
        ] {
            let e = src.read(uri).unwrap_err().0;
            assert!(e.contains(why), "{uri}: {e}");
        }
        assert_eq!(unsound_package_uri("package://pkg/./meshes/a.stl"), None);
        assert_eq!(
            unsound_package_uri("../meshes/a.stl"),
            None,
            "not a package URI"
        );
    }

    #[test]
    fn resolves_package_file_and_relative_uris() {
        let src = FileMeshes {
            base_dir: PathBuf::from("/robots/urdf"),
            packages: PackageSearch {
                package_paths: vec![PathBuf::from("/ws")],
                ..Default::default()
            },
            ..Default::default()
        };
        assert_eq!(
            src.candidates("package://pkg/a/b.stl"),
            vec![PathBuf::from("/ws/pkg/a/b.stl")]
        );
        assert_eq!(
            src.candidates("file:///abs/m.dae"),
            vec![PathBuf::from("/abs/m.dae")]
        );
        assert_eq!(
            src.candidates("../meshes/m.obj"),
            vec![PathBuf::from("/robots/urdf/../meshes/m.obj")]
        );
    }
}
