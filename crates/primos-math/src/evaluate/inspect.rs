//! The demonstration inspector: which demonstrations the model explains. For the settings in
//! force (n, h, λ, n_c), per demonstration i of the fitted set:
//! - **training error** e_i: the RMSE over every entry of i of its reconstruction Ψ(ω̄ + Ωα_i)
//!   (Eq. 7), over the std of every entry of the whole dataset (the denominator of SPEC §7);
//! - **held-out error** ẽ_i: the same with ω̄ and Ω fitted on the other demonstrations (SPEC §7's
//!   leave-one-out, one demonstration at a time);
//! - **outlier score** s_i = (ẽ_i − median ẽ) / (1.4826 · MAD ẽ), the modified z-score, flagged
//!   above 3.5; MAD = 0 flags nothing, and fewer than 4 demonstrations get no scores;
//! - **α_i** (Eq. 7) and its Mahalanobis distance under N(μ_α, Σ_α) (SPEC §5), with the
//!   pseudo-inverse on Σ_α's non-zero eigenvalues: shown, not used for the flag.
//!
//! Medians of an even count are the mean of the two middle values. The held-out errors are one
//! step per demonstration ([`Inspection::step`]), so a caller without threads runs one per frame.

use nalgebra::DVector;

use crate::data::dataset::Dataset;
use crate::data::params::FitParams;
use crate::error::Result;
use crate::evaluate::loo::{LeaveOneOut, held_out_errors};
use crate::evaluate::nrmse::{SquaredError, primos_squared_errors};
use crate::fit::primos::{PrincipalMovements, alphas_of};
use crate::fit::pro_primos::alpha_gaussian;
use crate::fit::promp::ProMp;
use crate::generate::gaussian::Gaussian;

/// n_c of the inspector unless asked otherwise (capped at the rank).
pub const DEFAULT_COMPONENTS: usize = 5;
/// Fewer demonstrations than this get no outlier scores.
pub const MIN_SCORED: usize = 4;
/// 1.4826 · MAD estimates the standard deviation of normally distributed errors.
pub const MAD_SCALE: f64 = 1.4826;
/// Scores above this are flagged.
pub const OUTLIER_SCORE: f64 = 3.5;

/// What the inspector says about one demonstration (also the `per_demo` rows of `eval`'s JSON).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DemoRow {
    pub name: String,
    /// The demonstration's task in words (a LeRobot episode's), when the data gave one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub task: Option<String>,
    pub frames: usize,
    pub duration: f64,
    /// Training error e_i.
    pub nrmse: f64,
    /// Held-out error ẽ_i, once computed (`None` with fewer than 2 demonstrations).
    pub loo_nrmse: Option<f64>,
    /// Outlier score s_i, once every held-out error is known (see [`NoScores`]).
    pub score: Option<f64>,
    pub outlier: bool,
    /// √((α_i − μ_α)ᵀ Σ_α⁺ (α_i − μ_α)).
    pub mahalanobis: f64,
    /// α_i (Eq. 7), n_c entries.
    #[serde(serialize_with = "entries")]
    pub alpha: DVector<f64>,
}

/// A vector as a JSON list of its entries.
fn entries<S: serde::Serializer>(v: &DVector<f64>, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.collect_seq(v.iter())
}

/// Why a set of held-out errors has no outlier scores.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum NoScores {
    #[error("{0} demonstration(s): outlier scores need at least {MIN_SCORED}")]
    TooFew(usize),
    #[error("every held-out error is within a median absolute deviation of 0: nothing stands out")]
    NoSpread,
    #[error("the held-out errors are still being computed ({done}/{total})")]
    Pending { done: usize, total: usize },
}

/// The median; the mean of the two middle values for an even count. NaN for none.
pub fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// The modified z-scores (x_i − median) / (1.4826 · MAD) of `errors`.
pub fn outlier_scores(errors: &[f64]) -> std::result::Result<Vec<f64>, NoScores> {
    if errors.len() < MIN_SCORED {
        return Err(NoScores::TooFew(errors.len()));
    }
    let med = median(errors);
    let deviations: Vec<f64> = errors.iter().map(|e| (e - med).abs()).collect();
    let mad = median(&deviations);
    if mad.is_nan() || mad <= 0.0 {
        return Err(NoScores::NoSpread);
    }
    Ok(errors
        .iter()
        .map(|e| (e - med) / (MAD_SCALE * mad))
        .collect())
}

