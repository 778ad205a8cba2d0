//! What one joint plot draws, back to front: the demonstrations (faint), the full ProMP's ±2σ,
//! the Pro-PriMos ±2σ band, the samples, the mean, a shown principal movement, the current
//! trajectory (bold), the playback phase and the via-points.

use std::cell::RefCell;

use egui_plot::{FilledArea, Line, PlotPoint, PlotUi, Points, VLine};
use nalgebra::DMatrix;

use super::PlotOptions;
use super::faint::{FaintItem, Layer};
use super::series::{FAINT_POINTS, series, thinned, two_sigma};
use super::spread::Spread;
use crate::editor::Editor;
use crate::theme;
use primos_theme::{CURRENT_WIDTH, FAINT_WIDTH};

/// The layers of the plot of DoF `dof`, on the x values `xs` (seconds of the shown duration).
pub struct Layers<'a> {
    pub editor: &'a Editor,
    pub options: &'a PlotOptions,
    pub dof: usize,
    pub xs: &'a [f64],
    /// The demonstrations' and the samples' prepared lines.
    pub demos: &'a RefCell<Layer>,
    pub samples: &'a RefCell<Layer>,
    /// The demonstrations' spread, drawn instead of them when there are many.
    pub spread: Option<&'a Spread>,
}

impl<'a> Layers<'a> {
    fn column(&self, m: &DMatrix<f64>) -> Vec<f64> {
        m.column(self.dof).iter().copied().collect()
    }

    /// Draws every layer; `true` when the selected demonstration was among them.
    pub fn draw<'p>(&self, pu: &mut PlotUi<'p>) -> bool
    where
        'a: 'p,
    {
        let e = self.editor;
        if self.options.show_demos && e.dataset().is_some() {
            match self.spread {
                Some(spread) => draw_spread(pu, spread),
                None => pu.add(FaintItem::new(
                    "demonstrations",
                    self.demos,
                    theme::DEMONSTRATION,
                    FAINT_WIDTH,
                )),
            }
        }
        let selection_drawn = self.draw_selected(pu);
        if self.options.show_promp_band
            && let Some((mean, sd)) = e.promp_band()
        {
            let (lo, hi) = two_sigma(&self.column(mean), &self.column(sd));
            for ys in [lo, hi] {
                pu.line(
                    Line::new("ProMP ±2σ", series(self.xs, ys))
                        .color(theme::PROMP_BAND)
                        .style(egui_plot::LineStyle::dashed_dense()),
                );
            }
        }
        let (mean, sd) = (self.column(&e.band().0), self.column(&e.band().1));
        if self.options.show_band {
            let (lo, hi) = two_sigma(&mean, &sd);
            pu.add(FilledArea::new("Pro-PriMos ±2σ", self.xs, &lo, &hi).fill_color(theme::BAND));
        }
        if !e.samples().is_empty() {
            pu.add(FaintItem::new(
                "samples",
                self.samples,
                theme::SAMPLE,
                FAINT_WIDTH,
            ));
        }
        pu.line(
            Line::new("mean", series(self.xs, mean))
                .color(theme::MEAN)
                .style(egui_plot::LineStyle::dashed_loose()),
        );
        if let Some((plus, minus)) = e.shown_principal().and_then(|c| e.principal(c)) {
            for (label, m) in [("mean + Ω_i", plus), ("mean − Ω_i", minus)] {
                pu.line(Line::new(label, series(self.xs, self.column(m))).color(theme::PRINCIPAL));
            }
        }
        pu.line(
            Line::new("current α", series(self.xs, self.column(e.current())))
                .color(theme::CURRENT)
                .width(CURRENT_WIDTH),
        );
        if let Some(view) = e.prediction()
            && let Some(demo) = e.dataset().and_then(|d| d.demos().get(view.demo))
        {
            draw_predicted(pu, demo, view, self.dof);
        }
        pu.vline(VLine::new("playback", e.phase() * e.duration()).color(theme::PLAYBACK));
        let vias: Vec<[f64; 2]> = e
            .vias()
            .iter()
            .filter_map(|v| {
                v.values
                    .iter()
                    .find(|(d, _)| *d == self.dof)
                    .map(|(_, y)| [v.phase * e.duration(), *y])
            })
            .collect();
        if !vias.is_empty() {
            pu.points(
                Points::new("via-points", vias)
                    .radius(5.0)
                    .color(theme::VIA),
            );
        }
        super::limits::draw_markers(pu, e, self.dof);
        selection_drawn
    }
}

/// The demonstrations' 5–95 % and 25–75 % envelopes and median.
fn draw_spread(pu: &mut PlotUi<'_>, spread: &Spread) {
    let [p5, p25, p50, p75, p95] = &spread.curves;
    if spread.xs.is_empty() {
        return;
    }
    pu.add(
        FilledArea::new("demonstrations 5–95 %", &spread.xs, p5, p95)
            .fill_color(theme::SPREAD_OUTER),
    );
    pu.add(
        FilledArea::new("demonstrations 25–75 %", &spread.xs, p25, p75)
            .fill_color(theme::SPREAD_INNER),
    );
    pu.line(
        Line::new(
            "demonstrations, median",
            series(&spread.xs, p50.iter().copied()),
        )
        .color(theme::SPREAD_MEDIAN)
        .width(FAINT_WIDTH),
    );
}

