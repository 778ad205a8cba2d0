//! Reconstruction error (SPEC §7): NRMSE = √(mean of (q̂ − q)² over every entry) / std(q), the
//! measure of the paper's comparison, for ProMP and PriMos reconstructions.

use nalgebra::{DMatrix, DVector};

use crate::data::dataset::{Dataset, Demonstration};
use crate::error::{MathError, Result};
use crate::fit::basis::phases;
use crate::fit::primos::{NormalEquations, PrincipalMovements, grid_equations};
use crate::fit::promp::ProMp;
use crate::fit::ridge::DemoFit;
use crate::numeric::parallel;

/// A running sum of squared errors and the number of entries it covers.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SquaredError {
    pub sum: f64,
    pub count: usize,
}

impl SquaredError {
    /// Adds every entry of q̂ − q.
    pub fn add(&mut self, reconstruction: &DMatrix<f64>, original: &DMatrix<f64>) {
        debug_assert_eq!(reconstruction.shape(), original.shape());
        self.sum += reconstruction
            .iter()
            .zip(original.iter())
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>();
        self.count += original.len();
    }

    /// Sum of two accumulators.
    pub fn merged(self, other: Self) -> Self {
        Self {
            sum: self.sum + other.sum,
            count: self.count + other.count,
        }
    }

    /// Root mean squared error.
    pub fn rmse(&self) -> f64 {
        if self.count == 0 {
            0.0
        } else {
            (self.sum / self.count as f64).sqrt()
        }
    }

    /// RMSE / `std`; an error when the data do not vary (std = 0).
    pub fn nrmse(&self, std: f64, dataset: &Dataset) -> Result<f64> {
        if std.is_nan() || std <= 0.0 {
            return Err(MathError::ZeroSpread(dataset.first_value()));
        }
        Ok(self.rmse() / std)
    }
}

/// NRMSE of the given reconstructions against a dataset (SPEC §7), by hand: every
/// reconstruction must have the demonstration's shape.
pub fn nrmse(dataset: &Dataset, reconstructions: &[DMatrix<f64>]) -> Result<f64> {
    let mut err = SquaredError::default();
    for (demo, rec) in dataset.demos().iter().zip(reconstructions) {
        if rec.shape() != demo.q().shape() {
            return Err(MathError::WrongLength {
                what: "reconstruction entries",
                expected: demo.q().len(),
                got: rec.len(),
            });
        }
        err.add(rec, demo.q());
    }
    err.nrmse(dataset.value_std(), dataset)
}

/// Ψω of one demonstration's own time stamps: Φ (T×n) times the n×d weight matrix.
pub fn reconstruct(promp: &ProMp, demo: &Demonstration, weights: &DVector<f64>) -> DMatrix<f64> {
    let phi = promp.basis().matrix(&phases(demo.t()));
    reconstruct_with(&phi, weights, demo.q().ncols())
}

pub(crate) fn reconstruct_with(
    phi: &DMatrix<f64>,
    weights: &DVector<f64>,
    dofs: usize,
) -> DMatrix<f64> {
    let w = DMatrix::from_column_slice(phi.ncols(), dofs, weights.as_slice());
    phi * w
}

/// NRMSE of the ProMP's own reconstruction Ψω_i of every demonstration.
pub fn promp_nrmse(dataset: &Dataset, promp: &ProMp) -> Result<f64> {
    let pairs: Vec<(&Demonstration, &DemoFit)> = dataset.demos().iter().zip(promp.fits()).collect();
    let err = parallel::map(&pairs, |(demo, fit)| {
        demo_squared_error(demo, fit, &fit.weights)
    })
    .into_iter()
    .fold(SquaredError::default(), SquaredError::merged);
    err.nrmse(dataset.value_std(), dataset)
}

/// Below this fraction of the centred sum of squares, the error of a DoF from the sufficient
/// statistics has lost more than about six of its digits to cancellation: it is reconstructed.
const CANCELLATION: f64 = 1e-6;

/// A squared error and the size of the terms that cancelled in computing it (its own size
/// where it was summed from squares): the error is accurate to about ε·`scale`.
#[derive(Debug, Clone, Copy)]
struct Estimate {
    sum: f64,
    scale: f64,
}

