//! Parsers for the command line's small languages: `--via "z=0.5,DOF=VALUE,…[,var=V]"`,
//! `--via-ee "phase=0.7,x=…,y=…,z=…[,link=NAME][,var=V]"`, `--map "DOF=JOINT,…"` and
//! `--size WIDTHxHEIGHT`.

use nalgebra::Vector3;

use crate::math::conditioning::{DEFAULT_VIA_VARIANCE, ViaPoint};
use crate::robot::Robot;
use crate::robot::task::{DEFAULT_TASK_VARIANCE, TaskVia};

use super::CliError;

/// A finite number, or `None`.
fn finite(text: &str) -> Option<f64> {
    text.parse().ok().filter(|v: &f64| v.is_finite())
}

/// Parses one `--via` specification against the model's DoF names.
pub fn parse_via(spec: &str, dofs: &[String]) -> Result<ViaPoint, CliError> {
    let usage = |what: String| {
        CliError::Usage(format!(
            "--via \"{spec}\": {what} (expected \"z=PHASE,DOF=VALUE,…[,var=V]\")"
        ))
    };
    let mut phase = None;
    let mut variance = None;
    let mut values = Vec::new();
    for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let Some((key, value)) = part.split_once('=') else {
            return Err(usage(format!("'{part}' is not KEY=VALUE")));
        };
        let (key, value) = (key.trim(), value.trim());
        let number =
            finite(value).ok_or_else(|| usage(format!("'{value}' is not a finite number")))?;
        let once = |slot: &mut Option<f64>| match slot.replace(number) {
            Some(_) if dofs.iter().any(|d| d == key) => Err(usage(format!(
                "'{key}' is given twice: in --via '{key}' is the {} key, so the DoF named '{key}' \
                 cannot be conditioned on here",
                if key == "z" { "phase" } else { "variance" }
            ))),
            Some(_) => Err(usage(format!("'{key}' is given twice"))),
            None => Ok(()),
        };
        match key {
            "z" => once(&mut phase)?,
            "var" => once(&mut variance)?,
            name => {
                let Some(i) = dofs.iter().position(|d| d == name) else {
                    return Err(usage(format!(
                        "'{name}' is not a DoF of the model (DoFs: {})",
                        dofs.join(", ")
                    )));
                };
                if values.iter().any(|(j, _)| *j == i) {
                    return Err(usage(format!("'{name}' is given twice")));
                }
                values.push((i, number));
            }
        }
    }
    let Some(phase) = phase else {
        return Err(usage("the phase z is missing".into()));
    };
    if values.is_empty() {
        return Err(usage("no DoF value is given".into()));
    }
    Ok(ViaPoint::new(
        phase,
        values,
        variance.unwrap_or(DEFAULT_VIA_VARIANCE),
    )?)
}

/// A list of names, shortened after a dozen.
fn some_names<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let all: Vec<&str> = names.collect();
    if all.len() > 12 {
        format!("{}, … ({} in all)", all[..12].join(", "), all.len())
    } else {
        all.join(", ")
    }
}

/// Parses one `--via-ee` specification against the robot: the link's position at the phase.
pub fn parse_via_ee(spec: &str, robot: &Robot) -> Result<TaskVia, CliError> {
    let usage = |what: String| {
        CliError::Usage(format!(
            "--via-ee \"{spec}\": {what} (expected \"phase=PHASE,x=X,y=Y,z=Z[,link=NAME][,var=V]\", \
             metres in the robot's world frame)"
        ))
    };
    let (mut phase, mut variance, mut link) = (None, DEFAULT_TASK_VARIANCE, None);
    let mut xyz = [None; 3];
    let mut seen: Vec<&str> = Vec::new();
    for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let Some((key, value)) = part.split_once('=') else {
            return Err(usage(format!("'{part}' is not KEY=VALUE")));
        };
        let (key, value) = (key.trim(), value.trim());
        if seen.contains(&key) {
            return Err(usage(format!("'{key}' is given twice")));
        }
        seen.push(key);
        if key == "link" {
            let Some(i) = robot.link(value) else {
                return Err(usage(format!(
                    "the robot has no link '{value}' (links: {})",
                    some_names(robot.links.iter().map(|l| l.name.as_str()))
                )));
            };
            link = Some(i);
            continue;
        }
        let number =
            finite(value).ok_or_else(|| usage(format!("'{value}' is not a finite number")))?;
        match key {
            "phase" => phase = Some(number),
            "var" => variance = number,
            "x" => xyz[0] = Some(number),
            "y" => xyz[1] = Some(number),
            "z" => xyz[2] = Some(number),
            other => {
                return Err(usage(format!(
                    "'{other}' is not one of phase, x, y, z, link, var"
                )));
            }
        }
    }
    let Some(phase) = phase else {
        return Err(usage("the phase is missing".into()));
    };
    if !(0.0..=1.0).contains(&phase) {
        return Err(usage(format!("the phase {phase} is outside 0…1")));
    }
    if variance <= 0.0 {
        return Err(usage(format!("the variance {variance} must be above 0")));
    }
    let mut target = Vector3::zeros();
    for (i, (axis, v)) in ["x", "y", "z"].iter().zip(xyz).enumerate() {
        target[i] = v.ok_or_else(|| usage(format!("the coordinate {axis} is missing")))?;
    }
    Ok(TaskVia {
        phase,
        link: link.unwrap_or_else(|| robot.end_effector()),
        target,
        variance,
    })
}

