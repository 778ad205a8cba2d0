//! `primos predict`: a movement completed from its beginning (SPEC §13) — the duration estimated
//! over a grid, α conditioned on the frames seen, the predicted movement over t₁ … t₁ + D̂ with
//! its band and samples.

use std::path::{Path, PathBuf};

use clap::Args;
use nalgebra::DMatrix;

use super::CliError;
use super::args::apply_map;
use super::options::DEFAULT_STEPS;
use super::options::contexts::parse_ridge;
use super::options::data::FormatArgs;
use super::options::model::load_model;
use super::options::robot::conversion;
use crate::io::files::{Inputs, write_text};
use crate::io::{NamedTrajectory, PredictionReport, Trajectories, trajectories_to_json};
use crate::math::prediction::{DEFAULT_NOISE, Observation, default_grid, duration_grid, predict};
use crate::math::rng::Rng;

#[derive(Args, Debug)]
pub struct PredictArgs {
    /// A model written by `primos fit`, or a session saved by the editor.
    #[arg(value_name = "MODEL.json")]
    model: PathBuf,
    /// The beginning of a movement: a demonstration file (CSV, JSON, … any DATA reader) with the
    /// model's DoFs (or those of --observed-dofs).
    #[arg(
        long,
        value_name = "FILE",
        required_unless_present = "observed_ee",
        conflicts_with = "observed_ee"
    )]
    observed: Option<PathBuf>,
    /// Where the hand was seen instead: a file of columns t, x, y, z (world, metres; any DATA
    /// reader), with --urdf. Each frame conditions through the kinematics as --via-ee does.
    #[arg(long = "observed-ee", value_name = "FILE", requires = "urdf")]
    observed_ee: Option<PathBuf>,
    /// The robot the hand belongs to (URDF), for --observed-ee.
    #[arg(long, value_name = "URDF", requires = "observed_ee")]
    urdf: Option<PathBuf>,
    /// Accepted so that predict takes the same robot options as sample (no mesh is read).
    #[arg(long = "package-path", value_name = "DIR", requires = "urdf")]
    _package_paths: Vec<PathBuf>,
    /// Which joint each DoF drives, over the automatic mapping: "DOF=JOINT,…" (as sample's).
    #[arg(long, value_name = "LIST", requires = "urdf")]
    map: Option<String>,
    /// The model's units on the joints (as sample's --units).
    #[arg(long, value_name = "UNITS", requires = "urdf")]
    units: Option<String>,
    /// The link whose origin was seen (default: the end effector).
    #[arg(long, value_name = "NAME", requires = "observed_ee")]
    link: Option<String>,
    /// Condition on these DoFs only (comma-separated names; the file may lack the others).
    #[arg(long, value_name = "LIST", value_delimiter = ',', value_parser = super::args::parse_name, conflicts_with = "observed_ee")]
    observed_dofs: Option<Vec<String>>,
    /// σ² of the observed values (default 1e-4).
    #[arg(long, value_name = "V", value_parser = parse_ridge)]
    noise: Option<f64>,
    /// The durations tried, LO:HI:N (D_j = LO + j(HI − LO)/(N − 1)). Default: 0.5× to 2× the
    /// model's duration, 61 values.
    #[arg(long, value_name = "LO:HI:N", value_parser = parse_durations)]
    durations: Option<(f64, f64, usize)>,
    /// Time steps T of the predicted movement.
    #[arg(long, value_name = "T", default_value_t = DEFAULT_STEPS)]
    steps: usize,
    /// Also this many samples of the conditioned α distribution.
    #[arg(long, value_name = "N", value_parser = super::args::parse_count)]
    count: Option<usize>,
    /// Seed of the samples.
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    #[command(flatten)]
    formats: FormatArgs,
    /// Where to write the prediction (JSON, format primos.trajectories).
    #[arg(short, long, value_name = "OUT.json")]
    output: PathBuf,
}

/// `LO:HI:N`.
fn parse_durations(s: &str) -> Result<(f64, f64, usize), String> {
    let bad = || {
        format!(
            "'{s}' is not LO:HI:N (seconds, seconds, a count from 1 to {}; 0 < LO ≤ HI)",
            crate::math::prediction::MAX_DURATIONS
        )
    };
    let parts: Vec<&str> = s.split(':').map(str::trim).collect();
    let [lo, hi, n] = parts[..] else {
        return Err(bad());
    };
    let (lo, hi): (f64, f64) = (
        lo.parse().map_err(|_| bad())?,
        hi.parse().map_err(|_| bad())?,
    );
    let n: usize = n.parse().map_err(|_| bad())?;
    duration_grid(lo, hi, n).map_err(|_| bad())?;
    Ok((lo, hi, n))
}

/// Observed frames: their times, values (frames × DoFs) and the model's DoFs they are.
type Frames = (Vec<f64>, DMatrix<f64>, Vec<usize>);

