//! Principal movements (SPEC §4, Eqs. 5–7 and 13): PCA over the weight vectors gives the mean
//! movement ω̄ and Ω = [v₁√|λ₁| … v_nc√|λ_nc|]; every movement is τ = Ψ(ω̄ + Ωα).

use nalgebra::{DMatrix, DVector};

use crate::error::{MathError, Result};
use crate::fit::promp::ProMp;
use crate::fit::ridge::DemoFit;
use crate::numeric::linalg::{apply_sign_rule, cholesky_solve};

/// Eigenvalues below this fraction of the largest are treated as zero (rank cut-off).
pub(crate) const RANK_TOLERANCE: f64 = 1e-12;
/// Eigenvalues below this fraction of the mean squared weight are zero: a standard deviation
/// under 10⁻¹⁰ of the weights' own size is round-off, not variation.
const ABSOLUTE_TOLERANCE: f64 = 1e-20;

/// ω̄ and every principal movement with a non-zero eigenvalue, sorted by decreasing λ.
#[derive(Debug, Clone, PartialEq)]
pub struct PrincipalMovements {
    mean_weights: DVector<f64>,
    /// Unit eigenvectors v_i as columns, (n·d)×rank, sign rule applied.
    directions: DMatrix<f64>,
    eigenvalues: Vec<f64>,
    total_variance: f64,
}

impl PrincipalMovements {
    /// PCA of a ProMP's weights (Eq. 13 with ω̄ = μ_ω).
    pub fn fit(promp: &ProMp) -> Self {
        Self::from_weights(promp.mean().clone(), &promp.centred_weights())
    }

    /// PCA of centred weights X ((n·d)×m) around `mean`.
    ///
    /// When m < n·d the non-zero eigenpairs of Σ_ω = XXᵀ/m come from the m×m Gram matrix
    /// K = XᵀX/m: K u = λu gives v = Xu/√(mλ). Otherwise Σ_ω is decomposed directly.
    pub fn from_weights(mean: DVector<f64>, centred: &DMatrix<f64>) -> Self {
        let (dim, m) = centred.shape();
        let total_variance = centred.iter().map(|x| x * x).sum::<f64>() / m.max(1) as f64;
        let (mut pairs, vectors_from_gram) = if m < dim {
            let mut k = centred.tr_mul(centred);
            k /= m as f64;
            crate::numeric::linalg::symmetrize(&mut k);
            (sorted_pairs(k), true)
        } else {
            let mut cov = crate::numeric::linalg::outer_gram(centred);
            cov /= m as f64;
            crate::numeric::linalg::symmetrize(&mut cov);
            (sorted_pairs(cov), false)
        };
        retain_nonzero(&mut pairs, &mean);
        if vectors_from_gram {
            for (lambda, u) in pairs.iter_mut() {
                *u = centred * &*u / (m as f64 * *lambda).sqrt();
            }
        }
        Self::from_eigenpairs(mean, pairs, total_variance)
    }

    /// ω̄ and the eigenpairs (λ, v) of Σ_ω, largest first, with trace Σ_ω: eigenvalues that are
    /// zero up to round-off are dropped, vectors are normalized and get the sign rule. Also
    /// what leave-one-out builds each fold from (then with the top eigenpairs only).
    pub(crate) fn from_eigenpairs(
        mean: DVector<f64>,
        mut pairs: Vec<(f64, DVector<f64>)>,
        total_variance: f64,
    ) -> Self {
        let dim = mean.len();
        retain_nonzero(&mut pairs, &mean);
        let mut directions = DMatrix::zeros(dim, pairs.len());
        let mut eigenvalues = Vec::with_capacity(pairs.len());
        for (c, (lambda, mut v)) in pairs.into_iter().enumerate() {
            // renormalize: the Gram route loses a little orthonormality for small λ
            let norm = v.norm();
            if norm > 0.0 {
                v /= norm;
            }
            apply_sign_rule(v.as_mut_slice());
            directions.set_column(c, &v);
            eigenvalues.push(lambda);
        }
        Self {
            mean_weights: mean,
            directions,
            eigenvalues,
            total_variance,
        }
    }

