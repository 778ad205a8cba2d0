//! The paper's comparison (Fig. 3, SPEC §8 `eval`), computed one way: a job that advances a
//! few steps at a time — the ProMP and the PriMos curve (Eq. 7 reconstructions), the subspace
//! bound when asked for, the leave-one-out curve one held-out demonstration per step (SPEC §7)
//! and the CPCA grid one basis size per step (SPEC §6), each measured pooled (SPEC §7) or per
//! DoF. The editor runs one step per frame (a browser has no threads, and never freezes); the
//! command line drives the same job with a progress bar, several steps of a kind at once so
//! that they run in parallel, and `evaluation::evaluate` is this job run to its end.

use std::borrow::Cow;

use crate::data::dataset::Dataset;
use crate::data::params::FitParams;
use crate::error::{MathError, Result};
use crate::evaluate::loo::LeaveOneOut;
use crate::evaluate::nrmse::{self, SquaredError};
use crate::evaluate::per_dof::{self, DofErrors, Normalisation};
use crate::fit::cpca::{Cpca, CpcaPoint, LatentFit};
use crate::fit::primos::{NormalEquations, PrincipalMovements, grid_equations};
use crate::fit::promp::ProMp;
use crate::numeric::parallel;

/// Default CPCA basis sizes n of the grid (the CLI's `experiment` uses the same).
pub const DEFAULT_CPCA_BASES: [usize; 12] = [2, 3, 4, 5, 6, 8, 10, 12, 15, 20, 25, 30];

/// (parameters, NRMSE) pairs.
pub type Curve = Vec<(usize, f64)>;

/// What the comparison computes.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The n_c of the PriMos curve (each ≥ 1 and ≤ n·d).
    pub components: Vec<usize>,
    /// The leave-one-out curve (needs two demonstrations).
    pub loo: bool,
    /// CPCA latent dimensions k (those > d left out) and basis sizes n.
    pub cpca_latents: Vec<usize>,
    pub cpca_bases: Vec<usize>,
    /// The CPCA fits' width rule and ridge.
    pub cpca_fit: LatentFit,
    /// How errors become an NRMSE.
    pub normalisation: Normalisation,
    /// The subspace bound of every n_c on a common grid of this many phases (`Some(None)`:
    /// the takes' own); pooled only.
    pub bound: Option<Option<usize>>,
}

/// What the job has computed so far.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AnalysisReport {
    /// The full ProMP: n·d parameters.
    pub promp: Option<(usize, f64)>,
    /// PriMos with the plan's n_c: n_c parameters.
    pub primos: Curve,
    /// The explained variance of each n_c of `primos`.
    pub explained_variance: Vec<f64>,
    /// Leave-one-out PriMos, same n_c (empty until every demonstration was held out).
    pub loo: Curve,
    /// The subspace bound of each n_c, when asked for.
    pub bound: Option<Vec<f64>>,
    /// Every CPCA grid point computed so far.
    pub cpca: Vec<CpcaPoint>,
}

impl AnalysisReport {
    /// The CPCA points that no point with as few parameters beats (the curve of Fig. 3).
    pub fn cpca_front(&self) -> Curve {
        front(self.cpca.iter().map(|p| (p.params(), p.nrmse)))
    }
}

/// Points sorted by parameters, kept where the NRMSE improves on every cheaper point.
pub fn front(points: impl IntoIterator<Item = (usize, f64)>) -> Curve {
    let mut pts: Vec<(usize, f64)> = points.into_iter().collect();
    pts.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut best = f64::INFINITY;
    let mut out = Vec::new();
    for (params, nrmse) in pts {
        if nrmse < best {
            best = nrmse;
            out.push((params, nrmse));
        }
    }
    out
}

/// One demonstration's reconstruction errors, in the plan's measure: summed over every entry
/// (pooled) or per DoF. Either adds up over demonstrations in dataset order.
#[derive(Debug, Clone, PartialEq)]
enum Errors {
    Pooled(SquaredError),
    PerDof(DofErrors),
}

impl Errors {
    fn zero(normalisation: Normalisation, dofs: usize) -> Self {
        match normalisation {
            Normalisation::Pooled => Self::Pooled(SquaredError::default()),
            Normalisation::PerDof => Self::PerDof(DofErrors::zeros(dofs)),
        }
    }

