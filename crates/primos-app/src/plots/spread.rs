//! Many demonstrations as their spread: above [`SPREAD_ABOVE`] visible demonstrations a joint
//! plot draws the 5–95 % and 25–75 % envelopes and the median over them (each demonstration
//! stretched to the duration and sampled on a common grid) instead of hundreds of curves — what
//! a paper's figure shows, and a few shapes to draw instead of a hairball.

use super::faint::Content;
use crate::editor::Editor;
use primos_math::basis::{phases, uniform_phases, value_at_phase};

/// Above this many visible demonstrations the plots draw their spread (when the user wants it).
pub const SPREAD_ABOVE: usize = 40;

/// Points of the common grid.
const GRID: usize = 120;

/// The quantiles the spread draws.
pub const QUANTILES: [f64; 5] = [0.05, 0.25, 0.5, 0.75, 0.95];

/// The spread of the visible demonstrations of one DoF: x values and one curve per quantile.
#[derive(Debug, Default)]
pub struct Spread {
    content: Option<Content>,
    pub xs: Vec<f64>,
    /// `curves[q][j]`: quantile `QUANTILES[q]` at `xs[j]`.
    pub curves: [Vec<f64>; 5],
}

impl Spread {
    /// Keeps the curves while `content` is the same; otherwise computes them. The quantiles
    /// are over phase: another duration only stretches the x values (a prediction moves the
    /// duration on show every time its fraction does).
    pub fn update(&mut self, content: Content, editor: &Editor) {
        match &self.content {
            Some(c) if *c == content => return,
            Some(c) if c.revision == content.revision && c.dof == content.dof => {
                self.xs = grid(content.duration);
            }
            _ => (self.xs, self.curves) = spread(editor, content.dof, content.duration),
        }
        self.content = Some(content);
    }
}

/// Quantile p of sorted values, interpolating linearly between order statistics (NumPy's
/// default): position p·(N − 1).
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let x = p.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let k = (x.floor() as usize).min(sorted.len() - 1);
    let k1 = (k + 1).min(sorted.len() - 1);
    sorted[k] + (sorted[k1] - sorted[k]) * (x - k as f64)
}

/// The common grid's x values over `duration`.
fn grid(duration: f64) -> Vec<f64> {
    (0..GRID)
        .map(|j| j as f64 / (GRID - 1) as f64 * duration)
        .collect()
}

/// The spread of the visible demonstrations of DoF `dof` on a grid over `duration`.
fn spread(editor: &Editor, dof: usize, duration: f64) -> (Vec<f64>, [Vec<f64>; 5]) {
    let mut curves: [Vec<f64>; 5] = Default::default();
    let Some(dataset) = editor.dataset() else {
        return (Vec::new(), curves);
    };
    let shown: Vec<_> = dataset
        .demos()
        .iter()
        .zip(editor.visible())
        .filter(|(_, s)| **s)
        .map(|(d, _)| d)
        .collect();
    if shown.is_empty() {
        return (Vec::new(), curves);
    }
    let xs = grid(duration);
    // each demonstration's phases once, then the DoF's value at every grid phase
    let takes: Vec<_> = shown.iter().map(|d| (phases(d.t()), d.q())).collect();
    let mut values = Vec::with_capacity(shown.len());
    for z in uniform_phases(GRID) {
        values.clear();
        values.extend(
            takes
                .iter()
                .map(|(zs, q)| value_at_phase(zs, q.column(dof).as_slice(), z)),
        );
        values.sort_by(f64::total_cmp);
        for (curve, &p) in curves.iter_mut().zip(&QUANTILES) {
            curve.push(quantile(&values, p));
        }
    }
    (xs, curves)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let v = [1.0, 2.0, 4.0, 8.0, 16.0];
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert_eq!(quantile(&v, 0.5), 4.0);
        assert_eq!(quantile(&v, 1.0), 16.0);
        // 0.25·4 = 1 → the second value; 0.05·4 = 0.2 → 1 + 0.2·(2 − 1)
        assert_eq!(quantile(&v, 0.25), 2.0);
        assert!((quantile(&v, 0.05) - 1.2).abs() < 1e-15);
        assert!(quantile(&[], 0.5).is_nan());
    }
}
