//! Acclaim motion files (AMC, SPEC §12): one demonstration per file on an ASF skeleton — the
//! DoFs `root0`…`root5` and `BONEk`, angles in radians (`:DEGREES` converted), the root's
//! translation in metres, t = (frame − 1)/fps (120 frames per second, CMU's rate, unless
//! `--fps`). Which ASF: `--skeleton`, else the one beside the AMC (see [`skeleton_for`]).

use std::collections::HashMap;

use nalgebra::DMatrix;

use super::asf::{Channel, Skeleton, bad, lines, number, parse_asf};
use super::demos_json::stem;
use super::error::{IoError, Location, Problem, Result};
use super::file_demos::FileDemos;
use primos_math::Demonstration;

/// CMU's capture rate: frames per second of an AMC when `--fps` is not given.
pub const CMU_FPS: f64 = 120.0;

/// The most frames an AMC may have (10 minutes at 1 kHz).
const MAX_FRAMES: usize = 600_000;

/// `true` for an AMC file name.
pub fn is_amc_file(file: &str) -> bool {
    file.to_ascii_lowercase().ends_with(".amc")
}

/// `true` for an ASF file name (a skeleton, never a demonstration).
pub fn is_asf_file(file: &str) -> bool {
    file.to_ascii_lowercase().ends_with(".asf")
}

/// A skeleton's file name and text, as `--skeleton` or the folder gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct SkeletonText {
    pub file: String,
    pub text: String,
}

/// The ASF for `amc` among files by name, those in the AMC's folder first: the only one, else
/// the one whose stem begins the AMC's (CMU's `01.asf` for `01_02.amc`), the longest such;
/// `None` when none fits.
pub fn skeleton_for<'a>(amc: &str, asfs: &[&'a str]) -> Option<&'a str> {
    let folder = |f: &str| {
        f.rsplit_once(['/', '\\'])
            .map_or("", |(d, _)| d)
            .to_string()
    };
    let here: Vec<&'a str> = asfs
        .iter()
        .copied()
        .filter(|a| folder(a) == folder(amc))
        .collect();
    let asfs = if here.is_empty() { asfs } else { &here };
    if let [one] = asfs {
        return Some(one);
    }
    let amc_stem = stem(amc);
    asfs.iter()
        .copied()
        .filter(|a| amc_stem.starts_with(&stem(a)))
        .max_by_key(|a| stem(a).len())
}

/// Parses AMC text on `skeleton` (the ASF's text) at `fps` frames per second.
pub fn parse_amc(file: &str, text: &str, skeleton: &SkeletonText, fps: f64) -> Result<FileDemos> {
    let sk = parse_asf(&skeleton.file, &skeleton.text)?;
    let (dofs, t, values) = read_frames(file, text, &sk, fps)?;
    let q = DMatrix::from_row_slice(t.len(), dofs.len(), &values);
    let demo = Demonstration::new(stem(file), t, q)
        .map_err(|e| IoError::content(file, Location::default(), Problem::Invalid(e)))?;
    Ok(FileDemos {
        file: file.to_string(),
        dofs,
        demos: vec![demo],
    })
}

/// Where each AMC line's values go: the first column of the line's DoFs, and how many.
struct Layout {
    columns: HashMap<String, (usize, usize)>,
    dofs: Vec<String>,
    /// The bones the first frame lists: every frame lists them.
    listed: Vec<String>,
}

/// The DoF columns in the order the bones appear in the first frame (the order of the CMU
/// channels), bones without DoFs left out.
fn layout(file: &str, text: &str, sk: &Skeleton) -> Result<Layout> {
    let mut dofs: Vec<String> = (0..sk.root.order.len())
        .map(|k| format!("root{k}"))
        .collect();
    let mut columns = HashMap::from([("root".to_string(), (0, sk.root.order.len()))]);
    let mut frames = 0;
    let mut listed: Vec<String> = Vec::new();
    for (line, words) in lines(text) {
        if words[0].starts_with(':') {
            continue;
        }
        if words.len() == 1 && words[0].parse::<u64>().is_ok() {
            frames += 1;
            if frames > 1 {
                break;
            }
            continue;
        }
        let name = words[0];
        if frames == 1 && !listed.iter().any(|l| l == name) {
            listed.push(name.to_string());
        }
        if name == "root" || columns.contains_key(name) {
            continue;
        }
        let Some(b) = sk.bone(name) else {
            return Err(bad(file, line, unknown_bone(name, &skeleton_name(sk))));
        };
        let n = sk.bones[b].dofs.len();
        columns.insert(name.to_string(), (dofs.len(), n));
        dofs.extend((0..n).map(|k| format!("{name}{k}")));
    }
    // bones with DoFs that no frame moves stay at 0
    for &b in &sk.order {
        let bone = &sk.bones[b];
        if !columns.contains_key(&bone.name) {
            columns.insert(bone.name.clone(), (dofs.len(), bone.dofs.len()));
            dofs.extend((0..bone.dofs.len()).map(|k| format!("{}{k}", bone.name)));
        }
    }
    Ok(Layout {
        columns,
        dofs,
        listed,
    })
}

