//! The experiment's figures, drawn once for SVG and once for PNG with the same code (plotters).
//! Fig. 3 itself is in `plot_fig3`.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::CliError;

use crate::theme::{self, Rgba};

/// A theme colour for plotters (alpha is not used: the figures draw opaque lines).
pub const fn rgb(c: Rgba) -> RGBColor {
    RGBColor(c.r, c.g, c.b)
}

pub(super) const GREY: RGBColor = rgb(theme::SECONDARY);
const SIZE: (u32, u32) = (900, 600);

/// A named series of (parameters or components, NRMSE) points.
#[derive(Clone)]
pub struct Curve {
    pub name: String,
    pub points: Vec<(usize, f64)>,
    pub color: RGBColor,
}

impl Curve {
    pub fn new(name: &str, points: Vec<(usize, f64)>, color: RGBColor) -> Self {
        Self {
            name: name.to_string(),
            points,
            color,
        }
    }
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font egui ships, so plots need no system fonts.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

pub(super) fn plot_error(file: &Path, e: impl std::fmt::Display) -> CliError {
    CliError::Plot {
        file: file.display().to_string(),
        reason: e.to_string(),
    }
}

/// Draws with an SVG or a PNG backend depending on `file`'s extension, in memory: the file's
/// bytes, for the command to write through the one writer (never over an input, atomically).
pub(super) fn with_backend(
    file: &Path,
    draw: impl Fn(DrawingArea<SVGBackend, Shift>) -> Result<(), String>,
    draw_png: impl Fn(DrawingArea<BitMapBackend, Shift>) -> Result<(), String>,
) -> Result<Vec<u8>, CliError> {
    register_font();
    let is_svg = file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    let bytes = if is_svg {
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
            draw(root).map_err(|e| plot_error(file, e))?;
        }
        svg.into_bytes()
    } else {
        let (w, h) = SIZE;
        let mut rgb = vec![0u8; w as usize * h as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, SIZE).into_drawing_area();
            draw_png(root).map_err(|e| plot_error(file, e))?;
        }
        png_bytes(&rgb, SIZE).map_err(|e| plot_error(file, e))?
    };
    Ok(bytes)
}

/// An RGB picture as PNG bytes.
fn png_bytes(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(out)
}

type Chart<'a, DB, X, Y> = ChartContext<'a, DB, Cartesian2d<X, Y>>;

pub(super) fn legend<'a, DB: DrawingBackend + 'a, X: Ranged, Y: Ranged>(
    chart: &mut Chart<'a, DB, X, Y>,
    position: SeriesLabelPosition,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()
}

pub(super) fn nrmse_range(curves: &[Curve], extra: f64) -> (f64, f64) {
    let mut lo = extra;
    let mut hi = extra;
    for c in curves {
        // not what a log axis cannot show (the curves leave it out too)
        for &(_, e) in c.points.iter().filter(|(_, e)| e.is_finite() && *e > 0.0) {
            lo = lo.min(e);
            hi = hi.max(e);
        }
    }
    let lo = lo.max(1e-12);
    let hi = hi.max(lo * 10.0);
    (lo / 1.5, hi * 1.5)
}

fn components_plot<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    curves: &[Curve],
    promp: f64,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let (lo, hi) = nrmse_range(curves, promp);
    let k_max = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.0))
        .max()
        .unwrap_or(1) as f64;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("Reconstruction error against principal movements — {title}"),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0.5f64..k_max + 0.5, (lo..hi).log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("number of principal movements n_c")
        .y_desc("NRMSE (log scale)")
        .y_label_formatter(&|y| format!("{y:.3}"))
        .draw()
        .map_err(err)?;
    for c in curves {
        let color = c.color;
        let pts: Vec<(f64, f64)> = c.points.iter().map(|&(k, e)| (k as f64, e)).collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
            .map_err(err)?
            .label(c.name.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        chart
            .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, color.filled())))
            .map_err(err)?;
    }
    chart
        .draw_series(LineSeries::new(
            vec![(0.5, promp), (k_max + 0.5, promp)],
            GREY.stroke_width(1),
        ))
        .map_err(err)?
        .label("ProMP (all weights)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], GREY.stroke_width(1)));
    legend(&mut chart, SeriesLabelPosition::UpperRight).map_err(err)?;
    root.present().map_err(err)
}

/// NRMSE against the number of principal movements (training and leave-one-out).
pub fn nrmse_vs_components(
    file: &Path,
    title: &str,
    curves: &[Curve],
    promp: f64,
) -> Result<Vec<u8>, CliError> {
    with_backend(
        file,
        |r| components_plot(r, title, curves, promp),
        |r| components_plot(r, title, curves, promp),
    )
}
