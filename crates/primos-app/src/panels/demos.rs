//! The Demonstrations tab: which demonstrations the model explains. A sortable table (name,
//! frames, duration, training and held-out error, outlier score and flag) with a box per row that
//! uses the demonstration in the fit, the α map (each demonstration's α for two components,
//! coloured by held-out error, flagged ones ringed, the sliders' α and the samples too), and what
//! to do with the selected demonstration. Definitions: [`primos_math::inspect`].

use eframe::egui;
use egui_plot::{MarkerShape, Plot, PlotPoint, PlotTransform, Points};
use serde::{Deserialize, Serialize};

use crate::action::Action;
use crate::editor::Editor;
use crate::theme;
use primos_math::inspect::DemoRow;

/// What the table is sorted by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SortBy {
    /// Dataset order.
    Order,
    Name,
    Frames,
    Duration,
    Training,
    HeldOut,
    Score,
}

/// The tab's own state: the sort, the α map's components, and the last map's transform (what
/// a click is matched against; tests use it to find a point on the screen).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default)]
pub struct DemosPanel {
    pub sort: SortBy,
    pub descending: bool,
    /// Components (0-based) on the α map's x and y axes.
    pub map_axes: (usize, usize),
    /// The α map coloured by this context column (of the contexts file) instead of the
    /// held-out error.
    pub colour_by: Option<usize>,
    #[serde(skip)]
    pub map_transform: Option<PlotTransform>,
}

impl Default for DemosPanel {
    fn default() -> Self {
        Self {
            sort: SortBy::Order,
            descending: false,
            map_axes: (0, 1),
            colour_by: None,
            map_transform: None,
        }
    }
}

/// A click within this many points of a demonstration's marker selects it.
const PICK_RADIUS: f32 = 10.0;

impl DemosPanel {
    pub fn ui(&mut self, ui: &mut egui::Ui, editor: &Editor, actions: &mut Vec<Action>) {
        let Some(dataset) = editor.dataset() else {
            ui.label("A model loaded alone has no demonstrations to inspect: load demonstrations.");
            return;
        };
        let m = dataset.len();
        status_ui(ui, editor);
        selection_ui(ui, editor, actions);
        ui.separator();
        let rows: Vec<Option<&DemoRow>> = (0..m).map(|i| editor.inspection_row(i)).collect();
        // the table above (scrolling past 45 % of the height), the α map below
        egui::ScrollArea::both()
            .id_salt("demonstration table")
            .max_height(0.45 * ui.available_height())
            .show(ui, |ui| self.table_ui(ui, editor, &rows, actions));
        ui.separator();
        self.map_ui(ui, editor, &rows, actions);
    }

    fn order(&self, editor: &Editor, rows: &[Option<&DemoRow>]) -> Vec<usize> {
        let Some(dataset) = editor.dataset() else {
            return Vec::new();
        };
        let demos = dataset.demos();
        let mut order: Vec<usize> = (0..demos.len()).collect();
        let num = |i: usize, f: fn(&DemoRow) -> Option<f64>| {
            rows[i].and_then(f).unwrap_or(f64::NEG_INFINITY)
        };
        match self.sort {
            SortBy::Order => {}
            SortBy::Name => order.sort_by(|&a, &b| demos[a].name().cmp(demos[b].name())),
            SortBy::Frames => order.sort_by_key(|&i| demos[i].frames()),
            SortBy::Duration => {
                order.sort_by(|&a, &b| demos[a].duration().total_cmp(&demos[b].duration()))
            }
            SortBy::Training => order
                .sort_by(|&a, &b| num(a, |r| Some(r.nrmse)).total_cmp(&num(b, |r| Some(r.nrmse)))),
            SortBy::HeldOut => {
                order.sort_by(|&a, &b| num(a, |r| r.loo_nrmse).total_cmp(&num(b, |r| r.loo_nrmse)))
            }
            SortBy::Score => {
                order.sort_by(|&a, &b| num(a, |r| r.score).total_cmp(&num(b, |r| r.score)))
            }
        }
        if self.descending {
            order.reverse();
        }
        order
    }

    fn header(&mut self, ui: &mut egui::Ui, label: &str, by: SortBy) {
        let arrow = match (self.sort == by, self.descending) {
            (true, false) => " ^",
            (true, true) => " v",
            _ => "",
        };
        if ui
            .button(format!("{label}{arrow}"))
            .on_hover_text("sort by this column (again: the other way)")
            .clicked()
        {
            if self.sort == by {
                self.descending = !self.descending;
            } else {
                self.sort = by;
                self.descending = matches!(by, SortBy::Training | SortBy::HeldOut | SortBy::Score);
            }
        }
    }

