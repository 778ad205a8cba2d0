//! `primos sample --urdf` (and the editor's *Sample within limits*): trajectories of a model made
//! for a robot — conditioned on task-space via-points through its kinematics ([`super::task`]),
//! each checked against its limits ([`super::limits`]), and optionally only the samples that stay
//! within them.

use super::limits::{DofBounds, LimitReport, dof_bounds, mapping_doubts};
use super::model::Robot;
use super::task::{LatentModel, TaskError, TaskVia, condition_task};
use primos_io::checks::{SamplingReport, TaskViaReport};
use primos_io::trajectories::{SampleRequest, Trajectories, named_trajectories, sample_name};
use primos_math::limits::{check, draw_within};
use primos_math::rng::Rng;
use primos_math::{MathError, ProPrimos};

/// Draws at most this many samples per sample asked for with `within_limits` (and at least
/// [`MIN_ATTEMPTS`]) unless told otherwise.
pub const ATTEMPTS_PER_SAMPLE: usize = 100;
/// The least number of draws `within_limits` makes before it gives up.
pub const MIN_ATTEMPTS: usize = 1000;

/// The default cap on draws for `count` samples within limits.
pub fn default_attempts(count: usize) -> usize {
    count.saturating_mul(ATTEMPTS_PER_SAMPLE).max(MIN_ATTEMPTS)
}

/// The robot side of a request.
pub struct OnRobot<'a> {
    pub robot: &'a Robot,
    /// For each DoF of the model, the joint it drives.
    pub mapping: &'a [Option<usize>],
    pub task_vias: &'a [TaskVia],
    /// `Some(cap)`: keep only samples within every limit, drawing at most `cap`.
    pub within_limits: Option<usize>,
    /// How each DoF's values drive its joint (`--units`; identity: radians).
    pub conversion: &'a super::units::Conversion,
}

/// The trajectories and what the user should be told about them.
#[derive(Debug, Clone)]
pub struct Sampled {
    pub trajectories: Trajectories,
    /// Plain-words warnings: targets not reached, fewer feasible samples than asked for,
    /// trajectories that leave a limit.
    pub warnings: Vec<String>,
}

/// Why robot-aware sampling failed.
#[derive(Debug, thiserror::Error)]
pub enum SampleError {
    #[error(transparent)]
    Task(#[from] TaskError),
    #[error(transparent)]
    Math(#[from] MathError),
    #[error(
        "none of {attempts} samples stays within the robot's limits; the closest one {closest}. \
         Try a longer --duration (velocities scale with 1/duration), fewer or looser via-points, \
         or more attempts{doubts}"
    )]
    NoneWithinLimits {
        attempts: usize,
        closest: String,
        /// Mapping doubts ([`mapping_doubts`]), each led by ". ".
        doubts: String,
    },
    #[error(
        "the limits of '{trajectory}' cannot be checked: its velocities are past any number (its values are too large to compute with, or its time steps too short to divide by: a longer --duration?)"
    )]
    VelocityOverflow { trajectory: String },
}

/// What a trajectories file says of a task-space via-point and where the mean put its link.
pub fn task_via_report(
    robot: &Robot,
    v: &TaskVia,
    position: nalgebra::Vector3<f64>,
    distance: f64,
    reached: bool,
) -> TaskViaReport {
    TaskViaReport {
        phase: v.phase,
        link: robot
            .links
            .get(v.link)
            .map_or_else(|| "?".into(), |l| l.name.clone()),
        target: v.target.into(),
        variance: v.variance,
        position: position.into(),
        distance,
        reached,
    }
}

/// `x` with `decimals` decimals, in scientific notation past a million (no 300-digit numbers).
fn number(x: f64, decimals: usize) -> String {
    if x.abs() >= 1e6 {
        format!("{x:.decimals$e}")
    } else {
        format!("{x:.decimals$}")
    }
}

