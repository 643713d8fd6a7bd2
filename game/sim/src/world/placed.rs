//! Where a character's joints stand in the world, on its body's own skeleton (D6).
//!
//! Also the ground under them.
//!
//! The world keeps rotations of the skeleton's joints and a root offset at
//! the skeleton's scale; a body has its own bone lengths. Placing a
//! character retargets its rotations onto the body's joints
//! ([`engine::Retarget::gather`], [`engine::Retarget::root_offset`]),
//! runs forward kinematics in f64 on the body's point file
//! ([`engine::pose::joint_positions`]), then turns the result by the
//! heading about +Y and moves it to the character's position. Everything
//! is f64 and the same bits in every build, like the tick itself.

use engine::pair::{DQuatLanes, DVec3Lanes, Pair};
use engine::pose::Chain;
use engine::{JointId, Skeleton};
use glam::{DQuat, DVec3};

use super::Character;
use crate::content::Content;

/// Places characters' joints in the world.
///
/// Each body's own skeleton is loaded once, and scratch buffers are reused for
/// every character.
#[derive(Debug, Clone)]
pub struct Placer {
    skeletons: Vec<Skeleton>,
    /// Per body, the joints of [`Placer::place_touched`] in the order
    /// forward kinematics visits them.
    touched: Vec<Chain>,
    /// Per body, each joint a blade of it is carried by, with the chain of
    /// that joint and those above it ([`Placer::place_held`]).
    held: Vec<Vec<(JointId, Chain)>>,
    /// A character's current rotations (skeleton joints), where its legs
    /// are solved.
    now: Vec<DQuat>,
    locals: Vec<DQuat>,
    worlds: Vec<DQuat>,
    positions: Vec<DVec3>,
    /// For [`Placer::place_touched_pair`]: the second body's rotations and
    /// positions, and both bodies' world rotations and positions in lanes.
    second_locals: Vec<DQuat>,
    second_positions: Vec<DVec3>,
    pair_worlds: Vec<DQuatLanes<Pair>>,
    pair_positions: Vec<DVec3Lanes<Pair>>,
}

impl Placer {
    /// Scratch for the bodies of `content`, each with its own skeleton
    /// ([`crate::body::BodyDef::own`]).
    #[must_use]
    pub fn new(content: &Content) -> Placer {
        let skeletons: Vec<Skeleton> = content.bodies.iter().map(|b| b.own.clone()).collect();
        let most = skeletons.iter().map(Skeleton::len).max().unwrap_or(0);
        let touched = content
            .bodies
            .iter()
            .zip(&skeletons)
            .map(|(def, skeleton)| {
                let ends = def.capsules.iter().map(|k| k.joint);
                chain_of(skeleton, ends.chain(blade_joints(def)))
            })
            .collect();
        let held = content
            .bodies
            .iter()
            .zip(&skeletons)
            .map(|(def, skeleton)| {
                let mut joints: Vec<JointId> = blade_joints(def).collect();
                joints.sort_unstable();
                joints.dedup();
                joints
                    .into_iter()
                    .map(|j| (j, chain_of(skeleton, std::iter::once(j))))
                    .collect()
            })
            .collect();
        Placer {
            skeletons,
            touched,
            held,
            now: Vec::with_capacity(content.skeleton.len()),
            locals: vec![DQuat::IDENTITY; most],
            worlds: vec![DQuat::IDENTITY; most],
            positions: vec![DVec3::ZERO; most],
            second_locals: vec![DQuat::IDENTITY; most],
            second_positions: vec![DVec3::ZERO; most],
            pair_worlds: vec![DQuatLanes::splat(DQuat::IDENTITY); most],
            pair_positions: vec![DVec3Lanes::splat(DVec3::ZERO); most],
        }
    }

    /// The skeleton of body `body` (an index into `content.bodies`): its
    /// joints in its point file's order.
    #[must_use]
    pub fn skeleton(&self, body: usize) -> &Skeleton {
        &self.skeletons[body]
    }