/// Applies `--map "DOF=JOINT,…"` over a mapping: a movable joint of the robot, or `none` to leave
/// the DoF unmapped.
pub fn apply_map(
    spec: &str,
    dofs: &[String],
    robot: &Robot,
    mapping: &mut [Option<usize>],
) -> Result<(), CliError> {
    let usage = |what: String| {
        CliError::Usage(format!(
            "--map \"{spec}\": {what} (expected \"DOF=JOINT,…\", JOINT a movable joint or none)"
        ))
    };
    for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let Some((dof, joint)) = part.split_once('=') else {
            return Err(usage(format!("'{part}' is not DOF=JOINT")));
        };
        let (dof, joint) = (dof.trim(), joint.trim());
        let Some(d) = dofs.iter().position(|n| n == dof) else {
            return Err(usage(format!(
                "'{dof}' is not a DoF of the model (DoFs: {})",
                some_names(dofs.iter().map(String::as_str))
            )));
        };
        mapping[d] = if joint == "none" {
            None
        } else {
            let active = robot.active_joints();
            let Some(j) = robot.joint(joint).filter(|j| active.contains(j)) else {
                return Err(usage(format!(
                    "'{joint}' is not a movable joint of the robot (movable joints: {})",
                    some_names(active.iter().map(|&j| robot.joints[j].name.as_str()))
                )));
            };
            Some(j)
        };
    }
    Ok(())
}

/// One name of a comma-separated list (`--columns`, `--exclude`, `figures --dofs`), without the
/// spaces around it:
/// `--columns "a, b"` names `a` and `b`.
/// `--root-scale`: a factor, or the one that puts the feet on the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RootScale {
    Factor(f64),
    Auto,
}

/// `--root-scale`: `auto` or a finite number above 0.
pub fn parse_root_scale(s: &str) -> Result<RootScale, String> {
    if s.trim().eq_ignore_ascii_case("auto") {
        return Ok(RootScale::Auto);
    }
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(RootScale::Factor(v)),
        _ => Err(format!("'{s}' is neither auto nor a scale above 0")),
    }
}

/// A frame rate: a finite number above 0.
pub fn parse_fps(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!(
            "'{s}' is not a frame rate (a number of frames per second above 0)"
        )),
    }
}

pub fn parse_name(s: &str) -> Result<String, String> {
    match s.trim() {
        "" => Err("an empty name (two commas in a row, or one at an end?)".into()),
        name => Ok(name.to_string()),
    }
}

/// `--episodes LIST`: episode indices and inclusive ranges.
pub fn parse_episodes(s: &str) -> Result<crate::io::EpisodeSet, String> {
    crate::io::EpisodeSet::parse(s).map_err(|e| match e {
        crate::io::IoError::Content { problem, .. } => problem.to_string(),
        other => other.to_string(),
    })
}

/// A finite number (`sample --alpha`): NaN and ±inf would be written out as nulls.
pub fn parse_finite(s: &str) -> Result<f64, String> {
    finite(s.trim()).ok_or_else(|| format!("{s:?} is not a finite number"))
}

/// A count of at least one (`--count`, `--samples`, `--max-components`, …): zero is no request.
pub fn parse_count(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(0) => Err("at least 1".into()),
        Ok(n) => Ok(n),
        Err(_) => Err(format!("{s:?} is not a whole number of at least 1")),
    }
}

/// The most draws `--within-limits` may be asked to make: about ten seconds of work here.
pub const MAX_ATTEMPTS: usize = 1_000_000;

/// Parses `--max-attempts`: a count of 1 to [`MAX_ATTEMPTS`].
pub fn parse_attempts(s: &str) -> Result<usize, String> {
    match parse_count(s)? {
        n if n > MAX_ATTEMPTS => Err(format!(
            "{n} draws is more than {MAX_ATTEMPTS}, the most --max-attempts makes"
        )),
        n => Ok(n),
    }
}

