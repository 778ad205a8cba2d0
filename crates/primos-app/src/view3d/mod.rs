//! The 3D view inside egui: an `egui_wgpu` paint callback (the pattern of egui's `custom3d_wgpu`
//! demo) that hands the frame to the shared [`RobotRenderer`], kept in the callback resources.

pub mod handle;
pub mod scene;

use std::sync::Arc;

use eframe::egui;
use eframe::egui_wgpu::{self, wgpu};
use nalgebra::{Isometry3, Matrix4};

use primos_render::{Frame, Polyline, RobotRenderer};
use primos_robot::Robot;

/// The renderer and the robot whose buffers it holds (kept alive, so a new robot is never
/// mistaken for it).
pub struct ViewResources {
    renderer: RobotRenderer,
    robot: Option<Arc<Robot>>,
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
            robot: None,
        });
}

/// What one frame of the 3D view draws.
pub struct RobotPaint {
    pub robot: Arc<Robot>,
    pub view_proj: Matrix4<f32>,
    pub poses: Vec<Isometry3<f64>>,
    pub paths: Vec<Polyline>,
}

impl RobotPaint {
    /// Adds the paint callback for `rect`.
    pub fn paint(self, ui: &egui::Ui, rect: egui::Rect) {
        ui.painter()
            .add(egui_wgpu::Callback::new_paint_callback(rect, self));
    }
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
            if !res
                .robot
                .as_ref()
                .is_some_and(|r| Arc::ptr_eq(r, &self.robot))
            {
                res.renderer.set_robot(device, &self.robot);
                res.robot = Some(self.robot.clone());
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