    /// The body's skeleton and the world position of every joint of
    /// `character`'s body, both in the body's point-file order. Allocates
    /// nothing.
    ///
    /// # Panics
    /// If the character's body or rotations do not come from the `content`
    /// this placer was built from.
    pub fn place(&mut self, character: &Character, content: &Content) -> (&Skeleton, &[DVec3]) {
        self.place_now(character, content);
        let n = self.skeletons[character.body].len();
        (&self.skeletons[character.body], &self.positions[..n])
    }

    /// [`Placer::place`], with the world rotation of every body joint beside
    /// its position (as [`Placer::place_with`] gives them).
    pub fn place_now(&mut self, character: &Character, content: &Content) -> (&[DVec3], &[DQuat]) {
        let mut now = std::mem::take(&mut self.now);
        let locals = character.locals_now(&mut now);
        self.place_with(character, locals, character.root_offset, content);
        self.now = now;
        let n = self.skeletons[character.body].len();
        (&self.positions[..n], &self.worlds[..n])
    }

    /// [`Placer::place_now`] of the joints blows meet: the world position of
    /// every joint a capsule of `character`'s body ends at or starts from,
    /// every joint a blade of it is carried by, and every joint above those,
    /// with the world rotation of `held` (one of them) if asked; the other
    /// joints' positions are left as they were. Allocates nothing.
    ///
    /// The same bits as [`Placer::place_now`] for those joints: the same
    /// forward kinematics, joint by joint, on fewer joints.
    ///
    /// # Panics
    /// As [`Placer::place`]. `held` must be one of those joints (checked in
    /// debug builds; else its rotation is a stale one).
    pub(crate) fn place_touched(
        &mut self,
        character: &Character,
        content: &Content,
        held: Option<JointId>,
    ) -> (&[DVec3], Option<DQuat>) {
        let n = self.skeletons[character.body].len();
        let retarget = &content.bodies[character.body].retarget;
        let touched = &self.touched[character.body];
        gather_touched(touched, retarget, character, &mut self.now, &mut self.locals);
        touched.place(
            &self.locals[..n],
            retarget.root_offset(character.root_offset),
            &mut self.worlds[..n],
            &mut self.positions[..n],
        );
        let turn = character.turn();
        for j in touched.joints() {
            self.positions[j] = turn * self.positions[j] + character.position;
        }
        let held = held.map(|h| {
            debug_assert_touched(touched, h);
            turn * self.worlds[h]
        });
        (&self.positions[..n], held)
    }

    /// Where `character`'s joint `held` (one a blade of its body is carried
    /// by) stands in the world, and its world rotation: the bits of
    /// [`Placer::place_now`] for that joint, by forward kinematics down to it
    /// alone. Allocates nothing.
    ///
    /// # Panics
    /// As [`Placer::place`]; also if no blade of the body is carried by `held`.
    pub(crate) fn place_held(
        &mut self,
        character: &Character,
        content: &Content,
        held: JointId,
    ) -> (DVec3, DQuat) {
        let mut now = std::mem::take(&mut self.now);
        let locals = character.locals_now(&mut now);
        let placed = self.place_held_with(character, locals, character.root_offset, content, held);
        self.now = now;
        placed
    }

    /// [`Placer::place_held`] of `character` with other rotations and root
    /// offset (skeleton joints, skeleton scale): the bits of
    /// [`Placer::place_with`] for that joint. Allocates nothing.
    ///
    /// # Panics
    /// As [`Placer::place_held`]; also if `locals` is not one rotation a
    /// skeleton joint.
    pub(crate) fn place_held_with(
        &mut self,
        character: &Character,
        locals: &[DQuat],
        root_offset: DVec3,
        content: &Content,
        held: JointId,
    ) -> (DVec3, DQuat) {
        let n = self.skeletons[character.body].len();
        let retarget = &content.bodies[character.body].retarget;
        let chain = held_chain(&self.held[character.body], held);
        gather(chain, retarget, locals, &mut self.locals);
        chain.place(
            &self.locals[..n],
            retarget.root_offset(root_offset),
            &mut self.worlds[..n],
            &mut self.positions[..n],
        );
        let turn = character.turn();
        (
            turn * self.positions[held] + character.position,
            turn * self.worlds[held],
        )
    }

