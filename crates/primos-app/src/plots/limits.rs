//! A joint's limits in its plot: the values outside the joint's range shaded, and markers where
//! the current trajectory (bold) and the samples (small) leave a limit — at the worst point of
//! each excursion, position or velocity.

use eframe::egui;
use egui_plot::{PlotPoint, PlotTransform, PlotUi, Points};

use crate::editor::Editor;
use crate::theme;
use primos_math::limits::LimitReport;

/// (time, value) of the worst point of each excursion of DoF `dof` in `report`, on trajectory
/// `q` of the editor's grid.
fn excursion_points(
    editor: &Editor,
    report: &LimitReport,
    q: &nalgebra::DMatrix<f64>,
    dof: usize,
) -> Vec<[f64; 2]> {
    let steps = q.nrows();
    if steps == 0 || dof >= q.ncols() {
        return Vec::new();
    }
    let duration = editor.duration().max(1e-12);
    report
        .position
        .iter()
        .chain(&report.velocity)
        .filter(|e| e.dof == dof)
        .map(|e| {
            let k = ((e.t / duration) * (steps - 1) as f64).round() as usize;
            [e.t, q[(k.min(steps - 1), dof)]]
        })
        .collect()
}

/// The markers of DoF `dof`: the current trajectory's excursions, then the samples'.
pub fn draw_markers(pu: &mut PlotUi<'_>, editor: &Editor, dof: usize) {
    let current = excursion_points(editor, editor.current_limits(), editor.current(), dof);
    let samples: Vec<[f64; 2]> = editor
        .sample_limits()
        .iter()
        .zip(editor.samples())
        .flat_map(|(r, q)| excursion_points(editor, r, q, dof))
        .collect();
    if !samples.is_empty() {
        pu.points(
            Points::new("samples outside a limit", samples)
                .radius(2.5)
                .color(theme::LIMIT.gamma_multiply(0.6)),
        );
    }
    if !current.is_empty() {
        pu.points(
            Points::new("current α outside a limit", current)
                .radius(4.5)
                .shape(egui_plot::MarkerShape::Diamond)
                .color(theme::LIMIT),
        );
    }
}

/// Shades the part of the plot at `rect` (drawn with `tr`) outside DoF `dof`'s joint range:
/// painted over the plot, so it never changes the plot's bounds.
pub fn shade_outside_range(
    ui: &egui::Ui,
    editor: &Editor,
    dof: usize,
    tr: &PlotTransform,
) -> usize {
    let Some((lo, hi)) = editor.dof_bounds().get(dof).and_then(|b| b.range) else {
        return 0;
    };
    let frame = *tr.frame();
    let y_of = |v: f64| tr.position_from_point(&PlotPoint::new(0.0, v)).y;
    let painter = ui.painter_at(frame);
    let mut shaded = 0;
    // screen y grows downwards: above the upper bound is from the top to y(hi)
    let top = y_of(hi).clamp(frame.top(), frame.bottom());
    if top > frame.top() {
        painter.rect_filled(
            egui::Rect::from_x_y_ranges(frame.x_range(), frame.top()..=top),
            0.0,
            theme::LIMIT_SHADE,
        );
        shaded += 1;
    }
    let bottom = y_of(lo).clamp(frame.top(), frame.bottom());
    if bottom < frame.bottom() {
        painter.rect_filled(
            egui::Rect::from_x_y_ranges(frame.x_range(), bottom..=frame.bottom()),
            0.0,
            theme::LIMIT_SHADE,
        );
        shaded += 1;
    }
    shaded
}
