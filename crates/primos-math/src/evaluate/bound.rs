//! The least error any model of n_c shared principal movements can reach on a dataset.
//!
//! PriMos writes every demonstration as the mean movement plus n_c shared principal movements,
//! τ = Ψ(ω̄ + Ωα) (Eq. 6, 7): all its reconstructions of the set (training, not leave-one-out,
//! where every held-out take has its own Ω) lie in one n_c-dimensional affine subspace of
//! trajectories over the phase. Whatever the basis, its width, the ridge or the way α is found,
//! no such model reconstructs the set better than the best n_c-dimensional affine subspace does,
//! and on a common phase grid that subspace is the truncated SVD of the centred takes
//! (Eckart–Young). Its error tells how much of a PriMos error is the linear model's and how much
//! the basis fit's, and which NRMSE a claimed curve cannot go below on these data.

use nalgebra::DMatrix;

use crate::data::dataset::Dataset;
use crate::error::{MathError, Result};
use crate::fit::basis::{phases, value_at_phase};

/// Pooled NRMSE (SPEC §7) of the best `k`-dimensional affine subspace of trajectories, for
/// every `k` of `components`, on one phase grid:
///
/// - takes that all share their phases (to 1e-12) are used as recorded, unless a `grid` is
///   given: the bound is then exact;
/// - otherwise every take is resampled (linear between its frames) to `grid` evenly spaced
///   phases (default: as many as the longest take has frames) and weighted by its own frame
///   count, so that it weighs as in the pooled error of its own frames. The bound is then that
///   of the resampled takes — close to, not exactly, a bound at each take's own frames.
///
/// The takes are centred on their weighted mean; the error of rank k is the sum of the squared
/// singular values past the k-th, zero from the rank of the centred takes on.
pub fn subspace_bound(
    dataset: &Dataset,
    components: &[usize],
    grid: Option<usize>,
) -> Result<Vec<f64>> {
    if components.contains(&0) {
        return Err(MathError::NoComponents);
    }
    let std = dataset.value_std();
    if std.is_nan() || std <= 0.0 {
        return Err(MathError::ZeroSpread(dataset.first_value()));
    }
    let own: Vec<Vec<f64>> = dataset.demos().iter().map(|d| phases(d.t())).collect();
    // the same phases up to round-off (a resampled set's time stamps differ in their last bits)
    let shared = own.windows(2).all(|w| {
        w[0].len() == w[1].len() && w[0].iter().zip(&w[1]).all(|(a, b)| (a - b).abs() <= 1e-12)
    });
    let as_recorded = shared && grid.is_none();
    let grid: Vec<f64> = match grid {
        None if as_recorded => own[0].clone(),
        grid => {
            let longest = own.iter().map(Vec::len).max().unwrap_or(2);
            let g = grid.unwrap_or(longest);
            if g < 2 {
                return Err(MathError::TooFewPhases {
                    what: "the bound's grid",
                    count: g,
                });
            }
            crate::fit::basis::uniform_phases(g)
        }
    };
    let g = grid.len();
    let (m, d) = (dataset.len(), dataset.dof_count());
    let weights: Vec<f64> = dataset
        .demos()
        .iter()
        .map(|demo| demo.frames() as f64 / g as f64)
        .collect();
    let total: f64 = weights.iter().sum();
    let takes: Vec<(&[f64], &crate::data::dataset::Demonstration)> =
        own.iter().map(Vec::as_slice).zip(dataset.demos()).collect();
    // DoF j of every take on the grid (m × g), centred on the weighted mean of the takes and
    // each row scaled by √weight: one block of the weighted data matrix at a time
    let block = |j: usize| -> DMatrix<f64> {
        let rows = crate::numeric::parallel::map(&takes, |(z, demo)| {
            let column = demo.q().column(j);
            match as_recorded {
                true => column.iter().copied().collect::<Vec<f64>>(),
                false => grid
                    .iter()
                    .map(|&p| value_at_phase(z, column.as_slice(), p))
                    .collect(),
            }
        });
        let mean: Vec<f64> = (0..g)
            .map(|k| {
                rows.iter()
                    .zip(&weights)
                    .map(|(r, w)| w * r[k])
                    .sum::<f64>()
                    / total
            })
            .collect();
        DMatrix::from_fn(m, g, |i, k| weights[i].sqrt() * (rows[i][k] - mean[k]))
    };
    // the squared singular values: from the m × m Gram matrix, or from the covariance of the
    // grid values when there are more takes than values per take
    let dim = g * d;
    let squares = if m <= dim {
        let mut gram = DMatrix::zeros(m, m);
        for j in 0..d {
            let b = block(j);
            gram += &b * b.transpose();
        }
        decreasing_eigenvalues(gram)
    } else {
        let mut data = DMatrix::zeros(m, dim);
        for j in 0..d {
            data.columns_mut(j * g, g).copy_from(&block(j));
        }
        decreasing_eigenvalues(data.transpose() * &data)
    };
    // centred on their mean, m takes span at most m − 1 directions; eigenvalues below the PCA's
    // rank cut-off of the largest are round-off
    let rank = (m - 1).min(dim);
    let floor = squares.first().copied().unwrap_or(0.0) * crate::fit::primos::RANK_TOLERANCE;
    let entries = (dataset.total_frames() * d) as f64;
    Ok(components
        .iter()
        .map(|&k| {
            // the tail itself, not the total less the head: no cancellation
            let rest: f64 = squares
                .iter()
                .take(rank)
                .skip(k)
                .filter(|&&s| s > floor)
                .sum();
            (rest / entries).sqrt() / std
        })
        .collect())
}