    /// The joints [`Placer::place_held`] of body `body`'s joint `held` reads
    /// the rotations of (body joints: `held` and those above it).
    ///
    /// # Panics
    /// As [`Placer::place_held`].
    pub(crate) fn held_joints(&self, body: usize, held: JointId) -> impl Iterator<Item = JointId> + '_ {
        held_chain(&self.held[body], held).joints()
    }

    /// [`Placer::place_touched`] of two characters of one body at once, in
    /// the two lanes of [`engine::pair`]: the same bits as one at a time.
    /// Gives each one's positions, and its held joint's world rotation if
    /// asked. Allocates nothing.
    ///
    /// # Panics
    /// As [`Placer::place_touched`]; also if the two have different bodies.
    pub(crate) fn place_touched_pair(
        &mut self,
        characters: [&Character; 2],
        content: &Content,
        held: [Option<JointId>; 2],
    ) -> ([&[DVec3]; 2], [Option<DQuat>; 2]) {
        let body = characters[0].body;
        assert_eq!(characters[1].body, body, "a pair placed at once has one body");
        let n = self.skeletons[body].len();
        let retarget = &content.bodies[body].retarget;
        let touched = &self.touched[body];
        gather_touched(touched, retarget, characters[0], &mut self.now, &mut self.locals);
        gather_touched(
            touched,
            retarget,
            characters[1],
            &mut self.now,
            &mut self.second_locals,
        );
        touched.place_pair(
            [&self.locals[..n], &self.second_locals[..n]],
            characters.map(|c| retarget.root_offset(c.root_offset)),
            &mut self.pair_worlds[..n],
            &mut self.pair_positions[..n],
        );
        let turn = DQuatLanes::lanes(characters.map(Character::turn));
        let position = DVec3Lanes::lanes(characters.map(|c| c.position));
        for j in touched.joints() {
            let placed = turn.rotate(self.pair_positions[j]) + position;
            (self.positions[j], self.second_positions[j]) = (placed.lane(0), placed.lane(1));
        }
        let held = [0, 1].map(|k| {
            held[k].map(|h| {
                debug_assert_touched(touched, h);
                (turn * self.pair_worlds[h]).lane(k)
            })
        });
        ([&self.positions[..n], &self.second_positions[..n]], held)
    }

    /// [`Placer::place`] of `character` with other rotations and root offset
    /// (skeleton joints, skeleton scale): its body, position and heading.
    ///
    /// Returns the world position and the world rotation of every body
    /// joint (a joint's is that of the bone ending at it: a part it carries
    /// turns by it about the joint, D5).
    ///
    /// # Panics
    /// As [`Placer::place`]; also if `locals` is not one rotation a skeleton joint.
    pub fn place_with(
        &mut self,
        character: &Character,
        locals: &[DQuat],
        root_offset: DVec3,
        content: &Content,
    ) -> (&[DVec3], &[DQuat]) {
        let skeleton = &self.skeletons[character.body];
        let retarget = &content.bodies[character.body].retarget;
        let n = skeleton.len();
        for (l, q) in self.locals[..n].iter_mut().zip(retarget.gather(locals)) {
            *l = *q;
        }
        engine::pose::joint_positions(
            skeleton,
            &self.locals[..n],
            retarget.root_offset(root_offset),
            &mut self.worlds[..n],
            &mut self.positions[..n],
        );
        let turn = character.turn();
        for (p, w) in self.positions[..n].iter_mut().zip(&mut self.worlds[..n]) {
            *p = turn * *p + character.position;
            *w = turn * *w;
        }
        (&self.positions[..n], &self.worlds[..n])
    }
}

