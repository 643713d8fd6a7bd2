//! The characters' joint matrices in a float texture the vertex shaders fetch from.
//!
//! A texture rather than a storage buffer because WebGL2 (and GLES 3.0) have
//! no storage buffers at all: the one layout draws on every backend. A joint
//! takes three `Rgba32Float` texels side by side (the top three rows of its
//! matrix, [`JointRows`]); a row of the texture holds [`JOINTS_PER_ROW`]
//! joints, joint `i` at texel `(3 (i mod 512), i div 512)`, as
//! `scene.wgsl`'s `joint` reads it. The texture grows by whole rows (a power
//! of two of them) and holds at most 512 times the device's largest texture
//! side (a million joints at WebGL2's 2,048): joints past that are not
//! uploaded, and the parts they move are drawn with what a fetch past the
//! texture gives (WGSL: zeros or some texel of it; never memory outside it).

/// A joint's affine transform as the shader reads it: the top three rows of its 4x4 matrix.
///
/// The fourth is always 0, 0, 0, 1; 48 bytes (three texels) where a whole
/// matrix would take 64.
pub(super) type JointRows = [[f32; 4]; 3];

/// Joints in a row of the texture (`scene.wgsl`'s `PALETTE_ROW`).
pub(super) const JOINTS_PER_ROW: usize = 512;

const TEXELS_PER_JOINT: u32 = 3;
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// Rows of the texture that hold `joints` joints.
fn rows_for(joints: usize) -> usize {
    joints.div_ceil(JOINTS_PER_ROW).max(1)
}

/// The palette texture and its view.
pub(super) struct Palette {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    rows: u32,
    max_rows: u32,
}

impl Palette {
    /// A texture of `rows` rows (at least one).
    pub(super) fn new(device: &wgpu::Device, rows: u32) -> Palette {
        let max_rows = device.limits().max_texture_dimension_2d;
        let rows = rows.clamp(1, max_rows);
        let texture = super::gpu::texture_2d(
            device,
            "palette",
            (JOINTS_PER_ROW as u32 * TEXELS_PER_JOINT, rows),
            FORMAT,
            wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        );
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Palette {
            texture,
            view,
            rows,
            max_rows,
        }
    }

    /// The view the scene's group binds.
    pub(super) fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// Makes room for `joints` joints (as many as the device allows). True
    /// when the texture was replaced: bind groups holding the old one must be
    /// made again.
    pub(super) fn reserve(&mut self, device: &wgpu::Device, joints: usize) -> bool {
        let rows = rows_for(joints).min(self.max_rows as usize) as u32;
        if rows <= self.rows {
            return false;
        }
        *self = Palette::new(device, rows.next_power_of_two());
        true
    }

    /// Writes `joints` from joint 0 (after [`Palette::reserve`]; what does
    /// not fit is left out). Returns the bytes written.
    pub(super) fn write(&self, queue: &wgpu::Queue, joints: &[JointRows]) -> usize {
        let fit = joints.len().min(self.rows as usize * JOINTS_PER_ROW);
        let (whole, last) = (fit / JOINTS_PER_ROW, fit % JOINTS_PER_ROW);
        let row_bytes = (JOINTS_PER_ROW * std::mem::size_of::<JointRows>()) as u32;
        let put = |first_row: usize, joints: &[JointRows], rows: u32| {
            let width = (joints.len() / rows as usize) as u32 * TEXELS_PER_JOINT;
            queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &self.texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d {
                        x: 0,
                        y: first_row as u32,
                        z: 0,
                    },
                    aspect: wgpu::TextureAspect::All,
                },
                bytemuck::cast_slice(joints),
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row_bytes),
                    rows_per_image: Some(rows),
                },
                wgpu::Extent3d {
                    width,
                    height: rows,
                    depth_or_array_layers: 1,
                },
            );
        };
        if whole > 0 {
            put(0, &joints[..whole * JOINTS_PER_ROW], whole as u32);
        }
        if last > 0 {
            put(whole, &joints[whole * JOINTS_PER_ROW..fit], 1);
        }
        fit * std::mem::size_of::<JointRows>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_hold_whole_runs_of_512_joints_and_never_none() {
        assert_eq!(rows_for(0), 1);
        assert_eq!(rows_for(1), 1);
        assert_eq!(rows_for(512), 1);
        assert_eq!(rows_for(513), 2);
        // The crowd of 2,000 at 21 joints.
        assert_eq!(rows_for(42_000), 83);
    }

    #[test]
    fn a_joint_is_three_float_texels() {
        assert_eq!(
            std::mem::size_of::<JointRows>(),
            TEXELS_PER_JOINT as usize * FORMAT.block_copy_size(None).unwrap() as usize
        );
    }
}
