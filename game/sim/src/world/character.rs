//! A character of the arena: its place, layers' tracks (D11), rotations, feet and equipment.
//!
//! Its layers' tracks run over its machine.

use std::sync::Arc;

use engine::transition::Baked;
use engine::{JointId, Transition};
use glam::{DQuat, DVec3};
use rand_chacha::ChaCha8Rng;

use super::{ARMOURS, WEAPONS};

/// Where the current transition's curve comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Curve {
    /// A row of the index table: the paper's linear key frames (D4).
    Row(usize),
    /// Segment `k` of the current state's smooth sequence (D9), from its
    /// pose `k` to the next.
    Segment(usize),
    /// A transition of its own, the track's [`Track::own`], to the pose `to` (D7, D9).
    ///
    /// It starts from the rotations (and, for smooth motion, the velocities)
    /// the character had when it began.
    Own,
}

/// What the current transition is.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// The pose it started from (or the pose being left when interrupted).
    pub from: Arc<str>,
    /// The pose it goes to.
    pub to: Arc<str>,
    /// Its curve.
    pub curve: Curve,
    /// Steps taken, 0..=divisor.
    pub step: u32,
    /// Steps in all (the table row's divisor).
    pub divisor: u32,
    /// Whether the arrival at `to` has been handled.
    pub arrived: bool,
}

/// One layer's cursor over the character's machine (D11).
///
/// The rotations it gives, its state, the pose it is reaching and the
/// transition running. (Laid out in this order: the rotations, which the
/// contact and feet passes read of the body's layer, in the line of its
/// state; its own transition, read only while its curve is [`Curve::Own`],
/// last.)
#[derive(Debug, Clone)]
#[repr(C)]
pub struct Track {
    /// The rotations this layer gives, for every skeleton joint (the upper
    /// layer's count only on its subtree).
    pub locals: Rotations,
    /// Current state of the machine.
    pub state: usize,
    /// Index of the pose being reached in the state's poses.
    pub seq: usize,
    /// The transition running.
    pub motion: Motion,
    /// The root offset this layer gives (skeleton scale; the body's is the
    /// character's).
    pub root_offset: DVec3,
    /// Ticks in the current state (saturating).
    pub ticks: u32,
    /// The track's transition of its own while its curve is [`Curve::Own`].
    ///
    /// Else what was last there, its storage kept so that the next costs no
    /// allocation.
    pub own: Transition,
}

/// A layer's rotations, read as a slice (through `Deref`).
///
/// Either a step of the content's baked steps, read where it lies (no copy:
/// a crowd playing the content's transitions writes none), or rotations
/// written into the layer's own storage through `write` (every joint),
/// which lets go of the step.
#[derive(Clone)]
pub struct Rotations {
    /// The layer's own rotations, read while no step is shown.
    ///
    /// Kept as storage while one is, so that writing again allocates nothing.
    written: Vec<DQuat>,
    /// The baked steps and the step read, while one is.
    shown: Option<(Arc<Baked>, u32)>,
}

impl Rotations {
    /// `joints` identity rotations, written.
    pub(crate) fn identity(joints: usize) -> Rotations {
        Rotations {
            written: vec![DQuat::IDENTITY; joints],
            shown: None,
        }
    }

    /// Becomes step `k` of `baked` (its bits, [`Baked::rotations`], read in
    /// place); returns the step's root offset.
    pub(crate) fn set_step(&mut self, baked: &Arc<Baked>, k: u32) -> DVec3 {
        match &mut self.shown {
            Some((b, step)) if Arc::ptr_eq(b, baked) => *step = k,
            shown => *shown = Some((Arc::clone(baked), k)),
        }
        baked.root(k)
    }

    /// Becomes what `other` is: the same step, or a copy of its rotations.
    pub(crate) fn set_like(&mut self, other: &Rotations) {
        match &other.shown {
            Some((baked, k)) => {
                self.set_step(baked, *k);
            }
            None => self.write().clone_from(&other.written),
        }
    }

    /// The layer's own storage, to write every joint of: it becomes the rotations.
    ///
    /// A step read is let go; what the storage held is stale.
    pub(crate) fn write(&mut self) -> &mut Vec<DQuat> {
        self.shown = None;
        &mut self.written
    }
}