impl Estimate {
    /// `sum` unless cancellation cost it more than about six digits (or it is NaN).
    fn accurate(sum: f64, scale: f64) -> Option<Self> {
        (sum >= CANCELLATION * scale).then_some(Self { sum, scale })
    }
}

/// ‖Φw_d − q_d‖² summed over the DoFs of one demonstration, from its sufficient statistics
/// alone (O(n²·d), no reconstruction): the normalized basis has Φ1 = 1, so with v = w_d − c_d·1,
/// ‖Φw_d − q_d‖² = vᵀ(ΦᵀΦ)v − 2vᵀ(Φᵀq_d − c_d·Φᵀ1) + Σ_t(q_td − c_d)². `None` where a DoF's
/// error is so small against its spread that cancellation would make it inaccurate.
fn stats_estimate(fit: &DemoFit, weights: &[f64]) -> Option<Estimate> {
    let n = fit.gram.nrows();
    let dofs = fit.value_means.len();
    // V = W − 1cᵀ (n×d) and R = Φᵀq − s·cᵀ, the projection of the centred values
    let v = DMatrix::from_fn(n, dofs, |i, d| weights[d * n + i] - fit.value_means[d]);
    let gv = &*fit.gram * &v;
    let mut total = Estimate {
        sum: 0.0,
        scale: 0.0,
    };
    for (d, &spread) in fit.centred_squares.iter().enumerate() {
        let c = fit.value_means[d];
        let (mut quad, mut lin) = (0.0, 0.0);
        for i in 0..n {
            quad += v[(i, d)] * gv[(i, d)];
            lin += v[(i, d)] * (fit.projection[(i, d)] - c * fit.column_sums[i]);
        }
        let e = Estimate::accurate(quad - 2.0 * lin + spread, spread + quad.abs())?;
        total.sum += e.sum;
        total.scale += e.scale;
    }
    Some(total)
}

/// The squared error of one demonstration for weights w: from the sufficient statistics where
/// they are accurate, otherwise by reconstructing Ψw on its time stamps with the Φ its fit
/// (`fit`, this demonstration's) kept.
fn demo_estimate(demo: &Demonstration, fit: &DemoFit, weights: &DVector<f64>) -> Estimate {
    stats_estimate(fit, weights.as_slice()).unwrap_or_else(|| {
        debug_assert_eq!(fit.phi.nrows(), demo.frames(), "the fit of another take");
        let mut e = SquaredError::default();
        e.add(
            &reconstruct_with(&fit.phi, weights, demo.q().ncols()),
            demo.q(),
        );
        Estimate {
            sum: e.sum,
            scale: e.sum,
        }
    })
}

/// The squared reconstruction error of one demonstration for weights w: from the sufficient
/// statistics where they are accurate, otherwise by reconstructing Ψw on its time stamps.
pub(crate) fn demo_squared_error(
    demo: &Demonstration,
    fit: &DemoFit,
    weights: &DVector<f64>,
) -> SquaredError {
    SquaredError {
        sum: demo_estimate(demo, fit, weights).sum,
        count: demo.q().len(),
    }
}

/// PriMos reconstruction error Ψ(ω̄ + Ωα_i) of one demonstration for each n_c in `components`
/// (Ω has at least the largest of them as columns; n_c uses the first n_c), with Eq. 7's left
/// side for Ω and this demonstration's ΦᵀΦ (shared by every demonstration on its time grid).
///
/// The error of ω̄ is computed once; each n_c's follows in O(n_c²) as
/// ‖τ − Ψω̄‖² − 2αᵀb + αᵀ(ΩᵀΨᵀΨΩ)α (b: Eq. 7's right side), or directly where that cancels.
pub(crate) fn primos_errors(
    promp: &ProMp,
    demo: &Demonstration,
    fit: &DemoFit,
    mean: &DVector<f64>,
    omega: &DMatrix<f64>,
    components: &[usize],
    equations: &NormalEquations,
) -> Result<Vec<SquaredError>> {
    let ridge = promp.params().ridge();
    let rhs = equations.rhs(fit);
    let alphas = equations.solve(&rhs, ridge, components)?;
    let base = demo_estimate(demo, fit, mean);
    let count = demo.q().len();
    Ok(components
        .iter()
        .zip(alphas)
        .map(|(&k, a)| {
            let (quad, lin) = equations.quadratic_and_linear(&a, &rhs);
            let sum = match Estimate::accurate(
                base.sum - 2.0 * lin + quad,
                base.scale + 2.0 * lin.abs() + quad.abs(),
            ) {
                Some(e) => e.sum,
                None => demo_estimate(demo, fit, &(mean + omega.columns(0, k) * a)).sum,
            };
            SquaredError { sum, count }
        })
        .collect())
}

