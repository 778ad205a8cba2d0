//! Movements conditioned on the task's context (SPEC §13): a linear-Gaussian regression of the
//! demonstrations' α (Eq. 7) on their standardised contexts c̃ = (c − m)/s,
//! α̂(c) = μ_α + Σ_αc(Σ_cc + ρI)⁻¹c̃ with covariance Σ_α − Σ_αc(Σ_cc + ρI)⁻¹Σ_cα, and the
//! ridge ρ chosen by exact leave-one-out over the α_i.

use nalgebra::{DMatrix, DVector};

use crate::math::error::{MathError, Result};
use crate::math::generate::gaussian::Gaussian;
use crate::math::numeric::linalg::symmetrize;

/// The ridge values ρ leave-one-out chooses from: 1e-4, 1e-3, …, 1e4.
pub const RIDGE_GRID: [f64; 9] = [1e-4, 1e-3, 1e-2, 1e-1, 1.0, 1e1, 1e2, 1e3, 1e4];

/// A column is dropped when its std is at most this fraction of the largest.
const CONSTANT_COLUMN: f64 = 1e-9;

/// The context model of a Pro-PriMos: the columns kept, their standardisation, the covariances
/// and the ridge.
#[derive(Debug, Clone, PartialEq)]
pub struct ContextModel {
    /// The columns used, in the file's order, and those dropped as constant.
    pub kept: Vec<String>,
    pub dropped: Vec<String>,
    /// m_j and s_j (population) of the kept columns over the demonstrations.
    pub mean: DVector<f64>,
    pub std: DVector<f64>,
    /// Σ_αc (n_c × p) and Σ_cc (p × p) of the standardised contexts.
    pub sigma_ac: DMatrix<f64>,
    pub sigma_cc: DMatrix<f64>,
    pub ridge: f64,
    /// (ρ, Σ_i ‖α̂_i − α_i‖²) for every value of the grid, when ρ was chosen (empty when given).
    pub loo: Vec<(f64, f64)>,
}

/// The population mean and std of each column of `c` (m × q).
fn moments(c: &DMatrix<f64>) -> (DVector<f64>, DVector<f64>) {
    let m = c.nrows() as f64;
    let mean = DVector::from_fn(c.ncols(), |j, _| c.column(j).sum() / m);
    let std = DVector::from_fn(c.ncols(), |j, _| {
        (c.column(j)
            .iter()
            .map(|v| (v - mean[j]).powi(2))
            .sum::<f64>()
            / m)
            .sqrt()
    });
    (mean, std)
}

/// (Σ_αc, Σ_cc) of `alphas` (rows of `a`, m × n_c) on contexts `c` (m × p) standardised with
/// `mean` and `std` (a column of std 0 standardises to 0).
fn covariances(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    mean: &DVector<f64>,
    std: &DVector<f64>,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let m = a.nrows() as f64;
    let mu = DVector::from_fn(a.ncols(), |j, _| a.column(j).sum() / m);
    let centred = DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)] - mu[j]);
    let tilde = standardised(c, mean, std);
    let mut sigma_cc = tilde.transpose() * &tilde / m;
    symmetrize(&mut sigma_cc);
    (centred.transpose() * &tilde / m, sigma_cc)
}

/// Contexts (rows) standardised: (c − m)/s, 0 where s is 0.
fn standardised(c: &DMatrix<f64>, mean: &DVector<f64>, std: &DVector<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(c.nrows(), c.ncols(), |i, j| {
        if std[j] > 0.0 {
            (c[(i, j)] - mean[j]) / std[j]
        } else {
            0.0
        }
    })
}

/// (Σ_cc + ρI)⁻¹ b, Σ_cc positive semi-definite and ρ > 0.
fn ridge_solve(sigma_cc: &DMatrix<f64>, ridge: f64, b: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let mut k = sigma_cc.clone();
    for j in 0..k.nrows() {
        k[(j, j)] += ridge;
    }
    let chol = k.cholesky().ok_or(MathError::Singular {
        what: "the context regression (Σ_cc + ρI)",
    })?;
    Ok(chol.solve(b))
}

