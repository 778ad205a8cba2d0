//! The data's units on the way to the robot (SPEC §11): a URDF's joints are radians (metres for
//! a prismatic joint), while LeRobot's SO-100/101 arms record degrees or normalised ranges
//! (−100…100 for the body, 0…100 for a gripper). `--units` says which, per DoF; each DoF then
//! drives its joint through an affine map, joint = a·value + b. Models, errors and exports stay
//! in the data's units: only what meets the robot (poses, task-space via-points, limits) is
//! converted.

use nalgebra::{DMatrix, DVector};

use super::model::Robot;
use primos_math::conditioning::ViaPoint;
use primos_math::limits::DofBounds;

/// The unit a DoF's values are in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Unit {
    /// Radians (metres on a prismatic joint): the joint's own unit.
    #[default]
    Rad,
    /// Degrees.
    Deg,
    /// LeRobot's normalised range: −100…100 onto the joint's lower…upper, or 0…100 for a
    /// gripper (a DoF whose name holds `gripper`).
    Range,
}

impl Unit {
    /// The unit named `word` (`rad`, `deg`, `range`).
    pub fn parse(word: &str) -> Option<Self> {
        match word.trim().to_ascii_lowercase().as_str() {
            "rad" | "radians" => Some(Self::Rad),
            "deg" | "degrees" => Some(Self::Deg),
            "range" => Some(Self::Range),
            _ => None,
        }
    }

    /// Its name as `--units` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Rad => "rad",
            Self::Deg => "deg",
            Self::Range => "range",
        }
    }
}

/// Why a `--units` list cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UnitsError {
    #[error("--units: '{word}' is not a unit (rad, deg or range)")]
    UnknownUnit { word: String },
    #[error("--units: '{name}' is not a DoF of the model (DoFs: {available})")]
    UnknownDof { name: String, available: String },
    #[error("--units: '{name}' is given twice")]
    Twice { name: String },
    #[error("--units: an entry '{entry}' is not DOF=UNIT")]
    BadEntry { entry: String },
    #[error(
        "--units: '{dof}' is in range units, but the joint it drives, '{joint}', has no limits \
         to map −100…100 onto"
    )]
    NoLimits { dof: String, joint: String },
}

/// Parses `--units`: one unit for every DoF (`range`), or `DOF=UNIT,…` (others radians).
pub fn parse_units(spec: &str, dofs: &[String]) -> Result<Vec<Unit>, UnitsError> {
    if let Some(unit) = Unit::parse(spec) {
        return Ok(vec![unit; dofs.len()]);
    }
    let mut units = vec![Unit::Rad; dofs.len()];
    let mut given = vec![false; dofs.len()];
    for entry in spec.split(',').filter(|e| !e.trim().is_empty()) {
        let Some((dof, word)) = entry.split_once('=') else {
            if !entry.contains('=') && !entry.trim().is_empty() && spec.split(',').count() == 1 {
                return Err(UnitsError::UnknownUnit {
                    word: entry.trim().to_string(),
                });
            }
            return Err(UnitsError::BadEntry {
                entry: entry.trim().to_string(),
            });
        };
        let unit = Unit::parse(word).ok_or_else(|| UnitsError::UnknownUnit {
            word: word.trim().to_string(),
        })?;
        let d =
            dofs.iter()
                .position(|n| n == dof.trim())
                .ok_or_else(|| UnitsError::UnknownDof {
                    name: dof.trim().to_string(),
                    available: primos_io::error::name_list(dofs.iter().map(String::as_str)),
                })?;
        if std::mem::replace(&mut given[d], true) {
            return Err(UnitsError::Twice {
                name: dof.trim().to_string(),
            });
        }
        units[d] = unit;
    }
    Ok(units)
}

/// The joint DoF `d` drives, if any.
fn driven<'a>(
    robot: &'a Robot,
    mapping: &[Option<usize>],
    d: usize,
) -> Option<&'a super::model::Joint> {
    mapping
        .get(d)
        .copied()
        .flatten()
        .and_then(|j| robot.joints.get(j))
}

/// Each DoF's affine map onto its joint: joint = scale·value + offset.
#[derive(Debug, Clone, PartialEq)]
pub struct Conversion {
    pub scale: Vec<f64>,
    pub offset: Vec<f64>,
}

