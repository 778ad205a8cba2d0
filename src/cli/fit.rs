//! `primos fit`: a Pro-PriMos model of a dataset, written as JSON (SPEC §9).

use std::path::PathBuf;

use clap::Args;

use super::CliError;
use super::options::contexts::ContextArgs;
use super::options::data::DataArgs;
use crate::io::files::{Inputs, write_text};
use crate::io::model_to_json;
use crate::math::ProPrimos;

/// Default number of components of `fit`.
pub const DEFAULT_FIT_COMPONENTS: usize = 5;

#[derive(Args, Debug)]
pub struct FitArgs {
    #[command(flatten)]
    data: DataArgs,
    #[command(flatten)]
    contexts: ContextArgs,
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

pub fn run(a: &FitArgs) -> Result<(), CliError> {
    let data = a.data.resolve()?;
    data.refuse_overwriting(&a.output)?;
    let inputs = Inputs::new();
    let dataset = data.load(&inputs)?;
    let contexts = a
        .contexts
        .for_dataset(&data.paths, &dataset, None, &inputs)?;
    let model = match &contexts {
        None => ProPrimos::fit(&dataset, &data.params, a.components)?,
        Some(c) => ProPrimos::fit_with_contexts(
            &dataset,
            &data.params,
            a.components,
            &c.names,
            &c.values,
            a.contexts.ridge(),
        )?,
    }
    .with_noise(a.noise)?;
    // the units the data were recorded in travel with the model, to whatever meets a robot
    let recorded = data.recorded_units(&dataset, &inputs);
    let model = match recorded {
        Some((units, note)) => {
            eprintln!("primos: {note}");
            model.with_units(Some(units))?
        }
        None => model,
    };
    write_text(&a.output, &model_to_json(&model)?, &inputs)?;
    if let (Some(c), Some(cm)) = (&contexts, model.context()) {
        let dropped = match cm.dropped.is_empty() {
            true => String::new(),
            false => format!(
                "; dropped as constant: {}",
                crate::io::error::name_list(cm.dropped.iter().map(String::as_str))
            ),
        };
        eprintln!(
            "primos: contexts from {}: {}{dropped}; ρ = {} ({})",
            c.file.display(),
            crate::io::error::name_list(cm.kept.iter().map(String::as_str)),
            cm.ridge,
            if cm.loo.is_empty() {
                "given"
            } else {
                "chosen by leave-one-out"
            }
        );
    }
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
