//! The ground: quads made by the vertex shader (no vertex buffer), shaded
//! with the shadow map. First a square of 7 m about the point under the
//! eye with the shadow filtered, then the whole ground with one texel
//! fetched: where the near square was drawn the whole ground fails the
//! depth test (equal depth), so only near pixels pay for the filtering (a
//! software rasteriser runs both sides of a branch, so the choice cannot
//! be made in one shader).

use super::depth;
use super::pipeline::{Layouts, PipelineDesc, Pipelines};

pub(super) struct Ground {
    near: wgpu::RenderPipeline,
    pipeline: wgpu::RenderPipeline,
}

impl Ground {
    pub(super) fn new(layouts: &Layouts, pipelines: &Pipelines) -> Ground {
        let build = |label, vertex, fragment| {
            pipelines.build(PipelineDesc {
                label,
                layout: &layouts.main,
                vertex,
                fragment: Some(fragment),
                buffers: &[],
                topology: wgpu::PrimitiveTopology::TriangleList,
                depth: depth::state(true, wgpu::CompareFunction::Less),
                blend: false,
            })
        };
        Ground {
            near: build("ground near", "vs_ground_near", "fs_ground_near"),
            pipeline: build("ground", "vs_ground", "fs_ground"),
        }
    }

    /// Draws it (the scene and shadow groups bound). Returns the draw calls.
    pub(super) fn draw(&self, pass: &mut wgpu::RenderPass<'_>) -> usize {
        pass.set_pipeline(&self.near);
        pass.draw(0..6, 0..1);
        pass.set_pipeline(&self.pipeline);
        pass.draw(0..6, 0..1);
        2
    }
}
