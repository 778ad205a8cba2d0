//! The ProMP of SPEC §3 (Eqs. 3–4): per-demonstration weights (Eq. 2), their mean μ_ω and
//! population covariance Σ_ω, and the trajectory distribution they induce.

use nalgebra::{DMatrix, DVector};

use crate::data::dataset::Dataset;
use crate::data::params::FitParams;
use crate::error::Result;
use crate::fit::basis::RbfBasis;
use crate::fit::basis::phases;
use crate::fit::ridge::{DemoFit, Design};
use crate::numeric::parallel;

/// The distinct phase grids of a dataset's demonstrations (equal to the bit) and, per
/// demonstration, the index of its grid.
fn distinct_phases(dataset: &Dataset) -> (Vec<Vec<f64>>, Vec<usize>) {
    let mut index = std::collections::HashMap::new();
    let mut grids = Vec::new();
    let grid_of = dataset
        .demos()
        .iter()
        .map(|d| {
            let z = phases(d.t());
            let key: Vec<u64> = z.iter().map(|x| x.to_bits()).collect();
            *index.entry(key).or_insert_with(|| {
                grids.push(z);
                grids.len() - 1
            })
        })
        .collect();
    (grids, grid_of)
}

/// Weights of every demonstration of a dataset, fitted with one basis.
#[derive(Debug, Clone)]
pub struct ProMp {
    params: FitParams,
    basis: RbfBasis,
    dofs: usize,
    fits: Vec<DemoFit>,
    mean: DVector<f64>,
    /// For each demonstration, which of the distinct phase grids it was recorded on.
    grid_of: Vec<usize>,
}

impl ProMp {
    /// Fits Eq. 2 for every demonstration (in parallel natively) and takes the mean of Eq. 4.
    /// Demonstrations recorded on the same phases share one Φ and ΦᵀΦ.
    pub fn fit(dataset: &Dataset, params: &FitParams) -> Result<Self> {
        let basis = RbfBasis::new(params);
        let ridge = params.ridge();
        let (grids, grid_of) = distinct_phases(dataset);
        let designs = parallel::map(&grids, |z| Design::new(basis.matrix(z), ridge));
        let indices: Vec<usize> = (0..dataset.len()).collect();
        let fits = parallel::map(&indices, |&i| {
            let demo = &dataset.demos()[i];
            designs[grid_of[i]].fit(demo.q(), demo.name())
        })
        .into_iter()
        .collect::<Result<Vec<_>>>()?;
        let dim = basis.len() * dataset.dof_count();
        let mut mean = DVector::zeros(dim);
        for f in &fits {
            mean += &f.weights;
        }
        mean /= fits.len() as f64;
        Ok(Self {
            params: *params,
            basis,
            dofs: dataset.dof_count(),
            fits,
            mean,
            grid_of,
        })
    }

    /// The fit of the demonstrations `keep` (indices into this fit, in the order given) alone:
    /// each demonstration's weights do not depend on the others, so nothing is refitted; the
    /// mean is theirs. `None` when `keep` is empty or names a demonstration this fit lacks.
    pub fn subset(&self, keep: &[usize]) -> Option<Self> {
        if keep.is_empty() || keep.iter().any(|&i| i >= self.fits.len()) {
            return None;
        }
        let fits: Vec<DemoFit> = keep.iter().map(|&i| self.fits[i].clone()).collect();
        let mut mean = DVector::zeros(self.weight_dim());
        for f in &fits {
            mean += &f.weights;
        }
        mean /= fits.len() as f64;
        // grid indices renumbered densely, in order of first use
        let mut renumber = vec![usize::MAX; self.grid_of.iter().max().map_or(0, |g| g + 1)];
        let mut next = 0;
        let grid_of = keep
            .iter()
            .map(|&i| {
                let g = &mut renumber[self.grid_of[i]];
                if *g == usize::MAX {
                    *g = next;
                    next += 1;
                }
                *g
            })
            .collect();
        Some(Self {
            params: self.params,
            basis: self.basis.clone(),
            dofs: self.dofs,
            fits,
            mean,
            grid_of,
        })
    }

    /// Fit parameters.
    pub fn params(&self) -> &FitParams {
        &self.params
    }
    /// The basis Φ.
    pub fn basis(&self) -> &RbfBasis {
        &self.basis
    }
    /// Number of DoFs d.
    pub fn dofs(&self) -> usize {
        self.dofs
    }
    /// Dimension n·d of the weight space.
    pub fn weight_dim(&self) -> usize {
        self.basis.len() * self.dofs
    }
    /// For each demonstration, the index of its phase grid: equal indices, equal Φ and ΦᵀΦ.
    pub fn grid_of(&self) -> &[usize] {
        &self.grid_of
    }