    /// ω̄.
    pub fn mean_weights(&self) -> &DVector<f64> {
        &self.mean_weights
    }
    /// Non-zero eigenvalues λ_i, decreasing.
    pub fn eigenvalues(&self) -> &[f64] {
        &self.eigenvalues
    }
    /// Rank of Σ_ω (number of non-zero eigenvalues).
    pub fn rank(&self) -> usize {
        self.eigenvalues.len()
    }
    /// Unit eigenvectors v_i as columns.
    pub fn directions(&self) -> &DMatrix<f64> {
        &self.directions
    }
    /// trace Σ_ω = Σ_i λ_i.
    pub fn total_variance(&self) -> f64 {
        self.total_variance
    }
    /// Dimension n·d.
    pub fn weight_dim(&self) -> usize {
        self.mean_weights.len()
    }

    /// Ω with `nc` columns (Eq. 13). Components beyond the rank have λ = 0 and are zero columns.
    pub fn components(&self, nc: usize) -> Result<DMatrix<f64>> {
        let dim = self.weight_dim();
        if nc == 0 {
            return Err(MathError::NoComponents);
        }
        if nc > dim {
            return Err(MathError::TooManyComponents {
                asked: nc,
                max: dim,
            });
        }
        let mut omega = DMatrix::zeros(dim, nc);
        for c in 0..nc.min(self.rank()) {
            omega.set_column(
                c,
                &(self.directions.column(c) * self.eigenvalues[c].abs().sqrt()),
            );
        }
        Ok(omega)
    }

    /// Σ_{i≤nc} λ_i / Σ_i λ_i; 1 when the weights do not vary at all.
    pub fn explained_variance(&self, nc: usize) -> f64 {
        if self.total_variance <= 0.0 || self.rank() == 0 {
            return 1.0;
        }
        let part: f64 = self.eigenvalues.iter().take(nc).sum();
        (part / self.total_variance).min(1.0)
    }
}

/// Drops eigenvalues that are zero up to round-off: relative to the largest eigenvalue, and
/// absolutely relative to the size of the weights themselves (identical demonstrations).
fn retain_nonzero(pairs: &mut Vec<(f64, DVector<f64>)>, mean: &DVector<f64>) {
    let top = pairs.first().map_or(0.0, |p| p.0);
    let weight_scale = mean.norm_squared() / mean.len().max(1) as f64;
    let floor = (top * RANK_TOLERANCE).max(weight_scale * ABSOLUTE_TOLERANCE);
    pairs.retain(|p| p.0 > 0.0 && p.0 > floor);
}

pub(crate) fn sorted_pairs(sym: DMatrix<f64>) -> Vec<(f64, DVector<f64>)> {
    let eig = sym.symmetric_eigen();
    let mut pairs: Vec<(f64, DVector<f64>)> = eig
        .eigenvalues
        .iter()
        .enumerate()
        .map(|(i, &l)| (l, eig.eigenvectors.column(i).into_owned()))
        .collect();
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
    pairs
}

/// Eq. 7: α = (ΩᵀΨᵀΨΩ + λI)⁻¹ ΩᵀΨᵀ(τ − Ψω̄), from a demonstration's ΦᵀΦ and Φᵀq.
///
/// With Ψ = I_d ⊗ Φ, ΩᵀΨᵀΨΩ = Σ_d Ω_dᵀ(ΦᵀΦ)Ω_d and ΩᵀΨᵀτ = Σ_d Ω_dᵀΦᵀτ_d, where Ω_d are
/// the n rows of Ω for DoF d. Zero columns of Ω (beyond the rank) get α = 0.
pub fn alpha(
    omega: &DMatrix<f64>,
    mean: &DVector<f64>,
    fit: &DemoFit,
    ridge: f64,
) -> Result<DVector<f64>> {
    let mut out =
        NormalEquations::new(omega, &fit.gram, mean).alphas(fit, ridge, &[omega.ncols()])?;
    Ok(out.pop().unwrap_or_else(|| DVector::zeros(omega.ncols())))
}