/// The visible demonstrations' lines for DoF `dof`, each over its own time span stretched to
/// the duration, thinned.
pub fn demo_lines(editor: &Editor, dof: usize) -> Vec<Vec<PlotPoint>> {
    let Some(dataset) = editor.dataset() else {
        return Vec::new();
    };
    let duration = editor.duration();
    dataset
        .demos()
        .iter()
        .zip(editor.visible())
        .filter(|(_, shown)| **shown)
        .map(|(demo, _)| {
            let t = demo.t();
            let span = (t[t.len() - 1] - t[0]).max(1e-12);
            let column = demo.q().column(dof);
            thinned(t.len(), FAINT_POINTS)
                .map(|k| PlotPoint::new((t[k] - t[0]) / span * duration, column[k]))
                .collect()
        })
        .collect()
}

impl Layers<'_> {
    /// The demonstration selected in the inspector, every frame of it, and its reconstruction
    /// Ψ(ω̄ + Ωα_i) (dashed), over the faint layers.
    fn draw_selected(&self, pu: &mut PlotUi<'_>) -> bool {
        let e = self.editor;
        let Some(i) = e.selected_demo() else {
            return false;
        };
        let Some(demo) = e.dataset().and_then(|d| d.demos().get(i)) else {
            return false;
        };
        if e.prediction().is_some_and(|p| p.demo == i) {
            // drawn over the current trajectory instead (`draw_prediction`)
            return true;
        }
        pu.line(
            Line::new(
                format!("{} (selected)", demo.name()),
                egui_plot::PlotPoints::Owned(selected_line(e, i, self.dof)),
            )
            .color(theme::SELECTED)
            .width(CURRENT_WIDTH),
        );
        if let Some(rec) = e.selected_reconstruction() {
            pu.line(
                Line::new(
                    format!("{} reconstructed", demo.name()),
                    series(self.xs, self.column(rec)),
                )
                .color(theme::SELECTED)
                .style(egui_plot::LineStyle::dashed_dense()),
            );
        }
        true
    }
}

/// A demonstration being predicted, over the prediction (the bold line), in its own time from
/// its start (the plots' time is then the prediction's, over D̂): the frames seen bold, the rest
/// faint, where the seen part ends and where the demonstration does.
fn draw_predicted(
    pu: &mut PlotUi<'_>,
    demo: &primos_math::Demonstration,
    view: &crate::editor::PredictionView,
    dof: usize,
) {
    let t = demo.t();
    let points = |range: std::ops::Range<usize>| -> Vec<PlotPoint> {
        range
            .map(|k| PlotPoint::new(t[k] - t[0], demo.q()[(k, dof)]))
            .collect()
    };
    let seen = view.observed;
    // the rest starts at the last frame seen, so the two lines meet
    pu.line(
        Line::new(
            format!("{} (the rest, unseen)", demo.name()),
            egui_plot::PlotPoints::Owned(points(seen.saturating_sub(1)..t.len())),
        )
        .color(theme::SELECTED.gamma_multiply(0.45))
        .width(FAINT_WIDTH + 0.5),
    );
    if seen > 0 {
        pu.line(
            Line::new(
                format!("{} (seen)", demo.name()),
                egui_plot::PlotPoints::Owned(points(0..seen)),
            )
            .color(theme::SELECTED)
            .width(CURRENT_WIDTH),
        );
        pu.vline(
            VLine::new("end of the frames seen", view.observed_span(t))
                .color(theme::SELECTED)
                .style(egui_plot::LineStyle::dashed_dense()),
        );
    }
    pu.vline(
        VLine::new(format!("{} ends", demo.name()), view.true_duration)
            .color(theme::SELECTED.gamma_multiply(0.45))
            .style(egui_plot::LineStyle::dashed_loose()),
    );
}

/// Every frame of demonstration `i` for DoF `dof`, on the shown duration (as the faint lines).
pub fn selected_line(editor: &Editor, i: usize, dof: usize) -> Vec<PlotPoint> {
    let Some(demo) = editor.dataset().and_then(|d| d.demos().get(i)) else {
        return Vec::new();
    };
    let t = demo.t();
    let span = (t[t.len() - 1] - t[0]).max(1e-12);
    let duration = editor.duration();
    t.iter()
        .zip(demo.q().column(dof).iter())
        .map(|(tk, v)| PlotPoint::new((tk - t[0]) / span * duration, *v))
        .collect()
}

/// The samples' lines for DoF `dof` on the x values `xs`, thinned.
pub fn sample_lines(editor: &Editor, dof: usize, xs: &[f64]) -> Vec<Vec<PlotPoint>> {
    editor
        .samples()
        .iter()
        .map(|s| {
            let column = s.column(dof);
            thinned(xs.len(), FAINT_POINTS)
                .map(|k| PlotPoint::new(xs[k], column[k]))
                .collect()
        })
        .collect()
}