impl ContextModel {
    /// Fits the context model of `alphas` (one per demonstration, Eq. 7) on `contexts` (m × q,
    /// columns `names`); ρ as given, or chosen on [`RIDGE_GRID`] by exact leave-one-out.
    pub fn fit(
        names: &[String],
        contexts: &DMatrix<f64>,
        alphas: &[DVector<f64>],
        ridge: Option<f64>,
    ) -> Result<Self> {
        let m = alphas.len();
        if contexts.nrows() != m || names.len() != contexts.ncols() {
            return Err(MathError::WrongLength {
                what: "context rows (one per demonstration)",
                expected: m,
                got: contexts.nrows(),
            });
        }
        if let Some(r) = ridge
            && !(r.is_finite() && r > 0.0)
        {
            return Err(MathError::BadContextRidge(r));
        }
        let (_, std) = moments(contexts);
        let largest = std.iter().copied().fold(0.0, f64::max);
        let keep: Vec<usize> = (0..names.len())
            .filter(|&j| std[j] > CONSTANT_COLUMN * largest)
            .collect();
        let dropped = (0..names.len())
            .filter(|j| !keep.contains(j))
            .map(|j| names[j].clone())
            .collect();
        let c = contexts.select_columns(&keep);
        let nc = alphas.first().map_or(0, |a| a.len());
        let a = DMatrix::from_fn(m, nc, |i, j| alphas[i][j]);
        let (mean, std) = moments(&c);
        let (sigma_ac, sigma_cc) = covariances(&a, &c, &mean, &std);
        let (ridge, loo) = match ridge {
            Some(r) => (r, Vec::new()),
            None => {
                let loo = RIDGE_GRID
                    .iter()
                    .map(|&r| Ok((r, leave_one_out(&a, &c, r)?)))
                    .collect::<Result<Vec<_>>>()?;
                // the least error, the smallest ρ on ties
                let best = loo
                    .iter()
                    .fold(loo[0], |b, &(r, e)| if e < b.1 { (r, e) } else { b });
                (best.0, loo)
            }
        };
        Ok(Self {
            kept: keep.iter().map(|&j| names[j].clone()).collect(),
            dropped,
            mean,
            std,
            sigma_ac,
            sigma_cc,
            ridge,
            loo,
        })
    }

    /// c̃ of a context given for the kept columns.
    pub fn standardise(&self, c: &[f64]) -> DVector<f64> {
        DVector::from_fn(self.kept.len(), |j, _| {
            if self.std[j] > 0.0 {
                (c[j] - self.mean[j]) / self.std[j]
            } else {
                0.0
            }
        })
    }

    /// N(α̂(c), Σ_α − Σ_αc(Σ_cc + ρI)⁻¹Σ_cα) for the α distribution `alpha` and the context `c`
    /// of the kept columns, at ridge `ridge` (the model's unless given).
    pub fn predict(&self, alpha: &Gaussian, c: &[f64], ridge: Option<f64>) -> Result<Gaussian> {
        if c.len() != self.kept.len() {
            return Err(MathError::WrongLength {
                what: "context values (one per kept column)",
                expected: self.kept.len(),
                got: c.len(),
            });
        }
        let rho = ridge.unwrap_or(self.ridge);
        if !(rho.is_finite() && rho > 0.0) {
            return Err(MathError::BadContextRidge(rho));
        }
        let ct = DMatrix::from_column_slice(c.len(), 1, self.standardise(c).as_slice());
        let gain = ridge_solve(&self.sigma_cc, rho, &self.sigma_ac.transpose())?; // (Σ_cc+ρI)⁻¹Σ_cα
        let mean = &alpha.mean + &self.sigma_ac * ridge_solve(&self.sigma_cc, rho, &ct)?.column(0);
        let mut cov = &alpha.cov - &self.sigma_ac * gain;
        symmetrize(&mut cov);
        Gaussian::new(mean, cov)
    }
}

