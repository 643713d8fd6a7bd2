//! The characters' geometry on the GPU and their draws.
//!
//! Each body's vertices (rigid parts with one joint of weight 1, soft skins
//! with four) are in one vertex buffer, its triangles grouped by label (the
//! soft skin's apart). Characters are grouped by body: each run of GPU-skinned
//! ones is one instanced draw of the unlabelled rigid parts, one per label worn
//! in the run (of the characters wearing it) and one of the soft skin; each
//! CPU-skinned one is a draw of its own from a buffer of its posed vertices.
//!
//! The rigid parts are drawn by a vertex shader reading one joint a vertex, the
//! soft skins by one blending four ([`BodyPipelines`]). The GPU-skinned
//! characters' draw calls grow with the bodies and labels, never with the
//! crowd.

use std::collections::BTreeMap;
use std::ops::Range;

use super::MAX_PARTS;
use super::buffers;
use super::cull::{Bounds, Sight};
use super::depth;
use super::frame::{DrawCharacter, FrameDesc};
use super::instance::{INSTANCE_ATTRIBUTES, Instance};
use super::pipeline::{self, Layouts, PipelineDesc, Pipelines};
use crate::animate::skin::Skinned;
use crate::model::Model;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Vertex {
    position: [f32; 3],
    normal: [f32; 3],
    color: [f32; 3],
    joints: [u32; 4],
    weights: [f32; 4],
    part: u32,
}

const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 6] = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3, 3 => Uint32x4, 4 => Float32x4, 5 => Uint32];

/// The vertex buffer layouts of bodies (the character and shadow pipelines):
/// slot 0 the vertices, slot 1 the characters' records, one per instance
/// ([`Scene::bind`](super::scene::Scene::bind)).
pub(super) fn vertex_buffer() -> [Option<wgpu::VertexBufferLayout<'static>>; 2] {
    let [vertices] = pipeline::vertex_buffer::<Vertex>(&VERTEX_ATTRIBUTES);
    let records = wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<Instance>() as u64,
        step_mode: wgpu::VertexStepMode::Instance,
        attributes: &INSTANCE_ATTRIBUTES,
    };
    [vertices, Some(records)]
}

/// A pass's two pipelines for bodies, skinned in the vertex shader.
///
/// One for the rigid parts (one joint a vertex), one for the soft skins (up to
/// four), which [`DrawPlan::draw`] draws from their own triangles.
pub(super) struct BodyPipelines {
    pub(super) rigid: wgpu::RenderPipeline,
    pub(super) skin: wgpu::RenderPipeline,
}

impl BodyPipelines {
    /// The pipelines `desc` describes given the vertex entry point, with
    /// the entry points `rigid` and `skin`.
    pub(super) fn new<'a>(
        pipelines: &Pipelines,
        desc: impl Fn(&'static str) -> PipelineDesc<'a>,
        (rigid, skin): (&'static str, &'static str),
    ) -> BodyPipelines {
        BodyPipelines {
            rigid: pipelines.build(desc(rigid)),
            skin: pipelines.build(desc(skin)),
        }
    }
}

/// The main pass's body pipelines: shaded with the shadow map.
pub(super) fn pipelines(layouts: &Layouts, pipelines: &Pipelines) -> BodyPipelines {
    let buffers = vertex_buffer();
    let desc = |vertex| PipelineDesc {
        label: "body",
        layout: &layouts.main,
        vertex,
        fragment: Some("fs_body"),
        buffers: &buffers,
        topology: wgpu::PrimitiveTopology::TriangleList,
        depth: depth::state(true, wgpu::CompareFunction::Less),
        blend: false,
        cull_back: true,
    };
    BodyPipelines::new(pipelines, desc, ("vs_body_rigid", "vs_body"))
}

