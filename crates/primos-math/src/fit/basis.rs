//! The normalized radial basis of SPEC §2 (the Φ of Eq. 1): n Gaussians on the phase axis,
//! normalized to sum to one at every phase.

use nalgebra::DMatrix;

use crate::data::params::FitParams;

/// Phase of every time stamp, z_k = (t_k − t₁)/(t_T − t₁) (SPEC §2).
///
/// The caller guarantees at least two strictly increasing stamps; a single stamp maps to 0.
pub fn phases(t: &[f64]) -> Vec<f64> {
    let (Some(&first), Some(&last)) = (t.first(), t.last()) else {
        return Vec::new();
    };
    let span = last - first;
    if span <= 0.0 {
        return vec![0.0; t.len()];
    }
    t.iter().map(|&tk| (tk - first) / span).collect()
}

/// The value of one DoF of a demonstration (`column`, at its phases `z_demo`, increasing) at
/// phase `z`, linear between its own phases and held at the ends.
pub fn value_at_phase(z_demo: &[f64], column: &[f64], z: f64) -> f64 {
    let k = z_demo.partition_point(|&p| p < z);
    if k == 0 {
        return column[0];
    }
    if k >= z_demo.len() {
        return column[column.len() - 1];
    }
    let (z0, z1) = (z_demo[k - 1], z_demo[k]);
    let w = if z1 > z0 { (z - z0) / (z1 - z0) } else { 1.0 };
    column[k - 1] + w * (column[k] - column[k - 1])
}

/// Evenly spaced phases 0, 1/(T−1), …, 1 for a grid of `steps` points (time modulation, SPEC §5).
pub fn uniform_phases(steps: usize) -> Vec<f64> {
    match steps {
        0 => Vec::new(),
        1 => vec![0.0],
        _ => (0..steps).map(|k| k as f64 / (steps - 1) as f64).collect(),
    }
}

/// n normalized Gaussian basis functions of width h: centers c_i evenly spaced over
/// [−2h, 1 + 2h] (c = 0.5 for n = 1), b_i(z) = exp(−(z − c_i)²/(2h)), Φ_i = b_i/Σ_j b_j.
#[derive(Debug, Clone, PartialEq)]
pub struct RbfBasis {
    width: f64,
    centers: Vec<f64>,
}

impl RbfBasis {
    /// The basis of a checked parameter set.
    pub fn new(params: &FitParams) -> Self {
        let n = params.basis();
        let h = params.width();
        let centers = if n == 1 {
            vec![0.5]
        } else {
            let (lo, hi) = (-2.0 * h, 1.0 + 2.0 * h);
            (0..n)
                .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
                .collect()
        };
        Self { width: h, centers }
    }

    /// Number of basis functions n.
    pub fn len(&self) -> usize {
        self.centers.len()
    }

    /// Always false: a basis has at least one function.
    pub fn is_empty(&self) -> bool {
        self.centers.is_empty()
    }

    /// Centers c_i.
    pub fn centers(&self) -> &[f64] {
        &self.centers
    }

    /// Width h.
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Φ(z) written into `out` (length n).
    ///
    /// The exponents are shifted by their maximum before `exp` (the same ratio b_i/Σb_j), so a
    /// tiny width far from every center gives a valid partition of unity instead of 0/0.
    /// `libm::exp` keeps the bits identical on every platform (native and wasm).
    pub fn eval_into(&self, z: f64, out: &mut [f64]) {
        let inv = 1.0 / (2.0 * self.width);
        let mut max_e = f64::NEG_INFINITY;
        for (o, &c) in out.iter_mut().zip(&self.centers) {
            let d = z - c;
            let e = -d * d * inv;
            *o = e;
            if e > max_e {
                max_e = e;
            }
        }
        for o in out.iter_mut() {
            *o -= max_e;
        }
        for o in out.iter_mut() {
            *o = libm::exp(*o);
        }
        let mut sum = 0.0;
        for o in out.iter() {
            sum += *o;
        }
        for o in out.iter_mut() {
            *o /= sum;
        }
    }