/// A report in words: "leaves the range of d3 by 0.12 at t = 1.2 s; moves d4 at 1.4× its
/// velocity limit at t = 0.8 s".
pub fn describe(report: &LimitReport, dofs: &[String]) -> String {
    let name = |d: usize| dofs.get(d).map_or("?", String::as_str);
    let mut parts = Vec::new();
    if let Some(e) = report
        .position
        .iter()
        .max_by(|a, b| a.excess.total_cmp(&b.excess))
    {
        parts.push(format!(
            "leaves the range of {} by {} at t = {} s",
            name(e.dof),
            number(e.excess, 3),
            number(e.t, 2)
        ));
    }
    if let Some(e) = report.fastest() {
        parts.push(format!(
            "moves {} at {}× its velocity limit at t = {} s",
            name(e.dof),
            number(e.ratio(), 2),
            number(e.t, 2)
        ));
    }
    if parts.is_empty() {
        "stays within every limit".into()
    } else {
        parts.join("; ")
    }
}

/// The trajectories of `request` for `on.robot`: joint and task-space via-points condition the
/// distribution, each trajectory carries its limit report.
pub fn sample_on_robot(
    model: &ProPrimos,
    request: &SampleRequest,
    on: &OnRobot<'_>,
) -> Result<Sampled, SampleError> {
    // the robot sees the joints' units: the latent model's weights and the joint via-points
    // converted (the latent α, and so every trajectory, stay the data's)
    let n = model.basis().len();
    let (offset, map) = on
        .conversion
        .weights_to_robot(model.mean_weights(), model.components(), n);
    let latent = LatentModel {
        basis: model.basis(),
        dofs: model.dofs().len(),
        offset: &offset,
        map: &map,
    };
    let joint_vias = match on.conversion.is_identity() {
        true => request.vias.clone(),
        false => on.conversion.vias_to_robot(&request.vias),
    };
    let mut warnings = Vec::new();
    let conditioned = condition_task(
        &latent,
        model.alpha_distribution(),
        &joint_vias,
        on.task_vias,
        on.robot,
        on.mapping,
    )?;
    let via_ee = task_via_reports(on, &conditioned, &mut warnings);
    let dist = conditioned.distribution;
    let grid = request.grid(model)?;
    let bounds: Vec<DofBounds> = on
        .conversion
        .bounds_to_data(dof_bounds(on.robot, on.mapping));
    let synth = model.synthesizer(grid.phases());
    let mean = synth.trajectory(&model.weights(&dist.mean)?)?;
    let mut doubts = mapping_doubts(
        on.robot,
        on.mapping,
        model.dofs(),
        &on.conversion.matrix_to_robot(&mean),
    );
    doubts.extend(super::units::not_radians(
        on.robot,
        on.mapping,
        model.dofs(),
        &mean,
        on.conversion,
    ));
    warnings.extend(doubts.iter().cloned());
    let (mut out, sampling) = match (on.within_limits, request.count, &request.alpha) {
        (Some(cap), Some(count), None) => {
            let draws = draw_within(
                &dist,
                &mut Rng::new(request.seed),
                count,
                cap,
                &bounds,
                grid.t(),
                |x| synth.trajectory(&model.weights(x)?),
            )?;
            let (mut alphas, sampling) =
                accepted_draws(draws, count, model, &doubts, &mut warnings)?;
            if request.band {
                alphas.insert(0, ("mean".to_string(), dist.mean.clone()));
            }
            (named_trajectories(model, &grid, alphas)?, Some(sampling))
        }
        _ => (
            named_trajectories(model, &grid, request.alphas(model, &dist))?,
            None,
        ),
    };
    request.add_band(&mut out, model, &dist, &grid)?;
    for tr in &mut out.trajectories {
        let report = check(&bounds, grid.t(), &tr.q);
        // an excess past any number would be written as null: refused in words instead
        if report
            .position
            .iter()
            .chain(&report.velocity)
            .any(|e| !e.excess.is_finite())
        {
            return Err(SampleError::VelocityOverflow {
                trajectory: tr.name.clone(),
            });
        }
        tr.limits = Some(report);
    }
    warnings.extend(outside_warning(&out, &bounds, model.dofs()));
    out.robot = Some(super::mapping::robot_info(on.robot, on.mapping));
    out.via_ee = via_ee;
    out.sampling = sampling;
    Ok(Sampled {
        trajectories: out,
        warnings,
    })
}

