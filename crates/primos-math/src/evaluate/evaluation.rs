//! The report of the paper's comparison (SPEC §8 `eval`): ProMP, PriMos for several n_c (with
//! explained variance and optional leave-one-out) and a CPCA (k, n) grid, all as NRMSE against
//! parameters. What is computed, and how, is the one job of `analysis`; this is its request
//! and its rows.

use serde::Serialize;

use crate::data::dataset::Dataset;
use crate::data::params::FitParams;
use crate::error::{MathError, Result};
use crate::evaluate::analysis::{Analysis, Plan};
use crate::evaluate::inspect::{DemoRow, Inspection};
use crate::evaluate::per_dof::Normalisation;
use crate::fit::cpca::LatentFit;

/// Default component counts of `eval` (capped at n·d).
pub const DEFAULT_COMPONENTS: [usize; 6] = [1, 2, 3, 5, 8, 10];

/// ProMP row of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PrompRow {
    pub params: usize,
    pub nrmse: f64,
}

/// One PriMos row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PrimosRow {
    pub components: usize,
    pub params: usize,
    pub nrmse: f64,
    pub loo_nrmse: Option<f64>,
    pub explained_variance: f64,
    /// The least pooled NRMSE any model of this many shared principal movements reaches in
    /// reconstructing the set (training, not leave-one-out; [`crate::evaluate::bound::subspace_bound`]);
    /// written when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bound: Option<f64>,
}

/// One CPCA row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CpcaRow {
    pub latent: usize,
    pub basis: usize,
    pub params: usize,
    pub nrmse: f64,
}

/// The whole report, in the field order of SPEC §8.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    pub demos: usize,
    pub dofs: usize,
    pub frames: usize,
    pub basis: usize,
    pub width: f64,
    pub ridge: f64,
    /// Written only when not SPEC §7's pooled NRMSE ("per-dof").
    #[serde(rename = "nrmse", skip_serializing_if = "Option::is_none")]
    pub normalisation: Option<&'static str>,
    pub promp: PrompRow,
    pub primos: Vec<PrimosRow>,
    pub cpca: Vec<CpcaRow>,
    /// The one width of every CPCA basis; written only when not the default rule h(n).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cpca_width: Option<f64>,
}

/// The demonstration inspector's table (`eval --per-demo`, `experiment`), in the field order
/// of the README.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PerDemoReport {
    /// n_c of the table (the one asked for, capped at the rank).
    pub per_demo_components: usize,
    /// Why the scores are `null`, when they are.
    pub per_demo_note: Option<String>,
    pub per_demo: Vec<DemoRow>,
}

/// Runs the inspector to the end (every held-out error) with `components` principal movements.
pub fn per_demo_report(
    dataset: &Dataset,
    params: &FitParams,
    components: usize,
) -> Result<PerDemoReport> {
    let mut job = Inspection::new(dataset.clone(), params, components)?;
    job.run_to_end()?;
    Ok(PerDemoReport {
        per_demo_components: job.components(),
        per_demo_note: job.scores().err().map(|why| why.to_string()),
        per_demo: job.rows().to_vec(),
    })
}

/// What to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalRequest {
    /// n_c values; `None` = [`DEFAULT_COMPONENTS`] capped at n·d.
    pub components: Option<Vec<usize>>,
    pub loo: bool,
    /// (latent k list, basis n list); every pair with k ≤ d.
    pub cpca: Option<(Vec<usize>, Vec<usize>)>,
    /// One basis width for every CPCA basis size (`None`: the default rule h(n), SPEC §6).
    pub cpca_width: Option<f64>,
    /// How errors become an NRMSE: pooled (SPEC §7, the default) or per DoF.
    pub normalisation: Normalisation,
    /// Also the subspace bound of every n_c (pooled NRMSE only).
    pub bound: bool,
    /// Phases of the bound's common grid (`None`: the takes' own when they share them, else as
    /// many as the longest take has frames).
    pub bound_grid: Option<usize>,
}

/// The component list actually used: the explicit one, or the defaults capped at n·d.
pub fn component_list(request: Option<&[usize]>, weight_dim: usize) -> Result<Vec<usize>> {
    match request {
        Some(list) => {
            if list.contains(&0) {
                return Err(MathError::NoComponents);
            }
            if let Some(&k) = list.iter().find(|&&k| k > weight_dim) {
                return Err(MathError::TooManyComponents {
                    asked: k,
                    max: weight_dim,
                });
            }
            Ok(list.to_vec())
        }
        None => Ok(DEFAULT_COMPONENTS
            .iter()
            .copied()
            .filter(|&k| k <= weight_dim)
            .collect()),
    }
}