/// √(xᵀ Σ⁺ x) for x = a − μ under N(μ, Σ), the pseudo-inverse taken on the eigenvalues above
/// 1e-12 of the largest.
pub fn mahalanobis(gaussian: &Gaussian, a: &DVector<f64>) -> f64 {
    mahalanobis_all(gaussian, std::slice::from_ref(a))[0]
}

/// [`mahalanobis`] of each of `alphas` (one eigen-decomposition of Σ for all).
pub fn mahalanobis_all(gaussian: &Gaussian, alphas: &[DVector<f64>]) -> Vec<f64> {
    let metric = gaussian.whitening();
    alphas.iter().map(|a| metric.squared(a).sqrt()).collect()
}

/// The inspector as a resumable job: the fit (training errors, α, Mahalanobis distances) at
/// once, then one held-out demonstration per [`step`](Self::step).
#[derive(Debug, Clone)]
pub struct Inspection {
    dataset: Dataset,
    promp: ProMp,
    components: usize,
    /// What every held-out step shares; `None` with fewer than 2 demonstrations.
    folds: Option<LeaveOneOut>,
    alpha: Gaussian,
    rows: Vec<DemoRow>,
    done: usize,
    scores: std::result::Result<(), NoScores>,
}

impl Inspection {
    /// Fits the dataset and computes every training error and α with `components` principal
    /// movements, capped at the rank of the weights (and at least 1).
    pub fn new(dataset: Dataset, params: &FitParams, components: usize) -> Result<Self> {
        let promp = ProMp::fit(&dataset, params)?;
        let pm = PrincipalMovements::fit(&promp);
        Self::from_fit(dataset, promp, &pm, components)
    }