    /// Per-demonstration fits, in dataset order.
    pub fn fits(&self) -> &[DemoFit] {
        &self.fits
    }
    /// μ_ω (Eq. 4).
    pub fn mean(&self) -> &DVector<f64> {
        &self.mean
    }

    /// The centred weights ω_i − μ_ω as columns of an (n·d)×m matrix.
    pub fn centred_weights(&self) -> DMatrix<f64> {
        let mut x = DMatrix::zeros(self.weight_dim(), self.fits.len());
        for (i, f) in self.fits.iter().enumerate() {
            x.set_column(i, &(&f.weights - &self.mean));
        }
        x
    }

    /// A factor F of Σ_ω with F Fᵀ = Σ_ω (Eq. 4): the centred weights over √m, (n·d)×m — what
    /// sampling ω = μ_ω + Fε and the ±σ bands need, without forming Σ_ω.
    pub fn covariance_factor(&self) -> DMatrix<f64> {
        self.centred_weights() / (self.fits.len() as f64).sqrt()
    }

    /// Σ_ω = (1/m) Σ (ω_i − μ_ω)(ω_i − μ_ω)ᵀ (Eq. 4, population). O((n·d)²·m): computed on demand.
    pub fn covariance(&self) -> DMatrix<f64> {
        let x = self.centred_weights();
        let mut cov = crate::numeric::linalg::outer_gram(&x);
        cov /= self.fits.len() as f64;
        crate::numeric::linalg::symmetrize(&mut cov);
        cov
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_subset_equals_fitting_those_demonstrations_alone() {
        let ds = crate::data::synthetic::wave_dataset(7, 2, 30).unwrap();
        let params = FitParams::new(6, None, 1e-6).unwrap();
        let full = ProMp::fit(&ds, &params).unwrap();
        let keep = [5, 1, 2];
        let sub = full.subset(&keep).unwrap();
        let alone = Dataset::new(
            ds.dofs().to_vec(),
            keep.iter().map(|&i| ds.demos()[i].clone()).collect(),
        )
        .unwrap();
        let direct = ProMp::fit(&alone, &params).unwrap();
        assert_eq!(sub.fits(), direct.fits());
        assert!((sub.mean() - direct.mean()).abs().max() < 1e-14);
        assert_eq!(sub.grid_of(), direct.grid_of());
        assert!(full.subset(&[]).is_none() && full.subset(&[7]).is_none());
    }

    #[test]
    fn shared_time_grids_give_the_fits_of_one_demonstration_at_a_time() {
        // wave_dataset records every demonstration on the same grid: one Φ for all of them
        let ds = crate::data::synthetic::wave_dataset(6, 3, 25).unwrap();
        let params = FitParams::new(7, None, 1e-6).unwrap();
        let promp = ProMp::fit(&ds, &params).unwrap();
        let (grids, _) = distinct_phases(&ds);
        assert_eq!(grids.len(), 1);
        let basis = RbfBasis::new(&params);
        for (demo, fit) in ds.demos().iter().zip(promp.fits()) {
            let alone = crate::fit::ridge::fit_demo(&basis, params.ridge(), demo).unwrap();
            assert_eq!(&alone, fit, "bit for bit");
        }
    }
    use crate::data::dataset::Demonstration;

    #[test]
    fn mean_and_covariance_by_hand() {
        let params = FitParams::new(2, None, 1e-6).unwrap();
        let t = vec![0.0, 0.5, 1.0];
        let mk = |name: &str, s: f64| {
            Demonstration::new(
                name,
                t.clone(),
                DMatrix::from_row_slice(3, 1, &[0.0, s, 2.0 * s]),
            )
            .unwrap()
        };
        let ds = Dataset::new(vec!["x".into()], vec![mk("a", 1.0), mk("b", 3.0)]).unwrap();
        let promp = ProMp::fit(&ds, &params).unwrap();
        let (w0, w1) = (&promp.fits()[0].weights, &promp.fits()[1].weights);
        let mean = (w0 + w1) / 2.0;
        assert!((promp.mean() - &mean).abs().max() < 1e-15);
        let d0 = w0 - &mean;
        let d1 = w1 - &mean;
        let cov = (&d0 * d0.transpose() + &d1 * d1.transpose()) / 2.0;
        assert!((promp.covariance() - cov).abs().max() < 1e-12);
        // linear data: the weights of b are 3× those of a
        assert!((w1 - w0 * 3.0).abs().max() < 1e-9);
    }
}