/// The observed frames of the model's DoFs (or those asked for, in that order).
fn observation(
    a: &PredictArgs,
    file: &Path,
    model: &crate::math::ProPrimos,
    inputs: &Inputs,
) -> Result<Frames, CliError> {
    let (dataset, demo) = one_take(a, file, "--observed", inputs)?;
    let names: Vec<&String> = match &a.observed_dofs {
        Some(list) => list.iter().collect(),
        None => model.dofs().iter().collect(),
    };
    let list = |v: &[String]| crate::io::error::name_list(v.iter().map(String::as_str));
    let mut dofs = Vec::new();
    let mut columns = Vec::new();
    for name in names {
        let Some(j) = model.dofs().iter().position(|d| d == name) else {
            return Err(CliError::Usage(format!(
                "--observed-dofs: '{name}' is not a DoF of the model (its DoFs: {})",
                list(model.dofs())
            )));
        };
        let Some(c) = dataset.dofs().iter().position(|d| d == name) else {
            return Err(CliError::Usage(format!(
                "--observed {}: it has no DoF '{name}' of the model (the file's DoFs: {}; \
                 --observed-dofs LIST conditions on some DoFs only)",
                file.display(),
                list(dataset.dofs())
            )));
        };
        if dofs.contains(&j) {
            return Err(CliError::Usage(format!(
                "--observed-dofs: '{name}' is given twice"
            )));
        }
        dofs.push(j);
        columns.push(c);
    }
    let y = DMatrix::from_fn(demo.frames(), columns.len(), |k, c| {
        demo.q()[(k, columns[c])]
    });
    Ok((demo.t().to_vec(), y, dofs))
}

pub fn run(a: &PredictArgs) -> Result<(), CliError> {
    let mut given = vec![a.model.clone()];
    given.extend(
        a.observed
            .iter()
            .chain(&a.observed_ee)
            .chain(&a.urdf)
            .cloned(),
    );
    crate::io::files::refuse_output_over(&a.output, &given)?;
    if a.steps < 2 {
        return Err(CliError::Usage(format!(
            "--steps {}: a movement needs at least 2 steps",
            a.steps
        )));
    }
    let inputs = Inputs::new();
    let model = load_model(&a.model, &inputs)?;
    let grid = match a.durations {
        Some((lo, hi, n)) => duration_grid(lo, hi, n)?,
        None => default_grid(model.duration())?,
    };
    let noise = a.noise.unwrap_or(DEFAULT_NOISE);
    let (p, frames) = match (&a.observed, &a.observed_ee) {
        (Some(file), _) => {
            let (t, y, dofs) = observation(a, file, &model, &inputs)?;
            let obs = Observation {
                t: &t,
                y: &y,
                dofs: &dofs,
            };
            let p = predict(&model, model.alpha_distribution(), &obs, noise, &grid)
                .map_err(durations_hint)?;
            (p, t.len())
        }
        (None, Some(file)) => hand_prediction(a, file, &model, (noise, &grid), &inputs)?,
        (None, None) => {
            return Err(CliError::Usage(
                "give the frames seen: --observed FILE, or --observed-ee FILE with --urdf".into(),
            ));
        }
    };
    let out = prediction_file(a, &model, &p, frames, noise)?;
    write_text(&a.output, &trajectories_to_json(&out)?, &inputs)?;
    eprintln!(
        "primos: {} frames from t = {} s: the movement lasts {:.4} s (best of {} durations) → {}",
        frames,
        p.start,
        p.duration,
        p.log_likelihood.len(),
        a.output.display()
    );
    Ok(())
}

/// A grid too short for the frames seen, with the option that mends it.
fn durations_hint(e: crate::math::MathError) -> CliError {
    match e {
        crate::math::MathError::DurationsTooShort { observed, .. } => CliError::Usage(format!(
            "{e}: give --durations LO:HI:N with HI ≥ {observed}"
        )),
        e => e.into(),
    }
}

/// The one demonstration of `file` (the option that named it is `option`).
fn one_take(
    a: &PredictArgs,
    file: &Path,
    option: &str,
    inputs: &Inputs,
) -> Result<(crate::math::Dataset, crate::math::Demonstration), CliError> {
    let dataset = crate::io::files::load_dataset_with(
        &[file.to_path_buf()],
        None,
        &a.formats.options(inputs)?,
        inputs,
    )?;
    let [demo] = dataset.demos() else {
        return Err(CliError::Usage(format!(
            "{option} {}: it holds {} demonstrations; give the file of one",
            file.display(),
            dataset.len()
        )));
    };
    let demo = demo.clone();
    Ok((dataset, demo))
}

