//! The renderer (wgpu): one code path for a window and for offscreen frames.
//!
//! It reads a [`FrameDesc`], a snapshot of what to draw, and never touches the
//! simulation.
//!
//! GPU skinning: each body's vertices (rigid parts with one joint of weight
//! 1, soft skins with four) live in one vertex buffer; per frame the CPU
//! uploads only the characters' matrix palettes (a float texture the vertex
//! shaders fetch from) and one small instance record each (palette offset,
//! which parts show; a vertex buffer read per instance): no storage
//! buffers, so the same layout draws on Vulkan, GL, WebGPU and WebGL2; every body is then one instanced draw of its unlabelled rigid
//! parts, one per label worn (weapons, armours: of the characters wearing
//! them, their records repeated) and one of its soft skin, however many
//! characters use it; the rigid parts' vertex shader reads one joint a
//! vertex, the soft skin's blends four. A character
//! may instead come CPU-skinned (the fast path of [`crate::animate`]), for
//! comparing the two. Characters are culled
//! first: one whose bounding sphere (about its root, holding every pose)
//! is outside the camera's frustum is left out of the main pass, one
//! outside the light's box out of the shadow pass, and one outside both
//! gets no slot and no palette upload.
//!
//! Logging (the `log` facade): the adapter chosen, at info level; the
//! bodies uploaded, at debug level. A device from [`request_device`] ends the
//! process with status 1 on an error wgpu does not return (logged with
//! `log::error!`) instead of panicking; in the browser it only logs it.

// The parts: `frame` (what a frame shows), `characters` (the bodies on
// the GPU and their draws), `cull` (bounding spheres and planes), `scene` (the per-frame globals, palettes and
// instances), `palette` (the palette texture), `instance` (a character's record), `shadow` (the shadow map and its pass), `ground`, `overlay`
// (skeleton lines), `text`, `pipeline` (layouts and the pipeline builder),
// `depth`, `buffers`, `record` (a frame's uploads and passes) and `gpu`
// (devices, offscreen targets, PNGs).
mod buffers;
mod characters;
mod cull;
mod depth;
mod frame;
mod gpu;
mod ground;
mod instance;
mod overlay;
mod palette;
mod panel;
mod pipeline;
mod record;
mod scene;
mod shadow;
mod text;

use crate::model::Model;

pub use cull::{Bounds, Sight};
pub use frame::{
    Camera, DrawCharacter, Flash, FrameDesc, FrameStats, Label, Look, ScreenText, SkeletonLines,
};
pub use gpu::{COLOR_FORMAT, Offscreen, RenderError, request_device, write_png};
#[cfg(target_arch = "wasm32")]
pub use gpu::{WebBackend, web_instance};
#[cfg(not(target_arch = "wasm32"))]
pub use gpu::{device, instance};
pub use overlay::LineVertex;
pub use shadow::{SHADOW_SIZE, side_for};
pub use text::{LabelBox, place_labels, text_size};
/// The wgpu this renderer is built on, for windows the game creates.
pub use wgpu;

/// Most parts a body may have (two 32-bit visibility words per character).
pub const MAX_PARTS: usize = 64;

/// The renderer: pipelines, the bodies' buffers, per-frame buffers.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    bodies: Vec<characters::GpuBody>,
    /// Each body's shadow caster ([`Renderer::cast_shadows_with`]).
    casters: Vec<usize>,
    scene: scene::Scene,
    shadow: shadow::ShadowMap,
    depth: depth::DepthTarget,
    body_pipelines: characters::BodyPipelines,
    ground: ground::Ground,
    overlay: overlay::Overlay,
    panels: panel::Panels,
    text: text::Text,
}

impl Renderer {
    /// A renderer drawing into targets of `format`, `width` × `height`, for these bodies.
    ///
    /// It uploads the bodies' rigid parts and soft skins; how many bodies,
    /// vertices and indices it uploaded is logged at debug level.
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
        let bodies = characters::upload(&device, bodies);
        let layouts = pipeline::Layouts::new(&device);
        let scene = scene::Scene::new(&device, &layouts.scene);
        let pipelines = pipeline::Pipelines::new(&device, format);
        let shadow = shadow::ShadowMap::new(&device, &layouts, &pipelines);
        let body_pipelines = characters::pipelines(&layouts, &pipelines);
        let ground = ground::Ground::new(&layouts, &pipelines);
        let overlay = overlay::Overlay::new(&device, &layouts, &pipelines);
        let panels = panel::Panels::new(&device, &layouts, &pipelines);
        let depth = depth::DepthTarget::new(&device, width, height);
        let text = text::Text::new(&device, width, height, format);
        Renderer {
            device,
            queue,
            casters: (0..bodies.len()).collect(),
            bodies,
            scene,
            shadow,
            depth,
            body_pipelines,
            ground,
            overlay,
            panels,
            text,
        }
    }

    /// Draws body `b`'s shadow with body `stand_ins[b]`'s mesh where given.
    ///
    /// A stand-in is a far-away model: the same skeleton, parts and labels with
    /// fewer triangles, which the shadow map's texels cannot tell apart. One
    /// past the bodies, or of another skeleton, parts or labels, is ignored
    /// with a warning; a body without one casts its own shadow.
    pub fn cast_shadows_with(&mut self, stand_ins: &[Option<usize>]) {
        let shapes: Vec<_> = self.bodies.iter().map(characters::GpuBody::shape).collect();
        self.casters = characters::casters(&shapes, stand_ins);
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
        if width == 0 || height == 0 || (width, height) == (self.depth.width, self.depth.height) {
            return;
        }
        self.depth = depth::DepthTarget::new(&self.device, width, height);
        self.text.resize(&self.queue, width, height);
    }
}
