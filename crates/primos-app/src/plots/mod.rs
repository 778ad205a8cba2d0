//! The joint plots: one per chosen DoF, sharing the time axis. This file is the interaction —
//! a click adds a via-point at that (time, value), a drag moves the via under the pointer —
//! while `layers` draws and `series` holds the helpers.

pub mod faint;
pub mod layers;
pub mod limits;
pub mod series;
pub mod spread;

use std::cell::RefCell;

use eframe::egui;
use egui_plot::{Plot, PlotTransform};
use serde::{Deserialize, Serialize};

use crate::action::Action;
use crate::editor::Editor;
use faint::{Content, Layer};
use layers::{Layers, demo_lines, sample_lines};

/// Pixels within which a press picks a via-point.
const HIT_PIXELS: f32 = 10.0;

/// What the plots draw (persisted; set in the α and playback panels).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PlotOptions {
    /// One flag per DoF.
    pub shown_joints: Vec<bool>,
    pub show_band: bool,
    pub show_promp_band: bool,
    pub show_demos: bool,
    /// Above [`spread::SPREAD_ABOVE`] visible demonstrations, draw their spread instead.
    pub spread: bool,
}

impl Default for PlotOptions {
    fn default() -> Self {
        Self {
            shown_joints: Vec::new(),
            show_band: true,
            show_promp_band: false,
            show_demos: true,
            spread: true,
        }
    }
}

impl PlotOptions {
    /// A joint selection for `dofs` DoFs, unless the one there fits: a robot arm shows every
    /// joint, motion capture (62 channels) the first six.
    pub fn fit_joints(&mut self, dofs: usize) {
        if self.shown_joints.len() != dofs {
            let shown = if dofs <= 8 { dofs } else { 6 };
            self.shown_joints = (0..dofs).map(|i| i < shown).collect();
        }
    }
}

/// The plots' own state: the via being dragged, where each plot was drawn, and which data
/// their bounds belong to.
#[derive(Debug, Default)]
pub struct JointPlots {
    dragging_via: Option<usize>,
    /// Where the pointer was when the dragged via was last moved.
    drag_pos: Option<egui::Pos2>,
    /// Screen transform of each joint plot drawn in the last frame (DoF, transform).
    frames: Vec<(usize, PlotTransform)>,
    /// The DoFs whose plot drew the selected demonstration in the last frame.
    selection_drawn: Vec<usize>,
    /// The DoFs whose plot shaded values outside the joint's range in the last frame.
    shaded: Vec<usize>,
    /// Counts loads of data: a new count gives the plots fresh bounds.
    generation: u64,
    /// Per DoF, the prepared demonstrations and samples.
    faint: Vec<FaintLayers>,
}

/// A plot's faint layers.
#[derive(Debug, Default)]
pub struct FaintLayers {
    pub demos: RefCell<Layer>,
    pub samples: RefCell<Layer>,
    pub spread: spread::Spread,
}

impl PlotOptions {
    /// Whether the plots draw the demonstrations' spread rather than each of them.
    pub fn draws_spread(&self, editor: &Editor) -> bool {
        self.spread && editor.visible().iter().filter(|v| **v).count() > spread::SPREAD_ABOVE
    }
}

/// What the pointer did in one plot this frame.
struct PlotInput {
    transform: PlotTransform,
    pointer: Option<egui_plot::PlotPoint>,
    clicked: bool,
    drag_started: bool,
    dragged: bool,
    drag_stopped: bool,
    /// The selected demonstration was drawn.
    selection_drawn: bool,
}

impl JointPlots {
    /// Where each plot was drawn last frame: lets tests and tools click at a (time, value).
    pub fn frames(&self) -> &[(usize, PlotTransform)] {
        &self.frames
    }

    /// The DoFs whose plot drew the selected demonstration (and its reconstruction) last frame.
    pub fn selection_drawn(&self) -> &[usize] {
        &self.selection_drawn
    }

    /// The DoFs whose plot shaded values outside the joint's range last frame.
    pub fn shaded(&self) -> &[usize] {
        &self.shaded
    }

    /// New data: plots start with fresh bounds, no via is being dragged.
    pub fn data_loaded(&mut self) {
        self.generation += 1;
        self.dragging_via = None;
        self.faint.clear();
    }

