//! The top eigenpairs of a diagonal matrix less a rank-one term, D − ρuuᵀ (ρ > 0), from the
//! secular equation 1 − ρ Σ_l u_l²/(d_l − λ) = 0 (Golub 1973; Bunch, Nielsen & Sorensen 1978).
//! Leave-one-out uses it: without demonstration i, the scatter of the weights is
//! S − m/(m−1)·x_i x_iᵀ, a rank-one downdate of the full one, so each fold costs O(k·r²)
//! instead of a new PCA.
//!
//! The roots interlace the poles (d_{l+1} < λ_l < d_l), so the k largest lie in the k top
//! intervals; each is found by bisection in the distance τ to its nearer pole, which keeps
//! d_l − λ accurate to full relative precision and with it the eigenvectors
//! y ∝ (D − λI)⁻¹u (the device of LAPACK's dlaed4).

use nalgebra::DVector;

/// Components with ρ|u_l|‖u‖ below this fraction of the spectrum's scale are deflated: d_l is
/// then an eigenvalue with eigenvector e_l, up to that much.
const DEFLATION: f64 = 1e-15;
/// Poles closer than this fraction of the scale make the eigenvectors ill-determined.
const CLOSE_POLES: f64 = 1e-11;

/// The `k` largest eigenpairs (λ, y) of D − ρuuᵀ, λ decreasing, y unit vectors in the basis of
/// D. `d` must be sorted decreasing and `rho` positive. `None` when two poles that matter are
/// too close for the secular equation to give accurate vectors: then decompose densely.
pub fn top_eigenpairs(
    d: &[f64],
    u: &[f64],
    rho: f64,
    k: usize,
) -> Option<Vec<(f64, DVector<f64>)>> {
    let r = d.len();
    debug_assert_eq!(u.len(), r);
    debug_assert!(d.windows(2).all(|w| w[0] >= w[1]));
    let u_norm2: f64 = u.iter().map(|x| x * x).sum();
    let scale = d.first().map_or(0.0, |d0| d0.abs()).max(rho * u_norm2);
    let k = k.min(r);
    let unit = |l: usize| {
        let mut e = DVector::zeros(r);
        e[l] = 1.0;
        e
    };
    if scale == 0.0 {
        return Some((0..k).map(|l| (d[l], unit(l))).collect());
    }
    let u_norm = u_norm2.sqrt();
    let (mut pairs, active): (Vec<(f64, DVector<f64>)>, Vec<usize>) = {
        let mut deflated = Vec::new();
        let mut active = Vec::new();
        for l in 0..r {
            if rho * u[l].abs() * u_norm <= DEFLATION * scale {
                deflated.push((d[l], unit(l)));
            } else {
                active.push(l);
            }
        }
        (deflated, active)
    };
    let roots = k.min(active.len());
    // the poles that bound the roots asked for must be apart
    let bounding = &active[..(roots + 1).min(active.len())];
    let close = |a: f64, b: f64| (a - b).abs() <= CLOSE_POLES * scale;
    if bounding.windows(2).any(|w| close(d[w[0]], d[w[1]]))
        || pairs
            .iter()
            .any(|(dl, _)| bounding.iter().any(|&b| close(*dl, d[b])))
    {
        return None;
    }
    let active_norm2: f64 = active.iter().map(|&l| u[l] * u[l]).sum();
    // the active poles and weights gathered once, for the many evaluations of the bisections
    let poles: Vec<f64> = active.iter().map(|&l| d[l]).collect();
    let weights: Vec<f64> = active.iter().map(|&l| u[l] * u[l]).collect();
    let secular = |origin: f64, tau: f64| {
        1.0 - rho * primos_kernels::sum_of_pairs(&weights, &poles, |w, p| w / ((p - origin) - tau))
    };
    for j in 0..roots {
        let hi = d[active[j]];
        let lower_pole = active.get(j + 1).map(|&l| d[l]);
        let lo = lower_pole.unwrap_or(hi - rho * active_norm2);
        let mid = 0.5 * (lo + hi);
        // the root is above the midpoint when the (decreasing) function is still positive there
        let (origin, mut a, mut b) = match lower_pole {
            Some(p) if secular(hi, mid - hi) < 0.0 => (p, 0.0, mid - p),
            _ if secular(hi, mid - hi) >= 0.0 => (hi, mid - hi, 0.0),
            _ => (hi, lo - hi, mid - hi),
        };
        for _ in 0..1100 {
            let c = 0.5 * (a + b);
            if c <= a || c >= b || (b - a) <= f64::EPSILON * a.abs().max(b.abs()) {
                break;
            }
            if secular(origin, c) > 0.0 {
                a = c;
            } else {
                b = c;
            }
        }
        let tau = 0.5 * (a + b);
        let mut y = DVector::zeros(r);
        for &l in &active {
            y[l] = u[l] / ((d[l] - origin) - tau);
        }
        let norm = y.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        y /= norm;
        pairs.push((origin + tau, y));
    }
    pairs.sort_by(|x, y| y.0.total_cmp(&x.0));
    pairs.truncate(k);
    Some(pairs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::rng::Rng;
    use nalgebra::DMatrix;

    /// Dense reference: the same matrix decomposed by nalgebra.
    fn dense(d: &[f64], u: &[f64], rho: f64) -> Vec<(f64, DVector<f64>)> {
        let r = d.len();
        let uu = DVector::from_column_slice(u);
        let a = DMatrix::from_diagonal(&DVector::from_column_slice(d)) - rho * &uu * uu.transpose();
        let eig = a.symmetric_eigen();
        let mut pairs: Vec<_> = (0..r)
            .map(|i| (eig.eigenvalues[i], eig.eigenvectors.column(i).into_owned()))
            .collect();
        pairs.sort_by(|x, y| y.0.total_cmp(&x.0));
        pairs
    }

    #[test]
    fn a_two_by_two_case_by_hand() {
        // D = diag(3, 1), u = (1, 1), ρ = 1: [[2, −1], [−1, 0]], λ = 1 ± √2
        let pairs = top_eigenpairs(&[3.0, 1.0], &[1.0, 1.0], 1.0, 2).unwrap();
        assert!((pairs[0].0 - (1.0 + 2f64.sqrt())).abs() < 1e-14);
        assert!((pairs[1].0 - (1.0 - 2f64.sqrt())).abs() < 1e-14);
        // (2 − λ)y₁ = y₂ for the top pair: y ∝ (1, 1 − √2)
        let y = &pairs[0].1;
        assert!((y[1] / y[0] - (1.0 - 2f64.sqrt())).abs() < 1e-13);
    }

    #[test]
    fn matches_a_dense_decomposition_on_random_spectra() {
        let mut rng = Rng::new(5);
        for trial in 0..50 {
            let r = 2 + trial % 30;
            let mut d: Vec<f64> = (0..r).map(|_| rng.normal().abs() * 10.0 + 0.01).collect();
            d.sort_by(|a, b| b.total_cmp(a));
            let u: Vec<f64> = (0..r).map(|_| rng.normal()).collect();
            let rho = 0.1 + rng.normal().abs();
            let k = 1 + trial % r;
            let got = top_eigenpairs(&d, &u, rho, k).unwrap();
            let want = dense(&d, &u, rho);
            assert_eq!(got.len(), k);
            for ((gl, gv), (wl, wv)) in got.iter().zip(&want) {
                assert!((gl - wl).abs() < 1e-11 * d[0], "{gl} vs {wl}");
                let dot = gv.dot(wv).abs();
                assert!((dot - 1.0).abs() < 1e-9, "trial {trial}: |v·w| = {dot}");
            }
        }
    }

    #[test]
    fn deflated_components_keep_their_eigenpairs() {
        // u has no weight on the second axis: 5 stays an eigenvalue with e₂
        let got = top_eigenpairs(&[9.0, 5.0, 1.0], &[1.0, 0.0, 2.0], 0.5, 3).unwrap();
        let want = dense(&[9.0, 5.0, 1.0], &[1.0, 0.0, 2.0], 0.5);
        for ((gl, gv), (wl, wv)) in got.iter().zip(&want) {
            assert!((gl - wl).abs() < 1e-12);
            assert!((gv.dot(wv).abs() - 1.0).abs() < 1e-12);
        }
        assert!(got.iter().any(|(l, v)| *l == 5.0 && v[1] == 1.0));
    }

    #[test]
    fn close_poles_ask_for_a_dense_decomposition() {
        assert!(top_eigenpairs(&[2.0, 2.0, 1.0], &[1.0, 1.0, 1.0], 0.3, 2).is_none());
        let zero = top_eigenpairs(&[0.0, 0.0], &[0.0, 0.0], 1.0, 2).unwrap();
        assert_eq!(zero.iter().map(|p| p.0).collect::<Vec<_>>(), [0.0, 0.0]);
    }
}