    fn merged(self, other: &Self) -> Self {
        match (self, other) {
            (Self::Pooled(a), Self::Pooled(b)) => Self::Pooled(a.merged(*b)),
            (Self::PerDof(a), Self::PerDof(b)) => Self::PerDof(a.merged(b)),
            // one plan, one measure: never mixed
            (a, _) => a,
        }
    }

    fn nrmse(&self, dataset: &Dataset) -> Result<f64> {
        match self {
            Self::Pooled(e) => e.nrmse(dataset.value_std(), dataset),
            Self::PerDof(e) => e.nrmse(dataset),
        }
    }
}

/// The NRMSE of each column of `rows` (a row per demonstration), pooled over demonstrations.
fn columns_nrmse(
    rows: &[Vec<Errors>],
    columns: usize,
    normalisation: Normalisation,
    dataset: &Dataset,
) -> Result<Vec<f64>> {
    (0..columns)
        .map(|c| {
            rows.iter()
                .fold(
                    Errors::zero(normalisation, dataset.dof_count()),
                    |acc, r| acc.merged(&r[c]),
                )
                .nrmse(dataset)
        })
        .collect()
}

/// A step of the job.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Step {
    Fit,
    Bound,
    /// Demonstration i held out.
    Fold(usize),
    /// CPCA on basis size number i of the plan.
    Cpca(usize),
}

/// The comparison as a resumable job.
#[derive(Debug, Clone)]
pub struct Analysis<'a> {
    dataset: Cow<'a, Dataset>,
    params: FitParams,
    plan: Plan,
    steps: Vec<Step>,
    promp: Option<ProMp>,
    /// What every held-out step shares (built with the fit).
    folds: Option<LeaveOneOut>,
    cpca: Option<Cpca>,
    loo_errors: Vec<Vec<Errors>>,
    done: usize,
    report: AnalysisReport,
}

impl Analysis<'static> {
    /// The editor's job: n_c = 1..=`max_components` (capped at n·d), CPCA latent k = 1..=d on
    /// `bases`, pooled, with the leave-one-out curve when there are at least two
    /// demonstrations.
    pub fn new(
        dataset: Dataset,
        params: FitParams,
        max_components: usize,
        bases: Vec<usize>,
    ) -> Self {
        let dim = params.basis() * dataset.dof_count();
        let plan = Plan {
            components: (1..=max_components.clamp(1, dim)).collect(),
            loo: dataset.len() >= 2,
            cpca_latents: (1..=dataset.dof_count()).collect(),
            cpca_bases: bases,
            cpca_fit: LatentFit::spec(params.ridge()),
            normalisation: Normalisation::Pooled,
            bound: None,
        };
        Self::planned(Cow::Owned(dataset), params, plan)
    }
}

impl<'a> Analysis<'a> {
    /// A job for `plan` on a dataset it borrows or owns; the plan is checked where it can be
    /// before any work (the leave-one-out curve needs two demonstrations, the bound the pooled
    /// measure).
    pub fn with_plan(dataset: Cow<'a, Dataset>, params: FitParams, plan: Plan) -> Result<Self> {
        if plan.bound.is_some() && plan.normalisation == Normalisation::PerDof {
            return Err(MathError::BoundNeedsPooled);
        }
        if plan.loo && dataset.len() < 2 {
            return Err(MathError::LooNeedsTwo(dataset.len()));
        }
        Ok(Self::planned(dataset, params, plan))
    }

    fn planned(dataset: Cow<'a, Dataset>, params: FitParams, plan: Plan) -> Self {
        let mut steps = vec![Step::Fit];
        if plan.bound.is_some() {
            steps.push(Step::Bound);
        }
        if plan.loo {
            steps.extend((0..dataset.len()).map(Step::Fold));
        }
        steps.extend((0..plan.cpca_bases.len()).map(Step::Cpca));
        Self {
            dataset,
            params,
            plan,
            steps,
            promp: None,
            folds: None,
            cpca: None,
            loo_errors: Vec::new(),
            done: 0,
            report: AnalysisReport::default(),
        }
    }