/// Parses `--size WIDTHxHEIGHT` (pixels, each between 16 and 8192): of images and windows.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, got {s:?}"))?;
    let side = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| (16..=8192).contains(v))
            .ok_or_else(|| format!("{v:?} is not a whole number between 16 and 8192"))
    };
    Ok((side(w)?, side(h)?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::panda::builtin_panda;

    #[test]
    fn task_vias_parse_and_bad_ones_say_why() {
        let (robot, _) = builtin_panda().unwrap();
        let v = parse_via_ee("phase=0.7, x=0.5, y=0, z=0.4", &robot).unwrap();
        assert_eq!(v.phase, 0.7);
        assert_eq!(v.target, Vector3::new(0.5, 0.0, 0.4));
        assert_eq!(v.variance, DEFAULT_TASK_VARIANCE);
        assert_eq!(robot.links[v.link].name, "panda_hand_tcp");
        let v = parse_via_ee("phase=0,x=1,y=2,z=3,link=panda_link4,var=0.01", &robot).unwrap();
        assert_eq!(
            (robot.links[v.link].name.as_str(), v.variance),
            ("panda_link4", 0.01)
        );
        let err = |s: &str| parse_via_ee(s, &robot).unwrap_err().to_string();
        assert!(err("phase=0.5,x=1,y=2").contains("coordinate z is missing"));
        assert!(err("x=1,y=2,z=3").contains("phase is missing"));
        assert!(err("phase=1.5,x=1,y=2,z=3").contains("outside 0…1"));
        assert!(err("phase=0.5,x=1,y=2,z=3,link=gripper").contains("no link 'gripper'"));
        assert!(err("phase=0.5,x=1,y=2,z=3,link=gripper").contains("panda_link0"));
        assert!(err("phase=0.5,x=1,x=2,y=2,z=3").contains("twice"));
        assert!(err("phase=0.5,x=nan,y=2,z=3").contains("finite"));
        assert!(err("phase=0.5,x=1,y=2,z=3,w=1").contains("'w' is not one of"));
        assert!(err("phase=0.5,x=1,y=2,z=3,var=0").contains("above 0"));
    }

    #[test]
    fn maps_override_and_bad_ones_say_why() {
        let (robot, _) = builtin_panda().unwrap();
        let dofs: Vec<String> = ["a", "b"].map(String::from).to_vec();
        let mut map = vec![None, None];
        apply_map("a=panda_joint3, b=none", &dofs, &robot, &mut map).unwrap();
        assert_eq!(map, vec![robot.joint("panda_joint3"), None]);
        let mut err = |s: &str| {
            apply_map(s, &dofs, &robot, &mut map)
                .unwrap_err()
                .to_string()
        };
        assert!(err("c=panda_joint1").contains("'c' is not a DoF"));
        assert!(err("a=panda_joint8").contains("not a movable joint"));
        assert!(err("a").contains("not DOF=JOINT"));
    }

    #[test]
    fn sizes_parse_and_bad_ones_say_why() {
        assert_eq!(parse_size("1280x720"), Ok((1280, 720)));
        assert_eq!(parse_size("640X480"), Ok((640, 480)));
        assert!(parse_size("1280").unwrap_err().contains("WIDTHxHEIGHT"));
        assert!(parse_size("10x720").unwrap_err().contains("between"));
        assert!(parse_size("1280x-5").unwrap_err().contains("between"));
        assert!(parse_size("1e3x720").is_err());
    }

    #[test]
    fn parses_and_rejects() {
        let dofs = vec!["a".to_string(), "b".to_string()];
        let v = parse_via("z=0.5, b=1.5, var=0.01", &dofs).unwrap();
        assert_eq!(
            (v.phase, v.values.clone(), v.variance),
            (0.5, vec![(1, 1.5)], 0.01)
        );
        assert_eq!(
            parse_via("z=1,a=0", &dofs).unwrap().variance,
            DEFAULT_VIA_VARIANCE
        );
        assert!(
            parse_via("a=1", &dofs)
                .unwrap_err()
                .to_string()
                .contains("phase z is missing")
        );
        assert!(parse_via("z=0.5", &dofs).is_err());
        assert!(
            parse_via("z=0.5,c=1", &dofs)
                .unwrap_err()
                .to_string()
                .contains("not a DoF")
        );
        assert!(parse_via("z=2,a=1", &dofs).is_err());
        assert!(parse_via("z=0.5,a=x", &dofs).is_err());
        assert!(parse_via("z=0.5,a", &dofs).is_err());
        // a key given twice is an error, not the last one winning
        for spec in ["z=0.5,z=0.6,a=1", "z=0.5,a=1,var=1,var=2", "z=0.5,a=1,a=2"] {
            let e = parse_via(spec, &dofs).unwrap_err().to_string();
            assert!(e.contains("is given twice"), "{spec}: {e}");
        }
        let xyz = ["x".to_string(), "z".to_string()];
        let e = parse_via("z=0.5,z=0.1", &xyz).unwrap_err().to_string();
        assert!(
            e.contains("the DoF named 'z' cannot be conditioned on"),
            "{e}"
        );
    }

    #[test]
    fn names_counts_and_numbers_of_lists() {
        assert_eq!(parse_name(" b "), Ok("b".to_string()));
        assert!(parse_name("  ").unwrap_err().contains("empty name"));
        assert_eq!(parse_count("3"), Ok(3));
        assert_eq!(parse_count("0"), Err("at least 1".to_string()));
        assert!(parse_count("-1").is_err());
        assert_eq!(parse_finite(" -1.5"), Ok(-1.5));
        for bad in ["NaN", "inf", "-inf", "1e400", "x"] {
            assert!(
                parse_finite(bad)
                    .unwrap_err()
                    .contains("not a finite number")
            );
        }
    }
}
