//! The paper's comparison (Fig. 3) as a job that advances one small step at a time: the ProMP
//! and PriMos curve (Eq. 7 reconstructions), the leave-one-out curve one held-out demonstration
//! per step (SPEC §7) and the CPCA grid one basis size per step (SPEC §6). A caller without
//! threads — the editor in a browser — runs a step per frame and never freezes; the numbers are
//! those of [`super::evaluation::evaluate`].

use super::cpca::{Cpca, CpcaPoint};
use super::dataset::Dataset;
use super::error::Result;
use super::loo::{LeaveOneOut, held_out_errors};
use super::nrmse::{SquaredError, pooled_nrmse, primos_nrmse, promp_nrmse};
use super::params::FitParams;
use super::primos::PrincipalMovements;
use super::promp::ProMp;

/// Default CPCA basis sizes n of the grid (the CLI's `experiment` uses the same).
pub const DEFAULT_CPCA_BASES: [usize; 12] = [2, 3, 4, 5, 6, 8, 10, 12, 15, 20, 25, 30];

/// (parameters, NRMSE) pairs.
pub type Curve = Vec<(usize, f64)>;

/// What the job has computed so far.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AnalysisReport {
    /// The full ProMP: n·d parameters.
    pub promp: Option<(usize, f64)>,
    /// PriMos with n_c = 1, 2, …: n_c parameters.
    pub primos: Curve,
    /// Leave-one-out PriMos, same n_c (empty until every demonstration was held out).
    pub loo: Curve,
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

/// The comparison as a resumable job.
#[derive(Debug, Clone)]
pub struct Analysis {
    dataset: Dataset,
    params: FitParams,
    components: Vec<usize>,
    latents: Vec<usize>,
    bases: Vec<usize>,
    loo: bool,
    promp: Option<ProMp>,
    /// What every held-out step shares (built with the fit).
    folds: Option<LeaveOneOut>,
    cpca: Option<Cpca>,
    loo_errors: Vec<Vec<SquaredError>>,
    done: usize,
    report: AnalysisReport,
}

impl Analysis {
    /// A job for n_c = 1..=`max_components` (capped at n·d), CPCA latent k = 1..=d on `bases`,
    /// with the leave-one-out curve when there are at least two demonstrations.
    pub fn new(
        dataset: Dataset,
        params: FitParams,
        max_components: usize,
        bases: Vec<usize>,
    ) -> Self {
        let dim = params.basis() * dataset.dof_count();
        let components = (1..=max_components.clamp(1, dim)).collect();
        let latents = (1..=dataset.dof_count()).collect();
        let loo = dataset.len() >= 2;
        Self {
            dataset,
            params,
            components,
            latents,
            bases,
            loo,
            promp: None,
            folds: None,
            cpca: None,
            loo_errors: Vec::new(),
            done: 0,
            report: AnalysisReport::default(),
        }
    }

    fn loo_steps(&self) -> usize {
        if self.loo { self.dataset.len() } else { 0 }
    }

    /// Steps in all: the fit, one per held-out demonstration, one per CPCA basis size.
    pub fn total_steps(&self) -> usize {
        1 + self.loo_steps() + self.bases.len()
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

    /// The n_c of the PriMos curves.
    pub fn components(&self) -> &[usize] {
        &self.components
    }

    /// What the next step does, in words (for a progress line).
    pub fn next_step_label(&self) -> String {
        let loo = self.loo_steps();
        match self.done {
            0 => "ProMP and PriMos".into(),
            i if i <= loo => format!("leave-one-out {i}/{loo}"),
            i => match self.bases.get(i - 1 - loo) {
                Some(n) => format!("CPCA with {n} basis functions"),
                None => "done".into(),
            },
        }
    }

    /// Runs the next step; does nothing once done. An error leaves the job where it was.
    pub fn step(&mut self) -> Result<()> {
        let loo = self.loo_steps();
        match self.done {
            0 => {
                let promp = ProMp::fit(&self.dataset, &self.params)?;
                let pm = PrincipalMovements::fit(&promp);
                let nrmse = primos_nrmse(&self.dataset, &promp, &pm, &self.components)?;
                self.report.promp = Some((promp.weight_dim(), promp_nrmse(&self.dataset, &promp)?));
                self.report.primos = self.components.iter().copied().zip(nrmse).collect();
                if self.loo {
                    self.folds = Some(LeaveOneOut::new(&promp));
                }
                self.promp = Some(promp);
            }
            i if i <= loo => {
                let (Some(promp), Some(folds)) = (self.promp.as_ref(), self.folds.as_ref()) else {
                    return Ok(());
                };
                let errors = held_out_errors(&self.dataset, promp, folds, i - 1, &self.components)?;
                self.loo_errors.push(errors);
                if i == loo {
                    let nrmse =
                        pooled_nrmse(&self.loo_errors, self.components.len(), &self.dataset)?;
                    self.report.loo = self.components.iter().copied().zip(nrmse).collect();
                }
            }
            i => {
                let Some(&n) = self.bases.get(i - 1 - loo) else {
                    return Ok(());
                };
                let cpca = self.cpca.get_or_insert_with(|| Cpca::fit(&self.dataset));
                let points = cpca.grid(
                    &self.dataset,
                    &self.latents,
                    &[n],
                    super::cpca::LatentFit::spec(self.params.ridge()),
                    super::per_dof::Normalisation::Pooled,
                )?;
                self.report.cpca.extend(points);
            }
        }
        self.done += 1;
        Ok(())
    }

    /// Runs every remaining step.
    pub fn run_to_end(&mut self) -> Result<&AnalysisReport> {
        while !self.is_done() {
            self.step()?;
        }
        Ok(&self.report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::evaluation::{EvalRequest, evaluate};
    use crate::math::synthetic::wave_dataset;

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
}
