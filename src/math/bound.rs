//! The least error any model of n_c shared principal movements can reach on a dataset.
//!
//! PriMos writes every demonstration as the mean movement plus n_c shared principal movements,
//! τ = Ψ(ω̄ + Ωα) (Eq. 6, 7): all its reconstructions lie in one n_c-dimensional affine subspace
//! of trajectories. Whatever the basis, its width, the ridge or the way α is found, no such
//! model reconstructs the set better than the best n_c-dimensional affine subspace does, and on
//! a common phase grid that subspace is the truncated SVD of the centred takes (Eckart–Young).
//! Its error tells how much of a PriMos error is the linear model's and how much the basis
//! fit's, and which NRMSE a claimed curve cannot go below on these data.

use nalgebra::DMatrix;

use super::basis::{phases, value_at_phase};
use super::dataset::Dataset;
use super::error::{MathError, Result};
use super::linalg::jacobi_eigen;

/// Pooled NRMSE (SPEC §7) of the best `k`-dimensional affine subspace, for every `k` of
/// `components`: every take resampled (linear between its frames) to one grid of as many
/// phases as the longest take has frames, weighted by its own frame count so that the error
/// weighs it as the pooled error of its own frames does, centred on the weighted mean; the
/// error of rank k is the sum of the squared singular values past the k-th. Exact for sets
/// whose takes share their phases; for others the resampling's (tiny) interpolation differs.
pub fn subspace_bound(dataset: &Dataset, components: &[usize]) -> Result<Vec<f64>> {
    if components.contains(&0) {
        return Err(MathError::NoComponents);
    }
    let grid_len = dataset
        .demos()
        .iter()
        .map(|d| d.frames())
        .max()
        .unwrap_or(2)
        .max(2);
    let grid: Vec<f64> = (0..grid_len)
        .map(|g| g as f64 / (grid_len - 1) as f64)
        .collect();
    let d = dataset.dof_count();
    // each take on the grid, DoF-major
    let takes: Vec<Vec<f64>> = super::parallel::map(dataset.demos(), |demo| {
        let z = phases(demo.t());
        let q = demo.q();
        let mut row = Vec::with_capacity(grid_len * d);
        for j in 0..d {
            let column = q.column(j);
            row.extend(
                grid.iter()
                    .map(|&g| value_at_phase(&z, column.as_slice(), g)),
            );
        }
        row
    });
    let weights: Vec<f64> = dataset
        .demos()
        .iter()
        .map(|d| d.frames() as f64 / grid_len as f64)
        .collect();
    let total: f64 = weights.iter().sum();
    let mean: Vec<f64> = (0..grid_len * d)
        .map(|e| {
            takes
                .iter()
                .zip(&weights)
                .map(|(x, w)| w * x[e])
                .sum::<f64>()
                / total
        })
        .collect();
    let rows: Vec<Vec<f64>> = takes
        .iter()
        .zip(&weights)
        .map(|(x, w)| {
            x.iter()
                .zip(&mean)
                .map(|(v, m)| w.sqrt() * (v - m))
                .collect()
        })
        .collect();
    let m = rows.len();
    let products: Vec<Vec<f64>> = super::parallel::map(&rows, |a| {
        rows.iter()
            .map(|b| a.iter().zip(b).map(|(x, y)| x * y).sum())
            .collect()
    });
    let gram = DMatrix::from_fn(m, m, |i, j| products[i][j]);
    // σ² in decreasing order; round-off below zero is none
    let (squares, _) = jacobi_eigen(&gram);
    let entries = (dataset.total_frames() * d) as f64;
    let std = dataset.value_std();
    Ok(components
        .iter()
        .map(|&k| {
            let rest: f64 = squares.iter().skip(k).map(|s| s.max(0.0)).sum();
            if std > 0.0 {
                (rest / entries).sqrt() / std
            } else {
                0.0
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Demonstration;
    use crate::math::nrmse::primos_nrmse;
    use crate::math::params::FitParams;
    use crate::math::primos::PrincipalMovements;
    use crate::math::promp::ProMp;
    use crate::math::rng::Rng;

    fn set(values: &[&[f64]]) -> Dataset {
        let demos = values
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let t = (0..v.len()).map(|k| k as f64).collect();
                Demonstration::new(
                    format!("d{i}"),
                    t,
                    DMatrix::from_column_slice(v.len(), 1, v),
                )
                .unwrap()
            })
            .collect();
        Dataset::new(vec!["q".into()], demos).unwrap()
    }

    /// `m` takes of `frames` frames on one grid, smooth with random wiggles.
    fn wiggles(m: usize, frames: usize, d: usize) -> Dataset {
        let mut rng = Rng::new(7);
        let demos = (0..m)
            .map(|i| {
                let t = (0..frames).map(|k| k as f64 * 0.1).collect();
                let q = DMatrix::from_fn(frames, d, |r, c| {
                    (r as f64 * 0.4 + c as f64 + i as f64).sin() + 0.3 * rng.normal()
                });
                Demonstration::new(format!("d{i}"), t, q).unwrap()
            })
            .collect();
        Dataset::new((0..d).map(|c| format!("q{c}")).collect(), demos).unwrap()
    }

    #[test]
    fn three_takes_of_two_frames_by_hand() {
        // centred takes (−2/3, −2/3), (4/3, −2/3), (−2/3, 4/3): scatter [[24, −12], [−12, 24]]/9
        // with eigenvalues 4 and 4/3; the line keeps 4, leaves 4/3 over 6 entries: MSE 2/9.
        // The six values have variance 8/9, so the NRMSE is √(2/9 ÷ 8/9) = 1/2.
        let ds = set(&[&[0.0, 0.0], &[2.0, 0.0], &[0.0, 2.0]]);
        let b = subspace_bound(&ds, &[1, 2, 3]).unwrap();
        assert!((b[0] - 0.5).abs() < 1e-12, "{b:?}");
        assert!(b[1].abs() < 1e-7 && b[2].abs() < 1e-7, "{b:?}");
    }

    #[test]
    fn longer_takes_weigh_more_as_in_the_pooled_error() {
        // a take of 3 frames on the grid of 3 and one of 2 frames (resampled to 3, exactly
        // linear): with one take each, a line through both is exact; the mean is weighted 3:2
        let ds = set(&[&[0.0, 1.0, 2.0], &[1.0, 3.0]]);
        assert!(subspace_bound(&ds, &[1]).unwrap()[0].abs() < 1e-7);
        let three = set(&[&[0.0, 1.0, 2.0], &[1.0, 3.0], &[5.0, 5.0, 5.0]]);
        // brute force: the best line lies in the plane of the centred takes (three points
        // about their weighted mean span two directions); scan every direction of that plane
        let x = [[0.0, 1.0, 2.0], [1.0, 2.0, 3.0], [5.0, 5.0, 5.0]];
        let w = [1.0, 2.0 / 3.0, 1.0];
        let total: f64 = w.iter().sum();
        let mu: Vec<f64> = (0..3)
            .map(|e| (0..3).map(|i| w[i] * x[i][e]).sum::<f64>() / total)
            .collect();
        let c: Vec<Vec<f64>> = x
            .iter()
            .map(|r| (0..3).map(|e| r[e] - mu[e]).collect())
            .collect();
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| p * q).sum::<f64>();
        let e1: Vec<f64> = c[0].iter().map(|v| v / dot(&c[0], &c[0]).sqrt()).collect();
        let r: Vec<f64> = (0..3).map(|e| c[1][e] - dot(&c[1], &e1) * e1[e]).collect();
        let e2: Vec<f64> = r.iter().map(|v| v / dot(&r, &r).sqrt()).collect();
        let steps = 200_000;
        let best = (0..steps)
            .map(|a| {
                let th = std::f64::consts::PI * a as f64 / steps as f64;
                let dir: Vec<f64> = (0..3)
                    .map(|e| th.cos() * e1[e] + th.sin() * e2[e])
                    .collect();
                (0..3)
                    .map(|i| w[i] * (dot(&c[i], &c[i]) - dot(&c[i], &dir).powi(2)))
                    .sum::<f64>()
            })
            .fold(f64::INFINITY, f64::min);
        let values = [0.0, 1.0, 2.0, 1.0, 3.0, 5.0, 5.0, 5.0];
        let vm = values.iter().sum::<f64>() / 8.0;
        let var = values.iter().map(|v| (v - vm) * (v - vm)).sum::<f64>() / 8.0;
        let brute = (best / 8.0).sqrt() / var.sqrt();
        let b = subspace_bound(&three, &[1]).unwrap()[0];
        assert!((b - brute).abs() < 1e-8, "{b} against {brute}");
    }

    #[test]
    fn no_primos_goes_below_it() {
        // takes on one grid with random wiggles: PriMos with any basis stays at or above the
        // bound of its n_c
        let (ds, d) = (wiggles(8, 12, 2), 2);
        let ks = [1, 2, 3, 5, 7];
        let bound = subspace_bound(&ds, &ks).unwrap();
        assert!(bound.windows(2).all(|w| w[0] >= w[1]), "{bound:?}");
        assert!(bound[0] > 0.1, "{bound:?}");
        for n in [3, 6, 12] {
            let params = FitParams::new(n, None, 1e-10).unwrap();
            let promp = ProMp::fit(&ds, &params).unwrap();
            let pm = PrincipalMovements::fit(&promp);
            let fit: Vec<usize> = ks.iter().copied().filter(|&k| k <= n * d).collect();
            let got = primos_nrmse(&ds, &promp, &pm, &fit).unwrap();
            for (g, b) in got.iter().zip(&bound) {
                assert!(*g >= b - 1e-9, "n = {n}: {got:?} below {bound:?}");
            }
        }
    }

    #[test]
    fn no_cpca_goes_below_the_bound_of_its_parameters() {
        // a CPCA of k latents and n basis functions keeps every take in the k·n-dimensional
        // span of ψ_b e_l around the joint mean: one affine subspace of that dimension
        let ds = wiggles(9, 10, 3);
        let points = crate::math::cpca::Cpca::fit(&ds)
            .grid(
                &ds,
                &[1, 2, 3],
                &[2, 3, 4],
                crate::math::cpca::LatentFit::spec(1e-10),
                Default::default(),
            )
            .unwrap();
        let ks: Vec<usize> = points.iter().map(|p| p.params()).collect();
        let bound = subspace_bound(&ds, &ks).unwrap();
        for (p, b) in points.iter().zip(&bound) {
            assert!(
                p.nrmse >= b - 1e-9,
                "k = {}, n = {}: {} below {b}",
                p.latent,
                p.basis,
                p.nrmse
            );
        }
    }

    #[test]
    fn zero_components_is_an_error() {
        let ds = set(&[&[0.0, 1.0], &[1.0, 0.0]]);
        assert!(matches!(
            subspace_bound(&ds, &[0]),
            Err(MathError::NoComponents)
        ));
    }
}
