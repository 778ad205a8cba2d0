//! `aᵀ·b` with the bits of nalgebra's `a.tr_mul(&b)`, several outputs at a time.
//!
//! nalgebra computes every entry as one dot product of a column of `a` with a column of `b`:
//! eight partial sums over the rows by their index mod 8, combined as
//! `(((0 + (s₀+s₄)) + (s₁+s₅)) + (s₂+s₆)) + (s₃+s₇)`, then the last rows added in order. This
//! kernel keeps exactly those operations for every entry; on x86-64 with AVX it takes a column
//! of `a` against four columns of `b` at once in 4-wide registers, so each block of `a` is loaded
//! once for all four (multiplies and adds, no FMA: the same roundings). The fits' ΦᵀΦ and Φᵀq
//! are made of these.

use nalgebra::DMatrix;

const LANES: usize = 8;

/// `aᵀ·b` (a: r×m, b: r×p → m×p), bit for bit what `a.tr_mul(b)` gives.
pub fn tr_mul(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    assert_eq!(
        a.nrows(),
        b.nrows(),
        "tr_mul: {}×{} against {}×{}",
        a.nrows(),
        a.ncols(),
        b.nrows(),
        b.ncols()
    );
    let mut out = DMatrix::zeros(a.ncols(), b.ncols());
    tr_mul_into(a.as_slice(), b.as_slice(), a.nrows(), out.as_mut_slice());
    out
}

/// [`tr_mul`] of column-major slices whose columns are `rows` long (a: rows×m, b: rows×p), into
/// `out` (m×p, column-major): the same bits, for blocks of columns of larger matrices.
pub fn tr_mul_into(a: &[f64], b: &[f64], rows: usize, out: &mut [f64]) {
    if rows == 0 {
        out.fill(0.0); // every entry is the empty sum, 0
        return;
    }
    assert!(
        a.len().is_multiple_of(rows)
            && b.len().is_multiple_of(rows)
            && out.len() == a.len() / rows * (b.len() / rows),
        "tr_mul_into: {} and {} values in columns of {rows} into {}",
        a.len(),
        b.len(),
        out.len()
    );
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU supports AVX, checked just above.
        unsafe { products_avx(a, b, rows, out) };
        return;
    }
    products(a, b, rows, out);
}

/// Every entry of `out` (m×p, column-major) from the columns (length `rows`) of `a` and `b`,
/// one at a time.
fn products(a: &[f64], b: &[f64], rows: usize, out: &mut [f64]) {
    let m = a.len() / rows;
    for (j, bj) in b.chunks_exact(rows).enumerate() {
        for (i, ai) in a.chunks_exact(rows).enumerate() {
            out[j * m + i] = dot(ai, bj);
        }
    }
}

/// One dot product in nalgebra's order (plain code: the compiler keeps its eight partial sums
/// in vector registers of whatever width the target has).
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let full = a.len() - a.len() % LANES;
    let mut s = [0.0f64; LANES];
    for (x, y) in a[..full]
        .chunks_exact(LANES)
        .zip(b[..full].chunks_exact(LANES))
    {
        for l in 0..LANES {
            s[l] += x[l] * y[l];
        }
    }
    finish(&s, a, b, full)
}

/// nalgebra's end of a dot product: the partial sums paired and added in order, then the rows
/// past the last multiple of eight.
#[inline(always)]
fn finish(s: &[f64; LANES], a: &[f64], b: &[f64], full: usize) -> f64 {
    let mut res = 0.0f64;
    res += s[0] + s[4];
    res += s[1] + s[5];
    res += s[2] + s[6];
    res += s[3] + s[7];
    for (x, y) in a[full..].iter().zip(&b[full..]) {
        res += x * y;
    }
    res
}

/// [`products`] with AVX: four columns of `b` against each column of `a` at once, the eight
/// partial sums of each in two 4-wide registers.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn products_avx(a: &[f64], b: &[f64], rows: usize, out: &mut [f64]) {
    let m = a.len() / rows;
    let columns: Vec<&[f64]> = b.chunks_exact(rows).collect();
    let mut blocks = columns.chunks_exact(4);
    let mut j = 0;
    for block in blocks.by_ref() {
        let block = [block[0], block[1], block[2], block[3]];
        for (i, ai) in a.chunks_exact(rows).enumerate() {
            for (c, d) in dots4_avx(ai, block).into_iter().enumerate() {
                out[(j + c) * m + i] = d;
            }
        }
        j += 4;
    }
    for (c, bj) in blocks.remainder().iter().enumerate() {
        for (i, ai) in a.chunks_exact(rows).enumerate() {
            out[(j + c) * m + i] = dot(ai, bj);
        }
    }
}