/// One body's buffers.
pub(super) struct GpuBody {
    vertices: wgpu::Buffer,
    /// Its triangles: the unlabelled rigid parts', the soft skin's, then each label's.
    ///
    /// The rigid parts' run up to `skin_start`, the soft skin's up to
    /// `base_end`, then each label's lie together ([`Worn`]).
    indices: wgpu::Buffer,
    index_count: u32,
    skin_start: u32,
    base_end: u32,
    worn: Vec<Worn>,
    /// Joints of its skeleton (its palette's length).
    pub(super) joints: usize,
    /// Its parts.
    parts: usize,
    /// The sphere that holds it in every pose.
    bounds: Bounds,
    /// Its vertices, for posing on the CPU: the rigid parts', then the
    /// soft skin's (the last `skin_vertices`).
    cpu_template: Vec<Vertex>,
    skin_vertices: usize,
}

/// Each body's shadow caster: body `b` itself, or `stand_ins[b]` where that is of `b`'s shape.
///
/// `shapes` holds each body's [`GpuBody::shape`]: the same skeleton, parts and
/// labels with other triangles, which the palette, the parts' bits and the worn
/// parts' draws of `b`'s slots pose and pick alike. Other stand-ins are
/// ignored, with a warning.
pub(super) fn casters<S: PartialEq>(shapes: &[S], stand_ins: &[Option<usize>]) -> Vec<usize> {
    if stand_ins.iter().skip(shapes.len()).any(Option::is_some) {
        log::warn!(
            "renderer: shadow stand-ins given for bodies past the {} there are",
            shapes.len()
        );
    }
    (0..shapes.len())
        .map(|b| match stand_ins.get(b).copied().flatten() {
            Some(s) if shapes.get(s) == Some(&shapes[b]) => s,
            Some(s) => {
                log::warn!(
                    "renderer: body {s} cannot cast body {b}'s shadow: another skeleton, parts or labels"
                );
                b
            }
            None => b,
        })
        .collect()
}

impl GpuBody {
    /// Its joints, its parts (the soft skin counting as one) and each label's parts.
    ///
    /// A shadow caster standing in for it must share them.
    pub(super) fn shape(&self) -> (usize, usize, Vec<&[usize]>) {
        (self.joints, self.parts, self.labels())
    }

    /// Each label's parts, in the order of its worn parts' draws.
    fn labels(&self) -> Vec<&[usize]> {
        self.worn.iter().map(|w| w.parts.as_slice()).collect()
    }
}

/// Uploads the bodies (their rigid parts and soft skins).
///
/// # Panics
/// If a body has more than [`MAX_PARTS`] parts.
pub(super) fn upload(device: &wgpu::Device, models: &[&Model]) -> Vec<GpuBody> {
    let bodies: Vec<GpuBody> = models.iter().map(|m| GpuBody::new(device, m)).collect();
    log::debug!(
        "renderer: uploaded {} bodies, {} vertices, {} indices",
        bodies.len(),
        bodies.iter().map(|b| b.cpu_template.len()).sum::<usize>(),
        bodies.iter().map(|b| b.index_count as usize).sum::<usize>(),
    );
    bodies
}

impl GpuBody {
    fn new(device: &wgpu::Device, m: &Model) -> GpuBody {
        assert!(
            m.parts.len() <= MAX_PARTS,
            "a body has more than {MAX_PARTS} parts"
        );
        let mut vertices = rigid_vertices(m);
        let (mut indices, labelled) = by_label(m);
        let skin_start = indices.len() as u32;
        if let Some(skin) = &m.skin {
            let first = vertices.len() as u32;
            let skin_part = m.parts.len() as u32;
            for i in 0..skin.positions.len() {
                vertices.push(Vertex {
                    position: skin.positions[i].to_array(),
                    normal: skin.normals[i].to_array(),
                    color: skin.colour,
                    joints: skin.joints[i].map(u32::from),
                    weights: skin.weights[i],
                    part: skin_part,
                });
            }
            indices.extend(skin.indices.iter().map(|i| i + first));
        }
        let base_end = indices.len() as u32;
        let worn = labelled
            .into_iter()
            .map(|l| {
                let start = indices.len() as u32;
                indices.extend(l.triangles);
                Worn {
                    parts: l.parts,
                    indices: start..indices.len() as u32,
                }
            })
            .collect();
        GpuBody {
            vertices: buffers::with_contents(
                device,
                "body vertices",
                bytemuck::cast_slice(&vertices),
                wgpu::BufferUsages::VERTEX,
            ),
            indices: buffers::with_contents(
                device,
                "body indices",
                bytemuck::cast_slice(&indices),
                wgpu::BufferUsages::INDEX,
            ),
            index_count: indices.len() as u32,
            skin_start,
            base_end,
            worn,
            joints: m.skeleton.len(),
            parts: m.parts.len() + usize::from(m.skin.is_some()),
            bounds: Bounds::of(m),
            cpu_template: vertices,
            skin_vertices: m.skin.as_ref().map_or(0, |skin| skin.positions.len()),
        }
    }