/// Eq. 7's normal equations for one Ω, ω̄ and time grid: the left side Σ_d Ω_dᵀ(ΦᵀΦ)Ω_d over
/// Ω's non-zero columns and the part Σ_d Ω_dᵀ(ΦᵀΦ)ω̄_d of the right side that does not depend on
/// the demonstration, so demonstrations recorded on one grid share them. The equations of Ω's
/// first k columns are its leading block, so α for several k come from one left side.
#[derive(Debug, Clone)]
pub struct NormalEquations {
    active: Vec<usize>,
    /// Ω's active columns, (n·d)×k.
    omega: DMatrix<f64>,
    lhs: DMatrix<f64>,
    offset: DVector<f64>,
    /// The factored left sides of the first ridge and component counts solved for: every
    /// demonstration on the grid solves the same systems, factored once (see [`Factored`]).
    factored: std::sync::OnceLock<Factored>,
}

/// Eq. 7's left sides for one ridge and the first k of Ω's columns, every k asked for: the
/// ridge added and each factored once, for every demonstration on the grid.
#[derive(Debug, Clone)]
struct Factored {
    ridge: u64,
    ks: Vec<usize>,
    /// Per k: the positions in `active` of its columns and their system's factor, or nothing
    /// when none of its columns is active.
    systems: Vec<Option<(Vec<usize>, SpdFactor)>>,
}

/// A symmetric positive definite system's factor: Cholesky, or LU where that fails.
#[derive(Debug, Clone)]
enum SpdFactor {
    Cholesky(nalgebra::Cholesky<f64, nalgebra::Dyn>),
    Lu(nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>),
}

impl SpdFactor {
    /// The factor of `a`.
    fn new(a: DMatrix<f64>) -> Self {
        match a.clone().cholesky() {
            Some(ch) => Self::Cholesky(ch),
            None => Self::Lu(a.lu()),
        }
    }

    /// x with a·x = b; `None` if the system is singular or x is not finite.
    fn solve(&self, b: &DVector<f64>) -> Option<DVector<f64>> {
        let x = match self {
            Self::Cholesky(ch) => {
                let mut x = b.clone();
                cholesky_solve(ch.l_dirty(), x.as_mut_slice());
                x
            }
            Self::Lu(lu) => lu.solve(b)?,
        };
        x.iter().all(|v| v.is_finite()).then_some(x)
    }
}

impl NormalEquations {
    pub fn new(omega: &DMatrix<f64>, gram: &DMatrix<f64>, mean: &DVector<f64>) -> Self {
        let n = gram.nrows();
        let dofs = omega.nrows() / n.max(1);
        let active: Vec<usize> = (0..omega.ncols())
            .filter(|&c| omega.column(c).iter().any(|&x| x != 0.0))
            .collect();
        let k = active.len();
        let om = DMatrix::from_fn(omega.nrows(), k, |r, c| omega[(r, active[c])]);
        let (lhs, offset) = Self::stacked(&om, gram, mean, dofs);
        Self {
            active,
            omega: om,
            lhs,
            offset,
            factored: std::sync::OnceLock::new(),
        }
    }

    /// The left side and the offset with every DoF's block of Ω side by side (n × d·k): one
    /// product G·[Ω₁ … Ω_d], then Σ_d Ω_dᵀ(GΩ_d) and Σ_d (GΩ_d)ᵀω̄_d block by block.
    fn stacked(
        om: &DMatrix<f64>,
        gram: &DMatrix<f64>,
        mean: &DVector<f64>,
        dofs: usize,
    ) -> (DMatrix<f64>, DVector<f64>) {
        let (n, k) = (gram.nrows(), om.ncols());
        let side = DMatrix::from_fn(n, dofs * k, |i, c| om[((c / k) * n + i, c % k)]);
        let g_side = gram * &side;
        let (mut lhs, mut offset) = (DMatrix::zeros(k, k), DVector::zeros(k));
        let (mut block, mut part) = (vec![0.0; k * k], vec![0.0; k]);
        for d in 0..dofs {
            let columns = d * n * k..(d + 1) * n * k;
            let g_om = &g_side.as_slice()[columns.clone()];
            primos_kernels::tr_mul(&side.as_slice()[columns], g_om, n, &mut block);
            for (l, b) in lhs.iter_mut().zip(&block) {
                *l += b;
            }
            primos_kernels::tr_mul(g_om, &mean.as_slice()[d * n..(d + 1) * n], n, &mut part);
            for (o, p) in offset.iter_mut().zip(&part) {
                *o += p;
            }
        }
        (lhs, offset)
    }