/// The report of every task-space via-point, and a warning for each target the conditioned
/// mean does not reach.
fn task_via_reports(
    on: &OnRobot<'_>,
    conditioned: &crate::task::TaskConditioning,
    warnings: &mut Vec<String>,
) -> Vec<TaskViaReport> {
    let via_ee: Vec<TaskViaReport> = on
        .task_vias
        .iter()
        .zip(&conditioned.positions)
        .zip(&conditioned.distances)
        .zip(&conditioned.reached)
        .map(|(((v, p), &distance), &reached)| task_via_report(on.robot, v, *p, distance, reached))
        .collect();
    for v in via_ee.iter().filter(|v| !v.reached) {
        warnings.push(format!(
            "the target ({:.3}, {:.3}, {:.3}) for {} at phase {} is not reached: the conditioned \
             mean comes within {:.4} m, at ({:.3}, {:.3}, {:.3}). The model's movements do not \
             vary that way (the demonstrations never go there), or the robot cannot reach it",
            v.target[0],
            v.target[1],
            v.target[2],
            v.link,
            v.phase,
            v.distance,
            v.position[0],
            v.position[1],
            v.position[2]
        ));
    }
    via_ee
}

/// Latents with the names of the trajectories they make.
type NamedAlphas = Vec<(String, nalgebra::DVector<f64>)>;

/// The draws within the limits, named, with the sampling report; none is an error naming the
/// closest draw, fewer than `count` a warning.
fn accepted_draws(
    draws: primos_math::limits::Draws,
    count: usize,
    model: &ProPrimos,
    doubts: &[String],
    warnings: &mut Vec<String>,
) -> Result<(NamedAlphas, SamplingReport), SampleError> {
    if draws.accepted.is_empty() {
        return Err(SampleError::NoneWithinLimits {
            attempts: draws.attempts,
            closest: draws
                .closest
                .map_or("was not drawn".into(), |r| describe(&r, model.dofs())),
            doubts: doubts.iter().map(|d| format!(". {d}")).collect(),
        });
    }
    if draws.accepted.len() < count {
        warnings.push(format!(
            "only {} of the {count} samples asked for stay within the limits after {} \
             draws (acceptance rate {:.3}); the file holds those",
            draws.accepted.len(),
            draws.attempts,
            draws.acceptance_rate()
        ));
    }
    let sampling = SamplingReport {
        requested: count,
        accepted: draws.accepted.len(),
        attempts: draws.attempts,
    };
    let alphas = draws
        .accepted
        .into_iter()
        .enumerate()
        .map(|(i, (x, _))| (sample_name(i), x))
        .collect();
    Ok((alphas, sampling))
}

/// The warning when some trajectories leave a joint limit, naming the worst.
fn outside_warning(out: &Trajectories, bounds: &[DofBounds], dofs: &[String]) -> Option<String> {
    let outside = out.outside_limits();
    if outside.is_empty() {
        return None;
    }
    let worst = out
        .trajectories
        .iter()
        .filter_map(|t| t.limits.as_ref())
        .max_by(|a, b| a.severity(bounds).total_cmp(&b.severity(bounds)))
        .map(|r| describe(r, dofs))
        .unwrap_or_default();
    Some(format!(
        "{} of {} trajectories leave a joint limit (the worst {worst}); see \"limits\" in the file",
        outside.len(),
        out.trajectories.len()
    ))
}
