//! The faint layers of a joint plot — the demonstrations and the samples, hundreds of thin
//! lines — drawn as one prepared mesh per plot: tessellated once when their content, the plot's
//! bounds or its place on the screen change, and reused as it is (an `Arc`) every other frame.
//! The mesh is the one egui would have made of the same lines (same tessellator and options).

use std::cell::RefCell;
use std::ops::RangeInclusive;
use std::sync::Arc;

use eframe::egui::{self, Color32, Mesh, Shape, Stroke, epaint};
use egui_plot::{PlotBounds, PlotGeometry, PlotItem, PlotItemBase, PlotPoint, PlotTransform};

/// What a faint layer shows: a key that changes whenever its lines would.
#[derive(Debug, Clone, PartialEq)]
pub struct Content {
    /// Revision of what the lines come from (data and visibility, or the samples).
    pub revision: u64,
    pub dof: usize,
    /// The x axis' duration, seconds.
    pub duration: f64,
}

/// Where the mesh was made for: the plot's frame and bounds and the screen's pixel density.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Placement {
    frame: egui::Rect,
    bounds: PlotBounds,
    pixels_per_point: f32,
}

/// One layer's lines (plot coordinates) and, once drawn, their mesh.
#[derive(Debug, Default)]
pub struct Layer {
    content: Option<Content>,
    lines: Vec<Vec<PlotPoint>>,
    bounds: Option<PlotBounds>,
    mesh: Option<(Placement, Arc<Mesh>)>,
    /// How often the mesh was made (tests check that it is reused).
    pub tessellations: usize,
}

impl Layer {
    /// Keeps the lines while `content` is the same; otherwise takes new ones from `make`.
    pub fn update(&mut self, content: Content, make: impl FnOnce() -> Vec<Vec<PlotPoint>>) {
        if self.content.as_ref() == Some(&content) {
            return;
        }
        self.lines = make();
        let mut bounds = PlotBounds::NOTHING;
        for p in self.lines.iter().flatten() {
            bounds.extend_with(p);
        }
        self.bounds = bounds.is_valid().then_some(bounds);
        self.mesh = None;
        self.content = Some(content);
    }

    /// The lines as they are drawn (plot coordinates).
    pub fn lines(&self) -> &[Vec<PlotPoint>] {
        &self.lines
    }

    /// The mesh for this placement, made if the last one was for another.
    fn mesh(&mut self, ui: &egui::Ui, tr: &PlotTransform, stroke: Stroke) -> Arc<Mesh> {
        let placement = Placement {
            frame: *tr.frame(),
            bounds: *tr.bounds(),
            pixels_per_point: ui.ctx().pixels_per_point(),
        };
        if let Some((at, mesh)) = &self.mesh
            && *at == placement
        {
            return mesh.clone();
        }
        let options = ui.ctx().tessellation_options(|o| *o);
        let mut tessellator =
            epaint::Tessellator::new(placement.pixels_per_point, options, [1, 1], Vec::new());
        let mut mesh = Mesh::default();
        for line in &self.lines {
            let points: Vec<egui::Pos2> = line.iter().map(|p| tr.position_from_point(p)).collect();
            tessellator.tessellate_path(&epaint::PathShape::line(points, stroke), &mut mesh);
        }
        let mesh = Arc::new(mesh);
        self.mesh = Some((placement, mesh.clone()));
        self.tessellations += 1;
        mesh
    }
}

/// A faint layer as an egui_plot item: its bounds take part in the plot's auto-bounds, its
/// shape is the cached mesh; it is not hoverable (its lines have no names worth showing).
pub struct FaintItem<'a> {
    base: PlotItemBase,
    layer: &'a RefCell<Layer>,
    stroke: Stroke,
}

impl<'a> FaintItem<'a> {
    pub fn new(name: &str, layer: &'a RefCell<Layer>, color: Color32, width: f32) -> Self {
        Self {
            base: PlotItemBase::new(name.to_string()),
            layer,
            stroke: Stroke::new(width, color),
        }
    }
}

impl PlotItem for FaintItem<'_> {
    fn shapes(&self, ui: &egui::Ui, transform: &PlotTransform, shapes: &mut Vec<Shape>) {
        let mesh = self.layer.borrow_mut().mesh(ui, transform, self.stroke);
        shapes.push(Shape::Mesh(mesh));
    }

    fn initialize(&mut self, _x_range: RangeInclusive<f64>) {}

    fn allow_hover(&self) -> bool {
        false
    }

    fn color(&self) -> Color32 {
        self.stroke.color
    }

    fn geometry(&self) -> PlotGeometry<'_> {
        PlotGeometry::None
    }

    fn bounds(&self) -> PlotBounds {
        self.layer.borrow().bounds.unwrap_or(PlotBounds::NOTHING)
    }

    fn base(&self) -> &PlotItemBase {
        &self.base
    }

    fn base_mut(&mut self) -> &mut PlotItemBase {
        &mut self.base
    }
}