impl Conversion {
    /// No conversion for `dofs` DoFs.
    pub fn identity(dofs: usize) -> Self {
        Self {
            scale: vec![1.0; dofs],
            offset: vec![0.0; dofs],
        }
    }

    /// The maps of `units` for DoFs `dofs` driving `mapping`'s joints of `robot` (an unmapped
    /// DoF is left as it is).
    pub fn new(
        units: &[Unit],
        dofs: &[String],
        robot: &Robot,
        mapping: &[Option<usize>],
    ) -> Result<Self, UnitsError> {
        let mut c = Self::identity(dofs.len());
        for (d, unit) in units.iter().enumerate().take(dofs.len()) {
            let Some(joint) = driven(robot, mapping, d) else {
                continue;
            };
            let (a, b) = match unit {
                Unit::Rad => (1.0, 0.0),
                Unit::Deg => (std::f64::consts::PI / 180.0, 0.0),
                Unit::Range => {
                    let Some((lo, hi)) = joint.limits else {
                        return Err(UnitsError::NoLimits {
                            dof: dofs[d].clone(),
                            joint: joint.name.clone(),
                        });
                    };
                    if dofs[d].to_ascii_lowercase().contains("gripper") {
                        ((hi - lo) / 100.0, lo)
                    } else {
                        ((hi - lo) / 200.0, (lo + hi) / 2.0)
                    }
                }
            };
            (c.scale[d], c.offset[d]) = (a, b);
        }
        Ok(c)
    }

    /// `true` when every DoF drives its joint as it is.
    pub fn is_identity(&self) -> bool {
        self.scale.iter().all(|&a| a == 1.0) && self.offset.iter().all(|&b| b == 0.0)
    }

    /// DoF `d`'s value on its joint.
    pub fn to_robot(&self, d: usize, value: f64) -> f64 {
        match (self.scale.get(d), self.offset.get(d)) {
            (Some(a), Some(b)) => a * value + b,
            _ => value,
        }
    }

    /// A frame of the data's values as the joints' values.
    pub fn frame_to_robot(&self, frame: &[f64]) -> Vec<f64> {
        frame
            .iter()
            .enumerate()
            .map(|(d, &v)| self.to_robot(d, v))
            .collect()
    }

    /// A T×d matrix of the data's values as the joints'.
    pub fn matrix_to_robot(&self, q: &DMatrix<f64>) -> DMatrix<f64> {
        DMatrix::from_fn(q.nrows(), q.ncols(), |r, d| self.to_robot(d, q[(r, d)]))
    }

    /// The joints' bounds in the data's units (a range flips with a negative scale; velocity
    /// divides by |scale|).
    pub fn bounds_to_data(&self, bounds: Vec<DofBounds>) -> Vec<DofBounds> {
        bounds
            .into_iter()
            .enumerate()
            .map(|(d, b)| {
                let (a, off) = (self.scale[d], self.offset[d]);
                DofBounds {
                    range: b.range.map(|(lo, hi)| {
                        let (x, y) = ((lo - off) / a, (hi - off) / a);
                        (x.min(y), x.max(y))
                    }),
                    velocity: b.velocity.map(|v| v / a.abs()),
                }
            })
            .collect()
    }

    /// A latent model's weights (offset and map, DoF-major with `n` basis functions per DoF)
    /// in the joints' units: a normalised basis sums to one, so a DoF's affine map applies to
    /// each of its weights.
    pub fn weights_to_robot(
        &self,
        offset: &DVector<f64>,
        map: &DMatrix<f64>,
        n: usize,
    ) -> (DVector<f64>, DMatrix<f64>) {
        let dof = |i: usize| i / n.max(1);
        let offset = DVector::from_fn(offset.len(), |i, _| {
            self.scale[dof(i)] * offset[i] + self.offset[dof(i)]
        });
        let map = DMatrix::from_fn(map.nrows(), map.ncols(), |i, c| {
            self.scale[dof(i)] * map[(i, c)]
        });
        (offset, map)
    }

    /// Joint via-points in the joints' units: one per value (each its own variance, a²·V).
    pub fn vias_to_robot(&self, vias: &[ViaPoint]) -> Vec<ViaPoint> {
        let mut out = Vec::new();
        for v in vias {
            for &(d, value) in &v.values {
                let a = self.scale.get(d).copied().unwrap_or(1.0);
                out.push(ViaPoint {
                    phase: v.phase,
                    values: vec![(d, self.to_robot(d, value))],
                    variance: a * a * v.variance,
                });
            }
        }
        out
    }
}

