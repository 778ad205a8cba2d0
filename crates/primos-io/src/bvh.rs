//! Biovision hierarchy files (BVH, SPEC §12): the HIERARCHY a skeleton (`robot::bvh` builds the
//! robot), the MOTION one demonstration with DoFs `JOINT.CHANNEL` in file order — angles in
//! radians, positions in metres, t = frame · Frame Time.
//!
//! **The length unit.** A BVH does not say its unit. primos measures the skeleton at rest (all
//! channels 0): taller than 10 units (the extent of its joints and end sites along Y), it is in
//! centimetres and scaled by 0.01; otherwise it is in metres. Offsets and position channels are
//! scaled alike.

use nalgebra::DMatrix;

use super::asf::{Axis, bad, number};
use super::demos_json::stem;
use super::error::{IoError, Location, Problem, Result};
use super::file_demos::FileDemos;
use primos_math::Demonstration;

/// A channel: a position along, or a rotation about, the joint's own axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BvhChannel {
    Position(Axis),
    Rotation(Axis),
}

impl BvhChannel {
    /// The channel's name as BVH writes it (`Xposition`, `Zrotation`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Position(Axis::X) => "Xposition",
            Self::Position(Axis::Y) => "Yposition",
            Self::Position(Axis::Z) => "Zposition",
            Self::Rotation(Axis::X) => "Xrotation",
            Self::Rotation(Axis::Y) => "Yrotation",
            Self::Rotation(Axis::Z) => "Zrotation",
        }
    }
}

/// One joint of the hierarchy (offsets in metres, already scaled).
#[derive(Debug, Clone, PartialEq)]
pub struct BvhJoint {
    pub name: String,
    pub parent: Option<usize>,
    pub offset: [f64; 3],
    pub channels: Vec<BvhChannel>,
    /// The offsets of its End Sites (usually none or one).
    pub end_sites: Vec<[f64; 3]>,
}

/// A whole BVH file: the hierarchy (parents before children) and the motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Bvh {
    pub joints: Vec<BvhJoint>,
    /// Metres per file unit (1 or 0.01, see the module's rule).
    pub scale: f64,
    pub frame_time: f64,
    /// Frames × channels in file order, as written (degrees, file units).
    pub frames: Vec<Vec<f64>>,
}

/// `true` for a BVH file name.
pub fn is_bvh_file(file: &str) -> bool {
    file.to_ascii_lowercase().ends_with(".bvh")
}

/// The most joints a hierarchy may have, and how deep it may nest.
const MAX_JOINTS: usize = 10_000;

impl Bvh {
    /// DoF names `JOINT.CHANNEL` in file order.
    pub fn dof_names(&self) -> Vec<String> {
        self.joints
            .iter()
            .flat_map(|j| {
                j.channels
                    .iter()
                    .map(move |c| format!("{}.{}", j.name, c.name()))
            })
            .collect()
    }

    /// The motion as one demonstration: radians and metres, t = frame · Frame Time.
    pub fn demonstration(&self, file: &str) -> Result<FileDemos> {
        let kinds: Vec<BvhChannel> = self
            .joints
            .iter()
            .flat_map(|j| j.channels.iter().copied())
            .collect();
        let mut values = Vec::with_capacity(self.frames.len() * kinds.len());
        for row in &self.frames {
            values.extend(row.iter().zip(&kinds).map(|(v, k)| match k {
                BvhChannel::Position(_) => v * self.scale,
                BvhChannel::Rotation(_) => v.to_radians(),
            }));
        }
        let t = (0..self.frames.len())
            .map(|f| f as f64 * self.frame_time)
            .collect();
        let q = DMatrix::from_row_slice(self.frames.len(), kinds.len(), &values);
        let demo = Demonstration::new(stem(file), t, q)
            .map_err(|e| IoError::content(file, Location::default(), Problem::Invalid(e)))?;
        Ok(FileDemos {
            file: file.to_string(),
            dofs: self.dof_names(),
            demos: vec![demo],
        })
    }
}

/// A word with its line.
type Word<'a> = (usize, &'a str);

struct Reader<'a> {
    file: &'a str,
    words: Vec<Word<'a>>,
    at: usize,
}

impl<'a> Reader<'a> {
    fn last_line(&self) -> usize {
        self.words.last().map_or(1, |w| w.0)
    }
    fn next(&mut self, what: &str) -> Result<Word<'a>> {
        let w = self.words.get(self.at).copied().ok_or_else(|| {
            bad(
                self.file,
                self.last_line(),
                format!("the file ends where {what} is expected"),
            )
        })?;
        self.at += 1;
        Ok(w)
    }
    fn expect(&mut self, word: &str) -> Result<usize> {
        let (line, w) = self.next(&format!("'{word}'"))?;
        if w != word {
            return Err(bad(
                self.file,
                line,
                format!("'{w}' where '{word}' is expected"),
            ));
        }
        Ok(line)
    }
    fn number(&mut self, what: &str) -> Result<f64> {
        let (line, w) = self.next(what)?;
        number(self.file, line, w, what)
    }
    fn offset(&mut self) -> Result<[f64; 3]> {
        self.expect("OFFSET")?;
        Ok([
            self.number("OFFSET")?,
            self.number("OFFSET")?,
            self.number("OFFSET")?,
        ])
    }
}

