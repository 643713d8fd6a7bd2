//! Forward kinematics over a chosen run of a skeleton's joints, laid out for it.

use glam::{DQuat, DVec3};

use crate::pair::{DQuatLanes, DVec3Lanes, Pair};
use crate::skeleton::{JointId, Skeleton};

/// A parents-first run of a skeleton's joints, each beside its parent and
/// its rest bone: [`super::joint_positions`] over those joints alone, reading
/// nothing of the skeleton. Built once (it allocates), run every frame (it
/// does not).
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    links: Vec<Link>,
    /// One more than the largest joint of the chain: the slices' least length.
    span: usize,
}

/// A joint of a [`Chain`].
#[derive(Debug, Clone, Copy, PartialEq)]
struct Link {
    joint: JointId,
    /// Its parent; `None` for the root.
    parent: Option<JointId>,
    /// Its rest bone, `rest(joint) - rest(parent)`; the root's rest position.
    bone: DVec3,
}

impl Chain {
    /// The chain of `order`'s joints of `skeleton`, in that order; `None`
    /// unless `order` names joints of the skeleton, each once, each after
    /// its parent, holding every parent of a joint it holds (a parents-first
    /// run of the skeleton's order, such as [`Skeleton::order`] itself or a
    /// subset of it).
    #[must_use]
    pub fn new(skeleton: &Skeleton, order: &[JointId]) -> Option<Chain> {
        let mut placed = vec![false; skeleton.len()];
        let mut links = Vec::with_capacity(order.len());
        for &j in order {
            if j >= skeleton.len() || placed[j] {
                return None;
            }
            let parent = skeleton.parent(j);
            if parent.is_some_and(|p| !placed[p]) {
                return None;
            }
            placed[j] = true;
            let bone = parent.map_or(skeleton.joints()[j].rest, |_| skeleton.bone(j));
            links.push(Link {
                joint: j,
                parent,
                bone,
            });
        }
        let span = order.iter().max().map_or(0, |&j| j + 1);
        Some(Chain { links, span })
    }