/// The units LeRobot's `robot_type` fixes (SPEC §11), for the arms whose convention is known —
/// the SO-100/SO-101 and Koch followers and leaders: their motors record LeRobot's normalised
/// range (−100…100 for the body, 0…100 for a gripper), or degrees where the recording used them,
/// which a DoF shows by passing ±100. `largest[d]` is the largest |value| of DoF d. `None` for
/// any other robot: its data are taken as they are (radians).
pub fn from_robot_type(robot_type: &str, largest: &[f64]) -> Option<Vec<Unit>> {
    let known = robot_type.to_ascii_lowercase().replace(['-', ' '], "_");
    let arm = ["so100", "so101", "so_100", "so_101", "koch"]
        .iter()
        .any(|prefix| known.starts_with(prefix));
    arm.then(|| {
        largest
            .iter()
            .map(|&m| if m > 100.0 { Unit::Deg } else { Unit::Range })
            .collect()
    })
}

/// Units, in words for stderr and the editor's message bar, with where they came from (`from`:
/// `robot_type so101_follower`) and the way back to radians.
pub fn units_note(from: &str, units: &[Unit], dofs: &[String]) -> String {
    let degrees: Vec<&str> = dofs
        .iter()
        .zip(units)
        .filter(|(_, u)| **u == Unit::Deg)
        .map(|(d, _)| d.as_str())
        .collect();
    let ranged = units.contains(&Unit::Range);
    let mut said = format!("units from {from}: ");
    if ranged {
        said.push_str("range (−100…100 onto the joint's limits, a gripper's 0…100)");
    }
    if !degrees.is_empty() {
        if ranged {
            said.push_str("; ");
        }
        said.push_str(&format!("degrees for {} (past ±100)", degrees.join(", ")));
    }
    if !from.starts_with("--units") {
        said.push_str("; --units rad to keep radians");
    }
    said
}

/// `units` where `robot` can take them: a DoF in range units whose joint has no limits to map
/// −100…100 onto is left in radians (for units no one asked for, such as a model's recorded
/// ones: `--units range` on such a joint is an error instead).
pub fn where_usable(units: &[Unit], robot: &Robot, mapping: &[Option<usize>]) -> Vec<Unit> {
    units
        .iter()
        .enumerate()
        .map(|(d, &u)| match driven(robot, mapping, d) {
            Some(joint) if u == Unit::Range && joint.limits.is_none() => Unit::Rad,
            _ => u,
        })
        .collect()
}

