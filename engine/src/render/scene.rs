//! The scene's per-frame data, bind group 0, uploaded every frame.
//!
//! The globals (camera and light), the characters' matrix palettes (a float
//! texture, [`Palette`]) and one instance record each (palette offset, which
//! parts show, the rim; repeated for the worn parts' draws), the records in a
//! vertex buffer read per instance (slot 1 of the body pipelines).

use glam::{Affine3A, Mat4, Vec4};

use super::buffers::{self, GrowBuffer};
use super::characters::Passes;
use super::frame::FrameDesc;
use super::instance::Instance;
use super::palette::{JointRows, Palette};

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    light_view_proj: [[f32; 4]; 4],
    light_dir: [f32; 4],
    eye: [f32; 4],
    /// xyz: the ground ring's centre; w: 1 to draw it, 0 not.
    marker: [f32; 4],
}

impl Globals {
    fn new(frame: &FrameDesc<'_>, view_proj: Mat4, light_view_proj: Mat4) -> Globals {
        let light = frame.light_dir.normalize();
        Globals {
            view_proj: view_proj.to_cols_array_2d(),
            light_view_proj: light_view_proj.to_cols_array_2d(),
            light_dir: Vec4::from((light, 0.32)).to_array(),
            eye: Vec4::from((frame.camera.eye, 1.0)).to_array(),
            marker: frame.marker.map_or([0.0; 4], |m| Vec4::from((m, 1.0)).to_array()),
        }
    }
}

fn mat(m: &Affine3A) -> JointRows {
    let (x, y, z, t) = (
        m.matrix3.x_axis,
        m.matrix3.y_axis,
        m.matrix3.z_axis,
        m.translation,
    );
    [[x.x, y.x, z.x, t.x], [x.y, y.y, z.y, t.y], [x.z, y.z, z.z, t.z]]
}

/// The scene's buffers and bind group, and this frame's records.
pub(super) struct Scene {
    layout: wgpu::BindGroupLayout,
    globals: wgpu::Buffer,
    palette: Palette,
    instances: GrowBuffer,
    /// Group 0 (made again when the palette grows).
    group: wgpu::BindGroup,
    palette_scratch: Vec<JointRows>,
    instance_scratch: Vec<Instance>,
}

impl Scene {
    /// The buffers, with room for 1,024 palette matrices and 64 characters.
    pub(super) fn new(device: &wgpu::Device, layout: &wgpu::BindGroupLayout) -> Scene {
        let globals = buffers::writable(
            device,
            "globals",
            std::mem::size_of::<Globals>(),
            wgpu::BufferUsages::UNIFORM,
        );
        let palette = Palette::new(device, 2);
        let instances = GrowBuffer::new(
            device,
            "instances",
            wgpu::BufferUsages::VERTEX,
            std::mem::size_of::<Instance>(),
            64,
        );
        let group = bind_group(device, layout, &globals, &palette);
        Scene {
            layout: layout.clone(),
            globals,
            palette,
            instances,
            group,
            palette_scratch: Vec::new(),
            instance_scratch: Vec::new(),
        }
    }

    /// Uploads the globals and the palettes and instance records of `frame`'s characters.
    ///
    /// The view-projections come computed by the caller. Records go in `order`
    /// (a slot is its place there), then again for the slots `repeated` (the
    /// worn parts' draws, [`DrawPlan`](super::characters::DrawPlan));
    /// CPU-skinned characters share an identity palette of `max_joints`
    /// matrices. Returns the bytes uploaded.
    pub(super) fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &FrameDesc<'_>,
        (view_proj, light_view_proj): (Mat4, Mat4),
        (order, repeated): (&[(usize, Passes)], &[u32]),
        max_joints: usize,
    ) -> usize {
        let globals = Globals::new(frame, view_proj, light_view_proj);
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));

        self.palette_scratch.clear();
        self.instance_scratch.clear();
        let identity_base = 0u32;
        self.palette_scratch
            .extend(std::iter::repeat_n(mat(&Affine3A::IDENTITY), max_joints));
        for &(i, _) in order {
            let c = &frame.characters[i];
            let base = if c.cpu_skinned.is_some() {
                identity_base
            } else {
                let base = self.palette_scratch.len() as u32;
                self.palette_scratch.extend(c.palette.iter().map(mat));
                base
            };
            self.instance_scratch.push(Instance::new(c, base));
        }
        // The records the worn parts' draws take, past the order's.
        for &slot in repeated {
            let record = self.instance_scratch[slot as usize];
            self.instance_scratch.push(record);
        }
        if self.palette.reserve(device, self.palette_scratch.len()) {
            self.group = bind_group(device, &self.layout, &self.globals, &self.palette);
        }
        self.instances.reserve(device, self.instance_scratch.len());
        let palette_bytes = self.palette.write(queue, &self.palette_scratch);
        self.instances
            .write(queue, bytemuck::cast_slice(&self.instance_scratch));
        palette_bytes
            + self.instance_scratch.len() * std::mem::size_of::<Instance>()
            + std::mem::size_of::<Globals>()
    }

    /// Binds group 0 and the records (vertex buffer slot 1) on `pass`, for
    /// the body draws of [`DrawPlan::draw`](super::characters::DrawPlan::draw).
    pub(super) fn bind(&self, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_bind_group(0, &self.group, &[]);
        pass.set_vertex_buffer(1, self.instances.buffer().slice(..));
    }
}

fn bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    globals: &wgpu::Buffer,
    palette: &Palette,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("scene"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(palette.view()),
            },
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rows the shader dots with a point (w = 1) or a direction (w =
    /// 0) give the affine's own transform.
    #[test]
    fn a_palette_entry_is_the_affine_by_rows() {
        let m = Affine3A::from_scale_rotation_translation(
            glam::Vec3::new(1.0, 2.0, 0.5),
            glam::Quat::from_euler(glam::EulerRot::YXZ, 0.3, -1.1, 2.0),
            glam::Vec3::new(4.0, -5.0, 6.0),
        );
        let rows = mat(&m);
        let apply = |p: Vec4| glam::Vec3::from_array(rows.map(|r| Vec4::from_array(r).dot(p)));
        let (p, d) = (glam::Vec3::new(0.7, -0.2, 1.9), glam::Vec3::new(-0.4, 0.8, 0.1));
        assert!((apply(p.extend(1.0)) - m.transform_point3(p)).length() < 1e-5);
        assert!((apply(d.extend(0.0)) - m.transform_vector3(d)).length() < 1e-5);
        assert_eq!(
            mat(&Affine3A::IDENTITY),
            [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]
        );
    }
}
