//! A trajectory against per-DoF bounds: where, and by how much, a DoF leaves its position range
//! [lower, upper], and where its finite-difference velocity (q_{k+1} − q_k)/(t_{k+1} − t_k)
//! exceeds its velocity limit — which scales with 1/duration, so time modulation matters. The
//! bounds come from a robot (`robot::limits`, the URDF's `<limit>`); this part needs none.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::error::MathError;
use crate::generate::gaussian::Gaussian;
use crate::numeric::rng::Rng;

/// The bounds of one DoF (`None`: not bounded).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DofBounds {
    /// Position range (lower, upper).
    pub range: Option<(f64, f64)>,
    /// Largest |velocity|.
    pub velocity: Option<f64>,
}

/// One excursion past a limit: a maximal run of consecutive steps (position) or intervals
/// (velocity) outside it, reported at its worst point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Excursion {
    /// The trajectory's DoF (column).
    pub dof: usize,
    /// When the excess is largest (for a velocity: the middle of its interval), seconds.
    pub t: f64,
    /// How far past the limit, in the DoF's units (rad, m; rad/s, m/s for a velocity).
    pub excess: f64,
    /// The limit passed: the lower or upper bound, or the velocity limit.
    pub limit: f64,
}

impl Excursion {
    /// For a velocity excursion: |v| / limit at its worst (1.4 = 40 % too fast).
    pub fn ratio(&self) -> f64 {
        (self.limit + self.excess) / self.limit
    }
}

/// Every excursion of one trajectory, position and velocity, by DoF then time.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct LimitReport {
    pub position: Vec<Excursion>,
    pub velocity: Vec<Excursion>,
}

impl LimitReport {
    /// Whether the trajectory stays within every limit.
    pub fn within(&self) -> bool {
        self.position.is_empty() && self.velocity.is_empty()
    }

    /// The largest excess of each kind (0 where none).
    pub fn worst(&self) -> (f64, f64) {
        let max = |v: &[Excursion]| v.iter().map(|e| e.excess).fold(0.0, f64::max);
        (max(&self.position), max(&self.velocity))
    }

    /// How far from within: the largest relative excess — a position's over its range's width,
    /// a velocity's over its limit (0 when within).
    pub fn severity(&self, bounds: &[DofBounds]) -> f64 {
        let position = self.position.iter().map(|e| {
            let width = bounds
                .get(e.dof)
                .and_then(|b| b.range)
                .map_or(1.0, |(lo, hi)| hi - lo);
            if width > 0.0 {
                e.excess / width
            } else {
                f64::INFINITY
            }
        });
        let velocity = self.velocity.iter().map(|e| e.ratio() - 1.0);
        position.chain(velocity).fold(0.0, f64::max)
    }

    /// The velocity excursion with the largest |v|/limit, if any.
    pub fn fastest(&self) -> Option<&Excursion> {
        self.velocity
            .iter()
            .max_by(|a, b| a.ratio().total_cmp(&b.ratio()))
    }
}

/// The excursions of `values` (excess, limit per step, at `times`) with excess above 0: each
/// maximal run of positive values once, at its largest.
fn runs(
    dof: usize,
    times: impl Iterator<Item = f64>,
    values: impl Iterator<Item = (f64, f64)>,
    out: &mut Vec<Excursion>,
) {
    let mut current: Option<Excursion> = None;
    for (t, (v, limit)) in times.zip(values) {
        if v > 0.0 {
            match current.as_mut() {
                Some(e) if v > e.excess => {
                    *e = Excursion {
                        dof,
                        t,
                        excess: v,
                        limit,
                    }
                }
                Some(_) => {}
                None => {
                    current = Some(Excursion {
                        dof,
                        t,
                        excess: v,
                        limit,
                    })
                }
            }
        } else if let Some(e) = current.take() {
            out.push(e);
        }
    }
    out.extend(current);
}

