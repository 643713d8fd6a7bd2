//! The renderer (wgpu): one code path for a window and for offscreen
//! frames. It reads a [`FrameDesc`], a snapshot of what to draw, and never
//! touches the simulation.
//!
//! GPU skinning: each body's vertices (rigid parts with one joint of weight
//! 1, soft skins with four) live in one vertex buffer; per frame the CPU
//! uploads only the characters' matrix palettes (a storage buffer, no joint
//! cap) and one small instance record each (palette offset, which parts
//! show); every body is then one instanced draw, however many characters
//! use it. A character may instead come CPU-skinned (the fast path of
//! [`crate::animate`]), for comparing the two.

mod gpu;
mod text;

use glam::{Affine3A, Mat4, Vec3, Vec4};
use wgpu::util::DeviceExt;

use crate::animate::skin::Skinned;
use crate::model::Model;

pub use gpu::{COLOR_FORMAT, Offscreen, RenderError, device, instance, write_png};
pub use text::{Label, ScreenText};
/// The wgpu this renderer is built on, for windows the game creates.
pub use wgpu;

const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Side of the shadow map, texels.
pub const SHADOW_SIZE: u32 = 2048;
/// Most parts a body may have (two 32-bit visibility words per character).
pub const MAX_PARTS: usize = 64;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Vertex {
    position: [f32; 3],
    normal: [f32; 3],
    color: [f32; 3],
    joints: [u32; 4],
    weights: [f32; 4],
    part: u32,
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    light_view_proj: [[f32; 4]; 4],
    light_dir: [f32; 4],
    eye: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Instance {
    palette_base: u32,
    mask_lo: u32,
    mask_hi: u32,
    highlight: u32,
}

/// One overlay line vertex.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LineVertex {
    /// World position.
    pub position: [f32; 3],
    /// Linear RGB.
    pub color: [f32; 3],
}

/// Where the camera is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub eye: Vec3,
    /// The point looked at.
    pub target: Vec3,
    /// Vertical field of view, radians.
    pub fov_y: f32,
}

impl Camera {
    /// The view-projection matrix for an aspect ratio.
    #[must_use]
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let proj = glam::camera::rh::proj::directx::perspective(self.fov_y, aspect.max(1e-3), 0.1, 300.0);
        proj * glam::camera::rh::view::look_at_mat4(self.eye, self.target, Vec3::Y)
    }
}

/// One character to draw.
#[derive(Debug, Clone, Copy)]
pub struct DrawCharacter<'a> {
    /// Index of its body (as given to [`Renderer::new`]).
    pub body: usize,
    /// Its matrix palette, one per joint of the body.
    pub palette: &'a [Affine3A],
    /// Which of the body's parts show.
    pub visible: &'a [bool],
    /// Tint it (the player).
    pub highlight: bool,
    /// Already skinned on the CPU: draw these vertices (the body's rigid
    /// vertices, posed) instead of skinning on the GPU.
    pub cpu_skinned: Option<&'a Skinned>,
}

/// A skeleton for the overlay: joint positions and parents.
#[derive(Debug, Clone, Copy)]
pub struct SkeletonLines<'a> {
    /// Joint positions, world space.
    pub positions: &'a [Vec3],
    /// Parent of each joint (`u16::MAX` for the root).
    pub parents: &'a [u16],
}

/// Everything one frame shows: a snapshot, read only.
#[derive(Debug, Clone, Copy)]
pub struct FrameDesc<'a> {
    /// The camera.
    pub camera: Camera,
    /// The direction the light travels (towards the ground).
    pub light_dir: Vec3,
    /// Where the shadow map is centred, and its half size in metres.
    pub shadow_focus: (Vec3, f32),
    /// The characters.
    pub characters: &'a [DrawCharacter<'a>],
    /// Draw the meshes (off: the skeleton overlay alone).
    pub meshes: bool,
    /// Skeletons to overlay (bones as lines, joints as crosses).
    pub skeletons: &'a [SkeletonLines<'a>],
    /// Text placed over world points (above characters).
    pub labels: &'a [Label],
    /// Text at screen positions.
    pub texts: &'a [ScreenText],
}

/// What a frame cost, for the benchmark.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FrameStats {
    /// Bytes uploaded (palettes, instances, lines).
    pub upload_bytes: usize,
    /// Draw calls issued.
    pub draw_calls: usize,
}

struct GpuBody {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    joints: usize,
    cpu_template: Vec<Vertex>,
}