/// Refuses frame `n` (on `line`) when it lacks a bone the first frame listed.
fn check_complete(file: &str, line: usize, n: u64, given: &[&str], layout: &Layout) -> Result<()> {
    match layout.listed.iter().find(|b| !given.contains(&b.as_str())) {
        Some(missing) => Err(bad(
            file,
            line,
            format!(
                "frame {n} has no line for '{missing}', which the first frame gives: every frame \
                 lists the same bones"
            ),
        )),
        None => Ok(()),
    }
}

fn skeleton_name(sk: &Skeleton) -> String {
    if sk.name.is_empty() {
        "the skeleton".to_string()
    } else {
        format!("the skeleton '{}'", sk.name)
    }
}

fn unknown_bone(name: &str, skeleton: &str) -> String {
    format!("bone '{name}' is not in {skeleton} (is this the right ASF? --skeleton names it)")
}

type Frames = (Vec<String>, Vec<f64>, Vec<f64>);

fn read_frames(file: &str, text: &str, sk: &Skeleton, fps: f64) -> Result<Frames> {
    let layout = layout(file, text, sk)?;
    let width = layout.dofs.len();
    let metres = sk.metres_per_unit();
    let mut degrees = sk.degrees;
    let mut t = Vec::new();
    let mut values: Vec<f64> = Vec::new();
    let mut frame: Option<u64> = None;
    // the bones the frame has given so far, and the line the frame started on
    let mut given: Vec<&str> = Vec::new();
    let mut frame_line = 0;
    for (line, words) in lines(text) {
        if let Some(kw) = words[0].strip_prefix(':') {
            match kw.to_ascii_uppercase().as_str() {
                "DEGREES" => degrees = true,
                "RADIANS" => degrees = false,
                _ => {}
            }
            continue;
        }
        if words.len() == 1
            && let Ok(n) = words[0].parse::<u64>()
        {
            if frame.is_some_and(|f| n <= f) {
                return Err(bad(
                    file,
                    line,
                    format!(
                        "frame {n} after frame {}: frames must increase",
                        frame.unwrap_or(0)
                    ),
                ));
            }
            if t.len() >= MAX_FRAMES {
                return Err(bad(file, line, format!("more than {MAX_FRAMES} frames")));
            }
            if let Some(previous) = frame {
                check_complete(file, frame_line, previous, &given, &layout)?;
            }
            given.clear();
            frame_line = line;
            frame = Some(n);
            t.push((n as f64 - 1.0) / fps);
            values.resize(values.len() + width, 0.0);
            continue;
        }
        if frame.is_none() {
            return Err(bad(
                file,
                line,
                format!("'{}' before the first frame number", words[0]),
            ));
        }
        let name = words[0];
        let Some(&(first, n)) = layout.columns.get(name) else {
            return Err(bad(file, line, unknown_bone(name, &skeleton_name(sk))));
        };
        if given.contains(&name) {
            return Err(bad(
                file,
                line,
                format!(
                    "'{name}' is given twice in frame {}: which values are meant?",
                    frame.unwrap_or(0)
                ),
            ));
        }
        given.push(name);
        if words.len() - 1 != n {
            return Err(bad(
                file,
                line,
                format!(
                    "'{name}' has {n} DoFs in the skeleton but this line gives {} values",
                    words.len() - 1
                ),
            ));
        }
        let row = values.len() - width;
        for (k, w) in words[1..].iter().enumerate() {
            let v = number(file, line, w, name)?;
            let is_translation =
                name == "root" && matches!(sk.root.order.get(k), Some(Channel::Translation(_)));
            values[row + first + k] = if is_translation {
                v * metres
            } else if degrees {
                v.to_radians()
            } else {
                v
            };
        }
    }
    if t.is_empty() {
        return Err(IoError::content(
            file,
            Location::default(),
            Problem::Motion(
                "no frames (an AMC lists frame numbers, each followed by its bones)".into(),
            ),
        ));
    }
    if let Some(last) = frame {
        check_complete(file, frame_line, last, &given, &layout)?;
    }
    Ok((layout.dofs, t, values))
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASF: &str = "\
:units
  length 0.5
  angle deg
:root
  order TX TY TZ RX RY RZ
  axis XYZ
  position 0 0 0
  orientation 0 0 0
:bonedata
  begin
    name a
    direction 0 1 0
    length 2
    axis 0 0 0 XYZ
    dof rx rz
  end
:hierarchy
  begin
    root a
  end
";

    fn skeleton() -> SkeletonText {
        SkeletonText {
            file: "s.asf".into(),
            text: ASF.into(),
        }
    }

    #[test]
    fn frames_are_read_back_in_radians_and_metres() {
        let amc = ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 1 2 3 90 0 -90\na 45 30\n2\nroot 0 0 0 0 0 0\na 0 180\n";
        let f = parse_amc("walk.amc", amc, &skeleton(), CMU_FPS).unwrap();
        assert_eq!(
            f.dofs,
            [
                "root0", "root1", "root2", "root3", "root4", "root5", "a0", "a1"
            ]
        );
        let d = &f.demos[0];
        assert_eq!(d.name(), "walk");
        assert_eq!(d.t(), &[0.0, 1.0 / 120.0]);
        let q = d.q();
        // lengths: inches × 0.5 → metres = v · 0.0254 / 0.5
        assert!((q[(0, 1)] - 2.0 * 0.0254 / 0.5).abs() < 1e-15);
        assert!((q[(0, 3)] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((q[(0, 6)] - 45f64.to_radians()).abs() < 1e-15);
        assert!((q[(1, 7)] - std::f64::consts::PI).abs() < 1e-15);
    }

    #[test]
    fn damaged_motions_are_refused_naming_the_line() {
        let cases = [
            (
                "1\nroot 0 0 0 0 0 0\nb 1\n2\nroot 0 0 0 0 0 0\n",
                "line 3",
                "not in the skeleton",
            ),
            ("1\nroot 0 0 0 0 0 0\na 1\n", "line 3", "gives 1 values"),
            (
                "1\nroot 0 0 0 0 0 x\n2\nroot 0 0 0 0 0 0\n",
                "line 2",
                "not a finite number",
            ),
            (
                "2\nroot 0 0 0 0 0 0\n1\nroot 0 0 0 0 0 0\n",
                "line 3",
                "must increase",
            ),
            // a hole would read as 0, a repeat would let one value win silently
            (
                "1\nroot 0 0 0 0 0 0\na 1 2\n2\nroot 0 0 0 0 0 0\n3\nroot 0 0 0 0 0 0\na 1 2\n",
                "line 4",
                "frame 2 has no line for 'a'",
            ),
            (
                "1\nroot 0 0 0 0 0 0\na 1 2\n2\nroot 0 0 0 0 0 0\n",
                "line 4",
                "frame 2 has no line for 'a'",
            ),
            (
                "1\nroot 0 0 0 0 0 0\na 1 2\na 3 4\n",
                "line 4",
                "'a' is given twice in frame 1",
            ),
        ];
        for (text, line, words) in cases {
            let e = parse_amc("bad.amc", text, &skeleton(), CMU_FPS)
                .err()
                .unwrap()
                .to_string();
            assert!(
                e.contains("bad.amc: line") && e.contains(line) && e.contains(words),
                "{e}"
            );
        }
    }

    #[test]
    fn the_skeleton_beside_a_take_is_found_by_its_name() {
        assert_eq!(skeleton_for("x/01_02.amc", &["x/01.asf"]), Some("x/01.asf"));
        assert_eq!(
            skeleton_for("x/01_02.amc", &["x/02.asf", "x/01.asf"]),
            Some("x/01.asf")
        );
        assert_eq!(skeleton_for("x/01_02.amc", &["x/02.asf", "x/03.asf"]), None);
    }
}