/// The prediction from where the hand was seen (`--observed-ee`, through the robot of --urdf)
/// and the frames seen.
fn hand_prediction(
    a: &PredictArgs,
    file: &Path,
    model: &crate::math::ProPrimos,
    (noise, grid): (f64, &[f64]),
    inputs: &Inputs,
) -> Result<(crate::math::prediction::Prediction, usize), CliError> {
    use crate::robot::hand::{HandFrames, predict_hand};
    let Some(urdf) = &a.urdf else {
        return Err(CliError::Usage(
            "--observed-ee needs --urdf ROBOT.urdf: the hand is seen through its kinematics".into(),
        ));
    };
    let robot = crate::robot::load_urdf_kinematics(urdf, inputs)?;
    let mut mapping = crate::robot::mapping::map_dofs(model.dofs(), &robot);
    if let Some(spec) = &a.map {
        apply_map(spec, model.dofs(), &robot, &mut mapping)?;
    }
    let link = match &a.link {
        None => robot.end_effector(),
        Some(name) => robot.link(name).ok_or_else(|| {
            CliError::Usage(format!(
                "--link: the robot has no link '{name}' (links: {})",
                crate::io::error::name_list(robot.links.iter().map(|l| l.name.as_str()))
            ))
        })?,
    };
    let (dataset, demo) = one_take(a, file, "--observed-ee", inputs)?;
    let mut columns = [0; 3];
    for (c, axis) in columns.iter_mut().zip(["x", "y", "z"]) {
        *c = dataset.dofs().iter().position(|d| d == axis).ok_or_else(|| {
            CliError::Usage(format!(
                "--observed-ee {}: it has no column '{axis}' (columns t, x, y, z: where the hand \
                 was seen, metres; the file's: {})",
                file.display(),
                crate::io::error::name_list(dataset.dofs().iter().map(String::as_str))
            ))
        })?;
    }
    let positions: Vec<nalgebra::Vector3<f64>> = (0..demo.frames())
        .map(|k| nalgebra::Vector3::from_fn(|i, _| demo.q()[(k, columns[i])]))
        .collect();
    let n = model.basis().len();
    let mean = model
        .synthesizer(&crate::math::basis::uniform_phases(100))
        .trajectory(model.mean_weights())?;
    let conversion = conversion(
        a.units.as_deref(),
        model.units(),
        None,
        model.dofs(),
        &robot,
        &mapping,
        &mean,
    )?;
    let (offset, map) = conversion.weights_to_robot(model.mean_weights(), model.components(), n);
    let latent = crate::robot::task::LatentModel {
        basis: model.basis(),
        dofs: model.dofs().len(),
        offset: &offset,
        map: &map,
    };
    let frames = HandFrames {
        t: demo.t(),
        positions: &positions,
        link,
    };
    let p = predict_hand(
        &latent,
        model.alpha_distribution(),
        &frames,
        &robot,
        &mapping,
        noise,
        grid,
    )
    .map_err(|e| match e {
        crate::robot::task::TaskError::Math(m) => durations_hint(m),
        e => crate::robot::sample::SampleError::from(e).into(),
    })?;
    Ok((p, demo.frames()))
}

/// `prediction` (with its std), `prediction_std`, the samples and the `"prediction"` report.
fn prediction_file(
    a: &PredictArgs,
    model: &crate::math::ProPrimos,
    p: &crate::math::prediction::Prediction,
    frames: usize,
    noise: f64,
) -> Result<Trajectories, CliError> {
    let steps = a.steps;
    crate::math::trajectory::check_size(&[
        (a.count.unwrap_or(0) + 2, "trajectory", "trajectories"),
        (steps, "step", "steps"),
        (model.dofs().len(), "DoF", "DoFs"),
    ])?;
    let phases: Vec<f64> = (0..steps).map(|k| k as f64 / (steps - 1) as f64).collect();
    let synth = model.synthesizer(&phases);
    let (mean, std) = model.band(&p.alpha, &synth)?;
    let mut trajectories = vec![
        NamedTrajectory {
            name: "prediction".into(),
            alpha: Some(p.alpha.mean.clone()),
            q: mean,
            limits: None,
            std: Some(std.clone()),
        },
        NamedTrajectory {
            name: "prediction_std".into(),
            alpha: None,
            q: std,
            limits: None,
            std: None,
        },
    ];
    for (i, alpha) in model
        .sample(&p.alpha, &mut Rng::new(a.seed), a.count.unwrap_or(0))
        .into_iter()
        .enumerate()
    {
        trajectories.push(NamedTrajectory {
            name: crate::io::trajectories::sample_name(i),
            q: synth.trajectory(&model.weights(&alpha)?)?,
            alpha: Some(alpha),
            limits: None,
            std: None,
        });
    }
    Ok(Trajectories {
        dofs: model.dofs().to_vec(),
        t: phases.iter().map(|z| p.start + p.duration * z).collect(),
        trajectories,
        prediction: Some(PredictionReport {
            duration: p.duration,
            observed_frames: frames,
            noise,
            log_likelihood: p.log_likelihood.iter().map(|&(d, l)| [d, l]).collect(),
        }),
        ..Default::default()
    })
}
