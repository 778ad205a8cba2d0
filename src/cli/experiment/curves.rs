//! The experiment's leave-one-out curves beyond the reconstruction's (SPEC §13): a new
//! demonstration predicted from its context, and completed from its beginning.

use super::ExperimentArgs;
use crate::cli::CliError;
use crate::cli::options::data::Data;
use crate::io::files::Inputs;
use crate::math::context_loo::ContextLooRow;
use crate::math::evaluation::Evaluation;
use crate::math::predict_loo::PredictLooRow;

/// The context leave-one-out of every n_c on the curve, when the data have contexts (and the
/// leave-one-out is not skipped).
pub(super) fn context_curve(
    a: &ExperimentArgs,
    data: &Data,
    dataset: &crate::math::Dataset,
    report: &Evaluation,
    inputs: &Inputs,
) -> Result<Option<Vec<ContextLooRow>>, CliError> {
    if a.no_loo {
        return Ok(None);
    }
    let Some(c) = a.contexts.for_dataset(&data.paths, dataset, None, inputs)? else {
        return Ok(None);
    };
    eprintln!(
        "primos: the context leave-one-out on {} ({} columns)",
        c.file.display(),
        c.names.len()
    );
    let promp = crate::math::ProMp::fit(dataset, &data.params)?;
    let components: Vec<usize> = report.primos.iter().map(|r| r.components).collect();
    let table = crate::math::context_loo::ContextTable {
        names: &c.names,
        values: &c.values,
    };
    Ok(Some(crate::math::context_loo::context_loo(
        dataset,
        &promp,
        table,
        &components,
        a.contexts.ridge(),
    )?))
}

/// The prediction leave-one-out (eval --predict-loo) of the n_c of --predict-components on
/// the curve and every F of --predict-fractions, unless the leave-one-out is skipped.
pub(super) fn prediction_curve(
    a: &ExperimentArgs,
    dataset: &crate::math::Dataset,
    params: &crate::math::FitParams,
    report: &Evaluation,
) -> Result<Option<Vec<PredictLooRow>>, CliError> {
    let components: Vec<usize> = a
        .predict_components
        .iter()
        .copied()
        .filter(|&nc| report.primos.iter().any(|r| r.components == nc))
        .collect();
    if a.no_loo || dataset.len() < 2 || components.is_empty() || a.predict_fractions.is_empty() {
        return Ok(None);
    }
    eprintln!(
        "primos: the prediction leave-one-out (n_c {:?}, F {:?})",
        components, a.predict_fractions
    );
    let promp = crate::math::ProMp::fit(dataset, params)?;
    // a set whose takes differ too much in length for the grid is said, and the rest drawn
    match crate::math::predict_loo::predict_loo(
        dataset,
        &promp,
        &components,
        &a.predict_fractions,
        crate::math::prediction::DEFAULT_NOISE,
    ) {
        Ok(rows) => Ok(Some(rows)),
        Err(e) => {
            eprintln!("primos: warning: no prediction curve: {e}");
            Ok(None)
        }
    }
}
