//! The arm: the robot at the playback phase with the end-effector paths of the current trajectory
//! and of the samples and the task-space targets, in an orbit view (drag to turn, right- or
//! middle-drag to pan, scroll to zoom; drag the ring at the gripper to place a task-space via).

use eframe::egui;
use serde::{Deserialize, Serialize};

use crate::action::Action;
use crate::editor::Editor;
use crate::theme;
use crate::view3d::RobotPaint;
use crate::view3d::handle::{HandleDrag, ViewFrame, paint_context_target, paint_handle};
use crate::view3d::scene::scene_paths;
use primos_render::OrbitCamera;
use primos_render::geometry::robot_bounds;

/// The arm panel's own state: the camera (persisted; `None` until the user has a view of their
/// own, then the robot is framed) and a framing asked for.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct ArmPanel {
    pub camera: Option<OrbitCamera>,
    /// Bounds to frame on the next frame, once the view's aspect ratio is known.
    #[serde(skip)]
    frame_request: Option<([f64; 3], [f64; 3])>,
    /// Where the view was drawn last frame.
    #[serde(skip)]
    view: Option<ViewFrame>,
    /// The end-effector handle being dragged.
    #[serde(skip)]
    drag: Option<HandleDrag>,
}

impl ArmPanel {
    /// Frames the robot over the movement on the next frame: its current pose and eleven
    /// along the trajectory (a person walks out of a frame of one pose), ghosts included.
    pub fn frame(&mut self, editor: &Editor) {
        let robot = editor.robot();
        let n = robot.links.len().max(1);
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let along = (0..=10).map(|k| editor.figures_at(k as f64 / 10.0));
        for poses in std::iter::once(editor.figure_poses()).chain(along) {
            for links in poses.chunks(n) {
                let (l, h) = robot_bounds(robot, links);
                for k in 0..3 {
                    lo[k] = lo[k].min(l[k]);
                    hi[k] = hi[k].max(h[k]);
                }
            }
        }
        if lo[0].is_finite() {
            self.frame_request = Some((lo, hi));
        }
    }

    /// Where the view was drawn last frame (maps world points to the screen).
    pub fn view(&self) -> Option<&ViewFrame> {
        self.view.as_ref()
    }

    /// Whether the end-effector handle is being dragged.
    pub fn dragging_handle(&self) -> bool {
        self.drag.is_some()
    }

    /// The robot's name, how to steer the view, and *reset view*.
    /// `recording`: frames done and in all of a recording in progress.
    pub fn header_ui(
        &mut self,
        ui: &mut egui::Ui,
        editor: &Editor,
        recording: Option<(usize, usize)>,
        actions: &mut Vec<Action>,
    ) {
        ui.horizontal(|ui| {
            ui.strong(&editor.robot().name);
            ui.weak("drag: turn · right-drag: pan · scroll: zoom · drag the ring: place the gripper (Shift: depth)");
            if ui.small_button("reset view").clicked() {
                actions.push(Action::FrameCamera);
            }
        });
        if let Some((done, total)) = recording {
            ui.horizontal(|ui| {
                ui.add(
                    egui::ProgressBar::new(done as f32 / total.max(1) as f32)
                        .text(format!("recording {done}/{total} frames"))
                        .desired_width(220.0),
                );
                if ui.small_button("cancel").clicked() {
                    actions.push(Action::CancelRecording);
                }
            });
        }
    }

    /// The camera and aspect ratio (width / height) of the view as last drawn.
    pub fn camera_and_aspect(&self) -> (OrbitCamera, f32) {
        let aspect = self
            .view
            .map_or(4.0 / 3.0, |v| v.rect.width() / v.rect.height().max(1.0));
        (self.camera.unwrap_or_default(), aspect)
    }

    /// The 3D view in the space left.
    pub fn view_ui(
        &mut self,
        ui: &mut egui::Ui,
        editor: &Editor,
        actions: &mut Vec<Action>,
    ) -> egui::Response {
        let size = ui.available_size().max(egui::vec2(50.0, 50.0));
        let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
        let aspect = rect.width() / rect.height();
        let camera = self.camera.get_or_insert_with(OrbitCamera::default);
        if let Some((lo, hi)) = self.frame_request.take() {
            camera.frame_for_aspect(lo, hi, aspect);
        }
        let view = ViewFrame {
            rect,
            view_proj: camera.view_proj(aspect),
        };
        if response.drag_started_by(egui::PointerButton::Primary) {
            self.drag = ui
                .input(|i| i.pointer.press_origin())
                .and_then(|press| HandleDrag::start(&view, editor, press));
        }
        if response.drag_stopped() {
            self.drag = None;
        }
        let eye = nalgebra::Vector3::from(camera.eye()).map(f64::from);
        if let Some(drag) = self.drag.as_mut() {
            if let Some(pos) = ui.input(|i| i.pointer.latest_pos()) {
                let depth = ui.input(|i| i.modifiers.shift);
                drag.follow(&view, eye, pos, depth, actions);
            }
        } else if response.dragged_by(egui::PointerButton::Primary) {
            let d = response.drag_delta();
            camera.orbit(-d.x * 0.01, d.y * 0.01);
        }
        if response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
        {
            let d = response.drag_delta();
            camera.pan(d.x / rect.height(), d.y / rect.height());
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                camera.zoom((-scroll * 0.002).exp());
            }
        }
        ui.painter().rect_filled(rect, 4.0, theme::VIEW_BACKGROUND);
        let robot = editor.robot().clone();
        let poses = editor.figure_poses();
        RobotPaint {
            view_proj: view.view_proj,
            robot,
            poses,
            paths: scene_paths(editor),
        }
        .paint(ui, rect);
        let dragging = self.drag.map(|d| d.context);
        paint_handle(ui, &view, editor, dragging == Some(false));
        paint_context_target(ui, &view, editor, dragging == Some(true));
        self.view = Some(view);
        response
    }
}