    /// Φ(z) as a new vector.
    pub fn eval(&self, z: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.len()];
        self.eval_into(z, &mut out);
        out
    }

    /// Φ(z) into `out` with two `exp` instead of n: the centers are evenly spaced (step Δ), so
    /// b_{i+1}/b_i = exp((2Δ(z − c_i) − Δ²)/(2h)) falls by exp(−Δ²/h) from one i to the next,
    /// and the same holds downwards. From the center nearest z (b = 1, the largest) outwards
    /// every ratio is ≤ 1, so nothing overflows; each value carries a relative error of about
    /// n ulps against [`Self::eval_into`] (not its bits: fits use that one).
    pub fn eval_by_recurrence_into(&self, z: f64, out: &mut [f64]) {
        let n = self.centers.len();
        if n < 3 {
            return self.eval_into(z, out);
        }
        let step = self.centers[1] - self.centers[0];
        let inv = 1.0 / (2.0 * self.width);
        let fall = libm::exp(-step * step * 2.0 * inv);
        let nearest = (((z - self.centers[0]) / step).round().max(0.0) as usize).min(n - 1);
        let d = z - self.centers[nearest];
        out[nearest] = 1.0;
        let mut sum = 1.0;
        // upwards: b_{i+1} = b_i · g_i, g_{i+1} = g_i · fall
        let mut g = libm::exp((2.0 * step * d - step * step) * inv);
        let mut b = 1.0;
        for o in out.iter_mut().skip(nearest + 1) {
            b *= g;
            g *= fall;
            *o = b;
            sum += b;
        }
        // downwards: b_{i−1} = b_i · k_i, k_{i−1} = k_i · fall
        let mut k = libm::exp((-2.0 * step * d - step * step) * inv);
        let mut b = 1.0;
        for o in out[..nearest].iter_mut().rev() {
            b *= k;
            k *= fall;
            *o = b;
            sum += b;
        }
        for o in out.iter_mut() {
            *o /= sum;
        }
    }

    /// [`Self::matrix`] by [`Self::eval_by_recurrence_into`]: what a search over many time
    /// scalings (the prediction's durations) spends its time on.
    pub fn matrix_by_recurrence(&self, phases: &[f64]) -> DMatrix<f64> {
        let n = self.len();
        let mut phi = DMatrix::zeros(phases.len(), n);
        let mut row = vec![0.0; n];
        for (k, &z) in phases.iter().enumerate() {
            self.eval_by_recurrence_into(z, &mut row);
            for (i, &v) in row.iter().enumerate() {
                phi[(k, i)] = v;
            }
        }
        phi
    }

    /// The T×n design matrix Φ with row k = Φ(z_k)ᵀ.
    pub fn matrix(&self, phases: &[f64]) -> DMatrix<f64> {
        let n = self.len();
        let mut phi = DMatrix::zeros(phases.len(), n);
        let mut row = vec![0.0; n];
        for (k, &z) in phases.iter().enumerate() {
            self.eval_into(z, &mut row);
            for (i, &v) in row.iter().enumerate() {
                phi[(k, i)] = v;
            }
        }
        phi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn basis(n: usize, h: Option<f64>) -> RbfBasis {
        RbfBasis::new(&FitParams::new(n, h, 0.0).unwrap())
    }

    #[test]
    fn values_between_phases_are_linear_and_held_at_the_ends() {
        // stamps 0, 1, 3: phases 0, 1/3, 1
        let z = phases(&[0.0, 1.0, 3.0]);
        let q = [0.0, 10.0, 30.0];
        assert_eq!(value_at_phase(&z, &q, 0.0), 0.0);
        // 0.5 is a quarter of the way from 1/3 to 1: 10 + 0.25·20
        assert!((value_at_phase(&z, &q, 0.5) - 15.0).abs() < 1e-12);
        assert_eq!(value_at_phase(&z, &q, 1.0), 30.0);
        assert_eq!(value_at_phase(&z, &q, -0.1), 0.0);
        assert_eq!(value_at_phase(&z, &q, 1.1), 30.0);
    }

    #[test]
    fn phases_map_to_unit_interval() {
        assert_eq!(phases(&[2.0, 3.0, 6.0]), vec![0.0, 0.25, 1.0]);
        assert_eq!(uniform_phases(3), vec![0.0, 0.5, 1.0]);
    }

    #[test]
    fn centers_follow_the_spec() {
        let b = basis(3, Some(0.25));
        assert_eq!(b.centers(), &[-0.5, 0.5, 1.5]);
        assert_eq!(basis(1, None).centers(), &[0.5]);
    }

    #[test]
    fn hand_computed_two_basis_case() {
        // n = 2, h = 0.25: c = (−0.5, 1.5). At z = 0: b = (e^{−0.5}, e^{−4.5}).
        let b = basis(2, Some(0.25));
        let phi = b.eval(0.0);
        let (b1, b2) = ((-0.5f64).exp(), (-4.5f64).exp());
        assert!((phi[0] - b1 / (b1 + b2)).abs() < 1e-15);
        assert!((phi[1] - b2 / (b1 + b2)).abs() < 1e-15);
        // symmetric at z = 0.5
        let mid = b.eval(0.5);
        assert!((mid[0] - 0.5).abs() < 1e-15);
    }

    #[test]
    fn the_recurrence_is_the_direct_basis_to_round_off() {
        for (n, h) in [
            (3, None),
            (5, Some(0.3)),
            (20, None),
            (30, Some(1e-4)),
            (40, Some(0.05)),
        ] {
            let b = basis(n, h);
            let mut want = vec![0.0; n];
            let mut got = vec![0.0; n];
            for k in 0..=400 {
                let z = -1.5 + 4.0 * k as f64 / 400.0;
                b.eval_into(z, &mut want);
                b.eval_by_recurrence_into(z, &mut got);
                for i in 0..n {
                    assert!(
                        // n² ulps at most above 1e-100 (below, both only approximate the tails)
                        (got[i] - want[i]).abs() <= 1e-12 * want[i] + 1e-100
                            && (got[i] - want[i]).abs() <= 1e-14,
                        "n = {n}, h = {h:?}, z = {z}, i = {i}: {} vs {}",
                        got[i],
                        want[i]
                    );
                }
            }
        }
        let b = basis(20, None);
        let z = [0.0, 0.31, 1.0];
        assert!((b.matrix_by_recurrence(&z) - b.matrix(&z)).abs().max() < 1e-14);
    }

    #[test]
    fn partition_of_unity_even_for_tiny_width() {
        for h in [1e-300, 1e-12, 1e-3, 1.0] {
            let b = basis(7, Some(h));
            for z in [0.0, 0.123, 0.5, 1.0] {
                let s: f64 = b.eval(z).iter().sum();
                assert!((s - 1.0).abs() < 1e-12, "h={h} z={z} s={s}");
            }
        }
    }
}