/// The rotations given (not the whole baked transition behind a step).
impl std::fmt::Debug for Rotations {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("Rotations").field(&&**self).finish()
    }
}

impl std::ops::Deref for Rotations {
    type Target = [DQuat];

    fn deref(&self) -> &[DQuat] {
        match &self.shown {
            Some((baked, k)) => baked.rotations(*k),
            None => &self.written,
        }
    }
}

/// Which layer of a character swings a strike, and the pose index its strike is at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Swing {
    /// The upper layer (else the body's).
    pub(super) upper: bool,
    /// The index of the strike pose in the state's poses.
    pub(super) at: usize,
}

impl Swing {
    /// The layer of `c` that swings.
    pub(super) fn track(self, c: &Character) -> &Track {
        if self.upper {
            c.upper.as_deref().expect("an upper swing has its layer")
        } else {
            &c.base
        }
    }

    /// [`Swing::track`], to change.
    pub(super) fn track_mut(self, c: &mut Character) -> &mut Track {
        if self.upper {
            c.upper.as_deref_mut().expect("an upper swing has its layer")
        } else {
            &mut c.base
        }
    }
}

/// What a character keeps of its upper layer and fade while they do not play.
///
/// So starting them again allocates nothing.
///
/// Not state: never hashed, never read but for its storage.
#[derive(Debug, Clone, Default)]
pub(super) struct Spare {
    /// The upper layer's track (its rotations and its own transition).
    pub(crate) track: Option<Box<Track>>,
    /// The fade's rotations.
    pub(crate) fade: Vec<DQuat>,
}

/// The upper layer blending back into the body's motion after its action (D11).
///
/// From the rotations it had, over a few ticks.
#[derive(Debug, Clone, PartialEq)]
pub struct Fade {
    /// The upper layer's rotations when it was released.
    pub from: Vec<DQuat>,
    /// Ticks of the blend done.
    pub step: u32,
}

/// Ticks the upper layer takes to blend back into the body's motion.
pub const FADE_TICKS: u32 = 10;