    /// A vertex buffer of this body's vertices posed on the CPU.
    fn cpu_buffer(&self, device: &wgpu::Device, [rigid, skin]: [&Skinned; 2]) -> wgpu::Buffer {
        // The template's rigid vertices come first, the soft skin's after.
        let rigid_len = self.cpu_template.len() - self.skin_vertices;
        let vertices: Vec<Vertex> = self
            .cpu_template
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let (skinned, k) = if i < rigid_len {
                    (rigid, i)
                } else {
                    (skin, i - rigid_len)
                };
                let (p, n) = if k < skinned.positions.len().min(skinned.normals.len()) {
                    (
                        skinned.positions.get(k).to_array(),
                        skinned.normals.get(k).to_array(),
                    )
                } else {
                    (v.position, v.normal)
                };
                Vertex {
                    position: p,
                    normal: n,
                    joints: [0; 4],
                    weights: [1.0, 0.0, 0.0, 0.0],
                    ..*v
                }
            })
            .collect();
        buffers::with_contents(
            device,
            "cpu skinned",
            bytemuck::cast_slice(&vertices),
            wgpu::BufferUsages::VERTEX,
        )
    }
}

/// A label's parts of a body (a weapon, an armour: shown and hidden together) and their triangles.
///
/// The triangles are in the body's indices. A frame draws them only for the
/// characters wearing them (a hidden part costs a software rasteriser its
/// vertices even when its triangles are dropped).
#[derive(Debug)]
struct Worn {
    parts: Vec<usize>,
    indices: Range<u32>,
}

/// One label's parts of a model and their triangles' indices.
#[derive(Debug, Default)]
struct Labelled {
    parts: Vec<usize>,
    triangles: Vec<u32>,
}

/// The model's triangles of unlabelled parts, in mesh order, and those of
/// each label with its parts, by label.
fn by_label(m: &Model) -> (Vec<u32>, Vec<Labelled>) {
    let mut base = Vec::with_capacity(m.indices.len());
    let mut labelled: BTreeMap<&str, Labelled> = BTreeMap::new();
    for mesh in &m.meshes {
        let triangles = &m.indices[mesh.indices.start as usize..mesh.indices.end as usize];
        match &m.parts[mesh.part].label {
            None => base.extend_from_slice(triangles),
            Some(label) => {
                let l = labelled.entry(label.as_str()).or_default();
                if !l.parts.contains(&mesh.part) {
                    l.parts.push(mesh.part);
                }
                l.triangles.extend_from_slice(triangles);
            }
        }
    }
    (base, labelled.into_values().collect())
}

/// The rigid parts' vertices: one joint each, coloured and numbered by
/// the mesh they belong to.
fn rigid_vertices(model: &Model) -> Vec<Vertex> {
    let mut v: Vec<Vertex> = Vec::with_capacity(model.positions.len());
    let mut colour = vec![[0.5f32; 3]; model.positions.len()];
    let mut part = vec![0u32; model.positions.len()];
    for m in &model.meshes {
        for i in m.vertices.clone() {
            colour[i as usize] = m.colour;
            part[i as usize] = m.part as u32;
        }
    }
    for i in 0..model.positions.len() {
        v.push(Vertex {
            position: model.positions[i].to_array(),
            normal: model.normals[i].to_array(),
            color: colour[i],
            joints: [u32::from(model.vertex_joints[i]); 4],
            weights: [1.0, 0.0, 0.0, 0.0],
            part: part[i],
        });
    }
    v
}

