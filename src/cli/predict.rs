//! `primos predict`: a movement completed from its beginning (SPEC §13) — the duration estimated
//! over a grid, α conditioned on the frames seen, the predicted movement over t₁ … t₁ + D̂ with
//! its band and samples.

use std::path::PathBuf;

use clap::Args;
use nalgebra::DMatrix;

use super::CliError;
use crate::io::files::write_text;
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
    #[arg(long, value_name = "FILE")]
    observed: PathBuf,
    /// Condition on these DoFs only (comma-separated names; the file may lack the others).
    #[arg(long, value_name = "LIST", value_delimiter = ',', value_parser = super::args::parse_name)]
    observed_dofs: Option<Vec<String>>,
    /// σ² of the observed values (default 1e-4).
    #[arg(long, value_name = "V", value_parser = super::context::parse_ridge)]
    noise: Option<f64>,
    /// The durations tried, LO:HI:N (D_j = LO + j(HI − LO)/(N − 1)). Default: 0.5× to 2× the
    /// model's duration, 61 values.
    #[arg(long, value_name = "LO:HI:N", value_parser = parse_durations)]
    durations: Option<(f64, f64, usize)>,
    /// Time steps T of the predicted movement.
    #[arg(long, value_name = "T", default_value_t = super::sample::DEFAULT_STEPS)]
    steps: usize,
    /// Also this many samples of the conditioned α distribution.
    #[arg(long, value_name = "N", value_parser = super::args::parse_count)]
    count: Option<usize>,
    /// Seed of the samples.
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    #[command(flatten)]
    formats: super::FormatArgs,
    /// Where to write the prediction (JSON, format primos.trajectories).
    #[arg(short, long, value_name = "OUT.json")]
    output: PathBuf,
}

/// `LO:HI:N`.
fn parse_durations(s: &str) -> Result<(f64, f64, usize), String> {
    let bad = || format!("'{s}' is not LO:HI:N (seconds, seconds, a count ≥ 1; 0 < LO ≤ HI)");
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
fn observation(a: &PredictArgs, model: &crate::math::ProPrimos) -> Result<Frames, CliError> {
    let dataset = crate::io::files::load_dataset_with(
        std::slice::from_ref(&a.observed),
        None,
        &a.formats.options()?,
    )?;
    let [demo] = dataset.demos() else {
        return Err(CliError::Usage(format!(
            "--observed {}: it holds {} demonstrations; give the file of one",
            a.observed.display(),
            dataset.len()
        )));
    };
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
                a.observed.display(),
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
    let inputs = [a.model.clone(), a.observed.clone()];
    crate::io::files::refuse_output_over(&a.output, &inputs)?;
    if a.steps < 2 {
        return Err(CliError::Usage(format!(
            "--steps {}: a movement needs at least 2 steps",
            a.steps
        )));
    }
    let model = super::sample::load_model(&a.model)?;
    let (t, y, dofs) = observation(a, &model)?;
    let grid = match a.durations {
        Some((lo, hi, n)) => duration_grid(lo, hi, n)?,
        None => default_grid(model.duration())?,
    };
    let noise = a.noise.unwrap_or(DEFAULT_NOISE);
    let obs = Observation {
        t: &t,
        y: &y,
        dofs: &dofs,
    };
    let p = predict(&model, model.alpha_distribution(), &obs, noise, &grid)?;
    let out = prediction_file(a, &model, &p, t.len(), noise)?;
    write_text(&a.output, &trajectories_to_json(&out)?)?;
    eprintln!(
        "primos: {} frames from t = {} s: the movement lasts {:.4} s (best of {} durations) → {}",
        t.len(),
        p.start,
        p.duration,
        p.log_likelihood.len(),
        a.output.display()
    );
    Ok(())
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
