//! The end-effector handle of the 3D view: a ring where the gripper is at the playback phase.
//! Dragging it moves the task-space via-point at that phase in the plane facing the camera
//! (with Shift, toward or away from the camera), and the movement re-conditions live. Also the
//! task-space targets drawn in 3D: a cross at each target, a ring of its tolerance, and a line
//! to where the mean put the end effector when it falls short.

use eframe::egui;
use nalgebra::{Matrix4, Vector3};

use crate::action::Action;
use crate::editor::Editor;
use crate::theme;
use primos_render::Polyline;
use primos_render::camera::{project, unproject};

/// Pixels within which a press picks the handle.
pub const HANDLE_PIXELS: f32 = 12.0;
/// Half the size of a target's cross, metres.
const CROSS: f32 = 0.02;

/// Where the 3D view was drawn last frame: what maps world points to the screen and back.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewFrame {
    pub rect: egui::Rect,
    pub view_proj: Matrix4<f32>,
}

impl ViewFrame {
    /// The screen position and depth of a world point (`None` behind the eye).
    pub fn screen(&self, p: Vector3<f64>) -> Option<(egui::Pos2, f64)> {
        let [x, y, z] = project(&self.view_proj, p.into())?;
        let c = self.rect.center();
        Some((
            egui::pos2(
                c.x + (x * 0.5 * self.rect.width() as f64) as f32,
                c.y - (y * 0.5 * self.rect.height() as f64) as f32,
            ),
            z,
        ))
    }

    /// The world point under screen position `pos` at depth `z` (on the plane facing the
    /// camera through every point of that depth).
    pub fn world(&self, pos: egui::Pos2, z: f64) -> Option<Vector3<f64>> {
        let c = self.rect.center();
        let ndc = [
            ((pos.x - c.x) / (0.5 * self.rect.width())) as f64,
            (-(pos.y - c.y) / (0.5 * self.rect.height())) as f64,
            z,
        ];
        unproject(&self.view_proj, ndc).map(Vector3::from)
    }
}

/// A drag of the handle (or of the context's target) in progress.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandleDrag {
    /// The playback phase the drag started at: the via it places.
    pub phase: f64,
    /// The context's target is dragged (SPEC §13), not the end effector.
    pub context: bool,
    /// The target so far, world.
    pub target: Vector3<f64>,
    /// Pointer minus handle at the press (the handle does not jump to the pointer).
    pub grip: egui::Vec2,
    /// Where the pointer was last frame.
    pub last: egui::Pos2,
}

impl HandleDrag {
    /// Starts a drag when `press` is on the context's target, else on the handle.
    pub fn start(view: &ViewFrame, editor: &Editor, press: egui::Pos2) -> Option<Self> {
        let grab = |at: Vector3<f64>, context: bool| {
            let (screen, _) = view.screen(at)?;
            (screen.distance(press) <= HANDLE_PIXELS).then(|| Self {
                phase: editor.phase(),
                context,
                target: at,
                grip: press - screen,
                last: press,
            })
        };
        editor
            .context_target()
            .and_then(|at| grab(at, true))
            .or_else(|| grab(editor.handle_position()?, false))
    }

    /// Follows the pointer at `pos`: in the plane facing the camera, or with `depth` along the
    /// line of sight (up the screen: away). Asks for the via at the new target when it moved.
    pub fn follow(
        &mut self,
        view: &ViewFrame,
        eye: Vector3<f64>,
        pos: egui::Pos2,
        depth: bool,
        actions: &mut Vec<Action>,
    ) {
        if pos == self.last {
            return;
        }
        let moved = if depth {
            let sight = self.target - eye;
            let distance = sight.norm().max(1e-6);
            let dy = (pos.y - self.last.y) as f64;
            Some(self.target - sight / distance * (dy / view.rect.height() as f64) * distance)
        } else {
            view.screen(self.target)
                .and_then(|(_, z)| view.world(pos - self.grip, z))
        };
        self.last = pos;
        if let Some(target) = moved.filter(|t| t.iter().all(|x| x.is_finite())) {
            self.target = target;
            actions.push(match self.context {
                true => Action::MoveContextTarget(target.into()),
                false => Action::PlaceTaskVia {
                    phase: self.phase,
                    target: target.into(),
                },
            });
        }
    }
}

/// Paints the handle ring at the end effector (highlighted while dragged).
pub fn paint_handle(ui: &egui::Ui, view: &ViewFrame, editor: &Editor, dragging: bool) {
    let Some((at, _)) = editor.handle_position().and_then(|p| view.screen(p)) else {
        return;
    };
    if !view.rect.contains(at) {
        return;
    }
    let painter = ui.painter_at(view.rect);
    let width = if dragging { 3.0 } else { 2.0 };
    painter.circle_stroke(
        at,
        HANDLE_PIXELS * 0.7,
        egui::Stroke::new(width, theme::HANDLE),
    );
    painter.circle_filled(at, 2.5, theme::HANDLE);
}

/// Paints the context's target (SPEC §13), a disc the reach follows when dragged.
pub fn paint_context_target(ui: &egui::Ui, view: &ViewFrame, editor: &Editor, dragging: bool) {
    let Some((at, _)) = editor.context_target().and_then(|p| view.screen(p)) else {
        return;
    };
    if !view.rect.contains(at) {
        return;
    }
    let painter = ui.painter_at(view.rect);
    let color = theme::CONTEXT_TARGET;
    painter.circle_filled(at, HANDLE_PIXELS * 0.55, color.gamma_multiply(0.6));
    let width = if dragging { 3.0 } else { 2.0 };
    painter.circle_stroke(at, HANDLE_PIXELS * 0.8, egui::Stroke::new(width, color));
}

/// The task-space targets as 3D lines: a cross at each, a ring of radius its tolerance facing
/// up, and a line from where the mean put the end effector when it is not reached.
pub fn target_lines(editor: &Editor) -> Vec<Polyline> {
    let color = theme::task_target();
    let mut lines = Vec::new();
    for (i, v) in editor.task_vias().iter().enumerate() {
        let t = v.target.map(|x| x as f32);
        for axis in 0..3 {
            let (mut a, mut b) = (t, t);
            a[axis] -= CROSS;
            b[axis] += CROSS;
            lines.push(Polyline {
                points: vec![a.into(), b.into()],
                color,
            });
        }
        let r = v.tolerance() as f32;
        lines.push(Polyline {
            points: (0..=24)
                .map(|k| {
                    let a = k as f32 / 24.0 * std::f32::consts::TAU;
                    [t.x + r * a.cos(), t.y + r * a.sin(), t.z]
                })
                .collect(),
            color,
        });
        if let Some(o) = editor.task_outcomes().get(i).filter(|o| !o.reached) {
            lines.push(Polyline {
                points: vec![o.position.map(|x| x as f32).into(), t.into()],
                color: primos_theme::LIMIT.to_f32(),
            });
        }
    }
    lines
}