/// The renderer: pipelines, the bodies' buffers, per-frame buffers.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    bodies: Vec<GpuBody>,
    globals: wgpu::Buffer,
    palette: wgpu::Buffer,
    palette_capacity: usize,
    instances: wgpu::Buffer,
    instance_capacity: usize,
    lines: wgpu::Buffer,
    line_capacity: usize,
    scene_layout: wgpu::BindGroupLayout,
    scene_group: wgpu::BindGroup,
    shadow_group: wgpu::BindGroup,
    shadow_view: wgpu::TextureView,
    depth: (wgpu::TextureView, u32, u32),
    body_pipeline: wgpu::RenderPipeline,
    shadow_pipeline: wgpu::RenderPipeline,
    ground_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,
    text: text::Text,
    palette_scratch: Vec<[[f32; 4]; 4]>,
    instance_scratch: Vec<Instance>,
    line_scratch: Vec<LineVertex>,
}

fn body_vertices(model: &Model) -> Vec<Vertex> {
    let mut v: Vec<Vertex> = Vec::with_capacity(model.positions.len());
    let mut colour = vec![[0.5f32; 3]; model.positions.len()];
    let mut part = vec![0u32; model.positions.len()];
    for m in &model.meshes {
        for i in m.vertices.clone() {
            colour[i as usize] = m.colour;
            part[i as usize] = m.part as u32;
        }
    }
    for i in 0..model.positions.len() {
        v.push(Vertex {
            position: model.positions[i].to_array(),
            normal: model.normals[i].to_array(),
            color: colour[i],
            joints: [u32::from(model.vertex_joints[i]); 4],
            weights: [1.0, 0.0, 0.0, 0.0],
            part: part[i],
        });
    }
    v
}

fn mat(m: &Affine3A) -> [[f32; 4]; 4] {
    Mat4::from(*m).to_cols_array_2d()
}

