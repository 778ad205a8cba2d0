//! The Demonstrations tab's colours: the α map's markers by held-out error or by a context
//! column (SPEC §13), and a demonstration's context in the table.

use eframe::egui;

use crate::editor::Editor;
use crate::theme;
use primos_math::inspect::DemoRow;

/// A demonstration's context in the table: the first columns' values, every one on hover.
pub(super) fn context_cell(ui: &mut egui::Ui, names: &[String], values: &[f64]) {
    const SHOWN: usize = 3;
    let mut text: Vec<String> = values
        .iter()
        .take(SHOWN)
        .map(|v| format!("{v:.3}"))
        .collect();
    if values.len() > SHOWN {
        text.push("…".into());
    }
    let all: Vec<String> = names
        .iter()
        .zip(values)
        .map(|(n, v)| format!("{n} = {v}"))
        .collect();
    ui.label(text.join(", ")).on_hover_text(all.join("\n"));
}

/// Each demonstration's marker colour and whether it is filled: by held-out error, or by the
/// context column `colour_by` (a combo box to choose it when there are contexts), with the
/// legend's line.
pub(super) fn colours(
    colour_by: &mut Option<usize>,
    ui: &mut egui::Ui,
    editor: &Editor,
    rows: &[Option<&DemoRow>],
) -> Vec<(egui::Color32, bool)> {
    let table = editor.context_table();
    if let Some(t) = table {
        ui.horizontal(|ui| {
            ui.label("colour by");
            let name = |c: Option<usize>| match c {
                Some(j) => t.names.get(j).cloned().unwrap_or_default(),
                None => "held-out error".to_string(),
            };
            egui::ComboBox::from_id_salt("α map colour")
                .selected_text(name(*colour_by))
                .show_ui(ui, |ui| {
                    for c in std::iter::once(None).chain((0..t.names.len()).map(Some)) {
                        ui.selectable_value(colour_by, c, name(c));
                    }
                });
        });
    }
    let column = colour_by.zip(table).filter(|(j, t)| *j < t.names.len());
    let m = rows.len();
    let values: Vec<Option<f64>> = match column {
        Some((j, t)) => (0..m).map(|i| Some(t.values[(i, j)])).collect(),
        None => rows.iter().map(|r| r.and_then(|r| r.loo_nrmse)).collect(),
    };
    let (lo, hi) = values
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &e| {
            (l.min(e), h.max(e))
        });
    let what = match column {
        Some((j, t)) => format!("context {}", t.names[j]),
        None => "held-out error".to_string(),
    };
    if lo.is_finite() {
        ui.weak(format!(
            "Colour: {what} from {lo:.4} (blue) to {hi:.4} (orange); ringed red: \
             outlier; ringed green: selected; diamond: the sliders' α; crosses: samples. \
             Click a point to select it."
        ));
    }
    (0..m)
        .map(|i| {
            let used = rows[i].is_some();
            match values[i] {
                Some(v) => (theme::error_scale((v - lo) / (hi - lo).max(1e-300)), used),
                None => (theme::UNSCORED, used),
            }
        })
        .collect()
}
