//! Deterministic synthetic demonstrations: smooth, correlated movements whose shape varies with
//! the demonstration index. Used by tests, benchmarks and examples; no randomness, no files.

use nalgebra::DMatrix;

use crate::data::dataset::{Dataset, Demonstration};
use crate::error::Result;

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

/// Number of demonstrations of the built-in pouring set.
pub const POURING_DEMOS: usize = 16;

/// The built-in demonstration set of the editor: `count` pouring movements of the 7 Panda joints
/// (`panda_joint1` … `panda_joint7`), 4 s at 50 Hz. Each one approaches a glass placed a little
/// differently, tilts the wrist by its own amount (0.9 to 2.1 rad) and returns — the paper's
/// robot task. Deterministic: the variations come from [`crate::numeric::rng::Rng`] with a fixed seed.
pub fn pouring_dataset(count: usize) -> Result<Dataset> {
    let mut rng = crate::numeric::rng::Rng::new(0x9017_2024);
    let frames = 201;
    let home = [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785];
    let smooth = |x: f64| {
        let x = x.clamp(0.0, 1.0);
        x * x * (3.0 - 2.0 * x)
    };
    let demos = (0..count)
        .map(|i| {
            // where the glass is: pan of the base, reach (shoulder and elbow), height (wrist)
            let pan = 0.5 * (rng.uniform() - 0.5);
            let reach = 0.25 + 0.25 * rng.uniform();
            let height = 0.2 * (rng.uniform() - 0.5);
            let tilt = 0.9 + 1.2 * rng.uniform();
            let tilt_start = 0.32 + 0.08 * rng.uniform();
            let t: Vec<f64> = (0..frames).map(|k| k as f64 * 0.02).collect();
            let q = DMatrix::from_fn(frames, 7, |r, c| {
                let z = r as f64 / (frames - 1) as f64;
                // out and back: up over the first 30 %, down over the last 30 %
                let envelope = smooth(z / 0.3) * (1.0 - smooth((z - 0.7) / 0.3));
                let tilt_phase = ((z - tilt_start) / 0.3).clamp(0.0, 1.0);
                let pour = (std::f64::consts::PI * tilt_phase).sin().powi(2);
                let approach = match c {
                    0 => pan,
                    1 => reach,
                    3 => 0.8 * reach + height,
                    5 => -0.5 * reach + height,
                    _ => 0.0,
                };
                let wrist = if c == 6 { tilt * pour } else { 0.0 };
                home[c] + approach * envelope + wrist
            });
            Demonstration::new(format!("pour_{i:02}"), t, q)
        })
        .collect::<Result<Vec<_>>>()?;
    Dataset::new((1..=7).map(|j| format!("panda_joint{j}")).collect(), demos)
}

/// Number of demonstrations of the built-in reach set.
pub const REACH_DEMOS: usize = 24;

/// The built-in reach set (`primos example reach`): `count` reaches of the 7 Panda joints
/// (`panda_joint1` … `panda_joint7`) from the home pose of [`pouring_dataset`] to a goal pose of
/// their own, each in 1.6 to 2.4 s at 50 Hz — a minimum-jerk profile, with a lift of the
/// shoulder on the way that varies too. The goals spread the hand over the table in front of
/// the robot; the targets (the hand's final positions) come from the robot's kinematics
/// (`primos_robot::panda::reach_targets`). Deterministic (a fixed seed).
pub fn reach_dataset(count: usize) -> Result<Dataset> {
    let mut rng = crate::numeric::rng::Rng::new(0x4eac_2026);
    let home = [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785];
    let demos = (0..count)
        .map(|i| {
            let mut goal = home;
            goal[0] += 1.4 * (rng.uniform() - 0.5);
            goal[1] += -0.1 + 0.6 * rng.uniform();
            goal[2] += 0.3 * (rng.uniform() - 0.5);
            goal[3] += -0.3 + 0.9 * rng.uniform();
            goal[4] += 0.3 * (rng.uniform() - 0.5);
            goal[5] += -0.2 + 0.5 * rng.uniform();
            goal[6] += 0.6 * (rng.uniform() - 0.5);
            let lift = 0.25 * rng.uniform();
            let duration = 1.6 + 0.8 * rng.uniform();
            let frames = (duration * 50.0).round() as usize + 1;
            let t: Vec<f64> = (0..frames).map(|k| k as f64 * 0.02).collect();
            let q = DMatrix::from_fn(frames, 7, |r, c| {
                let z = r as f64 / (frames - 1) as f64;
                let s = z * z * z * (10.0 + z * (6.0 * z - 15.0));
                let up = if c == 1 {
                    -lift * (std::f64::consts::PI * z).sin()
                } else {
                    0.0
                };
                home[c] + s * (goal[c] - home[c]) + up
            });
            Demonstration::new(format!("reach_{i:02}"), t, q)
        })
        .collect::<Result<Vec<_>>>()?;
    Dataset::new((1..=7).map(|j| format!("panda_joint{j}")).collect(), demos)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pouring_set_is_deterministic_and_varied() {
        let a = pouring_dataset(POURING_DEMOS).unwrap();
        let b = pouring_dataset(POURING_DEMOS).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.len(), 16);
        assert_eq!(a.dofs()[6], "panda_joint7");
        // starts and ends at home, tilts the wrist by different amounts
        let d0 = &a.demos()[0];
        assert!((d0.q()[(0, 3)] + 2.2).abs() < 1e-12 && (d0.q()[(200, 3)] + 2.2).abs() < 1e-12);
        let peaks: Vec<f64> = a
            .demos()
            .iter()
            .map(|d| d.q().column(6).max() - 0.785)
            .collect();
        let (lo, hi) = peaks
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), &p| (l.min(p), h.max(p)));
        assert!(lo > 0.8 && hi < 2.2 && hi - lo > 0.3, "{peaks:?}");
    }

    #[test]
    fn reach_set_is_deterministic_starts_at_home_and_ends_apart() {
        let a = reach_dataset(REACH_DEMOS).unwrap();
        assert_eq!(a, reach_dataset(REACH_DEMOS).unwrap());
        assert_eq!(a.len(), 24);
        let home = [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785];
        for d in a.demos() {
            let last = d.q().nrows() - 1;
            for (c, h) in home.iter().enumerate() {
                assert!((d.q()[(0, c)] - h).abs() < 1e-12);
            }
            // at rest at both ends: the minimum-jerk profile's first difference vanishes there
            assert!((d.q()[(1, 0)] - d.q()[(0, 0)]).abs() < 1e-3);
            assert!((d.q()[(last, 0)] - d.q()[(last - 1, 0)]).abs() < 1e-3);
            let duration = d.t()[last];
            assert!((1.6..=2.4).contains(&duration), "{duration}");
        }
        let pans: Vec<f64> = a
            .demos()
            .iter()
            .map(|d| d.q()[(d.q().nrows() - 1, 0)])
            .collect();
        let spread = pans.iter().cloned().fold(f64::MIN, f64::max)
            - pans.iter().cloned().fold(f64::MAX, f64::min);
        assert!(spread > 0.8, "{pans:?}");
    }
}
