//! Reductions in the crate's summation order: sums, sums of a function of the values, dot
//! products, and the largest magnitude.

use crate::LANES;

/// The crate's combination of the partial sums: `((s₀ + s₄) + (s₂ + s₆)) + ((s₁ + s₅) + (s₃ + s₇))`.
#[inline(always)]
pub(crate) fn combine(s: &[f64; LANES]) -> f64 {
    ((s[0] + s[4]) + (s[2] + s[6])) + ((s[1] + s[5]) + (s[3] + s[7]))
}

/// Σᵢ f(xᵢ) in the crate's order.
#[inline(always)]
pub fn sum_of(x: &[f64], f: impl Fn(f64) -> f64) -> f64 {
    let (blocks, tail) = x.as_chunks::<LANES>();
    let mut s = [0.0f64; LANES];
    for block in blocks {
        for l in 0..LANES {
            s[l] += f(block[l]);
        }
    }
    let mut total = combine(&s);
    for &v in tail {
        total += f(v);
    }
    total
}

/// Σᵢ f(xᵢ, yᵢ) in the crate's order, over the shorter of the two.
#[inline(always)]
pub fn sum_of_pairs(x: &[f64], y: &[f64], f: impl Fn(f64, f64) -> f64) -> f64 {
    let n = x.len().min(y.len());
    let (xs, x_tail) = x[..n].as_chunks::<LANES>();
    let (ys, y_tail) = y[..n].as_chunks::<LANES>();
    let mut s = [0.0f64; LANES];
    for (a, b) in xs.iter().zip(ys) {
        for l in 0..LANES {
            s[l] += f(a[l], b[l]);
        }
    }
    let mut total = combine(&s);
    for (&a, &b) in x_tail.iter().zip(y_tail) {
        total += f(a, b);
    }
    total
}

/// Σᵢ xᵢ in the crate's order.
#[inline(always)]
pub fn sum(x: &[f64]) -> f64 {
    sum_of(x, |v| v)
}

/// Σᵢ xᵢyᵢ in the crate's order (the slices of one length).
#[inline(always)]
pub fn dot(x: &[f64], y: &[f64]) -> f64 {
    debug_assert_eq!(x.len(), y.len(), "dot of slices of different lengths");
    sum_of_pairs(x, y, |a, b| a * b)
}

/// The largest `|x|` (0 for none; NaN is passed over, as `f64::max` does). Maxima are exact,
/// so lanes run side by side without changing the result.
pub fn max_abs(x: &[f64]) -> f64 {
    let mut lanes = [0.0f64; LANES];
    let mut blocks = x.chunks_exact(LANES);
    for block in blocks.by_ref() {
        for (m, &v) in lanes.iter_mut().zip(block) {
            *m = m.max(v.abs());
        }
    }
    let rest = blocks
        .remainder()
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    lanes.iter().fold(rest, |m, &v| m.max(v))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A deterministic spread of values over many magnitudes, with signed zeros.
    pub(crate) fn values(seed: u64, n: usize) -> Vec<f64> {
        let mut state = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (0..n)
            .map(|i| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                match i % 7 {
                    0 => -0.0,
                    1 => u * 1e6,
                    _ => u * 10f64.powi((i % 9) as i32 - 4),
                }
            })
            .collect()
    }

    /// The documented order, term by term, with no lanes in arrays: the reference.
    pub(crate) fn reference_sum(terms: &[f64]) -> f64 {
        let n = terms.len();
        let full = n - n % 8;
        let mut s = [0.0f64; 8];
        for (i, &t) in terms[..full].iter().enumerate() {
            s[i % 8] += t;
        }
        let mut total = ((s[0] + s[4]) + (s[2] + s[6])) + ((s[1] + s[5]) + (s[3] + s[7]));
        for &t in &terms[full..] {
            total += t;
        }
        total
    }

    #[test]
    fn sums_and_dots_follow_the_documented_order_bit_for_bit() {
        for n in [0, 1, 3, 7, 8, 9, 15, 16, 17, 64, 203, 1000] {
            let x = values(1, n);
            let y = values(2, n);
            assert_eq!(sum(&x).to_bits(), reference_sum(&x).to_bits(), "{n}");
            let products: Vec<f64> = x.iter().zip(&y).map(|(a, b)| a * b).collect();
            assert_eq!(
                dot(&x, &y).to_bits(),
                reference_sum(&products).to_bits(),
                "{n}"
            );
            let squares: Vec<f64> = x.iter().map(|v| (v - 0.25) * (v - 0.25)).collect();
            let ours = sum_of(&x, |v| (v - 0.25) * (v - 0.25));
            assert_eq!(ours.to_bits(), reference_sum(&squares).to_bits(), "{n}");
        }
    }

    #[test]
    fn sums_agree_with_a_plain_fold_to_round_off() {
        for n in [5, 100, 10_000] {
            let x = values(3, n);
            let fold: f64 = x.iter().fold(0.0, |a, v| a + v);
            let scale: f64 = x.iter().map(|v| v.abs()).sum();
            assert!((sum(&x) - fold).abs() <= 1e-14 * scale, "{n}");
        }
    }

    #[test]
    fn hand_computed_cases() {
        assert_eq!(sum(&[]), 0.0);
        assert_eq!(sum(&[1.0, 2.0, 3.0]), 6.0);
        // nine terms: eight in the lanes, the ninth added after
        assert_eq!(sum(&[1.0; 9]), 9.0);
        assert_eq!(dot(&[1.0, 2.0], &[3.0, 4.0]), 11.0);
        assert_eq!(
            sum_of_pairs(&[1.0, 2.0, 5.0], &[3.0, 4.0], |a, b| a - b),
            -4.0
        );
        assert_eq!(max_abs(&[-3.0, 2.0, -0.0]), 3.0);
        assert_eq!(max_abs(&[]), 0.0);
    }

    #[test]
    fn max_abs_is_the_largest_magnitude_and_passes_over_nan() {
        for n in [0, 1, 7, 8, 9, 100, 1001] {
            let mut x = values(4, n);
            if n > 3 {
                x[n / 2] = f64::NAN;
            }
            let fold = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert_eq!(max_abs(&x).to_bits(), fold.to_bits(), "{n}");
        }
    }
}