impl Renderer {
    /// A renderer drawing into targets of `format`, `width` × `height`, for
    /// these bodies (their rigid parts and soft skins).
    ///
    /// # Panics
    /// If a body has more than [`MAX_PARTS`] parts (a content error the
    /// loader reports first).
    #[must_use]
    pub fn new(
        device: wgpu::Device,
        queue: wgpu::Queue,
        format: wgpu::TextureFormat,
        (width, height): (u32, u32),
        bodies: &[&Model],
    ) -> Renderer {
        let gpu_bodies = bodies
            .iter()
            .map(|m| {
                assert!(
                    m.parts.len() <= MAX_PARTS,
                    "a body has more than {MAX_PARTS} parts"
                );
                let mut vertices = body_vertices(m);
                let mut indices = m.indices.clone();
                if let Some(skin) = &m.skin {
                    let first = vertices.len() as u32;
                    let skin_part = m.parts.len() as u32;
                    for i in 0..skin.positions.len() {
                        vertices.push(Vertex {
                            position: skin.positions[i].to_array(),
                            normal: skin.normals[i].to_array(),
                            color: skin.colour,
                            joints: skin.joints[i].map(u32::from),
                            weights: skin.weights[i],
                            part: skin_part,
                        });
                    }
                    indices.extend(skin.indices.iter().map(|i| i + first));
                }
                GpuBody {
                    vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("body vertices"),
                        contents: bytemuck::cast_slice(&vertices),
                        usage: wgpu::BufferUsages::VERTEX,
                    }),
                    indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("body indices"),
                        contents: bytemuck::cast_slice(&indices),
                        usage: wgpu::BufferUsages::INDEX,
                    }),
                    index_count: indices.len() as u32,
                    joints: m.skeleton.len(),
                    cpu_template: vertices,
                }
            })
            .collect();
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene"),
            source: wgpu::ShaderSource::Wgsl(include_str!("scene.wgsl").into()),
        });
        let storage = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let scene_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                storage(1),
                storage(2),
            ],
        });
        let shadow_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shadow"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                    count: None,
                },
            ],
        });
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let storage_buffer = |label, size: usize| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size.max(64) as u64,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let palette_capacity = 1024;
        let instance_capacity = 64;
        let palette = storage_buffer("palette", palette_capacity * 64);
        let instances = storage_buffer("instances", instance_capacity * 16);
        let line_capacity = 4096;
        let lines = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("lines"),
            size: (line_capacity * std::mem::size_of::<LineVertex>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let scene_group = scene_bind_group(&device, &scene_layout, &globals, &palette, &instances);
        let shadow_texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shadow map"),
            size: wgpu::Extent3d {
                width: SHADOW_SIZE,
                height: SHADOW_SIZE,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let shadow_view = shadow_texture.create_view(&wgpu::TextureViewDescriptor::default());
        let shadow_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..wgpu::SamplerDescriptor::default()
        });
        let shadow_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shadow"),
            layout: &shadow_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&shadow_view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&shadow_sampler),
                },
            ],
        });
        let layout_main = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("main"),
            bind_group_layouts: &[Some(&scene_layout), Some(&shadow_layout)],
            immediate_size: 0,
        });
        let layout_shadow = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow"),
            bind_group_layouts: &[Some(&scene_layout)],
            immediate_size: 0,
        });
        let vertex_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3, 3 => Uint32x4, 4 => Float32x4, 5 => Uint32];
        let body_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &vertex_attrs,
        })];
        let line_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let line_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<LineVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &line_attrs,
        })];
        let depth = |write: bool, compare| {
            Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(write),
                depth_compare: Some(compare),
                stencil: wgpu::StencilState::default(),
                bias: wgpu::DepthBiasState::default(),
            })
        };
        let color = [Some(wgpu::ColorTargetState {
            format,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let pipeline = |label,
                        layout: &wgpu::PipelineLayout,
                        vs,
                        fs: Option<&str>,
                        buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
                        topology,
                        depth_stencil| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some(vs),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology,
                    cull_mode: None,
                    ..wgpu::PrimitiveState::default()
                },
                depth_stencil,
                multisample: wgpu::MultisampleState::default(),
                fragment: fs.map(|fs| wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(fs),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    targets: &color,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let tri = wgpu::PrimitiveTopology::TriangleList;
        let body_pipeline = pipeline(
            "body",
            &layout_main,
            "vs_body",
            Some("fs_body"),
            &body_buffers,
            tri,
            depth(true, wgpu::CompareFunction::Less),
        );
        let shadow_pipeline = pipeline(
            "shadow",
            &layout_shadow,
            "vs_body_shadow",
            None,
            &body_buffers,
            tri,
            depth(true, wgpu::CompareFunction::Less),
        );
        let ground_pipeline = pipeline(
            "ground",
            &layout_main,
            "vs_ground",
            Some("fs_ground"),
            &[],
            tri,
            depth(true, wgpu::CompareFunction::Less),
        );
        let line_pipeline = pipeline(
            "lines",
            &layout_main,
            "vs_line",
            Some("fs_line"),
            &line_buffers,
            wgpu::PrimitiveTopology::LineList,
            depth(false, wgpu::CompareFunction::Always),
        );
        let depth_view = depth_target(&device, width, height);
        let text = text::Text::new(&device, width, height, format);
        Renderer {
            device,
            queue,
            bodies: gpu_bodies,
            globals,
            palette,
            palette_capacity,
            instances,
            instance_capacity,
            lines,
            line_capacity,
            scene_layout,
            scene_group,
            shadow_group,
            shadow_view,
            depth: (depth_view, width, height),
            body_pipeline,
            shadow_pipeline,
            ground_pipeline,
            line_pipeline,
            text,
            palette_scratch: Vec::new(),
            instance_scratch: Vec::new(),
            line_scratch: Vec::new(),
        }
    }

    /// The device.
    #[must_use]
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The queue.
    #[must_use]
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// Follows a new target size (zero sizes are ignored: a minimised
    /// window draws nothing).
    pub fn resize(&mut self, width: u32, height: u32) {
        if width == 0 || height == 0 || (width, height) == (self.depth.1, self.depth.2) {
            return;
        }
        self.depth = (depth_target(&self.device, width, height), width, height);
        self.text.resize(&self.queue, width, height);
    }

    /// Draws a frame into `target` (of the size last given).
    pub fn render(&mut self, frame: &FrameDesc<'_>, target: &wgpu::TextureView) -> FrameStats {
        let (width, height) = (self.depth.1, self.depth.2);
        let mut stats = FrameStats::default();
        let view_proj = frame.camera.view_proj(width as f32 / height as f32);
        let light = frame.light_dir.normalize();
        let (focus, half) = frame.shadow_focus;
        let up = if light.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
        let light_view = glam::camera::rh::view::look_at_mat4(focus - light * 60.0, focus, up);
        let light_proj = glam::camera::rh::proj::directx::orthographic(-half, half, -half, half, 1.0, 120.0);
        let globals = Globals {
            view_proj: view_proj.to_cols_array_2d(),
            light_view_proj: (light_proj * light_view).to_cols_array_2d(),
            light_dir: Vec4::from((light, 0.32)).to_array(),
            eye: Vec4::from((frame.camera.eye, 1.0)).to_array(),
        };
        self.queue
            .write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));

        // Palettes and instance records, characters grouped by body so that
        // each body is one instanced draw. CPU-skinned characters get an
        // identity palette and a draw of their own.
        self.palette_scratch.clear();
        self.instance_scratch.clear();
        let mut order: Vec<usize> = (0..frame.characters.len()).collect();
        order.sort_by_key(|&i| {
            (
                frame.characters[i].cpu_skinned.is_some(),
                frame.characters[i].body,
            )
        });
        let identity_base = 0u32;
        let max_joints = self.bodies.iter().map(|b| b.joints).max().unwrap_or(1);
        self.palette_scratch
            .extend(std::iter::repeat_n(mat(&Affine3A::IDENTITY), max_joints));
        for &i in &order {
            let c = &frame.characters[i];
            let base = if c.cpu_skinned.is_some() {
                identity_base
            } else {
                let base = self.palette_scratch.len() as u32;
                self.palette_scratch.extend(c.palette.iter().map(mat));
                base
            };
            let (mut lo, mut hi) = (0u32, 0u32);
            for (p, &v) in c.visible.iter().enumerate().take(MAX_PARTS) {
                if v {
                    if p < 32 {
                        lo |= 1 << p;
                    } else {
                        hi |= 1 << (p - 32);
                    }
                }
            }
            // The soft skin (part index = parts count) always shows.
            let skin_part = c.visible.len();
            if skin_part < 32 {
                lo |= 1 << skin_part;
            } else if skin_part < MAX_PARTS {
                hi |= 1 << (skin_part - 32);
            }
            self.instance_scratch.push(Instance {
                palette_base: base,
                mask_lo: lo,
                mask_hi: hi,
                highlight: u32::from(c.highlight),
            });
        }
        self.ensure_capacity();
        self.queue
            .write_buffer(&self.palette, 0, bytemuck::cast_slice(&self.palette_scratch));
        self.queue
            .write_buffer(&self.instances, 0, bytemuck::cast_slice(&self.instance_scratch));
        stats.upload_bytes += self.palette_scratch.len() * 64 + self.instance_scratch.len() * 16 + 160;

        // Runs of one body (GPU-skinned) as instance ranges.
        let mut runs: Vec<(usize, u32, u32)> = Vec::new();
        let mut cpu_draws = Vec::new();
        for (slot, &i) in order.iter().enumerate() {
            let c = &frame.characters[i];
            if let Some(skinned) = c.cpu_skinned {
                cpu_draws.push((c.body, slot as u32, self.cpu_buffer(c.body, skinned)));
                continue;
            }
            match runs.last_mut() {
                Some((b, _, end)) if *b == c.body => *end = slot as u32 + 1,
                _ => runs.push((c.body, slot as u32, slot as u32 + 1)),
            }
        }

        self.line_scratch.clear();
        for s in frame.skeletons {
            skeleton_lines(s, &mut self.line_scratch);
        }
        if self.line_scratch.len() > self.line_capacity {
            self.line_capacity = self.line_scratch.len().next_power_of_two();
            self.lines = self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("lines"),
                size: (self.line_capacity * std::mem::size_of::<LineVertex>()) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
        }
        if !self.line_scratch.is_empty() {
            self.queue
                .write_buffer(&self.lines, 0, bytemuck::cast_slice(&self.line_scratch));
            stats.upload_bytes += self.line_scratch.len() * std::mem::size_of::<LineVertex>();
        }
        self.text
            .queue(&self.device, &self.queue, frame, view_proj, (width, height));

        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        if frame.meshes {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("shadow"),
                color_attachments: &[],
                depth_stencil_attachment: Some(cleared_depth(&self.shadow_view)),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.shadow_pipeline);
            pass.set_bind_group(0, &self.scene_group, &[]);
            stats.draw_calls += self.draw_bodies(&mut pass, &runs, &cpu_draws);
        }
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("main"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: 0.52,
                            g: 0.68,
                            b: 0.86,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(cleared_depth(&self.depth.0)),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.scene_group, &[]);
            pass.set_bind_group(1, &self.shadow_group, &[]);
            pass.set_pipeline(&self.ground_pipeline);
            pass.draw(0..6, 0..1);
            stats.draw_calls += 1;
            if frame.meshes {
                pass.set_pipeline(&self.body_pipeline);
                stats.draw_calls += self.draw_bodies(&mut pass, &runs, &cpu_draws);
            }
            if !self.line_scratch.is_empty() {
                pass.set_pipeline(&self.line_pipeline);
                pass.set_vertex_buffer(0, self.lines.slice(..));
                pass.draw(0..self.line_scratch.len() as u32, 0..1);
                stats.draw_calls += 1;
            }
            stats.draw_calls += self.text.draw(&mut pass);
        }
        self.queue.submit([enc.finish()]);
        stats
    }

    fn draw_bodies(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        runs: &[(usize, u32, u32)],
        cpu: &[(usize, u32, wgpu::Buffer)],
    ) -> usize {
        for &(b, start, end) in runs {
            let body = &self.bodies[b];
            pass.set_vertex_buffer(0, body.vertices.slice(..));
            pass.set_index_buffer(body.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..body.index_count, 0, start..end);
        }
        for (b, slot, buffer) in cpu {
            let body = &self.bodies[*b];
            pass.set_vertex_buffer(0, buffer.slice(..));
            pass.set_index_buffer(body.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..body.index_count, 0, *slot..*slot + 1);
        }
        runs.len() + cpu.len()
    }

    /// A vertex buffer of a body's vertices posed on the CPU.
    fn cpu_buffer(&self, body: usize, skinned: &Skinned) -> wgpu::Buffer {
        let template = &self.bodies[body].cpu_template;
        let vertices: Vec<Vertex> = template
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let (p, n) = if i < skinned.positions.len() {
                    (
                        skinned.positions.get(i).to_array(),
                        skinned.normals.get(i).to_array(),
                    )
                } else {
                    (v.position, v.normal)
                };
                Vertex {
                    position: p,
                    normal: n,
                    joints: [0; 4],
                    weights: [1.0, 0.0, 0.0, 0.0],
                    ..*v
                }
            })
            .collect();
        self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("cpu skinned"),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        })
    }

    fn ensure_capacity(&mut self) {
        let mut grown = false;
        if self.palette_scratch.len() > self.palette_capacity {
            self.palette_capacity = self.palette_scratch.len().next_power_of_two();
            self.palette = self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("palette"),
                size: (self.palette_capacity * 64) as u64,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            grown = true;
        }
        if self.instance_scratch.len() > self.instance_capacity {
            self.instance_capacity = self.instance_scratch.len().next_power_of_two();
            self.instances = self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("instances"),
                size: (self.instance_capacity * 16) as u64,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            grown = true;
        }
        if grown {
            self.scene_group = scene_bind_group(
                &self.device,
                &self.scene_layout,
                &self.globals,
                &self.palette,
                &self.instances,
            );
        }
    }
}

