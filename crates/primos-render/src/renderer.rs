//! The robot renderer: one wgpu pipeline for lit meshes and one for lines (ground grid and 3D
//! paths), a depth buffer and MSAA. GPU buffers are built once per robot; a new pose only
//! rewrites the uniform and instance buffers. The same object draws offscreen (CLI, tests) and
//! inside egui through a paint callback.

use bytemuck::{Pod, Zeroable};
use nalgebra::{Isometry3, Matrix4};
use wgpu::util::DeviceExt;

use super::geometry::shape_mesh;
use primos_robot::{Robot, Shape, TriMesh, model::DEFAULT_COLOR};

/// Depth buffer format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    light1: [f32; 4],
    light2: [f32; 4],
    ambient: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct MeshVertex {
    position: [f32; 3],
    normal: [f32; 3],
    color: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Instance {
    model: [[f32; 4]; 4],
    tint: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct LineVertex {
    position: [f32; 3],
    color: [f32; 4],
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    count: u32,
}

/// One visual to draw: which mesh, on which link, where on the link, in what colour.
struct Draw {
    mesh: usize,
    link: usize,
    link_from_visual: Isometry3<f64>,
    tint: [f32; 4],
}

/// A polyline in world coordinates with an sRGB colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Polyline {
    pub points: Vec<[f32; 3]>,
    pub color: [f32; 4],
}

/// What changes from frame to frame.
pub struct Frame<'a> {
    pub view_proj: Matrix4<f32>,
    /// The robot's link poses; several figures' one after another (a multiple of the links):
    /// the first drawn as it is, the others as pale ghosts (a principal movement's ω̄ ± Ω_c
    /// beside the mean, SPEC §12).
    pub world_from_link: &'a [Isometry3<f64>],
    pub paths: &'a [Polyline],
}

fn srgb_to_linear(c: [f32; 4]) -> [f32; 4] {
    let f = |x: f32| {
        if x <= 0.04045 {
            x / 12.92
        } else {
            ((x + 0.055) / 1.055).powf(2.4)
        }
    };
    [f(c[0]), f(c[1]), f(c[2]), c[3]]
}

/// The pipelines, the robot's GPU meshes and the per-frame buffers.
pub struct RobotRenderer {
    mesh_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    meshes: Vec<GpuMesh>,
    draws: Vec<Draw>,
    instances: wgpu::Buffer,
    instance_data: Vec<Instance>,
    /// Instances the buffer holds, and the figures drawn this frame.
    instance_capacity: usize,
    figures: usize,
    link_count: usize,
    grid: wgpu::Buffer,
    grid_count: u32,
    paths: wgpu::Buffer,
    path_capacity: u64,
    path_count: u32,
    line_scratch: Vec<LineVertex>,
}

impl RobotRenderer {
    /// Pipelines for a colour target format and sample count (1 = no MSAA).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, sample_count: u32) -> Self {
        let (bgl, globals, bind_group) = globals_binding(device);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("primos"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let target = Target {
            format,
            sample_count,
        };
        let empty = |label| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let mut r = Self {
            mesh_pipeline: mesh_pipeline(device, &layout, target),
            line_pipeline: line_pipeline(device, &layout, target),
            globals,
            bind_group,
            meshes: Vec::new(),
            draws: Vec::new(),
            instances: empty("primos instances"),
            instance_data: Vec::new(),
            instance_capacity: 0,
            figures: 1,
            link_count: 0,
            grid: empty("primos grid"),
            grid_count: 0,
            paths: empty("primos paths"),
            path_capacity: 64,
            path_count: 0,
            line_scratch: Vec::new(),
        };
        r.set_grid(device, 1.0, 0.1);
        r
    }

