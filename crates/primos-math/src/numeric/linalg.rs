//! Small dense kernels the core needs beyond nalgebra: a deterministic symmetric eigen-solver
//! and a deterministic matrix product, so that sampling gives the same bits natively and in wasm.
//!
//! nalgebra's large products go through `matrixmultiply`, which picks FMA kernels at run time on
//! x86; these loops use plain multiply-then-add in a fixed order, which every target rounds alike.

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

/// `out = a · b` for column-major matrices, summing over the inner index in increasing order
/// with separate multiply and add: the same bits on every target.
pub fn matmul_into(a: &DMatrix<f64>, b: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    let (rows, inner) = a.shape();
    let cols = b.ncols();
    debug_assert_eq!(b.nrows(), inner);
    if out.shape() != (rows, cols) {
        *out = DMatrix::zeros(rows, cols);
    }
    matmul_slices(
        a.as_slice(),
        rows,
        inner,
        b.as_slice(),
        cols,
        out.as_mut_slice(),
    );
}

/// The kernel of [`matmul_into`] on column-major slices: `a` is rows×inner, `b` inner×cols,
/// `out` rows×cols.
///
/// Each output entry is `((0 + a₀b₀) + a₁b₁) + …` in increasing inner index. Rows are taken in
/// blocks held in registers, so every output is written once and `a` streams from cache.
pub fn matmul_slices(
    a: &[f64],
    rows: usize,
    inner: usize,
    b: &[f64],
    cols: usize,
    out: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU supports AVX, checked just above.
        unsafe { matmul_avx(a, rows, inner, b, cols, out) };
        return;
    }
    matmul_kernel(a, rows, inner, b, cols, out);
}

/// The same kernel compiled with AVX (wider registers, no FMA): every entry is still computed
/// as separate multiplies and adds in the same order, so the bits do not change.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn matmul_avx(a: &[f64], rows: usize, inner: usize, b: &[f64], cols: usize, out: &mut [f64]) {
    matmul_kernel(a, rows, inner, b, cols, out);
}

#[inline(always)]
fn matmul_kernel(a: &[f64], rows: usize, inner: usize, b: &[f64], cols: usize, out: &mut [f64]) {
    const BLOCK: usize = 8;
    assert!(a.len() >= rows * inner && b.len() >= inner * cols && out.len() >= rows * cols);
    let full = rows - rows % BLOCK;
    let zero = [0.0f64; BLOCK];
    let mut j = 0;
    // two output columns at a time: each block of `a` loaded once serves both
    while j + 1 < cols {
        let (b0, b1) = (
            &b[j * inner..(j + 1) * inner],
            &b[(j + 1) * inner..(j + 2) * inner],
        );
        let (head, tail) = out[j * rows..(j + 2) * rows].split_at_mut(rows);
        let mut r = 0;
        while r < full {
            let mut acc0 = [0.0f64; BLOCK];
            let mut acc1 = [0.0f64; BLOCK];
            for k in 0..inner {
                let ak: &[f64; BLOCK] = a[k * rows + r..k * rows + r + BLOCK]
                    .try_into()
                    .unwrap_or(&zero);
                let (x0, x1) = (b0[k], b1[k]);
                for l in 0..BLOCK {
                    acc0[l] += ak[l] * x0;
                    acc1[l] += ak[l] * x1;
                }
            }
            head[r..r + BLOCK].copy_from_slice(&acc0);
            tail[r..r + BLOCK].copy_from_slice(&acc1);
            r += BLOCK;
        }
        for rr in full..rows {
            let (mut s0, mut s1) = (0.0, 0.0);
            for k in 0..inner {
                s0 += a[k * rows + rr] * b0[k];
                s1 += a[k * rows + rr] * b1[k];
            }
            head[rr] = s0;
            tail[rr] = s1;
        }
        j += 2;
    }
    if j < cols {
        let bj = &b[j * inner..(j + 1) * inner];
        let oc = &mut out[j * rows..(j + 1) * rows];
        for (rr, o) in oc.iter_mut().enumerate() {
            let mut acc = 0.0;
            for (k, &bkj) in bj.iter().enumerate() {
                acc += a[k * rows + rr] * bkj;
            }
            *o = acc;
        }
    }
}

/// `a · b` as a new matrix (see [`matmul_into`]).
pub fn matmul(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(a.nrows(), b.ncols());
    matmul_into(a, b, &mut out);
    out
}

/// `a · x` in the fixed summation order of [`matmul_into`].
pub fn matvec(a: &DMatrix<f64>, x: &DVector<f64>) -> DVector<f64> {
    let rows = a.nrows();
    let mut out = DVector::zeros(rows);
    for (k, &xk) in x.iter().enumerate() {
        let col = a.column(k);
        for (o, &v) in out.iter_mut().zip(col.iter()) {
            *o += v * xk;
        }
    }
    out
}

/// `a · x` with the bits of nalgebra's product of a matrix and a vector (its `gemv`): the first
/// column times x₀, then each next column times x_j added, element by element — in plain loops
/// over the columns' slices, which the compiler turns into vector instructions (nalgebra's
/// strided loop it does not: leave-one-out's ten of these per fold were a fifth of its time).
pub fn gemv(a: &DMatrix<f64>, x: &[f64]) -> DVector<f64> {
    let rows = a.nrows();
    assert_eq!(
        a.ncols(),
        x.len(),
        "gemv: {} columns, {} values",
        a.ncols(),
        x.len()
    );
    let mut out = vec![0.0; rows];
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU supports AVX, checked just above.
        unsafe { gemv_avx(a.as_slice(), x, &mut out) };
        return DVector::from_vec(out);
    }
    gemv_columns(a.as_slice(), x, &mut out);
    DVector::from_vec(out)
}

/// [`gemv`]'s loops over `a`'s columns (column-major, `out.len()` rows each).
#[inline(always)]
fn gemv_columns(a: &[f64], x: &[f64], out: &mut [f64]) {
    let mut columns = a.chunks_exact(out.len().max(1)).zip(x);
    if let Some((column, &x0)) = columns.next() {
        for (o, &v) in out.iter_mut().zip(column) {
            *o = v * x0;
        }
    }
    for (column, &xj) in columns {
        for (o, &v) in out.iter_mut().zip(column) {
            *o += v * xj;
        }
    }
}

/// [`gemv_columns`] compiled for AVX: four products and sums at a time instead of two (each
/// still a product then a sum, as without it).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn gemv_avx(a: &[f64], x: &[f64], out: &mut [f64]) {
    gemv_columns(a, x, out);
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
    fn gemv_has_the_bits_of_nalgebras_product() {
        let mut rng = crate::numeric::rng::Rng::new(23);
        for (rows, cols) in [(1, 1), (3, 1), (1, 5), (7, 9), (160, 10), (33, 160)] {
            let a = DMatrix::from_fn(rows, cols, |i, j| match (i + 2 * j) % 13 {
                0 => -0.0,
                1 => 0.0,
                _ => rng.normal() * 10f64.powi(((i * j) % 9) as i32 - 4),
            });
            let x = DVector::from_fn(cols, |j, _| if j % 5 == 3 { -0.0 } else { rng.normal() });
            let ours = gemv(&a, x.as_slice());
            let theirs = &a * &x;
            let bits = |v: &DVector<f64>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&ours), bits(&theirs), "{rows} × {cols}");
        }
        // by hand: [[1, 2], [3, 4]]·(1, −1) = (−1, −1)
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(gemv(&a, &[1.0, -1.0]).as_slice(), &[-1.0, -1.0]);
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
        assert!((matvec(&a, &x) - &a * &x).abs().max() < 1e-12);
    }
}
