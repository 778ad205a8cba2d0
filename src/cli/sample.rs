//! `primos sample`: trajectories from a model — the mean, a given α or seeded samples, through
//! via-points, on any time grid; with `--urdf`, through task-space via-points too, every
//! trajectory checked against the robot's limits, and optionally only samples within them.

use std::path::PathBuf;

use clap::Args;

use super::CliError;
use super::args::{RootScale, apply_map, parse_via, parse_via_ee};
use super::options::DEFAULT_STEPS;
use super::options::contexts::{context_from, parse_context, parse_ridge};
use super::options::model::load_model;
use super::options::robot::conversion;
use crate::io::files::{Inputs, write_text};
use crate::io::{SampleRequest, sample_trajectories, trajectories_to_json};
use crate::robot::load_urdf_kinematics;
use crate::robot::mapping::map_dofs;
use crate::robot::sample::{OnRobot, default_attempts, sample_on_robot};

#[derive(Args, Debug)]
pub struct SampleArgs {
    /// A model written by `primos fit`, or a session saved by the editor (its data fitted with
    /// its settings; its via-points are not applied).
    #[arg(value_name = "MODEL.json")]
    model: PathBuf,
    /// Draw this many random trajectories from N(μ_α, Σ_α).
    #[arg(long, value_name = "N", conflicts_with = "alpha", value_parser = super::args::parse_count)]
    count: Option<usize>,
    /// One trajectory for this α (one comma-separated value per component).
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        allow_hyphen_values = true,
        value_parser = super::args::parse_finite
    )]
    alpha: Option<Vec<f64>>,
    /// Condition on a via-point first: "z=PHASE,DOF=VALUE,…[,var=V]" with the phase in [0, 1]
    /// and the variance V (default 1e-6). Repeat for several via-points.
    #[arg(long, value_name = "SPEC", conflicts_with = "alpha")]
    via: Vec<String>,
    /// The robot the movement is for (URDF): every trajectory gets its limit report, and
    /// --via-ee and --within-limits become available.
    #[arg(long, value_name = "URDF")]
    urdf: Option<PathBuf>,
    /// Accepted so that fk, render and sample take the same robot options; sample reads only
    /// the URDF's kinematics and limits, no mesh, so it needs no package folder.
    #[arg(long = "package-path", value_name = "DIR", requires = "urdf")]
    _package_paths: Vec<PathBuf>,
    /// Which joint each DoF drives, over the automatic mapping (exact name, then any case,
    /// then joint order): "DOF=JOINT,…", JOINT `none` to leave a DoF unmapped.
    #[arg(long, value_name = "LIST", requires = "urdf")]
    map: Option<String>,
    /// Condition on a task-space via-point: "phase=PHASE,x=X,y=Y,z=Z[,link=NAME][,var=V]", the
    /// link's origin at (x, y, z) metres in the world frame at that phase, with variance V m²
    /// (default 1e-6); the link defaults to the end effector. Repeat for several; combines with
    /// --via.
    #[arg(
        long = "via-ee",
        value_name = "SPEC",
        requires = "urdf",
        conflicts_with = "alpha",
        allow_hyphen_values = true
    )]
    via_ee: Vec<String>,
    /// The model's units on the joints: one for every DoF (rad, deg, range) or "DOF=UNIT,…"
    /// (others rad); range maps LeRobot's −100…100 (0…100 for a gripper) onto the joint's
    /// lower…upper. Task-space via-points and limits then see the joints' values; the
    /// trajectories written stay in the model's units.
    #[arg(long, value_name = "UNITS", requires = "urdf")]
    units: Option<String>,
    /// A skeleton's root translation in these units per metre: a number, or auto (the feet on
    /// the ground over the mean movement). Default: 1, unless the figure floats or sinks more
    /// than 5 cm — then auto, said on stderr.
    #[arg(long, value_name = "S|auto", requires = "urdf", value_parser = super::args::parse_root_scale)]
    root_scale: Option<RootScale>,
    /// Keep only samples within every position and velocity limit of the robot, drawing until
    /// --count are found or --max-attempts draws.
    #[arg(long, requires_all = ["urdf", "count"])]
    within_limits: bool,
    /// The most draws --within-limits makes, 1 to 1 000 000 (each synthesises and checks a whole
    /// trajectory). Default: 100 per sample asked for, at least 1000.
    #[arg(long, value_name = "N", requires = "within_limits", value_parser = super::args::parse_attempts)]
    max_attempts: Option<usize>,
    /// Number of time steps T of the output grid.
    #[arg(long, value_name = "T", default_value_t = DEFAULT_STEPS)]
    steps: usize,
    /// Duration D in seconds (t_k = D·k/(T−1)). Default: the demonstrations' mean duration.
    #[arg(long, value_name = "D")]
    duration: Option<f64>,
    /// Seed of the random generator (xoshiro256** seeded by SplitMix64).
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// Where to write the trajectories (JSON, format primos.trajectories).
    #[arg(short, long, value_name = "TRAJ.json")]
    output: PathBuf,
    /// Condition on the task's context first (SPEC §13): "c0=V,c1=V,…", a value for every
    /// context column the model kept. Writes the conditioned mean first (`mean`, with its
    /// per-step standard deviations), then --count samples; --via and --via-ee apply after it.
    #[arg(long, value_name = "SPEC", conflicts_with_all = ["alpha", "coactivate", "context_from"], allow_hyphen_values = true)]
    context: Option<String>,
    /// Condition on a row of a contexts file instead (with --row).
    #[arg(long, value_name = "FILE.csv", requires = "row", conflicts_with_all = ["alpha", "coactivate"])]
    context_from: Option<PathBuf>,
    /// The demonstration name of the --context-from row.
    #[arg(long, value_name = "NAME", requires = "context_from")]
    row: Option<String>,
    /// The context ridge ρ, over the model's.
    #[arg(long, value_name = "RHO", value_parser = parse_ridge)]
    context_ridge: Option<f64>,
    /// Co-activate with a second model of the same DoFs (SPEC §5): per step the product of the
    /// two step Gaussians raised to their activations; writes trajectory `coactivation` with its
    /// per-step standard deviations ("std").
    #[arg(
        long,
        value_name = "B.json",
        requires = "activation",
        conflicts_with_all = ["alpha", "count", "via", "urdf"]
    )]
    coactivate: Option<PathBuf>,
    /// The activations (a₁, a₂) in [0, 1]: "a1,a2" at every step, or blend (a₁ = 1 − z,
    /// a₂ = z over the phase z).
    #[arg(long, value_name = "a1,a2|blend", requires = "coactivate", value_parser = parse_activation)]
    activation: Option<Activation>,
    /// σ² added to both step covariances in co-activation (default 1e-6).
    #[arg(long, value_name = "V", requires = "coactivate", value_parser = super::args::parse_finite)]
    noise: Option<f64>,
}

