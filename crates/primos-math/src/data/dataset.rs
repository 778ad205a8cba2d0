//! Demonstrations and datasets as plain data (SPEC §1): a strictly increasing time column and a
//! T×d matrix of values for named DoFs. Parsers build these; the math only reads them.

use nalgebra::DMatrix;

use crate::data::time::first_not_increasing;
use crate::error::{MathError, Result};
use crate::numeric::parallel;

/// One recorded movement: time stamps t₁ < … < t_T and values q (T×d, a column per DoF).
#[derive(Debug, Clone, PartialEq)]
pub struct Demonstration {
    name: String,
    t: Vec<f64>,
    q: DMatrix<f64>,
    /// What the demonstration shows in words (a LeRobot episode's task), when the data say.
    task: Option<String>,
}

/// The largest magnitude a demonstration's value may have: 1e100. The fit and the errors sum
/// squares of values over every frame; past about 1e150 they overflow to infinity and every
/// NRMSE and eigenvalue would be `null`, so larger values are refused in words instead.
pub const MAX_MAGNITUDE: f64 = 1e100;

impl Demonstration {
    /// Checks the invariants of SPEC §1: ≥ 2 frames, one time stamp per row, strictly
    /// increasing finite time, finite values.
    pub fn new(name: impl Into<String>, t: Vec<f64>, q: DMatrix<f64>) -> Result<Self> {
        let name = name.into();
        if t.len() != q.nrows() {
            return Err(MathError::LengthMismatch {
                name,
                times: t.len(),
                rows: q.nrows(),
            });
        }
        if t.len() < 2 {
            return Err(MathError::TooFewFrames {
                name,
                frames: t.len(),
            });
        }
        let not_finite = t.iter().position(|v| !v.is_finite());
        if let Some(frame) = [not_finite, first_not_increasing(&t)]
            .into_iter()
            .flatten()
            .min()
        {
            return Err(MathError::TimeNotIncreasing { name, frame });
        }
        if !all_finite(q.as_slice())
            && let Some(idx) = q.iter().position(|v| !v.is_finite())
        {
            let (frame, dof) = (idx % q.nrows(), idx / q.nrows());
            return Err(MathError::NotFinite {
                name,
                frame,
                dof: format!("#{dof}"),
            });
        }
        // phases divide by the span: it must be a number of seconds too
        let span = t[t.len() - 1] - t[0];
        if !span.is_finite() {
            return Err(MathError::TimeSpanOverflow {
                name,
                first: t[0],
                last: t[t.len() - 1],
            });
        }
        Ok(Self {
            name,
            t,
            q,
            task: None,
        })
    }

    /// The same demonstration with a task in words (a LeRobot episode's task string).
    pub fn with_task(mut self, task: Option<String>) -> Self {
        self.task = task;
        self
    }

    /// The same demonstration under another name.
    pub fn with_name(mut self, name: String) -> Self {
        self.name = name;
        self
    }

    /// The task in words, when the data gave one.
    pub fn task(&self) -> Option<&str> {
        self.task.as_deref()
    }

    /// The demonstration's name (file name or JSON name).
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Time stamps in seconds.
    pub fn t(&self) -> &[f64] {
        &self.t
    }
    /// Values, T×d.
    pub fn q(&self) -> &DMatrix<f64> {
        &self.q
    }
    /// Number of frames T.
    pub fn frames(&self) -> usize {
        self.t.len()
    }
    /// t_T − t₁.
    pub fn duration(&self) -> f64 {
        self.t[self.t.len() - 1] - self.t[0]
    }

    /// The same demonstration restricted to (and reordered by) the given DoF columns.
    pub fn select(&self, columns: &[usize]) -> Self {
        let q = DMatrix::from_fn(self.q.nrows(), columns.len(), |r, c| {
            self.q[(r, columns[c])]
        });
        Self {
            name: self.name.clone(),
            t: self.t.clone(),
            q,
            task: self.task.clone(),
        }
    }
}

/// Demonstrations that share the same DoF names, in the same column order.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    dofs: Vec<String>,
    demos: Vec<Demonstration>,
    /// [`Self::value_std`], computed once (every NRMSE divides by it).
    value_std: f64,
    /// [`Self::dof_spreads`], computed once (every per-DoF NRMSE divides by them).
    dof_spreads: (Vec<f64>, Vec<Option<f64>>),
}