/// Parses BVH text.
pub fn parse_bvh(file: &str, text: &str) -> Result<Bvh> {
    let words: Vec<Word> = text
        .lines()
        .enumerate()
        .flat_map(|(i, l)| l.split_whitespace().map(move |w| (i + 1, w)))
        .collect();
    let mut r = Reader { file, words, at: 0 };
    r.expect("HIERARCHY")?;
    r.expect("ROOT")?;
    let mut joints = Vec::new();
    joint(&mut r, None, &mut joints)?;
    let (line, w) = r.next("'MOTION'")?;
    if w != "MOTION" {
        let why = if w == "ROOT" {
            "a second ROOT: primos reads one skeleton per BVH file".to_string()
        } else {
            format!("'{w}' where 'MOTION' is expected")
        };
        return Err(bad(file, line, why));
    }
    r.expect("Frames:")?;
    let (fl, fw) = r.next("the frame count")?;
    let count: usize = fw
        .parse()
        .map_err(|_| bad(file, fl, format!("'{fw}' is not a frame count")))?;
    r.expect("Frame")?;
    r.expect("Time:")?;
    let frame_time = r.number("Frame Time")?;
    if frame_time <= 0.0 {
        return Err(bad(file, fl, "the Frame Time must be positive"));
    }
    let frames = motion(&mut r, &joints, count)?;
    let scale = unit_scale(&joints);
    for j in &mut joints {
        j.offset = j.offset.map(|v| v * scale);
        for e in &mut j.end_sites {
            *e = e.map(|v| v * scale);
        }
    }
    Ok(Bvh {
        joints,
        scale,
        frame_time,
        frames,
    })
}

/// A ROOT or JOINT block (its keyword read): name, `{`, OFFSET, CHANNELS, children, `}`.
fn joint(r: &mut Reader, parent: Option<usize>, joints: &mut Vec<BvhJoint>) -> Result<()> {
    let (line, name) = r.next("a joint name")?;
    if name == "{" {
        return Err(bad(r.file, line, "a joint without a name"));
    }
    if joints.len() >= MAX_JOINTS {
        return Err(bad(r.file, line, format!("more than {MAX_JOINTS} joints")));
    }
    if joints.iter().any(|j: &BvhJoint| j.name == name) {
        return Err(bad(
            r.file,
            line,
            format!("the joint name '{name}' is used twice"),
        ));
    }
    r.expect("{")?;
    let offset = r.offset()?;
    let me = joints.len();
    joints.push(BvhJoint {
        name: name.to_string(),
        parent,
        offset,
        channels: Vec::new(),
        end_sites: Vec::new(),
    });
    loop {
        let (line, w) = r.next("'}'")?;
        match w {
            "CHANNELS" => {
                let (cl, cw) = r.next("the channel count")?;
                let n: usize = cw.parse().ok().filter(|&n| n <= 6).ok_or_else(|| {
                    bad(
                        r.file,
                        cl,
                        format!("'{cw}' is not a channel count (0 to 6)"),
                    )
                })?;
                for _ in 0..n {
                    let (l, c) = r.next("a channel name")?;
                    let channel = channel(c).ok_or_else(|| {
                        bad(
                            r.file,
                            l,
                            format!("'{c}' is not a channel (Xposition … Zrotation)"),
                        )
                    })?;
                    if joints[me].channels.contains(&channel) {
                        return Err(bad(r.file, l, format!("channel '{c}' is listed twice")));
                    }
                    joints[me].channels.push(channel);
                }
            }
            "JOINT" => joint(r, Some(me), joints)?,
            "End" => {
                r.expect("Site")?;
                r.expect("{")?;
                let o = r.offset()?;
                r.expect("}")?;
                joints[me].end_sites.push(o);
            }
            "}" => return Ok(()),
            other => {
                return Err(bad(
                    r.file,
                    line,
                    format!("'{other}' in joint '{name}' (CHANNELS, JOINT, End Site or '}}')"),
                ));
            }
        }
    }
}

fn channel(word: &str) -> Option<BvhChannel> {
    let lower = word.to_ascii_lowercase();
    let axis = match lower.chars().next()? {
        'x' => Axis::X,
        'y' => Axis::Y,
        'z' => Axis::Z,
        _ => return None,
    };
    match &lower[1..] {
        "position" => Some(BvhChannel::Position(axis)),
        "rotation" => Some(BvhChannel::Rotation(axis)),
        _ => None,
    }
}

