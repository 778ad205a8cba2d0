//! `primos experiment`: the paper's comparison (Fig. 3) on a dataset — PriMos against a full
//! CPCA (k, n) grid, the leave-one-out curve and the ProMP — as JSON and SVG/PNG plots.

mod curves;

use std::path::PathBuf;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

use super::CliError;
use super::options::contexts::ContextArgs;
use super::options::data::{DataArgs, NrmseArg, PrepArgs};
use super::plot::{self, Curve};
use super::reference::{Comparison, Reference};
use crate::io::files::{Inputs, write_bytes, write_text};
use crate::math::context_loo::ContextLooRow;
use crate::math::evaluation::{
    EvalRequest, Evaluation, PerDemoReport, comparison, per_demo_report, report,
};
use crate::math::predict_loo::PredictLooRow;

pub use crate::math::analysis::DEFAULT_CPCA_BASES;

#[derive(Args, Debug)]
pub struct ExperimentArgs {
    #[command(flatten)]
    data: DataArgs,
    /// Folder for experiment.json, fig3.svg/.png and components.svg/.png (created if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Largest number of principal movements on the curve. Default: min(n·d, 30).
    #[arg(long, value_name = "K", value_parser = super::args::parse_count)]
    max_components: Option<usize>,
    /// CPCA latent dimensions k of the grid. Default: every k from 1 to d.
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    cpca_latent: Option<Vec<usize>>,
    /// CPCA basis sizes n of the grid. Default: 2,3,4,5,6,8,10,12,15,20,25,30.
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    cpca_basis: Option<Vec<usize>>,
    /// One basis width h for every CPCA basis size instead of the default rule h(n) of each n
    /// (SPEC §6); written as "cpca_width" in the output.
    #[arg(long, value_name = "H")]
    cpca_width: Option<f64>,
    /// How errors become an NRMSE: pooled (SPEC §7: RMSE over every entry / std of every entry)
    /// or per-dof (the mean over the DoFs that vary of RMSE_j / std_j).
    #[arg(long, value_name = "HOW", default_value = "pooled")]
    nrmse: NrmseArg,
    #[command(flatten)]
    prep: PrepArgs,
    /// Also the least pooled NRMSE any model of n_c shared principal movements can reach on
    /// these data (see eval --bound): "bound" in every PriMos row, a purple curve in both plots.
    #[arg(long)]
    bound: bool,
    /// Phases of the bound's common grid (with --bound), 2 to 100 000: every take resampled to
    /// them. Default: the takes as recorded when they all share their phases (the bound is then
    /// exact), else as many phases as the longest take has frames, every take resampled and
    /// weighted by its own frame count.
    #[arg(long, value_name = "N", requires = "bound", value_parser = clap::value_parser!(u32).range(2..=100_000))]
    bound_grid: Option<u32>,
    /// Skip the leave-one-out curve.
    #[arg(long)]
    no_loo: bool,
    /// A published figure to compare with: its points are drawn over fig3 and experiment.json
    /// gets a "reference" table (the parameters each method needs for the same NRMSEs, there
    /// and here). paper-fig3b: the paper's Fig. 3(b), MoCap subject #143.
    #[arg(long, value_name = "NAME")]
    reference: Option<Reference>,
    /// Draw fig3 on the axes of the paper's Fig. 3(b) — NRMSE from 1 to 0.01 (log, reversed),
    /// 0 to 125 parameters (linear) — cutting off what lies beyond, as the paper does. Default:
    /// axes that show every point, parameters on a log axis.
    #[arg(long)]
    paper_axes: bool,
    /// Principal movements n_c of the per-demonstration table (capped at the rank).
    #[arg(long, value_name = "K", default_value_t = crate::math::inspect::DEFAULT_COMPONENTS, value_parser = super::args::parse_count)]
    per_demo_components: usize,
    /// With contexts (a contexts.csv beside the data, or --contexts): the context leave-one-out
    /// curve too (eval --context-loo), unless --no-loo.
    #[command(flatten)]
    contexts: ContextArgs,
    /// Fractions F of the prediction curve (eval --predict-loo): a new demonstration completed
    /// from its first F (prediction.svg/png, "predict_loo"), unless --no-loo.
    #[arg(long, value_name = "F[,F…]", value_delimiter = ',', default_value = "0.2,0.4,0.6,0.8", value_parser = super::args::parse_finite)]
    predict_fractions: Vec<f64>,
    /// n_c of the prediction curve (those above the curve's largest left out).
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_value = "1,3,5", value_parser = super::args::parse_count)]
    predict_components: Vec<usize>,
}