/// DoFs whose values cannot be radians on a revolute joint (beyond ±2π: degrees or a
/// normalised range, by their size), each in words with the way out.
pub fn not_radians(
    robot: &Robot,
    mapping: &[Option<usize>],
    dofs: &[String],
    q: &DMatrix<f64>,
    conversion: &Conversion,
) -> Vec<String> {
    let mut out = Vec::new();
    for (d, name) in dofs.iter().enumerate().take(q.ncols()) {
        let Some(joint) = driven(robot, mapping, d) else {
            continue;
        };
        if !matches!(
            joint.kind,
            super::model::JointKind::Revolute | super::model::JointKind::Continuous
        ) || conversion.scale[d] != 1.0
            || conversion.offset[d] != 0.0
        {
            continue;
        }
        let largest = q.column(d).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if largest > std::f64::consts::TAU {
            out.push(format!(
                "DoF '{name}' reaches {largest:.1}, which cannot be radians on '{}': give its unit \
                 (--units {name}=deg, or range for LeRobot's −100…100)",
                joint.name
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dof_given_twice_is_refused() {
        let dofs = ["a".to_string(), "b".to_string()];
        assert_eq!(
            parse_units("a=deg,b=rad,a=range", &dofs),
            Err(UnitsError::Twice { name: "a".into() })
        );
        assert!(parse_units("a=deg,b=range", &dofs).is_ok());
    }

    #[test]
    fn a_known_arm_s_robot_type_gives_range_and_degrees_past_100() {
        let units = from_robot_type("so101_follower", &[99.9, 100.0, 140.0]).unwrap();
        assert_eq!(units, vec![Unit::Range, Unit::Range, Unit::Deg]);
        for t in [
            "so100_leader",
            "SO101-follower",
            "koch_follower",
            "koch_leader",
        ] {
            assert!(from_robot_type(t, &[1.0]).is_some(), "{t}");
        }
        for t in ["aloha", "panda", "xarm", ""] {
            assert_eq!(from_robot_type(t, &[50.0]), None, "{t}");
        }
        let dofs = ["a".to_string(), "b".to_string(), "c".to_string()];
        let said = units_note("robot_type so101_follower", &units, &dofs);
        assert_eq!(
            said,
            "units from robot_type so101_follower: range (−100…100 onto the joint's limits, a \
             gripper's 0…100); degrees for c (past ±100); --units rad to keep radians"
        );
    }

    fn two_joint() -> Robot {
        let urdf = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
          <joint name="shoulder_pan" type="revolute"><parent link="a"/><child link="b"/>
            <axis xyz="0 0 1"/><limit lower="-2" upper="1" effort="1" velocity="3"/></joint>
          <joint name="gripper" type="revolute"><parent link="b"/><child link="c"/>
            <axis xyz="0 0 1"/><limit lower="0" upper="1.5" effort="1" velocity="2"/></joint>
          </robot>"#;
        Robot::from_urdf("r.urdf", urdf, &crate::mesh::NoMeshes)
            .unwrap()
            .0
    }

    #[test]
    fn ranges_and_degrees_map_onto_the_joints() {
        let robot = two_joint();
        let dofs = vec!["shoulder_pan.pos".to_string(), "gripper.pos".to_string()];
        let mapping = crate::mapping::map_dofs(&dofs, &robot);
        let units = parse_units("range", &dofs).unwrap();
        let c = Conversion::new(&units, &dofs, &robot, &mapping).unwrap();
        // −100…100 onto −2…1; the gripper's 0…100 onto 0…1.5
        assert_eq!(c.to_robot(0, -100.0), -2.0);
        assert_eq!(c.to_robot(0, 100.0), 1.0);
        assert_eq!(c.to_robot(0, 0.0), -0.5);
        assert_eq!(c.to_robot(1, 0.0), 0.0);
        assert_eq!(c.to_robot(1, 100.0), 1.5);
        let b = c.bounds_to_data(crate::limits::dof_bounds(&robot, &mapping));
        assert_eq!(b[0].range, Some((-100.0, 100.0)));
        assert_eq!(b[1].range, Some((0.0, 100.0)));
        assert_eq!(b[0].velocity, Some(3.0 / 0.015));
        let units = parse_units("gripper.pos=deg", &dofs).unwrap();
        assert_eq!(units, [Unit::Rad, Unit::Deg]);
        let c = Conversion::new(&units, &dofs, &robot, &mapping).unwrap();
        assert_eq!(c.to_robot(1, 90.0), std::f64::consts::FRAC_PI_2);
        assert_eq!(c.to_robot(0, 0.25), 0.25);
        for (bad, words) in [
            ("furlong", "'furlong' is not a unit"),
            ("elbow=deg", "'elbow' is not a DoF"),
            ("gripper.pos=mm", "'mm' is not a unit"),
            ("gripper.pos=deg,x", "'x' is not DOF=UNIT"),
        ] {
            let e = parse_units(bad, &dofs).unwrap_err().to_string();
            assert!(e.contains(words), "{bad}: {e}");
        }
    }

    #[test]
    fn weights_and_vias_follow_the_map() {
        let c = Conversion {
            scale: vec![2.0, 0.5],
            offset: vec![1.0, -1.0],
        };
        let (o, m) = c.weights_to_robot(
            &DVector::from_vec(vec![1.0, 2.0, 3.0, 4.0]),
            &DMatrix::from_row_slice(4, 1, &[1.0, 1.0, 2.0, 2.0]),
            2,
        );
        assert_eq!(o.as_slice(), [3.0, 5.0, 0.5, 1.0]);
        assert_eq!(m.as_slice(), [2.0, 2.0, 1.0, 1.0]);
        let v = ViaPoint {
            phase: 0.5,
            values: vec![(0, 3.0), (1, 4.0)],
            variance: 0.01,
        };
        let r = c.vias_to_robot(&[v]);
        assert_eq!(r.len(), 2);
        assert_eq!((r[0].values[0], r[0].variance), ((0, 7.0), 0.04));
        assert_eq!((r[1].values[0], r[1].variance), ((1, 1.0), 0.0025));
    }
}
