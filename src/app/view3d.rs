//! The 3D view inside egui: an `egui_wgpu` paint callback (the pattern of egui's `custom3d_wgpu`
//! demo) that hands the frame to the shared [`RobotRenderer`], kept in the callback resources.

use std::sync::Arc;

use eframe::egui;
use eframe::egui_wgpu::{self, wgpu};
use nalgebra::{Isometry3, Matrix4};

use crate::render::{Frame, OrbitCamera, Polyline, RobotRenderer};
use crate::robot::Robot;

/// The renderer and which robot generation it holds.
pub struct ViewResources {
    renderer: RobotRenderer,
    generation: u64,
}

/// Creates the renderer once, for the target format and sample count of eframe's render pass.
pub fn install(render_state: &egui_wgpu::RenderState, sample_count: u32) {
    let renderer = RobotRenderer::new(
        &render_state.device,
        render_state.target_format,
        sample_count,
    );
    render_state
        .renderer
        .write()
        .callback_resources
        .insert(ViewResources {
            renderer,
            generation: u64::MAX,
        });
}

/// What one frame of the 3D view draws.
struct RobotPaint {
    robot: Arc<Robot>,
    generation: u64,
    view_proj: Matrix4<f32>,
    poses: Vec<Isometry3<f64>>,
    paths: Vec<Polyline>,
}

impl egui_wgpu::CallbackTrait for RobotPaint {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        if let Some(res) = resources.get_mut::<ViewResources>() {
            if res.generation != self.generation {
                res.renderer.set_robot(device, &self.robot);
                res.generation = self.generation;
            }
            res.renderer.prepare(
                device,
                queue,
                &Frame {
                    view_proj: self.view_proj,
                    world_from_link: &self.poses,
                    paths: &self.paths,
                },
            );
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        if let Some(res) = resources.get::<ViewResources>() {
            res.renderer.paint(pass);
        }
    }
}

/// The orbit view: drag to turn, right- or middle-drag to pan, scroll to zoom.
pub struct RobotView {
    pub robot: Arc<Robot>,
    pub generation: u64,
    pub camera: OrbitCamera,
    /// Bounds to frame on the next frame, once the view's aspect ratio is known.
    pub frame_request: Option<([f64; 3], [f64; 3])>,
}

impl RobotView {
    pub fn new(robot: Arc<Robot>, camera: OrbitCamera) -> Self {
        Self {
            robot,
            generation: 0,
            camera,
            frame_request: None,
        }
    }

    /// Swaps the robot (the renderer re-uploads it on the next frame).
    pub fn set_robot(&mut self, robot: Arc<Robot>) {
        self.robot = robot;
        self.generation += 1;
    }

    /// Draws the robot at `q` with the paths into the available space.
    pub fn ui(&mut self, ui: &mut egui::Ui, q: &[f64], paths: Vec<Polyline>) -> egui::Response {
        let size = ui.available_size().max(egui::vec2(50.0, 50.0));
        let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
        if let Some((lo, hi)) = self.frame_request.take() {
            self.camera
                .frame_for_aspect(lo, hi, rect.width() / rect.height());
        }
        if response.dragged_by(egui::PointerButton::Primary) {
            let d = response.drag_delta();
            self.camera.orbit(-d.x * 0.01, d.y * 0.01);
        }
        if response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
        {
            let d = response.drag_delta();
            self.camera.pan(d.x / rect.height(), d.y / rect.height());
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.camera.zoom((-scroll * 0.002).exp());
            }
        }
        ui.painter()
            .rect_filled(rect, 4.0, egui::Color32::from_rgb(245, 245, 247));
        let poses = self.robot.forward(q);
        let callback = RobotPaint {
            robot: self.robot.clone(),
            generation: self.generation,
            view_proj: self.camera.view_proj(rect.width() / rect.height()),
            poses,
            paths,
        };
        ui.painter()
            .add(egui_wgpu::Callback::new_paint_callback(rect, callback));
        response
    }
}