    /// A ground grid of half-size `extent` metres with lines every `step` metres.
    pub fn set_grid(&mut self, device: &wgpu::Device, extent: f32, step: f32) {
        let n = (extent / step).round().max(1.0) as i32;
        let mut v = Vec::new();
        for i in -n..=n {
            let x = i as f32 * step;
            let c = if i == 0 {
                [0.35, 0.35, 0.4, 1.0]
            } else {
                [0.6, 0.6, 0.65, 1.0]
            };
            let c = srgb_to_linear(c);
            v.push(LineVertex {
                position: [x, -extent, 0.0],
                color: c,
            });
            v.push(LineVertex {
                position: [x, extent, 0.0],
                color: c,
            });
            v.push(LineVertex {
                position: [-extent, x, 0.0],
                color: c,
            });
            v.push(LineVertex {
                position: [extent, x, 0.0],
                color: c,
            });
        }
        self.grid = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("primos grid"),
            contents: bytemuck::cast_slice(&v),
            usage: wgpu::BufferUsages::VERTEX,
        });
        self.grid_count = v.len() as u32;
    }

    /// Uploads every visual of a robot once (meshes with 32-bit indices).
    pub fn set_robot(&mut self, device: &wgpu::Device, robot: &Robot) {
        self.meshes.clear();
        self.draws.clear();
        // meshes shared by several visuals (the same file) are uploaded once per colouring
        let mut uploaded: Vec<(*const TriMesh, bool, usize)> = Vec::new();
        for (li, link) in robot.links.iter().enumerate() {
            for v in &link.visuals {
                let Some(mesh) = shape_mesh(&v.shape) else {
                    continue;
                };
                let own_colors = mesh.colors.is_some() && v.color.is_none();
                // only mesh files live in the robot (primitives are built here, so their
                // addresses are not stable keys)
                let key =
                    matches!(v.shape, Shape::Mesh { .. }).then(|| std::sync::Arc::as_ptr(&mesh));
                let found = key.and_then(|k| {
                    uploaded
                        .iter()
                        .find(|(p, c, _)| *p == k && *c == own_colors)
                });
                let idx = match found {
                    Some(&(_, _, i)) => i,
                    None => {
                        self.meshes.push(upload(device, &mesh, own_colors));
                        if let Some(k) = key {
                            uploaded.push((k, own_colors, self.meshes.len() - 1));
                        }
                        self.meshes.len() - 1
                    }
                };
                let tint = v.color.map_or(
                    if mesh.colors.is_some() {
                        [1.0; 4]
                    } else {
                        DEFAULT_COLOR
                    },
                    srgb_to_linear,
                );
                self.draws.push(Draw {
                    mesh: idx,
                    link: li,
                    link_from_visual: v.link_from_visual,
                    tint,
                });
            }
        }
        self.link_count = robot.links.len();
        // a person walks: a ground of 8 m × 8 m under a skeleton, 2 m × 2 m under an arm
        if robot.root_translation_joints().is_empty() {
            self.set_grid(device, 1.0, 0.1);
        } else {
            self.set_grid(device, 4.0, 0.25);
        }
        self.instance_data = vec![Instance::zeroed(); self.draws.len()];
        self.instance_capacity = self.draws.len().max(1);
        self.instances = instance_buffer(device, self.instance_capacity);
    }

    /// Number of visuals that will be drawn.
    pub fn draw_count(&self) -> usize {
        self.draws.len()
    }

    /// Writes the frame's uniforms, instance transforms and paths. Allocates only when the
    /// paths outgrow their buffer.
    pub fn prepare(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, frame: &Frame<'_>) {
        let g = Globals {
            view_proj: frame.view_proj.into(),
            light1: [-0.4, -0.3, -0.85, 0.65],
            light2: [0.6, 0.5, 0.2, 0.3],
            ambient: [0.3, 0.0, 0.0, 0.0],
        };
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&g));
        self.figures = frame
            .world_from_link
            .len()
            .checked_div(self.link_count)
            .map_or(1, |f| f.clamp(1, MAX_FIGURES));
        let n = self.draws.len();
        self.instance_data
            .resize(n * self.figures, Instance::zeroed());
        if self.instance_data.len() > self.instance_capacity {
            self.instance_capacity = self.instance_data.len();
            self.instances = instance_buffer(device, self.instance_capacity);
        }
        for (k, inst) in self.instance_data.iter_mut().enumerate() {
            let (figure, d) = (k / n.max(1), &self.draws[k % n.max(1)]);
            let pose = frame
                .world_from_link
                .get(figure * self.link_count + d.link)
                .copied()
                .unwrap_or_else(Isometry3::identity);
            let m: Matrix4<f32> = (pose * d.link_from_visual).to_homogeneous().cast::<f32>();
            inst.model = m.into();
            inst.tint = if figure == 0 { d.tint } else { ghost(d.tint) };
        }
        if !self.instance_data.is_empty() {
            queue.write_buffer(
                &self.instances,
                0,
                bytemuck::cast_slice(&self.instance_data),
            );
        }
        self.line_scratch.clear();
        for p in frame.paths {
            let c = srgb_to_linear(p.color);
            for w in p.points.windows(2) {
                self.line_scratch.push(LineVertex {
                    position: w[0],
                    color: c,
                });
                self.line_scratch.push(LineVertex {
                    position: w[1],
                    color: c,
                });
            }
        }
        let bytes = (self.line_scratch.len() * std::mem::size_of::<LineVertex>()) as u64;
        if bytes > self.path_capacity {
            self.path_capacity = bytes.next_power_of_two();
            self.paths = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("primos paths"),
                size: self.path_capacity,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
        }
        if bytes > 0 {
            queue.write_buffer(&self.paths, 0, bytemuck::cast_slice(&self.line_scratch));
        }
        self.path_count = self.line_scratch.len() as u32;
    }

    /// Records the draws into a render pass that has a depth attachment.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_pipeline(&self.line_pipeline);
        pass.set_vertex_buffer(0, self.grid.slice(..));
        pass.draw(0..self.grid_count, 0..1);
        pass.set_pipeline(&self.mesh_pipeline);
        pass.set_vertex_buffer(1, self.instances.slice(..));
        let n = self.draws.len();
        for (i, d) in self.draws.iter().enumerate() {
            let m = &self.meshes[d.mesh];
            pass.set_vertex_buffer(0, m.vertices.slice(..));
            pass.set_index_buffer(m.indices.slice(..), wgpu::IndexFormat::Uint32);
            for figure in 0..self.figures {
                let k = (figure * n + i) as u32;
                pass.draw_indexed(0..m.count, 0, k..k + 1);
            }
        }
        if self.path_count > 0 {
            pass.set_pipeline(&self.line_pipeline);
            pass.set_vertex_buffer(0, self.paths.slice(..));
            pass.draw(0..self.path_count, 0..1);
        }
    }
}

