//! Headless rendering: the robot renderer drawing into a texture that is read back as RGBA8
//! pixels and written as PNG (`primos render`, tests, the README screenshot).

use nalgebra::Isometry3;
use thiserror::Error;

use super::camera::OrbitCamera;
#[cfg(not(target_arch = "wasm32"))]
use super::geometry::robot_bounds;
use super::renderer::{DEPTH_FORMAT, Frame, Polyline, RobotRenderer};
use primos_robot::Robot;

/// Why a frame could not be rendered.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum RenderError {
    #[error(
        "no graphics adapter is available (install a Vulkan or OpenGL driver, e.g. Mesa's lavapipe): {0}"
    )]
    NoAdapter(String),
    #[error("the graphics device could not be opened: {0}")]
    Device(String),
    #[error("the image size {width}×{height} is not supported (1 to {max} pixels a side)")]
    BadSize { width: u32, height: u32, max: u32 },
    #[error("reading the frame back failed: {0}")]
    Readback(String),
    #[error("cannot write {file}: {reason}")]
    Write { file: String, reason: String },
    #[error("cannot encode the image: {0}")]
    Encode(String),
    #[error(
        "a recording of {seconds} s at {fps} fps would be more than {max} frames: record a shorter movement or fewer frames per second"
    )]
    TooManyFrames { seconds: f64, fps: f64, max: usize },
    #[error(
        "a recording of {frames} frames × {width}×{height} pixels is more than {max} pixels in all: use a smaller size or a shorter movement"
    )]
    TooManyPixels {
        frames: usize,
        width: u32,
        height: u32,
        max: u64,
    },
}

/// An RGBA8 image, rows top to bottom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

impl Image {
    /// The pixel at (x, y).
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = ((y * self.width + x) * 4) as usize;
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }

    /// Encodes as PNG.
    pub fn to_png(&self) -> Result<Vec<u8>, RenderError> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgba);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc
                .write_header()
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            w.write_image_data(&self.rgba)
                .map_err(|e| RenderError::Readback(e.to_string()))?;
        }
        Ok(out)
    }
}

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// Background colour (sRGB).
pub const BACKGROUND: [f64; 3] = [0.96, 0.96, 0.97];

/// A headless GPU device with the robot renderer.
pub struct Offscreen {
    device: wgpu::Device,
    queue: wgpu::Queue,
    renderer: RobotRenderer,
    sample_count: u32,
    adapter_name: String,
}

