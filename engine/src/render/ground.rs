//! The ground: one quad made by the vertex shader (no vertex buffer),
//! shaded with the shadow map.

use super::depth;
use super::pipeline::{Layouts, PipelineDesc, Pipelines};

pub(super) struct Ground {
    pipeline: wgpu::RenderPipeline,
}

impl Ground {
    pub(super) fn new(layouts: &Layouts, pipelines: &Pipelines) -> Ground {
        Ground {
            pipeline: pipelines.build(PipelineDesc {
                label: "ground",
                layout: &layouts.main,
                vertex: "vs_ground",
                fragment: Some("fs_ground"),
                buffers: &[],
                topology: wgpu::PrimitiveTopology::TriangleList,
                depth: depth::state(true, wgpu::CompareFunction::Less),
                blend: false,
            }),
        }
    }

    /// Draws it (the scene and shadow groups bound). Returns the draw calls.
    pub(super) fn draw(&self, pass: &mut wgpu::RenderPass<'_>) -> usize {
        pass.set_pipeline(&self.pipeline);
        pass.draw(0..6, 0..1);
        1
    }
}