/// NRMSE of the PriMos reconstruction (Eq. 7 then Ψ(ω̄ + Ωα)) for each n_c in `components`.
pub fn primos_nrmse(
    dataset: &Dataset,
    promp: &ProMp,
    pm: &PrincipalMovements,
    components: &[usize],
) -> Result<Vec<f64>> {
    let per_demo = primos_squared_errors(dataset, promp, pm, components)?;
    pooled_nrmse(&per_demo, components.len(), dataset)
}

/// The squared errors of every demonstration's PriMos reconstruction for each n_c in
/// `components` (a row per demonstration, in dataset order).
pub fn primos_squared_errors(
    dataset: &Dataset,
    promp: &ProMp,
    pm: &PrincipalMovements,
    components: &[usize],
) -> Result<Vec<Vec<SquaredError>>> {
    let omega = pm.components(components.iter().copied().max().unwrap_or(1))?;
    let equations = grid_equations(promp, &omega, pm.mean_weights());
    let indices: Vec<usize> = (0..dataset.len()).collect();
    parallel::map(&indices, |&i| {
        let (demo, fit) = (&dataset.demos()[i], &promp.fits()[i]);
        let eq = &equations[promp.grid_of()[i]];
        primos_errors(promp, demo, fit, pm.mean_weights(), &omega, components, eq)
    })
    .into_iter()
    .collect()
}