/// Σ_i ‖α̂_i − α_i‖² with fold i's standardisation and covariances from the others (the α_i
/// kept: the PCA is not refitted).
fn leave_one_out(a: &DMatrix<f64>, c: &DMatrix<f64>, ridge: f64) -> Result<f64> {
    let m = a.nrows();
    if m < 3 {
        return Err(MathError::TooFewForContexts(m));
    }
    let mut total = 0.0;
    for i in 0..m {
        let others: Vec<usize> = (0..m).filter(|&k| k != i).collect();
        let (ao, co) = (a.select_rows(&others), c.select_rows(&others));
        let (mean, std) = moments(&co);
        let (sigma_ac, sigma_cc) = covariances(&ao, &co, &mean, &std);
        let mu = DVector::from_fn(a.ncols(), |j, _| ao.column(j).sum() / (m - 1) as f64);
        let ci = standardised(&c.rows(i, 1).into_owned(), &mean, &std).transpose();
        let predicted = mu + &sigma_ac * ridge_solve(&sigma_cc, ridge, &ci)?.column(0);
        total += (predicted - a.row(i).transpose()).norm_squared();
    }
    Ok(total)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small family: α depends on two context columns (and noise), a third column constant.
    fn family(m: usize) -> (Vec<String>, DMatrix<f64>, Vec<DVector<f64>>) {
        let mut rng = crate::math::numeric::rng::Rng::new(5);
        let c = DMatrix::from_fn(m, 3, |i, j| match j {
            0 => rng.normal() * 2.0 + 1.0,
            1 => (i as f64).sin() * 0.5,
            _ => 7.0,
        });
        let alphas = (0..m)
            .map(|i| {
                DVector::from_vec(vec![
                    0.8 * c[(i, 0)] - 0.3 * c[(i, 1)] + 0.1 * rng.normal(),
                    -0.5 * c[(i, 1)] + 0.2 * rng.normal(),
                ])
            })
            .collect();
        (vec!["c0".into(), "c1".into(), "c2".into()], c, alphas)
    }

    /// Σ's written as the sums of SPEC §13, loop by loop.
    fn by_hand(
        c: &DMatrix<f64>,
        a: &[DVector<f64>],
        cols: &[usize],
    ) -> (DMatrix<f64>, DMatrix<f64>, DVector<f64>, Vec<Vec<f64>>) {
        let m = a.len() as f64;
        let p = cols.len();
        let nc = a[0].len();
        let mut mean = vec![0.0; p];
        let mut sd = vec![0.0; p];
        for (k, &j) in cols.iter().enumerate() {
            mean[k] = (0..a.len()).map(|i| c[(i, j)]).sum::<f64>() / m;
            sd[k] = ((0..a.len())
                .map(|i| (c[(i, j)] - mean[k]).powi(2))
                .sum::<f64>()
                / m)
                .sqrt();
        }
        let tilde: Vec<Vec<f64>> = (0..a.len())
            .map(|i| {
                (0..p)
                    .map(|k| (c[(i, cols[k])] - mean[k]) / sd[k])
                    .collect()
            })
            .collect();
        let mut mu = DVector::zeros(nc);
        for x in a {
            mu += x / m;
        }
        let mut sac = DMatrix::zeros(nc, p);
        let mut scc = DMatrix::zeros(p, p);
        for i in 0..a.len() {
            for r in 0..nc {
                for k in 0..p {
                    sac[(r, k)] += (a[i][r] - mu[r]) * tilde[i][k] / m;
                }
            }
            for k in 0..p {
                for l in 0..p {
                    scc[(k, l)] += tilde[i][k] * tilde[i][l] / m;
                }
            }
        }
        (sac, scc, mu, vec![mean, sd])
    }

    #[test]
    fn the_covariances_are_the_sums_and_a_constant_column_is_dropped() {
        let (names, c, alphas) = family(12);
        let model = ContextModel::fit(&names, &c, &alphas, Some(0.5)).unwrap();
        assert_eq!(model.kept, ["c0", "c1"]);
        assert_eq!(model.dropped, ["c2"]);
        let (sac, scc, _, ms) = by_hand(&c, &alphas, &[0, 1]);
        assert!((model.sigma_ac - sac).abs().max() < 1e-12);
        assert!((model.sigma_cc - scc).abs().max() < 1e-12);
        assert!(
            (model.mean[1] - ms[0][1]).abs() < 1e-14 && (model.std[0] - ms[1][0]).abs() < 1e-14
        );
    }

    /// The conditional of the joint Gaussian over (α, c̃), cov [[Σ_α, Σ_αc], [Σ_cα, Σ_cc + ρI]],
    /// another way: through its precision matrix Λ, cov = Λ_αα⁻¹, mean = μ_α − Λ_αα⁻¹Λ_αc c̃.
    #[test]
    fn the_prediction_is_the_joint_gaussians_conditional_by_its_precision() {
        let (names, c, alphas) = family(15);
        let model = ContextModel::fit(&names, &c, &alphas, Some(0.3)).unwrap();
        let (sac, scc, mu, _) = by_hand(&c, &alphas, &[0, 1]);
        let m = alphas.len() as f64;
        let mut sa = DMatrix::zeros(2, 2);
        for x in &alphas {
            sa += (x - &mu) * (x - &mu).transpose() / m;
        }
        let alpha = Gaussian::new(mu.clone(), sa.clone()).unwrap();
        let query = [2.5, -0.1];
        let got = model.predict(&alpha, &query, None).unwrap();
        let mut joint = DMatrix::zeros(4, 4);
        joint.view_mut((0, 0), (2, 2)).copy_from(&sa);
        joint.view_mut((0, 2), (2, 2)).copy_from(&sac);
        joint.view_mut((2, 0), (2, 2)).copy_from(&sac.transpose());
        joint
            .view_mut((2, 2), (2, 2))
            .copy_from(&(scc + DMatrix::identity(2, 2) * 0.3));
        let lambda = joint.try_inverse().unwrap();
        let laa = lambda.view((0, 0), (2, 2)).into_owned();
        let lac = lambda.view((0, 2), (2, 2)).into_owned();
        let cov = laa.clone().try_inverse().unwrap();
        let ct = model.standardise(&query);
        let mean = &mu - &cov * lac * ct;
        assert!((got.mean - mean).abs().max() < 1e-10);
        assert!((got.cov - cov).abs().max() < 1e-10);
    }

    /// The chosen ρ's errors against refitting the context model on the others for every fold.
    #[test]
    fn the_ridge_is_chosen_by_leave_one_out_against_brute_force_refits() {
        let (names, c, alphas) = family(14);
        let model = ContextModel::fit(&names, &c, &alphas, None).unwrap();
        assert_eq!(model.loo.len(), RIDGE_GRID.len());
        for &(rho, err) in &model.loo {
            let mut brute = 0.0;
            for i in 0..alphas.len() {
                let others: Vec<usize> = (0..alphas.len()).filter(|&k| k != i).collect();
                let a: Vec<DVector<f64>> = others.iter().map(|&k| alphas[k].clone()).collect();
                let fold =
                    ContextModel::fit(&names, &c.select_rows(&others), &a, Some(rho)).unwrap();
                let (_, _, mu, _) = by_hand(&c.select_rows(&others), &a, &[0, 1]);
                let g = Gaussian::new(mu, DMatrix::identity(2, 2)).unwrap();
                let query: Vec<f64> = [0, 1].iter().map(|&j| c[(i, j)]).collect();
                brute += (fold.predict(&g, &query, None).unwrap().mean - &alphas[i]).norm_squared();
            }
            assert!(
                (err - brute).abs() < 1e-9 * brute.max(1.0),
                "ρ = {rho}: {err} vs {brute}"
            );
        }
        let best = model.loo.iter().map(|l| l.1).fold(f64::INFINITY, f64::min);
        let first_best = model.loo.iter().find(|l| l.1 == best).unwrap().0;
        assert_eq!(model.ridge, first_best);
        assert!(
            model.ridge < 1e4,
            "the context explains α: little ridge ({})",
            model.ridge
        );
    }
}