    /// Its joints, in the order they are placed.
    pub fn joints(&self) -> impl ExactSizeIterator<Item = JointId> + '_ {
        self.links.iter().map(|l| l.joint)
    }

    /// How many joints it holds.
    #[must_use]
    pub fn len(&self) -> usize {
        self.links.len()
    }

    /// Whether it holds no joint.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.links.is_empty()
    }

    /// [`super::joint_positions`] of the chain's joints, into caller-owned
    /// `worlds` and `positions` (indexed by [`JointId`]): `W(j) = W(parent) ·
    /// L(j)`, `pos(j) = pos(parent) + W(j) · bone(j)`, the root at its rest
    /// position plus `root_offset`. The same operations joint by joint, so
    /// the same bits for those joints; the others' entries are left as they
    /// were. Allocates nothing.
    ///
    /// # Panics
    /// If a slice is shorter than one more than the chain's largest joint.
    pub fn place(&self, locals: &[DQuat], root_offset: DVec3, worlds: &mut [DQuat], positions: &mut [DVec3]) {
        let (locals, worlds, positions) = (
            &locals[..self.span],
            &mut worlds[..self.span],
            &mut positions[..self.span],
        );
        for link in &self.links {
            let j = link.joint;
            match link.parent {
                Some(p) => {
                    let w = worlds[p] * locals[j];
                    worlds[j] = w;
                    positions[j] = positions[p] + w * link.bone;
                }
                None => {
                    worlds[j] = locals[j];
                    positions[j] = link.bone + root_offset;
                }
            }
        }
    }

    /// [`Chain::place`] of two bodies of this chain at once, one a lane
    /// ([`crate::pair`]: each lane the bits of [`Chain::place`] of its body
    /// alone): `locals` and `root_offsets` each body's, into caller-owned
    /// `worlds` and `positions` of lanes (indexed by [`JointId`]; lane `k`
    /// body `k`'s). The others' entries are left as they were. Allocates
    /// nothing.
    ///
    /// # Panics
    /// If a slice is shorter than one more than the chain's largest joint.
    pub fn place_pair(
        &self,
        locals: [&[DQuat]; 2],
        root_offsets: [DVec3; 2],
        worlds: &mut [DQuatLanes<Pair>],
        positions: &mut [DVec3Lanes<Pair>],
    ) {
        let span = self.span;
        let (l0, l1) = (&locals[0][..span], &locals[1][..span]);
        let (worlds, positions) = (&mut worlds[..span], &mut positions[..span]);
        for link in &self.links {
            let j = link.joint;
            let local = DQuatLanes::lanes([l0[j], l1[j]]);
            match link.parent {
                Some(p) => {
                    let w = worlds[p] * local;
                    worlds[j] = w;
                    positions[j] = positions[p] + w.rotate(DVec3Lanes::splat(link.bone));
                }
                None => {
                    worlds[j] = local;
                    positions[j] = DVec3Lanes::lanes(root_offsets.map(|o| link.bone + o));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::joint_positions;

    fn arm() -> Skeleton {
        Skeleton::parse(
            "arm.pts",
            b"hip - 0 1 0\nspine hip 0 1.5 0\nhand spine 0.5 1.5 0\nleg hip 0 0 0.2\n",
        )
        .unwrap()
    }

    #[test]
    fn a_chain_places_its_joints_on_the_bits_of_the_whole_body() {
        let skeleton = arm();
        let locals: Vec<DQuat> = (0..skeleton.len())
            .map(|j| {
                DQuat::from_axis_angle(
                    DVec3::new(1.0, 2.0, 0.5 + j as f64).normalize(),
                    0.3 + 0.7 * j as f64,
                )
            })
            .collect();
        let offset = DVec3::new(0.1, -0.2, 0.3);
        let n = skeleton.len();
        let (mut worlds, mut positions) = (vec![DQuat::IDENTITY; n], vec![DVec3::ZERO; n]);
        joint_positions(&skeleton, &locals, offset, &mut worlds, &mut positions);
        let whole = Chain::new(&skeleton, skeleton.order()).unwrap();
        let (mut w, mut p) = (vec![DQuat::NAN; n], vec![DVec3::NAN; n]);
        whole.place(&locals, offset, &mut w, &mut p);
        assert_eq!(w, worlds);
        assert_eq!(p, positions);
        // The hip, the spine and the hand alone: the leg left as it was.
        let (hip, spine, hand, leg) = (0, 1, 2, 3);
        let some = Chain::new(&skeleton, &[hip, spine, hand]).unwrap();
        assert_eq!(some.joints().collect::<Vec<_>>(), [hip, spine, hand]);
        let (mut w, mut p) = (vec![DQuat::NAN; n], vec![DVec3::NAN; n]);
        some.place(&locals, offset, &mut w, &mut p);
        for j in [hip, spine, hand] {
            assert_eq!(
                (w[j].to_array(), p[j].to_array()),
                (worlds[j].to_array(), positions[j].to_array())
            );
        }
        assert!(p[leg].is_nan() && w[leg].is_nan());
        // The hand held out: 0.5 along +x from the spine, at rest.
        let rest = vec![DQuat::IDENTITY; n];
        some.place(&rest, DVec3::ZERO, &mut w, &mut p);
        assert_eq!(p[hand], DVec3::new(0.5, 1.5, 0.0));
    }

    #[test]
    fn two_bodies_placed_at_once_have_the_bits_of_each_alone() {
        let skeleton = arm();
        let n = skeleton.len();
        let turns = |seed: f64| -> Vec<DQuat> {
            (0..n)
                .map(|j| {
                    DQuat::from_axis_angle(
                        DVec3::new(seed, 1.0, j as f64).normalize(),
                        seed * (1.0 + j as f64),
                    )
                })
                .collect()
        };
        let (a, b) = (turns(0.37), turns(-1.9));
        let offsets = [DVec3::new(0.1, 0.2, 0.3), DVec3::new(-3.0, 0.5, 7.0)];
        for chain in [
            Chain::new(&skeleton, skeleton.order()).unwrap(),
            Chain::new(&skeleton, &[0, 1, 2]).unwrap(),
        ] {
            let mut worlds = vec![DQuatLanes::splat(DQuat::NAN); n];
            let mut positions = vec![DVec3Lanes::splat(DVec3::NAN); n];
            chain.place_pair([&a, &b], offsets, &mut worlds, &mut positions);
            for (k, locals) in [&a, &b].into_iter().enumerate() {
                let (mut w, mut p) = (vec![DQuat::NAN; n], vec![DVec3::NAN; n]);
                chain.place(locals, offsets[k], &mut w, &mut p);
                for j in 0..n {
                    assert_eq!(
                        worlds[j].lane(k).to_array().map(f64::to_bits),
                        w[j].to_array().map(f64::to_bits)
                    );
                    assert_eq!(
                        positions[j].lane(k).to_array().map(f64::to_bits),
                        p[j].to_array().map(f64::to_bits)
                    );
                }
            }
        }
    }

    #[test]
    fn a_chain_needs_every_parent_first_and_each_joint_once() {
        let skeleton = arm();
        assert!(Chain::new(&skeleton, &[1, 2]).is_none(), "no hip");
        assert!(Chain::new(&skeleton, &[0, 2, 1]).is_none(), "hand before spine");
        assert!(Chain::new(&skeleton, &[0, 0]).is_none(), "twice");
        assert!(Chain::new(&skeleton, &[0, 9]).is_none(), "not a joint");
        let empty = Chain::new(&skeleton, &[]).unwrap();
        assert!(empty.is_empty());
        assert_eq!(empty.joints().len(), 0);
        empty.place(&[], DVec3::ZERO, &mut [], &mut []);
    }
}