/// One character of the arena.
///
/// Read its rotations through [`Character::composed`] (the layers composed) and
/// [`Character::current`] or [`Character::locals_now`] (with the legs the feet
/// pass solved).
///
/// Fields are laid out in the order the passes read them (`repr(C)`, checked at
/// compile time): each pass's first, the feet's, the layers', the rest. The
/// upper layer's track and the spare storage, rarely read, are boxed, packing a
/// crowd closer.
#[derive(Debug, Clone)]
#[repr(C)]
pub struct Character {
    /// Position: on the ground, its height following the terrain under it.
    ///
    /// By [`super::terrain::ground_height`], at most [`super::CLIMB`] a tick.
    pub position: DVec3,
    /// Facing, radians about +Y; 0 faces +Z ([`Character::heading`]; set by
    /// [`Character::face`], which keeps its half turn beside it).
    pub(super) heading: f64,
    /// Index of its body in the content.
    pub body: usize,
    /// Index of its machine in the content.
    pub kind: usize,
    /// The layer that swings a strike, if one does, as
    /// [`super::contact::swing`] found it once its layers stepped this tick
    /// (and again wherever the strikes pass changes its layers), for the
    /// strikes pass: stale after it (the decisions change states).
    ///
    /// Not state: what the strikes pass reads of a character that does not
    /// swing, in its first bytes, and its blade (let go if it was kept), so
    /// that it reads nothing else of it (not its layers).
    pub(super) swinging: Option<Swing>,
    /// The sine and cosine of half the heading, the turn every placing of
    /// the body takes ([`Character::turn`]): found where the heading is set,
    /// not at each of the some four placings a tick.
    ///
    /// Not state: the heading's, to the bit.
    pub(super) half_turn: (f64, f64),
    /// Current root offset (skeleton scale).
    pub root_offset: DVec3,
    /// The layers composed (skeleton joints) at its last tick; stale while `alone`.
    ///
    /// Written while a layer played beside the body or faded.
    pub(super) locals: Vec<DQuat>,
    /// Whether the body played alone (no upper layer, no fade) when its layers were last composed.
    ///
    /// One may have started since. The body's rotations are then the composed
    /// ones, not copied into `locals`.
    pub(super) alone: bool,
    /// The feet pass's rotations of the legs' driven joints, over the composed ones.
    ///
    /// A joint and its rotation each: thigh, shin and foot of the left leg,
    /// then the right. They hold from the pass until the next tick composes the
    /// layers again (`None` then, and while the feet are not planted).
    pub(super) solved: Option<[(JointId, DQuat); 6]>,
    /// How far its hip is lowered for a held foot to be in reach, metres.
    pub(super) hip_drop: f64,
    /// The push of a blow it took, metres a tick (dying away).
    pub(super) knock: DVec3,
    /// Ticks since it was last hit (saturating).
    pub(super) since_hit: u32,
    /// Patrol corner it walks to.
    pub(super) waypoint: u32,
    /// Player presses not yet consumed by a decision.
    pub(super) pending: u8,
    /// Its sparring partner.
    pub(super) partner: Option<usize>,
    /// Where it patrols around.
    pub(super) home: DVec3,
    /// Its feet's contacts (D10), left then right.
    pub feet: [Foot; 2],
    /// The body layer: every joint, the gait, whole-body actions.
    pub base: Track,
    /// The upper layer while it plays an action of its own (D11); its
    /// track moves between here and the spare storage as a box.
    pub upper: Option<Box<Track>>,
    /// The upper layer blending back into the body's motion.
    pub(super) fade: Option<Fade>,
    /// Display name.
    pub name: String,
    /// Its own reproducible random stream.
    pub(super) rng: ChaCha8Rng,
    /// Index into [`WEAPONS`].
    pub(super) weapon: usize,
    /// Index into [`ARMOURS`].
    pub(super) armour: usize,
    /// Wears the shield.
    pub(super) shield: bool,
    /// Wears the helmet.
    pub(super) helmet: bool,
    /// The last blow it took.
    pub struck: Option<Struck>,
    /// Its blade in the world at the last tick while a layer swings a strike
    /// (base, tip); `None` while none does.
    pub(super) blade: Option<[DVec3; 2]>,
    /// Ticks it takes to read a partner's strike
    /// ([`crate::machine::Condition::PartnerAttacks`]), its own (drawn at the
    /// start from its stream).
    pub(super) reaction: u32,
    /// Storage of the layers that do not play.
    pub(super) spare: Box<Spare>,
}

// The layout the passes rely on, checked at compile time: the fields in
// their order (a change of order, or of `repr(C)`, fails here) and the size
// of a character on x86-64, where the crowd is measured (a growth fails
// here: a crowd's walk over its characters is measured in their bytes).
const _: () = {
    use std::mem::offset_of;
    let order = [
        offset_of!(Character, position),
        offset_of!(Character, heading),
        offset_of!(Character, body),
        offset_of!(Character, kind),
        offset_of!(Character, swinging),
        offset_of!(Character, half_turn),
        offset_of!(Character, root_offset),
        offset_of!(Character, locals),
        offset_of!(Character, alone),
        offset_of!(Character, solved),
        offset_of!(Character, hip_drop),
        offset_of!(Character, knock),
        offset_of!(Character, since_hit),
        offset_of!(Character, waypoint),
        offset_of!(Character, pending),
        offset_of!(Character, partner),
        offset_of!(Character, home),
        offset_of!(Character, feet),
        offset_of!(Character, base),
        offset_of!(Character, upper),
        offset_of!(Character, fade),
        offset_of!(Character, name),
        offset_of!(Character, rng),
        offset_of!(Character, weapon),
        offset_of!(Character, armour),
        offset_of!(Character, shield),
        offset_of!(Character, helmet),
        offset_of!(Character, struck),
        offset_of!(Character, blade),
        offset_of!(Character, reaction),
        offset_of!(Character, spare),
    ];
    let mut k = 1;
    while k < order.len() {
        assert!(
            order[k - 1] < order[k],
            "Character's fields are out of their order"
        );
        k += 1;
    }
    #[cfg(target_arch = "x86_64")]
    assert!(std::mem::size_of::<Character>() == SIZE, "Character changed size");
};