    /// Steps in all: the fit, the bound, one per held-out demonstration, one per CPCA basis
    /// size.
    pub fn total_steps(&self) -> usize {
        self.steps.len()
    }

    /// Steps done.
    pub fn done_steps(&self) -> usize {
        self.done
    }

    /// Whether every step has run.
    pub fn is_done(&self) -> bool {
        self.done >= self.total_steps()
    }

    /// The results so far.
    pub fn report(&self) -> &AnalysisReport {
        &self.report
    }

    /// What it computes.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The data it runs on.
    pub fn dataset(&self) -> &Dataset {
        &self.dataset
    }

    /// The fit settings.
    pub fn params(&self) -> &FitParams {
        &self.params
    }

    /// The n_c of the PriMos curves.
    pub fn components(&self) -> &[usize] {
        &self.plan.components
    }

    /// The ProMP of the fit step, once it ran.
    pub fn promp(&self) -> Option<&ProMp> {
        self.promp.as_ref()
    }

    /// What the next step does, in words (for a progress line).
    pub fn next_step_label(&self) -> String {
        let folds = if self.plan.loo { self.dataset.len() } else { 0 };
        match self.steps.get(self.done) {
            Some(Step::Fit) => "ProMP and PriMos".into(),
            Some(Step::Bound) => "the subspace bound".into(),
            Some(Step::Fold(i)) => format!("leave-one-out {}/{folds}", i + 1),
            Some(Step::Cpca(i)) => {
                format!("CPCA with {} basis functions", self.plan.cpca_bases[*i])
            }
            None => "done".into(),
        }
    }

    /// Runs the next step; does nothing once done. An error leaves the job where it was.
    pub fn step(&mut self) -> Result<()> {
        self.advance(1).map(|_| ())
    }

    /// Runs up to `max` steps of the kind that comes next — held-out demonstrations or CPCA
    /// basis sizes, in parallel where threads are — and returns how many ran.
    pub fn advance(&mut self, max: usize) -> Result<usize> {
        let Some(&next) = self.steps.get(self.done) else {
            return Ok(0);
        };
        let run = match next {
            Step::Fit => {
                self.fit()?;
                1
            }
            Step::Bound => {
                let grid = self.plan.bound.flatten();
                self.report.bound = Some(crate::evaluate::bound::subspace_bound(
                    &self.dataset,
                    &self.plan.components,
                    grid,
                )?);
                1
            }
            Step::Fold(_) => {
                let folds: Vec<usize> = self.steps[self.done..]
                    .iter()
                    .take(max.max(1))
                    .map_while(|s| match s {
                        Step::Fold(i) => Some(*i),
                        _ => None,
                    })
                    .collect();
                self.held_out(&folds)?;
                folds.len()
            }
            Step::Cpca(_) => {
                let sizes: Vec<usize> = self.steps[self.done..]
                    .iter()
                    .take(max.max(1))
                    .map_while(|s| match s {
                        Step::Cpca(i) => Some(self.plan.cpca_bases[*i]),
                        _ => None,
                    })
                    .collect();
                let cpca = match self.cpca.take() {
                    Some(c) => c,
                    None => Cpca::fit_checked(&self.dataset)?,
                };
                let points = cpca.grid(
                    &self.dataset,
                    &self.plan.cpca_latents,
                    &sizes,
                    self.plan.cpca_fit,
                    self.plan.normalisation,
                );
                self.cpca = Some(cpca);
                let points = points?;
                self.report.cpca.extend(points);
                sizes.len()
            }
        };
        self.done += run;
        Ok(run)
    }

    /// Runs every remaining step.
    pub fn run_to_end(&mut self) -> Result<&AnalysisReport> {
        while !self.is_done() {
            self.advance(usize::MAX)?;
        }
        Ok(&self.report)
    }

