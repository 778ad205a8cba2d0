//! Helpers of the joint plots: thinning long faint lines, plot series, the ±2σ band.

use egui_plot::PlotPoints;

/// Points drawn per faint line (a demonstration, a sample): enough for a smooth curve at plot
/// widths, few enough that 18 demonstrations and 50 samples in 6 plots stay within a frame.
pub const FAINT_POINTS: usize = 100;

/// Indices 0..n thinned to about `max`, always keeping the first and the last.
pub fn thinned(n: usize, max: usize) -> impl Iterator<Item = usize> {
    let stride = n.div_ceil(max.max(2)).max(1);
    (0..n)
        .step_by(stride)
        .chain((n > 0 && !(n - 1).is_multiple_of(stride)).then(|| n - 1))
}

/// Plot points from x values and y values.
pub fn series<'a>(xs: &[f64], ys: impl IntoIterator<Item = f64>) -> PlotPoints<'a> {
    xs.iter().copied().zip(ys).map(|(x, y)| [x, y]).collect()
}

/// Mean ∓ 2σ.
pub fn two_sigma(mean: &[f64], sd: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let lo = mean.iter().zip(sd).map(|(m, s)| m - 2.0 * s).collect();
    let hi = mean.iter().zip(sd).map(|(m, s)| m + 2.0 * s).collect();
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_both_ends_and_caps_the_count() {
        assert_eq!(thinned(5, 100).collect::<Vec<_>>(), vec![0, 1, 2, 3, 4]);
        assert_eq!(thinned(10, 4).collect::<Vec<_>>(), vec![0, 3, 6, 9]);
        assert_eq!(thinned(11, 4).collect::<Vec<_>>(), vec![0, 3, 6, 9, 10]);
        let long: Vec<usize> = thinned(600, 100).collect();
        assert!(long.len() <= 101 && long[0] == 0 && *long.last().unwrap() == 599);
        assert_eq!(thinned(0, 10).count(), 0);
        assert_eq!(thinned(1, 10).collect::<Vec<_>>(), vec![0]);
    }

    #[test]
    fn two_sigma_is_mean_minus_and_plus_twice_sd() {
        let (lo, hi) = two_sigma(&[1.0, -2.0], &[0.5, 0.0]);
        assert_eq!((lo, hi), (vec![0.0, -2.0], vec![2.0, -2.0]));
    }
}
