//! Solving with a Cholesky factor in the crate's order: L·y = b forward, then Lᵀ·x = y backward.

use multiversion::multiversion;

/// Solves L·Lᵀ·X = B in place: `l` is the n × n lower factor, column-major (only its lower
/// triangle and diagonal are read), `b` holds B's columns of n values each (a multiple of n
/// long) and receives X.
///
/// The columns of B are independent and taken side by side within each step: one column's
/// divisions and sums wait on each other, several columns' do not.
#[multiversion(targets("x86_64+avx"))]
pub fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    if n == 0 {
        return;
    }
    assert!(
        l.len() == n * n && b.len().is_multiple_of(n),
        "cholesky_solve: {} values for a {n} × {n} factor, {} right-hand values",
        l.len(),
        b.len()
    );
    // L·y = b: yᵢ = bᵢ/Lᵢᵢ, then bⱼ −= yᵢ·Lⱼᵢ below it
    for i in 0..n {
        let li = &l[i * n..(i + 1) * n];
        for column in b.chunks_exact_mut(n) {
            let y = column[i] / li[i];
            column[i] = y;
            for (c, &v) in column[i + 1..].iter_mut().zip(&li[i + 1..]) {
                *c -= y * v;
            }
        }
    }
    // Lᵀ·x = y: xᵢ = (yᵢ − L[i+1.., i]·x[i+1..])/Lᵢᵢ, from the last unknown up
    for i in (0..n).rev() {
        let li = &l[i * n..(i + 1) * n];
        for column in b.chunks_exact_mut(n) {
            let below = crate::dot(&li[i + 1..], &column[i + 1..]);
            column[i] = (column[i] - below) / li[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduce::tests::values;

    #[test]
    fn a_hand_solved_system() {
        // A = [[4, 2], [2, 3]] = L·Lᵀ with L = [[2, 0], [1, √2]]; A·x = (2, 1) gives x = (1/2, 0)
        let l = [2.0, 1.0, 0.0, 2f64.sqrt()];
        let mut b = [2.0, 1.0, 8.0, 7.0];
        cholesky_solve(&l, 2, &mut b);
        assert_eq!(&b[..2], &[0.5, 0.0]);
        // A·x = (8, 7): x = (1.25, 1.5)
        assert!(
            (b[2] - 1.25).abs() < 1e-15 && (b[3] - 1.5).abs() < 1e-15,
            "{b:?}"
        );
        let mut none: [f64; 0] = [];
        cholesky_solve(&[], 0, &mut none);
    }

    #[test]
    fn solves_recompose_to_the_right_sides() {
        for n in [1, 2, 5, 8, 9, 20, 26] {
            // L lower with a positive diagonal, A = L·Lᵀ
            let raw = values(n as u64, n * n);
            let mut l = vec![0.0; n * n];
            for c in 0..n {
                for r in c..n {
                    let v = raw[c * n + r];
                    // a well-conditioned factor: off-diagonal entries below 1/n
                    l[c * n + r] = if r == c {
                        1.0 + v.abs().min(1.0)
                    } else {
                        v / (1.0 + v.abs()) / n as f64
                    };
                }
            }
            let a = |r: usize, c: usize| (0..n).map(|k| l[k * n + r] * l[k * n + c]).sum::<f64>();
            for m in [1, 3] {
                let rhs = values(100 + n as u64, n * m);
                let mut x = rhs.clone();
                cholesky_solve(&l, n, &mut x);
                for j in 0..m {
                    for r in 0..n {
                        let back: f64 = (0..n).map(|c| a(r, c) * x[j * n + c]).sum();
                        let scale = 1.0 + rhs[j * n + r].abs();
                        assert!((back - rhs[j * n + r]).abs() < 1e-9 * scale, "{n} × {m}");
                    }
                }
            }
        }
    }
}