    /// The fit step: the ProMP and its PCA, the PriMos and ProMP errors of every demonstration.
    fn fit(&mut self) -> Result<()> {
        let promp = ProMp::fit(&self.dataset, &self.params)?;
        let pm = PrincipalMovements::fit(&promp);
        let components = &self.plan.components;
        let omega = pm.components(components.iter().copied().max().unwrap_or(1))?;
        let equations = grid_equations(&promp, &omega, pm.mean_weights());
        let indices: Vec<usize> = (0..self.dataset.len()).collect();
        let rows = parallel::map(&indices, |&i| {
            let eq = &equations[promp.grid_of()[i]];
            self.demo_errors(&promp, i, pm.mean_weights(), &omega, eq)
        })
        .into_iter()
        .collect::<Result<Vec<_>>>()?;
        let nrmse = columns_nrmse(
            &rows,
            components.len(),
            self.plan.normalisation,
            &self.dataset,
        )?;
        let promp_rows: Vec<Vec<Errors>> = parallel::map(&indices, |&i| {
            vec![match self.plan.normalisation {
                Normalisation::Pooled => {
                    let (demo, fit) = (&self.dataset.demos()[i], &promp.fits()[i]);
                    Errors::Pooled(nrmse::demo_squared_error(demo, fit, &fit.weights))
                }
                Normalisation::PerDof => {
                    Errors::PerDof(per_dof::promp_errors(&self.dataset, &promp, i))
                }
            }]
        });
        let promp_nrmse = columns_nrmse(&promp_rows, 1, self.plan.normalisation, &self.dataset)?[0];
        self.report.promp = Some((promp.weight_dim(), promp_nrmse));
        self.report.primos = components.iter().copied().zip(nrmse).collect();
        self.report.explained_variance = components
            .iter()
            .map(|&k| pm.explained_variance(k))
            .collect();
        if self.plan.loo {
            self.folds = Some(LeaveOneOut::new(&promp));
        }
        self.promp = Some(promp);
        Ok(())
    }

    /// Demonstration `i`'s errors for each n_c, with ω̄ (`mean`), Ω and Eq. 7's left side.
    fn demo_errors(
        &self,
        promp: &ProMp,
        i: usize,
        mean: &nalgebra::DVector<f64>,
        omega: &nalgebra::DMatrix<f64>,
        equations: &NormalEquations,
    ) -> Result<Vec<Errors>> {
        let components = &self.plan.components;
        Ok(match self.plan.normalisation {
            Normalisation::Pooled => {
                let (demo, fit) = (&self.dataset.demos()[i], &promp.fits()[i]);
                nrmse::primos_errors(promp, demo, fit, mean, omega, components, equations)?
                    .into_iter()
                    .map(Errors::Pooled)
                    .collect()
            }
            Normalisation::PerDof => {
                per_dof::primos_errors(promp, &self.dataset, i, mean, omega, equations, components)?
                    .into_iter()
                    .map(Errors::PerDof)
                    .collect()
            }
        })
    }