/// `--activation`: constant "a1,a2", or blend.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Activation {
    Constant(f64, f64),
    Blend,
}

fn parse_activation(text: &str) -> Result<Activation, String> {
    if text.trim().eq_ignore_ascii_case("blend") {
        return Ok(Activation::Blend);
    }
    let bad = || format!("'{text}': give \"a1,a2\" (two numbers in [0, 1], not both 0) or blend");
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
    match values[..] {
        [a1, a2] if (0.0..=1.0).contains(&a1) && (0.0..=1.0).contains(&a2) && a1 + a2 > 0.0 => {
            Ok(Activation::Constant(a1, a2))
        }
        _ => Err(bad()),
    }
}

/// Refuses a search for draws within the limits whose work (draws × steps × DoFs values, each
/// a trajectory checked) passes [`crate::math::sizes::MAX_DRAW_VALUES`]: the bound scales with a
/// draw's size, not with the draws alone.
fn check_draw_work(attempts: usize, steps: usize, dofs: usize) -> Result<(), CliError> {
    let work = attempts.saturating_mul(steps).saturating_mul(dofs);
    let max = crate::math::sizes::MAX_DRAW_VALUES;
    match work > max {
        true => Err(CliError::Usage(format!(
            "--within-limits with {attempts} draws of {steps} steps × {dofs} DoFs computes {work} \
             values, more than the {max} primos searches through: give fewer --max-attempts or \
             --steps"
        ))),
        false => Ok(()),
    }
}