/// NRMSE of column c of per-demonstration errors (one row per demonstration), pooled over all
/// demonstrations, against the std of the whole dataset.
pub fn pooled_nrmse(
    per_demo: &[Vec<SquaredError>],
    columns: usize,
    dataset: &Dataset,
) -> Result<Vec<f64>> {
    let std = dataset.value_std();
    (0..columns)
        .map(|c| {
            per_demo
                .iter()
                .fold(SquaredError::default(), |acc, e| acc.merged(e[c]))
                .nrmse(std, dataset)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::params::FitParams;

    #[test]
    fn three_frame_case_by_hand() {
        // one DoF, values 1, 2, 6 (mean 3, population var (4 + 1 + 9)/3 = 14/3);
        // reconstruction 1, 3, 5: squared errors 0, 1, 1 → RMSE √(2/3).
        let demo = Demonstration::new(
            "a",
            vec![0.0, 1.0, 2.0],
            DMatrix::from_row_slice(3, 1, &[1.0, 2.0, 6.0]),
        )
        .unwrap();
        let ds = Dataset::new(vec!["x".into()], vec![demo]).unwrap();
        let rec = DMatrix::from_row_slice(3, 1, &[1.0, 3.0, 5.0]);
        let expected = (2.0f64 / 3.0).sqrt() / (14.0f64 / 3.0).sqrt();
        assert!((nrmse(&ds, &[rec]).unwrap() - expected).abs() < 1e-15);
    }

    #[test]
    fn errors_from_the_statistics_equal_reconstructing() {
        let ds = crate::data::synthetic::wave_dataset(6, 3, 40).unwrap();
        let params = FitParams::new(7, None, 1e-6).unwrap();
        let promp = ProMp::fit(&ds, &params).unwrap();
        let mut rng = crate::numeric::rng::Rng::new(9);
        for (demo, fit) in ds.demos().iter().zip(promp.fits()) {
            // weights away from the fit: a large error, computed both ways
            let w = fit.weights.map(|x| x + 0.2 * rng.normal());
            let mut direct = SquaredError::default();
            direct.add(&reconstruct(&promp, demo, &w), demo.q());
            let stats = stats_estimate(fit, w.as_slice()).unwrap().sum;
            assert!(
                (stats - direct.sum).abs() < 1e-10 * direct.sum,
                "{stats} vs {}",
                direct.sum
            );
            // the fit itself: small errors reconstruct where the statistics would cancel
            let mut exact = SquaredError::default();
            exact.add(&reconstruct(&promp, demo, &fit.weights), demo.q());
            let e = demo_squared_error(demo, fit, &fit.weights);
            assert_eq!(e.count, demo.q().len());
            assert!(
                (e.sum - exact.sum).abs() <= 1e-9 * exact.sum.max(1e-300),
                "{} vs {}",
                e.sum,
                exact.sum
            );
        }
    }

    #[test]
    fn primos_errors_equal_reconstructing_each_alpha() {
        // offset data (cancellation-prone) and clean data, several component counts
        for offset in [0.0, 50.0] {
            let ds = crate::data::synthetic::wave_dataset(9, 3, 45).unwrap();
            let demos = ds
                .demos()
                .iter()
                .map(|d| {
                    Demonstration::new(d.name(), d.t().to_vec(), d.q().map(|v| v + offset)).unwrap()
                })
                .collect();
            let ds = Dataset::new(ds.dofs().to_vec(), demos).unwrap();
            let params = FitParams::new(7, None, 1e-6).unwrap();
            let promp = ProMp::fit(&ds, &params).unwrap();
            let pm = PrincipalMovements::fit(&promp);
            let ks = [1, 2, 4, 8];
            let omega = pm.components(8).unwrap();
            for (demo, fit) in ds.demos().iter().zip(promp.fits()) {
                let eq = NormalEquations::new(&omega, &fit.gram, pm.mean_weights());
                let got =
                    primos_errors(&promp, demo, fit, pm.mean_weights(), &omega, &ks, &eq).unwrap();
                for (&k, e) in ks.iter().zip(&got) {
                    let om = pm.components(k).unwrap();
                    let a = crate::fit::primos::alpha(&om, pm.mean_weights(), fit, 1e-6).unwrap();
                    let w = pm.mean_weights() + &om * a;
                    let mut direct = SquaredError::default();
                    direct.add(&reconstruct(&promp, demo, &w), demo.q());
                    assert_eq!(e.count, direct.count);
                    // accurate to ε·scale, where scale ≤ sum / CANCELLATION (a few ε·10⁶)
                    assert!(
                        (e.sum - direct.sum).abs() <= 1e-8 * direct.sum,
                        "offset {offset} k {k}: {} vs {}",
                        e.sum,
                        direct.sum
                    );
                }
            }
        }
    }

    #[test]
    fn constant_data_is_a_clear_error() {
        let demo =
            Demonstration::new("c", vec![0.0, 1.0], DMatrix::from_element(2, 2, 4.0)).unwrap();
        let ds = Dataset::new(vec!["a".into(), "b".into()], vec![demo]).unwrap();
        let promp = ProMp::fit(&ds, &FitParams::default()).unwrap();
        assert!(matches!(promp_nrmse(&ds, &promp), Err(MathError::ZeroSpread(v)) if v == 4.0));
    }

    #[test]
    fn nrmse_falls_with_components() {
        let ds = crate::data::synthetic::wave_dataset(10, 3, 50).unwrap();
        let params = FitParams::new(8, None, 1e-6).unwrap();
        let promp = ProMp::fit(&ds, &params).unwrap();
        let pm = PrincipalMovements::fit(&promp);
        let e = primos_nrmse(&ds, &promp, &pm, &[1, 2, 3, 5, 9]).unwrap();
        for w in e.windows(2) {
            assert!(w[1] <= w[0] + 1e-12, "{e:?}");
        }
        let full = promp_nrmse(&ds, &promp).unwrap();
        assert!((e[4] - full).abs() < 1e-6, "{} vs {full}", e[4]);
    }
}