/// The sine and cosine of half of `heading`, as `DQuat::from_rotation_y` finds them.
pub(super) fn half_turn(heading: f64) -> (f64, f64) {
    libm::sincos(heading * 0.5)
}

/// The turn about +Y of the sine and cosine `half` of half an angle, as
/// `DQuat::from_rotation_y` builds it.
fn turn_of((s, c): (f64, f64)) -> DQuat {
    DQuat::from_xyzw(0.0, s, 0.0, c)
}

/// A character's size in bytes on x86-64.
#[cfg(target_arch = "x86_64")]
const SIZE: usize = 1744;

impl Character {
    /// Its facing, radians about +Y; 0 faces +Z.
    #[must_use]
    pub fn heading(&self) -> f64 {
        self.heading
    }

    /// Faces it `heading` radians about +Y.
    pub(super) fn face(&mut self, heading: f64) {
        self.heading = heading;
        self.half_turn = half_turn(heading);
    }

    /// Its heading's turn about +Y, `DQuat::from_rotation_y(heading)` to the bit.
    #[must_use]
    pub(super) fn turn(&self) -> DQuat {
        let turn = turn_of(self.half_turn);
        debug_assert_eq!(
            turn.to_array().map(f64::to_bits),
            DQuat::from_rotation_y(self.heading).to_array().map(f64::to_bits),
            "the heading was set past `face`"
        );
        turn
    }

    /// The layers composed at its last tick (skeleton joints), before the feet pass.
    ///
    /// The body's rotations while it played alone.
    #[must_use]
    pub fn composed(&self) -> &[DQuat] {
        if self.alone {
            &self.base.locals
        } else {
            &self.locals
        }
    }

    /// Its current local rotation of skeleton joint `j`.
    ///
    /// The layers composed, or the feet pass's where it solved the legs (the
    /// last it solved of the joint).
    ///
    /// # Panics
    /// If `j` is not a joint of the skeleton.
    #[must_use]
    pub fn current(&self, j: JointId) -> DQuat {
        let solved = self.solved.iter().flatten().rev().find(|&&(k, _)| k == j);
        solved.map_or(self.composed()[j], |&(_, q)| q)
    }

    /// Its current local rotations ([`Character::current`] of every joint).
    ///
    /// The layers composed where the feet pass solved nothing, else written
    /// into `scratch`.
    pub fn locals_now<'a>(&'a self, scratch: &'a mut Vec<DQuat>) -> &'a [DQuat] {
        if self.solved.is_none() {
            return self.composed();
        }
        scratch.clear();
        scratch.extend((0..self.composed().len()).map(|j| self.current(j)));
        scratch
    }

    /// Makes its current rotations the composed ones themselves.
    ///
    /// The same rotations, written into its own storage, so that what starts
    /// from the composed rotations starts from the current ones.
    pub(crate) fn settle_solved(&mut self) {
        if self.solved.is_none() {
            return;
        }
        for j in 0..self.locals.len() {
            let q = self.current(j);
            self.locals[j] = q;
        }
        self.solved = None;
        self.alone = false;
    }

    /// The weapon it holds (a label of [`WEAPONS`]).
    #[must_use]
    pub fn weapon(&self) -> &'static str {
        WEAPONS[self.weapon]
    }

    /// The armour it wears (a label of [`ARMOURS`]; `none` for none).
    #[must_use]
    pub fn armour(&self) -> &'static str {
        ARMOURS[self.armour]
    }

    /// The labels of the parts it wears.
    #[must_use]
    pub fn wears(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        self.wears_into(&mut v);
        v
    }

    /// [`wears`](Self::wears) into `out`, which it clears first: no
    /// allocation once `out` has held four labels.
    pub fn wears_into(&self, out: &mut Vec<&'static str>) {
        out.clear();
        out.push(WEAPONS[self.weapon]);
        if ARMOURS[self.armour] != "none" {
            out.push(ARMOURS[self.armour]);
        }
        if self.shield {
            out.push("shield");
        }
        if self.helmet {
            out.push("helmet");
        }
    }
}