    /// The faint layers of DoF `dof`'s plot, once it has been drawn.
    pub fn faint(&self, dof: usize) -> Option<&FaintLayers> {
        self.faint.get(dof)
    }

    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        editor: &Editor,
        options: &PlotOptions,
        actions: &mut Vec<Action>,
    ) {
        let shown: Vec<usize> = (0..editor.dofs())
            .filter(|&i| options.shown_joints.get(i).copied().unwrap_or(false))
            .collect();
        if shown.is_empty() {
            ui.weak("no joint selected: pick some below");
            return;
        }
        let previous = std::mem::take(&mut self.frames);
        self.selection_drawn.clear();
        self.shaded.clear();
        let height = (ui.available_height() / shown.len() as f32 - 6.0).max(60.0);
        let t = editor.times();
        let scale = editor.duration() / t.last().copied().unwrap_or(1.0).max(1e-9);
        let xs: Vec<f64> = t.iter().map(|x| x * scale).collect();
        let press = ui.input(|i| i.pointer.press_origin());
        let as_spread = options.show_demos && options.draws_spread(editor);
        let mut faint = std::mem::take(&mut self.faint);
        faint.resize_with(editor.dofs(), FaintLayers::default);
        egui::ScrollArea::vertical().show(ui, |ui| {
            for &dof in &shown {
                // a plot scrolled out of sight only takes its place
                let place = egui::Rect::from_min_size(
                    ui.cursor().min,
                    egui::vec2(ui.available_width(), height),
                );
                if !ui.is_rect_visible(place) {
                    ui.allocate_space(place.size());
                    continue;
                }
                let content = |revision| Content {
                    revision,
                    dof,
                    duration: editor.duration(),
                };
                if as_spread {
                    faint[dof]
                        .spread
                        .update(content(editor.demos_revision()), editor);
                }
                let layers_of = &faint[dof];
                if options.show_demos && !as_spread {
                    layers_of
                        .demos
                        .borrow_mut()
                        .update(content(editor.demos_revision()), || demo_lines(editor, dof));
                }
                layers_of
                    .samples
                    .borrow_mut()
                    .update(content(editor.samples_revision()), || {
                        sample_lines(editor, dof, &xs)
                    });
                let press_on_via = previous
                    .iter()
                    .find(|(d, _)| *d == dof)
                    .zip(press)
                    .is_some_and(|((_, tr), pos)| via_at(editor, dof, tr, pos).is_some());
                let layers = Layers {
                    editor,
                    options,
                    dof,
                    xs: &xs,
                    demos: &layers_of.demos,
                    samples: &layers_of.samples,
                    spread: as_spread.then_some(&layers_of.spread),
                };
                let input = Plot::new(("joint plot", dof, self.generation))
                    .height(height)
                    .y_axis_label(editor.dof_names()[dof].clone())
                    .link_axis(egui::Id::unique("joint plots"), [true, false])
                    .link_cursor(egui::Id::unique("joint plots"), [true, false])
                    .allow_drag(self.dragging_via.is_none() && !press_on_via)
                    .show(ui, |pu| {
                        let selection_drawn = layers.draw(pu);
                        PlotInput {
                            selection_drawn,
                            transform: *pu.transform(),
                            pointer: pu.pointer_coordinate(),
                            clicked: pu.response().clicked(),
                            drag_started: pu.response().drag_started(),
                            dragged: pu.response().dragged(),
                            drag_stopped: pu.response().drag_stopped(),
                        }
                    })
                    .inner;
                self.interact(ui, editor, dof, &input, actions);
                if limits::shade_outside_range(ui, editor, dof, &input.transform) > 0 {
                    self.shaded.push(dof);
                }
                self.frames.push((dof, input.transform));
                if input.selection_drawn {
                    self.selection_drawn.push(dof);
                }
            }
        });
        self.faint = faint;
    }

    /// Turns a plot's pointer input into via-point actions.
    fn interact(
        &mut self,
        ui: &egui::Ui,
        editor: &Editor,
        dof: usize,
        input: &PlotInput,
        actions: &mut Vec<Action>,
    ) {
        if input.drag_stopped {
            self.dragging_via = None;
            self.drag_pos = None;
        }
        let Some(p) = input.pointer else { return };
        let phase = (p.x / editor.duration()).clamp(0.0, 1.0);
        let tr = &input.transform;
        if input.drag_started {
            self.dragging_via = ui
                .input(|i| i.pointer.press_origin())
                .and_then(|pos| via_at(editor, dof, tr, pos));
        }
        // a held pointer that has not moved on the screen asks for nothing (the frame can
        // settle; the plot's bounds follow a moved via, which would otherwise move it again)
        let pos = ui.input(|i| i.pointer.latest_pos());
        if input.dragged
            && pos != self.drag_pos
            && let (Some(index), Some(at)) = (self.dragging_via, pos)
        {
            self.drag_pos = pos;
            // where the pointer is now, in this frame's plot coordinates
            let target = tr.value_from_position(at);
            actions.push(Action::MoveVia {
                index,
                phase: (target.x / editor.duration()).clamp(0.0, 1.0),
                value: target.y,
            });
        }
        let near = ui
            .input(|i| i.pointer.latest_pos())
            .and_then(|pos| via_at(editor, dof, tr, pos));
        if input.clicked && near.is_none() {
            actions.push(Action::AddVia {
                dof,
                phase,
                value: p.y,
            });
        }
    }
}

/// The via-point of DoF `dof` drawn within a few pixels of `pos`, if any.
fn via_at(editor: &Editor, dof: usize, tr: &PlotTransform, pos: egui::Pos2) -> Option<usize> {
    editor.vias().iter().position(|v| {
        v.values.iter().any(|(d, y)| {
            let at = egui_plot::PlotPoint::new(v.phase * editor.duration(), *y);
            *d == dof && tr.position_from_point(&at).distance(pos) < HIT_PIXELS
        })
    })
}