/// The most figures one frame draws (the robot and its ghosts).
pub const MAX_FIGURES: usize = 8;

/// A ghost's tint: the colour faded most of the way to white (linear light).
fn ghost(tint: [f32; 4]) -> [f32; 4] {
    let f = |c: f32| c + (1.0 - c) * 0.6;
    [f(tint[0]), f(tint[1]), f(tint[2]), tint[3]]
}

fn instance_buffer(device: &wgpu::Device, count: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("primos instances"),
        size: (count.max(1) * std::mem::size_of::<Instance>()) as u64,
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

fn upload(device: &wgpu::Device, mesh: &TriMesh, own_colors: bool) -> GpuMesh {
    let white = [1.0f32; 4];
    let vertices: Vec<MeshVertex> = (0..mesh.positions.len())
        .map(|i| MeshVertex {
            position: mesh.positions[i],
            normal: mesh.normals.get(i).copied().unwrap_or([0.0, 0.0, 1.0]),
            color: if own_colors {
                mesh.colors
                    .as_ref()
                    .and_then(|c| c.get(i))
                    .copied()
                    .map_or(white, srgb_to_linear)
            } else {
                white
            },
        })
        .collect();
    GpuMesh {
        vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("primos mesh vertices"),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        }),
        indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("primos mesh indices"),
            contents: bytemuck::cast_slice(&mesh.indices),
            usage: wgpu::BufferUsages::INDEX,
        }),
        count: mesh.indices.len() as u32,
    }
}