/// The passes that draw a character, in the order of its slot within its body's run.
///
/// Those only the camera sees, then those both see, then those only the light's
/// box holds (shadows of characters out of view).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(super) enum Passes {
    /// The main pass only.
    Main,
    /// The main pass and the shadow pass.
    Both,
    /// The shadow pass only.
    Shadow,
}

impl Passes {
    /// Whether the shadow pass (`shadow`) or the main pass draws it.
    fn draws(self, shadow: bool) -> bool {
        self != if shadow { Passes::Main } else { Passes::Shadow }
    }
}

/// The characters to draw, in slot order, and the passes that draw each.
///
/// The GPU-skinned come first, grouped by body, then the CPU-skinned. A
/// character whose bounding sphere is outside both the camera's frustum and the
/// light's box (`sight`) is left out; one whose palette lacks its root is kept
/// in both.
pub(super) fn draw_order(
    characters: &[DrawCharacter<'_>],
    bodies: &[GpuBody],
    sight: &Sight,
) -> Vec<(usize, Passes)> {
    let mut order: Vec<(usize, Passes)> = characters
        .iter()
        .enumerate()
        .filter_map(|(i, c)| {
            let b = &bodies.get(c.body)?.bounds;
            let Some(root) = c.palette.get(b.root) else {
                return Some((i, Passes::Both));
            };
            let centre = root.transform_point3(b.root_rest);
            match sight.passes(centre, b.reach) {
                (true, false) => Some((i, Passes::Main)),
                (true, true) => Some((i, Passes::Both)),
                (false, true) => Some((i, Passes::Shadow)),
                (false, false) => None,
            }
        })
        .collect();
    order.sort_by_key(|&(i, passes)| (characters[i].cpu_skinned.is_some(), characters[i].body, passes));
    order
}

/// A run's worn parts' draws, for the main pass then the shadow pass, per label of the run's body.
///
/// For each label ([`GpuBody`]'s `worn`): the instance records, past the
/// order's slots, of the run's characters wearing it.
type PassRecords = [Vec<Range<u32>>; 2];

/// A frame's body draws.
pub(super) struct DrawPlan {
    /// Runs of one body, GPU-skinned: (body, the main pass's slots, the
    /// shadow pass's slots).
    runs: Vec<(usize, Range<u32>, Range<u32>)>,
    /// Per run, the instance records of its worn parts' draws.
    worn: Vec<PassRecords>,
    /// The slots whose records are repeated past the order's, in the order
    /// of `worn`'s ranges.
    pub(super) repeated: Vec<u32>,
    /// CPU-skinned characters: (body, slot, passes, posed vertices).
    cpu: Vec<(usize, u32, Passes, wgpu::Buffer)>,
}

impl DrawPlan {
    /// The draws of `frame`'s characters in `order` (from [`draw_order`];
    /// uploading the CPU-skinned ones' vertices).
    pub(super) fn new(
        device: &wgpu::Device,
        bodies: &[GpuBody],
        frame: &FrameDesc<'_>,
        order: &[(usize, Passes)],
    ) -> DrawPlan {
        let mut plan = DrawPlan {
            runs: Vec::new(),
            worn: Vec::new(),
            repeated: Vec::new(),
            cpu: Vec::new(),
        };
        for (slot, &(i, passes)) in order.iter().enumerate() {
            let slot = slot as u32;
            let c = &frame.characters[i];
            if let Some(skinned) = c.cpu_skinned {
                plan.cpu
                    .push((c.body, slot, passes, bodies[c.body].cpu_buffer(device, skinned)));
                continue;
            }
            let (main, shadow) = match plan.runs.last_mut() {
                Some((b, main, shadow)) if *b == c.body => (main, shadow),
                _ => {
                    plan.runs.push((c.body, slot..slot, slot..slot));
                    let (_, main, shadow) = plan.runs.last_mut().expect("just pushed");
                    (main, shadow)
                }
            };
            // Within a body's run the slots go Main, Both, Shadow: the
            // main pass's are a prefix, the shadow pass's a suffix.
            if passes.draws(false) {
                main.end = slot + 1;
            }
            if passes.draws(true) {
                if shadow.start == shadow.end {
                    shadow.start = slot;
                }
                shadow.end = slot + 1;
            }
        }
        let labels: Vec<Vec<&[usize]>> = bodies.iter().map(GpuBody::labels).collect();
        let shows = |slot: u32, part: usize| {
            let visible = frame.characters[order[slot as usize].0].visible;
            visible.get(part).copied().unwrap_or(false)
        };
        (plan.worn, plan.repeated) = worn_draws(&plan.runs, &labels, order.len() as u32, shows);
        plan
    }

    /// Draws every body the pass draws with the pass's `pipelines`; returns the draw calls.
    ///
    /// `shadow` picks the shadow pass, else the main pass (the scene bound,
    /// [`Scene::bind`](super::scene::Scene::bind)); the shadow pass draws a GPU-skinned body `b` with the mesh of
    /// body `casters[b]` ([`casters`]). Rigid and worn parts take the rigid
    /// pipeline, a soft skin the skin one; CPU-skinned characters, posed
    /// already and given an identity palette, the rigid one.
    pub(super) fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        bodies: &[GpuBody],
        casters: &[usize],
        (pipelines, shadow): (&BodyPipelines, bool),
    ) -> usize {
        let mut calls = 0;
        pass.set_pipeline(&pipelines.rigid);
        for ((b, main, shadows), worn) in self.runs.iter().zip(&self.worn) {
            let slots = if shadow { shadows } else { main };
            if slots.is_empty() {
                continue;
            }
            // A caster has its body's labels ([`casters`]).
            let body = &bodies[if shadow { casters[*b] } else { *b }];
            if body.skin_start > 0 {
                draw_body(pass, body, &body.vertices, 0..body.skin_start, slots.clone());
                calls += 1;
            }
            for (w, instances) in body.worn.iter().zip(&worn[usize::from(shadow)]) {
                if !instances.is_empty() {
                    draw_body(pass, body, &body.vertices, w.indices.clone(), instances.clone());
                    calls += 1;
                }
            }
            if body.skin_start < body.base_end {
                pass.set_pipeline(&pipelines.skin);
                draw_body(
                    pass,
                    body,
                    &body.vertices,
                    body.skin_start..body.base_end,
                    slots.clone(),
                );
                pass.set_pipeline(&pipelines.rigid);
                calls += 1;
            }
        }
        for (b, slot, passes, vertices) in &self.cpu {
            if passes.draws(shadow) {
                let body = &bodies[*b];
                draw_body(pass, body, vertices, 0..body.index_count, *slot..*slot + 1);
                calls += 1;
            }
        }
        calls
    }
}

