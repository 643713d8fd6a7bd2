//! The render pipelines' shared parts: bind group and pipeline layouts, and one pipeline builder.
//!
//! The pipeline layouts are made of the bind group layouts; the builder makes
//! every pipeline of `scene.wgsl`.

/// The bind group layouts and the pipeline layouts made of them.
///
/// Group 0: the scene's globals, palettes and instances; group 1: the shadow
/// map.
pub(super) struct Layouts {
    /// Group 0.
    pub(super) scene: wgpu::BindGroupLayout,
    /// Group 1.
    pub(super) shadow: wgpu::BindGroupLayout,
    /// Both groups: pipelines that shade (and read the shadow map).
    pub(super) main: wgpu::PipelineLayout,
    /// The scene alone: the shadow pass, which writes the shadow map.
    pub(super) depth_only: wgpu::PipelineLayout,
}

impl Layouts {
    pub(super) fn new(device: &wgpu::Device) -> Layouts {
        let scene = scene_group(device);
        let shadow = shadow_group(device);
        let main = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("main"),
            bind_group_layouts: &[Some(&scene), Some(&shadow)],
            immediate_size: 0,
        });
        let depth_only = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow"),
            bind_group_layouts: &[Some(&scene)],
            immediate_size: 0,
        });
        Layouts {
            scene,
            shadow,
            main,
            depth_only,
        }
    }
}

/// Group 0: the globals (uniform) and the palettes (a float texture the
/// vertex shaders fetch from, no filtering).
fn scene_group(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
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
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
        ],
    })
}

/// Group 1: the shadow map and its comparison sampler.
fn shadow_group(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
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
            wgpu::BindGroupLayoutEntry {
                binding: 2,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                count: None,
            },
        ],
    })
}

/// One vertex buffer of `T`s, per vertex.
pub(super) fn vertex_buffer<T>(
    attributes: &[wgpu::VertexAttribute],
) -> [Option<wgpu::VertexBufferLayout<'_>>; 1] {
    [Some(wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<T>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes,
    })]
}

/// One pipeline of `scene.wgsl`.
pub(super) struct PipelineDesc<'a> {
    pub(super) label: &'static str,
    pub(super) layout: &'a wgpu::PipelineLayout,
    /// The vertex entry point.
    pub(super) vertex: &'static str,
    /// The fragment entry point (none: depth only).
    pub(super) fragment: Option<&'static str>,
    pub(super) buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    pub(super) topology: wgpu::PrimitiveTopology,
    pub(super) depth: wgpu::DepthStencilState,
    /// Alpha-blended over what is drawn (else opaque).
    pub(super) blend: bool,
    /// Triangles facing away (clockwise on screen) are dropped before they are rasterised.
    ///
    /// For closed meshes wound counter-clockwise seen from outside (else both
    /// faces are drawn).
    pub(super) cull_back: bool,
}

/// Builds pipelines from `scene.wgsl` drawing into one colour format.
pub(super) struct Pipelines {
    device: wgpu::Device,
    shader: wgpu::ShaderModule,
    format: wgpu::TextureFormat,
}

impl Pipelines {
    /// Compiles the shader.
    pub(super) fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Pipelines {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene"),
            source: wgpu::ShaderSource::Wgsl(include_str!("scene.wgsl").into()),
        });
        Pipelines {
            device: device.clone(),
            shader,
            format,
        }
    }

    pub(super) fn build(&self, desc: PipelineDesc<'_>) -> wgpu::RenderPipeline {
        let color = [Some(wgpu::ColorTargetState {
            format: self.format,
            blend: desc.blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
            write_mask: wgpu::ColorWrites::ALL,
        })];
        self.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(desc.label),
                layout: Some(desc.layout),
                vertex: wgpu::VertexState {
                    module: &self.shader,
                    entry_point: Some(desc.vertex),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    buffers: desc.buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: desc.topology,
                    cull_mode: desc.cull_back.then_some(wgpu::Face::Back),
                    ..wgpu::PrimitiveState::default()
                },
                depth_stencil: Some(desc.depth),
                multisample: wgpu::MultisampleState::default(),
                fragment: desc.fragment.map(|fs| wgpu::FragmentState {
                    module: &self.shader,
                    entry_point: Some(fs),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    targets: &color,
                }),
                multiview_mask: None,
                cache: None,
            })
    }
}
