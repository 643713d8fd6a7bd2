//! The shadow map: the light's view of the characters, a depth texture
//! written by a pass of its own and read by the main pass (bind group 1).

use glam::{Mat4, Vec3};

use super::characters::{DrawPlan, GpuBody};
use super::pipeline::{Layouts, PipelineDesc, Pipelines};
use super::{characters, depth};

/// Side of the shadow map, texels.
pub const SHADOW_SIZE: u32 = 2048;

/// Group 1: the shadow map and its comparison sampler.
pub(super) fn bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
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
        ],
    })
}

/// The light's view-projection: an orthographic box of half size `half`
/// around `focus`, looking along `light` (normalised).
pub(super) fn light_view_proj(light: Vec3, focus: Vec3, half: f32) -> Mat4 {
    let up = if light.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
    let light_view = glam::camera::rh::view::look_at_mat4(focus - light * 60.0, focus, up);
    let light_proj = glam::camera::rh::proj::directx::orthographic(-half, half, -half, half, 1.0, 120.0);
    light_proj * light_view
}

/// The shadow pass: its target, the bind group the main pass reads it
/// through, and the depth-only pipeline drawing the characters into it.
pub(super) struct ShadowMap {
    view: wgpu::TextureView,
    /// Group 1 of the main pass.
    pub(super) group: wgpu::BindGroup,
    pipeline: wgpu::RenderPipeline,
}

impl ShadowMap {
    pub(super) fn new(device: &wgpu::Device, layouts: &Layouts, pipelines: &Pipelines) -> ShadowMap {
        let view = depth::texture(
            device,
            "shadow map",
            (SHADOW_SIZE, SHADOW_SIZE),
            depth::SHADOW_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..wgpu::SamplerDescriptor::default()
        });
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shadow"),
            layout: &layouts.shadow,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&sampler),
                },
            ],
        });
        let pipeline = pipelines.build(PipelineDesc {
            label: "shadow",
            layout: &layouts.depth_only,
            vertex: "vs_body_shadow",
            fragment: None,
            buffers: &characters::vertex_buffer(),
            topology: wgpu::PrimitiveTopology::TriangleList,
            depth: wgpu::DepthStencilState {
                format: depth::SHADOW_FORMAT,
                ..depth::state(true, wgpu::CompareFunction::Less)
            },
            blend: false,
            cull_back: true,
        });
        ShadowMap {
            view,
            group,
            pipeline,
        }
    }

    /// Records the shadow pass: the characters' depth seen from the light
    /// (without a `plan`, the map is only cleared: nothing casts a
    /// shadow). Returns the draw calls.
    pub(super) fn record(
        &self,
        enc: &mut wgpu::CommandEncoder,
        scene_group: &wgpu::BindGroup,
        plan: Option<&DrawPlan>,
        bodies: &[GpuBody],
        casters: &[usize],
    ) -> usize {
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("shadow"),
            color_attachments: &[],
            depth_stencil_attachment: Some(depth::cleared(&self.view)),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let Some(plan) = plan else { return 0 };
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, scene_group, &[]);
        plan.draw(&mut pass, bodies, casters, true)
    }
}
