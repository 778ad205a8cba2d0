//! The NRMSE normalised per DoF, a choice next to SPEC §7's pooled one (the default): the mean
//! over the DoFs that vary of RMSE_j / std_j, each DoF's error against its own spread, so that a
//! DoF in millimetres weighs as much as one in radians. The fits do not change (the same ProMP,
//! PriMos, leave-one-out folds and CPCA grid); only the measure does, from reconstructions made
//! explicitly, one per demonstration and model (CPCA's in `Cpca::grid`).

use nalgebra::{DMatrix, DVector};

use super::basis::phases;
use super::dataset::Dataset;
use super::error::{MathError, Result};
use super::loo::LeaveOneOut;
use super::nrmse::reconstruct_with;
use super::parallel;
use super::primos::{NormalEquations, PrincipalMovements, grid_equations};
use super::promp::ProMp;

/// How reconstruction errors become one number.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Normalisation {
    /// SPEC §7: RMSE over every entry / std of every entry of the set.
    #[default]
    Pooled,
    /// The mean over the DoFs that vary of RMSE_j / std_j.
    PerDof,
}

/// Sums of squared errors per DoF, and the frames they cover.
#[derive(Debug, Clone, PartialEq)]
pub struct DofErrors {
    pub sums: Vec<f64>,
    pub frames: usize,
}

impl DofErrors {
    pub fn zeros(dofs: usize) -> Self {
        Self {
            sums: vec![0.0; dofs],
            frames: 0,
        }
    }

    /// Adds every entry of `residual` (frames × DoFs), q̂ − q or q − q̂.
    pub fn add_residual(&mut self, residual: &DMatrix<f64>) {
        for (s, c) in self.sums.iter_mut().zip(residual.column_iter()) {
            *s += c.iter().map(|x| x * x).sum::<f64>();
        }
        self.frames += residual.nrows();
    }

    pub fn merged(mut self, other: &Self) -> Self {
        for (a, b) in self.sums.iter_mut().zip(&other.sums) {
            *a += b;
        }
        self.frames += other.frames;
        self
    }

    /// The mean over the DoFs that vary in `dataset` of √(sum_j / frames) / std_j.
    pub fn nrmse(&self, dataset: &Dataset) -> Result<f64> {
        let (_, spread) = dataset.dof_spreads();
        let terms: Vec<f64> = self
            .sums
            .iter()
            .zip(spread)
            .filter_map(|(s, std)| std.map(|std| (s / self.frames.max(1) as f64).sqrt() / std))
            .collect();
        if terms.is_empty() {
            return Err(MathError::ZeroSpread(dataset.first_value()));
        }
        Ok(terms.iter().sum::<f64>() / terms.len() as f64)
    }
}

/// The per-DoF errors of weights `w` of demonstration `i`, whose basis matrix is `phi`.
fn demo_errors(phi: &DMatrix<f64>, dataset: &Dataset, i: usize, w: &DVector<f64>) -> DofErrors {
    let demo = &dataset.demos()[i];
    let mut e = DofErrors::zeros(dataset.dof_count());
    e.add_residual(&(reconstruct_with(phi, w, demo.q().ncols()) - demo.q()));
    e
}

/// Φ of demonstration `i` at its own phases.
fn basis_matrix(promp: &ProMp, dataset: &Dataset, i: usize) -> DMatrix<f64> {
    promp.basis().matrix(&phases(dataset.demos()[i].t()))
}

/// Sums the rows (one per demonstration) column by column, then normalises each column.
fn columns_nrmse(rows: &[Vec<DofErrors>], columns: usize, dataset: &Dataset) -> Result<Vec<f64>> {
    (0..columns)
        .map(|c| {
            rows.iter()
                .fold(DofErrors::zeros(dataset.dof_count()), |acc, r| {
                    acc.merged(&r[c])
                })
                .nrmse(dataset)
        })
        .collect()
}

/// The ProMP's own reconstruction Ψω_i of every demonstration.
pub fn promp_nrmse(dataset: &Dataset, promp: &ProMp) -> Result<f64> {
    let rows: Vec<Vec<DofErrors>> = (0..dataset.len())
        .map(|i| {
            let phi = basis_matrix(promp, dataset, i);
            vec![demo_errors(&phi, dataset, i, &promp.fits()[i].weights)]
        })
        .collect();
    Ok(columns_nrmse(&rows, 1, dataset)?[0])
}

/// Per-DoF errors of demonstration `i` for each n_c, with α from Eq. 7 for ω̄ (`mean`), Ω.
fn primos_demo(
    promp: &ProMp,
    dataset: &Dataset,
    i: usize,
    mean: &DVector<f64>,
    omega: &DMatrix<f64>,
    equations: &NormalEquations,
    components: &[usize],
) -> Result<Vec<DofErrors>> {
    let fit = &promp.fits()[i];
    let alphas = equations.solve(&equations.rhs(fit), promp.params().ridge(), components)?;
    let phi = basis_matrix(promp, dataset, i); // once for every n_c
    Ok(components
        .iter()
        .zip(alphas)
        .map(|(&k, a)| demo_errors(&phi, dataset, i, &(mean + omega.columns(0, k) * a)))
        .collect())
}

