//! What one joint plot draws, back to front: the demonstrations (faint), the full ProMP's ±2σ,
//! the Pro-PriMos ±2σ band, the samples, the mean, a shown principal movement, the current
//! trajectory (bold), the playback phase and the via-points.

use egui_plot::{FilledArea, Line, PlotPoints, PlotUi, Points, VLine};
use nalgebra::DMatrix;

use super::PlotOptions;
use super::series::{FAINT_POINTS, series, thinned, two_sigma};
use crate::app::editor::Editor;
use crate::app::theme;
use crate::theme::{CURRENT_WIDTH, FAINT_WIDTH};

/// The layers of the plot of DoF `dof`, on the x values `xs` (seconds of the shown duration).
pub struct Layers<'a> {
    pub editor: &'a Editor,
    pub options: &'a PlotOptions,
    pub dof: usize,
    pub xs: &'a [f64],
}

impl Layers<'_> {
    fn column(&self, m: &DMatrix<f64>) -> Vec<f64> {
        m.column(self.dof).iter().copied().collect()
    }

    pub fn draw(&self, pu: &mut PlotUi<'_>) {
        let e = self.editor;
        if self.options.show_demos {
            self.demonstrations(pu);
        }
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
        for s in e.samples() {
            let column = s.column(self.dof);
            let pts: PlotPoints = thinned(self.xs.len(), FAINT_POINTS)
                .map(|k| [self.xs[k], column[k]])
                .collect();
            pu.line(
                Line::new("samples", pts)
                    .color(theme::SAMPLE)
                    .width(FAINT_WIDTH),
            );
        }
        pu.line(
            Line::new("mean", series(self.xs, mean))
                .color(theme::MEAN)
                .style(egui_plot::LineStyle::dashed_loose()),
        );
        if let Some((plus, minus)) = e.shown_principal().and_then(|c| e.principal(c)) {
            for (label, m) in [("ω̄ + Ω_i", plus), ("ω̄ − Ω_i", minus)] {
                pu.line(Line::new(label, series(self.xs, self.column(m))).color(theme::PRINCIPAL));
            }
        }
        pu.line(
            Line::new("current α", series(self.xs, self.column(e.current())))
                .color(theme::CURRENT)
                .width(CURRENT_WIDTH),
        );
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
    }

    /// The visible demonstrations, each over its own time span stretched to the duration.
    fn demonstrations(&self, pu: &mut PlotUi<'_>) {
        let Some(dataset) = self.editor.dataset() else {
            return;
        };
        let duration = self.editor.duration();
        for (demo, _) in dataset
            .demos()
            .iter()
            .zip(self.editor.visible())
            .filter(|(_, shown)| **shown)
        {
            let t = demo.t();
            let span = (t[t.len() - 1] - t[0]).max(1e-12);
            let column = demo.q().column(self.dof);
            let pts: PlotPoints = thinned(t.len(), FAINT_POINTS)
                .map(|k| [(t[k] - t[0]) / span * duration, column[k]])
                .collect();
            pu.line(
                Line::new("demonstrations", pts)
                    .color(theme::DEMONSTRATION)
                    .width(FAINT_WIDTH),
            );
        }
    }
}