/// What `--coactivate` runs with, checked before a model is read.
struct Coactivation {
    activation: Activation,
    noise: f64,
    steps: usize,
}

impl Coactivation {
    fn resolve(a: &SampleArgs) -> Result<Self, CliError> {
        let noise = a.noise.unwrap_or(1e-6);
        if noise < 0.0 {
            return Err(CliError::Usage(format!(
                "--noise {noise}: a variance cannot be negative"
            )));
        }
        if a.steps < 2 {
            return Err(CliError::Usage(format!(
                "--steps {}: a trajectory needs at least 2 steps",
                a.steps
            )));
        }
        crate::math::generate::trajectory::check_size(&[(a.steps, "step", "steps")])?;
        if let Some(d) = a.duration {
            // before a model is read: the grid's own check, on any two steps' worth
            crate::math::generate::trajectory::TimeGrid::uniform(d, a.steps.min(3))?;
        }
        Ok(Self {
            activation: a.activation.unwrap_or(Activation::Blend),
            noise,
            steps: a.steps,
        })
    }
}

/// `sample A --coactivate B --activation …`: the co-activated mean and per-step standard
/// deviations on the grid t_k = D·k/(T−1) (D: `--duration`, else A's), σ² = `--noise` added to
/// both step covariances.
fn coactivation(
    a: &SampleArgs,
    co: &Coactivation,
    first: &crate::math::ProPrimos,
    second_path: &std::path::Path,
    inputs: &Inputs,
) -> Result<crate::io::Trajectories, CliError> {
    let second = load_model(second_path, inputs)?;
    if second.dofs() != first.dofs() {
        return Err(CliError::Usage(format!(
            "--coactivate {}: its DoFs ({}) are not the first model's ({}); co-activation needs \
             the same DoFs in the same order",
            second_path.display(),
            crate::io::error::name_list(second.dofs().iter().map(String::as_str)),
            crate::io::error::name_list(first.dofs().iter().map(String::as_str)),
        )));
    }
    let (activation, noise, steps) = (co.activation, co.noise, co.steps);
    let d = first.dofs().len();
    // a d × d covariance per step, and time stamps that increase (what `sample` checks too)
    crate::math::generate::trajectory::check_size(&[
        (steps, "step", "steps"),
        (d, "DoF", "DoFs"),
        (d, "DoF", "DoFs"),
    ])?;
    let duration = a.duration.unwrap_or_else(|| first.duration());
    let grid = crate::math::generate::trajectory::TimeGrid::uniform(duration, steps)?;
    let phases = grid.phases().to_vec();
    let activations: Vec<(f64, f64)> = phases
        .iter()
        .map(|&z| match activation {
            Activation::Constant(a1, a2) => (a1, a2),
            Activation::Blend => (1.0 - z, z),
        })
        .collect();
    let m1 = first.clone().with_noise(first.noise_var() + noise)?;
    let m2 = second.clone().with_noise(second.noise_var() + noise)?;
    let steps_out = crate::math::generate::coactivation::coactivate_models(
        (&m1, m1.alpha_distribution()),
        (&m2, m2.alpha_distribution()),
        &phases,
        &activations,
    )?;
    let q = nalgebra::DMatrix::from_fn(steps, d, |k, j| steps_out[k].mean[j]);
    let std = nalgebra::DMatrix::from_fn(steps, d, |k, j| steps_out[k].cov[(j, j)].max(0.0).sqrt());
    Ok(crate::io::Trajectories {
        dofs: first.dofs().to_vec(),
        t: grid.t().to_vec(),
        trajectories: vec![crate::io::NamedTrajectory {
            name: "coactivation".into(),
            alpha: None,
            q,
            limits: None,
            std: Some(std),
        }],
        ..Default::default()
    })
}

