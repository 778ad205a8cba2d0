//! The NRMSE normalised per DoF, a choice next to SPEC §7's pooled one (the default): the mean
//! over the DoFs that vary of RMSE_j / std_j, each DoF's error against its own spread, so that a
//! DoF in millimetres weighs as much as one in radians. The fits do not change (the same ProMP,
//! PriMos, leave-one-out folds and CPCA grid: the comparison, `analysis`, runs them once for
//! either measure); only the measure does: here each demonstration's errors per DoF, from
//! reconstructions made explicitly (CPCA's in `Cpca::grid`).

use nalgebra::{DMatrix, DVector};

use crate::data::dataset::Dataset;
use crate::error::{MathError, Result};
use crate::evaluate::nrmse::reconstruct_with;
use crate::fit::basis::phases;
use crate::fit::primos::NormalEquations;
use crate::fit::promp::ProMp;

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
pub fn columns_nrmse(
    rows: &[Vec<DofErrors>],
    columns: usize,
    dataset: &Dataset,
) -> Result<Vec<f64>> {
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

/// The ProMP's own reconstruction Ψω_i of demonstration `i`, per DoF.
pub fn promp_errors(dataset: &Dataset, promp: &ProMp, i: usize) -> DofErrors {
    let phi = basis_matrix(promp, dataset, i);
    demo_errors(&phi, dataset, i, &promp.fits()[i].weights)
}

/// Per-DoF errors of demonstration `i` for each n_c, with α from Eq. 7 for ω̄ (`mean`), Ω.
pub fn primos_errors(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Demonstration;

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
}
