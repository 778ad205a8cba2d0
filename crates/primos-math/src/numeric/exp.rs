//! `exp` of many values at once, with the bits of `libm::exp` (the basis functions' exponentials,
//! Eq. 1: a design matrix is T × n of them).
//!
//! `libm::exp` is FreeBSD's `e_exp.c`: reduce x to r = x − k·ln 2 (|r| ≤ ½ ln 2), a rational
//! approximation of eʳ, then 2ᵏ·eʳ. Every step is an IEEE addition, multiplication or division,
//! so the same steps on four lanes of an AVX2 register give the same bits, four at a time. Where
//! the CPU has no AVX2 (and in a browser) each value goes through `libm::exp` itself.

/// `libm::exp` of every value of `values`, in place (the same bits, on every platform).
pub fn exp_in_place(values: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        unsafe { exp_in_place_avx2(values) };
        return;
    }
    for v in values {
        *v = libm::exp(*v);
    }
}

/// [`exp_in_place`] four values at a time; a group of four with a value that takes one of the
/// scalar function's special paths (|x| ≥ 708.39…, where the result nears overflow or
/// underflow, ±∞, NaN) goes through `libm::exp` value by value, as does the tail.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn exp_in_place_avx2(values: &mut [f64]) {
    use std::arch::x86_64::{_mm256_loadu_pd, _mm256_storeu_pd};
    let mut chunks = values.chunks_exact_mut(4);
    for chunk in chunks.by_ref() {
        // SAFETY: the chunk holds four f64 (unaligned loads and stores)
        let x = unsafe { _mm256_loadu_pd(chunk.as_ptr()) };
        match exp4(x) {
            // SAFETY: as the load
            Some(y) => unsafe { _mm256_storeu_pd(chunk.as_mut_ptr(), y) },
            None => chunk.iter_mut().for_each(|v| *v = libm::exp(*v)),
        }
    }
    for v in chunks.into_remainder() {
        *v = libm::exp(*v);
    }
}