/// The MOTION rows: each line exactly one value per channel, `count` lines.
fn motion(r: &mut Reader, joints: &[BvhJoint], count: usize) -> Result<Vec<Vec<f64>>> {
    let width: usize = joints.iter().map(|j| j.channels.len()).sum();
    let rest = &r.words[r.at..];
    let mut frames = Vec::with_capacity(count.min(1 << 16));
    let mut i = 0;
    while i < rest.len() {
        let line = rest[i].0;
        let end = rest[i..]
            .iter()
            .position(|w| w.0 != line)
            .map_or(rest.len(), |k| i + k);
        let row = &rest[i..end];
        if row.len() != width {
            return Err(bad(
                r.file,
                line,
                format!(
                    "a MOTION row of {} values, but the hierarchy has {width} channels",
                    row.len()
                ),
            ));
        }
        if frames.len() == count {
            return Err(bad(
                r.file,
                line,
                format!("more rows than 'Frames: {count}'"),
            ));
        }
        frames.push(
            row.iter()
                .map(|&(l, w)| number(r.file, l, w, "MOTION"))
                .collect::<Result<Vec<f64>>>()?,
        );
        i = end;
    }
    if frames.len() != count {
        return Err(bad(
            r.file,
            r.last_line(),
            format!("'Frames: {count}' but {} rows follow", frames.len()),
        ));
    }
    Ok(frames)
}

/// Metres per file unit: 0.01 when the skeleton at rest is taller than 10 units along Y.
fn unit_scale(joints: &[BvhJoint]) -> f64 {
    let mut at: Vec<[f64; 3]> = Vec::with_capacity(joints.len());
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for j in joints {
        let base = j.parent.map_or([0.0; 3], |p| at[p]);
        let here = [0, 1, 2].map(|k| base[k] + j.offset[k]);
        at.push(here);
        for y in std::iter::once(here[1]).chain(j.end_sites.iter().map(|e| here[1] + e[1])) {
            lo = lo.min(y);
            hi = hi.max(y);
        }
    }
    if hi - lo > 10.0 { 0.01 } else { 1.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub const ARM: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 0 100 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 50 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 20 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
10 20 30 90 0 0 0 0 45
0 0 0 0 0 0 0 0 0
";

    #[test]
    fn hierarchy_and_motion_are_read_in_metres_and_radians() {
        let b = parse_bvh("arm.bvh", ARM).unwrap();
        assert_eq!(b.scale, 0.01, "70 units tall: centimetres");
        assert_eq!(b.joints[1].offset, [0.0, 0.5, 0.0]);
        assert_eq!(b.joints[1].end_sites, vec![[0.0, 0.2, 0.0]]);
        let f = b.demonstration("arm.bvh").unwrap();
        assert_eq!(f.dofs[0], "Hips.Xposition");
        assert_eq!(f.dofs[3], "Hips.Zrotation");
        assert_eq!(f.dofs[8], "Spine.Yrotation");
        let d = &f.demos[0];
        assert_eq!(d.t(), &[0.0, 0.5]);
        assert!((d.q()[(0, 1)] - 0.2).abs() < 1e-15);
        assert!((d.q()[(0, 3)] - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((d.q()[(0, 8)] - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
    }

    #[test]
    fn a_small_skeleton_stays_in_metres() {
        let small = ARM
            .replace("OFFSET 0 100 0", "OFFSET 0 1 0")
            .replace("OFFSET 0 50 0", "OFFSET 0 0.5 0")
            .replace("OFFSET 0 20 0", "OFFSET 0 0.2 0");
        assert_eq!(parse_bvh("s.bvh", &small).unwrap().scale, 1.0);
    }

    #[test]
    fn damaged_files_are_refused_naming_the_line() {
        let cases = [
            (
                ARM.replace("0 0 0 0 0 0 0 0 0\n", "0 0 0 0 0 0 0 0\n"),
                "line 20",
                "8 values",
            ),
            (ARM.replace("Frames: 2", "Frames: 3"), "line", "but 2 rows"),
            (
                ARM.replace(
                    "Zrotation Xrotation Yrotation\n    End",
                    "Zrotation Xrotation Wrotation\n    End",
                ),
                "line 9",
                "not a channel",
            ),
            (
                ARM.replace("10 20", "10 abc"),
                "line 19",
                "not a finite number",
            ),
            (
                ARM.replace("OFFSET 0 50 0", "OFFSET 0 50"),
                "line 9",
                "not a finite number",
            ),
        ];
        for (text, line, words) in cases {
            let e = parse_bvh("bad.bvh", &text).unwrap_err().to_string();
            assert!(
                e.contains("bad.bvh: line") && e.contains(line) && e.contains(words),
                "{e}"
            );
        }
    }
}
