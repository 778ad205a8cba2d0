//! The Acclaim skeleton file (ASF, the CMU motion-capture database's skeletons; SPEC §12) read
//! into a [`Skeleton`]: units, the root's channel order and orientation, every bone's direction,
//! length, `axis`, `dof` and `limits`, and the `:hierarchy`. `robot::asf` turns it into a robot;
//! `io::amc` reads motions on it. Every error names the file and line.

use std::collections::HashMap;

use super::error::{IoError, Location, Problem, Result};

/// A rotation or translation axis of the skeleton's frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    /// The axis' index (x 0, y 1, z 2).
    pub fn index(self) -> usize {
        self as usize
    }
    fn of_letter(c: char) -> Option<Self> {
        match c.to_ascii_lowercase() {
            'x' => Some(Self::X),
            'y' => Some(Self::Y),
            'z' => Some(Self::Z),
            _ => None,
        }
    }
}

/// A root channel of `order`: a translation or a rotation about an axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    Translation(Axis),
    Rotation(Axis),
}

/// The root: its channels (`root0`… in this order), the `axis` order and `orientation` (radians).
#[derive(Debug, Clone, PartialEq)]
pub struct Root {
    pub order: Vec<Channel>,
    pub axis_order: [Axis; 3],
    pub orientation: [f64; 3],
    /// `position`, in the file's length unit (the motion's root translation replaces it).
    pub position: [f64; 3],
}

/// One bone of `:bonedata`.
#[derive(Debug, Clone, PartialEq)]
pub struct Bone {
    pub name: String,
    /// The unit direction in the skeleton's frame at rest.
    pub direction: [f64; 3],
    /// In the file's length unit.
    pub length: f64,
    /// The `axis` angles (radians) and the order they apply in.
    pub axis: [f64; 3],
    pub axis_order: [Axis; 3],
    /// The rotation DoFs in the order of the `dof` line (`BONE0`, `BONE1`, …).
    pub dofs: Vec<Axis>,
    /// (lower, upper) in radians per DoF; infinite where the file says `inf`.
    pub limits: Vec<(f64, f64)>,
    /// The bone's parent (`None` for the root) from `:hierarchy`.
    pub parent: Option<usize>,
}

/// A whole ASF skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    pub name: String,
    /// `:units length` (file lengths are inches × this: metres = value · 0.0254 / length).
    pub length_unit: f64,
    /// `:units angle` is degrees (the default) rather than radians.
    pub degrees: bool,
    pub root: Root,
    /// In `:bonedata` order.
    pub bones: Vec<Bone>,
    /// The bones from the root outwards (parents before children, `:hierarchy` order).
    pub order: Vec<usize>,
}

impl Skeleton {
    /// Metres per file length unit.
    pub fn metres_per_unit(&self) -> f64 {
        0.0254 / self.length_unit
    }

    /// Index of a bone by name.
    pub fn bone(&self, name: &str) -> Option<usize> {
        self.bones.iter().position(|b| b.name == name)
    }

    /// Every DoF name: `root0`…, then `BONEk` for the bones in `order`.
    pub fn dof_names(&self) -> Vec<String> {
        let mut names: Vec<String> = (0..self.root.order.len())
            .map(|k| format!("root{k}"))
            .collect();
        for &b in &self.order {
            let bone = &self.bones[b];
            names.extend((0..bone.dofs.len()).map(|k| format!("{}{k}", bone.name)));
        }
        names
    }
}

/// The most bones a skeleton may have (a person has ~30; a generated file of millions is refused).
const MAX_BONES: usize = 10_000;

/// A parse error at a line.
pub(crate) fn bad(file: &str, line: usize, why: impl Into<String>) -> IoError {
    IoError::content(file, Location::line(line), Problem::Motion(why.into()))
}

/// One line's words with its number (1-based), comments (`#`) and blank lines left out.
pub(crate) fn lines(text: &str) -> impl Iterator<Item = (usize, Vec<&str>)> {
    text.lines().enumerate().filter_map(|(i, l)| {
        let l = l.split('#').next().unwrap_or("");
        let words: Vec<&str> = l.split_whitespace().collect();
        (!words.is_empty()).then_some((i + 1, words))
    })
}

/// A finite number, or an error naming the line.
pub(crate) fn number(file: &str, line: usize, word: &str, what: &str) -> Result<f64> {
    match word.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(bad(
            file,
            line,
            format!("{what}: '{word}' is not a finite number"),
        )),
    }
}

