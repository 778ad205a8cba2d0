//! `primos figures`: the paper's other figures of a dataset — the variance figure (mean ± 2σ of
//! chosen DoFs for Pro-PriMos with a few principal movements against the full ProMP) and the
//! samples comparison (the ProMP's samples beside Pro-PriMos', their range and how many leave
//! the demonstrations' envelope) — as JSON and SVG/PNG.

use std::path::PathBuf;

use clap::Args;
use nalgebra::DMatrix;
use serde::Serialize;

use super::CliError;
use super::options::data::DataArgs;
use crate::io::files::{Inputs, write_bytes, write_text};
use crate::math::bands::{Band, Method, Models, Sampled, sample_methods, variance_bands};

#[derive(Args, Debug)]
pub struct FiguresArgs {
    #[command(flatten)]
    data: DataArgs,
    /// Folder for variance.json/.svg/.png and samples.json/.svg/.png (created if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// DoFs to draw (names). Default: the two whose movements vary most across the
    /// demonstrations (the largest mean σ of the ProMP).
    #[arg(long, value_name = "LIST", value_delimiter = ',', value_parser = super::args::parse_name)]
    dofs: Option<Vec<String>>,
    /// Principal movements n_c of the Pro-PriMos models (each beside the ProMP).
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_values_t = [2usize, 5])]
    components: Vec<usize>,
    /// Samples drawn from each model (the paper's Table I: 40).
    #[arg(long, value_name = "N", default_value_t = 40, value_parser = super::args::parse_count)]
    samples: usize,
    /// Seed of each model's generator (xoshiro256** seeded by SplitMix64).
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// Steps of the phase grid 0…1 the figures are drawn on.
    #[arg(long, value_name = "T", default_value_t = 200)]
    steps: usize,
}

#[derive(Serialize)]
struct BandDoc {
    name: String,
    components: Option<usize>,
    /// Values the covariance is encoded with: (n·d)² for the ProMP, n_c² for Pro-PriMos.
    covariance_values: usize,
    /// Per step, one value per drawn DoF.
    mean: Vec<Vec<f64>>,
    std: Vec<Vec<f64>>,
}

#[derive(Serialize)]
struct VarianceDoc {
    format: &'static str,
    dofs: Vec<String>,
    phase: Vec<f64>,
    bands: Vec<BandDoc>,
}

#[derive(Serialize)]
struct SpreadDoc {
    name: String,
    components: Option<usize>,
    /// Per DoF (every DoF of the data, by name): highest minus lowest value over the samples.
    range: Vec<f64>,
    /// Per DoF: the share of samples that leave the envelope at some step.
    outside: Vec<f64>,
    /// The share of samples that leave it in some DoF.
    outside_any: f64,
    /// The samples of the drawn DoFs: per sample, per step, one value per drawn DoF.
    trajectories: Vec<Vec<Vec<f64>>>,
}

#[derive(Serialize)]
struct SamplesDoc {
    format: &'static str,
    count: usize,
    seed: u64,
    dofs: Vec<String>,
    /// Every DoF of the data, the order of `range` and `outside`.
    all_dofs: Vec<String>,
    /// The demonstrations' range per DoF.
    demonstrations_range: Vec<f64>,
    phase: Vec<f64>,
    /// The envelope of the drawn DoFs: per step, one value per drawn DoF.
    envelope_min: Vec<Vec<f64>>,
    envelope_max: Vec<Vec<f64>>,
    methods: Vec<SpreadDoc>,
}

/// Rows of the chosen columns of a steps × DoFs matrix.
fn rows(m: &DMatrix<f64>, columns: &[usize]) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|k| columns.iter().map(|&j| m[(k, j)]).collect())
        .collect()
}

fn components_of(m: Method) -> Option<usize> {
    match m {
        Method::ProMp => None,
        Method::ProPrimos(k) => Some(k),
    }
}

/// The DoFs to draw: the named ones, or the two whose ProMP σ is largest on average.
fn chosen(
    names: &[String],
    asked: Option<&[String]>,
    promp: &Band,
) -> Result<Vec<usize>, CliError> {
    if let Some(asked) = asked {
        return asked
            .iter()
            .map(|a| {
                names.iter().position(|n| n == a).ok_or_else(|| {
                    CliError::Usage(format!(
                        "--dofs names '{a}', which is not a DoF here (DoFs: {})",
                        names.join(", ")
                    ))
                })
            })
            .collect();
    }
    let mut by_spread: Vec<(usize, f64)> = (0..names.len())
        .map(|j| (j, promp.std.column(j).mean()))
        .collect();
    by_spread.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    Ok(by_spread.into_iter().take(2).map(|(j, _)| j).collect())
}

