//! A character's record on the GPU: where its palette starts, which parts show, its look.
//!
//! The body pipelines read it per instance from their second vertex buffer
//! (`scene.wgsl`'s `@location(6)`).

use super::MAX_PARTS;
use super::frame::{DrawCharacter, Flash, Look};

/// A character's record, as the body pipelines' second vertex buffer holds it (per instance).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct Instance {
    palette_base: u32,
    mask_lo: u32,
    mask_hi: u32,
    /// [`look_flags`].
    flags: u32,
}

/// The record's attribute: `scene.wgsl`'s `@location(6)`, four `u32`s.
pub(super) const INSTANCE_ATTRIBUTES: [wgpu::VertexAttribute; 1] = wgpu::vertex_attr_array![6 => Uint32x4];

impl Instance {
    /// `c`'s record, its palette at `palette_base`.
    pub(super) fn new(c: &DrawCharacter<'_>, palette_base: u32) -> Instance {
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
        Instance {
            palette_base,
            mask_lo: lo,
            mask_hi: hi,
            flags: look_flags(&c.look),
        }
    }
}

/// A look as the shader reads it, as bits.
///
/// Bit 0 the rim, bit 1 faded, bit 2 a block's flash (else a hit's), bits 8 to
/// 15 how much flash is left (0 to 255).
fn look_flags(look: &Look) -> u32 {
    let mut flags = u32::from(look.highlight) | u32::from(look.faded) << 1;
    if let Some((kind, left)) = look.flash {
        flags |= u32::from(kind == Flash::Block) << 2;
        flags |= ((left.clamp(0.0, 1.0) * 255.0).round() as u32) << 8;
    }
    flags
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn looks_pack_into_the_shaders_bits() {
        assert_eq!(look_flags(&Look::default()), 0);
        let tinted = Look {
            highlight: true,
            faded: true,
            flash: None,
        };
        assert_eq!(look_flags(&tinted), 0b11);
        let hit = Look {
            flash: Some((Flash::Hit, 1.0)),
            ..Look::default()
        };
        assert_eq!(look_flags(&hit), 255 << 8);
        let block = Look {
            flash: Some((Flash::Block, 0.5)),
            ..Look::default()
        };
        assert_eq!(look_flags(&block), 0b100 | 128 << 8);
        let over = Look {
            flash: Some((Flash::Hit, 7.0)),
            ..Look::default()
        };
        assert_eq!(look_flags(&over) >> 8, 255, "clamped");
    }
}