impl Offscreen {
    /// Opens the first adapter wgpu finds (honours `WGPU_BACKEND`), software ones included.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn new() -> Result<Self, RenderError> {
        // Vulkan first (lavapipe without a display), then whatever else exists, unless the user
        // chose with WGPU_BACKEND.
        let chosen = std::env::var_os("WGPU_BACKEND").is_some();
        let attempts: &[Option<wgpu::Backends>] = if chosen {
            &[None]
        } else {
            &[Some(wgpu::Backends::VULKAN), None]
        };
        let mut last_error = String::from("no backend tried");
        let mut found = None;
        for backends in attempts {
            let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
            if let Some(b) = backends {
                desc.backends = *b;
            }
            let instance = wgpu::Instance::new(desc);
            match pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::default(),
                force_fallback_adapter: false,
                compatible_surface: None,
                apply_limit_buckets: false,
            })) {
                Ok(a) => {
                    found = Some(a);
                    break;
                }
                Err(e) => last_error = e.to_string(),
            }
        }
        let adapter = found.ok_or(RenderError::NoAdapter(last_error))?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("primos offscreen"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device(e.to_string()))?;
        Ok(Self::with_device(&adapter, device, queue))
    }

    /// Renders on a device that is already open (the editor's, in a browser).
    pub fn with_device(adapter: &wgpu::Adapter, device: wgpu::Device, queue: wgpu::Queue) -> Self {
        let flags = adapter.get_texture_format_features(FORMAT).flags;
        let sample_count = if flags.sample_count_supported(4) {
            4
        } else {
            1
        };
        let renderer = RobotRenderer::new(&device, FORMAT, sample_count);
        let info = adapter.get_info();
        Self {
            device,
            queue,
            renderer,
            sample_count,
            adapter_name: format!("{} ({:?})", info.name, info.backend),
        }
    }

    /// The adapter in words.
    pub fn adapter_name(&self) -> &str {
        &self.adapter_name
    }

    /// MSAA samples in use.
    pub fn sample_count(&self) -> u32 {
        self.sample_count
    }

    /// Uploads a robot (once; later frames only change the pose).
    pub fn set_robot(&mut self, robot: &Robot) {
        self.renderer.set_robot(&self.device, robot);
    }

    /// Draws one frame of the current robot and waits for its pixels.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn render(
        &mut self,
        width: u32,
        height: u32,
        camera: &OrbitCamera,
        world_from_link: &[Isometry3<f64>],
        paths: &[Polyline],
    ) -> Result<Image, RenderError> {
        let pending = self.start_frame(width, height, camera, world_from_link, paths)?;
        self.wait()?;
        pending
            .try_take(&self.device)
            .unwrap_or_else(|| Err(RenderError::Readback("the frame never arrived".into())))
    }

    /// Blocks until the GPU has done all it was given (natively).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn wait(&self) -> Result<(), RenderError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| RenderError::Readback(e.to_string()))
    }

    /// The device it renders on.
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// Draws one frame of the current robot and asks for its pixels, which arrive later
    /// ([`PendingFrame::try_take`]): at once after [`Self::wait`] natively, at a later frame of
    /// the page in a browser (nothing blocks there).
    pub fn start_frame(
        &mut self,
        width: u32,
        height: u32,
        camera: &OrbitCamera,
        world_from_link: &[Isometry3<f64>],
        paths: &[Polyline],
    ) -> Result<PendingFrame, RenderError> {
        let max = self.device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::BadSize { width, height, max });
        }
        let targets = self.targets(width, height);
        self.renderer.prepare(
            &self.device,
            &self.queue,
            &Frame {
                view_proj: camera.view_proj(width as f32 / height as f32),
                world_from_link,
                paths,
            },
        );
        let mut encoder = self.device.create_command_encoder(&Default::default());
        self.draw(&mut encoder, &targets);
        let row = width * 4;
        let padded =
            row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let readback = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("primos readback"),
            size: (padded * height) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &targets.resolved,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(height),
                },
            },
            targets.size,
        );
        self.queue.submit([encoder.finish()]);
        let arrived = std::sync::Arc::new(std::sync::Mutex::new(None));
        let tell = arrived.clone();
        readback.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            if let Ok(mut a) = tell.lock() {
                *a = Some(r);
            }
        });
        Ok(PendingFrame {
            buffer: readback,
            width,
            height,
            padded,
            arrived,
        })
    }

    /// The textures of one frame: the resolved picture (copied out), the multisampled one
    /// when MSAA is on, and the depth buffer.
    fn targets(&self, width: u32, height: u32) -> FrameTargets {
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = |label, format, samples, usage| {
            self.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let resolved = texture(
            "primos frame",
            FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let msaa = (self.sample_count > 1).then(|| {
            texture(
                "primos msaa",
                FORMAT,
                self.sample_count,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
        });
        let depth = texture(
            "primos depth",
            DEPTH_FORMAT,
            self.sample_count,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        FrameTargets {
            size,
            resolved_view: resolved.create_view(&Default::default()),
            msaa_view: msaa.as_ref().map(|t| t.create_view(&Default::default())),
            depth_view: depth.create_view(&Default::default()),
            resolved,
        }
    }

    /// The render pass: cleared to the background (linear), the robot and its lines drawn.
    fn draw(&mut self, encoder: &mut wgpu::CommandEncoder, targets: &FrameTargets) {
        let (view, resolve_target) = match &targets.msaa_view {
            Some(m) => (m, Some(&targets.resolved_view)),
            None => (&targets.resolved_view, None),
        };
        let [r, g, b] = BACKGROUND.map(|c| {
            if c <= 0.04045 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            }
        });
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("primos offscreen"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a: 1.0 }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        self.renderer.paint(&mut pass);
    }
}

/// The textures one offscreen frame draws into.
struct FrameTargets {
    size: wgpu::Extent3d,
    resolved: wgpu::Texture,
    resolved_view: wgpu::TextureView,
    msaa_view: Option<wgpu::TextureView>,
    depth_view: wgpu::TextureView,
}

/// A frame on its way back from the GPU.
pub struct PendingFrame {
    buffer: wgpu::Buffer,
    width: u32,
    height: u32,
    /// Bytes per row in the buffer (aligned for the copy).
    padded: u32,
    arrived: std::sync::Arc<std::sync::Mutex<Option<Result<(), wgpu::BufferAsyncError>>>>,
}

impl PendingFrame {
    /// The frame's pixels once they are back; `None` while they are not yet.
    pub fn try_take(&self, device: &wgpu::Device) -> Option<Result<Image, RenderError>> {
        // let the device finish what it can without blocking (a browser does it between frames)
        let _ = device.poll(wgpu::PollType::Poll);
        let mapped = match self.arrived.lock() {
            Ok(mut a) => a.take()?,
            Err(_) => {
                return Some(Err(RenderError::Readback(
                    "the readback state broke".into(),
                )));
            }
        };
        Some(
            mapped
                .map_err(|e| RenderError::Readback(e.to_string()))
                .and_then(|()| self.read()),
        )
    }

    fn read(&self) -> Result<Image, RenderError> {
        let (width, height, padded) = (self.width, self.height, self.padded);
        let row = width * 4;
        let slice = self.buffer.slice(..);
        let data = slice
            .get_mapped_range()
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mut rgba = Vec::with_capacity((row * height) as usize);
        for y in 0..height {
            let start = (y * padded) as usize;
            rgba.extend_from_slice(&data[start..start + row as usize]);
        }
        drop(data);
        self.buffer.unmap();
        Ok(Image {
            width,
            height,
            rgba,
        })
    }
}

/// One frame of a robot at joint values `q`, camera framing the posed robot.
#[cfg(not(target_arch = "wasm32"))]
pub fn render_robot(
    robot: &Robot,
    q: &[f64],
    width: u32,
    height: u32,
) -> Result<Image, RenderError> {
    let mut off = Offscreen::new()?;
    off.set_robot(robot);
    let poses = robot.forward(q);
    let (lo, hi) = robot_bounds(robot, &poses);
    let camera = OrbitCamera::framing(lo, hi);
    off.render(width, height, &camera, &poses, &[])
}