/// The files `figures` writes into its folder.
const FIGURES_FILES: [&str; 6] = [
    "variance.json",
    "samples.json",
    "variance.svg",
    "variance.png",
    "samples.svg",
    "samples.png",
];

pub fn run(a: &FiguresArgs) -> Result<(), CliError> {
    let data = a.data.resolve()?;
    let params = &data.params;
    if a.steps < 2 {
        return Err(CliError::Usage("--steps must be at least 2".into()));
    }
    if a.components.is_empty() || a.components.contains(&0) {
        return Err(CliError::Usage(
            "--components needs counts of at least 1".into(),
        ));
    }
    crate::math::trajectory::check_size(&[(a.steps, "step", "steps")])?;
    data.refuse_output_folder(&a.out)?;
    let inputs = Inputs::new();
    let dataset = data.load(&inputs)?;
    // none of the files it will write may be one it read
    let outputs: Vec<std::path::PathBuf> = FIGURES_FILES.iter().map(|f| a.out.join(f)).collect();
    inputs.refuse_as_outputs(outputs.iter().map(|p| p.as_path()))?;
    let grid = crate::math::basis::uniform_phases(a.steps);
    let names = dataset.dofs().to_vec();
    let weight_dim = params.basis() * names.len();
    let models = Models::fit(&dataset, params, &a.components)?;
    let bands = variance_bands(&models, &grid)?;
    let dofs = chosen(&names, a.dofs.as_deref(), &bands[0])?;
    let drawn: Vec<String> = dofs.iter().map(|&j| names[j].clone()).collect();
    let (envelope, sampled) = sample_methods(&models, &dataset, &grid, a.samples, a.seed)?;

    crate::io::files::create_output_dir(&a.out)?;
    let variance = VarianceDoc {
        format: "primos.variance",
        dofs: drawn.clone(),
        phase: grid.clone(),
        bands: bands
            .iter()
            .map(|b| BandDoc {
                name: b.method.name(),
                components: components_of(b.method),
                covariance_values: b.method.covariance_values(weight_dim),
                mean: rows(&b.mean, &dofs),
                std: rows(&b.std, &dofs),
            })
            .collect(),
    };
    write_text(
        &a.out.join("variance.json"),
        &crate::io::to_json("variance figure", &variance, true)?,
        &inputs,
    )?;
    let demo_spread = demonstrations_range(&dataset);
    let samples = SamplesDoc {
        format: "primos.samples",
        count: a.samples,
        seed: a.seed,
        dofs: drawn.clone(),
        all_dofs: names.clone(),
        demonstrations_range: demo_spread,
        phase: grid.clone(),
        envelope_min: rows(&envelope.min, &dofs),
        envelope_max: rows(&envelope.max, &dofs),
        methods: sampled.iter().map(|s| spread_doc(s, &dofs)).collect(),
    };
    write_text(
        &a.out.join("samples.json"),
        &crate::io::to_json("samples comparison", &samples, true)?,
        &inputs,
    )?;
    for ext in ["svg", "png"] {
        let file = a.out.join(format!("variance.{ext}"));
        let bytes = super::plot_bands::variance(&file, &grid, &drawn, &dofs, &bands)?;
        write_bytes(&file, &bytes, &inputs)?;
        let file = a.out.join(format!("samples.{ext}"));
        let bytes = super::plot_bands::samples(&file, &grid, &drawn, &dofs, &envelope, &sampled)?;
        write_bytes(&file, &bytes, &inputs)?;
    }
    eprintln!(
        "primos: wrote variance.json/.svg/.png and samples.json/.svg/.png to {}",
        a.out.display()
    );
    for s in &sampled {
        eprintln!(
            "primos: {}: {:.0} % of {} samples leave the demonstrations' envelope",
            s.method.name(),
            100.0 * s.spread.outside_any,
            a.samples
        );
    }
    Ok(())
}

fn spread_doc(s: &Sampled, dofs: &[usize]) -> SpreadDoc {
    SpreadDoc {
        name: s.method.name(),
        components: components_of(s.method),
        range: s.spread.range.clone(),
        outside: s.spread.outside.clone(),
        outside_any: s.spread.outside_any,
        trajectories: s.trajectories.iter().map(|q| rows(q, dofs)).collect(),
    }
}

/// Highest minus lowest recorded value per DoF.
fn demonstrations_range(dataset: &crate::math::Dataset) -> Vec<f64> {
    (0..dataset.dof_count())
        .map(|j| {
            let (lo, hi) =
                dataset
                    .demos()
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| {
                        let c = d.q().column(j);
                        (lo.min(c.min()), hi.max(c.max()))
                    });
            hi - lo
        })
        .collect()
}