/// PriMos reconstruction Ψ(ω̄ + Ωα_i) for each n_c in `components`.
pub fn primos_nrmse(
    dataset: &Dataset,
    promp: &ProMp,
    pm: &PrincipalMovements,
    components: &[usize],
) -> Result<Vec<f64>> {
    let omega = pm.components(components.iter().copied().max().unwrap_or(1))?;
    let equations = grid_equations(promp, &omega, pm.mean_weights());
    let indices: Vec<usize> = (0..dataset.len()).collect();
    let rows = parallel::map(&indices, |&i| {
        let eq = &equations[promp.grid_of()[i]];
        primos_demo(promp, dataset, i, pm.mean_weights(), &omega, eq, components)
    })
    .into_iter()
    .collect::<Result<Vec<_>>>()?;
    columns_nrmse(&rows, components.len(), dataset)
}

/// Leave-one-out: each demonstration reconstructed with ω̄, Ω of the others (SPEC §7).
pub fn loo_nrmse(dataset: &Dataset, promp: &ProMp, components: &[usize]) -> Result<Vec<f64>> {
    let m = dataset.len();
    if m < 2 {
        return Err(MathError::LooNeedsTwo(m));
    }
    let k_max = components.iter().copied().max().unwrap_or(1);
    let loo = LeaveOneOut::new(promp);
    let indices: Vec<usize> = (0..m).collect();
    let rows = parallel::map(&indices, |&i| {
        let pm = loo.fold(promp, i, k_max)?;
        let omega = pm.components(k_max)?;
        let equations = NormalEquations::new(&omega, &promp.fits()[i].gram, pm.mean_weights());
        primos_demo(
            promp,
            dataset,
            i,
            pm.mean_weights(),
            &omega,
            &equations,
            components,
        )
    })
    .into_iter()
    .collect::<Result<Vec<_>>>()?;
    columns_nrmse(&rows, components.len(), dataset)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::basis::phases;
    use crate::math::cpca::Cpca;
    use crate::math::params::FitParams;
    use crate::math::primos::{alpha, weights_of};
    use crate::math::synthetic::wave_dataset;
    use crate::math::{Demonstration, nrmse};

    #[test]
    fn the_measure_by_hand() {
        // DoF a: values 1, 2, 6 (std √(14/3)), errors 0, 1, 1; DoF b: 0, 0, 3 (std √2),
        // errors 1, 0, 0; DoF c constant (left out)
        let demo = Demonstration::new(
            "x",
            vec![0.0, 1.0, 2.0],
            DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 5.0, 2.0, 0.0, 5.0, 6.0, 3.0, 5.0]),
        )
        .unwrap();
        let ds = Dataset::new(vec!["a".into(), "b".into(), "c".into()], vec![demo]).unwrap();
        let mut e = DofErrors::zeros(3);
        e.add_residual(&DMatrix::from_row_slice(
            3,
            3,
            &[0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0],
        ));
        let a = (2.0f64 / 3.0).sqrt() / (14.0f64 / 3.0).sqrt();
        let b = (1.0f64 / 3.0).sqrt() / 2.0f64.sqrt();
        assert!((e.nrmse(&ds).unwrap() - (a + b) / 2.0).abs() < 1e-15);
    }

    /// Reconstructions made here from scratch (Eq. 7 by its own function, a fresh Φ).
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
        let got = primos_nrmse(&ds, &promp, &pm, &[1, 3]).unwrap();
        for (g, k) in got.iter().zip([1, 3]) {
            assert!((g - brute_primos(&ds, &promp, &pm, k)).abs() < 1e-12, "{g}");
        }
        // with every component and no ridge PriMos is the ProMP
        let full = primos_nrmse(&ds, &promp, &pm, &[pm.rank()]).unwrap()[0];
        assert!((full - promp_nrmse(&ds, &promp).unwrap()).abs() < 1e-6);
        // CPCA: one reconstruction by its own function
        let cpca = Cpca::fit(&ds);
        let grid = cpca
            .grid(
                &ds,
                &[2],
                &[5],
                crate::math::cpca::LatentFit::spec(1e-6),
                Normalisation::PerDof,
            )
            .unwrap();
        let mut e = DofErrors::zeros(3);
        for demo in ds.demos() {
            e.add_residual(
                &(cpca
                    .reconstruct(demo, 2, 5, crate::math::cpca::LatentFit::spec(1e-6))
                    .unwrap()
                    - demo.q()),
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
        assert!((promp_nrmse(&one, &p1).unwrap() - pooled).abs() < 1e-12);
    }

    #[test]
    fn leave_one_out_per_dof_equals_refitting_without_each() {
        let ds = wave_dataset(5, 2, 30).unwrap();
        let params = FitParams::new(5, None, 1e-6).unwrap();
        let promp = ProMp::fit(&ds, &params).unwrap();
        let got = loo_nrmse(&ds, &promp, &[2]).unwrap()[0];
        let mut e = DofErrors::zeros(2);
        for i in 0..5 {
            let rec = crate::math::loo::tests::held_out_by_refitting(&ds, &params, &promp, i, 2);
            e.add_residual(&(rec - ds.demos()[i].q()));
        }
        assert!((got - e.nrmse(&ds).unwrap()).abs() < 1e-9, "{got}");
    }
}
