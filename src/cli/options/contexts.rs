//! The command line's contexts (SPEC §13): where `fit` and `eval --context-loo` find them
//! (`contexts.csv` beside the data, `--contexts`, `--context-columns`), `--context-ridge`, and
//! `sample --context "c0=…,…"` / `--context-from FILE --row NAME`.

use std::path::PathBuf;

use clap::Args;
use nalgebra::DMatrix;

use crate::cli::CliError;
use crate::io::files::Inputs;
use crate::math::Dataset;
use crate::math::fit::context::ContextModel;

/// A context ridge ρ: a finite number > 0.
pub fn parse_ridge(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("{s:?} is not a finite number > 0")),
    }
}

/// Where the demonstrations' contexts come from, and the ridge.
#[derive(Args, Debug, Clone, Default)]
pub struct ContextArgs {
    /// The demonstrations' contexts: a CSV file with a `demo` column (each demonstration's name)
    /// and numeric columns. Default: the contexts.csv beside the data, when there is one.
    #[arg(long, value_name = "FILE.csv")]
    contexts: Option<PathBuf>,
    /// Use only these context columns (comma-separated names).
    #[arg(long, value_name = "LIST", value_delimiter = ',', value_parser = crate::cli::args::parse_name)]
    context_columns: Option<Vec<String>>,
    /// The ridge ρ of the context regression. Default: chosen from 1e-4, 1e-3, …, 1e4 by
    /// leave-one-out.
    #[arg(long, value_name = "RHO", value_parser = parse_ridge)]
    context_ridge: Option<f64>,
    /// Leave the contexts out even when a contexts.csv is beside the data.
    #[arg(long, conflicts_with_all = ["contexts", "context_columns", "context_ridge"])]
    no_contexts: bool,
}

/// The contexts of a dataset: the file they came from, the column names and a row per
/// demonstration (in the dataset's order).
pub struct DatasetContexts {
    pub file: PathBuf,
    pub names: Vec<String>,
    pub values: DMatrix<f64>,
}

impl ContextArgs {
    pub fn ridge(&self) -> Option<f64> {
        self.context_ridge
    }

    /// The contexts of `dataset`, read from `data`: `None` when there are none and they are not
    /// `required` (an error naming what to give when they are, or when a context option is
    /// given without them).
    pub fn for_dataset(
        &self,
        data: &[PathBuf],
        dataset: &Dataset,
        required: Option<&str>,
        inputs: &Inputs,
    ) -> Result<Option<DatasetContexts>, CliError> {
        if self.no_contexts {
            return match required {
                Some(what) => Err(CliError::Usage(format!(
                    "{what} needs the demonstrations' contexts: leave out --no-contexts"
                ))),
                None => Ok(None),
            };
        }
        let file = self
            .contexts
            .clone()
            .or_else(|| crate::io::files::contexts_beside(data));
        let Some(file) = file else {
            let option = match (&self.context_columns, self.context_ridge, required) {
                (Some(_), _, _) => "--context-columns",
                (_, Some(_), _) => "--context-ridge",
                (_, _, Some(what)) => what,
                _ => return Ok(None),
            };
            return Err(CliError::Usage(format!(
                "{option} needs the demonstrations' contexts, and there is no contexts.csv beside \
                 the data: give --contexts FILE.csv"
            )));
        };
        let contexts = crate::io::files::read_contexts(&file, inputs)?;
        let demos: Vec<&str> = dataset.demos().iter().map(|d| d.name()).collect();
        let (names, values) = contexts.for_demos(&demos, self.context_columns.as_deref())?;
        Ok(Some(DatasetContexts {
            file,
            names,
            values,
        }))
    }
}

/// `--context "c0=V,c1=V,…"`: a value for every column the model kept (columns it dropped may be
/// given and are passed over), in the model's column order.
pub fn parse_context(spec: &str, model: &ContextModel) -> Result<Vec<f64>, CliError> {
    let usage = |what: String| {
        CliError::Usage(format!(
            "--context \"{spec}\": {what} (expected \"{}\")",
            model
                .kept
                .iter()
                .map(|k| format!("{k}=VALUE"))
                .collect::<Vec<_>>()
                .join(",")
        ))
    };
    let mut names = Vec::new();
    let mut values = Vec::new();
    for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let Some((key, value)) = part.split_once('=') else {
            return Err(usage(format!("'{part}' is not COLUMN=VALUE")));
        };
        let (key, value) = (key.trim(), value.trim());
        let Some(number) = value.parse::<f64>().ok().filter(|v| v.is_finite()) else {
            return Err(usage(format!("'{value}' is not a finite number")));
        };
        if !model.kept.iter().chain(&model.dropped).any(|k| k == key) {
            return Err(usage(format!(
                "the model has no context column '{key}' (its columns: {})",
                crate::io::error::name_list(model.kept.iter().map(String::as_str))
            )));
        }
        if names.iter().any(|n| n == key) {
            return Err(usage(format!("'{key}' is given twice")));
        }
        names.push(key.to_string());
        values.push(number);
    }
    model
        .values_for(&names, &values)
        .map_err(|missing| usage(format!("the column '{missing}' has no value")))
}

/// `--context-from FILE --row NAME`: the row of a contexts file, for the model's kept columns.
pub fn context_from(
    file: &std::path::Path,
    row: &str,
    model: &ContextModel,
    inputs: &Inputs,
) -> Result<Vec<f64>, CliError> {
    let contexts = crate::io::files::read_contexts(file, inputs)?;
    let Some((_, values, _)) = contexts.rows.iter().find(|r| r.0 == row) else {
        return Err(CliError::Usage(format!(
            "--row {row}: {} has no row for a demonstration of that name",
            file.display()
        )));
    };
    model
        .values_for(&contexts.columns, values)
        .map_err(|missing| {
            CliError::Usage(format!(
                "--context-from {}: it has no column '{missing}', which the model needs",
                file.display()
            ))
        })
}
