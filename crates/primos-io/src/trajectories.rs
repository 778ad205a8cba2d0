//! The trajectories file (`primos.trajectories`, version 1, SPEC §9): one time grid, several named
//! trajectories (the mean, a chosen α, samples, conditioned ones), each with its α when it has one.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::checks::{
    LimitsDoc, RobotDoc, RobotInfo, SamplingDoc, SamplingReport, TaskViaReport, parse_limits,
    parse_robot, parse_sampling, parse_task_vias,
};
use super::error::Result;
use super::schema::{Node, document, text};
use primos_math::limits::LimitReport;

pub const TRAJECTORIES_FORMAT: &str = "primos.trajectories";
pub const TRAJECTORIES_VERSION: u32 = 1;

/// A named trajectory on the shared grid: q is T×d.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedTrajectory {
    pub name: String,
    pub alpha: Option<DVector<f64>>,
    pub q: DMatrix<f64>,
    /// Where it leaves the robot's limits, when it was checked against a robot.
    pub limits: Option<LimitReport>,
    /// Per-step standard deviations (T×d), for a distribution's mean (co-activation).
    pub std: Option<DMatrix<f64>>,
}

/// Everything a trajectories file holds.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectories {
    pub dofs: Vec<String>,
    pub t: Vec<f64>,
    pub trajectories: Vec<NamedTrajectory>,
    /// The robot the trajectories were made for (limits, task-space via-points).
    pub robot: Option<RobotInfo>,
    /// Task-space via-points the distribution was conditioned on.
    pub via_ee: Vec<TaskViaReport>,
    /// How samples within the limits were drawn.
    pub sampling: Option<SamplingReport>,
    /// What `primos predict` found (SPEC §13).
    pub prediction: Option<PredictionReport>,
}

/// `"prediction"`: the estimated duration D̂, the frames and σ² it used, and (D, log-likelihood)
/// over the grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PredictionReport {
    pub duration: f64,
    pub observed_frames: usize,
    pub noise: f64,
    pub log_likelihood: Vec<[f64; 2]>,
}

impl Trajectories {
    /// The names of the trajectories that leave a limit.
    pub fn outside_limits(&self) -> Vec<&str> {
        self.trajectories
            .iter()
            .filter(|t| t.limits.as_ref().is_some_and(|l| !l.within()))
            .map(|t| t.name.as_str())
            .collect()
    }
}

#[derive(Serialize)]
struct Doc<'a> {
    format: &'static str,
    version: u32,
    dofs: &'a [String],
    t: &'a [f64],
    #[serde(skip_serializing_if = "Option::is_none")]
    robot: Option<RobotDoc<'a>>,
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    via_ee: &'a [TaskViaReport],
    #[serde(skip_serializing_if = "Option::is_none")]
    sampling: Option<SamplingDoc>,
    #[serde(skip_serializing_if = "Option::is_none")]
    prediction: Option<&'a PredictionReport>,
    trajectories: Vec<TrajDoc<'a>>,
}

#[derive(Serialize)]
struct TrajDoc<'a> {
    name: &'a str,
    alpha: Option<&'a [f64]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    limits: Option<LimitsDoc<'a>>,
    q: Vec<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    std: Option<Vec<Vec<f64>>>,
}

/// Serializes trajectories.
pub fn trajectories_to_json(t: &Trajectories) -> Result<String> {
    let doc = Doc {
        format: TRAJECTORIES_FORMAT,
        version: TRAJECTORIES_VERSION,
        dofs: &t.dofs,
        t: &t.t,
        robot: t.robot.as_ref().map(RobotDoc::from),
        via_ee: &t.via_ee,
        sampling: t.sampling.as_ref().map(SamplingDoc::from),
        prediction: t.prediction.as_ref(),
        trajectories: t
            .trajectories
            .iter()
            .map(|tr| TrajDoc {
                name: &tr.name,
                alpha: tr.alpha.as_ref().map(|a| a.as_slice()),
                limits: tr.limits.as_ref().map(|l| LimitsDoc::new(l, &t.dofs)),
                q: super::rows(&tr.q),
                std: tr.std.as_ref().map(super::rows),
            })
            .collect(),
    };
    super::to_json("trajectories", &doc, false)
}