    /// α of one demonstration (recorded on the grid these equations were made for) for Ω's
    /// first k columns, every k in `ks`.
    pub fn alphas(&self, fit: &DemoFit, ridge: f64, ks: &[usize]) -> Result<Vec<DVector<f64>>> {
        self.solve(&self.rhs(fit), ridge, ks)
    }

    /// The right side b = Σ_d Ω_dᵀ(Φᵀτ_d − ΦᵀΦ ω̄_d) of one demonstration, over the active columns.
    pub fn rhs(&self, fit: &DemoFit) -> DVector<f64> {
        // Φᵀτ stacked DoF-major is the projection's column-major storage
        let projection = DVector::from_column_slice(fit.projection.as_slice());
        self.omega.tr_mul(&projection) - &self.offset
    }

    /// The active columns among Ω's first k, as positions in `active`.
    fn leading(&self, k: usize) -> impl Iterator<Item = usize> + '_ {
        (0..self.active.len()).filter(move |&i| self.active[i] < k)
    }

    /// The systems of `ridge` and every k in `ks`, factored.
    fn factor(&self, ridge: f64, ks: &[usize]) -> Factored {
        let systems = ks
            .iter()
            .map(|&kk| {
                let take: Vec<usize> = self.leading(kk).collect();
                if take.is_empty() {
                    return None;
                }
                let mut a =
                    DMatrix::from_fn(take.len(), take.len(), |i, j| self.lhs[(take[i], take[j])]);
                for i in 0..take.len() {
                    a[(i, i)] += ridge;
                }
                Some((take, SpdFactor::new(a)))
            })
            .collect();
        Factored {
            ridge: ridge.to_bits(),
            ks: ks.to_vec(),
            systems,
        }
    }

    /// α for Ω's first k columns, every k in `ks`, from the right side [`Self::rhs`]. The
    /// systems are factored once for the first `ridge` and `ks` asked for (the same for every
    /// demonstration on the grid), anew for any other.
    pub fn solve(&self, rhs: &DVector<f64>, ridge: f64, ks: &[usize]) -> Result<Vec<DVector<f64>>> {
        let kept = self.factored.get_or_init(|| self.factor(ridge, ks));
        let fresh;
        let factored = if kept.ridge == ridge.to_bits() && kept.ks == ks {
            kept
        } else {
            fresh = self.factor(ridge, ks);
            &fresh
        };
        ks.iter()
            .zip(&factored.systems)
            .map(|(&kk, system)| {
                let mut out = DVector::zeros(kk);
                let Some((take, factor)) = system else {
                    return Ok(out);
                };
                let b = DVector::from_fn(take.len(), |i, _| rhs[take[i]]);
                let sol = factor.solve(&b).ok_or(MathError::Singular {
                    what: "the α projection of Eq. 7",
                })?;
                for (&i, &x) in take.iter().zip(sol.iter()) {
                    out[self.active[i]] = x;
                }
                Ok(out)
            })
            .collect()
    }

    /// (αᵀ(ΩᵀΨᵀΨΩ)α, αᵀb) for an α of Ω's first `alpha.len()` columns and the right side b of
    /// the same demonstration: ‖τ − Ψ(ω̄ + Ωα)‖² = ‖τ − Ψω̄‖² − 2αᵀb + αᵀ(ΩᵀΨᵀΨΩ)α.
    pub(crate) fn quadratic_and_linear(
        &self,
        alpha: &DVector<f64>,
        rhs: &DVector<f64>,
    ) -> (f64, f64) {
        let take: Vec<usize> = self.leading(alpha.len()).collect();
        let (mut quad, mut lin) = (0.0, 0.0);
        for &i in &take {
            let ai = alpha[self.active[i]];
            lin += ai * rhs[i];
            for &j in &take {
                quad += ai * self.lhs[(i, j)] * alpha[self.active[j]];
            }
        }
        (quad, lin)
    }
}