/// The chain of `skeleton`'s joints `ends` and every joint above them, in
/// the skeleton's order.
fn chain_of(skeleton: &Skeleton, ends: impl Iterator<Item = JointId>) -> Chain {
    let mut marked = vec![false; skeleton.len()];
    for mut j in ends {
        marked[j] = true;
        while let Some(p) = skeleton.parent(j) {
            marked[p] = true;
            j = p;
        }
    }
    let order: Vec<JointId> = skeleton.order().iter().copied().filter(|&j| marked[j]).collect();
    Chain::new(skeleton, &order).expect("a parents-first run of the order, with every parent")
}

/// The chain of `held` among a body's `chains` of its blades' joints.
fn held_chain(chains: &[(JointId, Chain)], held: JointId) -> &Chain {
    let (_, chain) = chains
        .iter()
        .find(|(j, _)| *j == held)
        .expect("a joint that carries a blade of the body");
    chain
}

/// The joints a blade of `def` is carried by (once each blade).
fn blade_joints(def: &crate::body::BodyDef) -> impl Iterator<Item = JointId> + '_ {
    def.blades.iter().flatten().map(|b| b.joint)
}

/// The current rotations of `character`'s joints of `touched` (body
/// joints), retargeted from its skeleton's, into `out`; the others are left
/// as they were. `now` is scratch for [`Character::locals_now`].
fn gather_touched(
    touched: &Chain,
    retarget: &engine::Retarget,
    character: &Character,
    now: &mut Vec<DQuat>,
    out: &mut [DQuat],
) {
    gather(touched, retarget, character.locals_now(now), out);
}

/// The rotations `locals` (skeleton joints) of `chain`'s joints (body
/// joints), retargeted, into `out`; the others are left as they were.
fn gather(chain: &Chain, retarget: &engine::Retarget, locals: &[DQuat], out: &mut [DQuat]) {
    for j in chain.joints() {
        out[j] = locals[retarget.map[j]];
    }
}

