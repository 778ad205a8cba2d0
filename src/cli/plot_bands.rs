//! The figures of `primos figures`, drawn once for SVG and once for PNG with the same code: the
//! variance figure (a panel per DoF, each model's mean and ±2σ band) and the samples comparison
//! (a panel per DoF and model, the samples over the demonstrations' envelope).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::CliError;
use super::plot::{legend, rgb, with_backend};
use crate::math::bands::{Band, Method, Sampled};
use crate::math::envelope::Envelope;
use crate::theme;

/// A model's colour: the ProMP grey, Pro-PriMos in the editor's colours by n_c's order.
fn color(method: Method, index: usize) -> RGBColor {
    match method {
        Method::ProMp => rgb(theme::MEAN),
        Method::ProPrimos(_) => [
            rgb(theme::CURRENT),
            rgb(theme::CPCA),
            rgb(theme::LEAVE_ONE_OUT),
        ][index % 3],
    }
}

/// y bounds of a set of series, a little margin around.
fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad, hi + pad)
}

fn variance_panels<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    grid: &[f64],
    names: &[String],
    dofs: &[usize],
    bands: &[Band],
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let panels = root.split_evenly((dofs.len().max(1), 1));
    for (panel, (&j, name)) in panels.iter().zip(dofs.iter().zip(names)) {
        let (lo, hi) = bounds(bands.iter().flat_map(|b| {
            (0..grid.len()).flat_map(move |k| {
                let (m, s) = (b.mean[(k, j)], b.std[(k, j)]);
                [m - 2.0 * s, m + 2.0 * s]
            })
        }));
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("{name}: mean ± 2σ"), ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(0f64..1f64, lo..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .max_light_lines(1)
            .x_desc("phase")
            .draw()
            .map_err(err)?;
        for (i, b) in bands.iter().enumerate() {
            let c = color(b.method, i.saturating_sub(1));
            let upper = (0..grid.len()).map(|k| (grid[k], b.mean[(k, j)] + 2.0 * b.std[(k, j)]));
            let lower = (0..grid.len())
                .rev()
                .map(|k| (grid[k], b.mean[(k, j)] - 2.0 * b.std[(k, j)]));
            chart
                .draw_series(std::iter::once(Polygon::new(
                    upper.chain(lower).collect::<Vec<_>>(),
                    c.mix(0.15),
                )))
                .map_err(err)?;
            chart
                .draw_series(LineSeries::new(
                    (0..grid.len()).map(|k| (grid[k], b.mean[(k, j)])),
                    c.stroke_width(2),
                ))
                .map_err(err)?
                .label(b.method.name())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight).map_err(err)?;
    }
    root.present().map_err(err)
}

fn sample_panels<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    grid: &[f64],
    names: &[String],
    dofs: &[usize],
    envelope: &Envelope,
    sampled: &[Sampled],
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let panels = root.split_evenly((dofs.len().max(1), sampled.len().max(1)));
    let envelope_color = rgb(theme::SECONDARY);
    for (r, (&j, name)) in dofs.iter().zip(names).enumerate() {
        // one y range per DoF, so that the models compare at a glance
        let (lo, hi) = bounds(
            sampled
                .iter()
                .flat_map(|s| {
                    s.trajectories
                        .iter()
                        .flat_map(move |q| q.column(j).iter().copied().collect::<Vec<_>>())
                })
                .chain(envelope.min.column(j).iter().copied())
                .chain(envelope.max.column(j).iter().copied()),
        );
        for (c, s) in sampled.iter().enumerate() {
            let panel = &panels[r * sampled.len() + c];
            let col = color(s.method, c.saturating_sub(1));
            let mut chart = ChartBuilder::on(panel)
                .caption(
                    format!(
                        "{name}, {}: {:.0} % leave",
                        s.method.name(),
                        100.0 * s.spread.outside[j]
                    ),
                    ("sans-serif", 15),
                )
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(55)
                .build_cartesian_2d(0f64..1f64, lo..hi)
                .map_err(err)?;
            chart
                .configure_mesh()
                .max_light_lines(1)
                .draw()
                .map_err(err)?;
            let upper = (0..grid.len()).map(|k| (grid[k], envelope.max[(k, j)]));
            let lower = (0..grid.len())
                .rev()
                .map(|k| (grid[k], envelope.min[(k, j)]));
            chart
                .draw_series(std::iter::once(Polygon::new(
                    upper.chain(lower).collect::<Vec<_>>(),
                    envelope_color.mix(0.25),
                )))
                .map_err(err)?;
            for q in &s.trajectories {
                chart
                    .draw_series(LineSeries::new(
                        (0..grid.len()).map(|k| (grid[k], q[(k, j)])),
                        col.mix(0.6).stroke_width(1),
                    ))
                    .map_err(err)?;
            }
        }
    }
    root.present().map_err(err)
}

/// The variance figure: a panel per drawn DoF (`dofs` into the bands' columns, `names` theirs).
pub fn variance(
    file: &Path,
    grid: &[f64],
    names: &[String],
    dofs: &[usize],
    bands: &[Band],
) -> Result<Vec<u8>, CliError> {
    with_backend(
        file,
        |r| variance_panels(r, grid, names, dofs, bands),
        |r| variance_panels(r, grid, names, dofs, bands),
    )
}

/// The samples comparison: a row per drawn DoF, a column per model, the envelope shaded.
pub fn samples(
    file: &Path,
    grid: &[f64],
    names: &[String],
    dofs: &[usize],
    envelope: &Envelope,
    sampled: &[Sampled],
) -> Result<Vec<u8>, CliError> {
    with_backend(
        file,
        |r| sample_panels(r, grid, names, dofs, envelope, sampled),
        |r| sample_panels(r, grid, names, dofs, envelope, sampled),
    )
}