/// The comparison job of a request (checked before any work: the CPCA width, the component
/// list, the bound's measure, leave-one-out's two demonstrations).
pub fn comparison<'a>(
    dataset: &'a Dataset,
    params: &FitParams,
    request: &EvalRequest,
) -> Result<Analysis<'a>> {
    let cpca_fit = LatentFit::new(params.ridge(), request.cpca_width)?;
    let dim = params.basis().saturating_mul(dataset.dof_count());
    let components = component_list(request.components.as_deref(), dim)?;
    let (cpca_latents, cpca_bases) = request.cpca.clone().unwrap_or_default();
    Analysis::with_plan(
        std::borrow::Cow::Borrowed(dataset),
        *params,
        Plan {
            components,
            loo: request.loo,
            cpca_latents,
            cpca_bases,
            cpca_fit,
            normalisation: request.normalisation,
            bound: request.bound.then_some(request.bound_grid),
        },
    )
}

/// Runs the comparison to its end.
pub fn evaluate(
    dataset: &Dataset,
    params: &FitParams,
    request: &EvalRequest,
) -> Result<Evaluation> {
    let mut job = comparison(dataset, params, request)?;
    job.run_to_end()?;
    Ok(report(&job, request.cpca_width))
}

/// The report of a finished job, in the field order of SPEC §8; CPCA rows for every (k, n)
/// pair with k ≤ d, ordered by k then n as listed.
pub fn report(job: &Analysis<'_>, cpca_width: Option<f64>) -> Evaluation {
    let (dataset, params, plan, r) = (job.dataset(), job.params(), job.plan(), job.report());
    let primos = r
        .primos
        .iter()
        .enumerate()
        .map(|(i, &(k, nrmse))| PrimosRow {
            components: k,
            params: k,
            nrmse,
            loo_nrmse: r.loo.get(i).map(|&(_, l)| l),
            explained_variance: r.explained_variance[i],
            bound: r.bound.as_ref().map(|b| b[i]),
        })
        .collect();
    let mut cpca = Vec::with_capacity(r.cpca.len());
    for &k in plan
        .cpca_latents
        .iter()
        .filter(|&&k| k <= dataset.dof_count())
    {
        for &n in &plan.cpca_bases {
            if let Some(p) = r.cpca.iter().find(|p| p.latent == k && p.basis == n) {
                cpca.push(CpcaRow {
                    latent: k,
                    basis: n,
                    params: p.params(),
                    nrmse: p.nrmse,
                });
            }
        }
    }
    let (promp_params, promp_nrmse) = r
        .promp
        .unwrap_or((params.basis() * dataset.dof_count(), f64::NAN));
    Evaluation {
        demos: dataset.len(),
        dofs: dataset.dof_count(),
        frames: dataset.total_frames(),
        basis: params.basis(),
        width: params.width(),
        ridge: params.ridge(),
        normalisation: (plan.normalisation == Normalisation::PerDof).then_some("per-dof"),
        promp: PrompRow {
            params: promp_params,
            nrmse: promp_nrmse,
        },
        primos,
        cpca,
        cpca_width,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::synthetic::wave_dataset;

    #[test]
    fn report_has_every_requested_row() {
        let ds = wave_dataset(6, 2, 40).unwrap();
        let params = FitParams::new(5, None, 1e-6).unwrap();
        let req = EvalRequest {
            components: None,
            loo: true,
            cpca: Some((vec![1, 2, 3], vec![4, 6])),
            cpca_width: None,
            normalisation: Normalisation::Pooled,
            bound: false,
            bound_grid: None,
        };
        let ev = evaluate(&ds, &params, &req).unwrap();
        assert_eq!(
            ev.primos.iter().map(|r| r.components).collect::<Vec<_>>(),
            vec![1, 2, 3, 5, 8, 10]
        );
        assert!(
            ev.primos
                .iter()
                .all(|r| r.loo_nrmse.is_some_and(|l| l >= r.nrmse - 1e-12))
        );
        assert_eq!(ev.cpca.len(), 4); // k = 3 > d = 2 left out
        assert_eq!((ev.cpca[1].latent, ev.cpca[1].basis), (1, 6));
        assert_eq!(ev.promp.params, 10);
        let json = serde_json::to_string(&ev).unwrap();
        assert!(json.starts_with("{\"demos\":6,\"dofs\":2,\"frames\":240,\"basis\":5,"));
    }

    #[test]
    fn defaults_are_capped() {
        assert_eq!(component_list(None, 4).unwrap(), vec![1, 2, 3]);
        assert!(component_list(Some(&[11]), 10).is_err());
        assert!(component_list(Some(&[0]), 10).is_err());
    }
}
