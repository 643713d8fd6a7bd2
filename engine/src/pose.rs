//! Canonical pose rotations (D3): every pose expressed once against the reference pose.
//!
//! The extraction is the paper's recursive one.

use glam::{DQuat, DVec3};

use crate::rotation::swing;
use crate::skeleton::{JointId, PointFileError, Skeleton};

mod chain;

pub use chain::Chain;

/// One extreme pose of a skeleton, as canonical local rotations.
///
/// Built from the pose's point file against the rest skeleton `R`:
/// `W_P(root) = I`, `W_P(j) = S_j · W_P(parent)` with `S_j` the [`swing`]
/// taking the parent-carried reference bone `W_P(parent) · (rest(j) − rest(parent))`
/// onto the pose's bone, and `L_P(j) = W_P(parent)⁻¹ · W_P(j)`. Expressed
/// against `R`, not pose to pose, chained transitions do not twist (tested in
/// [`crate::transition`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    /// The pose's file, as named when loading (the reference's own path for
    /// [`Pose::rest`]).
    pub name: String,
    /// `L_P(j)` per joint, indexed by [`JointId`]; the root's is the identity.
    /// Unit quaternions with `w ≥ 0`.
    pub locals: Vec<DQuat>,
    /// The root's position in this pose minus its reference position.
    pub root_offset: DVec3,
}

impl Pose {
    /// The reference pose itself: identity rotations, no root offset.
    #[must_use]
    pub fn rest(skeleton: &Skeleton) -> Pose {
        Pose {
            name: skeleton.path().to_owned(),
            locals: vec![DQuat::IDENTITY; skeleton.len()],
            root_offset: DVec3::ZERO,
        }
    }

    /// The canonical rotations of `pose` against `rest` (D3).
    ///
    /// Fails, naming `pose`'s file and line, when `pose` does not have the
    /// same joints with the same parents as `rest`. Bone lengths may differ
    /// from the reference's: only directions are read.
    pub fn from_skeleton(rest: &Skeleton, pose: &Skeleton) -> Result<Pose, PointFileError> {
        let positions = rest.positions_of(pose)?;
        let mut locals = vec![DQuat::IDENTITY; rest.len()];
        let mut worlds = vec![DQuat::IDENTITY; rest.len()];
        canonical_rotations(rest, &positions, &mut worlds, &mut locals);
        Ok(Pose {
            name: pose.path().to_owned(),
            locals,
            root_offset: positions[rest.root()] - rest.joints()[rest.root()].rest,
        })
    }
}

/// The paper's recursive extraction from the reference pose (D3).
///
/// Writes into caller-owned `worlds` (`W_P`) and `locals` (`L_P`), both indexed
/// by [`JointId`]; `positions` are the pose's joint positions by [`JointId`]. A
/// joint on its parent (a zero bone, which point files exclude) gets the
/// identity swing.
///
/// # Panics
/// If a slice's length differs from `skeleton.len()`.
pub fn canonical_rotations(
    skeleton: &Skeleton,
    positions: &[DVec3],
    worlds: &mut [DQuat],
    locals: &mut [DQuat],
) {
    assert_eq!(positions.len(), skeleton.len());
    assert_eq!(worlds.len(), skeleton.len());
    assert_eq!(locals.len(), skeleton.len());
    for &j in skeleton.order() {
        let Some(p) = skeleton.parent(j) else {
            worlds[j] = DQuat::IDENTITY;
            locals[j] = DQuat::IDENTITY;
            continue;
        };
        let carried = worlds[p] * skeleton.bone(j);
        let target = positions[j] - positions[p];
        let world = (swing(carried, target) * worlds[p]).normalize();
        worlds[j] = world;
        locals[j] = positive_w((worlds[p].conjugate() * world).normalize());
    }
}

/// `q` or `-q`, whichever has `w ≥ 0` (the same rotation).
#[must_use]
pub fn positive_w(q: DQuat) -> DQuat {
    if q.w < 0.0 { -q } else { q }
}

/// World rotations `W(j) = W(parent) · L(j)` from local ones, into caller-owned `worlds`.
///
/// Computed over the skeleton's parents-first order.
///
/// # Panics
/// If a slice's length differs from `skeleton.len()`.
pub fn world_rotations(skeleton: &Skeleton, locals: &[DQuat], worlds: &mut [DQuat]) {
    assert_eq!(locals.len(), skeleton.len());
    assert_eq!(worlds.len(), skeleton.len());
    for &j in skeleton.order() {
        worlds[j] = match skeleton.parent(j) {
            Some(p) => worlds[p] * locals[j],
            None => locals[j],
        };
    }
}