/// Checks, in debug builds, that `held` is one of the joints of `touched`
/// (else the rotation given for it would be a stale one).
fn debug_assert_touched(touched: &Chain, held: JointId) {
    debug_assert!(
        touched.joints().any(|j| j == held),
        "joint {held} is not one blows meet"
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::World;
    use std::path::Path;

    fn content() -> Content {
        Content::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets")).unwrap()
    }

    #[test]
    fn a_character_at_rest_stands_its_body_where_it_is() {
        let content = content();
        let mut placer = Placer::new(&content);
        let world = World::new(&content, 1).unwrap();
        let mut c = world.characters[1].clone();
        c.locals.iter_mut().for_each(|q| *q = DQuat::IDENTITY);
        (c.alone, c.solved) = (false, None);
        c.root_offset = DVec3::ZERO;
        c.face(std::f64::consts::FRAC_PI_2);
        c.position = DVec3::new(2.0, 0.0, -3.0);
        let (skeleton, placed) = placer.place(&c, &content);
        assert_eq!(placed.len(), skeleton.len());
        for (p, j) in placed.iter().zip(skeleton.joints()) {
            // A quarter turn takes +Z to +X and +X to -Z.
            let want = DVec3::new(2.0 + j.rest.z, j.rest.y, -3.0 - j.rest.x);
            assert!((*p - want).length() < 1e-12, "{}: {p} vs {want}", j.name);
        }
    }

    #[test]
    fn the_joints_blows_meet_are_placed_on_the_bits_of_every_joint() {
        let content = content();
        let mut world = World::crowd(&content, 5, 60).unwrap();
        let mut pilot = crate::autopilot::Autopilot::default();
        let (mut all, mut touched) = (Placer::new(&content), Placer::new(&content));
        // Down to the held joint alone, on a placer of its own (what it
        // holds is the last character's).
        let mut alone = Placer::new(&content);
        let mut last: Option<(Vec<DQuat>, DVec3)> = None;
        let (mut checked, mut held_alone) = (0, 0);
        for tick in 0..240 {
            let input = pilot.input(&world, &content);
            world.step(&content, input);
            if tick % 20 != 19 {
                continue;
            }
            for c in &world.characters {
                let def = &content.bodies[c.body];
                let held = def.blades[c.weapon].map(|b| b.joint);
                let (positions, worlds) = all.place_now(c, &content);
                let (positions, worlds) = (positions.to_vec(), worlds.to_vec());
                let (some, world_held) = touched.place_touched(c, &content, held);
                for k in &def.capsules {
                    for j in [k.joint, k.parent] {
                        assert_eq!(some[j].to_array(), positions[j].to_array(), "joint {j}");
                    }
                }
                if let (Some(h), Some(w)) = (held, world_held) {
                    assert_eq!(some[h].to_array(), positions[h].to_array(), "held {h}");
                    assert_eq!(w.to_array(), worlds[h].to_array(), "held {h}");
                    // Down to the held joint alone: the same bits.
                    let (p, w) = alone.place_held(c, &content, h);
                    assert_eq!(
                        (p.to_array(), w.to_array()),
                        (positions[h].to_array(), worlds[h].to_array()),
                        "held {h} alone"
                    );
                    // With other rotations and root offset (the last
                    // character's): as the whole body placed with them.
                    if let Some((locals, root)) = &last {
                        let (p, w) = alone.place_held_with(c, locals, *root, &content, h);
                        let (positions, worlds) = all.place_with(c, locals, *root, &content);
                        assert_eq!(
                            (p.to_array(), w.to_array()),
                            (positions[h].to_array(), worlds[h].to_array()),
                            "held {h} alone, other rotations"
                        );
                    }
                    held_alone += 1;
                }
                let mut now = Vec::new();
                last = Some((c.locals_now(&mut now).to_vec(), c.root_offset));
                assert_eq!(held.is_some(), world_held.is_some());
                checked += 1;
            }
        }
        assert_eq!(checked, 12 * 60);
        assert!(held_alone > 12 * 50, "{held_alone} held joints placed alone");
        // Two at once, of one body, on the bits of each alone.
        let mut pairs = 0;
        for (a, c) in world.characters.iter().enumerate() {
            let Some(d) = world.characters[a + 1..].iter().find(|d| d.body == c.body) else {
                continue;
            };
            let def = &content.bodies[c.body];
            let held = [c, d].map(|x| content.bodies[x.body].blades[x.weapon].map(|b| b.joint));
            let mut alone = Vec::new();
            for (x, h) in [c, d].into_iter().zip(held) {
                let (p, w) = all.place_touched(x, &content, h);
                alone.push((p.to_vec(), w));
            }
            let (positions, worlds) = touched.place_touched_pair([c, d], &content, held);
            for k in 0..2 {
                for cap in &def.capsules {
                    for j in [cap.joint, cap.parent] {
                        assert_eq!(positions[k][j].to_array(), alone[k].0[j].to_array(), "joint {j}");
                    }
                }
                assert_eq!(worlds[k].map(|q| q.to_array()), alone[k].1.map(|q| q.to_array()));
            }
            pairs += 1;
        }
        assert!(pairs > 40, "{pairs}");
        // Fewer joints than the whole body: the hands' ends and the feet;
        // fewer still down to a held joint.
        let def = &content.bodies[0];
        assert!(
            touched.touched[0].len() < def.own.len(),
            "{}",
            touched.touched[0].len()
        );
        assert!(!touched.held[0].is_empty(), "a blade's joint");
        for (_, chain) in &touched.held[0] {
            assert!(chain.len() < touched.touched[0].len(), "{}", chain.len());
        }
    }
}