    /// Held-out steps: each demonstration of `folds` reconstructed with ω̄, Ω of the others
    /// (a rank-one downdate of the PCA, [`LeaveOneOut`]); the curve once the last is in.
    fn held_out(&mut self, folds: &[usize]) -> Result<()> {
        let (Some(promp), Some(loo)) = (self.promp.as_ref(), self.folds.as_ref()) else {
            return Ok(());
        };
        let k = self.plan.components.iter().copied().max().unwrap_or(1);
        let errors = parallel::map(folds, |&i| {
            let pm = loo.fold(promp, i, k)?;
            let omega = pm.components(k)?;
            let equations = NormalEquations::new(&omega, &promp.fits()[i].gram, pm.mean_weights());
            self.demo_errors(promp, i, pm.mean_weights(), &omega, &equations)
        })
        .into_iter()
        .collect::<Result<Vec<_>>>()?;
        self.loo_errors.extend(errors);
        if self.loo_errors.len() == self.dataset.len() {
            let components = &self.plan.components;
            let nrmse = columns_nrmse(
                &self.loo_errors,
                components.len(),
                self.plan.normalisation,
                &self.dataset,
            )?;
            self.report.loo = components.iter().copied().zip(nrmse).collect();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::synthetic::wave_dataset;
    use crate::evaluate::evaluation::{EvalRequest, evaluate};

    #[test]
    fn stepping_gives_the_numbers_of_evaluate() {
        let ds = wave_dataset(6, 3, 50).unwrap();
        let params = FitParams::new(6, None, 1e-6).unwrap();
        let mut job = Analysis::new(ds.clone(), params, 8, vec![3, 5]);
        assert_eq!(job.total_steps(), 1 + 6 + 2);
        let mut labels = Vec::new();
        while !job.is_done() {
            labels.push(job.next_step_label());
            job.step().unwrap();
        }
        assert_eq!(labels[0], "ProMP and PriMos");
        assert_eq!(labels[1], "leave-one-out 1/6");
        assert_eq!(labels[8], "CPCA with 5 basis functions");
        let ev = evaluate(
            &ds,
            &params,
            &EvalRequest {
                components: Some((1..=8).collect()),
                loo: true,
                cpca: Some(((1..=3).collect(), vec![3, 5])),
                cpca_width: None,
                normalisation: Default::default(),
                bound: false,
                bound_grid: None,
            },
        )
        .unwrap();
        let r = job.report();
        assert_eq!(r.promp, Some((ev.promp.params, ev.promp.nrmse)));
        for (row, (&(k, e), &(k2, l))) in ev.primos.iter().zip(r.primos.iter().zip(&r.loo)) {
            assert_eq!((row.components, row.nrmse), (k, e));
            assert_eq!(k2, k);
            assert!((row.loo_nrmse.unwrap() - l).abs() < 1e-12);
        }
        assert_eq!(r.cpca.len(), ev.cpca.len());
        for row in &ev.cpca {
            let p = r
                .cpca
                .iter()
                .find(|p| p.latent == row.latent && p.basis == row.basis)
                .unwrap();
            assert!((p.nrmse - row.nrmse).abs() < 1e-12);
        }
        // and those of SPEC §7's functions, which their own tests check by brute force
        let promp = ProMp::fit(&ds, &params).unwrap();
        let pm = PrincipalMovements::fit(&promp);
        let comps: Vec<usize> = (1..=8).collect();
        let direct = crate::evaluate::nrmse::primos_nrmse(&ds, &promp, &pm, &comps).unwrap();
        let direct_loo = crate::evaluate::loo::loo_nrmse(&ds, &promp, &comps).unwrap();
        for ((&(_, e), &(_, l)), (d, dl)) in r
            .primos
            .iter()
            .zip(&r.loo)
            .zip(direct.iter().zip(&direct_loo))
        {
            assert_eq!(e, *d);
            assert!((l - dl).abs() < 1e-12);
        }
        assert_eq!(
            r.promp.unwrap().1,
            crate::evaluate::nrmse::promp_nrmse(&ds, &promp).unwrap()
        );
        // stepping past the end changes nothing
        let before = r.clone();
        job.step().unwrap();
        assert_eq!(job.report(), &before);
    }

    #[test]
    fn one_demonstration_has_no_loo_curve() {
        let ds = wave_dataset(1, 2, 30).unwrap();
        let mut job = Analysis::new(ds, FitParams::default(), 3, vec![4]);
        assert_eq!(job.total_steps(), 2);
        let r = job.run_to_end().unwrap();
        assert!(r.loo.is_empty());
        assert_eq!(r.primos.len(), 3);
        assert_eq!(r.cpca.len(), 2);
    }

    #[test]
    fn front_keeps_only_improvements() {
        let f = front([(10, 0.5), (4, 0.6), (6, 0.7), (8, 0.4), (12, 0.45)]);
        assert_eq!(f, vec![(4, 0.6), (8, 0.4)]);
    }

    /// The per-DoF measure through the comparison, against reconstructions made here from
    /// scratch (Eq. 7 by its own function, a fresh Φ): PriMos, the ProMP, CPCA, leave-one-out.
    mod per_dof_measure {
        use nalgebra::DMatrix;

        use crate::data::dataset::Dataset;
        use crate::data::params::FitParams;
        use crate::data::synthetic::wave_dataset;
        use crate::evaluate::evaluation::{EvalRequest, Evaluation, evaluate};
        use crate::evaluate::nrmse;
        use crate::evaluate::per_dof::{DofErrors, Normalisation};
        use crate::fit::basis::phases;
        use crate::fit::cpca::{Cpca, LatentFit};
        use crate::fit::primos::{PrincipalMovements, alpha, weights_of};
        use crate::fit::promp::ProMp;

        fn per_dof(
            ds: &Dataset,
            params: &FitParams,
            components: &[usize],
            loo: bool,
        ) -> Evaluation {
            let request = EvalRequest {
                components: Some(components.to_vec()),
                loo,
                cpca: None,
                cpca_width: None,
                normalisation: Normalisation::PerDof,
                bound: false,
                bound_grid: None,
            };
            evaluate(ds, params, &request).unwrap()
        }

        fn brute_primos(ds: &Dataset, promp: &ProMp, pm: &PrincipalMovements, k: usize) -> f64 {
            let omega = pm.components(k).unwrap();
            let n = promp.basis().len();
            let mut e = DofErrors::zeros(ds.dof_count());
            for (demo, fit) in ds.demos().iter().zip(promp.fits()) {
                let a = alpha(&omega, pm.mean_weights(), fit, promp.params().ridge()).unwrap();
                let w = weights_of(pm.mean_weights(), &omega, &a);
                let phi = promp.basis().matrix(&phases(demo.t()));
                let rec = phi * DMatrix::from_column_slice(n, ds.dof_count(), w.as_slice());
                e.add_residual(&(rec - demo.q()));
            }
            e.nrmse(ds).unwrap()
        }

        #[test]
        fn primos_promp_and_cpca_per_dof_equal_brute_force() {
            let ds = wave_dataset(7, 3, 35).unwrap();
            let params = FitParams::new(6, None, 1e-6).unwrap();
            let promp = ProMp::fit(&ds, &params).unwrap();
            let pm = PrincipalMovements::fit(&promp);
            let ev = per_dof(&ds, &params, &[1, 3], false);
            for (row, k) in ev.primos.iter().zip([1, 3]) {
                let g = row.nrmse;
                assert!((g - brute_primos(&ds, &promp, &pm, k)).abs() < 1e-12, "{g}");
            }
            // with every component and no ridge PriMos is the ProMP
            let full = per_dof(&ds, &params, &[pm.rank()], false);
            assert!((full.primos[0].nrmse - full.promp.nrmse).abs() < 1e-6);
            // CPCA: one reconstruction by its own function
            let cpca = Cpca::fit(&ds);
            let grid = cpca
                .grid(
                    &ds,
                    &[2],
                    &[5],
                    LatentFit::spec(1e-6),
                    Normalisation::PerDof,
                )
                .unwrap();
            let mut e = DofErrors::zeros(3);
            for demo in ds.demos() {
                e.add_residual(
                    &(cpca.reconstruct(demo, 2, 5, LatentFit::spec(1e-6)).unwrap() - demo.q()),
                );
            }
            assert!((grid[0].nrmse - e.nrmse(&ds).unwrap()).abs() < 1e-12);
            // on one DoF, per DoF is pooled
            let one = Dataset::new(
                vec![ds.dofs()[1].clone()],
                ds.demos().iter().map(|d| d.select(&[1])).collect(),
            )
            .unwrap();
            let p1 = ProMp::fit(&one, &params).unwrap();
            let pooled = nrmse::promp_nrmse(&one, &p1).unwrap();
            assert!((per_dof(&one, &params, &[1], false).promp.nrmse - pooled).abs() < 1e-12);
        }

        #[test]
        fn leave_one_out_per_dof_equals_refitting_without_each() {
            let ds = wave_dataset(5, 2, 30).unwrap();
            let params = FitParams::new(5, None, 1e-6).unwrap();
            let promp = ProMp::fit(&ds, &params).unwrap();
            let got = per_dof(&ds, &params, &[2], true).primos[0]
                .loo_nrmse
                .unwrap();
            let mut e = DofErrors::zeros(2);
            for i in 0..5 {
                let rec =
                    crate::evaluate::loo::tests::held_out_by_refitting(&ds, &params, &promp, i, 2);
                e.add_residual(&(rec - ds.demos()[i].q()));
            }
            assert!((got - e.nrmse(&ds).unwrap()).abs() < 1e-9, "{got}");
        }
    }
}
