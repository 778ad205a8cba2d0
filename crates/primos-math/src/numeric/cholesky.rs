//! Solving with a Cholesky factor: x with L·Lᵀ·x = b, the bits of nalgebra's
//! `Cholesky::solve` (0.35) in plain loops over slices.
//!
//! nalgebra solves L·y = b column by column (an `axpy` of L's column i per unknown) and then
//! Lᵀ·x = y by dot products of L's columns (eight partial sums, then the rest), each step a
//! view and its checks. Eq. 2's ridge fit solves a 20 × 20 factor for every DoF of every
//! demonstration, Eq. 7 a small one per component count of each: there those checks were most
//! of the solve. The same operations in the same order give the same bits (a test holds the
//! two together).

use nalgebra::DMatrix;

/// Solves L·Lᵀ·X = B in place for the n × n lower factor `l` (only its lower triangle and
/// diagonal are read, as nalgebra's `l_dirty`) and B's columns, column-major in `b` (a multiple
/// of n long).
pub fn solve_in_place(l: &DMatrix<f64>, b: &mut [f64]) {
    let n = l.nrows();
    if n == 0 {
        return;
    }
    let l = l.as_slice();
    // each column's steps in nalgebra's order, the columns side by side within a step: their
    // divisions and sums do not wait on each other (one column alone waits on every one)
    // L·y = b: y_i = b_i / L_ii, then b_j += (−y_i)·L_ji below it
    for i in 0..n {
        let li = &l[i * n..(i + 1) * n];
        for column in b.chunks_exact_mut(n) {
            let coeff = column[i] / li[i];
            column[i] = coeff;
            let minus = -coeff;
            for (y, &x) in column[i + 1..].iter_mut().zip(&li[i + 1..]) {
                *y += minus * x;
            }
        }
    }
    // Lᵀ·x = y: x_i = (y_i − L[i+1.., i]·x[i+1..]) / L_ii, from the last unknown up
    for i in (0..n).rev() {
        let li = &l[i * n..(i + 1) * n];
        for column in b.chunks_exact_mut(n) {
            let dot = dot(&li[i + 1..], &column[i + 1..]);
            column[i] = (column[i] - dot) / li[i];
        }
    }
}

/// a·b as nalgebra's `dot` sums it: eight running sums over blocks of eight, added in pairs
/// (0 + 4, 1 + 5, 2 + 6, 3 + 7) onto zero, then the remaining products one by one.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 8];
    let blocks = a.len() / 8;
    for (x, y) in a.chunks_exact(8).zip(b.chunks_exact(8)) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut res = 0.0;
    res += acc[0] + acc[4];
    res += acc[1] + acc[5];
    res += acc[2] + acc[6];
    res += acc[3] + acc[7];
    for (x, y) in a[blocks * 8..].iter().zip(&b[blocks * 8..]) {
        res += x * y;
    }
    res
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::rng::Rng;

    fn bits(m: &[f64]) -> Vec<u64> {
        m.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn solves_with_the_bits_of_nalgebras_cholesky() {
        let mut rng = Rng::new(11);
        for n in 1..=26 {
            for m in [1, 2, 3, 8, 9] {
                let a = DMatrix::from_fn(n + 3, n, |i, j| {
                    rng.normal() * 10f64.powi(((i + 2 * j) % 7) as i32 - 3)
                });
                let mut spd = a.tr_mul(&a);
                for i in 0..n {
                    spd[(i, i)] += 1e-6;
                }
                let b = DMatrix::from_fn(n, m, |i, j| match (i * 3 + j) % 11 {
                    0 => 0.0,
                    1 => -0.0,
                    _ => rng.normal() * 1e3,
                });
                let Some(chol) = spd.cholesky() else {
                    continue;
                };
                let expected = chol.solve(&b);
                let mut ours = b.as_slice().to_vec();
                solve_in_place(chol.l_dirty(), &mut ours);
                assert_eq!(bits(&ours), bits(expected.as_slice()), "{n} × {m}");
            }
        }
    }

    #[test]
    fn a_hand_solved_system() {
        // A = [[4, 2], [2, 3]] = L·Lᵀ with L = [[2, 0], [1, √2]]; A·x = (2, 1) gives x = (1/2, 0)
        let l = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 1.0, 2f64.sqrt()]);
        let mut b = [2.0, 1.0, 8.0, 7.0];
        solve_in_place(&l, &mut b);
        assert_eq!(&b[..2], &[0.5, 0.0]);
        // A·x = (8, 7): x = (1.25, 1.5)
        assert!(
            (b[2] - 1.25).abs() < 1e-15 && (b[3] - 1.5).abs() < 1e-15,
            "{b:?}"
        );
        let mut none: [f64; 0] = [];
        solve_in_place(&DMatrix::zeros(0, 0), &mut none);
    }
}