/// One point of a Pareto front: the fewest parameters reaching an NRMSE.
#[derive(Debug, Clone, Serialize)]
struct FrontPoint {
    params: usize,
    nrmse: f64,
}

#[derive(Serialize)]
struct ExperimentDoc<'a> {
    /// "primos.experiment": what the file is, when it lands among demonstrations.
    format: &'static str,
    evaluation: &'a Evaluation,
    /// CPCA points that no other grid point beats with as few parameters.
    cpca_front: Vec<FrontPoint>,
    /// The published figure's points next to this experiment's (with --reference).
    #[serde(skip_serializing_if = "Option::is_none")]
    reference: Option<Comparison>,
    /// The demonstration inspector's table.
    #[serde(flatten)]
    per_demo: &'a PerDemoReport,
    /// A new demonstration predicted from its context (SPEC §13), per n_c.
    #[serde(skip_serializing_if = "Option::is_none")]
    context_loo: Option<Vec<ContextLooRow>>,
    /// A new demonstration completed from its beginning (SPEC §13), per n_c and F.
    #[serde(skip_serializing_if = "Option::is_none")]
    predict_loo: Option<Vec<PredictLooRow>>,
}

/// The Pareto front of [`crate::math::analysis::front`], as serialized points.
fn front(points: impl IntoIterator<Item = (usize, f64)>) -> Vec<FrontPoint> {
    crate::math::analysis::front(points)
        .into_iter()
        .map(|(params, nrmse)| FrontPoint { params, nrmse })
        .collect()
}

/// The files `experiment` writes into its folder.
const EXPERIMENT_FILES: [&str; 7] = [
    "experiment.json",
    "fig3.svg",
    "fig3.png",
    "components.svg",
    "components.png",
    "prediction.svg",
    "prediction.png",
];

pub fn run(a: &ExperimentArgs) -> Result<(), CliError> {
    let data = a.data.resolve()?;
    let prep = a.prep.resolve()?;
    data.refuse_output_folder(&a.out)?;
    let inputs = Inputs::new();
    let dataset = data.load(&inputs)?;
    // none of the files it will write may be one it read
    let outputs: Vec<PathBuf> = EXPERIMENT_FILES.iter().map(|f| a.out.join(f)).collect();
    inputs.refuse_as_outputs(outputs.iter().map(PathBuf::as_path))?;
    let dataset = prep.apply(dataset)?;
    let params = &data.params;
    let (report, per_demo) = compare(a, &dataset, params)?;
    let context_loo = curves::context_curve(a, &data, &dataset, &report, &inputs)?;
    let predict_loo = curves::prediction_curve(a, &dataset, params, &report)?;

    crate::io::files::create_output_dir(&a.out)?;
    let cpca_front = front(report.cpca.iter().map(|r| (r.params, r.nrmse)));
    let primos: Vec<(usize, f64)> = report.primos.iter().map(|r| (r.params, r.nrmse)).collect();
    let comparison = a.reference.map(|r| {
        let cpca: Vec<(usize, f64)> = cpca_front.iter().map(|p| (p.params, p.nrmse)).collect();
        super::reference::compare(r, &primos, &cpca)
    });
    let doc = ExperimentDoc {
        format: "primos.experiment",
        evaluation: &report,
        cpca_front: cpca_front.clone(),
        reference: comparison,
        per_demo: &per_demo,
        context_loo,
        predict_loo,
    };
    write_text(
        &a.out.join("experiment.json"),
        &crate::io::to_json("experiment report", &doc, true)?,
        &inputs,
    )?;
    let figures = Figures {
        report: &report,
        cpca_front,
        primos: &primos,
        context_loo: doc.context_loo.as_deref(),
    };
    write_figures(a, &figures, &inputs)?;
    if let Some(rows) = &doc.predict_loo {
        let title = format!("{} demonstrations, {} DoFs", report.demos, report.dofs);
        for ext in ["svg", "png"] {
            let file = a.out.join(format!("prediction.{ext}"));
            let bytes = super::plot_prediction::prediction_vs_fraction(&file, &title, rows)?;
            write_bytes(&file, &bytes, &inputs)?;
        }
    }
    eprintln!(
        "primos: wrote experiment.json, fig3.svg/.png, components.svg/.png{} to {}",
        match doc.predict_loo {
            Some(_) => " and prediction.svg/.png",
            None => "",
        },
        a.out.display()
    );
    eprintln!("primos: {}", outlier_summary(&per_demo));
    Ok(())
}