/// How a blow ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Blow {
    /// It landed: a clean hit.
    Landed,
    /// The one struck blocked it.
    Blocked,
}

/// The last blow a character took: how it ended, the tick, who struck, where.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Struck {
    /// Landed or blocked.
    pub blow: Blow,
    /// The tick it came at.
    pub tick: u64,
    /// The character who struck.
    pub by: usize,
    /// Where the blade met it (its tip, stopped there), world metres.
    pub at: DVec3,
}

/// One contact point's lock.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Lock {
    /// Where it is held, world metres (meaningful while `weight > 0`).
    pub point: DVec3,
    /// 0 (free) to 1 (held).
    pub weight: f64,
    /// Whether it is in contact (its weight rising or full).
    pub held: bool,
}

/// A foot's contacts: heel (ankle) and toe.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Foot {
    /// The ankle's lock.
    pub ankle: Lock,
    /// The toe's lock.
    pub toe: Lock,
    /// The animated (before this pass) ankle and toe of the last tick.
    pub last: [DVec3; 2],
    /// The character's position at the last pass.
    pub last_body: DVec3,
    /// Whether `last` holds a tick (false until the first pass).
    pub seen: bool,
    /// Ticks into a step (0: not stepping).
    pub step: u32,
    /// Where the step started (the ankle, world).
    pub step_from: DVec3,
}

#[cfg(test)]
mod tests {
    use std::num::NonZeroU32;

    use engine::{Pose, Skeleton};

    use super::*;

    fn baked(to: &str) -> Arc<Baked> {
        let rest = Skeleton::parse("rest.pts", b"j1 - 0 0 0\nj2 j1 0 1 0\n").unwrap();
        let to = Skeleton::parse("to.pts", to.as_bytes()).unwrap();
        let tr = Transition::between(
            &Pose::rest(&rest),
            &Pose::from_skeleton(&rest, &to).unwrap(),
            NonZeroU32::new(4).unwrap(),
        );
        Arc::new(Baked::new(&tr, 100).unwrap())
    }

    #[test]
    fn a_half_turn_is_the_turn_of_its_heading_to_the_bit() {
        use rand::{RngExt, SeedableRng};
        use std::f64::consts::{FRAC_PI_2, PI};
        let mut rng = ChaCha8Rng::seed_from_u64(32);
        let edges = [
            0.0,
            -0.0,
            PI,
            -PI,
            FRAC_PI_2,
            -FRAC_PI_2,
            1e300,
            f64::NAN,
            f64::INFINITY,
        ];
        let random = (0..10_000).map(|_| rng.random_range(-7.0..7.0));
        let bits = |q: DQuat| q.to_array().map(f64::to_bits);
        for h in edges.into_iter().chain(random) {
            let turn = turn_of(half_turn(h));
            assert_eq!(bits(turn), bits(DQuat::from_rotation_y(h)), "heading {h}");
        }
    }

    #[test]
    fn rotations_read_the_step_shown_until_written() {
        let (a, b) = (
            baked("j1 - 0 0 0\nj2 j1 1 0 0\n"),
            baked("j1 - 0 0 0\nj2 j1 0 0 1\n"),
        );
        let mut r = Rotations::identity(2);
        assert_eq!(*r, [DQuat::IDENTITY; 2]);
        assert_eq!(r.set_step(&a, 2), a.root(2));
        assert_eq!(*r, *a.rotations(2));
        assert_ne!(*r, [DQuat::IDENTITY; 2], "a step of a turn");
        r.set_step(&a, 9);
        assert_eq!(*r, *a.rotations(4), "past the divisor, the end");
        r.set_step(&b, 1);
        assert_eq!(*r, *b.rotations(1));
        // Written, the storage is read again: every joint written.
        let q = DQuat::from_rotation_x(0.3);
        r.write().copy_from_slice(&[q, q]);
        assert_eq!(*r, [q, q]);
        r.set_step(&b, 3);
        assert_eq!(*r, *b.rotations(3));
        let clone = r.clone();
        assert_eq!(*clone, *b.rotations(3));
    }
}