impl Dataset {
    /// Checks that there is at least one demonstration and one DoF and that every
    /// demonstration has one column per DoF.
    pub fn new(dofs: Vec<String>, demos: Vec<Demonstration>) -> Result<Self> {
        if dofs.is_empty() {
            return Err(MathError::NoDofs);
        }
        if demos.is_empty() {
            return Err(MathError::NoDemonstrations);
        }
        for d in &demos {
            if d.q.ncols() != dofs.len() {
                return Err(MathError::DofCountMismatch {
                    name: d.name.clone(),
                    expected: dofs.len(),
                    got: d.q.ncols(),
                });
            }
        }
        // squares of larger values overflow (NRMSE, PCA): refused in words, naming the DoF
        let Spreads {
            value_std,
            largest,
            dof_spreads,
        } = spreads(&demos, dofs.len());
        if largest > MAX_MAGNITUDE {
            for d in &demos {
                let Some(idx) = d.q.iter().position(|v| v.abs() > MAX_MAGNITUDE) else {
                    continue;
                };
                let (frame, dof) = (idx % d.q.nrows(), idx / d.q.nrows());
                return Err(MathError::TooLarge {
                    name: d.name.clone(),
                    frame,
                    dof: dofs[dof].clone(),
                    value: d.q[(frame, dof)],
                });
            }
        }
        Ok(Self {
            dofs,
            demos,
            value_std,
            dof_spreads,
        })
    }

    /// DoF names.
    pub fn dofs(&self) -> &[String] {
        &self.dofs
    }
    /// The demonstrations.
    pub fn demos(&self) -> &[Demonstration] {
        &self.demos
    }
    /// Number of demonstrations m.
    pub fn len(&self) -> usize {
        self.demos.len()
    }
    /// Never true for a constructed dataset.
    pub fn is_empty(&self) -> bool {
        self.demos.is_empty()
    }
    /// Number of DoFs d.
    pub fn dof_count(&self) -> usize {
        self.dofs.len()
    }
    /// Total number of frames over all demonstrations.
    pub fn total_frames(&self) -> usize {
        self.demos.iter().map(|d| d.frames()).sum()
    }
    /// Mean duration t_T − t₁ over the demonstrations.
    pub fn mean_duration(&self) -> f64 {
        self.demos.iter().map(|d| d.duration()).sum::<f64>() / self.demos.len() as f64
    }

    /// The largest |value| of each DoF over every demonstration.
    pub fn largest_values(&self) -> Vec<f64> {
        let mut out = vec![0.0f64; self.dof_count()];
        for demo in &self.demos {
            for (d, m) in out.iter_mut().enumerate() {
                *m = demo.q().column(d).iter().fold(*m, |m, v| m.max(v.abs()));
            }
        }
        out
    }

    /// Population standard deviation of every value entry of every demonstration (the NRMSE
    /// denominator of SPEC §7), computed in two passes for accuracy.
    pub fn value_std(&self) -> f64 {
        self.value_std
    }

    /// The dataset without the demonstrations named in `names`, each of which must name one
    /// (an unknown name is an error that lists the names there are).
    pub fn excluding(self, names: &[String]) -> Result<Self> {
        if let Some(name) = names
            .iter()
            .find(|n| !self.demos.iter().any(|d| &d.name == *n))
        {
            const LISTED: usize = 40;
            let mut available: Vec<&str> = self
                .demos
                .iter()
                .take(LISTED)
                .map(|d| d.name.as_str())
                .collect();
            let more = format!("… ({} in all)", self.demos.len());
            if self.demos.len() > LISTED {
                available.push(&more);
            }
            return Err(MathError::UnknownDemonstration {
                name: name.clone(),
                available: available.join(", "),
            });
        }
        let demos = self
            .demos
            .into_iter()
            .filter(|d| !names.contains(&d.name))
            .collect();
        Self::new(self.dofs, demos)
    }

    /// Per DoF the mean and the population standard deviation of every value of it in the set;
    /// the deviation is `None` for a DoF that does not vary (its spread round-off: below 1e-9
    /// of the largest DoF's, or 1e-12 of its own mean's magnitude). Computed once, with the set.
    pub fn dof_spreads(&self) -> (&[f64], &[Option<f64>]) {
        (&self.dof_spreads.0, &self.dof_spreads.1)
    }