    fn table_ui(
        &mut self,
        ui: &mut egui::Ui,
        editor: &Editor,
        rows: &[Option<&DemoRow>],
        actions: &mut Vec<Action>,
    ) {
        let Some(dataset) = editor.dataset() else {
            return;
        };
        let order = self.order(editor, rows);
        // a LeRobot set's episodes say their task: a column for it, when any does
        let tasks = dataset.demos().iter().any(|d| d.task().is_some());
        let contexts = editor.context_table().map(|t| t.names.clone());
        egui::Grid::new("demonstrations")
            .striped(true)
            .num_columns(8 + usize::from(tasks) + usize::from(contexts.is_some()))
            .show(ui, |ui| {
                self.header(ui, "use", SortBy::Order);
                self.header(ui, "name", SortBy::Name);
                if tasks {
                    ui.label("task");
                }
                self.header(ui, "frames", SortBy::Frames);
                self.header(ui, "duration", SortBy::Duration);
                self.header(ui, "training", SortBy::Training);
                self.header(ui, "held out", SortBy::HeldOut);
                self.header(ui, "score", SortBy::Score);
                ui.label("flag");
                if contexts.is_some() {
                    ui.label("context");
                }
                ui.end_row();
                for i in order {
                    let demo = &dataset.demos()[i];
                    let mut used = editor.used().get(i).copied().unwrap_or(true);
                    let name = demo.name().to_string();
                    let box_ = ui.checkbox(&mut used, "");
                    box_.widget_info(|| {
                        egui::WidgetInfo::selected(
                            egui::Role::CheckBox,
                            true,
                            used,
                            format!("use {name}"),
                        )
                    });
                    if box_
                        .on_hover_text("use this demonstration in the fit (unticking refits)")
                        .changed()
                    {
                        actions.push(Action::SetUsed { demo: i, used });
                    }
                    let selected = editor.selected_demo() == Some(i);
                    if ui.selectable_label(selected, demo.name()).clicked() {
                        actions.push(Action::SelectDemo((!selected).then_some(i)));
                    }
                    if tasks {
                        ui.label(demo.task().unwrap_or("—"));
                    }
                    ui.label(demo.frames().to_string());
                    ui.label(format!("{:.2} s", demo.duration()));
                    let row = rows[i];
                    let number =
                        |x: Option<f64>| x.map_or("—".to_string(), |v| format!("{v:.4}"));
                    ui.label(number(row.map(|r| r.nrmse)));
                    ui.label(number(row.and_then(|r| r.loo_nrmse)));
                    ui.label(
                        row.and_then(|r| r.score)
                            .map_or("—".into(), |s| format!("{s:.1}")),
                    );
                    match row {
                        Some(r) if r.outlier => {
                            ui.colored_label(theme::OUTLIER, "outlier").on_hover_text(
                                "its held-out error is far above the others' (score > 3.5)",
                            );
                        }
                        Some(_) => {
                            ui.label("");
                        }
                        None => {
                            ui.weak("not used");
                        }
                    }
                    if let (Some(names), Some(values)) = (&contexts, editor.demo_context(i)) {
                        super::demo_colours::context_cell(ui, names, &values);
                    }
                    ui.end_row();
                }
            });
    }

    fn map_ui(
        &mut self,
        ui: &mut egui::Ui,
        editor: &Editor,
        rows: &[Option<&DemoRow>],
        actions: &mut Vec<Action>,
    ) {
        self.map_axes_ui(ui, editor.model().component_count());
        let (cx, cy) = self.map_axes;
        let at = |a: &nalgebra::DVector<f64>| {
            [
                a.get(cx).copied().unwrap_or(0.0),
                a.get(cy).copied().unwrap_or(0.0),
            ]
        };
        let alphas = editor.demo_alphas();
        let colours = super::demo_colours::colours(&mut self.colour_by, ui, editor, rows);
        let current = at(&editor.alpha());
        let samples: Vec<[f64; 2]> = editor.sample_alphas().iter().map(at).collect();
        let response = Plot::new("α map")
            .data_aspect(1.0)
            .x_axis_label(format!("α{}", cx + 1))
            .y_axis_label(format!("α{}", cy + 1))
            .show(ui, |pu| {
                if !samples.is_empty() {
                    pu.points(
                        Points::new("samples", samples)
                            .color(theme::SAMPLE)
                            .shape(MarkerShape::Cross)
                            .radius(3.0),
                    );
                }
                demo_points(
                    pu,
                    editor,
                    rows,
                    &alphas.iter().map(at).collect::<Vec<_>>(),
                    &colours,
                );
                pu.points(
                    Points::new("sliders' α", vec![current])
                        .color(theme::CURRENT)
                        .shape(MarkerShape::Diamond)
                        .radius(6.0),
                );
                (*pu.transform(), pu.response().clicked())
            });
        let (transform, clicked) = response.inner;
        self.map_transform = Some(transform);
        if clicked && let Some(pos) = ui.input(|i| i.pointer.interact_pos()) {
            let points: Vec<[f64; 2]> = alphas.iter().map(at).collect();
            let picked = nearest(&transform, &points, pos).filter(|&(_, d)| d <= PICK_RADIUS);
            actions.push(Action::SelectDemo(picked.map(|(i, _)| i)));
        }
    }

