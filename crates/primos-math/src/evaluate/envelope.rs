//! How sampled movements compare with the demonstrations (the paper's Table I compares 40
//! samples of a ProMP with 40 of Pro-PriMos): the demonstrations' envelope on a common phase
//! grid (each demonstration on its own phase z = (t − t₁)/(t_T − t₁), linearly interpolated), the
//! range each DoF covers, and the share of samples that leave the envelope.

use nalgebra::DMatrix;

use crate::data::dataset::Dataset;
use crate::fit::basis::{phases, value_at_phase};

/// Per step and DoF, the lowest and highest value of any demonstration at that phase.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope {
    pub min: DMatrix<f64>,
    pub max: DMatrix<f64>,
}

impl Envelope {
    /// The envelope of every demonstration of `dataset` at the phases `grid`.
    pub fn of(dataset: &Dataset, grid: &[f64]) -> Self {
        let d = dataset.dof_count();
        let mut min = DMatrix::from_element(grid.len(), d, f64::INFINITY);
        let mut max = DMatrix::from_element(grid.len(), d, f64::NEG_INFINITY);
        for demo in dataset.demos() {
            let z = phases(demo.t());
            for j in 0..d {
                let column = demo.q().column(j);
                let column = column.as_slice();
                for (k, &zk) in grid.iter().enumerate() {
                    let v = value_at_phase(&z, column, zk);
                    min[(k, j)] = min[(k, j)].min(v);
                    max[(k, j)] = max[(k, j)].max(v);
                }
            }
        }
        Self { min, max }
    }
}

/// How a set of sampled trajectories (each steps × DoFs, on the envelope's grid) spreads.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleSpread {
    /// Per DoF: the highest value minus the lowest, over every sample and step.
    pub range: Vec<f64>,
    /// Per DoF: the share of samples below the envelope's minimum or above its maximum at some
    /// step (by more than round-off: 1e-9 of the DoF's largest magnitude).
    pub outside: Vec<f64>,
    /// The share of samples that leave the envelope in some DoF.
    pub outside_any: f64,
}

/// The spread of `samples` against `envelope` (same grid and DoFs).
pub fn spread(samples: &[DMatrix<f64>], envelope: &Envelope) -> SampleSpread {
    let d = envelope.min.ncols();
    let mut lo = vec![f64::INFINITY; d];
    let mut hi = vec![f64::NEG_INFINITY; d];
    let mut outside = vec![0usize; d];
    let mut outside_any = 0usize;
    // round-off is not leaving: a DoF every demonstration holds still has min = max
    let tolerance: Vec<f64> = (0..d)
        .map(|j| {
            let scale = envelope
                .min
                .column(j)
                .iter()
                .chain(envelope.max.column(j).iter())
                .fold(0.0f64, |m, v| m.max(v.abs()));
            1e-9 * scale.max(f64::MIN_POSITIVE)
        })
        .collect();
    let steps = envelope.min.nrows();
    for q in samples {
        let mut any = false;
        for j in 0..d.min(q.ncols()) {
            let mut out = false;
            for k in 0..q.nrows().min(steps) {
                let v = q[(k, j)];
                lo[j] = lo[j].min(v);
                hi[j] = hi[j].max(v);
                out |= v < envelope.min[(k, j)] - tolerance[j]
                    || v > envelope.max[(k, j)] + tolerance[j];
            }
            outside[j] += usize::from(out);
            any |= out;
        }
        outside_any += usize::from(any);
    }
    let share = |c: usize| {
        if samples.is_empty() {
            0.0
        } else {
            c as f64 / samples.len() as f64
        }
    };
    SampleSpread {
        range: lo.iter().zip(&hi).map(|(l, h)| (h - l).max(0.0)).collect(),
        outside: outside.into_iter().map(share).collect(),
        outside_any: share(outside_any),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::dataset::Demonstration;

    fn dataset() -> Dataset {
        // two demonstrations of one DoF on different time stamps
        let a = Demonstration::new(
            "a",
            vec![0.0, 1.0, 2.0],
            DMatrix::from_column_slice(3, 1, &[0.0, 2.0, 0.0]),
        )
        .unwrap();
        let b = Demonstration::new(
            "b",
            vec![10.0, 14.0],
            DMatrix::from_column_slice(2, 1, &[1.0, -1.0]),
        )
        .unwrap();
        Dataset::new(vec!["x".into()], vec![a, b]).unwrap()
    }

    #[test]
    fn the_envelope_by_hand() {
        // at z = 0: a 0, b 1; z = 0.25: a 1, b 0.5; z = 0.5: a 2, b 0; z = 1: a 0, b −1
        let e = Envelope::of(&dataset(), &[0.0, 0.25, 0.5, 1.0]);
        assert_eq!(e.min.as_slice(), &[0.0, 0.5, 0.0, -1.0]);
        assert_eq!(e.max.as_slice(), &[1.0, 1.0, 2.0, 0.0]);
    }

    #[test]
    fn range_and_the_share_outside() {
        let e = Envelope::of(&dataset(), &[0.0, 0.5, 1.0]);
        // inside; above at z = 0.5 (2.5 > 2); below at z = 1 (−1.5 < −1); on the bounds
        let samples = [
            DMatrix::from_column_slice(3, 1, &[0.5, 1.0, -0.5]),
            DMatrix::from_column_slice(3, 1, &[0.5, 2.5, -0.5]),
            DMatrix::from_column_slice(3, 1, &[0.5, 1.0, -1.5]),
            DMatrix::from_column_slice(3, 1, &[1.0, 0.0, 0.0]),
        ];
        let s = spread(&samples, &e);
        assert_eq!(s.range, vec![4.0]);
        assert_eq!(s.outside, vec![0.5]);
        assert_eq!(s.outside_any, 0.5);
        assert_eq!(spread(&[], &e).outside_any, 0.0);
        // a DoF held still: round-off around it is not leaving, a real step is
        let still = Envelope {
            min: DMatrix::from_element(2, 1, 3.0),
            max: DMatrix::from_element(2, 1, 3.0),
        };
        let noise = [DMatrix::from_column_slice(
            2,
            1,
            &[3.0 + 1e-14, 3.0 - 1e-14],
        )];
        assert_eq!(spread(&noise, &still).outside, vec![0.0]);
        let step = [DMatrix::from_column_slice(2, 1, &[3.0, 3.001])];
        assert_eq!(spread(&step, &still).outside, vec![1.0]);
    }
}