/// Reads a trajectories file back.
pub fn parse_trajectories(file: &str, bytes: &[u8]) -> Result<Trajectories> {
    let text = text(file, bytes)?;
    let json = document(file, text, TRAJECTORIES_FORMAT, TRAJECTORIES_VERSION)?;
    let root = Node::new(file, &json);
    let dofs = root.field("dofs")?.dof_names()?;
    let t_node = root.field("t")?;
    // a time axis, as in demonstrations: strictly increasing
    let t = t_node.times("t")?;
    let mut trajectories = Vec::new();
    for node in root.field("trajectories")?.array("trajectories")? {
        let name = node.field("name")?.string("name")?.to_string();
        let alpha = node
            .optional("alpha")
            .map(|a| a.numbers("alpha"))
            .transpose()?
            .map(DVector::from_vec);
        let q_node = node.field("q")?;
        let rows = q_node.array_of_len("q", t.len())?;
        let mut values = Vec::with_capacity(rows.len() * dofs.len());
        for row in rows {
            values.extend(row.numbers_of_len("q row", dofs.len())?);
        }
        let limits = node
            .optional("limits")
            .map(|l| parse_limits(l, &dofs))
            .transpose()?;
        let std = match node.optional("std") {
            Some(s) => {
                let mut values = Vec::with_capacity(t.len() * dofs.len());
                for row in s.array_of_len("std", t.len())? {
                    values.extend(row.numbers_of_len("std row", dofs.len())?);
                }
                Some(DMatrix::from_row_slice(t.len(), dofs.len(), &values))
            }
            None => None,
        };
        trajectories.push(NamedTrajectory {
            name,
            alpha,
            q: DMatrix::from_row_slice(t.len(), dofs.len(), &values),
            limits,
            std,
        });
    }
    let robot = root
        .optional("robot")
        .map(|r| parse_robot(r, &dofs))
        .transpose()?;
    let via_ee = root
        .optional("via_ee")
        .map(parse_task_vias)
        .transpose()?
        .unwrap_or_default();
    let sampling = root.optional("sampling").map(parse_sampling).transpose()?;
    let prediction = root
        .optional("prediction")
        .map(parse_prediction)
        .transpose()?;
    Ok(Trajectories {
        dofs,
        t,
        trajectories,
        robot,
        via_ee,
        sampling,
        prediction,
    })
}

/// The `"prediction"` member.
fn parse_prediction(node: Node<'_>) -> Result<PredictionReport> {
    Ok(PredictionReport {
        duration: node.field("duration")?.number("prediction.duration")?,
        observed_frames: node
            .field("observed_frames")?
            .count("prediction.observed_frames")?,
        noise: node.field("noise")?.number("prediction.noise")?,
        log_likelihood: node
            .field("log_likelihood")?
            .array("prediction.log_likelihood")?
            .iter()
            .map(|p| {
                p.numbers_of_len("prediction.log_likelihood[i]", 2)
                    .map(|v| [v[0], v[1]])
            })
            .collect::<Result<Vec<_>>>()?,
    })
}

/// What `primos sample` (SPEC §8) draws: one α, `count` seeded samples, or the mean; on a
/// uniform grid of `steps` over `duration` (default: the model's), conditioned on `vias`.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleRequest {
    pub steps: usize,
    pub duration: Option<f64>,
    pub vias: Vec<primos_math::conditioning::ViaPoint>,
    pub alpha: Option<Vec<f64>>,
    pub count: Option<usize>,
    pub seed: u64,
    /// The mean first, with its per-step standard deviations (`std`, the ±σ band), then any
    /// samples (`sample --context`).
    pub band: bool,
}