    /// Every DoF standardised over the whole set: q′ = (q − m_j) / s_j with m_j, s_j the mean
    /// and population standard deviation of every value of DoF j ([`Self::dof_spreads`]; a DoF
    /// that does not vary is only centred). Fits and NRMSE on the result weigh every DoF alike,
    /// whatever its unit — the per-channel standardisation a user may choose before a comparison.
    pub fn standardized(&self) -> Result<Self> {
        let d = self.dof_count();
        let (mean, spread) = self.dof_spreads();
        let scale: Vec<f64> = spread.iter().map(|s| s.unwrap_or(1.0)).collect();
        let demos = self
            .demos
            .iter()
            .map(|demo| Demonstration {
                name: demo.name.clone(),
                t: demo.t.clone(),
                q: DMatrix::from_fn(demo.q.nrows(), d, |r, j| {
                    (demo.q[(r, j)] - mean[j]) / scale[j]
                }),
                task: demo.task.clone(),
            })
            .collect();
        Self::new(self.dofs.clone(), demos)
    }

    /// Every demonstration resampled to `frames` time stamps evenly spread over its own span
    /// (its values linear in between): every take then weighs alike in a pooled error, however
    /// long it was recorded.
    pub fn resampled(&self, frames: usize) -> Result<Self> {
        if frames < 2 {
            return Err(MathError::TooFewPhases {
                what: "a resampling",
                count: frames,
            });
        }
        crate::generate::trajectory::check_size(&[
            (self.demos.len(), "take", "takes"),
            (frames, "frame", "frames"),
            (self.dofs.len(), "DoF", "DoFs"),
        ])?;
        let grid = crate::fit::basis::uniform_phases(frames);
        let demos = self
            .demos
            .iter()
            .map(|demo| {
                let z = crate::fit::basis::phases(&demo.t);
                let (t0, t1) = (demo.t[0], demo.t[demo.t.len() - 1]);
                let t = grid.iter().map(|g| t0 + g * (t1 - t0)).collect();
                let q = DMatrix::from_fn(frames, demo.q.ncols(), |k, j| {
                    let column = demo.q.column(j);
                    crate::fit::basis::value_at_phase(&z, column.as_slice(), grid[k])
                });
                Ok(Demonstration::new(demo.name.clone(), t, q)?.with_task(demo.task.clone()))
            })
            .collect::<Result<Vec<_>>>()?;
        Self::new(self.dofs.clone(), demos)
    }

    /// First value of the dataset (used to report a constant dataset).
    pub(crate) fn first_value(&self) -> f64 {
        self.demos[0].q[(0, 0)]
    }
}

/// `true` when every value is finite: eight at a time without a branch each (the values of every
/// file read pass here; the position of a bad one is looked for only when there is one).
fn all_finite(values: &[f64]) -> bool {
    values
        .chunks(8)
        .all(|c| c.iter().fold(true, |ok, v| ok & v.is_finite()))
}

/// What [`Dataset::new`] measures of the values: the population std of every value
/// ([`Dataset::value_std`]) and the largest magnitude among them, and each DoF's mean and
/// spread ([`Dataset::dof_spreads`]).
struct Spreads {
    value_std: f64,
    largest: f64,
    dof_spreads: (Vec<f64>, Vec<Option<f64>>),
}

