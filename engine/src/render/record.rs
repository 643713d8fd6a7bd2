//! Recording a frame: the uploads, then the shadow pass and the main pass.
//!
//! The uploads are the globals, palettes, instances, lines, text and its
//! backings; the main pass draws characters, ground, ring, overlay, backings
//! and text.

use super::Renderer;
use super::characters::{self, DrawPlan};
use super::cull::Sight;
use super::depth;
use super::frame::{FrameDesc, FrameStats};

/// The sky: the main pass's clear colour.
const SKY: wgpu::Color = wgpu::Color {
    r: 0.52,
    g: 0.68,
    b: 0.86,
    a: 1.0,
};

impl Renderer {
    /// Draws a frame into `target` (of the size last given).
    pub fn render(&mut self, frame: &FrameDesc<'_>, target: &wgpu::TextureView) -> FrameStats {
        let (width, height) = (self.depth.width, self.depth.height);
        let mut stats = FrameStats::default();
        let sight = Sight::of(frame, width as f32 / height as f32);
        let (view_proj, light_view_proj) = sight.matrices;

        // Palettes and instance records, characters grouped by body so that
        // each body is one instanced draw (and one per label worn, one of its
        // soft skin). CPU-skinned characters get an identity palette and a
        // draw of their own.
        let order = characters::draw_order(frame.characters, &self.bodies, &sight);
        let max_joints = self.bodies.iter().map(|b| b.joints).max().unwrap_or(1);
        let plan = DrawPlan::new(&self.device, &self.bodies, frame, &order);
        stats.upload_bytes += self.scene.upload(
            &self.device,
            &self.queue,
            frame,
            (view_proj, light_view_proj),
            (&order, &plan.repeated),
            max_joints,
        );
        stats.upload_bytes += self.overlay.upload(&self.device, &self.queue, frame.skeletons);
        self.text.queue(
            &self.device,
            &self.queue,
            frame,
            view_proj,
            (width, height),
            &mut self.panels.rects,
        );
        stats.upload_bytes += self.panels.upload(&self.device, &self.queue, (width, height));

        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        // Without meshes the shadow map is only cleared: no shadow of a
        // mesh that is not drawn.
        stats.shadow_side = super::shadow::side_for(&frame.camera, frame.shadow_focus.1, height);
        stats.draw_calls += self.shadow.record(
            &mut enc,
            (&self.scene, stats.shadow_side),
            frame.meshes.then_some(&plan),
            &self.bodies,
            &self.casters,
        );
        stats.draw_calls += self.main_pass(&mut enc, frame, (target, stats.shadow_side), &plan);
        self.queue.submit([enc.finish()]);
        stats
    }

    /// Records the main pass into `target`, reading shadows from the map of `side`.
    ///
    /// It draws the characters (when `frame` shows meshes), the ground, the
    /// ring, the overlay and the text. Returns the draw calls.
    fn main_pass(
        &self,
        enc: &mut wgpu::CommandEncoder,
        frame: &FrameDesc<'_>,
        (target, side): (&wgpu::TextureView, u32),
        plan: &DrawPlan,
    ) -> usize {
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("main"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(SKY),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(depth::cleared(&self.depth.view)),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        self.scene.bind(&mut pass);
        pass.set_bind_group(1, self.shadow.group(side), &[]);
        // The bodies before the ground: the ground's pixels behind them
        // then fail the depth test before they are shaded (on a software
        // rasteriser, a tenth of the frame with the arena in view).
        let mut draw_calls = 0;
        if frame.meshes {
            draw_calls += plan.draw(
                &mut pass,
                &self.bodies,
                &self.casters,
                (&self.body_pipelines, false),
            );
        }
        draw_calls += self.ground.draw(&mut pass);
        if frame.marker.is_some() {
            draw_calls += self.ground.draw_ring(&mut pass);
        }
        draw_calls += self.overlay.draw(&mut pass);
        draw_calls += self.panels.draw(&mut pass);
        draw_calls + self.text.draw(&mut pass)
    }
}