/// The dot products of `a` with the four columns `b` (each of `a`'s length), in nalgebra's
/// order: lanes 0–3 of the partial sums in `lo`, 4–7 in `hi`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
fn dots4_avx(a: &[f64], b: [&[f64]; 4]) -> [f64; 4] {
    use std::arch::x86_64::_mm256_storeu_pd;
    use std::arch::x86_64::{_mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_setzero_pd};
    let n = a.len();
    assert!(b.iter().all(|c| c.len() == n), "columns of one length");
    let full = n - n % LANES;
    let mut lo = [_mm256_setzero_pd(); 4];
    let mut hi = [_mm256_setzero_pd(); 4];
    let mut i = 0;
    while i < full {
        // SAFETY: i + 8 ≤ full ≤ n, the length of `a` and of every column of `b`.
        unsafe {
            let x0 = _mm256_loadu_pd(a.as_ptr().add(i));
            let x1 = _mm256_loadu_pd(a.as_ptr().add(i + 4));
            for c in 0..4 {
                let y0 = _mm256_loadu_pd(b[c].as_ptr().add(i));
                let y1 = _mm256_loadu_pd(b[c].as_ptr().add(i + 4));
                lo[c] = _mm256_add_pd(lo[c], _mm256_mul_pd(x0, y0));
                hi[c] = _mm256_add_pd(hi[c], _mm256_mul_pd(x1, y1));
            }
        }
        i += LANES;
    }
    let mut out = [0.0f64; 4];
    for c in 0..4 {
        let mut s = [0.0f64; LANES];
        // SAFETY: `s` holds eight f64, four from each store.
        unsafe {
            _mm256_storeu_pd(s.as_mut_ptr(), lo[c]);
            _mm256_storeu_pd(s.as_mut_ptr().add(4), hi[c]);
        }
        out[c] = finish(&s, a, b[c], full);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::rng::Rng;

    fn bits(m: &DMatrix<f64>) -> Vec<u64> {
        m.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn every_entry_has_the_bits_of_nalgebra() {
        let mut rng = Rng::new(17);
        for rows in [0, 1, 3, 7, 8, 9, 15, 16, 17, 64, 203] {
            for (m, p) in [(1, 1), (3, 1), (2, 5), (20, 20), (7, 62), (5, 9), (4, 4)] {
                let a = DMatrix::from_fn(rows, m, |i, j| match (i * 3 + j) % 7 {
                    0 => -0.0,
                    1 => 1e8 * rng.normal(),
                    _ => rng.normal() * 10f64.powi((i % 5) as i32 - 2),
                });
                let b = DMatrix::from_fn(rows, p, |i, j| match (i + 2 * j) % 5 {
                    0 => 0.0,
                    _ => rng.normal() * 10f64.powi((j % 4) as i32 - 1),
                });
                let ours = tr_mul(&a, &b);
                let theirs = a.tr_mul(&b);
                assert_eq!(ours.shape(), theirs.shape());
                assert_eq!(bits(&ours), bits(&theirs), "{rows} rows, {m} × {p}");
            }
        }
    }

    #[test]
    fn the_portable_kernel_has_the_same_bits() {
        let mut rng = Rng::new(4);
        for rows in [1, 8, 13, 100] {
            let a = DMatrix::from_fn(rows, 6, |_, _| rng.normal());
            let b = DMatrix::from_fn(rows, 7, |_, _| rng.normal());
            let mut out = DMatrix::zeros(6, 7);
            products(a.as_slice(), b.as_slice(), rows, out.as_mut_slice());
            assert_eq!(bits(&out), bits(&a.tr_mul(&b)), "{rows}");
        }
    }

    #[test]
    fn a_hand_computed_case() {
        // columns (1, 2) and (3, 4) against (5, 6): 1·5 + 2·6 = 17, 3·5 + 4·6 = 39
        let a = DMatrix::from_column_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]);
        let b = DMatrix::from_column_slice(2, 1, &[5.0, 6.0]);
        assert_eq!(
            tr_mul(&a, &b),
            DMatrix::from_column_slice(2, 1, &[17.0, 39.0])
        );
    }
}