/// Checks a trajectory `q` (T×d, rows at `times`) against `bounds[d]` for each DoF d; DoFs
/// beyond `bounds` are not checked.
pub fn check(bounds: &[DofBounds], times: &[f64], q: &DMatrix<f64>) -> LimitReport {
    let mut report = LimitReport::default();
    let steps = q.nrows().min(times.len());
    for (dof, b) in bounds.iter().enumerate().take(q.ncols()) {
        // column-major storage: the DoF's values are contiguous
        let column = &q.as_slice()[dof * q.nrows()..dof * q.nrows() + steps];
        if let Some((lo, hi)) = b.range {
            let excess = column.iter().map(|&v| {
                if lo - v > v - hi {
                    (lo - v, lo)
                } else {
                    (v - hi, hi)
                }
            });
            runs(
                dof,
                times[..steps].iter().copied(),
                excess,
                &mut report.position,
            );
        }
        if let Some(vmax) = b.velocity
            && steps >= 2
        {
            let mid = (0..steps - 1).map(|k| 0.5 * (times[k] + times[k + 1]));
            let excess = (0..steps - 1).map(|k| {
                let dt = times[k + 1] - times[k];
                (((column[k + 1] - column[k]) / dt).abs() - vmax, vmax)
            });
            runs(dof, mid, excess, &mut report.velocity);
        }
    }
    report
}

/// What [`draw_within`] found.
#[derive(Debug, Clone)]
pub struct Draws {
    /// The draws within every limit, in the order drawn: latent x and trajectory.
    pub accepted: Vec<(DVector<f64>, DMatrix<f64>)>,
    /// How many were drawn: up to the last one accepted, or the cap.
    pub attempts: usize,
    /// The draw that came closest (smallest [`LimitReport::severity`]), when one left a limit.
    pub closest: Option<LimitReport>,
}

impl Draws {
    /// Accepted over attempted (0 when nothing was drawn).
    pub fn acceptance_rate(&self) -> f64 {
        if self.attempts == 0 {
            0.0
        } else {
            self.accepted.len() as f64 / self.attempts as f64
        }
    }
}