/// Forward kinematics of the joints (D4), computed from the reference coordinates.
///
/// `pos(root) = rest(root) + offset`, `pos(j) = pos(parent) + W(j) · (rest(j) − rest(parent))`,
/// into caller-owned `worlds` and `positions`.
///
/// # Panics
/// If a slice's length differs from `skeleton.len()`.
pub fn joint_positions(
    skeleton: &Skeleton,
    locals: &[DQuat],
    root_offset: DVec3,
    worlds: &mut [DQuat],
    positions: &mut [DVec3],
) {
    world_rotations(skeleton, locals, worlds);
    assert_eq!(positions.len(), skeleton.len());
    for &j in skeleton.order() {
        positions[j] = match skeleton.parent(j) {
            Some(p) => positions[p] + worlds[j] * skeleton.bone(j),
            None => skeleton.joints()[j].rest + root_offset,
        };
    }
}

/// The length of every bone of `positions` (0 for the root), by [`JointId`].
#[must_use]
pub fn bone_lengths(skeleton: &Skeleton, positions: &[DVec3]) -> Vec<f64> {
    (0..skeleton.len())
        .map(|j: JointId| {
            skeleton
                .parent(j)
                .map_or(0.0, |p| (positions[j] - positions[p]).length())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotation::AxisAngle;
    use std::f64::consts::FRAC_PI_2;

    fn paper() -> (Skeleton, Skeleton) {
        let rest = Skeleton::parse("rest.pts", b"j1 - 0 0 0\nj2 j1 0 1 0\nj3 j2 0 2 0\n").unwrap();
        let b = Skeleton::parse("b.pts", b"j1 - 0 0 0\nj2 j1 1 0 0\nj3 j2 1 0 1\n").unwrap();
        (rest, b)
    }

    #[test]
    fn the_papers_example_has_the_hand_worked_rotations() {
        let (rest, b) = paper();
        let pose = Pose::from_skeleton(&rest, &b).unwrap();
        assert_eq!(pose.locals[0], DQuat::IDENTITY);
        let j2 = AxisAngle::from_quat(pose.locals[1]);
        assert!((j2.angle - FRAC_PI_2).abs() < 1e-12);
        assert!((j2.axis - DVec3::NEG_Z).length() < 1e-12);
        let j3 = AxisAngle::from_quat(pose.locals[2]);
        assert!((j3.angle - FRAC_PI_2).abs() < 1e-12);
        assert!((j3.axis - DVec3::X).length() < 1e-12, "{}", j3.axis);
    }

    #[test]
    fn forward_kinematics_reaches_the_pose() {
        let (rest, b) = paper();
        let pose = Pose::from_skeleton(&rest, &b).unwrap();
        let mut worlds = vec![DQuat::IDENTITY; 3];
        let mut positions = vec![DVec3::ZERO; 3];
        joint_positions(&rest, &pose.locals, pose.root_offset, &mut worlds, &mut positions);
        let want = rest.positions_of(&b).unwrap();
        for (p, w) in positions.iter().zip(&want) {
            assert!((*p - *w).length() < 1e-12, "{p} vs {w}");
        }
        assert_eq!(bone_lengths(&rest, &positions), vec![0.0, 1.0, 1.0]);
    }

    #[test]
    fn the_rest_pose_is_the_identity() {
        let (rest, _) = paper();
        let pose = Pose::from_skeleton(&rest, &rest).unwrap();
        assert_eq!(pose, Pose::rest(&rest));
    }

    #[test]
    fn a_bone_folded_back_onto_its_parent_turns_by_pi() {
        let rest = Skeleton::parse("r.pts", b"a - 0 0 0\nb a 0 1 0\nc b 0 2 0\n").unwrap();
        let fold = Skeleton::parse("f.pts", b"a - 0 0 0\nb a 0 1 0\nc b 0 0.5 0\n").unwrap();
        let pose = Pose::from_skeleton(&rest, &fold).unwrap();
        let c = AxisAngle::from_quat(pose.locals[2]);
        assert!((c.angle - std::f64::consts::PI).abs() < 1e-12);
        assert!(c.axis.dot(DVec3::Y).abs() < 1e-12);
        assert!(pose.locals.iter().all(|q| !q.is_nan()));
    }

    #[test]
    fn the_root_offset_follows_the_pose() {
        let rest = Skeleton::parse("r.pts", b"a - 0 1 0\nb a 0 2 0\n").unwrap();
        let moved = Skeleton::parse("m.pts", b"a - 1 1.5 -2\nb a 1 2.5 -2\n").unwrap();
        let pose = Pose::from_skeleton(&rest, &moved).unwrap();
        assert_eq!(pose.root_offset, DVec3::new(1.0, 0.5, -2.0));
        assert_eq!(pose.locals[1], DQuat::IDENTITY);
    }
}
