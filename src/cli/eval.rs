//! `primos eval`: the reconstruction error (NRMSE) of ProMP, PriMos and CPCA on a dataset.

use clap::Args;

use serde::Serialize;

use super::CliError;
use super::options::contexts::{ContextArgs, parse_ridge};
use super::options::data::{Data, DataArgs, NrmseArg, PrepArgs};
use crate::io::files::Inputs;
use crate::math::evaluation::{
    EvalRequest, Evaluation, PerDemoReport, comparison, per_demo_report, report,
};

#[derive(Args, Debug)]
pub struct EvalArgs {
    #[command(flatten)]
    data: DataArgs,
    /// Also how well the task's context predicts a new demonstration (SPEC §13): per n_c, fold
    /// i refits everything on the others and predicts demonstration i from its context alone,
    /// beside the same folds' mean movement ("context_loo").
    #[arg(long)]
    context_loo: bool,
    #[command(flatten)]
    contexts: ContextArgs,
    /// Also how well a new demonstration's beginning predicts the rest (SPEC §13): per n_c and
    /// fraction F, fold i refits on the others, observes the first ⌈F·T_i⌉ frames of i,
    /// estimates the duration and predicts the rest ("predict_loo").
    #[arg(long, value_name = "F[,F…]", value_delimiter = ',', value_parser = super::args::parse_finite)]
    predict_loo: Option<Vec<f64>>,
    /// σ² of the observed frames in --predict-loo (default 1e-4).
    #[arg(long, value_name = "V", requires = "predict_loo", value_parser = parse_ridge)]
    noise: Option<f64>,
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
    /// One basis width h for every CPCA basis size instead of the default rule h(n) of each n
    /// (SPEC §6); written as "cpca_width" in the output.
    #[arg(long, value_name = "H", requires = "cpca_latent")]
    cpca_width: Option<f64>,
    /// How errors become an NRMSE: pooled (SPEC §7: RMSE over every entry / std of every entry)
    /// or per-dof (the mean over the DoFs that vary of RMSE_j / std_j).
    #[arg(long, value_name = "HOW", default_value = "pooled")]
    nrmse: NrmseArg,
    /// Also the least pooled NRMSE any model of n_c shared principal movements can reach in
    /// reconstructing these data (training, not leave-one-out), whatever its basis: the
    /// truncated SVD of the takes on one phase grid (Eckart–Young), as "bound" in every PriMos row.
    #[arg(long)]
    bound: bool,
    /// Phases of the bound's common grid (with --bound), 2 to 100 000: every take resampled to
    /// them. Default: the takes as recorded when they all share their phases (the bound is then
    /// exact), else as many phases as the longest take has frames, every take resampled and
    /// weighted by its own frame count.
    #[arg(long, value_name = "N", requires = "bound", value_parser = clap::value_parser!(u32).range(2..=100_000))]
    bound_grid: Option<u32>,
    #[command(flatten)]
    prep: PrepArgs,
    /// Add the demonstration inspector's table: per demonstration its training and held-out
    /// error, outlier score and flag, Mahalanobis distance and α (see the README).
    #[arg(long)]
    per_demo: bool,
    /// Principal movements n_c of the --per-demo table (capped at the rank).
    #[arg(long, value_name = "K", default_value_t = crate::math::inspect::DEFAULT_COMPONENTS, requires = "per_demo", value_parser = super::args::parse_count)]
    per_demo_components: usize,
}

#[derive(Serialize)]
struct EvalDoc<'a> {
    #[serde(flatten)]
    evaluation: &'a Evaluation,
    #[serde(flatten)]
    per_demo: Option<PerDemoReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    context_loo: Option<Vec<crate::math::evaluate::context_loo::ContextLooRow>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    predict_loo: Option<Vec<crate::math::predict_loo::PredictLooRow>>,
}

pub fn run(a: &EvalArgs) -> Result<(), CliError> {
    let data = a.data.resolve()?;
    let prep = a.prep.resolve()?;
    let params = &data.params;
    let request = EvalRequest {
        components: a.components.clone(),
        loo: a.loo,
        cpca: a.cpca_latent.clone().zip(a.cpca_basis.clone()),
        cpca_width: a.cpca_width,
        normalisation: a.nrmse.into(),
        bound: a.bound,
        bound_grid: a.bound_grid.map(|g| g as usize),
    };
    let inputs = Inputs::new();
    let dataset = prep.apply(data.load(&inputs)?)?;
    let mut job = comparison(&dataset, params, &request)?;
    job.run_to_end()?;
    let report = report(&job, request.cpca_width);
    drop(job);
    let per_demo = match a.per_demo {
        true => Some(per_demo_report(&dataset, params, a.per_demo_components)?),
        false => None,
    };
    let context_loo = match a.context_loo {
        true => Some(context_loo(
            a,
            &data,
            &dataset,
            &inputs,
            &report
                .primos
                .iter()
                .map(|r| r.components)
                .collect::<Vec<_>>(),
        )?),
        false => None,
    };
    let predict_loo = match &a.predict_loo {
        Some(fractions) => {
            let components: Vec<usize> = report.primos.iter().map(|r| r.components).collect();
            let promp = crate::math::ProMp::fit(&dataset, params)?;
            Some(crate::math::predict_loo::predict_loo(
                &dataset,
                &promp,
                &components,
                fractions,
                a.noise.unwrap_or(crate::math::prediction::DEFAULT_NOISE),
            )?)
        }
        None => None,
    };
    let doc = EvalDoc {
        evaluation: &report,
        per_demo,
        context_loo,
        predict_loo,
    };
    super::print_stdout(&crate::io::to_json("evaluation", &doc, true)?)
}

/// `--context-loo` over the n_c's of the evaluation.
fn context_loo(
    a: &EvalArgs,
    data: &Data,
    dataset: &crate::math::Dataset,
    inputs: &Inputs,
    components: &[usize],
) -> Result<Vec<crate::math::evaluate::context_loo::ContextLooRow>, CliError> {
    use crate::math::evaluate::context_loo::{ContextTable, context_loo};
    let Some(c) = a
        .contexts
        .for_dataset(&data.paths, dataset, Some("--context-loo"), inputs)?
    else {
        return Err(CliError::Usage(
            "--context-loo needs the demonstrations' contexts".into(),
        ));
    };
    let promp = crate::math::ProMp::fit(dataset, &data.params)?;
    let table = ContextTable {
        names: &c.names,
        values: &c.values,
    };
    Ok(context_loo(
        dataset,
        &promp,
        table,
        components,
        a.contexts.ridge(),
    )?)
}