/// `n` finite numbers after the keyword.
fn numbers<const N: usize>(file: &str, line: usize, words: &[&str]) -> Result<[f64; N]> {
    if words.len() != N + 1 {
        return Err(bad(
            file,
            line,
            format!("'{}' takes {N} numbers, not {}", words[0], words.len() - 1),
        ));
    }
    let mut out = [0.0; N];
    for (o, w) in out.iter_mut().zip(&words[1..]) {
        *o = number(file, line, w, words[0])?;
    }
    Ok(out)
}

/// An axis order like `XYZ`: each letter once.
fn axis_order(file: &str, line: usize, word: &str) -> Result<[Axis; 3]> {
    let axes: Vec<Option<Axis>> = word.chars().map(Axis::of_letter).collect();
    match axes.as_slice() {
        [Some(a), Some(b), Some(c)] if a != b && b != c && a != c => Ok([*a, *b, *c]),
        _ => Err(bad(
            file,
            line,
            format!("'{word}' is not an axis order (three of X, Y, Z, each once)"),
        )),
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Section {
    None,
    Units,
    Documentation,
    Root,
    Bonedata,
    Hierarchy,
}

/// A bone being read, with the line of its `begin`.
struct Draft {
    bone: Bone,
    begin: usize,
    in_limits: bool,
}

/// Parses ASF text. `file` names the file in messages.
pub fn parse_asf(file: &str, text: &str) -> Result<Skeleton> {
    let mut sk = Skeleton {
        name: String::new(),
        length_unit: 1.0,
        degrees: true,
        root: Root {
            order: Vec::new(),
            axis_order: [Axis::X, Axis::Y, Axis::Z],
            orientation: [0.0; 3],
            position: [0.0; 3],
        },
        bones: Vec::new(),
        order: Vec::new(),
    };
    let mut section = Section::None;
    let mut draft: Option<Draft> = None;
    let mut hierarchy: Vec<(usize, Vec<String>)> = Vec::new();
    let mut root_orientation_deg = [0.0; 3];
    let mut seen_bonedata = false;
    let mut last = 0;
    for (line, words) in lines(text) {
        last = line;
        if let Some(kw) = words[0].strip_prefix(':') {
            if let Some(d) = &draft {
                return Err(bad(file, d.begin, "this bone's 'begin' has no 'end'"));
            }
            section = keyword(file, line, kw, &words, &mut sk)?;
            seen_bonedata |= section == Section::Bonedata;
            continue;
        }
        match section {
            Section::None => {
                return Err(bad(
                    file,
                    line,
                    format!("'{}' before any ':' keyword: not an ASF file", words[0]),
                ));
            }
            Section::Documentation => {}
            Section::Units => units_line(file, line, &words, &mut sk)?,
            Section::Root => root_line(file, line, &words, &mut sk, &mut root_orientation_deg)?,
            Section::Bonedata => bone_line(file, line, &words, &mut draft, &mut sk)?,
            Section::Hierarchy => match words[0] {
                "begin" | "end" if words.len() == 1 => {}
                parent => hierarchy.push((
                    line,
                    std::iter::once(parent)
                        .chain(words[1..].iter().copied())
                        .map(str::to_string)
                        .collect(),
                )),
            },
        }
    }
    if let Some(d) = &draft {
        return Err(bad(file, d.begin, "this bone's 'begin' has no 'end'"));
    }
    if !seen_bonedata {
        return Err(bad(file, last.max(1), "there is no ':bonedata' section"));
    }
    let to_rad = if sk.degrees { 1f64.to_radians() } else { 1.0 };
    sk.root.orientation = root_orientation_deg.map(|a| a * to_rad);
    link_hierarchy(file, &hierarchy, &mut sk)?;
    Ok(sk)
}

/// A `:keyword` line: the section it opens (`:name`, `:version` are read on the spot).
fn keyword(
    file: &str,
    line: usize,
    kw: &str,
    words: &[&str],
    sk: &mut Skeleton,
) -> Result<Section> {
    Ok(match kw {
        "version" => Section::None,
        "name" => {
            sk.name = words[1..].join(" ");
            Section::None
        }
        "units" => Section::Units,
        "documentation" => Section::Documentation,
        "root" => Section::Root,
        "bonedata" => Section::Bonedata,
        "hierarchy" => Section::Hierarchy,
        other => {
            return Err(bad(
                file,
                line,
                format!(
                    "unknown keyword ':{other}' (an ASF has :version, :name, :units, \
                     :documentation, :root, :bonedata, :hierarchy)"
                ),
            ));
        }
    })
}

fn units_line(file: &str, line: usize, words: &[&str], sk: &mut Skeleton) -> Result<()> {
    match (words[0], words.get(1)) {
        ("mass", Some(w)) => {
            number(file, line, w, "mass")?;
        }
        ("length", Some(w)) => {
            let v = number(file, line, w, "length")?;
            if v <= 0.0 {
                return Err(bad(file, line, "the length unit must be positive"));
            }
            sk.length_unit = v;
        }
        ("angle", Some(&w)) => {
            sk.degrees = match w.to_ascii_lowercase().as_str() {
                "deg" | "degree" | "degrees" => true,
                "rad" | "radian" | "radians" => false,
                _ => {
                    return Err(bad(
                        file,
                        line,
                        format!("angle unit '{w}' is neither deg nor rad"),
                    ));
                }
            }
        }
        (other, _) => {
            return Err(bad(
                file,
                line,
                format!("unknown unit line '{other}' (mass, length or angle VALUE)"),
            ));
        }
    }
    Ok(())
}

fn root_line(
    file: &str,
    line: usize,
    words: &[&str],
    sk: &mut Skeleton,
    orientation: &mut [f64; 3],
) -> Result<()> {
    match words[0] {
        "order" => {
            let mut order = Vec::new();
            for w in &words[1..] {
                let mut c = w.chars();
                let kind = c.next().map(|k| k.to_ascii_lowercase());
                let axis = c.next().and_then(Axis::of_letter);
                let channel = match (kind, axis, c.next()) {
                    (Some('t'), Some(a), None) => Channel::Translation(a),
                    (Some('r'), Some(a), None) => Channel::Rotation(a),
                    _ => {
                        return Err(bad(
                            file,
                            line,
                            format!("root channel '{w}' is not one of TX TY TZ RX RY RZ"),
                        ));
                    }
                };
                if order.contains(&channel) {
                    return Err(bad(
                        file,
                        line,
                        format!("root channel '{w}' is listed twice"),
                    ));
                }
                order.push(channel);
            }
            sk.root.order = order;
        }
        "axis" => {
            let Some(w) = words.get(1) else {
                return Err(bad(file, line, "'axis' needs an order such as XYZ"));
            };
            sk.root.axis_order = axis_order(file, line, w)?;
        }
        "position" => sk.root.position = numbers::<3>(file, line, words)?,
        "orientation" => *orientation = numbers::<3>(file, line, words)?,
        other => {
            return Err(bad(
                file,
                line,
                format!("unknown root field '{other}' (order, axis, position, orientation)"),
            ));
        }
    }
    Ok(())
}

fn bone_line(
    file: &str,
    line: usize,
    words: &[&str],
    draft: &mut Option<Draft>,
    sk: &mut Skeleton,
) -> Result<()> {
    let to_rad = if sk.degrees { 1f64.to_radians() } else { 1.0 };
    let Some(d) = draft else {
        if words == ["begin"] {
            if sk.bones.len() >= MAX_BONES {
                return Err(bad(file, line, format!("more than {MAX_BONES} bones")));
            }
            *draft = Some(Draft {
                bone: Bone {
                    name: String::new(),
                    direction: [0.0; 3],
                    length: 0.0,
                    axis: [0.0; 3],
                    axis_order: [Axis::X, Axis::Y, Axis::Z],
                    dofs: Vec::new(),
                    limits: Vec::new(),
                    parent: None,
                },
                begin: line,
                in_limits: false,
            });
            return Ok(());
        }
        return Err(bad(
            file,
            line,
            format!("'{}' outside a bone's begin … end", words[0]),
        ));
    };
    // limits go on over the lines after `limits`, one (lo hi) pair per DoF
    if d.in_limits && words[0].starts_with('(') {
        return limits_words(file, line, words, &mut d.bone, to_rad);
    }
    d.in_limits = false;
    match words[0] {
        "end" => {
            let Some(d) = draft.take() else {
                return Ok(());
            };
            finish_bone(file, d, sk)?;
        }
        "id" | "bodymass" | "cofmass" => {}
        "name" => {
            let Some(&n) = words.get(1) else {
                return Err(bad(file, line, "'name' needs the bone's name"));
            };
            d.bone.name = n.to_string();
        }
        "direction" => d.bone.direction = numbers::<3>(file, line, words)?,
        "length" => {
            let [l] = numbers::<1>(file, line, words)?;
            if l < 0.0 {
                return Err(bad(file, line, "a bone's length cannot be negative"));
            }
            d.bone.length = l;
        }
        "axis" => {
            if words.len() != 5 {
                return Err(bad(
                    file,
                    line,
                    "'axis' takes three angles and an order (axis 0 0 20 XYZ)",
                ));
            }
            let [a, b, c] = numbers::<3>(file, line, &words[..4])?;
            d.bone.axis = [a * to_rad, b * to_rad, c * to_rad];
            d.bone.axis_order = axis_order(file, line, words[4])?;
        }
        "dof" => d.bone.dofs = dof_line(file, line, &words[1..])?,
        "limits" => {
            d.in_limits = true;
            return limits_words(file, line, &words[1..], &mut d.bone, to_rad);
        }
        other => {
            return Err(bad(
                file,
                line,
                format!(
                    "unknown bone field '{other}' (id, name, direction, length, axis, dof, \
                     limits, bodymass, cofmass)"
                ),
            ));
        }
    }
    Ok(())
}

/// A bone's `dof` line: rotation axes, each once.
fn dof_line(file: &str, line: usize, words: &[&str]) -> Result<Vec<Axis>> {
    let mut dofs = Vec::new();
    for w in words {
        let axis = match w.to_ascii_lowercase().as_str() {
            "rx" => Axis::X,
            "ry" => Axis::Y,
            "rz" => Axis::Z,
            "tx" | "ty" | "tz" | "l" => {
                return Err(bad(
                    file,
                    line,
                    format!(
                        "dof '{w}': primos reads rotation DoFs of bones (rx, ry, rz); \
                         translations and length changes are not supported"
                    ),
                ));
            }
            _ => {
                return Err(bad(
                    file,
                    line,
                    format!("dof '{w}' is not an axis (rx, ry or rz)"),
                ));
            }
        };
        if dofs.contains(&axis) {
            return Err(bad(file, line, format!("dof '{w}' is listed twice")));
        }
        dofs.push(axis);
    }
    Ok(dofs)
}

/// `(lo hi)` pairs, each bound a number or `inf`/`-inf`.
fn limits_words(
    file: &str,
    line: usize,
    words: &[&str],
    bone: &mut Bone,
    to_rad: f64,
) -> Result<()> {
    let joined = words.join(" ");
    let mut rest = joined.as_str();
    while let Some(open) = rest.find('(') {
        let Some(close) = rest[open..].find(')') else {
            return Err(bad(file, line, "a limit '(' without its ')'"));
        };
        let inner: Vec<&str> = rest[open + 1..open + close].split_whitespace().collect();
        let bound = |w: &str| -> Result<f64> {
            match w.to_ascii_lowercase().as_str() {
                "inf" | "+inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                _ => number(file, line, w, "limits").map(|v| v * to_rad),
            }
        };
        let [lo, hi] = inner.as_slice() else {
            return Err(bad(file, line, "a limit is '(lower upper)'"));
        };
        let (lo, hi) = (bound(lo)?, bound(hi)?);
        if lo > hi {
            return Err(bad(
                file,
                line,
                "a limit's lower bound is above its upper one",
            ));
        }
        bone.limits.push((lo, hi));
        rest = &rest[open + close + 1..];
    }
    if !rest.trim().is_empty() {
        return Err(bad(
            file,
            line,
            format!("'{}' is not a limit '(lower upper)'", rest.trim()),
        ));
    }
    Ok(())
}

fn finish_bone(file: &str, d: Draft, sk: &mut Skeleton) -> Result<()> {
    let mut bone = d.bone;
    if bone.name.is_empty() {
        return Err(bad(file, d.begin, "this bone has no name"));
    }
    if bone.name == "root" || sk.bone(&bone.name).is_some() {
        return Err(bad(
            file,
            d.begin,
            format!("the bone name '{}' is used twice", bone.name),
        ));
    }
    if !bone.limits.is_empty() && bone.limits.len() != bone.dofs.len() {
        return Err(bad(
            file,
            d.begin,
            format!(
                "bone '{}' has {} DoFs but {} limits",
                bone.name,
                bone.dofs.len(),
                bone.limits.len()
            ),
        ));
    }
    if bone.limits.is_empty() {
        bone.limits = vec![(f64::NEG_INFINITY, f64::INFINITY); bone.dofs.len()];
    }
    let norm = bone.direction.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm > 0.0 {
        bone.direction = bone.direction.map(|v| v / norm);
    } else if bone.length > 0.0 {
        return Err(bad(
            file,
            d.begin,
            format!("bone '{}' has a zero direction", bone.name),
        ));
    }
    sk.bones.push(bone);
    Ok(())
}

/// Sets every bone's parent from the `:hierarchy` lines and orders the bones from the root out;
/// a bone never defined, a bone with two parents and a cycle are errors.
fn link_hierarchy(file: &str, lines: &[(usize, Vec<String>)], sk: &mut Skeleton) -> Result<()> {
    let index: HashMap<String, usize> = sk
        .bones
        .iter()
        .enumerate()
        .map(|(i, b)| (b.name.clone(), i))
        .collect();
    let find = |line: usize, name: &str| {
        index.get(name).copied().ok_or_else(|| {
            bad(
                file,
                line,
                format!("':hierarchy' names '{name}', a bone ':bonedata' does not define"),
            )
        })
    };
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); sk.bones.len()];
    let mut root_children = Vec::new();
    let mut has_parent = vec![false; sk.bones.len()];
    for (line, names) in lines {
        let parent = match names[0].as_str() {
            "root" => None,
            p => Some(find(*line, p)?),
        };
        for c in &names[1..] {
            let ci = find(*line, c)?;
            if has_parent[ci] {
                return Err(bad(file, *line, format!("bone '{c}' has two parents")));
            }
            has_parent[ci] = true;
            sk.bones[ci].parent = parent;
            match parent {
                None => root_children.push(ci),
                Some(p) => children[p].push(ci),
            }
        }
    }
    // breadth-first from the root; a bone not reached is on a cycle or hangs from nothing
    let mut order = Vec::with_capacity(sk.bones.len());
    let mut queue: std::collections::VecDeque<usize> = root_children.into();
    while let Some(b) = queue.pop_front() {
        order.push(b);
        queue.extend(children[b].iter().copied());
    }
    if let Some(missing) = (0..sk.bones.len()).find(|b| !order.contains(b)) {
        let line = lines.first().map_or(1, |l| l.0);
        let why = if has_parent[missing] {
            format!(
                "the bones in ':hierarchy' form a cycle ('{}' is on it)",
                sk.bones[missing].name
            )
        } else {
            format!("bone '{}' is not in ':hierarchy'", sk.bones[missing].name)
        };
        return Err(bad(file, line, why));
    }
    sk.order = order;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) const TWO_BONES: &str = "\
:version 1.10
:name test
:units
  mass 1.0
  length 1.0
  angle deg
