//! What a trajectories file (SPEC §9) says about a robot when the trajectories were made for one
//! (`primos sample --urdf`, the editor's export): the joint each DoF drives, the task-space
//! via-points and how close the mean came, how many draws `--within-limits` needed, and per
//! trajectory where it leaves the joints' limits. Every member is optional: files without a robot
//! have none of them.

use serde::Serialize;

use super::error::{Problem, Result};
use super::schema::Node;
use primos_math::limits::{Excursion, LimitReport};

/// The robot the trajectories were checked against.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotInfo {
    pub name: String,
    /// Per DoF, the joint it drives (`None`: unmapped).
    pub joints: Vec<Option<String>>,
}

/// A task-space via-point and where the conditioned mean put its link.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskViaReport {
    pub phase: f64,
    pub link: String,
    pub target: [f64; 3],
    pub variance: f64,
    /// The link's position on the conditioned mean at the phase, world.
    pub position: [f64; 3],
    /// ‖position − target‖, metres.
    pub distance: f64,
    /// Whether the distance is within the conditioning's tolerance.
    pub reached: bool,
}

/// How `--within-limits` drew.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SamplingReport {
    pub requested: usize,
    pub accepted: usize,
    pub attempts: usize,
}

impl SamplingReport {
    pub fn acceptance_rate(&self) -> f64 {
        if self.attempts == 0 {
            0.0
        } else {
            self.accepted as f64 / self.attempts as f64
        }
    }
}

#[derive(Serialize)]
pub(super) struct RobotDoc<'a> {
    name: &'a str,
    joints: &'a [Option<String>],
}

impl<'a> From<&'a RobotInfo> for RobotDoc<'a> {
    fn from(r: &'a RobotInfo) -> Self {
        Self {
            name: &r.name,
            joints: &r.joints,
        }
    }
}

#[derive(Serialize)]
pub(super) struct SamplingDoc {
    requested: usize,
    accepted: usize,
    attempts: usize,
    acceptance_rate: f64,
}

impl From<&SamplingReport> for SamplingDoc {
    fn from(s: &SamplingReport) -> Self {
        Self {
            requested: s.requested,
            accepted: s.accepted,
            attempts: s.attempts,
            acceptance_rate: s.acceptance_rate(),
        }
    }
}

#[derive(Serialize)]
struct ExcursionDoc<'a> {
    dof: &'a str,
    t: f64,
    excess: f64,
    limit: f64,
}

#[derive(Serialize)]
pub(super) struct LimitsDoc<'a> {
    position: Vec<ExcursionDoc<'a>>,
    velocity: Vec<ExcursionDoc<'a>>,
}

impl<'a> LimitsDoc<'a> {
    /// The report with DoF names for indices (an index beyond `dofs` is written as "?").
    pub(super) fn new(report: &LimitReport, dofs: &'a [String]) -> Self {
        let docs = |v: &[Excursion]| {
            v.iter()
                .map(|e| ExcursionDoc {
                    dof: dofs.get(e.dof).map_or("?", String::as_str),
                    t: e.t,
                    excess: e.excess,
                    limit: e.limit,
                })
                .collect()
        };
        Self {
            position: docs(&report.position),
            velocity: docs(&report.velocity),
        }
    }
}

pub(super) fn parse_robot(node: Node<'_>, dofs: &[String]) -> Result<RobotInfo> {
    let name = node.field("name")?.string("name")?.to_string();
    let joints_node = node.field("joints")?;
    let items = joints_node.array_of_len("joints", dofs.len())?;
    let joints = items
        .iter()
        .map(|j| match j.json.value {
            super::json::Value::Null => Ok(None),
            _ => j.string("joints").map(|s| Some(s.to_string())),
        })
        .collect::<Result<_>>()?;
    Ok(RobotInfo { name, joints })
}

fn point(node: Node<'_>, field: &'static str) -> Result<[f64; 3]> {
    let v = node.field(field)?.numbers_of_len(field, 3)?;
    Ok([v[0], v[1], v[2]])
}

pub(super) fn parse_task_vias(node: Node<'_>) -> Result<Vec<TaskViaReport>> {
    node.array("via_ee")?
        .into_iter()
        .map(|v| {
            Ok(TaskViaReport {
                phase: v.field("phase")?.number("phase")?,
                link: v.field("link")?.string("link")?.to_string(),
                target: point(v, "target")?,
                variance: v.field("variance")?.number("variance")?,
                position: point(v, "position")?,
                distance: v.field("distance")?.number("distance")?,
                reached: v.field("reached")?.boolean("reached")?,
            })
        })
        .collect()
}

pub(super) fn parse_sampling(node: Node<'_>) -> Result<SamplingReport> {
    Ok(SamplingReport {
        requested: node.field("requested")?.count("requested")?,
        accepted: node.field("accepted")?.count("accepted")?,
        attempts: node.field("attempts")?.count("attempts")?,
    })
}

pub(super) fn parse_limits(node: Node<'_>, dofs: &[String]) -> Result<LimitReport> {
    let excursions = |field: &'static str| -> Result<Vec<Excursion>> {
        node.field(field)?
            .array(field)?
            .into_iter()
            .map(|e| {
                let dof_node = e.field("dof")?;
                let name = dof_node.string("dof")?;
                let dof = dofs.iter().position(|d| d == name).ok_or_else(|| {
                    dof_node.error(Problem::UnknownDof {
                        name: name.to_string(),
                        available: dofs.join(", "),
                    })
                })?;
                Ok(Excursion {
                    dof,
                    t: e.field("t")?.number("t")?,
                    excess: e.field("excess")?.number("excess")?,
                    limit: e.field("limit")?.number("limit")?,
                })
            })
            .collect()
    };
    Ok(LimitReport {
        position: excursions("position")?,
        velocity: excursions("velocity")?,
    })
}
