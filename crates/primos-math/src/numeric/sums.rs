//! Sums in a fixed order, computed as several independent chains at once.
//!
//! A fold `((s + x₀) + x₁) + …` waits on every add before the next: on long columns it runs at
//! the latency of one addition per value. Summing several columns (or several whole slices)
//! side by side keeps each sum's own order, so each gives the bits its plain fold gives, while
//! the processor works on all the chains at once.

use nalgebra::DMatrix;

/// How many chains run side by side.
const LANES: usize = 8;

/// `Σᵢ f(j, q[i, j])` for every column j of `q`, each sum from `start` in row order, as a fold
/// down the column gives it (the same bits), eight columns at a time: eight independent chains
/// of additions instead of one, each add no longer waiting on the one before.
pub fn column_sums(q: &DMatrix<f64>, start: f64, f: impl Fn(usize, f64) -> f64) -> Vec<f64> {
    let n = q.nrows();
    let mut sums = vec![start; q.ncols()];
    if n == 0 {
        return sums;
    }
    let mut blocks = q.as_slice().chunks_exact(n * LANES);
    for (b, block) in blocks.by_ref().enumerate() {
        let mut acc = [start; LANES];
        for i in 0..n {
            for (k, a) in acc.iter_mut().enumerate() {
                *a += f(b * LANES + k, block[k * n + i]);
            }
        }
        sums[b * LANES..(b + 1) * LANES].copy_from_slice(&acc);
    }
    let done = q.ncols() - blocks.remainder().len() / n;
    for (j, column) in blocks.remainder().chunks_exact(n).enumerate() {
        sums[done + j] = column.iter().fold(start, |a, &x| a + f(done + j, x));
    }
    sums
}

/// `Σᵢ f(s[i])` of every slice `s` of `slices`, each from `start` in index order (the bits of
/// `s.iter().fold(start, |a, &x| a + f(x))`), four slices side by side.
pub fn slice_sums(slices: &[&[f64]], start: f64, f: impl Fn(f64) -> f64) -> Vec<f64> {
    const SIDE: usize = 4;
    let mut sums = Vec::with_capacity(slices.len());
    for group in slices.chunks(SIDE) {
        let common = group.iter().map(|s| s.len()).min().unwrap_or(0);
        let mut acc = [start; SIDE];
        if let [a, b, c, d] = group {
            let four = a[..common]
                .iter()
                .zip(&b[..common])
                .zip(&c[..common])
                .zip(&d[..common]);
            for (((&x0, &x1), &x2), &x3) in four {
                acc[0] += f(x0);
                acc[1] += f(x1);
                acc[2] += f(x2);
                acc[3] += f(x3);
            }
        } else {
            for i in 0..common {
                for (k, s) in group.iter().enumerate() {
                    acc[k] += f(s[i]);
                }
            }
        }
        for (k, s) in group.iter().enumerate() {
            sums.push(s[common..].iter().fold(acc[k], |a, &x| a + f(x)));
        }
    }
    sums
}

/// The largest `|x|` of `values` (0 for none; NaN is passed over, as `f64::max` does): maxima
/// are exact, so the order they are taken in does not matter and lanes can run side by side.
pub fn largest_magnitude(values: &[f64]) -> f64 {
    let mut lanes = [0.0f64; LANES];
    let mut chunks = values.chunks_exact(LANES);
    for chunk in chunks.by_ref() {
        for (m, &x) in lanes.iter_mut().zip(chunk) {
            *m = m.max(x.abs());
        }
    }
    let rest = chunks
        .remainder()
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    lanes.iter().fold(rest, |m, &x| m.max(x))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::rng::Rng;

    fn values(rng: &mut Rng, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| match i % 6 {
                0 => -0.0,
                1 => 1e6 * rng.normal(),
                _ => rng.normal() * 10f64.powi((i % 9) as i32 - 4),
            })
            .collect()
    }

    #[test]
    fn column_sums_have_the_bits_of_a_fold_down_each_column() {
        let mut rng = Rng::new(5);
        for (rows, cols) in [(0, 3), (1, 1), (3, 7), (5, 8), (40, 9), (17, 16), (61, 23)] {
            let q = DMatrix::from_vec(rows, cols, values(&mut rng, rows * cols));
            for start in [0.0, -0.0] {
                let sums = column_sums(&q, start, |j, x| x * (j as f64 + 0.5));
                for (j, s) in sums.iter().enumerate() {
                    let fold = q
                        .column(j)
                        .iter()
                        .fold(start, |a, &x| a + x * (j as f64 + 0.5));
                    assert_eq!(s.to_bits(), fold.to_bits(), "{rows} × {cols}, column {j}");
                }
            }
        }
    }

    #[test]
    fn slice_sums_have_the_bits_of_a_fold_along_each_slice() {
        let mut rng = Rng::new(9);
        for lengths in [
            vec![],
            vec![0],
            vec![5],
            vec![3, 0, 9],
            vec![8, 8, 8, 8],
            vec![100, 7, 33, 64, 1, 250, 2],
            vec![13; 9],
        ] {
            let data: Vec<Vec<f64>> = lengths.iter().map(|&n| values(&mut rng, n)).collect();
            let slices: Vec<&[f64]> = data.iter().map(Vec::as_slice).collect();
            for start in [0.0, -0.0] {
                let sums = slice_sums(&slices, start, |x| (x - 0.25) * (x - 0.25));
                assert_eq!(sums.len(), slices.len());
                for (s, slice) in sums.iter().zip(&slices) {
                    let fold = slice
                        .iter()
                        .fold(start, |a, &x| a + (x - 0.25) * (x - 0.25));
                    assert_eq!(s.to_bits(), fold.to_bits(), "{lengths:?}");
                }
            }
        }
    }

    #[test]
    fn largest_magnitude_is_the_largest_absolute_value() {
        let mut rng = Rng::new(2);
        for n in [0, 1, 7, 8, 9, 100, 1001] {
            let mut v = values(&mut rng, n);
            if n > 3 {
                v[n / 2] = f64::NAN;
            }
            let fold = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert_eq!(largest_magnitude(&v).to_bits(), fold.to_bits(), "{n}");
        }
        assert_eq!(largest_magnitude(&[-3.0, 2.0, -0.0]), 3.0);
    }
}
