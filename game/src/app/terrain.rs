//! The terrain's mesh: each raised piece of [`sim::world::terrain::PIECES`]
//! as a solid from the ground up to its top (flat, or sloping for the
//! ramp), drawn as one more body with a single joint that never moves, so
//! it casts and receives shadows like the characters.

use engine::Skeleton;
use engine::model::{Model, ObjObject};
use glam::Vec3;
use sim::world::terrain::{PIECES, Piece};

/// Stone grey.
const COLOUR: [f32; 3] = [0.56, 0.53, 0.49];

/// The terrain as a model: one part, `ground`, on the one joint `ground`.
#[must_use]
pub fn model() -> Model {
    let skeleton = Skeleton::parse("terrain", b"ground - 0 0 0\n").expect("a one-joint skeleton parses");
    let (mut positions, mut normals, mut indices) = (Vec::new(), Vec::new(), Vec::new());
    for piece in &PIECES {
        for face in faces(piece) {
            // A ramp's low end has no side.
            let Some(normal) = (face[2] - face[0]).cross(face[3] - face[1]).try_normalize() else {
                continue;
            };
            let base = (positions.len() / 3) as u32;
            for corner in face {
                positions.extend_from_slice(&corner.to_array());
                normals.extend_from_slice(&normal.to_array());
            }
            indices.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
        }
    }
    let ground = ObjObject {
        name: "ground".to_owned(),
        line: 0,
        positions,
        normals,
        indices,
        colour: COLOUR,
    };
    Model::from_objects("terrain", skeleton, vec![ground]).expect("the terrain's mesh is whole")
}

/// The faces of a piece that show, each four corners counter-clockwise
/// seen from outside: the top and the four sides (not the bottom).
fn faces(p: &Piece) -> [[Vec3; 4]; 5] {
    let (x0, x1) = (p.x.0 as f32, p.x.1 as f32);
    let (z0, z1) = (p.z.0 as f32, p.z.1 as f32);
    let (h0, h1) = (p.top.0 as f32, p.top.1 as f32);
    let v = Vec3::new;
    [
        // Top, facing up (its height h0 at x0, h1 at x1).
        [v(x0, h0, z1), v(x1, h1, z1), v(x1, h1, z0), v(x0, h0, z0)],
        // -X side.
        [v(x0, 0.0, z0), v(x0, 0.0, z1), v(x0, h0, z1), v(x0, h0, z0)],
        // +X side.
        [v(x1, 0.0, z1), v(x1, 0.0, z0), v(x1, h1, z0), v(x1, h1, z1)],
        // -Z side.
        [v(x1, 0.0, z0), v(x0, 0.0, z0), v(x0, h0, z0), v(x1, h1, z0)],
        // +Z side.
        [v(x0, 0.0, z1), v(x1, 0.0, z1), v(x1, h1, z1), v(x0, h0, z1)],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_face_looks_outward_and_the_top_is_the_ground_height() {
        for p in &PIECES {
            let centre = Vec3::new(
                ((p.x.0 + p.x.1) / 2.0) as f32,
                ((p.top.0 + p.top.1) / 4.0) as f32,
                ((p.z.0 + p.z.1) / 2.0) as f32,
            );
            for face in faces(p) {
                let n = (face[2] - face[0]).cross(face[3] - face[1]);
                if n.length() < 1e-9 {
                    continue;
                }
                let mid = face.iter().copied().sum::<Vec3>() / 4.0;
                assert!(n.dot(mid - centre) > 0.0, "{p:?}: a face looks inward");
            }
            let top = faces(p)[0];
            for c in top {
                let t = ((f64::from(c.x) - p.x.0) / (p.x.1 - p.x.0)).clamp(0.0, 1.0);
                let h = p.top.0 + (p.top.1 - p.top.0) * t;
                assert!((f64::from(c.y) - h).abs() < 1e-6, "{p:?}: top at {c}, piece {h}");
            }
            // The middle of the top is the ground the feet stand on.
            let mid = top.iter().copied().sum::<Vec3>() / 4.0;
            let h = sim::world::ground_height(f64::from(mid.x), f64::from(mid.z));
            assert!(
                (f64::from(mid.y) - h).abs() < 1e-6,
                "{p:?}: top at {mid}, ground {h}"
            );
        }
        let m = model();
        assert_eq!(m.parts.len(), 1);
        // Five faces of four corners a piece, but the ramp's missing end.
        assert_eq!(m.positions.len(), (PIECES.len() * 5 - 1) * 4);
    }
}