/// Eigenvalues of a symmetric matrix, largest first (nalgebra's solver: this bound is a
/// report, not a path that must give the same bits on every target).
fn decreasing_eigenvalues(symmetric: DMatrix<f64>) -> Vec<f64> {
    let mut values: Vec<f64> = symmetric.symmetric_eigenvalues().iter().copied().collect();
    values.sort_by(|a, b| b.total_cmp(a));
    values
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::dataset::Demonstration;
    use crate::data::params::FitParams;
    use crate::evaluate::nrmse::primos_nrmse;
    use crate::fit::primos::PrincipalMovements;
    use crate::fit::promp::ProMp;
    use crate::numeric::rng::Rng;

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
        let b = subspace_bound(&ds, &[1, 2, 3], None).unwrap();
        assert!((b[0] - 0.5).abs() < 1e-12, "{b:?}");
        // three takes about their mean span two directions: nothing is left past them
        assert_eq!(b[1..], [0.0, 0.0]);
    }

    /// Takes of one DoF, each linear in the phase from `a` to `b` over `frames` frames (so that
    /// resampling them is exact).
    fn lines(takes: &[(f64, f64, usize)]) -> Dataset {
        let values: Vec<Vec<f64>> = takes
            .iter()
            .map(|&(a, b, frames)| {
                (0..frames)
                    .map(|k| a + (b - a) * k as f64 / (frames - 1) as f64)
                    .collect()
            })
            .collect();
        let refs: Vec<&[f64]> = values.iter().map(Vec::as_slice).collect();
        set(&refs)
    }

    #[test]
    fn a_take_of_twice_the_frames_weighs_as_two_takes() {
        // X on 6 frames, Y and Z on 3: in the pooled error X weighs twice Y or Z, as it does in
        // a set of X twice, Y and Z on 6 frames each. Both have the same least squared error
        // per entry (their NRMSE differ by their own std); equal weights would not.
        let (x, y, z) = ((0.0, 2.0), (1.0, -1.0), (3.0, 3.5));
        let uneven = lines(&[(x.0, x.1, 6), (y.0, y.1, 3), (z.0, z.1, 3)]);
        let copies = lines(&[(x.0, x.1, 6), (x.0, x.1, 6), (y.0, y.1, 6), (z.0, z.1, 6)]);
        let rmse = |ds: &Dataset| subspace_bound(ds, &[1], None).unwrap()[0] * ds.value_std();
        assert!(
            (rmse(&uneven) - rmse(&copies)).abs() < 1e-12,
            "{} {}",
            rmse(&uneven),
            rmse(&copies)
        );
        let alike = lines(&[(x.0, x.1, 6), (y.0, y.1, 6), (z.0, z.1, 6)]);
        assert!((rmse(&alike) - rmse(&copies)).abs() > 1e-3);
        // and takes of one line family (a + b·z with b = 2a) reach it with one movement
        let family = lines(&[(1.0, 3.0, 6), (-1.0, -3.0, 3), (0.5, 1.5, 4)]);
        assert_eq!(subspace_bound(&family, &[1], None).unwrap()[0], 0.0);
    }

    #[test]
    fn more_takes_than_values_by_brute_force() {
        // ten takes of three frames of one DoF: the covariance side (3 × 3); the best line
        // through the weighted mean, found by scanning every direction of the half sphere
        let takes: Vec<[f64; 3]> = (0..10)
            .map(|i| {
                let a = i as f64;
                [a.sin(), (0.7 * a).cos() + 0.1 * a, (1.3 * a).sin() * 0.5]
            })
            .collect();
        let refs: Vec<&[f64]> = takes.iter().map(|t| &t[..]).collect();
        let ds = set(&refs);
        let mu: Vec<f64> = (0..3)
            .map(|e| takes.iter().map(|t| t[e]).sum::<f64>() / 10.0)
            .collect();
        let steps = 1500;
        let mut best = f64::INFINITY;
        for a in 0..steps {
            for b in 0..steps {
                let th = std::f64::consts::PI * a as f64 / steps as f64;
                let ph = std::f64::consts::PI * b as f64 / steps as f64;
                let dir = [th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()];
                let r: f64 = takes
                    .iter()
                    .map(|t| {
                        let c: Vec<f64> = (0..3).map(|e| t[e] - mu[e]).collect();
                        let p: f64 = (0..3).map(|e| c[e] * dir[e]).sum();
                        c.iter().map(|v| v * v).sum::<f64>() - p * p
                    })
                    .sum();
                best = best.min(r);
            }
        }
        let values: Vec<f64> = takes.iter().flatten().copied().collect();
        let vm = values.iter().sum::<f64>() / 30.0;
        let var = values.iter().map(|v| (v - vm) * (v - vm)).sum::<f64>() / 30.0;
        let brute = (best / 30.0).sqrt() / var.sqrt();
        let b = subspace_bound(&ds, &[1, 3, 5], None).unwrap();
        assert!(
            (b[0] - brute).abs() < 1e-4 * brute,
            "{} against {brute}",
            b[0]
        );
        assert_eq!(
            b[1..],
            [0.0, 0.0],
            "three values per take: three directions at most"
        );
    }

    #[test]
    fn several_dofs_on_the_covariance_side_by_an_independent_solver() {
        // twelve takes of three frames and two DoFs (six values a take): the residuals of every
        // rank are the smallest eigenvalues of the 6 × 6 scatter matrix of the takes, built
        // here entry by entry (frames then DoFs: any order of the values gives the same
        // eigenvalues) and decomposed by cyclic Jacobi rotations
        let ds = wiggles(12, 3, 2);
        let values: Vec<Vec<f64>> = ds
            .demos()
            .iter()
            .map(|d| d.q().transpose().iter().copied().collect())
            .collect();
        let mean: Vec<f64> = (0..6)
            .map(|e| values.iter().map(|v| v[e]).sum::<f64>() / 12.0)
            .collect();
        let scatter = DMatrix::from_fn(6, 6, |a, b| {
            values
                .iter()
                .map(|v| (v[a] - mean[a]) * (v[b] - mean[b]))
                .sum::<f64>()
        });
        let (eig, _) = crate::numeric::linalg::jacobi_eigen(&scatter);
        let all: Vec<f64> = ds
            .demos()
            .iter()
            .flat_map(|d| d.q().iter().copied())
            .collect();
        let m = all.iter().sum::<f64>() / all.len() as f64;
        let std = (all.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / all.len() as f64).sqrt();
        let got = subspace_bound(&ds, &[1, 2, 3, 4, 5], None).unwrap();
        for (k, g) in (1..=5).zip(&got) {
            let want = (eig[k..].iter().sum::<f64>() / 72.0).sqrt() / std; // 12 × 3 × 2 entries
            assert!((g - want).abs() < 1e-10, "rank {k}: {g} against {want}");
        }
        // given a grid of their own length, takes on one grid give the same
        let again = subspace_bound(&ds, &[1, 2, 3, 4, 5], Some(3)).unwrap();
        for (a, b) in again.iter().zip(&got) {
            assert!((a - b).abs() < 1e-12, "{again:?} against {got:?}");
        }
    }

    #[test]
    fn no_primos_goes_below_it() {
        // takes on one grid with random wiggles: PriMos with any basis stays at or above the
        // bound of its n_c
        let (ds, d) = (wiggles(8, 12, 2), 2);
        let ks = [1, 2, 3, 5, 7];
        let bound = subspace_bound(&ds, &ks, None).unwrap();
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
        // a CPCA of k latents and n basis functions keeps every take in the span of the k·n
        // functions ψ_b v_l (v_l its directions) around the joint mean: one affine subspace
        // twenty takes: every k·n below their 19 directions, so no bound is a trivial zero
        let ds = wiggles(20, 10, 3);
        let points = crate::fit::cpca::Cpca::fit(&ds)
            .grid(
                &ds,
                &[1, 2, 3],
                &[2, 3, 4],
                crate::fit::cpca::LatentFit::spec(1e-10),
                Default::default(),
            )
            .unwrap();
        let ks: Vec<usize> = points.iter().map(|p| p.params()).collect();
        let bound = subspace_bound(&ds, &ks, None).unwrap();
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
    fn bad_requests_are_errors() {
        let ds = set(&[&[0.0, 1.0], &[1.0, 0.0]]);
        assert!(matches!(
            subspace_bound(&ds, &[0], None),
            Err(MathError::NoComponents)
        ));
        assert!(matches!(
            subspace_bound(&ds, &[1], Some(1)),
            Err(MathError::TooFewPhases { .. })
        ));
        let flat = set(&[&[2.0, 2.0], &[2.0, 2.0]]);
        assert!(matches!(
            subspace_bound(&flat, &[1], None),
            Err(MathError::ZeroSpread(v)) if v == 2.0
        ));
    }
}