/// Eq. 7's equations for Ω and ω̄ on every time grid of a ProMP fit, indexed like
/// [`ProMp::grid_of`] (the first demonstration on a grid gives its ΦᵀΦ).
pub fn grid_equations(
    promp: &ProMp,
    omega: &DMatrix<f64>,
    mean: &DVector<f64>,
) -> Vec<NormalEquations> {
    let grids = promp.grid_of().iter().copied().max().map_or(0, |g| g + 1);
    let mut first = vec![usize::MAX; grids];
    for (i, &g) in promp.grid_of().iter().enumerate() {
        if first[g] == usize::MAX {
            first[g] = i;
        }
    }
    crate::numeric::parallel::map(&first, |&i| {
        NormalEquations::new(omega, &promp.fits()[i].gram, mean)
    })
}

/// α of every demonstration of a ProMP fit (Eq. 7) for Ω and ω̄, in dataset order.
pub fn alphas_of(
    promp: &ProMp,
    omega: &DMatrix<f64>,
    mean: &DVector<f64>,
) -> Result<Vec<DVector<f64>>> {
    let equations = grid_equations(promp, omega, mean);
    let ridge = promp.params().ridge();
    let k = [omega.ncols()];
    let indices: Vec<usize> = (0..promp.fits().len()).collect();
    crate::numeric::parallel::map(&indices, |&i| {
        let eq = &equations[promp.grid_of()[i]];
        let mut a = eq.alphas(&promp.fits()[i], ridge, &k)?;
        Ok(a.pop().unwrap_or_else(|| DVector::zeros(omega.ncols())))
    })
    .into_iter()
    .collect()
}

