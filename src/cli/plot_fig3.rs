//! Fig. 3 of the paper: NRMSE on a reversed log axis, the parameters needed to reach it
//! upwards — on axes fitted to the data (parameters on a log axis) or on the paper's own
//! (NRMSE 1 to 0.01, 0 to 125 parameters on a linear axis, what lies beyond cut off).

use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::CliError;
use super::plot::{Curve, GREY, legend, nrmse_range, with_backend};

/// The axes of the figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axes {
    /// Every point shown: the NRMSE range of the data, parameters on a log axis.
    Data,
    /// The paper's Fig. 3(b): NRMSE from 1 to 0.01, 0 to 125 parameters (linear).
    Paper,
}

/// The paper's axes.
const PAPER_NRMSE: (f64, f64) = (0.01, 1.0);
const PAPER_PARAMS: f64 = 125.0;

/// Fig. 3: parameters needed against NRMSE, one step curve per method, the ProMP as a marker.
/// `references`: published points, drawn as crosses.
pub fn params_vs_nrmse(
    file: &Path,
    title: &str,
    curves: &[Curve],
    references: &[Curve],
    promp: (usize, f64),
    axes: Axes,
) -> Result<Vec<u8>, CliError> {
    let figure = Figure {
        title,
        curves,
        references,
        promp,
    };
    with_backend(file, |r| figure.draw(r, axes), |r| figure.draw(r, axes))
}

struct Figure<'a> {
    title: &'a str,
    curves: &'a [Curve],
    references: &'a [Curve],
    promp: (usize, f64),
}

/// The visible box in plot coordinates: x = −log10(NRMSE), y = parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
struct View {
    x: (f64, f64),
    y: (f64, f64),
}

impl View {
    fn contains(&self, (x, y): (f64, f64)) -> bool {
        (self.x.0..=self.x.1).contains(&x) && (self.y.0..=self.y.1).contains(&y)
    }
}

/// The step path of a front: below NRMSE e_i, p_{i+1} parameters are needed; from `start` on
/// the x axis (the worst NRMSE shown). Points without a finite positive NRMSE are left out.
fn steps(points: &[(usize, f64)], start: f64) -> Vec<(f64, f64)> {
    let mut path = Vec::new();
    let mut prev: Option<f64> = None;
    for &(p, e) in points.iter().filter(|(_, e)| e.is_finite() && *e > 0.0) {
        path.push((prev.map_or(start, |pe| -pe.log10()), p as f64));
        path.push((-e.log10(), p as f64));
        prev = Some(e);
    }
    path
}

/// The visible pieces of a path of horizontal and vertical segments (a step path), cut at the
/// view's edges: plotters would move points outside the view onto its edge instead.
fn clip(path: &[(f64, f64)], view: View) -> Vec<Vec<(f64, f64)>> {
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for w in path.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        debug_assert!(x0 == x1 || y0 == y1, "a step path has no slanted segment");
        let cx = |x: f64| x.clamp(view.x.0, view.x.1);
        let cy = |y: f64| y.clamp(view.y.0, view.y.1);
        // an axis-aligned segment is visible where its fixed coordinate is inside the view
        let visible = if y0 == y1 {
            (view.y.0..=view.y.1).contains(&y0) && x0.max(x1) >= view.x.0 && x0.min(x1) <= view.x.1
        } else {
            (view.x.0..=view.x.1).contains(&x0) && y0.max(y1) >= view.y.0 && y0.min(y1) <= view.y.1
        };
        if !visible {
            if current.len() > 1 {
                pieces.push(std::mem::take(&mut current));
            }
            current.clear();
            continue;
        }
        let (a, b) = ((cx(x0), cy(y0)), (cx(x1), cy(y1)));
        if a == b {
            continue; // nothing of it is left to draw
        }
        if current.last() != Some(&a) {
            if current.len() > 1 {
                pieces.push(std::mem::take(&mut current));
            }
            current = vec![a];
        }
        current.push(b);
    }
    if current.len() > 1 {
        pieces.push(current);
    }
    pieces
}

fn builder<'a, 'b, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    title: &str,
) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(root);
    b.caption(
        format!("Parameters needed for an NRMSE — {title}"),
        ("sans-serif", 20),
    )
    .margin(15)
    .x_label_area_size(45)
    .y_label_area_size(60);
    b
}

type Chart<'a, DB, Y> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>;

