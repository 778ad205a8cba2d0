//! `eval`, `fit` and `sample`.

use std::path::PathBuf;

use clap::Args;

use super::args::parse_via;
use super::{CliError, DataArgs};
use crate::io::files::write_text;
use crate::io::{
    SampleRequest, model_to_json, parse_model, sample_trajectories, trajectories_to_json,
};
use crate::math::ProPrimos;
use crate::math::evaluation::{EvalRequest, evaluate};

/// Default number of components of `fit`.
pub const DEFAULT_FIT_COMPONENTS: usize = 5;
/// Default number of time steps of `sample`.
pub const DEFAULT_STEPS: usize = 100;

#[derive(Args, Debug)]
pub struct EvalArgs {
    #[command(flatten)]
    data: DataArgs,
    /// Numbers of principal movements n_c to evaluate (comma-separated).
    /// Default: 1,2,3,5,8,10, without those above n·d.
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    components: Option<Vec<usize>>,
    /// Also compute the leave-one-out NRMSE of every n_c.
    #[arg(long)]
    loo: bool,
    /// CPCA latent dimensions k to evaluate (comma-separated; needs --cpca-basis).
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        requires = "cpca_basis"
    )]
    cpca_latent: Option<Vec<usize>>,
    /// CPCA basis sizes n to evaluate (comma-separated; needs --cpca-latent). Every (k, n) pair with k ≤ d is run.
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        requires = "cpca_latent"
    )]
    cpca_basis: Option<Vec<usize>>,
}

pub fn eval(a: &EvalArgs) -> Result<(), CliError> {
    let params = a.data.params()?;
    let dataset = a.data.load()?;
    let request = EvalRequest {
        components: a.components.clone(),
        loo: a.loo,
        cpca: a.cpca_latent.clone().zip(a.cpca_basis.clone()),
    };
    let report = evaluate(&dataset, &params, &request)?;
    println!(
        "{}",
        serde_json::to_string_pretty(&report).unwrap_or_default()
    );
    Ok(())
}

#[derive(Args, Debug)]
pub struct FitArgs {
    #[command(flatten)]
    data: DataArgs,
    /// Number of principal movements n_c to keep.
    #[arg(long, value_name = "K", default_value_t = DEFAULT_FIT_COMPONENTS)]
    components: usize,
    /// Observation noise σ_τ² of the trajectory distribution (stored in the model).
    #[arg(long, value_name = "VAR", default_value_t = 0.0)]
    noise: f64,
    /// Where to write the model (JSON, format primos.model).
    #[arg(short, long, value_name = "MODEL.json")]
    output: PathBuf,
}

pub fn fit(a: &FitArgs) -> Result<(), CliError> {
    let params = a.data.params()?;
    let dataset = a.data.load()?;
    let model = ProPrimos::fit(&dataset, &params, a.components)?.with_noise(a.noise)?;
    write_text(&a.output, &model_to_json(&model))?;
    eprintln!(
        "primos: {} demonstrations, {} DoFs, {} components explain {:.2}% of the weight variance → {}",
        dataset.len(),
        dataset.dof_count(),
        a.components,
        100.0 * model.explained_variance(),
        a.output.display()
    );
    Ok(())
}

#[derive(Args, Debug)]
pub struct SampleArgs {
    /// A model written by `primos fit`.
    #[arg(value_name = "MODEL.json")]
    model: PathBuf,
    /// Draw this many random trajectories from N(μ_α, Σ_α).
    #[arg(long, value_name = "N", conflicts_with = "alpha")]
    count: Option<usize>,
    /// One trajectory for this α (one comma-separated value per component).
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    alpha: Option<Vec<f64>>,
    /// Condition on a via-point first: "z=PHASE,DOF=VALUE,…[,var=V]" with the phase in [0, 1]
    /// and the variance V (default 1e-6). Repeat for several via-points.
    #[arg(long, value_name = "SPEC", conflicts_with = "alpha")]
    via: Vec<String>,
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
}

pub fn sample(a: &SampleArgs) -> Result<(), CliError> {
    let src = crate::io::files::read_source(&a.model)?;
    let model = parse_model(&src.file, &src.bytes)?;
    let vias = a
        .via
        .iter()
        .map(|s| parse_via(s, model.dofs()))
        .collect::<Result<Vec<_>, _>>()?;
    let out = sample_trajectories(
        &model,
        &SampleRequest {
            steps: a.steps,
            duration: a.duration,
            vias,
            alpha: a.alpha.clone(),
            count: a.count,
            seed: a.seed,
        },
    )?;
    write_text(&a.output, &trajectories_to_json(&out))?;
    Ok(())
}
