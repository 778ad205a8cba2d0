//! `primos sample`: trajectories from a model — the mean, a given α or seeded samples, through
//! via-points, on any time grid.

use std::path::PathBuf;

use clap::Args;

use super::CliError;
use super::args::parse_via;
use crate::io::files::write_text;
use crate::io::{SampleRequest, parse_model, sample_trajectories, trajectories_to_json};

/// Default number of time steps of `sample`.
pub const DEFAULT_STEPS: usize = 100;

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

pub fn run(a: &SampleArgs) -> Result<(), CliError> {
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
    write_text(&a.output, &trajectories_to_json(&out)?)?;
    Ok(())
}