/// The colour target the pipelines draw into.
#[derive(Clone, Copy)]
struct Target {
    format: wgpu::TextureFormat,
    sample_count: u32,
}

impl Target {
    fn multisample(self) -> wgpu::MultisampleState {
        wgpu::MultisampleState {
            count: self.sample_count,
            mask: !0,
            alpha_to_coverage_enabled: false,
        }
    }

    fn color(self) -> [Option<wgpu::ColorTargetState>; 1] {
        [Some(wgpu::ColorTargetState {
            format: self.format,
            blend: Some(wgpu::BlendState::ALPHA_BLENDING),
            write_mask: wgpu::ColorWrites::ALL,
        })]
    }
}

/// The depth test; meshes write depth, lines only test against it.
fn depth(write: bool) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(write),
        depth_compare: Some(wgpu::CompareFunction::LessEqual),
        stencil: wgpu::StencilState::default(),
        bias: wgpu::DepthBiasState::default(),
    }
}

/// The uniforms every pipeline reads ([`Globals`]): their layout, buffer and bind group.
fn globals_binding(
    device: &wgpu::Device,
) -> (wgpu::BindGroupLayout, wgpu::Buffer, wgpu::BindGroup) {
    let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("primos globals"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    });
    let globals = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("primos globals"),
        size: std::mem::size_of::<Globals>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("primos globals"),
        layout: &bgl,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: globals.as_entire_binding(),
        }],
    });
    (bgl, globals, bind_group)
}

/// What differs between the two pipelines: their shader, vertex buffers, primitives and
/// whether they write depth.
struct PipelineSpec<'a> {
    label: &'static str,
    shader_label: &'static str,
    shader: &'static str,
    buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    primitive: wgpu::PrimitiveState,
    depth_write: bool,
}

/// A render pipeline of `spec` into `target`, with the globals' `layout`.
fn pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    target: Target,
    spec: PipelineSpec<'_>,
) -> wgpu::RenderPipeline {
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(spec.shader_label),
        source: wgpu::ShaderSource::Wgsl(spec.shader.into()),
    });
    let color = target.color();
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(spec.label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: &shader,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: spec.buffers,
        },
        primitive: spec.primitive,
        depth_stencil: Some(depth(spec.depth_write)),
        multisample: target.multisample(),
        fragment: Some(wgpu::FragmentState {
            module: &shader,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &color,
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// The lit, instanced triangle meshes of the links (`shaders/robot.wgsl`).
fn mesh_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    target: Target,
) -> wgpu::RenderPipeline {
    let mesh_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4];
    let inst_attrs = wgpu::vertex_attr_array![3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4, 7 => Float32x4];
    let buffers = [
        Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<MeshVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &mesh_attrs,
        }),
        Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Instance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &inst_attrs,
        }),
    ];
    let spec = PipelineSpec {
        label: "primos meshes",
        shader_label: "robot.wgsl",
        shader: include_str!("../../../shaders/robot.wgsl"),
        buffers: &buffers,
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            cull_mode: None,
            ..Default::default()
        },
        depth_write: true,
    };
    pipeline(device, layout, target, spec)
}

/// The ground grid and the paths, as line lists (`shaders/lines.wgsl`).
fn line_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    target: Target,
) -> wgpu::RenderPipeline {
    let line_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];
    let buffers = [Some(wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<LineVertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &line_attrs,
    })];
    let spec = PipelineSpec {
        label: "primos lines",
        shader_label: "lines.wgsl",
        shader: include_str!("../../../shaders/lines.wgsl"),
        buffers: &buffers,
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::LineList,
            ..Default::default()
        },
        depth_write: false,
    };
    pipeline(device, layout, target, spec)
}
