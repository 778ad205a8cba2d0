//! Products of column-major matrices and vectors in the crate's order: `A·B` and `A·x` sum over
//! the inner index in increasing order; every entry of `Aᵀ·B` is a dot product of columns.

use multiversion::multiversion;

use crate::LANES;

/// `out = A·B` for column-major `a` (rows × inner) and `b` (inner × cols) into `out`
/// (rows × cols): every entry `((0 + a_{r0}b_{0j}) + a_{r1}b_{1j}) + …`, k increasing.
#[multiversion(targets("x86_64+avx"))]
pub fn matmul(a: &[f64], rows: usize, inner: usize, b: &[f64], cols: usize, out: &mut [f64]) {
    assert!(
        a.len() == rows * inner && b.len() == inner * cols && out.len() == rows * cols,
        "matmul: {} values for {rows} × {inner}, {} for {inner} × {cols}, {} out",
        a.len(),
        b.len(),
        out.len()
    );
    out.fill(0.0);
    if rows == 0 || inner == 0 {
        return;
    }
    for (column, bj) in out.chunks_exact_mut(rows).zip(b.chunks_exact(inner)) {
        // a column of `out` at a time, each term a column of `a` times one value: the rows are
        // independent, so the compiler takes them a register at a time
        for (ak, &bkj) in a.chunks_exact(rows).zip(bj) {
            for (o, &v) in column.iter_mut().zip(ak) {
                *o += v * bkj;
            }
        }
    }
}

/// `out = A·x` for column-major `a` (`out.len()` rows × `x.len()` columns): [`matmul`] with one
/// column.
pub fn gemv(a: &[f64], x: &[f64], out: &mut [f64]) {
    matmul(a, out.len(), x.len(), x, 1, out);
}

/// `out = Aᵀ·B` for column-major `a` (rows × m) and `b` (rows × p) into `out` (m × p): entry
/// (i, j) is the dot product of column i of `a` with column j of `b` ([`crate::dot`]'s bits).
///
/// Four columns of `a` are taken at a time, interleaved row by row into a scratch copy, so that
/// one value of a column of `b` meets the four in one register (the compiler vectorises across
/// the four entries, each keeping its own eight partial sums: the bits of one dot product).
#[multiversion(targets("x86_64+avx"))]
pub fn tr_mul(a: &[f64], b: &[f64], rows: usize, out: &mut [f64]) {
    if rows == 0 {
        out.fill(0.0); // every entry is the empty sum
        return;
    }
    assert!(
        a.len().is_multiple_of(rows)
            && b.len().is_multiple_of(rows)
            && out.len() == a.len() / rows * (b.len() / rows),
        "tr_mul: {} and {} values in columns of {rows} into {}",
        a.len(),
        b.len(),
        out.len()
    );
    let m = a.len() / rows;
    let mut four: Vec<[f64; 4]> = vec![[0.0; 4]; rows];
    let mut i = 0;
    while i + 4 <= m {
        for (k, row) in four.iter_mut().enumerate() {
            for c in 0..4 {
                row[c] = a[(i + c) * rows + k];
            }
        }
        let (blocks, tail) = four.as_chunks::<LANES>();
        for (j, bj) in b.chunks_exact(rows).enumerate() {
            let (ys, y_tail) = bj.as_chunks::<LANES>();
            let mut s = [[0.0f64; 4]; LANES];
            for (x, y) in blocks.iter().zip(ys) {
                for l in 0..LANES {
                    for c in 0..4 {
                        s[l][c] += x[l][c] * y[l];
                    }
                }
            }
            for c in 0..4 {
                let lanes = [
                    s[0][c], s[1][c], s[2][c], s[3][c], s[4][c], s[5][c], s[6][c], s[7][c],
                ];
                let mut total = crate::reduce::combine(&lanes);
                for (x, y) in tail.iter().zip(y_tail) {
                    total += x[c] * y;
                }
                out[j * m + i + c] = total;
            }
        }
        i += 4;
    }
    for i in i..m {
        let ai = &a[i * rows..(i + 1) * rows];
        for (j, bj) in b.chunks_exact(rows).enumerate() {
            out[j * m + i] = crate::dot(ai, bj);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduce::tests::{reference_sum, values};

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn tr_mul_entries_are_dot_products_in_the_documented_order() {
        for rows in [0, 1, 3, 7, 8, 9, 17, 64, 203] {
            for (m, p) in [(1, 1), (3, 1), (2, 5), (7, 9), (20, 20), (4, 4)] {
                let a = values(rows as u64 + 7 * m as u64, rows * m);
                let b = values(rows as u64 + 11 * p as u64, rows * p);
                let mut out = vec![f64::NAN; m * p];
                tr_mul(&a, &b, rows, &mut out);
                let mut expected = vec![0.0; m * p];
                for j in 0..p {
                    for i in 0..m {
                        let terms: Vec<f64> = (0..rows)
                            .map(|r| a[i * rows + r] * b[j * rows + r])
                            .collect();
                        expected[j * m + i] = reference_sum(&terms);
                    }
                }
                assert_eq!(bits(&out), bits(&expected), "{rows} rows, {m} × {p}");
            }
        }
    }

    #[test]
    fn matmul_sums_the_inner_index_in_order() {
        for (rows, inner, cols) in [
            (0, 3, 2),
            (1, 1, 1),
            (7, 5, 3),
            (19, 4, 5),
            (16, 0, 2),
            (33, 20, 7),
        ] {
            let a = values(rows as u64 * 3 + 1, rows * inner);
            let b = values(inner as u64 * 5 + 2, inner * cols);
            let mut out = vec![f64::NAN; rows * cols];
            matmul(&a, rows, inner, &b, cols, &mut out);
            let mut expected = vec![0.0; rows * cols];
            for j in 0..cols {
                for r in 0..rows {
                    let mut s = 0.0;
                    for k in 0..inner {
                        s += a[k * rows + r] * b[j * inner + k];
                    }
                    expected[j * rows + r] = s;
                }
            }
            assert_eq!(bits(&out), bits(&expected), "{rows} × {inner} × {cols}");
        }
    }

    #[test]
    fn hand_computed_products() {
        // A = [[1, 3], [2, 4]] (columns (1, 2) and (3, 4))
        let a = [1.0, 2.0, 3.0, 4.0];
        let mut out = [0.0; 2];
        gemv(&a, &[1.0, -1.0], &mut out);
        assert_eq!(out, [-2.0, -2.0]);
        // Aᵀ·(5, 6) = (1·5 + 2·6, 3·5 + 4·6) = (17, 39)
        tr_mul(&a, &[5.0, 6.0], 2, &mut out);
        assert_eq!(out, [17.0, 39.0]);
        // A·A = [[7, 15], [10, 22]]
        let mut square = [0.0; 4];
        matmul(&a, 2, 2, &a, 2, &mut square);
        assert_eq!(square, [7.0, 10.0, 15.0, 22.0]);
    }
}