:root
  order TX TY TZ RX RY RZ
  axis XYZ
  position 0 0 0
  orientation 0 0 0
:bonedata
  begin
    id 1
    name a
    direction 0 1 0
    length 2
    axis 0 0 90 XYZ
    dof rx rz
    limits (-10 20)
           (-inf inf)
  end
  begin
    id 2
    name b
    direction 1 0 0
    length 1
    axis 0 0 0 XYZ
  end
:hierarchy
  begin
    root a
    a b
  end
";

    #[test]
    fn a_small_skeleton_is_read_to_the_letter() {
        let sk = parse_asf("t.asf", TWO_BONES).unwrap();
        assert_eq!(sk.name, "test");
        assert_eq!(sk.bones.len(), 2);
        let a = &sk.bones[0];
        assert_eq!(a.dofs, vec![Axis::X, Axis::Z]);
        assert!((a.limits[0].0 + 10f64.to_radians()).abs() < 1e-15);
        assert_eq!(a.limits[1], (f64::NEG_INFINITY, f64::INFINITY));
        assert!((a.axis[2] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!(sk.bones[1].parent, Some(0));
        assert_eq!(sk.order, vec![0, 1]);
        assert_eq!(
            sk.dof_names(),
            [
                "root0", "root1", "root2", "root3", "root4", "root5", "a0", "a1"
            ]
        );
        assert!((sk.metres_per_unit() - 0.0254).abs() < 1e-15);
    }

    #[test]
    fn damaged_skeletons_are_refused_naming_the_line() {
        let cases = [
            (
                TWO_BONES.replace(":units", ":unitz"),
                "line 3",
                "unknown keyword",
            ),
            (
                TWO_BONES.replace("a b\n", "a c\n"),
                "line 33",
                "does not define",
            ),
            (
                TWO_BONES.replace("dof rx rz", "dof rx rw"),
                "line 19",
                "not an axis",
            ),
            (
                TWO_BONES.replace("length 2", "length two"),
                "line 17",
                "not a finite number",
            ),
            (TWO_BONES.replace("root a\n", "b a\n"), "line 32", "cycle"),
            (
                TWO_BONES.replace("    a b\n", ""),
                "line",
                "not in ':hierarchy'",
            ),
            (
                TWO_BONES.replace("(-inf inf)", ""),
                "line 13",
                "2 DoFs but 1 limits",
            ),
        ];
        for (text, line, words) in cases {
            let e = parse_asf("bad.asf", &text).unwrap_err().to_string();
            assert!(e.starts_with("bad.asf: line"), "{e}");
            assert!(e.contains(line) && e.contains(words), "{e}");
        }
    }
}
