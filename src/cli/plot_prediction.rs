//! The experiment's prediction figure (SPEC §13, `eval --predict-loo`): a new demonstration
//! completed from its first fraction F, left the NRMSE of the rest against F per n_c beside the
//! folds' mean movement at the same estimated duration, right the duration error.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::CliError;
use super::plot::{GREY, legend, rgb, with_backend};
use crate::math::predict_loo::PredictLooRow;
use crate::theme;

/// One colour per n_c, in the order they come.
const PALETTE: [theme::Rgba; 5] = [
    theme::CURRENT,
    theme::LEAVE_ONE_OUT,
    theme::CPCA,
    theme::BOUND,
    theme::CONTEXT,
];

/// The n_c of the rows, in the order they first come.
fn components(rows: &[PredictLooRow]) -> Vec<usize> {
    let mut out: Vec<usize> = Vec::new();
    for r in rows {
        if !out.contains(&r.components) {
            out.push(r.components);
        }
    }
    out
}

/// (F, value) of the rows of n_c `nc`.
fn series(rows: &[PredictLooRow], nc: usize, value: fn(&PredictLooRow) -> f64) -> Vec<(f64, f64)> {
    rows.iter()
        .filter(|r| r.components == nc)
        .map(|r| (r.observed, value(r)))
        .filter(|(_, v)| v.is_finite())
        .collect()
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    rows: &[PredictLooRow],
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let root = root
        .titled(
            &format!("A new demonstration completed from its beginning — {title}"),
            ("sans-serif", 20),
        )
        .map_err(err)?;
    let [left, right] = root
        .split_evenly((1, 2))
        .try_into()
        .map_err(|_| "two panels")?;
    let ncs = components(rows);
    errors_panel(&left, rows, &ncs)?;
    durations_panel(&right, rows, &ncs)?;
    root.present().map_err(err)
}

/// The left panel: the NRMSE of the rest against the fraction seen, the prediction's and the
/// mean movement's, per n_c.
fn errors_panel<DB: DrawingBackend>(
    left: &DrawingArea<DB, Shift>,
    rows: &[PredictLooRow],
    ncs: &[usize],
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let positive = |v: &f64| v.is_finite() && *v > 0.0;
    let values: Vec<f64> = rows
        .iter()
        .flat_map(|r| [r.nrmse, r.mean_nrmse])
        .filter(positive)
        .collect();
    let lo = values
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
        .min(1.0);
    let hi = values.iter().copied().fold(0.0, f64::max).max(lo * 10.0);
    // log10 of the NRMSE on a linear axis, labelled with the NRMSE: even labels in any decade,
    // and room above the curves for the legend
    let mut chart = ChartBuilder::on(left)
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0f64..1.0, (lo / 1.5).log10()..(hi * 5.0).log10())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("fraction observed F")
        .y_desc("NRMSE of the rest (log scale)")
        .y_labels(8)
        .y_label_formatter(&|y| format!("{:.3}", 10f64.powf(*y)))
        .draw()
        .map_err(err)?;
    for (i, &nc) in ncs.iter().enumerate() {
        let color = rgb(PALETTE[i % PALETTE.len()]);
        for (points, style, name) in [
            (
                series(rows, nc, |r| r.nrmse.log10()),
                color.stroke_width(2),
                format!("prediction, n_c = {nc}"),
            ),
            (
                series(rows, nc, |r| r.mean_nrmse.log10()),
                color.mix(0.45).stroke_width(1),
                format!("mean movement, n_c = {nc}"),
            ),
        ] {
            chart
                .draw_series(LineSeries::new(points.clone(), style))
                .map_err(err)?
                .label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            chart
                .draw_series(
                    points
                        .into_iter()
                        .map(|p| Circle::new(p, 3, style.filled())),
                )
                .map_err(err)?;
        }
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight).map_err(err)
}

/// The right panel: the duration's error against the fraction seen, per n_c.
fn durations_panel<DB: DrawingBackend>(
    right: &DrawingArea<DB, Shift>,
    rows: &[PredictLooRow],
    ncs: &[usize],
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let top = rows
        .iter()
        .map(|r| r.duration_error)
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        .max(0.01);
    let mut chart = ChartBuilder::on(right)
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0f64..1.0, 0.0..100.0 * top * 1.4)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("fraction observed F")
        .y_desc("duration error (% of the true duration)")
        .draw()
        .map_err(err)?;
    for (i, &nc) in ncs.iter().enumerate() {
        let color = rgb(PALETTE[i % PALETTE.len()]);
        let points: Vec<(f64, f64)> = series(rows, nc, |r| 100.0 * r.duration_error);
        chart
            .draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))
            .map_err(err)?
            .label(format!("n_c = {nc}"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        chart
            .draw_series(
                points
                    .into_iter()
                    .map(|p| Circle::new(p, 3, color.filled())),
            )
            .map_err(err)?;
    }
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(0.0, 0.0), (1.0, 0.0)],
            GREY.stroke_width(1),
        )))
        .map_err(err)?;
    legend(&mut chart, SeriesLabelPosition::UpperRight).map_err(err)
}

/// The prediction figure of `eval --predict-loo`'s rows, as SVG or PNG by the extension.
pub fn prediction_vs_fraction(
    file: &Path,
    title: &str,
    rows: &[PredictLooRow],
) -> Result<Vec<u8>, CliError> {
    with_backend(file, |r| draw(r, title, rows), |r| draw(r, title, rows))
}