/// The model with its α distribution conditioned on `--context` / `--context-from` (SPEC §13),
/// and whether it was (then the mean and its band are written first).
fn conditioned_on_context(
    a: &SampleArgs,
    model: crate::math::ProPrimos,
    inputs: &Inputs,
) -> Result<(crate::math::ProPrimos, bool), CliError> {
    if a.context.is_none() && a.context_from.is_none() {
        if a.context_ridge.is_some() {
            return Err(CliError::Usage(
                "--context-ridge applies to --context or --context-from: give one".into(),
            ));
        }
        return Ok((model, false));
    }
    let Some(cm) = model.context() else {
        return Err(crate::math::MathError::NoContextModel.into());
    };
    let values = match (&a.context, &a.context_from, &a.row) {
        (Some(spec), _, _) => parse_context(spec, cm)?,
        (None, Some(file), Some(row)) => context_from(file, row, cm, inputs)?,
        _ => {
            return Err(CliError::Usage(
                "--context-from FILE needs --row NAME: the demonstration whose context to use"
                    .into(),
            ));
        }
    };
    let dist = model.context_distribution(&values, a.context_ridge)?;
    Ok((model.with_alpha(dist)?, true))
}

pub fn run(a: &SampleArgs) -> Result<(), CliError> {
    crate::io::files::refuse_output_over(&a.output, std::slice::from_ref(&a.model))?;
    let inputs = Inputs::new();
    if let Some(second) = &a.coactivate {
        let co = Coactivation::resolve(a)?;
        crate::io::files::refuse_output_over(&a.output, std::slice::from_ref(second))?;
        let model = load_model(&a.model, &inputs)?;
        let out = coactivation(a, &co, &model, second, &inputs)?;
        write_text(&a.output, &trajectories_to_json(&out)?, &inputs)?;
        eprintln!(
            "primos: co-activation of {} and {} ({} steps) → {}",
            a.model.display(),
            second.display(),
            out.t.len(),
            a.output.display()
        );
        return Ok(());
    }
    let model = load_model(&a.model, &inputs)?;
    let (model, band) = conditioned_on_context(a, model, &inputs)?;
    let vias = a
        .via
        .iter()
        .map(|s| parse_via(s, model.dofs()))
        .collect::<Result<Vec<_>, _>>()?;
    let request = SampleRequest {
        steps: a.steps,
        duration: a.duration,
        vias,
        alpha: a.alpha.clone(),
        count: a.count,
        seed: a.seed,
        band,
    };
    let out = match &a.urdf {
        None => sample_trajectories(&model, &request)?,
        Some(urdf) => {
            let robot = load_urdf_kinematics(urdf, &inputs)?;
            let mut mapping = map_dofs(model.dofs(), &robot);
            if let Some(spec) = &a.map {
                apply_map(spec, model.dofs(), &robot, &mut mapping)?;
            }
            let task_vias = a
                .via_ee
                .iter()
                .map(|s| parse_via_ee(s, &robot))
                .collect::<Result<Vec<_>, _>>()?;
            let phases: Vec<f64> = (0..100).map(|k| k as f64 / 99.0).collect();
            let mean = crate::math::generate::trajectory::Synthesizer::new(
                model.basis(),
                &phases,
                model.dofs().len(),
            )
            .trajectory(model.mean_weights())?;
            let conversion = conversion(
                a.units.as_deref(),
                model.units(),
                a.root_scale,
                model.dofs(),
                &robot,
                &mapping,
                &mean,
            )?;
            let per_draw = a.steps.saturating_mul(model.dofs().len()).max(1);
            let within_limits = a.within_limits.then(|| {
                // by default as many draws as the bound on the work allows, if fewer
                a.max_attempts.unwrap_or_else(|| {
                    default_attempts(a.count.unwrap_or(1))
                        .min(crate::math::sizes::MAX_DRAW_VALUES / per_draw)
                        .max(1)
                })
            });
            if let Some(attempts) = within_limits {
                check_draw_work(attempts, a.steps, model.dofs().len())?;
            }
            let on = OnRobot {
                robot: &robot,
                mapping: &mapping,
                conversion: &conversion,
                task_vias: &task_vias,
                within_limits,
            };
            let sampled = sample_on_robot(&model, &request, &on)?;
            for w in &sampled.warnings {
                eprintln!("primos: warning: {w}");
            }
            if let Some(s) = &sampled.trajectories.sampling {
                eprintln!(
                    "primos: {} of {} draws within the limits (acceptance rate {:.3})",
                    s.accepted,
                    s.attempts,
                    s.acceptance_rate()
                );
            }
            sampled.trajectories
        }
    };
    write_text(&a.output, &trajectories_to_json(&out)?, &inputs)?;
    Ok(())
}
