//! What a frame shows, as the caller describes it, and what drawing it cost.
//!
//! The camera, the characters with their palettes, the overlay's skeletons and
//! the text.

use glam::{Affine3A, Mat4, Vec3};

use crate::animate::skin::Skinned;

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
    /// Index of its body (as given to [`Renderer::new`](super::Renderer::new)).
    pub body: usize,
    /// Its matrix palette, one per joint of the body.
    pub palette: &'a [Affine3A],
    /// Which of the body's parts show.
    pub visible: &'a [bool],
    /// How it looks beyond its colours: outlined, faded, flashing.
    pub look: Look,
    /// Already skinned on the CPU: draw these vertices instead of skinning on the GPU.
    ///
    /// The body's rigid vertices posed, then its soft skin's (the figure's
    /// `skinned` and `skinned_skin`); a vertex past either's length is drawn
    /// where the model has it.
    pub cpu_skinned: Option<[&'a Skinned; 2]>,
}

/// How a drawn character looks beyond its own colours.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Look {
    /// Outlined by a gold rim where its surface turns from the eye (the
    /// player), whatever its colours.
    pub highlight: bool,
    /// Dithered to half its pixels (a character between the camera and the
    /// player, which the player shows through).
    pub faded: bool,
    /// A flash over its colours, fading: what struck it and how much of the
    /// flash is left, 0 to 1.
    pub flash: Option<(Flash, f32)>,
}

/// What a flash says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flash {
    /// A blow landed on it: red.
    Hit,
    /// It blocked a blow: white.
    Block,
}

/// A skeleton for the overlay: joint positions and parents.
#[derive(Debug, Clone, Copy)]
pub struct SkeletonLines<'a> {
    /// Joint positions, world space.
    pub positions: &'a [Vec3],
    /// Parent of each joint ([`NO_PARENT`](crate::animate::NO_PARENT) for the root).
    pub parents: &'a [u16],
    /// In the ghost's blues (a captured motion beside what plays it),
    /// else the overlay's yellow bones and red joints.
    pub ghost: bool,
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
    /// Text at screen positions, each on a dark backing.
    pub texts: &'a [ScreenText],
    /// A ring on the ground around this point (under the player's feet; on
    /// the flat ground, not on the terrain's pieces).
    pub marker: Option<Vec3>,
}

/// What a frame cost, for the benchmark.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FrameStats {
    /// Bytes uploaded (palettes, instances, lines).
    pub upload_bytes: usize,
    /// Draw calls issued.
    pub draw_calls: usize,
    /// The shadow map's side this frame, texels ([`crate::render::side_for`]).
    pub shadow_side: u32,
}

/// Text at a screen position (pixels from the top left).
#[derive(Debug, Clone, PartialEq)]
pub struct ScreenText {
    /// Pixels from the left.
    pub x: f32,
    /// Pixels from the top.
    pub y: f32,
    /// Height, pixels.
    pub size: f32,
    /// What it says (may hold several lines).
    pub text: String,
    /// sRGB colour with alpha.
    pub color: [f32; 4],
}

/// Text centred above a world point (the overlay's labels).
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// The point, world space.
    pub world: Vec3,
    /// What it says.
    pub text: String,
    /// sRGB colour with alpha.
    pub color: [f32; 4],
}

/// The light's view-projection: an orthographic box of half size `half`
/// around `focus`, looking along `light` (normalised).
pub(super) fn light_view_proj(light: Vec3, focus: Vec3, half: f32) -> Mat4 {
    let up = if light.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
    let light_view = glam::camera::rh::view::look_at_mat4(focus - light * 60.0, focus, up);
    let light_proj = glam::camera::rh::proj::directx::orthographic(-half, half, -half, half, 1.0, 120.0);
    light_proj * light_view
}