    /// The inspector of an existing fit and PCA of `dataset`.
    pub fn from_fit(
        dataset: Dataset,
        promp: ProMp,
        pm: &PrincipalMovements,
        components: usize,
    ) -> Result<Self> {
        let k = components.min(pm.eigenvalues().len()).max(1);
        let omega = pm.components(k)?;
        let alphas = alphas_of(&promp, &omega, pm.mean_weights())?;
        let alpha = alpha_gaussian(&alphas, k)?;
        let errors = primos_squared_errors(&dataset, &promp, pm, &[k])?;
        let distances = mahalanobis_all(&alpha, &alphas);
        let std = dataset.value_std();
        let rows = dataset
            .demos()
            .iter()
            .zip(alphas)
            .zip(errors.iter().zip(distances))
            .map(|((demo, a), (e, mahalanobis))| {
                Ok(DemoRow {
                    name: demo.name().to_string(),
                    task: demo.task().map(str::to_string),
                    frames: demo.frames(),
                    duration: demo.duration(),
                    nrmse: e[0].nrmse(std, &dataset)?,
                    loo_nrmse: None,
                    score: None,
                    outlier: false,
                    mahalanobis,
                    alpha: a,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let m = dataset.len();
        let folds = (m >= 2).then(|| LeaveOneOut::from_pca(pm, m));
        let scores = if m < MIN_SCORED {
            Err(NoScores::TooFew(m))
        } else {
            Err(NoScores::Pending { done: 0, total: m })
        };
        Ok(Self {
            dataset,
            promp,
            components: k,
            folds,
            alpha,
            rows,
            done: 0,
            scores,
        })
    }

    /// The demonstrations inspected (those of the fit).
    pub fn dataset(&self) -> &Dataset {
        &self.dataset
    }

    /// The n_c used.
    pub fn components(&self) -> usize {
        self.components
    }

    /// N(μ_α, Σ_α) of the demonstrations' α.
    pub fn alpha_distribution(&self) -> &Gaussian {
        &self.alpha
    }

    /// Held-out steps in all: one per demonstration (none with fewer than 2).
    pub fn total_steps(&self) -> usize {
        if self.folds.is_some() {
            self.rows.len()
        } else {
            0
        }
    }

    /// Held-out steps done.
    pub fn done_steps(&self) -> usize {
        self.done
    }

    pub fn is_done(&self) -> bool {
        self.done >= self.total_steps()
    }

    /// One row per demonstration, in dataset order.
    pub fn rows(&self) -> &[DemoRow] {
        &self.rows
    }

    /// `Ok` once the rows have scores, otherwise why they have none.
    pub fn scores(&self) -> std::result::Result<(), NoScores> {
        self.scores
    }

    /// The names of the flagged demonstrations, in dataset order.
    pub fn outliers(&self) -> Vec<&str> {
        self.rows
            .iter()
            .filter(|r| r.outlier)
            .map(|r| r.name.as_str())
            .collect()
    }

    /// Computes the next held-out error; the scores once the last is known. Does nothing once
    /// done; an error leaves the job where it was.
    pub fn step(&mut self) -> Result<()> {
        let Some(folds) = self.folds.as_ref().filter(|_| !self.is_done()) else {
            return Ok(());
        };
        let i = self.done;
        let errors = held_out_errors(&self.dataset, &self.promp, folds, i, &[self.components])?;
        let e: SquaredError = errors[0];
        self.rows[i].loo_nrmse = Some(e.nrmse(self.dataset.value_std(), &self.dataset)?);
        self.done += 1;
        let total = self.total_steps();
        if !matches!(self.scores, Err(NoScores::TooFew(_))) {
            self.scores = Err(NoScores::Pending {
                done: self.done,
                total,
            });
        }
        if self.done == total {
            self.score();
        }
        Ok(())
    }

    /// Runs every remaining step.
    pub fn run_to_end(&mut self) -> Result<()> {
        while !self.is_done() {
            self.step()?;
        }
        Ok(())
    }

    fn score(&mut self) {
        let held_out: Vec<f64> = self.rows.iter().filter_map(|r| r.loo_nrmse).collect();
        match outlier_scores(&held_out) {
            Ok(scores) => {
                for (row, s) in self.rows.iter_mut().zip(scores) {
                    row.score = Some(s + 0.0); // no −0
                    row.outlier = s > OUTLIER_SCORE;
                }
                self.scores = Ok(());
            }
            Err(why) => self.scores = Err(why),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::dataset::Demonstration;
    use crate::data::synthetic::wave_dataset;
    use crate::evaluate::loo::fold_from_scratch;
    use crate::evaluate::nrmse::reconstruct;
    use crate::fit::primos::alpha;
    use nalgebra::DMatrix;

    fn rmse(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
        ((a - b).norm_squared() / a.len() as f64).sqrt()
    }

    /// Every number of a row against a straightforward computation: the reconstruction
    /// Ψ(ω̄ + Ωα) for the training error, a PCA of the others' weights from scratch for the
    /// held-out one, a full inverse for the Mahalanobis distance.
    #[test]
    fn rows_equal_an_independent_computation() {
        let ds = wave_dataset(9, 3, 40).unwrap();
        let params = FitParams::new(6, None, 1e-6).unwrap();
        let mut job = Inspection::new(ds.clone(), &params, 3).unwrap();
        job.run_to_end().unwrap();
        let promp = ProMp::fit(&ds, &params).unwrap();
        let pm = PrincipalMovements::fit(&promp);
        let omega = pm.components(3).unwrap();
        let std = {
            let all: Vec<f64> = ds
                .demos()
                .iter()
                .flat_map(|d| d.q().iter().copied())
                .collect();
            let mean = all.iter().sum::<f64>() / all.len() as f64;
            (all.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / all.len() as f64).sqrt()
        };
        let alphas: Vec<DVector<f64>> = promp
            .fits()
            .iter()
            .map(|f| alpha(&omega, pm.mean_weights(), f, 1e-6).unwrap())
            .collect();
        let mu = alphas.iter().fold(DVector::zeros(3), |s, a| s + a) / 9.0;
        let cov = alphas.iter().fold(DMatrix::zeros(3, 3), |s, a| {
            s + (a - &mu) * (a - &mu).transpose()
        }) / 9.0;
        let inv = cov.clone().try_inverse().unwrap();
        for (i, row) in job.rows().iter().enumerate() {
            let demo = &ds.demos()[i];
            assert_eq!(row.name, demo.name());
            assert_eq!(row.frames, 40);
            let w = pm.mean_weights() + &omega * &alphas[i];
            let e = rmse(&reconstruct(&promp, demo, &w), demo.q()) / std;
            assert!((row.nrmse - e).abs() < 1e-9 * e, "{} vs {e}", row.nrmse);
            assert!((&row.alpha - &alphas[i]).abs().max() < 1e-9);
            let x = &alphas[i] - &mu;
            let maha = (x.transpose() * &inv * &x)[0].sqrt();
            assert!((row.mahalanobis - maha).abs() < 1e-7 * maha.max(1.0));
            // held out: a PCA of the other 8 from scratch, α of demonstration i under it
            let fold = fold_from_scratch(&promp, i).unwrap();
            let om = fold.components(3).unwrap();
            let a = alpha(&om, fold.mean_weights(), &promp.fits()[i], 1e-6).unwrap();
            let w = fold.mean_weights() + &om * a;
            let held = rmse(&reconstruct(&promp, demo, &w), demo.q()) / std;
            let got = row.loo_nrmse.unwrap();
            assert!((got - held).abs() < 1e-8 * held, "{got} vs {held}");
        }
        assert!(job.scores().is_ok());
    }

    #[test]
    fn scores_by_hand() {
        // median 2, deviations 1,0,0,1,8 → MAD 1
        let s = outlier_scores(&[1.0, 2.0, 2.0, 3.0, 10.0]).unwrap();
        assert!((s[4] - 8.0 / MAD_SCALE).abs() < 1e-12);
        assert!((s[0] + 1.0 / MAD_SCALE).abs() < 1e-12);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(
            outlier_scores(&[1.0, 1.0, 1.0, 5.0]),
            Err(NoScores::NoSpread)
        );
        assert_eq!(outlier_scores(&[1.0, 2.0, 3.0]), Err(NoScores::TooFew(3)));
    }

    /// A dataset of similar movements and, optionally, one offset far from the others.
    fn walks(planted: bool) -> Dataset {
        let base = wave_dataset(12, 2, 50).unwrap();
        let demos = base
            .demos()
            .iter()
            .enumerate()
            .map(|(i, d)| {
                let shift = if planted && i == 7 { 15.0 } else { 0.0 };
                Demonstration::new(d.name(), d.t().to_vec(), d.q().map(|v| v + shift)).unwrap()
            })
            .collect();
        Dataset::new(base.dofs().to_vec(), demos).unwrap()
    }

    #[test]
    fn a_planted_outlier_is_flagged_and_clean_data_flag_nothing() {
        let params = FitParams::new(8, None, 1e-6).unwrap();
        let mut job = Inspection::new(walks(true), &params, 3).unwrap();
        assert_eq!(job.total_steps(), 12);
        assert_eq!(job.scores(), Err(NoScores::Pending { done: 0, total: 12 }));
        job.step().unwrap();
        assert!(job.rows()[0].loo_nrmse.is_some() && job.rows()[1].loo_nrmse.is_none());
        job.run_to_end().unwrap();
        let names: Vec<String> = job.outliers().iter().map(|s| s.to_string()).collect();
        assert_eq!(names, vec![job.rows()[7].name.clone()]);
        assert!(job.rows()[7].score.unwrap() > OUTLIER_SCORE);

        let mut clean = Inspection::new(walks(false), &params, 3).unwrap();
        clean.run_to_end().unwrap();
        assert!(clean.scores().is_ok());
        assert!(clean.outliers().is_empty(), "{:?}", clean.rows());
    }

    #[test]
    fn few_demonstrations_get_no_scores_and_one_gets_no_held_out_error() {
        let params = FitParams::new(6, None, 1e-6).unwrap();
        let mut job = Inspection::new(wave_dataset(3, 2, 30).unwrap(), &params, 5).unwrap();
        job.run_to_end().unwrap();
        assert_eq!(job.scores(), Err(NoScores::TooFew(3)));
        assert!(
            job.rows()
                .iter()
                .all(|r| r.loo_nrmse.is_some() && r.score.is_none())
        );
        // capped at the rank (3 demonstrations: 2)
        assert_eq!(job.components(), 2);
        let mut one = Inspection::new(wave_dataset(1, 2, 30).unwrap(), &params, 5).unwrap();
        one.run_to_end().unwrap();
        assert_eq!(one.total_steps(), 0);
        assert!(one.rows()[0].loo_nrmse.is_none());
    }
}