/// `e_exp.c`'s steps on four lanes: `None` when a lane needs one of its special paths.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn exp4(x: std::arch::x86_64::__m256d) -> Option<std::arch::x86_64::__m256d> {
    use std::arch::x86_64::*;
    // e_exp.c's constants, by their bits (as its comments give them)
    const LN2HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    const INVLN2: f64 = f64::from_bits(0x3ff7_1547_652b_82fe);
    const P1: f64 = f64::from_bits(0x3fc5_5555_5555_553e);
    const P2: f64 = f64::from_bits(0xbf66_c16c_16be_bd93);
    const P3: f64 = f64::from_bits(0x3f11_566a_af25_de2c);
    const P4: f64 = f64::from_bits(0xbebb_bd41_c5d2_6bf1);
    const P5: f64 = f64::from_bits(0x3e66_3769_72be_a4d0);
    let splat = _mm256_set1_pd;
    let words = _mm256_set1_epi64x;
    // the high word of |x|, which e_exp.c branches on
    let hx = _mm256_srli_epi64::<32>(_mm256_and_si256(
        _mm256_castpd_si256(x),
        words(0x7fff_ffff_ffff_ffff),
    ));
    let above = |w: i64| _mm256_castsi256_pd(_mm256_cmpgt_epi64(hx, words(w)));
    // |x| ≥ 708.39… (and ±∞, NaN): near overflow or underflow, e_exp.c's own cases
    if _mm256_movemask_pd(above(0x4086_232a)) != 0 {
        return None;
    }
    let reduced = above(0x3fd6_2e42); // |x| > ½ ln 2: k ≠ 0
    let wide = above(0x3ff0_a2b1); // |x| ≥ 1.5 ln 2: k = ⌊x/ln 2 ± ½⌉ toward zero
    let not_tiny = above(0x3e30_0000); // |x| > 2⁻²⁸ (else eˣ = 1 + x)
    let negative = _mm256_cmp_pd::<_CMP_LT_OQ>(x, splat(0.0));
    let half = _mm256_blendv_pd(splat(0.5), splat(-0.5), negative);
    let k_wide = _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(_mm256_add_pd(
        _mm256_mul_pd(splat(INVLN2), x),
        half,
    ));
    let k_near = _mm256_blendv_pd(splat(1.0), splat(-1.0), negative);
    let k = _mm256_blendv_pd(_mm256_blendv_pd(splat(0.0), k_near, reduced), k_wide, wide);
    // with k = 0 these are e_exp.c's hi = x, lo = 0 and x itself, bit for bit
    let hi = _mm256_sub_pd(x, _mm256_mul_pd(k, splat(LN2HI)));
    let lo = _mm256_mul_pd(k, splat(LN2LO));
    let r = _mm256_sub_pd(hi, lo);
    let rr = _mm256_mul_pd(r, r);
    let mut p = _mm256_add_pd(splat(P4), _mm256_mul_pd(rr, splat(P5)));
    p = _mm256_add_pd(splat(P3), _mm256_mul_pd(rr, p));
    p = _mm256_add_pd(splat(P2), _mm256_mul_pd(rr, p));
    p = _mm256_add_pd(splat(P1), _mm256_mul_pd(rr, p));
    let c = _mm256_sub_pd(r, _mm256_mul_pd(rr, p));
    let quotient = _mm256_div_pd(_mm256_mul_pd(r, c), _mm256_sub_pd(splat(2.0), c));
    let y = _mm256_add_pd(splat(1.0), _mm256_add_pd(_mm256_sub_pd(quotient, lo), hi));
    // scalbn(y, k) for −1022 ≤ k ≤ 1023 (here |k| ≤ 1022) is one product with 2ᵏ; 2⁰ = 1 keeps y
    let k32 = _mm256_cvtpd_epi32(k);
    let two_to_k = _mm256_castsi256_pd(_mm256_slli_epi64::<52>(_mm256_add_epi64(
        _mm256_cvtepi32_epi64(k32),
        words(1023),
    )));
    let scaled = _mm256_mul_pd(y, two_to_k);
    let tiny = _mm256_add_pd(splat(1.0), x);
    Some(_mm256_blendv_pd(tiny, scaled, not_tiny))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::rng::Rng;

    fn check(values: &[f64]) {
        let mut got = values.to_vec();
        exp_in_place(&mut got);
        for (x, y) in values.iter().zip(&got) {
            assert_eq!(
                y.to_bits(),
                libm::exp(*x).to_bits(),
                "exp({x:e}) = {y:e}, libm {:e}",
                libm::exp(*x)
            );
        }
    }

    /// A value whose high word (of |x|) is `high`, with a random low word and sign.
    fn with_high_word(rng: &mut Rng, high: u32) -> f64 {
        let low = rng.next_u64() & 0xffff_ffff;
        let sign = if rng.uniform() < 0.5 { 1u64 << 63 } else { 0 };
        f64::from_bits(sign | (u64::from(high) << 32) | low)
    }

    #[test]
    fn exp_has_the_bits_of_libm_on_every_path() {
        let mut rng = Rng::new(5);
        let mut values = Vec::new();
        // the basis functions' range: 0 down to several hundred below
        values.extend((0..200_000).map(|_| -800.0 * rng.uniform()));
        values.extend((0..100_000).map(|_| 1600.0 * rng.uniform() - 800.0));
        values.extend((0..100_000).map(|_| 4.0 * rng.uniform() - 2.0));
        // magnitudes from 2⁻⁴⁰ to 2¹⁰, either sign
        values.extend((0..100_000).map(|i| {
            let m = 2f64.powf(50.0 * rng.uniform() - 40.0);
            if i % 2 == 0 { m } else { -m }
        }));
        // each side of every threshold e_exp.c branches on, and k's ends near ±708
        for high in [
            0x3e30_0000u32,
            0x3fd6_2e42,
            0x3ff0_a2b2,
            0x4086_232b,
            0x4086_2e42,
        ] {
            for h in [high - 1, high, high + 1] {
                values.extend((0..2_000).map(|_| with_high_word(&mut rng, h)));
            }
        }
        values.extend((0..20_000).map(|_| -708.0 - 0.5 * rng.uniform()));
        values.extend((0..20_000).map(|_| 708.0 + 2.0 * rng.uniform()));
        // exact and special values, in every lane position
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            0.5 * std::f64::consts::LN_2,
            -0.5 * std::f64::consts::LN_2,
            1.5 * std::f64::consts::LN_2,
            -1.5 * std::f64::consts::LN_2,
            708.396_418_532_264,
            -708.396_418_532_264,
            709.782_712_893_384,
            -745.133_219_101_941,
            -746.0,
            710.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MAX,
            f64::MIN,
        ];
        for s in special {
            for lane in 0..4 {
                let mut four = [-1.25, -3.5, -0.01, -40.0];
                four[lane] = s;
                values.extend(four);
            }
        }
        // lengths 0 to 9: the tail after the groups of four
        for n in 0..10 {
            check(&values[..n]);
        }
        check(&values);
    }

    #[test]
    fn exp_by_hand() {
        let mut v = [0.0, 1.0, -1.0, 2.0f64.ln(), -1e-300];
        exp_in_place(&mut v);
        assert_eq!(v[0], 1.0);
        // within the algorithm's error of one ulp (e itself comes out one ulp high)
        assert!((v[1] - std::f64::consts::E).abs() <= 5e-16);
        assert!((v[2] - 1.0 / std::f64::consts::E).abs() <= 6e-17);
        assert!((v[3] - 2.0).abs() <= 5e-16);
        assert_eq!(v[4], 1.0);
    }
}