/// Draws from `dist` (the same sequence as [`Gaussian::sample`] with `rng`) until `count` draws
/// whose `trajectory` (rows at `times`) stays within `bounds`, or `max_attempts` draws.
pub fn draw_within(
    dist: &Gaussian,
    rng: &mut Rng,
    count: usize,
    max_attempts: usize,
    bounds: &[DofBounds],
    times: &[f64],
    mut trajectory: impl FnMut(&DVector<f64>) -> Result<DMatrix<f64>, MathError>,
) -> Result<Draws, MathError> {
    let factor = dist.sampling_factor();
    let mut out = Draws {
        accepted: Vec::with_capacity(count),
        attempts: 0,
        closest: None,
    };
    let mut closest = f64::INFINITY;
    while out.accepted.len() < count && out.attempts < max_attempts {
        let x = dist.draw(&factor, rng);
        out.attempts += 1;
        let q = trajectory(&x)?;
        let report = check(bounds, times, &q);
        if report.within() {
            out.accepted.push((x, q));
        } else {
            let severity = report.severity(bounds);
            if severity < closest || out.closest.is_none() {
                closest = severity;
                out.closest = Some(report);
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bound_crossed_at_known_times() {
        let bounds = [DofBounds {
            range: Some((-1.0, 1.0)),
            velocity: None,
        }];
        // 0, 0.5, 1.2, 1.5, 0.9, −1.3, 0 at t = 0, 10, …, 60
        let times: Vec<f64> = (0..7).map(|k| 10.0 * k as f64).collect();
        let values = [0.0, 0.5, 1.2, 1.5, 0.9, -1.3, 0.0];
        let q = DMatrix::from_fn(7, 1, |k, _| values[k]);
        let report = check(&bounds, &times, &q);
        assert_eq!(report.position.len(), 2);
        let (a, b) = (report.position[0], report.position[1]);
        assert_eq!((a.dof, a.t, a.limit), (0, 30.0, 1.0));
        assert!((a.excess - 0.5).abs() < 1e-12);
        assert_eq!((b.t, b.limit), (50.0, -1.0));
        assert!((b.excess - 0.3).abs() < 1e-12);
        assert!(report.velocity.is_empty());
        assert!(!report.within());
        assert!(check(&[DofBounds::default()], &times, &q).within());
    }

    #[test]
    fn velocity_ratio_by_hand() {
        // 0 → 3 in 1 s against 2 rad/s: 1 over, 1.5× the limit, at t = 0.5
        let bounds = [DofBounds {
            range: None,
            velocity: Some(2.0),
        }];
        let q = DMatrix::from_column_slice(2, 1, &[0.0, 3.0]);
        let r = check(&bounds, &[0.0, 1.0], &q);
        let e = r.fastest().unwrap();
        assert_eq!((e.t, e.excess, e.limit), (0.5, 1.0, 2.0));
        assert_eq!(e.ratio(), 1.5);
    }

    #[test]
    fn draws_within_keep_the_feasible_ones_of_the_same_sequence() {
        // x ~ N(0, 1), the trajectory is x itself at two steps: within [−1, 1] about 68 % of the time
        let dist = Gaussian::new(DVector::from_vec(vec![0.0]), DMatrix::identity(1, 1)).unwrap();
        let bounds = [DofBounds {
            range: Some((-1.0, 1.0)),
            velocity: None,
        }];
        let all = dist.sample(&mut Rng::new(5), 400);
        let draws = draw_within(
            &dist,
            &mut Rng::new(5),
            50,
            400,
            &bounds,
            &[0.0, 1.0],
            |x| Ok(DMatrix::from_element(2, 1, x[0])),
        )
        .unwrap();
        let feasible: Vec<f64> = all
            .iter()
            .map(|x| x[0])
            .filter(|v| v.abs() <= 1.0)
            .collect();
        assert_eq!(draws.accepted.len(), 50);
        let got: Vec<f64> = draws.accepted.iter().map(|(x, _)| x[0]).collect();
        assert_eq!(got, feasible[..50]);
        // attempts: up to the 50th feasible one of the sequence
        let last = all.iter().position(|x| x[0] == feasible[49]).unwrap();
        assert_eq!(draws.attempts, last + 1);
        assert!((draws.acceptance_rate() - 50.0 / (last + 1) as f64).abs() < 1e-15);
        // the closest infeasible one: the smallest |x| above 1 among those drawn
        let closest = all[..=last]
            .iter()
            .map(|x| x[0].abs())
            .filter(|v| *v > 1.0)
            .fold(f64::INFINITY, f64::min);
        let report = draws.closest.unwrap();
        assert!((report.worst().0 - (closest - 1.0)).abs() < 1e-12);
        // a cap with nothing feasible
        let none = draw_within(&dist, &mut Rng::new(5), 3, 20, &bounds, &[0.0, 1.0], |x| {
            Ok(DMatrix::from_element(2, 1, x[0] + 10.0))
        })
        .unwrap();
        assert_eq!((none.accepted.len(), none.attempts), (0, 20));
        assert!(none.closest.is_some());
    }

    #[test]
    fn severity_is_relative() {
        let bounds = [
            DofBounds {
                range: Some((0.0, 2.0)),
                velocity: None,
            },
            DofBounds {
                range: None,
                velocity: Some(4.0),
            },
        ];
        // 0.5 past a range of width 2 (0.25), 5 rad/s against 4 (0.25 too): ties at 0.25
        let q = DMatrix::from_row_slice(2, 2, &[2.5, 0.0, 2.5, 5.0]);
        let r = check(&bounds, &[0.0, 1.0], &q);
        assert!((r.severity(&bounds) - 0.25).abs() < 1e-12);
        assert_eq!(LimitReport::default().severity(&bounds), 0.0);
    }
}