    /// The two components the α map shows, each a combo box (clamped to the components).
    fn map_axes_ui(&mut self, ui: &mut egui::Ui, nc: usize) {
        ui.horizontal(|ui| {
            ui.label("α map:");
            for (axis, value) in [("x", &mut self.map_axes.0), ("y", &mut self.map_axes.1)] {
                *value = (*value).min(nc.saturating_sub(1));
                egui::ComboBox::new(("α map axis", axis), format!("on {axis}"))
                    .selected_text(format!("α{}", *value + 1))
                    .show_ui(ui, |ui| {
                        for c in 0..nc {
                            ui.selectable_value(value, c, format!("α{}", c + 1));
                        }
                    });
            }
        });
    }
}

/// Each demonstration's α at `points` in the map in its colour (hollow when left out), ringed
/// when an outlier or selected.
fn demo_points(
    pu: &mut egui_plot::PlotUi<'_>,
    editor: &Editor,
    rows: &[Option<&DemoRow>],
    points: &[[f64; 2]],
    colours: &[(egui::Color32, bool)],
) {
    let selected = editor.selected_demo();
    for (i, &p) in points.iter().enumerate() {
        let (color, filled) = colours.get(i).copied().unwrap_or((theme::UNSCORED, false));
        let name = editor
            .dataset()
            .and_then(|d| d.demos().get(i))
            .map_or(String::new(), |d| d.name().to_string());
        pu.points(
            Points::new(name.clone(), vec![p])
                .color(color)
                .filled(filled)
                .radius(4.0),
        );
        if rows.get(i).copied().flatten().is_some_and(|r| r.outlier) {
            pu.points(
                Points::new(format!("{name} (outlier)"), vec![p])
                    .color(theme::OUTLIER)
                    .filled(false)
                    .radius(8.0),
            );
        }
        if selected == Some(i) {
            pu.points(
                Points::new(format!("{name} (selected)"), vec![p])
                    .color(theme::SELECTED)
                    .filled(false)
                    .radius(11.0),
            );
        }
    }
}

/// The point nearest to the screen position `pos`, with its distance in pixels.
fn nearest(
    transform: &PlotTransform,
    points: &[[f64; 2]],
    pos: egui::Pos2,
) -> Option<(usize, f32)> {
    points
        .iter()
        .enumerate()
        .map(|(i, &[x, y])| {
            (
                i,
                transform
                    .position_from_point(&PlotPoint::new(x, y))
                    .distance(pos),
            )
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// Progress of the held-out errors, or why there are no scores.
fn status_ui(ui: &mut egui::Ui, editor: &Editor) {
    let Some(job) = editor.inspection() else {
        return;
    };
    let used = editor.used().iter().filter(|&&u| u).count();
    ui.horizontal(|ui| {
        ui.label(format!(
            "{used} of {} demonstrations fitted, errors with {} principal movement(s).",
            editor.used().len(),
            job.components()
        ));
        if let Some(e) = editor.inspection_error() {
            ui.colored_label(theme::ERROR, e);
        } else if !job.is_done() {
            let (done, total) = (job.done_steps(), job.total_steps());
            ui.add(
                egui::ProgressBar::new(done as f32 / total.max(1) as f32)
                    .text(format!("held-out errors {done}/{total}"))
                    .desired_width(200.0),
            );
        } else if let Err(why) = job.scores() {
            ui.weak(format!("No outlier scores: {why}."));
        } else {
            let flagged = job.outliers();
            if flagged.is_empty() {
                ui.label("No demonstration stands out.");
            } else {
                ui.colored_label(
                    theme::OUTLIER,
                    format!("Flagged: {} (untick to fit without).", flagged.join(", ")),
                );
            }
        }
    });
}

/// The selected demonstration and what can be done with it.
fn selection_ui(ui: &mut egui::Ui, editor: &Editor, actions: &mut Vec<Action>) {
    let Some(i) = editor.selected_demo() else {
        ui.weak("Select a demonstration in the table or the α map to see it in the plots.");
        return;
    };
    let Some(demo) = editor.dataset().and_then(|d| d.demos().get(i)) else {
        return;
    };
    ui.horizontal(|ui| {
        ui.colored_label(theme::SELECTED, format!("Selected: {}", demo.name()));
        if ui
            .button("Set sliders to its α")
            .on_hover_text("the current trajectory becomes its reconstruction")
            .clicked()
        {
            actions.push(Action::SlidersToDemo(i));
        }
        if ui
            .button("Play on the arm")
            .on_hover_text("its recorded joints, at its own duration")
            .clicked()
        {
            actions.push(Action::ReplayDemo(i));
        }
    });
    ui.horizontal(|ui| {
        super::prediction::start_ui(ui, editor, i, actions);
        if ui.button("Clear selection").clicked() {
            actions.push(Action::SelectDemo(None));
        }
    });
}