/// The trajectories of a [`SampleRequest`]; natively and in a browser the same seed gives the
/// same bits.
pub fn sample_trajectories(
    model: &primos_math::ProPrimos,
    request: &SampleRequest,
) -> std::result::Result<Trajectories, primos_math::MathError> {
    let dist = if request.vias.is_empty() {
        model.alpha_distribution().clone()
    } else {
        model.condition(model.alpha_distribution(), &request.vias)?
    };
    let grid = request.grid(model)?;
    let alphas = request.alphas(model, &dist);
    let mut out = named_trajectories(model, &grid, alphas)?;
    request.add_band(&mut out, model, &dist, &grid)?;
    Ok(out)
}

impl SampleRequest {
    /// The output grid: `steps` over the duration (the model's by default).
    pub fn grid(
        &self,
        model: &primos_math::ProPrimos,
    ) -> std::result::Result<primos_math::trajectory::TimeGrid, primos_math::MathError> {
        // checked before anything is allocated: a typo's 10⁹ samples is an error, not an abort
        let count = match (&self.alpha, self.count) {
            (None, Some(n)) => n,
            _ => 1,
        };
        primos_math::trajectory::check_size(&[
            (count, "trajectory", "trajectories"),
            (self.steps, "step", "steps"),
            (model.dofs().len(), "DoF", "DoFs"),
        ])?;
        primos_math::trajectory::TimeGrid::uniform(
            self.duration.unwrap_or(model.duration()),
            self.steps,
        )
    }

    /// The named α's asked for, from `dist`: the given α, seeded samples, or the mean.
    pub fn alphas(
        &self,
        model: &primos_math::ProPrimos,
        dist: &primos_math::Gaussian,
    ) -> Vec<(String, DVector<f64>)> {
        use primos_math::rng::Rng;
        match (&self.alpha, self.count) {
            (Some(alpha), _) => vec![("alpha".into(), DVector::from_vec(alpha.clone()))],
            (None, Some(n)) => {
                let mean = self.band.then(|| ("mean".to_string(), dist.mean.clone()));
                let samples = model.sample(dist, &mut Rng::new(self.seed), n);
                mean.into_iter()
                    .chain(
                        samples
                            .into_iter()
                            .enumerate()
                            .map(|(i, al)| (sample_name(i), al)),
                    )
                    .collect()
            }
            (None, None) => vec![("mean".into(), dist.mean.clone())],
        }
    }

    /// With `band`, the per-step standard deviations of `dist` on the trajectory `mean`.
    pub fn add_band(
        &self,
        out: &mut Trajectories,
        model: &primos_math::ProPrimos,
        dist: &primos_math::Gaussian,
        grid: &primos_math::trajectory::TimeGrid,
    ) -> std::result::Result<(), primos_math::MathError> {
        if !self.band {
            return Ok(());
        }
        let (_, std) = model.band(dist, &model.synthesizer(grid.phases()))?;
        if let Some(mean) = out.trajectories.iter_mut().find(|t| t.name == "mean") {
            mean.std = Some(std);
        }
        Ok(())
    }
}

/// The name of the i-th sample in a trajectories file.
pub fn sample_name(i: usize) -> String {
    format!("sample_{i}")
}

