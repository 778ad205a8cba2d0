//! Which trajectory DoF drives which joint (SPEC §10): exact name, then case-insensitive name,
//! then the name without a `.pos` suffix (LeRobot's `shoulder_pan.pos` drives `shoulder_pan`),
//! then — when no name matched at all — the order of the robot's movable joints. Always
//! overridable by the user.

use super::model::Robot;

/// For each DoF, the joint it drives (`None`: unmapped, the joint stays at 0).
pub fn map_dofs(dofs: &[String], robot: &Robot) -> Vec<Option<usize>> {
    let active = robot.active_joints();
    let mut used = vec![false; robot.joints.len()];
    let mut map: Vec<Option<usize>> = vec![None; dofs.len()];
    for (d, name) in dofs.iter().enumerate() {
        if let Some(&j) = active.iter().find(|&&j| robot.joints[j].name == *name) {
            map[d] = Some(j);
            used[j] = true;
        }
    }
    let plain = |name: &str| -> String {
        let lower = name.to_ascii_lowercase();
        match lower.strip_suffix(".pos") {
            Some(s) if !s.is_empty() => s.to_string(),
            _ => lower,
        }
    };
    for strip in [false, true] {
        for (d, name) in dofs.iter().enumerate() {
            let name = if strip { plain(name) } else { name.clone() };
            if map[d].is_none()
                && let Some(&j) = active
                    .iter()
                    .find(|&&j| !used[j] && robot.joints[j].name.eq_ignore_ascii_case(&name))
            {
                map[d] = Some(j);
                used[j] = true;
            }
        }
    }
    if map.iter().all(Option::is_none) {
        for (d, &j) in active.iter().enumerate().take(dofs.len()) {
            map[d] = Some(j);
        }
    }
    map
}

/// Joint values for one trajectory frame through a mapping, clamped to the joint limits (for
/// display), mimics applied.
pub fn pose_from_frame(robot: &Robot, map: &[Option<usize>], frame: &[f64]) -> Vec<f64> {
    let mut q = vec![0.0; robot.joints.len()];
    for (d, j) in map.iter().enumerate() {
        if let (Some(j), Some(&v)) = (j, frame.get(d)) {
            q[*j] = match robot.joints[*j].limits {
                Some((lo, hi)) => v.clamp(lo, hi),
                None => v,
            };
        }
    }
    robot.apply_mimics(&mut q);
    q
}

/// The robot's name and the joint each DoF drives, as a trajectories file records them.
pub fn robot_info(robot: &Robot, map: &[Option<usize>]) -> primos_io::checks::RobotInfo {
    primos_io::checks::RobotInfo {
        name: robot.name.clone(),
        joints: map
            .iter()
            .map(|j| j.and_then(|j| robot.joints.get(j)).map(|j| j.name.clone()))
            .collect(),
    }
}