/// The worn parts' instance records of every run, per pass and label, and the slots they repeat.
///
/// For each run (body, main pass's slots, shadow pass's slots), main pass then
/// shadow pass, and each label of the run's body (`labels[body]`: its parts):
/// the records of the run's slots whose character shows one of the label's
/// parts (`shows(slot, part)`), numbered from `first` on.
fn worn_draws(
    runs: &[(usize, Range<u32>, Range<u32>)],
    labels: &[Vec<&[usize]>],
    first: u32,
    shows: impl Fn(u32, usize) -> bool,
) -> (Vec<PassRecords>, Vec<u32>) {
    let mut repeated = Vec::new();
    let worn = runs
        .iter()
        .map(|(b, main, shadow)| {
            [main, shadow].map(|pass| {
                labels[*b]
                    .iter()
                    .map(|parts| {
                        let start = first + repeated.len() as u32;
                        repeated.extend(pass.clone().filter(|&slot| parts.iter().any(|&p| shows(slot, p))));
                        start..first + repeated.len() as u32
                    })
                    .collect()
            })
        })
        .collect();
    (worn, repeated)
}

/// One indexed draw of `triangles` of `body` from `vertices` (its own or
/// posed ones).
fn draw_body(
    pass: &mut wgpu::RenderPass<'_>,
    body: &GpuBody,
    vertices: &wgpu::Buffer,
    triangles: Range<u32>,
    instances: Range<u32>,
) {
    pass.set_vertex_buffer(0, vertices.slice(..));
    pass.set_index_buffer(body.indices.slice(..), wgpu::IndexFormat::Uint32);
    pass.draw_indexed(triangles, 0, instances);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The knight's triangles regrouped: every one once, the unlabelled parts' first.
    ///
    /// Then one group per label (by name) of exactly the parts bearing it.
    #[test]
    fn a_bodys_triangles_are_grouped_by_label() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/bodies/knight");
        let m = Model::load(&dir.join("knight.obj"), &dir.join("knight.pts")).unwrap();
        let (base, labelled) = by_label(&m);
        let mut all: Vec<[u32; 3]> = base
            .chunks(3)
            .chain(labelled.iter().flat_map(|l| l.triangles.chunks(3)))
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        let mut want: Vec<[u32; 3]> = m.indices.chunks(3).map(|t| [t[0], t[1], t[2]]).collect();
        all.sort_unstable();
        want.sort_unstable();
        assert_eq!(all, want);
        let label = |p: usize| m.parts[p].label.as_deref();
        let names: Vec<&str> = labelled.iter().map(|l| label(l.parts[0]).unwrap()).collect();
        assert!(names.windows(2).all(|w| w[0] < w[1]), "{names:?}");
        assert!(names.contains(&"mace") && names.contains(&"shield"), "{names:?}");
        for group in &labelled {
            let l = label(group.parts[0]);
            let bearing: Vec<usize> = (0..m.parts.len()).filter(|&p| label(p) == l).collect();
            assert_eq!(group.parts, bearing, "{l:?}");
        }
        let unlabelled = |t: &[u32]| {
            m.meshes
                .iter()
                .any(|me| me.vertices.contains(&t[0]) && label(me.part).is_none())
        };
        assert!(base.chunks(3).all(unlabelled));
    }

    /// Two runs of one body each; the first's body has two labels, the
    /// second's none. Slots 0 to 3 are body 0's (main 0..3, shadow 1..4),
    /// 4 and 5 body 1's. Slot 1 shows label 0 (part 2), slots 1 and 3 label
    /// 1 (parts 4 and 5, slot 3 only part 5): each pass's records list
    /// exactly those, numbered past the 6 slots in order.
    #[test]
    fn worn_parts_are_drawn_for_the_characters_wearing_them() {
        let runs = [(0, 0..3, 1..4), (1, 4..6, 4..6)];
        let (label0, label1) = ([2usize], [4usize, 5]);
        let labels = vec![vec![&label0[..], &label1[..]], vec![]];
        let shown = [(1, 2), (1, 4), (3, 5)];
        let (worn, repeated) = worn_draws(&runs, &labels, 6, |slot, part| shown.contains(&(slot, part)));
        assert_eq!(repeated, vec![1, 1, 1, 1, 3]);
        assert_eq!(worn[0], [vec![6..7, 7..8], vec![8..9, 9..11]]);
        assert_eq!(worn[1], [vec![], vec![]]);
    }

    #[test]
    fn a_stand_in_casts_a_shadow_only_for_a_body_of_its_shape() {
        // Bodies 0 and 1 share a shape (a body and its far model), 2 has
        // other parts; the entry for a fourth body, which there is not,
        // and a stand-in past the bodies change nothing.
        let shapes = [(20, 12, vec![3]), (20, 12, vec![3]), (20, 11, vec![3])];
        let stand_ins = [Some(1), None, Some(0), Some(7)];
        assert_eq!(casters(&shapes, &stand_ins), vec![1, 1, 2]);
        assert_eq!(casters(&shapes, &[]), vec![0, 1, 2]);
        assert_eq!(casters(&shapes, &[Some(9)]), vec![0, 1, 2]);
        // As many parts, but labelled otherwise: not a stand-in.
        let labelled = [(20, 12, vec![3]), (20, 12, vec![4])];
        assert_eq!(casters(&labelled, &[Some(1)]), vec![0, 1]);
    }
}