fn scene_bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    globals: &wgpu::Buffer,
    palette: &wgpu::Buffer,
    instances: &wgpu::Buffer,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("scene"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: palette.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: instances.as_entire_binding(),
            },
        ],
    })
}

/// A depth attachment cleared to the far plane and kept.
fn cleared_depth(view: &wgpu::TextureView) -> wgpu::RenderPassDepthStencilAttachment<'_> {
    wgpu::RenderPassDepthStencilAttachment {
        view,
        depth_ops: Some(wgpu::Operations {
            load: wgpu::LoadOp::Clear(1.0),
            store: wgpu::StoreOp::Store,
        }),
        stencil_ops: None,
    }
}

fn depth_target(device: &wgpu::Device, width: u32, height: u32) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("depth"),
            size: wgpu::Extent3d {
                width: width.max(1),
                height: height.max(1),
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        })
        .create_view(&wgpu::TextureViewDescriptor::default())
}

/// Bones as lines (parent to joint) and each joint as a small cross.
fn skeleton_lines(s: &SkeletonLines<'_>, out: &mut Vec<LineVertex>) {
    let bone = [1.0, 0.95, 0.2];
    let joint = [1.0, 0.25, 0.2];
    for (j, (&p, &parent)) in s.positions.iter().zip(s.parents).enumerate() {
        if let Some(pp) = s.positions.get(usize::from(parent)) {
            out.push(LineVertex {
                position: pp.to_array(),
                color: bone,
            });
            out.push(LineVertex {
                position: p.to_array(),
                color: bone,
            });
        }
        let r = if j == 0 { 0.05 } else { 0.025 };
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            out.push(LineVertex {
                position: (p - axis * r).to_array(),
                color: joint,
            });
            out.push(LineVertex {
                position: (p + axis * r).to_array(),
                color: joint,
            });
        }
    }
}