impl Figure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, Shift>,
        axes: Axes,
    ) -> Result<(), String> {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        let (lo, hi) = match axes {
            Axes::Paper => PAPER_NRMSE,
            Axes::Data => {
                let (lo, hi) = nrmse_range(self.curves, self.promp.1);
                if self.references.is_empty() {
                    (lo, hi)
                } else {
                    let (lo_ref, hi_ref) = nrmse_range(self.references, self.promp.1);
                    (lo.min(lo_ref), hi.max(hi_ref))
                }
            }
        };
        // x = −log10(NRMSE): better reconstructions to the right, as in the paper
        let x_range = (-hi.log10())..(-lo.log10());
        let x_format = |x: &f64| format!("{:.3}", 10f64.powf(-x));
        match axes {
            Axes::Data => {
                let max_params = self
                    .curves
                    .iter()
                    .chain(self.references)
                    .flat_map(|c| c.points.iter().map(|p| p.0))
                    .chain([self.promp.0])
                    .max()
                    .unwrap_or(1) as f64;
                let y = 0.8..max_params * 1.5;
                let mut chart = builder(&root, self.title)
                    .build_cartesian_2d(x_range.clone(), y.clone().log_scale())
                    .map_err(err)?;
                chart
                    .configure_mesh()
                    .x_desc("NRMSE (reversed, log scale)")
                    .y_desc("parameters per movement (log scale)")
                    .x_label_formatter(&x_format)
                    .y_label_formatter(&|y| format!("{y:.0}"))
                    .draw()
                    .map_err(err)?;
                self.series(&mut chart, view(&x_range, &y)).map_err(err)?;
            }
            Axes::Paper => {
                let y = 0.0..PAPER_PARAMS;
                let mut chart = builder(&root, self.title)
                    .build_cartesian_2d(x_range.clone(), y.clone())
                    .map_err(err)?;
                chart
                    .configure_mesh()
                    .x_desc("NRMSE (reversed, log scale; the paper's axes)")
                    .y_desc("parameters per movement")
                    .x_label_formatter(&x_format)
                    .y_label_formatter(&|y| format!("{y:.0}"))
                    .draw()
                    .map_err(err)?;
                self.series(&mut chart, view(&x_range, &y)).map_err(err)?;
            }
        }
        root.present().map_err(err)
    }

    /// Every curve, reference and the ProMP marker, cut at the view.
    fn series<'a, DB: DrawingBackend + 'a, Y: Ranged<ValueType = f64>>(
        &self,
        chart: &mut Chart<'a, DB, Y>,
        view: View,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        for c in self.curves {
            if c.points.is_empty() {
                continue;
            }
            let color = c.color;
            let pieces = clip(&steps(&c.points, view.x.0), view);
            // one legend entry per curve, even when all of it is cut off
            chart
                .draw_series(
                    pieces
                        .into_iter()
                        .map(|p| PathElement::new(p, color.stroke_width(2))),
                )?
                .label(c.name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            chart.draw_series(
                c.points
                    .iter()
                    .map(|&(p, e)| (-e.log10(), p as f64))
                    .filter(|&xy| view.contains(xy))
                    .map(|xy| Circle::new(xy, 3, color.filled())),
            )?;
        }
        for r in self.references {
            let color = r.color;
            chart
                .draw_series(
                    r.points
                        .iter()
                        .map(|&(p, e)| (-e.log10(), p as f64))
                        .filter(|&xy| view.contains(xy))
                        .map(|xy| Cross::new(xy, 6, color.stroke_width(2))),
                )?
                .label(r.name.clone())
                .legend(move |(x, y)| Cross::new((x + 10, y), 5, color.stroke_width(2)));
        }
        let (params, nrmse) = self.promp;
        let at = (-nrmse.log10(), params as f64);
        let shown = view.contains(at);
        chart
            .draw_series(shown.then(|| TriangleMarker::new(at, 7, GREY.filled())))?
            .label(if shown {
                format!("ProMP ({params} parameters)")
            } else {
                format!("ProMP ({params} parameters, NRMSE {nrmse:.3}: off the axes)")
            })
            .legend(|(x, y)| TriangleMarker::new((x + 10, y), 6, GREY.filled()));
        legend(chart, SeriesLabelPosition::UpperLeft)
    }
}

fn view(x: &Range<f64>, y: &Range<f64>) -> View {
    View {
        x: (x.start, x.end),
        y: (y.start, y.end),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BOX: View = View {
        x: (0.0, 2.0),
        y: (0.0, 10.0),
    };

    #[test]
    fn a_step_path_by_hand() {
        // fronts (1 parameter at NRMSE 0.1, 3 at 0.01): from x = 0 across to 1 at height 1,
        // up to 3, across to 2
        let path = steps(&[(1, 0.1), (3, 0.01)], 0.0);
        assert_eq!(path, vec![(0.0, 1.0), (1.0, 1.0), (1.0, 3.0), (2.0, 3.0)]);
    }

    #[test]
    fn inside_paths_stay_whole() {
        let path = vec![(0.0, 1.0), (1.0, 1.0), (1.0, 3.0), (2.0, 3.0)];
        assert_eq!(clip(&path, BOX), vec![path]);
    }

    #[test]
    fn a_rise_past_the_top_is_cut_there_and_what_runs_above_is_gone() {
        // up from 4 to 40 at x = 1, across at 40, down again at x = 1.5 to 5, across
        let path = vec![
            (0.5, 4.0),
            (1.0, 4.0),
            (1.0, 40.0),
            (1.5, 40.0),
            (1.5, 5.0),
            (1.8, 5.0),
        ];
        assert_eq!(
            clip(&path, BOX),
            vec![
                vec![(0.5, 4.0), (1.0, 4.0), (1.0, 10.0)],
                vec![(1.5, 10.0), (1.5, 5.0), (1.8, 5.0)],
            ]
        );
    }

    #[test]
    fn a_worse_nrmse_than_the_axes_show_starts_at_their_edge() {
        // one parameter reaches only NRMSE 2 (x < 0): every NRMSE shown needs the three of
        // the next point, from the edge on
        let path = steps(&[(1, 2.0), (3, 0.1)], 0.0);
        assert_eq!(clip(&path, BOX), vec![vec![(0.0, 3.0), (1.0, 3.0)]]);
    }

    #[test]
    fn points_without_an_nrmse_are_left_out() {
        let path = steps(&[(1, f64::NAN), (2, 0.1), (3, 0.0), (4, 0.01)], 0.0);
        assert_eq!(path, vec![(0.0, 2.0), (1.0, 2.0), (1.0, 4.0), (2.0, 4.0)]);
    }

    #[test]
    fn a_run_beyond_the_sides_is_cut_at_them() {
        let path = vec![(-1.0, 2.0), (3.0, 2.0), (3.0, 5.0)];
        assert_eq!(clip(&path, BOX), vec![vec![(0.0, 2.0), (2.0, 2.0)]]);
        assert!(clip(&[(0.0, 20.0), (1.0, 20.0)], BOX).is_empty());
    }
}
