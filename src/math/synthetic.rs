//! Deterministic synthetic demonstrations: smooth, correlated movements whose shape varies with
//! the demonstration index. Used by tests, benchmarks and examples; no randomness, no files.

use nalgebra::DMatrix;

use super::dataset::{Dataset, Demonstration};
use super::error::Result;

/// `m` demonstrations of `d` DoFs with `frames` frames each (10 ms apart).
///
/// Demonstration i is a sum of two smooth shapes with amplitudes depending on i, so the weight
/// vectors span a low-dimensional subspace plus a little per-DoF variation.
/// Errors only for `frames < 2`, `m = 0` or `d = 0`.
pub fn wave_dataset(m: usize, d: usize, frames: usize) -> Result<Dataset> {
    let demos = (0..m)
        .map(|i| {
            let t: Vec<f64> = (0..frames).map(|k| k as f64 * 0.01).collect();
            let a = 1.0 + 0.3 * i as f64;
            let b = (i as f64 * 0.7).sin();
            let c0 = (i as f64 * 1.3).cos() * 0.2;
            let q = DMatrix::from_fn(frames, d, |r, c| {
                let z = r as f64 / (frames.max(2) - 1) as f64;
                let cf = c as f64;
                a * (3.0 * z + cf).sin()
                    + b * z * z * (cf + 1.0)
                    + 0.1 * cf
                    + c0 * (7.0 * z * (cf + 1.0)).cos()
            });
            Demonstration::new(format!("d{i}"), t, q)
        })
        .collect::<Result<Vec<_>>>()?;
    Dataset::new((0..d).map(|c| format!("q{c}")).collect(), demos)
}