/// Steps of a kind (held-out demonstrations, CPCA basis sizes) run together, in parallel,
/// between two updates of the progress bar.
const STEPS_AT_ONCE: usize = 16;

/// The comparison — the same job the editor's analysis steps through, here driven to its end
/// with a progress bar — and the demonstration inspector's table.
fn compare(
    a: &ExperimentArgs,
    dataset: &crate::math::Dataset,
    params: &crate::math::FitParams,
) -> Result<(Evaluation, PerDemoReport), CliError> {
    let d = dataset.dof_count();
    let dim = params.basis() * d;
    let k_max = a.max_components.unwrap_or(dim.min(30)).min(dim).max(1);
    let request = EvalRequest {
        components: Some((1..=k_max).collect()),
        loo: !a.no_loo && dataset.len() >= 2,
        cpca: Some((
            a.cpca_latent.clone().unwrap_or_else(|| (1..=d).collect()),
            a.cpca_basis
                .clone()
                .unwrap_or_else(|| DEFAULT_CPCA_BASES.to_vec()),
        )),
        cpca_width: a.cpca_width,
        normalisation: a.nrmse.into(),
        bound: a.bound,
        bound_grid: a.bound_grid.map(|g| g as usize),
    };
    // checked before the long evaluation starts
    let mut job = comparison(dataset, params, &request)?;
    let bar = ProgressBar::new(job.total_steps() as u64 + 1);
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{elapsed}] {bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    while !job.is_done() {
        bar.set_message(job.next_step_label());
        bar.inc(job.advance(STEPS_AT_ONCE)? as u64);
    }
    let mut evaluation = report(&job, a.cpca_width);
    evaluation.cpca.sort_by_key(|r| (r.latent, r.basis));
    bar.set_message("per-demonstration errors");
    let per_demo = per_demo_report(dataset, params, a.per_demo_components)?;
    bar.finish_and_clear();
    Ok((evaluation, per_demo))
}

/// What the experiment's figures draw.
struct Figures<'a> {
    report: &'a Evaluation,
    cpca_front: Vec<FrontPoint>,
    primos: &'a [(usize, f64)],
    context_loo: Option<&'a [ContextLooRow]>,
}

