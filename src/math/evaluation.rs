//! The comparison of the paper (SPEC §8 `eval`): ProMP, PriMos for several n_c (with explained
//! variance and optional leave-one-out) and a CPCA (k, n) grid, all as NRMSE against parameters.

use serde::Serialize;

use super::cpca::{Cpca, LatentFit};
use super::dataset::Dataset;
use super::error::{MathError, Result};
use super::inspect::{DemoRow, Inspection};
use super::loo::loo_nrmse;
use super::nrmse::{primos_nrmse, promp_nrmse};
use super::params::FitParams;
use super::per_dof::{self, Normalisation};
use super::primos::PrincipalMovements;
use super::promp::ProMp;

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
    /// reconstructing the set (training, not leave-one-out; [`super::bound::subspace_bound`]);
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

/// Runs the comparison.
pub fn evaluate(
    dataset: &Dataset,
    params: &FitParams,
    request: &EvalRequest,
) -> Result<Evaluation> {
    let per_dof = request.normalisation == Normalisation::PerDof;
    if request.bound && per_dof {
        return Err(MathError::BoundNeedsPooled);
    }
    let latent_fit = LatentFit::new(params.ridge(), request.cpca_width)?;
    let promp = ProMp::fit(dataset, params)?;
    let pm = PrincipalMovements::fit(&promp);
    let components = component_list(request.components.as_deref(), promp.weight_dim())?;
    let nrmse = if per_dof {
        per_dof::primos_nrmse(dataset, &promp, &pm, &components)?
    } else {
        primos_nrmse(dataset, &promp, &pm, &components)?
    };
    let bound = match request.bound {
        false => None,
        true => Some(super::bound::subspace_bound(
            dataset,
            &components,
            request.bound_grid,
        )?),
    };
    let loo = match (request.loo, per_dof) {
        (false, _) => None,
        (true, false) => Some(loo_nrmse(dataset, &promp, &components)?),
        (true, true) => Some(per_dof::loo_nrmse(dataset, &promp, &components)?),
    };
    let primos = components
        .iter()
        .enumerate()
        .map(|(i, &k)| PrimosRow {
            components: k,
            params: k,
            nrmse: nrmse[i],
            loo_nrmse: loo.as_ref().map(|l| l[i]),
            explained_variance: pm.explained_variance(k),
            bound: bound.as_ref().map(|b| b[i]),
        })
        .collect();
    let cpca = match &request.cpca {
        None => Vec::new(),
        Some((latents, bases)) => {
            cpca_rows(dataset, latents, bases, latent_fit, request.normalisation)?
        }
    };
    let promp_nrmse = if per_dof {
        per_dof::promp_nrmse(dataset, &promp)?
    } else {
        promp_nrmse(dataset, &promp)?
    };
    Ok(Evaluation {
        demos: dataset.len(),
        dofs: dataset.dof_count(),
        frames: dataset.total_frames(),
        basis: params.basis(),
        width: params.width(),
        ridge: params.ridge(),
        normalisation: per_dof.then_some("per-dof"),
        promp: PrompRow {
            params: promp.weight_dim(),
            nrmse: promp_nrmse,
        },
        primos,
        cpca,
        cpca_width: request.cpca_width,
    })
}

/// CPCA rows for every (k, n) pair with k ≤ d, ordered by k then n as listed.
pub fn cpca_rows(
    dataset: &Dataset,
    latents: &[usize],
    bases: &[usize],
    fit: LatentFit,
    normalisation: Normalisation,
) -> Result<Vec<CpcaRow>> {
    let cpca = Cpca::fit(dataset);
    let points = cpca.grid(dataset, latents, bases, fit, normalisation)?;
    let mut rows = Vec::with_capacity(points.len());
    for &k in latents.iter().filter(|&&k| k <= dataset.dof_count()) {
        for &n in bases {
            if let Some(p) = points.iter().find(|p| p.latent == k && p.basis == n) {
                rows.push(CpcaRow {
                    latent: k,
                    basis: n,
                    params: p.params(),
                    nrmse: p.nrmse,
                });
            }
        }
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::synthetic::wave_dataset;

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
