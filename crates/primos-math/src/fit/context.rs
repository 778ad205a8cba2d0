//! Movements conditioned on the task's context (SPEC §13): a linear-Gaussian regression of the
//! demonstrations' α (Eq. 7) on their standardised contexts c̃ = (c − m)/s,
//! α̂(c) = μ_α + Σ_αc(Σ_cc + ρI)⁻¹c̃ with covariance Σ_α − Σ_αc(Σ_cc + ρI)⁻¹Σ_cα, and the
//! ridge ρ chosen by exact leave-one-out over the α_i.

use nalgebra::{DMatrix, DVector};

use crate::error::{MathError, Result};
use crate::generate::gaussian::Gaussian;
use crate::numeric::linalg::symmetrize;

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
        let (mean, std) = moments(contexts);
        // a spread past what f64 holds (a cell of 1e308) would make every other column look
        // constant beside it: refused, in words
        if let Some(j) = (0..names.len()).find(|&j| !(mean[j].is_finite() && std[j].is_finite())) {
            return Err(MathError::ContextTooLarge(names[j].clone()));
        }
        let largest = std.iter().copied().fold(0.0, f64::max);
        let keep: Vec<usize> = (0..names.len())
            .filter(|&j| std[j] > CONSTANT_COLUMN * largest)
            .collect();
        let dropped = (0..names.len())
            .filter(|j| !keep.contains(j))
            .map(|j| names[j].clone())
            .collect();
        if keep.is_empty() {
            return Err(MathError::ConstantContexts(names.join(", ")));
        }
        let c = contexts.select_columns(&keep);
        let nc = alphas.first().map_or(0, |a| a.len());
        let a = DMatrix::from_fn(m, nc, |i, j| alphas[i][j]);
        let (mean, std) = moments(&c);
        let (sigma_ac, sigma_cc) = covariances(&a, &c, &mean, &std);
        let (ridge, loo) = match ridge {
            Some(r) => (r, Vec::new()),
            None => {
                let errors = leave_one_out(&a, &c, &RIDGE_GRID)?;
                let loo: Vec<(f64, f64)> = RIDGE_GRID.iter().copied().zip(errors).collect();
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

    /// Checks stored parts against a model of `nc` components: the shapes, stds > 0, ρ > 0.
    pub fn check_shape(&self, nc: usize) -> Result<()> {
        let p = self.kept.len();
        let bad = |what: String| Err(MathError::ContextShape(what));
        if p == 0 {
            return bad("no context column is kept".into());
        }
        if self.mean.len() != p || self.std.len() != p {
            return bad(format!(
                "{p} columns but {} means and {} stds",
                self.mean.len(),
                self.std.len()
            ));
        }
        if self.sigma_ac.shape() != (nc, p) {
            return bad(format!(
                "sigma_ac is {}×{}, not components × columns ({nc}×{p})",
                self.sigma_ac.nrows(),
                self.sigma_ac.ncols()
            ));
        }
        if self.sigma_cc.shape() != (p, p) {
            return bad(format!("sigma_cc is not {p}×{p}"));
        }
        if let Some(j) = (0..p).find(|&j| !(self.std[j].is_finite() && self.std[j] > 0.0)) {
            return bad(format!(
                "the std of column '{}' is {}, not > 0",
                self.kept[j], self.std[j]
            ));
        }
        if !(self.ridge.is_finite() && self.ridge > 0.0) {
            return Err(MathError::BadContextRidge(self.ridge));
        }
        let all = self
            .mean
            .iter()
            .chain(self.sigma_ac.iter())
            .chain(self.sigma_cc.iter());
        if all.into_iter().any(|v| !v.is_finite()) {
            return bad("a mean or covariance entry is not a finite number".into());
        }
        Ok(())
    }

    /// The kept columns' values of a row whose columns are `names` (columns the model dropped,
    /// or does not know, are passed over); `None` names the first kept column missing.
    pub fn values_for<'a>(
        &'a self,
        names: &[String],
        row: &[f64],
    ) -> std::result::Result<Vec<f64>, &'a str> {
        self.kept
            .iter()
            .map(|k| {
                names
                    .iter()
                    .position(|n| n == k)
                    .map(|j| row[j])
                    .ok_or(k.as_str())
            })
            .collect()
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

/// Where a frame's origin lies in another: the translation o that best carries points `world`
/// (the robot's frame) onto the same points `framed` (measured in the contexts' frame),
/// framed_i ≈ world_i + o, by least squares — o = mean_i (framed_i − world_i) — with the mean
/// distance ‖framed_i − world_i − o‖ left over. `None` without a pair.
pub fn frame_offset(framed: &[[f64; 3]], world: &[[f64; 3]]) -> Option<([f64; 3], f64)> {
    let m = framed.len().min(world.len());
    if m == 0 {
        return None;
    }
    let mut o = [0.0; 3];
    for (f, w) in framed.iter().zip(world) {
        for k in 0..3 {
            o[k] += (f[k] - w[k]) / m as f64;
        }
    }
    let residual = framed
        .iter()
        .zip(world)
        .map(|(f, w)| {
            (0..3)
                .map(|k| (f[k] - w[k] - o[k]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .sum::<f64>()
        / m as f64;
    Some((o, residual))
}

/// Σ_i ‖α̂_i − α_i‖² for every ρ of `grid`, fold i standardised and its covariances from the
/// others (the α_i kept: the PCA is not refitted).
///
/// Exact, without refitting: with the full set's mean m̄, population covariance C and cross
/// covariance C_αc, and d = c_i − m̄, e = α_i − μ_α, a = m/(m−1), b = m/(m−1)², the others'
/// are C' = aC − b·ddᵀ and C'_αc = aC_αc − b·edᵀ, their std D' = √diag C', and
/// c̃_i = D'⁻¹(c_i − m') = a·D'⁻¹d. So fold i needs only its correlation matrix Σ' = D'⁻¹C'D'⁻¹,
/// one Cholesky factor of Σ' + ρI per ρ, and α̂_i − α_i = −a·e + C'_αc D'⁻¹ (Σ' + ρI)⁻¹ c̃_i.
/// A fold where a kept column barely varies over the others is refitted instead.
fn leave_one_out(a: &DMatrix<f64>, c: &DMatrix<f64>, grid: &[f64]) -> Result<Vec<f64>> {
    let m = a.nrows();
    if m < 3 {
        return Err(MathError::TooFewForContexts(m));
    }
    let (p, nc) = (c.ncols(), a.ncols());
    let mf = m as f64;
    let (mean, _) = moments(c);
    let mu = DVector::from_fn(nc, |j, _| a.column(j).sum() / mf);
    let dc = DMatrix::from_fn(m, p, |i, j| c[(i, j)] - mean[j]);
    let da = DMatrix::from_fn(m, nc, |i, j| a[(i, j)] - mu[j]);
    let cov = dc.transpose() * &dc / mf;
    let cross = da.transpose() * &dc / mf;
    let (ra, rb) = (mf / (mf - 1.0), mf / ((mf - 1.0) * (mf - 1.0)));
    let folds: Vec<usize> = (0..m).collect();
    let per_fold = crate::numeric::parallel::map(&folds, |&i| {
        let d: Vec<f64> = dc.row(i).iter().copied().collect();
        let e: Vec<f64> = da.row(i).iter().copied().collect();
        let var: Vec<f64> = (0..p)
            .map(|j| ra * cov[(j, j)] - rb * d[j] * d[j])
            .collect();
        if (0..p).any(|j| var[j].is_nan() || var[j] <= 1e-10 * ra * cov[(j, j)]) {
            return grid.iter().map(|&r| fold_by_refit(a, c, i, r)).collect();
        }
        let sd: Vec<f64> = var.iter().map(|v| v.sqrt()).collect();
        // Σ' (column-major, full) and c̃_i
        let corr: Vec<f64> = (0..p * p)
            .map(|k| {
                let (r, col) = (k % p, k / p);
                (ra * cov[(r, col)] - rb * d[r] * d[col]) / (sd[r] * sd[col])
            })
            .collect();
        let ct: Vec<f64> = (0..p).map(|j| ra * d[j] / sd[j]).collect();
        // the rows of C'_αc D'⁻¹
        let gain: Vec<Vec<f64>> = (0..nc)
            .map(|r| {
                (0..p)
                    .map(|j| (ra * cross[(r, j)] - rb * e[r] * d[j]) / sd[j])
                    .collect()
            })
            .collect();
        let mut factor = vec![0.0; p * p];
        grid.iter()
            .map(|&rho| {
                let y = shifted_solve(&corr, p, rho, &ct, &mut factor)?;
                Ok((0..nc)
                    .map(|r| {
                        let pred: f64 = gain[r].iter().zip(&y).map(|(g, v)| g * v).sum();
                        (pred - ra * e[r]).powi(2)
                    })
                    .sum::<f64>())
            })
            .collect::<Result<Vec<f64>>>()
    });
    let mut total = vec![0.0; grid.len()];
    for fold in per_fold {
        for (t, v) in total.iter_mut().zip(fold?) {
            *t += v;
        }
    }
    Ok(total)
}

/// (S + ρI)⁻¹ b for a symmetric positive semi-definite `s` (p×p, column-major) and ρ > 0, by a
/// Cholesky factor written into `factor` (the lower triangle, column by column, so that each
/// update is one contiguous run).
fn shifted_solve(s: &[f64], p: usize, rho: f64, b: &[f64], factor: &mut [f64]) -> Result<Vec<f64>> {
    factor.copy_from_slice(s);
    for k in 0..p {
        factor[k * p + k] += rho;
    }
    for k in 0..p {
        let pivot = factor[k * p + k];
        if pivot.is_nan() || pivot <= 0.0 {
            return Err(MathError::Singular {
                what: "the context regression (Σ_cc + ρI)",
            });
        }
        let l = pivot.sqrt();
        let (done, rest) = factor.split_at_mut((k + 1) * p);
        let col = &mut done[k * p..];
        col[k] = l;
        for v in &mut col[k + 1..] {
            *v /= l;
        }
        for j in k + 1..p {
            let ljk = col[j];
            let target = &mut rest[(j - k - 1) * p + j..(j - k) * p];
            for (t, v) in target.iter_mut().zip(&col[j..]) {
                *t -= ljk * v;
            }
        }
    }
    // L y = b, then Lᵀ x = y
    let mut x = b.to_vec();
    for k in 0..p {
        x[k] /= factor[k * p + k];
        let xk = x[k];
        for (xi, l) in x[k + 1..]
            .iter_mut()
            .zip(&factor[k * p + k + 1..(k + 1) * p])
        {
            *xi -= l * xk;
        }
    }
    for k in (0..p).rev() {
        let dot: f64 = x[k + 1..]
            .iter()
            .zip(&factor[k * p + k + 1..(k + 1) * p])
            .map(|(xi, l)| xi * l)
            .sum();
        x[k] = (x[k] - dot) / factor[k * p + k];
    }
    Ok(x)
}

/// ‖α̂_i − α_i‖² of fold i at ρ by fitting the others' standardisation and covariances anew
/// (a kept column constant over them standardises to 0).
fn fold_by_refit(a: &DMatrix<f64>, c: &DMatrix<f64>, i: usize, ridge: f64) -> Result<f64> {
    let m = a.nrows();
    let others: Vec<usize> = (0..m).filter(|&k| k != i).collect();
    let (ao, co) = (a.select_rows(&others), c.select_rows(&others));
    let (mean, std) = moments(&co);
    let (sigma_ac, sigma_cc) = covariances(&ao, &co, &mean, &std);
    let mu = DVector::from_fn(a.ncols(), |j, _| ao.column(j).sum() / (m - 1) as f64);
    let ci = standardised(&c.rows(i, 1).into_owned(), &mean, &std).transpose();
    let predicted = mu + &sigma_ac * ridge_solve(&sigma_cc, ridge, &ci)?.column(0);
    Ok((predicted - a.row(i).transpose()).norm_squared())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_offset_is_the_mean_difference_and_its_residual_the_mean_distance_left() {
        // by hand: differences (1, 2, 3) + (0.1, 0, 0) and (1, 2, 3) − (0.1, 0, 0)
        let world = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]];
        let framed = [[1.1, 2.0, 3.0], [1.9, 3.0, 4.0]];
        let (o, r) = frame_offset(&framed, &world).unwrap();
        for (k, want) in [1.0, 2.0, 3.0].into_iter().enumerate() {
            assert!((o[k] - want).abs() < 1e-12, "{o:?}");
        }
        assert!((r - 0.1).abs() < 1e-12, "{r}");
        // least squares: no other offset leaves a smaller sum of squares
        let sq = |o: [f64; 3]| -> f64 {
            framed
                .iter()
                .zip(&world)
                .map(|(f, w)| (0..3).map(|k| (f[k] - w[k] - o[k]).powi(2)).sum::<f64>())
                .sum()
        };
        for d in [[1e-3, 0.0, 0.0], [0.0, -1e-3, 0.0], [0.0, 0.0, 1e-3]] {
            assert!(sq([o[0] + d[0], o[1] + d[1], o[2] + d[2]]) > sq(o));
        }
        assert_eq!(frame_offset(&[], &[]), None);
    }

    /// A small family: α depends on two context columns (and noise), a third column constant.
    fn family(m: usize) -> (Vec<String>, DMatrix<f64>, Vec<DVector<f64>>) {
        let mut rng = crate::numeric::rng::Rng::new(5);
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

    #[test]
    fn a_column_too_large_to_square_is_refused_not_taken_for_the_only_varying_one() {
        let (names, mut c, alphas) = family(12);
        c[(3, 1)] = 1e308;
        let e = ContextModel::fit(&names, &c, &alphas, Some(0.5)).unwrap_err();
        assert_eq!(e, MathError::ContextTooLarge("c1".into()));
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

    /// A column that varies only through one demonstration: in that fold it is constant over
    /// the others (refitted, the column standardised to 0), elsewhere the closed form applies;
    /// both against refitting the context model on the others.
    #[test]
    fn a_fold_whose_column_is_constant_over_the_others_matches_refitting() {
        let (_, c, alphas) = family(10);
        let c = DMatrix::from_fn(10, 2, |i, j| match j {
            0 => c[(i, 0)],
            _ => f64::from(u8::from(i == 6)),
        });
        let names = vec!["c0".to_string(), "spike".to_string()];
        let a = DMatrix::from_fn(10, 2, |i, j| alphas[i][j]);
        for &rho in &[1e-3, 1.0] {
            let fast = leave_one_out(&a, &c, &[rho]).unwrap()[0];
            let mut brute = 0.0;
            for i in 0..10 {
                let others: Vec<usize> = (0..10).filter(|&k| k != i).collect();
                let fold_alphas: Vec<DVector<f64>> =
                    others.iter().map(|&k| alphas[k].clone()).collect();
                let fold =
                    ContextModel::fit(&names, &c.select_rows(&others), &fold_alphas, Some(rho))
                        .unwrap();
                let row: Vec<f64> = c.row(i).iter().copied().collect();
                let query = fold.values_for(&names, &row).unwrap();
                let (_, _, mu, _) = by_hand(&c.select_rows(&others), &fold_alphas, &[0]);
                let g = Gaussian::new(mu, DMatrix::identity(2, 2)).unwrap();
                brute += (fold.predict(&g, &query, None).unwrap().mean - &alphas[i]).norm_squared();
            }
            assert!(
                (fast - brute).abs() < 1e-9 * brute,
                "ρ = {rho}: {fast} vs {brute}"
            );
        }
    }
}
