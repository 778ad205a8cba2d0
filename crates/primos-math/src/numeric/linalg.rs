//! Dense linear algebra on nalgebra's matrices beyond nalgebra itself: a deterministic symmetric
//! eigen-solver, and the products and solves of `primos_kernels` (one summation order, the same
//! bits on every target) on `DMatrix`.
//!
//! nalgebra's large products go through `matrixmultiply`, which picks FMA kernels at run time on
//! x86; where a result must be the same natively and in wasm (sampling), the kernels' are used.

use nalgebra::{DMatrix, DVector};

/// Eigen-decomposition of a symmetric matrix by cyclic Jacobi rotations.
///
/// Returns eigenvalues sorted in decreasing order and the matching unit eigenvectors as columns.
/// Only `+ − × ÷ √` are used, so results are bit-identical on every IEEE-754 target. Meant for
/// the small matrices of α space (n_c × n_c) and for the brute-force references of the tests.
pub fn jacobi_eigen(a: &DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
    let n = a.nrows();
    debug_assert_eq!(n, a.ncols());
    let mut m = a.clone();
    // symmetrize: tiny asymmetries from round-off would otherwise be ignored silently
    for i in 0..n {
        for j in 0..i {
            let s = 0.5 * (m[(i, j)] + m[(j, i)]);
            m[(i, j)] = s;
            m[(j, i)] = s;
        }
    }
    let mut v = DMatrix::<f64>::identity(n, n);
    let scale: f64 = m.iter().map(|x| x * x).sum::<f64>().sqrt();
    if n > 1 && scale > 0.0 && scale.is_finite() {
        for sweep in 0..100 {
            let off: f64 = (0..n)
                .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
                .map(|(i, j)| m[(i, j)] * m[(i, j)])
                .sum::<f64>()
                .sqrt();
            if off <= f64::EPSILON * 1e-3 * scale {
                break;
            }
            let mut rotated = false;
            for p in 0..n {
                for q in (p + 1)..n {
                    let apq = m[(p, q)];
                    if apq == 0.0 {
                        continue;
                    }
                    let app = m[(p, p)];
                    let aqq = m[(q, q)];
                    // after a few sweeps, an entry below the rounding of both diagonal entries
                    // is zero: rotating by it changes nothing but costs a sweep each time
                    // (Rutishauser's rule)
                    let tiny = 100.0 * apq.abs();
                    if sweep >= 4 && app.abs() + tiny == app.abs() && aqq.abs() + tiny == aqq.abs()
                    {
                        m[(p, q)] = 0.0;
                        m[(q, p)] = 0.0;
                        continue;
                    }
                    rotated = true;
                    let theta = (aqq - app) / (2.0 * apq);
                    let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                    let t = if theta == 0.0 { 1.0 } else { t };
                    let c = 1.0 / (t * t + 1.0).sqrt();
                    let s = t * c;
                    for k in 0..n {
                        let mkp = m[(k, p)];
                        let mkq = m[(k, q)];
                        m[(k, p)] = c * mkp - s * mkq;
                        m[(k, q)] = s * mkp + c * mkq;
                    }
                    for k in 0..n {
                        let mpk = m[(p, k)];
                        let mqk = m[(q, k)];
                        m[(p, k)] = c * mpk - s * mqk;
                        m[(q, k)] = s * mpk + c * mqk;
                    }
                    for k in 0..n {
                        let vkp = v[(k, p)];
                        let vkq = v[(k, q)];
                        v[(k, p)] = c * vkp - s * vkq;
                        v[(k, q)] = s * vkp + c * vkq;
                    }
                }
            }
            if !rotated {
                break;
            }
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| m[(j, j)].total_cmp(&m[(i, i)]).then(i.cmp(&j)));
    let values = order.iter().map(|&i| m[(i, i)]).collect();
    let vectors = DMatrix::from_fn(n, n, |r, c| v[(r, order[c])]);
    (values, vectors)
}

/// Flips the sign of a vector so that its entry of largest magnitude is positive
/// (the first such entry on ties): the sign rule of SPEC §4.
pub fn apply_sign_rule(v: &mut [f64]) {
    let mut best = 0usize;
    let mut best_abs = -1.0;
    for (i, x) in v.iter().enumerate() {
        if x.abs() > best_abs {
            best_abs = x.abs();
            best = i;
        }
    }
    if v.get(best).is_some_and(|&x| x < 0.0) {
        for x in v.iter_mut() {
            *x = -*x;
        }
    }
}

/// `a · b` in the kernels' fixed order (`primos_kernels::matmul`: the same bits on every target,
/// which sampling needs natively and in wasm).
pub fn matmul(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    assert_eq!(
        a.ncols(),
        b.nrows(),
        "matmul: {:?} · {:?}",
        a.shape(),
        b.shape()
    );
    let mut out = DMatrix::zeros(a.nrows(), b.ncols());
    primos_kernels::matmul(
        a.as_slice(),
        a.nrows(),
        a.ncols(),
        b.as_slice(),
        b.ncols(),
        out.as_mut_slice(),
    );
    out
}

/// `a · x` in the kernels' fixed order (`primos_kernels::gemv`).
pub fn matvec(a: &DMatrix<f64>, x: &[f64]) -> DVector<f64> {
    assert_eq!(
        a.ncols(),
        x.len(),
        "matvec: {} columns, {} values",
        a.ncols(),
        x.len()
    );
    let mut out = DVector::zeros(a.nrows());
    primos_kernels::gemv(a.as_slice(), x, out.as_mut_slice());
    out
}

/// `aᵀ · b`, every entry a dot product of columns in the kernels' order
/// (`primos_kernels::tr_mul`).
pub fn tr_mul(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    assert_eq!(
        a.nrows(),
        b.nrows(),
        "tr_mul: {:?} against {:?}",
        a.shape(),
        b.shape()
    );
    let mut out = DMatrix::zeros(a.ncols(), b.ncols());
    primos_kernels::tr_mul(a.as_slice(), b.as_slice(), a.nrows(), out.as_mut_slice());
    out
}

/// Solves L·Lᵀ·X = B in place for the lower factor `l` (only its lower triangle and diagonal
/// are read, as nalgebra's `l_dirty` leaves them) and B's columns, column-major in `b`
/// (`primos_kernels::cholesky_solve`).
pub fn cholesky_solve(l: &DMatrix<f64>, b: &mut [f64]) {
    primos_kernels::cholesky_solve(l.as_slice(), l.nrows(), b);
}

/// X·Xᵀ, summed over blocks of X's columns in parallel where threads exist (a wide X: the
/// weight covariance of many demonstrations). The blocks are fixed by X's shape only, so the
/// result does not depend on the number of threads.
pub fn outer_gram(x: &DMatrix<f64>) -> DMatrix<f64> {
    const BLOCK: usize = 512;
    let (rows, cols) = x.shape();
    if cols <= BLOCK {
        return x * x.transpose();
    }
    let starts: Vec<usize> = (0..cols).step_by(BLOCK).collect();
    crate::numeric::parallel::map(&starts, |&a| {
        let block = x.columns(a, BLOCK.min(cols - a));
        block * block.transpose()
    })
    .into_iter()
    .fold(DMatrix::zeros(rows, rows), |acc, b| acc + b)
}

/// Makes a matrix exactly symmetric by averaging it with its transpose.
pub fn symmetrize(m: &mut DMatrix<f64>) {
    let n = m.nrows();
    for i in 0..n {
        for j in 0..i {
            let s = 0.5 * (m[(i, j)] + m[(j, i)]);
            m[(i, j)] = s;
            m[(j, i)] = s;
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_kernels_wrappers_agree_with_nalgebra() {
        let mut rng = crate::numeric::rng::Rng::new(23);
        for (rows, inner, cols) in [
            (1, 1, 1),
            (3, 1, 2),
            (1, 5, 1),
            (7, 9, 4),
            (160, 10, 7),
            (33, 160, 5),
        ] {
            let a = DMatrix::from_fn(rows, inner, |_, _| rng.normal());
            let b = DMatrix::from_fn(inner, cols, |_, _| rng.normal());
            let x = DVector::from_fn(inner, |_, _| rng.normal());
            let close = |ours: &DMatrix<f64>, theirs: &DMatrix<f64>| {
                assert_eq!(ours.shape(), theirs.shape());
                let scale = 1.0 + theirs.abs().max();
                assert!(
                    (ours - theirs).abs().max() < 1e-13 * scale * inner as f64,
                    "{rows} × {inner} × {cols}"
                );
            };
            close(&matmul(&a, &b), &(&a * &b));
            let v = matvec(&a, x.as_slice());
            close(
                &DMatrix::from_column_slice(rows, 1, v.as_slice()),
                &DMatrix::from_column_slice(rows, 1, (&a * &x).as_slice()),
            );
            let c = DMatrix::from_fn(rows, cols, |_, _| rng.normal());
            close(&tr_mul(&a, &c), &a.tr_mul(&c));
        }
        // by hand: [[1, 2], [3, 4]]·(1, −1) = (−1, −1)
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(matvec(&a, &[1.0, -1.0]).as_slice(), &[-1.0, -1.0]);
    }

    #[test]
    fn cholesky_solve_agrees_with_nalgebras() {
        let mut rng = crate::numeric::rng::Rng::new(11);
        for n in [1, 4, 20] {
            let a = DMatrix::from_fn(n + 3, n, |_, _| rng.normal());
            let mut spd = a.tr_mul(&a);
            for i in 0..n {
                spd[(i, i)] += 1e-3;
            }
            let b = DMatrix::from_fn(n, 3, |_, _| rng.normal());
            let chol = spd.clone().cholesky().expect("positive definite");
            let mut ours = b.clone();
            cholesky_solve(chol.l_dirty(), ours.as_mut_slice());
            let theirs = chol.solve(&b);
            assert!(
                (&ours - &theirs).abs().max() < 1e-9 * (1.0 + theirs.abs().max()),
                "{n}"
            );
        }
    }

    use super::*;

    #[test]
    fn jacobi_recomposes() {
        let a = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 1.0]);
        let (vals, vecs) = jacobi_eigen(&a);
        assert!(vals[0] >= vals[1] && vals[1] >= vals[2]);
        let back =
            &vecs * DMatrix::from_diagonal(&DVector::from_vec(vals.clone())) * vecs.transpose();
        assert!((back - &a).abs().max() < 1e-12);
        let ortho = vecs.transpose() * &vecs;
        assert!((ortho - DMatrix::identity(3, 3)).abs().max() < 1e-12);
        // agrees with nalgebra's solver
        let se = a.clone().symmetric_eigen();
        let mut ref_vals: Vec<f64> = se.eigenvalues.iter().copied().collect();
        ref_vals.sort_by(|x, y| y.total_cmp(x));
        for (x, y) in vals.iter().zip(&ref_vals) {
            assert!((x - y).abs() < 1e-12);
        }
    }

    #[test]
    fn jacobi_handles_diagonal_and_zero() {
        let (vals, _) = jacobi_eigen(&DMatrix::from_diagonal(&DVector::from_vec(vec![
            1.0, 3.0, 2.0,
        ])));
        assert_eq!(vals, vec![3.0, 2.0, 1.0]);
        let (vals, vecs) = jacobi_eigen(&DMatrix::zeros(2, 2));
        assert_eq!(vals, vec![0.0, 0.0]);
        assert_eq!(vecs, DMatrix::identity(2, 2));
    }

    #[test]
    fn sign_rule_makes_largest_entry_positive() {
        let mut v = vec![0.1, -0.9, 0.3];
        apply_sign_rule(&mut v);
        assert_eq!(v, vec![-0.1, 0.9, -0.3]);
        let mut w = vec![0.5, -0.5];
        apply_sign_rule(&mut w);
        assert_eq!(w, vec![0.5, -0.5]);
    }

    #[test]
    fn outer_gram_of_a_wide_matrix_is_the_product() {
        let mut rng = crate::numeric::rng::Rng::new(3);
        for cols in [5, 512, 2500] {
            let x = DMatrix::from_fn(7, cols, |_, _| rng.normal());
            let direct = &x * x.transpose();
            let blocks = outer_gram(&x);
            assert!(
                (&blocks - &direct).abs().max() < 1e-11 * direct.abs().max(),
                "{cols}"
            );
        }
    }

    #[test]
    fn matmul_matches_nalgebra() {
        for (rows, inner, cols) in [(7, 5, 3), (19, 4, 5), (16, 3, 2), (1, 1, 1)] {
            let a = DMatrix::from_fn(rows, inner, |i, j| (i as f64 + 1.0) * 0.3 - j as f64 * 0.7);
            let b = DMatrix::from_fn(inner, cols, |i, j| (i * j) as f64 * 0.1 + 1.0);
            let got = matmul(&a, &b);
            assert!((&got - &a * &b).abs().max() < 1e-12);
            // the documented order: ((0 + a₀b₀) + a₁b₁) + …, bit for bit
            for r in 0..rows {
                for c in 0..cols {
                    let mut s = 0.0;
                    for k in 0..inner {
                        s += a[(r, k)] * b[(k, c)];
                    }
                    assert_eq!(got[(r, c)].to_bits(), s.to_bits());
                }
            }
        }
        let a = DMatrix::from_fn(7, 5, |i, j| (i as f64 + 1.0) * 0.3 - j as f64 * 0.7);
        let x = DVector::from_fn(5, |i, _| i as f64 - 2.0);
        assert!((matvec(&a, x.as_slice()) - &a * &x).abs().max() < 1e-12);
    }
}