/// [`Spreads`] in two passes over the values (a mean, then the squares about it, for accuracy),
/// each pass one job per demonstration (in parallel where threads exist) that takes both the
/// whole demonstration's sum and its column sums (`primos_kernels`' order); the demonstrations'
/// sums are then added in order, so the result does not depend on the thread count.
fn spreads(demos: &[Demonstration], d: usize) -> Spreads {
    // each DoF's sum over the demonstrations (in order) of each one's column sum
    let over_demos = |columns: &[Vec<f64>]| -> Vec<f64> {
        (0..d)
            .map(|j| columns.iter().map(|c| c[j]).sum::<f64>())
            .collect()
    };
    let count: usize = demos.iter().map(|d| d.q.len()).sum();
    let frames = demos.iter().map(|demo| demo.frames()).sum::<usize>() as f64;
    let firsts = parallel::map(demos, |demo| {
        let values = demo.q.as_slice();
        let columns: Vec<f64> = demo
            .q
            .column_iter()
            .map(|c| primos_kernels::sum(c.as_slice()))
            .collect();
        (
            primos_kernels::sum(values),
            primos_kernels::max_abs(values),
            columns,
        )
    });
    let largest = firsts.iter().fold(0.0f64, |m, s| m.max(s.1));
    let mean = firsts.iter().map(|s| s.0).sum::<f64>() / count as f64;
    let columns: Vec<Vec<f64>> = firsts.into_iter().map(|s| s.2).collect();
    let dof_mean: Vec<f64> = over_demos(&columns)
        .into_iter()
        .map(|s| s / frames)
        .collect();
    let seconds = parallel::map(demos, |demo| {
        let squares = primos_kernels::sum_of(demo.q.as_slice(), |v| (v - mean) * (v - mean));
        let columns: Vec<f64> = demo
            .q
            .column_iter()
            .zip(&dof_mean)
            .map(|(c, &m)| primos_kernels::sum_of(c.as_slice(), |x| (x - m) * (x - m)))
            .collect();
        (squares, columns)
    });
    let total = seconds.iter().map(|s| s.0).sum::<f64>();
    let columns: Vec<Vec<f64>> = seconds.into_iter().map(|s| s.1).collect();
    let spread: Vec<f64> = over_demos(&columns)
        .into_iter()
        .map(|squares| (squares / frames).sqrt())
        .collect();
    let widest = spread.iter().copied().fold(0.0, f64::max);
    let spread = spread
        .into_iter()
        .zip(&dof_mean)
        .map(|(s, m)| (s > 1e-9 * widest && s > 1e-12 * m.abs()).then_some(s))
        .collect();
    Spreads {
        value_std: (total / count as f64).sqrt(),
        largest,
        dof_spreads: (dof_mean, spread),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spreads by their definition: one fold down each column of every demonstration.
    fn dof_spreads_column_by_column(demos: &[Demonstration], d: usize) -> (Vec<f64>, Vec<f64>) {
        let count = demos.iter().map(|demo| demo.frames()).sum::<usize>() as f64;
        let mean: Vec<f64> = (0..d)
            .map(|j| demos.iter().map(|demo| demo.q.column(j).sum()).sum::<f64>() / count)
            .collect();
        let spread = (0..d)
            .map(|j| {
                let squares: f64 = demos
                    .iter()
                    .map(|demo| {
                        let c = demo.q.column(j);
                        c.iter().map(|x| (x - mean[j]).powi(2)).sum::<f64>()
                    })
                    .sum();
                (squares / count).sqrt()
            })
            .collect();
        (mean, spread)
    }

    #[test]
    fn the_spreads_agree_with_one_fold_down_each_column() {
        let mut rng = crate::numeric::rng::Rng::new(11);
        for (frames, d) in [
            (1, 1),
            (3, 7),
            (5, 8),
            (40, 9),
            (17, 16),
            (600, 62),
            (2, 23),
        ] {
            let count = if d % 2 == 0 { 11 } else { 3 };
            let demos: Vec<Demonstration> = (0..count)
                .map(|m| {
                    let q = DMatrix::from_fn(frames + m, d, |i, j| match (i + j) % 5 {
                        0 => -0.0,
                        1 => 1e3 * rng.normal(),
                        _ => rng.normal() * 10f64.powi((j % 7) as i32 - 3),
                    });
                    let t = (0..frames + m).map(|k| k as f64).collect();
                    Demonstration {
                        name: format!("{m}"),
                        t,
                        q,
                        task: None,
                    }
                })
                .collect();
            let all = spreads(&demos, d);
            let (mean, spread) = &all.dof_spreads;
            let (mean0, spread0) = dof_spreads_column_by_column(&demos, d);
            for j in 0..d {
                let scale: f64 = demos
                    .iter()
                    .flat_map(|demo| demo.q.column(j).iter().map(|x| x.abs()).collect::<Vec<_>>())
                    .fold(0.0, f64::max);
                assert!(
                    (mean[j] - mean0[j]).abs() <= 1e-14 * scale,
                    "{count} × {frames} × {d}, {j}"
                );
                if let Some(s) = spread[j] {
                    assert!(
                        (s - spread0[j]).abs() <= 1e-12 * spread0[j],
                        "{count} × {frames} × {d}, {j}"
                    );
                }
            }
            let largest = demos
                .iter()
                .flat_map(|demo| demo.q.iter().map(|x| x.abs()).collect::<Vec<_>>())
                .fold(0.0, f64::max);
            assert_eq!(all.largest, largest);
            // one thread or several: the same bits
            let one = rayon::ThreadPoolBuilder::new()
                .num_threads(1)
                .build()
                .unwrap();
            let alone = one.install(|| spreads(&demos, d));
            assert_eq!(alone.value_std.to_bits(), all.value_std.to_bits());
            assert_eq!(alone.dof_spreads, all.dof_spreads);
        }
    }

    #[test]
    fn resampling_by_hand() {
        // t = 0, 1, 4 with values 0, 2, 8: five frames over 0…4 are t = 0, 1, 2, 3, 4 with values
        // 0, 2, 4, 6, 8 (linear between the recorded frames)
        let d = Demonstration::new(
            "a",
            vec![0.0, 1.0, 4.0],
            DMatrix::from_column_slice(3, 1, &[0.0, 2.0, 8.0]),
        )
        .unwrap();
        let ds = Dataset::new(vec!["x".into()], vec![d]).unwrap();
        let r = ds.resampled(5).unwrap();
        assert_eq!(r.demos()[0].t(), &[0.0, 1.0, 2.0, 3.0, 4.0]);
        assert_eq!(r.demos()[0].q().as_slice(), &[0.0, 2.0, 4.0, 6.0, 8.0]);
        assert_eq!(r.demos()[0].name(), "a");
        assert!(matches!(
            ds.resampled(1),
            Err(MathError::TooFewPhases { count: 1, .. })
        ));
    }

    #[test]
    fn standardising_by_hand() {
        // DoF a: 1, 3 | 5 → mean 3, var (4 + 0 + 4)/3 = 8/3; DoF b constant 7 → only centred
        let d1 = Demonstration::new(
            "1",
            vec![0.0, 1.0],
            DMatrix::from_row_slice(2, 2, &[1.0, 7.0, 3.0, 7.0]),
        )
        .unwrap();
        let d2 = Demonstration::new(
            "2",
            vec![0.0, 2.0, 3.0],
            DMatrix::from_row_slice(3, 2, &[5.0, 7.0, 3.0, 7.0, 3.0, 7.0]),
        )
        .unwrap();
        let ds = Dataset::new(vec!["a".into(), "b".into()], vec![d1, d2]).unwrap();
        let st = ds.standardized().unwrap();
        // a: 1, 3, 5, 3, 3 → mean 3, var (4 + 0 + 4 + 0 + 0)/5 = 1.6
        let s = 1.6f64.sqrt();
        let a: Vec<f64> = st
            .demos()
            .iter()
            .flat_map(|d| d.q().column(0).iter().copied().collect::<Vec<_>>())
            .collect();
        let expected = [-2.0 / s, 0.0, 2.0 / s, 0.0, 0.0];
        for (x, e) in a.iter().zip(expected) {
            assert!((x - e).abs() < 1e-15, "{a:?}");
        }
        assert!(
            st.demos()
                .iter()
                .all(|d| d.q().column(1).iter().all(|&v| v == 0.0))
        );
        assert_eq!(st.demos()[1].t(), &[0.0, 2.0, 3.0]);
        assert_eq!(st.dofs(), ds.dofs());
        // round-off in a constant DoF is not blown up to unit spread
        let d3 = Demonstration::new(
            "3",
            vec![0.0, 1.0],
            DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 5.0, 0.1 + 1e-16]),
        )
        .unwrap();
        let st = Dataset::new(vec!["a".into(), "b".into()], vec![d3])
            .unwrap()
            .standardized()
            .unwrap();
        assert!(st.demos()[0].q().column(1).iter().all(|v| v.abs() < 1e-15));
    }

    #[test]
    fn rejects_bad_demonstrations() {
        let q = DMatrix::from_row_slice(2, 1, &[1.0, 2.0]);
        assert!(matches!(
            Demonstration::new("a", vec![0.0], q.clone()),
            Err(MathError::LengthMismatch { .. })
        ));
        assert!(matches!(
            Demonstration::new("a", vec![1.0, 1.0], q.clone()),
            Err(MathError::TimeNotIncreasing { frame: 1, .. })
        ));
        let one = DMatrix::from_row_slice(1, 1, &[1.0]);
        assert!(matches!(
            Demonstration::new("a", vec![0.0], one),
            Err(MathError::TooFewFrames { .. })
        ));
        let nan = DMatrix::from_row_slice(2, 1, &[1.0, f64::NAN]);
        assert!(matches!(
            Demonstration::new("a", vec![0.0, 1.0], nan),
            Err(MathError::NotFinite { frame: 1, .. })
        ));
        // a value that is not finite anywhere (in a block of eight or the rest) is found there
        for len in [1, 7, 8, 9, 16, 23] {
            for at in 0..len {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    let mut values = vec![1.5; 2 * len];
                    values[len + at] = bad;
                    assert!(!all_finite(&values));
                    if len >= 2 {
                        let q = DMatrix::from_vec(len, 2, values);
                        let t = (0..len).map(|k| k as f64).collect::<Vec<_>>();
                        let e = Demonstration::new("a", t, q);
                        assert!(
                            matches!(e, Err(MathError::NotFinite { frame, .. }) if frame == at),
                            "{len} {at}"
                        );
                    }
                }
            }
            assert!(all_finite(&vec![f64::MAX; len]));
        }
    }

    #[test]
    fn excluding_by_name() {
        let demo = |name: &str| {
            Demonstration::new(
                name,
                vec![0.0, 1.0],
                DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            )
            .unwrap()
        };
        let ds = Dataset::new(vec!["x".into()], vec![demo("a"), demo("b"), demo("c")]).unwrap();
        let kept = ds.clone().excluding(&["b".into()]).unwrap();
        let names: Vec<&str> = kept.demos().iter().map(|d| d.name()).collect();
        assert_eq!(names, ["a", "c"]);
        let e = ds
            .clone()
            .excluding(&["a".into(), "zz".into()])
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "no demonstration is named 'zz'; the demonstrations are: a, b, c"
        );
        let all = ["a", "b", "c"].map(String::from);
        assert!(matches!(
            ds.excluding(&all),
            Err(MathError::NoDemonstrations)
        ));
    }

    #[test]
    fn std_by_hand() {
        let a = Demonstration::new(
            "a",
            vec![0.0, 1.0],
            DMatrix::from_row_slice(2, 1, &[1.0, 3.0]),
        )
        .unwrap();
        let b = Demonstration::new(
            "b",
            vec![0.0, 1.0],
            DMatrix::from_row_slice(2, 1, &[5.0, 7.0]),
        )
        .unwrap();
        let ds = Dataset::new(vec!["x".into()], vec![a, b]).unwrap();
        // values 1,3,5,7: mean 4, population variance (9+1+1+9)/4 = 5
        assert!((ds.value_std() - 5f64.sqrt()).abs() < 1e-15);
        assert_eq!(ds.total_frames(), 4);
    }

    #[test]
    fn the_value_std_agrees_with_one_plain_sum_per_demonstration() {
        // the value std by its definition: a plain fold over every value
        fn plain(demos: &[Demonstration]) -> (f64, f64) {
            let count: usize = demos.iter().map(|d| d.q.len()).sum();
            let largest = demos
                .iter()
                .flat_map(|d| d.q.iter())
                .fold(0.0f64, |m, v| m.max(v.abs()));
            let mean = demos.iter().map(|d| d.q.iter().sum::<f64>()).sum::<f64>() / count as f64;
            let squares = demos
                .iter()
                .map(|d| d.q.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>())
                .sum::<f64>();
            ((squares / count as f64).sqrt(), largest)
        }
        let mut rng = crate::numeric::rng::Rng::new(23);
        for (count, frames, d) in [(1, 2, 1), (3, 5, 2), (4, 9, 3), (5, 40, 7), (18, 31, 62)] {
            let demos: Vec<Demonstration> = (0..count)
                .map(|m| {
                    let rows = frames + (m * 7) % 11;
                    let q = DMatrix::from_fn(rows, d, |i, j| match (i + j + m) % 4 {
                        0 => -0.0,
                        1 => 1e4 * rng.normal(),
                        _ => rng.normal() * 10f64.powi((j % 5) as i32 - 2),
                    });
                    let t = (0..rows).map(|k| k as f64).collect();
                    Demonstration::new(format!("{m}"), t, q).unwrap()
                })
                .collect();
            let Spreads {
                value_std: std,
                largest,
                ..
            } = spreads(&demos, demos[0].q.ncols());
            let (std0, largest0) = plain(&demos);
            assert!(
                (std - std0).abs() <= 1e-13 * std0,
                "{count} × {frames} × {d}: {std} against {std0}"
            );
            assert_eq!(
                largest.to_bits(),
                largest0.to_bits(),
                "{count} × {frames} × {d}"
            );
        }
    }
}