/// ω = ω̄ + Ωα.
pub fn weights_of(mean: &DVector<f64>, omega: &DMatrix<f64>, alpha: &DVector<f64>) -> DVector<f64> {
    mean + crate::numeric::linalg::matvec(omega, alpha.as_slice())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stacked_products_agree_with_one_product_per_dof() {
        let mut rng = crate::numeric::rng::Rng::new(3);
        let close = |ours: &[f64], theirs: &[f64]| {
            let scale = theirs.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            ours.len() == theirs.len()
                && ours
                    .iter()
                    .zip(theirs)
                    .all(|(a, b)| (a - b).abs() <= 1e-12 * scale)
        };
        for (n, k, dofs) in [(6, 6, 1), (20, 10, 62), (7, 9, 3), (15, 6, 8), (33, 12, 2)] {
            let a = DMatrix::from_fn(n, n, |_, _| rng.normal());
            let gram = a.tr_mul(&a);
            let om = DMatrix::from_fn(n * dofs, k, |i, j| match (i + j) % 9 {
                0 => -0.0,
                1 => 1e7 * rng.normal(),
                _ => rng.normal() * 10f64.powi((i % 5) as i32 - 2),
            });
            let mean = DVector::from_fn(n * dofs, |_, _| rng.normal());
            // Σ_d Ω_dᵀ(GΩ_d) and Σ_d (GΩ_d)ᵀω̄_d, one DoF at a time by nalgebra's products
            let (mut lhs, mut offset) = (DMatrix::zeros(k, k), DVector::zeros(k));
            for d in 0..dofs {
                let om_d = om.rows(d * n, n);
                let g_om = &gram * om_d;
                lhs += om_d.tr_mul(&g_om);
                offset += g_om.tr_mul(&mean.rows(d * n, n));
            }
            let (l, o) = NormalEquations::stacked(&om, &gram, &mean, dofs);
            assert!(close(l.as_slice(), lhs.as_slice()), "{n} {k} {dofs}");
            assert!(close(o.as_slice(), offset.as_slice()), "{n} {k} {dofs}");
            let eq = NormalEquations::new(&om, &gram, &mean);
            assert!(close(eq.lhs.as_slice(), lhs.as_slice()), "{n} {k} {dofs}");
        }
    }

    /// The ProMP and PCA of a synthetic set of `demos` waves of `dofs` DoFs on `frames` frames,
    /// with `basis` functions and ridge 10⁻⁶.
    fn fitted(
        demos: usize,
        dofs: usize,
        frames: usize,
        basis: usize,
    ) -> (ProMp, PrincipalMovements) {
        let ds = wave_dataset(demos, dofs, frames).unwrap();
        let promp = ProMp::fit(&ds, &FitParams::new(basis, None, 1e-6).unwrap()).unwrap();
        let pm = PrincipalMovements::fit(&promp);
        (promp, pm)
    }

    #[test]
    fn nested_alphas_equal_one_projection_per_component_count() {
        let (promp, pm) = fitted(8, 2, 30, 6);
        // more columns than the rank: the trailing ones are zero and get α = 0
        let ks = [1, 3, 2, 7];
        let omega = pm.components(7).unwrap();
        for fit in promp.fits() {
            let nested = NormalEquations::new(&omega, &fit.gram, pm.mean_weights())
                .alphas(fit, 1e-6, &ks)
                .unwrap();
            for (&k, got) in ks.iter().zip(&nested) {
                let want = alpha(&pm.components(k).unwrap(), pm.mean_weights(), fit, 1e-6).unwrap();
                assert_eq!(got.len(), k);
                assert!((got - &want).abs().max() < 1e-9 * want.abs().max().max(1.0));
            }
        }
    }

    #[test]
    fn equations_shared_by_many_solves_answer_each_ridge_and_count_as_fresh_ones() {
        let (promp, pm) = fitted(6, 3, 25, 7);
        let omega = pm.components(4).unwrap();
        let bits = |a: &[DVector<f64>]| {
            a.iter()
                .flat_map(|v| v.iter().map(|x| x.to_bits()))
                .collect::<Vec<_>>()
        };
        let fit = &promp.fits()[0];
        let shared = NormalEquations::new(&omega, &fit.gram, pm.mean_weights());
        // the first ridge and counts are factored and kept; others are factored anew
        for (ridge, ks) in [
            (1e-6, &[1, 4][..]),
            (1e-2, &[4]),
            (1e-6, &[1, 4]),
            (1e-6, &[2]),
        ] {
            for fit in promp.fits() {
                let fresh = NormalEquations::new(&omega, &fit.gram, pm.mean_weights());
                let rhs = shared.rhs(fit);
                assert_eq!(
                    bits(&shared.solve(&rhs, ridge, ks).unwrap()),
                    bits(&fresh.solve(&rhs, ridge, ks).unwrap()),
                    "{ridge} {ks:?}"
                );
            }
        }
        // a system with no solution is reported for each solve, as before it was kept
        let singular = NormalEquations::new(&omega, &(fit.gram.as_ref() * 0.0), pm.mean_weights());
        for _ in 0..2 {
            assert!(singular.solve(&shared.rhs(fit), 0.0, &[2]).is_err());
        }
    }

    use crate::data::dataset::Dataset;
    use crate::data::params::FitParams;
    use crate::data::synthetic::wave_dataset;
    use crate::fit::basis::{RbfBasis, phases};

    fn kron_psi(phi: &DMatrix<f64>, d: usize) -> DMatrix<f64> {
        let (t, n) = phi.shape();
        let mut psi = DMatrix::zeros(t * d, n * d);
        for b in 0..d {
            psi.view_mut((b * t, b * n), (t, n)).copy_from(phi);
        }
        psi
    }

    #[test]
    fn eq7_matches_brute_force_kronecker() {
        let ds = wave_dataset(6, 3, 25).unwrap();
        let params = FitParams::new(5, None, 1e-4).unwrap();
        let promp = ProMp::fit(&ds, &params).unwrap();
        let pm = PrincipalMovements::fit(&promp);
        let omega = pm.components(3).unwrap();
        let basis = RbfBasis::new(&params);
        for (demo, fit) in ds.demos().iter().zip(promp.fits()) {
            let a = alpha(&omega, pm.mean_weights(), fit, params.ridge()).unwrap();
            let phi = basis.matrix(&phases(demo.t()));
            let psi = kron_psi(&phi, 3);
            // τ stacked DoF-major, like ω
            let tau = DVector::from_column_slice(demo.q().as_slice());
            let lhs = omega.transpose() * psi.transpose() * &psi * &omega
                + DMatrix::identity(3, 3) * params.ridge();
            let rhs = omega.transpose() * psi.transpose() * (&tau - &psi * pm.mean_weights());
            let reference = lhs.try_inverse().unwrap() * rhs;
            assert!((a - reference).abs().max() < 1e-8);
        }
    }

    #[test]
    fn gram_path_matches_full_eigendecomposition() {
        let ds = wave_dataset(5, 2, 30).unwrap();
        let params = FitParams::new(6, None, 1e-6).unwrap();
        let promp = ProMp::fit(&ds, &params).unwrap();
        let pm = PrincipalMovements::fit(&promp); // m = 5 < 12: Gram route
        let cov = promp.covariance();
        let (vals, vecs) = crate::numeric::linalg::jacobi_eigen(&cov);
        assert!(pm.rank() <= 4);
        for c in 0..pm.rank() {
            assert!((pm.eigenvalues()[c] - vals[c]).abs() < 1e-10 * vals[0]);
            let mut v: Vec<f64> = vecs.column(c).iter().copied().collect();
            apply_sign_rule(&mut v);
            let diff = pm.directions().column(c) - DVector::from_vec(v);
            assert!(
                diff.abs().max() < 1e-6,
                "component {c}: {}",
                diff.abs().max()
            );
        }
        assert!((pm.total_variance() - cov.trace()).abs() < 1e-12 * cov.trace());
    }

    #[test]
    fn full_path_used_when_many_demos() {
        let ds = wave_dataset(12, 1, 20).unwrap();
        let params = FitParams::new(3, None, 1e-6).unwrap();
        let promp = ProMp::fit(&ds, &params).unwrap();
        let pm = PrincipalMovements::fit(&promp); // m = 12 ≥ 3
        let cov = promp.covariance();
        let omega = pm.components(pm.rank()).unwrap();
        // Ω Ωᵀ = Σ_ω when all components are kept
        assert!((&omega * omega.transpose() - &cov).abs().max() < 1e-10 * cov.abs().max());
    }

    #[test]
    fn identical_demonstrations_give_zero_rank_and_no_nan() {
        let one = wave_dataset(1, 2, 10).unwrap().demos()[0].clone();
        let ds = Dataset::new(
            vec!["a".into(), "b".into()],
            vec![one.clone(), one.clone(), one],
        )
        .unwrap();
        let params = FitParams::new(4, None, 1e-6).unwrap();
        let promp = ProMp::fit(&ds, &params).unwrap();
        let pm = PrincipalMovements::fit(&promp);
        assert_eq!(pm.rank(), 0);
        assert_eq!(pm.explained_variance(3), 1.0);
        let omega = pm.components(3).unwrap();
        let a = alpha(&omega, pm.mean_weights(), &promp.fits()[0], 1e-6).unwrap();
        assert_eq!(a, DVector::zeros(3));
    }

    #[test]
    fn too_many_components_is_an_error() {
        let ds = wave_dataset(3, 1, 10).unwrap();
        let params = FitParams::new(2, None, 1e-6).unwrap();
        let pm = PrincipalMovements::fit(&ProMp::fit(&ds, &params).unwrap());
        assert!(matches!(
            pm.components(3),
            Err(MathError::TooManyComponents { asked: 3, max: 2 })
        ));
        assert!(pm.components(2).is_ok());
    }
}
