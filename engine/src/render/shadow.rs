//! The shadow map: the light's view of the characters, as a depth texture.
//!
//! It is written by a pass of its own and read by the main pass (bind group 1).
//!
//! Its side follows the view ([`side_for`]): a texel is kept about a pixel
//! on screen where the camera looks, so a far camera (the crowd seen from
//! 30 m) draws and reads a map of a quarter or a sixteenth of the texels of
//! a near one, which would have spent them on detail no pixel shows. Each
//! side has its texture, made once; a frame picks one.

use super::characters::{BodyPipelines, DrawPlan, GpuBody};
use super::frame::Camera;
use super::pipeline::{Layouts, PipelineDesc, Pipelines};
use super::scene::Scene;
use super::{characters, depth};

/// Side of the shadow map at its sharpest, texels.
pub const SHADOW_SIZE: u32 = 2048;

/// The sides a frame's shadow map may take, texels, sharpest first.
const SIDES: [u32; 3] = [SHADOW_SIZE, SHADOW_SIZE / 2, SHADOW_SIZE / 4];

/// The side of the shadow map for `camera` on a target `height` pixels tall.
///
/// The smallest side at which the light's box (half size `half`) is at least as
/// many texels wide as the pixels it spans where the camera looks (at its
/// target's distance); the sharpest when none is, for a camera at its target,
/// or for a NaN. The box's centre does not enter, so an orbit about the player
/// does not flip the side.
#[must_use]
pub fn side_for(camera: &Camera, half: f32, height: u32) -> u32 {
    let distance = (camera.target - camera.eye).length();
    let per_metre = height as f32 / (2.0 * distance * (camera.fov_y * 0.5).tan());
    let spans = 2.0 * half * per_metre;
    SIDES
        .iter()
        .rev()
        .copied()
        .find(|&side| side as f32 >= spans)
        .unwrap_or(SHADOW_SIZE)
}

/// One side's map: its target and the bind group the main pass reads it
/// through.
struct Map {
    side: u32,
    view: wgpu::TextureView,
    group: wgpu::BindGroup,
}

/// The shadow pass: a map of each of [`SIDES`] and the depth-only pipelines.
///
/// The pipelines (rigid parts, soft skins) draw the characters into one map.
pub(super) struct ShadowMap {
    maps: Vec<Map>,
    pipelines: BodyPipelines,
}

impl ShadowMap {
    pub(super) fn new(device: &wgpu::Device, layouts: &Layouts, pipelines: &Pipelines) -> ShadowMap {
        // Filtered (the bodies' and the near ground's soft edges), and one
        // texel unfiltered (the far ground's single tap): a comparison both,
        // since GL reads a depth texture only through one (no `textureLoad`).
        let compare = |label, filter| {
            device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some(label),
                mag_filter: filter,
                min_filter: filter,
                compare: Some(wgpu::CompareFunction::LessEqual),
                ..wgpu::SamplerDescriptor::default()
            })
        };
        let sampler = compare("shadow", wgpu::FilterMode::Linear);
        let nearest = compare("shadow nearest", wgpu::FilterMode::Nearest);
        let maps = SIDES
            .iter()
            .map(|&side| {
                let view = depth::texture(
                    device,
                    "shadow map",
                    (side, side),
                    depth::SHADOW_FORMAT,
                    wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
                );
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
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: wgpu::BindingResource::Sampler(&nearest),
                        },
                    ],
                });
                Map { side, view, group }
            })
            .collect();
        let buffers = characters::vertex_buffer();
        let desc = |vertex| PipelineDesc {
            label: "shadow",
            layout: &layouts.depth_only,
            vertex,
            fragment: None,
            buffers: &buffers,
            topology: wgpu::PrimitiveTopology::TriangleList,
            depth: wgpu::DepthStencilState {
                format: depth::SHADOW_FORMAT,
                ..depth::state(true, wgpu::CompareFunction::Less)
            },
            blend: false,
            cull_back: true,
        };
        let pipelines = BodyPipelines::new(pipelines, desc, ("vs_body_shadow_rigid", "vs_body_shadow"));
        ShadowMap { maps, pipelines }
    }

    /// The map of `side` (one of [`SIDES`]; the sharpest otherwise).
    fn map(&self, side: u32) -> &Map {
        self.maps.iter().find(|m| m.side == side).unwrap_or(&self.maps[0])
    }

    /// Group 1 of a main pass reading the map of `side`.
    pub(super) fn group(&self, side: u32) -> &wgpu::BindGroup {
        &self.map(side).group
    }

    /// Records the shadow pass into the map of `side`: the characters' depth seen from the light.
    ///
    /// Without a `plan`, the map is only cleared: nothing casts a shadow.
    /// Returns the draw calls.
    pub(super) fn record(
        &self,
        enc: &mut wgpu::CommandEncoder,
        (scene, side): (&Scene, u32),
        plan: Option<&DrawPlan>,
        bodies: &[GpuBody],
        casters: &[usize],
    ) -> usize {
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("shadow"),
            color_attachments: &[],
            depth_stencil_attachment: Some(depth::cleared(&self.map(side).view)),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let Some(plan) = plan else { return 0 };
        scene.bind(&mut pass);
        plan.draw(&mut pass, bodies, casters, (&self.pipelines, true))
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;

    /// A camera `distance` from the origin, looking at it, with tan(fov / 2) = 0.5.
    ///
    /// On a 720-pixel target a metre there spans 720 / distance pixels, a box
    /// of half size 18 m 25,920 / distance.
    fn at(distance: f32) -> Camera {
        Camera {
            eye: Vec3::new(0.0, 0.6, 0.8) * distance,
            target: Vec3::ZERO,
            fov_y: 2.0 * 0.5f32.atan(),
        }
    }

    #[test]
    fn the_side_keeps_a_texel_within_a_pixel_where_the_camera_looks() {
        let side = |d: f32| side_for(&at(d), 18.0, 720);
        // 1,296 pixels across the box: only the sharpest map is enough.
        assert_eq!(side(20.0), 2048);
        assert_eq!(side(24.0), 2048);
        // Just under 1,024 pixels (1,016), then fewer: half the side.
        assert_eq!(side(25.5), 1024);
        assert_eq!(side(30.0), 1024);
        assert_eq!(side(50.0), 1024);
        // 512 pixels and fewer: a quarter, however far.
        assert_eq!(side(51.0), 512);
        assert_eq!(side(1000.0), 512);
        // Too near for any: the sharpest.
        assert_eq!(side(2.0), 2048);
        // Twice the target's height needs twice the texels.
        assert_eq!(side_for(&at(30.0), 18.0, 1440), 2048);
        assert_eq!(side_for(&at(30.0), 9.0, 720), 512);
    }

    #[test]
    fn a_camera_at_its_target_or_a_nan_gets_the_sharpest_map() {
        assert_eq!(side_for(&at(0.0), 18.0, 720), SHADOW_SIZE);
        let mut nan = at(30.0);
        nan.fov_y = f32::NAN;
        assert_eq!(side_for(&nan, 18.0, 720), SHADOW_SIZE);
        assert_eq!(side_for(&at(30.0), f32::NAN, 720), SHADOW_SIZE);
        nan = at(30.0);
        nan.target = Vec3::NAN;
        assert_eq!(side_for(&nan, 18.0, 720), SHADOW_SIZE);
    }
}