/// The trajectories of named α's on `grid`.
pub fn named_trajectories(
    model: &primos_math::ProPrimos,
    grid: &primos_math::trajectory::TimeGrid,
    alphas: Vec<(String, DVector<f64>)>,
) -> std::result::Result<Trajectories, primos_math::MathError> {
    let synth = model.synthesizer(grid.phases());
    let trajectories = alphas
        .into_iter()
        .map(|(name, alpha)| {
            let q = synth.trajectory(&model.weights(&alpha)?)?;
            // an α of 1e308 (or a model's extreme numbers) overflows: never written as null
            if q.iter().any(|v| !v.is_finite()) {
                return Err(primos_math::MathError::TrajectoryOverflow { name });
            }
            Ok(NamedTrajectory {
                name,
                alpha: Some(alpha),
                q,
                limits: None,
                std: None,
            })
        })
        .collect::<std::result::Result<Vec<_>, primos_math::MathError>>()?;
    Ok(Trajectories {
        dofs: model.dofs().to_vec(),
        t: grid.t().to_vec(),
        trajectories,
        ..Trajectories::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_bit_exact() {
        let t = Trajectories {
            dofs: vec!["a".into(), "b".into()],
            t: vec![0.0, 0.1, 0.2],
            trajectories: vec![
                NamedTrajectory {
                    name: "mean".into(),
                    alpha: None,
                    q: DMatrix::from_fn(3, 2, |r, c| (r as f64 + 0.1) / (c as f64 + 3.0)),
                    limits: None,
                    std: None,
                },
                NamedTrajectory {
                    name: "sample_0".into(),
                    alpha: Some(DVector::from_vec(vec![0.1, -2.0 / 3.0])),
                    q: DMatrix::from_fn(3, 2, |r, c| (r * c) as f64 * 1e-17),
                    limits: None,
                    std: None,
                },
            ],
            ..Trajectories::default()
        };
        let text = trajectories_to_json(&t).unwrap();
        assert!(text.contains("\"alpha\":null"));
        assert_eq!(parse_trajectories("t.json", text.as_bytes()).unwrap(), t);
        // a time axis that goes back is an error pointing at the value
        let back = text.replacen("0.2]", "0.05]", 1);
        assert_ne!(back, text);
        let e = parse_trajectories("t.json", back.as_bytes())
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("t.json: line ") && e.contains("0.05 comes after 0.1"),
            "{e}"
        );
    }

    #[test]
    fn robot_checks_round_trip() {
        use crate::checks::{RobotInfo, SamplingReport, TaskViaReport};
        use primos_math::limits::{Excursion, LimitReport};
        let excursion = |dof, t| Excursion {
            dof,
            t,
            excess: 0.1 / 3.0,
            limit: -2.8973,
        };
        let t = Trajectories {
            dofs: vec!["a".into(), "b".into()],
            t: vec![0.0, 0.5],
            trajectories: vec![NamedTrajectory {
                name: "sample_0".into(),
                alpha: Some(DVector::from_vec(vec![0.25])),
                q: DMatrix::from_fn(2, 2, |r, c| (r + 2 * c) as f64 / 7.0),
                limits: Some(LimitReport {
                    position: vec![excursion(1, 0.5)],
                    velocity: vec![excursion(0, 0.25)],
                }),
                std: None,
            }],
            robot: Some(RobotInfo {
                name: "arm".into(),
                joints: vec![Some("j1".into()), None],
            }),
            via_ee: vec![TaskViaReport {
                phase: 0.7,
                link: "tcp".into(),
                target: [0.5, 0.0, 0.4],
                variance: 1e-6,
                position: [0.5 + 1e-5, -1e-6, 0.4],
                distance: 1.0049875621120891e-5,
                reached: true,
            }],
            sampling: Some(SamplingReport {
                requested: 3,
                accepted: 3,
                attempts: 7,
            }),
            prediction: Some(PredictionReport {
                duration: 1.25,
                observed_frames: 12,
                noise: 1e-4,
                log_likelihood: vec![[1.0, -3.5], [1.25, 0.1 / 3.0]],
            }),
        };
        let text = trajectories_to_json(&t).unwrap();
        assert!(text.contains(r#""dof":"b""#), "DoFs by name: {text}");
        assert!(text.contains(r#""acceptance_rate":0.42857142857142855"#));
        assert_eq!(parse_trajectories("t.json", text.as_bytes()).unwrap(), t);
        assert_eq!(t.outside_limits(), vec!["sample_0"]);
        // an excursion naming a DoF the file does not have is an error that says so
        let bad = text.replace(r#""dof":"b""#, r#""dof":"knee""#);
        let err = parse_trajectories("t.json", bad.as_bytes()).unwrap_err();
        assert!(
            err.to_string()
                .contains("'knee' is not one of the file's DoFs"),
            "{err}"
        );
    }
}