/// fig3 (NRMSE against parameters: PriMos, CPCA's front, leave-one-out, the bound, the
/// published points) and the components figure, as SVG and PNG.
fn write_figures(a: &ExperimentArgs, f: &Figures, inputs: &Inputs) -> Result<(), CliError> {
    let (report, primos, context_loo) = (f.report, f.primos, f.context_loo);
    let cpca_front = f.cpca_front.clone();
    let loo: Vec<(usize, f64)> = report
        .primos
        .iter()
        .filter_map(|r| r.loo_nrmse.map(|l| (r.params, l)))
        .collect();
    let to_pairs = |f: Vec<FrontPoint>| {
        f.into_iter()
            .map(|p| (p.params, p.nrmse))
            .collect::<Vec<_>>()
    };
    let mut fig3 = vec![
        Curve::new(
            "PriMos",
            to_pairs(front(primos.to_vec())),
            plot::rgb(crate::theme::CURRENT),
        ),
        Curve::new(
            "CPCA (best k, n)",
            to_pairs(cpca_front),
            plot::rgb(crate::theme::CPCA),
        ),
    ];
    if !loo.is_empty() {
        fig3.push(Curve::new(
            "PriMos, leave-one-out",
            to_pairs(front(loo.clone())),
            plot::rgb(crate::theme::LEAVE_ONE_OUT),
        ));
    }
    let (context, context_curves) = context_curves(report, context_loo);
    if !context.is_empty() {
        fig3.push(Curve::new(
            "from the context, leave-one-out",
            to_pairs(front(context)),
            plot::rgb(crate::theme::CONTEXT),
        ));
    }
    // the subspace bound (a zero past the set's rank has no place on a log axis)
    let bound: Vec<(usize, f64)> = report
        .primos
        .iter()
        .filter_map(|r| r.bound.filter(|&b| b > 0.0).map(|b| (r.params, b)))
        .collect();
    let bound_curve = (!bound.is_empty()).then(|| {
        Curve::new(
            "least NRMSE of any n_c-movement model (training)",
            bound.clone(),
            plot::rgb(crate::theme::BOUND),
        )
    });
    if let Some(c) = &bound_curve {
        fig3.push(Curve::new(&c.name, to_pairs(front(bound.clone())), c.color));
    }
    // the published points, as markers in the methods' colours
    let references: Vec<Curve> = a
        .reference
        .map(|r| {
            let points = r.points();
            vec![
                Curve::new(
                    &format!("PriMos, {}", r.name()),
                    points.iter().map(|p| (p.primos, p.nrmse)).collect(),
                    plot::rgb(crate::theme::CURRENT),
                ),
                Curve::new(
                    &format!("CPCA, {}", r.name()),
                    points.iter().map(|p| (p.cpca, p.nrmse)).collect(),
                    plot::rgb(crate::theme::CPCA),
                ),
            ]
        })
        .unwrap_or_default();
    let promp = (report.promp.params, report.promp.nrmse);
    let title = format!(
        "{} demonstrations, {} DoFs, {} basis functions",
        report.demos, report.dofs, report.basis
    );
    let axes = match a.paper_axes {
        true => super::plot_fig3::Axes::Paper,
        false => super::plot_fig3::Axes::Data,
    };
    for ext in ["svg", "png"] {
        let file = a.out.join(format!("fig3.{ext}"));
        let bytes =
            super::plot_fig3::params_vs_nrmse(&file, &title, &fig3, &references, promp, axes)?;
        write_bytes(&file, &bytes, inputs)?;
        let file = a.out.join(format!("components.{ext}"));
        let mut curves = vec![Curve::new(
            "PriMos",
            primos.to_vec(),
            plot::rgb(crate::theme::CURRENT),
        )];
        if !loo.is_empty() {
            curves.push(Curve::new(
                "PriMos, leave-one-out",
                loo.clone(),
                plot::rgb(crate::theme::LEAVE_ONE_OUT),
            ));
        }
        curves.extend(bound_curve.clone());
        curves.extend(context_curves.iter().cloned());
        let bytes = plot::nrmse_vs_components(&file, &title, &curves, promp.1)?;
        write_bytes(&file, &bytes, inputs)?;
    }
    Ok(())
}

/// The context leave-one-out's points against parameters (fig3) and its curves against n_c
/// with the folds' mean movement (components).
fn context_curves(
    report: &Evaluation,
    context_loo: Option<&[ContextLooRow]>,
) -> (Vec<(usize, f64)>, Vec<Curve>) {
    // a new demonstration from its context alone, against the parameters of its n_c
    let params_of = |nc: usize| {
        report
            .primos
            .iter()
            .find(|r| r.components == nc)
            .map(|r| r.params)
    };
    let context: Vec<(usize, f64)> = context_loo
        .unwrap_or_default()
        .iter()
        .filter_map(|r| Some((params_of(r.components)?, r.nrmse)))
        .collect();
    let context_curves: Vec<Curve> = match context_loo {
        Some(rows) if !rows.is_empty() => vec![
            Curve::new(
                "from the context, leave-one-out",
                rows.iter().map(|r| (r.components, r.nrmse)).collect(),
                plot::rgb(crate::theme::CONTEXT),
            ),
            Curve::new(
                "mean movement, leave-one-out",
                rows.iter().map(|r| (r.components, r.mean_nrmse)).collect(),
                plot::rgb(crate::theme::CONTEXT_MEAN),
            ),
        ],
        _ => Vec::new(),
    };
    (context, context_curves)
}

/// The report's line on flagged demonstrations.
fn outlier_summary(report: &PerDemoReport) -> String {
    let flagged: Vec<&crate::math::inspect::DemoRow> =
        report.per_demo.iter().filter(|r| r.outlier).collect();
    if let Some(note) = &report.per_demo_note {
        return format!("no outlier scores: {note}");
    }
    if flagged.is_empty() {
        return format!(
            "no demonstration stands out (held-out errors with {} principal movements)",
            report.per_demo_components
        );
    }
    let list: Vec<String> = flagged
        .iter()
        .map(|r| format!("{} (score {:.1})", r.name, r.score.unwrap_or(f64::NAN)))
        .collect();
    let names: Vec<&str> = flagged.iter().map(|r| r.name.as_str()).collect();
    format!(
        "{} demonstration(s) flagged as outliers, their held-out error far above the others': {}; \
         see per_demo in experiment.json, leave them out with --exclude {}",
        flagged.len(),
        list.join(", "),
        names.join(",")
    )
}
