//! The world: a fixed 60 Hz tick over the arena's characters, pure in
//! (state, input) and deterministic. It knows nothing of wgpu or windows;
//! the game copies a snapshot of it each tick for its renderer.
//!
//! Each tick ([`World::step`], in `tick.rs`): input (the player's
//! [`TickInput`]), AI (state machines choosing their next transition
//! through the index table, `motion.rs`), animation (every character steps
//! its current transition by one, D4, from the reference coordinates), and
//! motion over the ground at the stride of its gait (`locomotion.rs`). Who
//! stands where at tick 0 is `spawn.rs`. Where a character's joints stand
//! in the world, on its body's own skeleton, and the ground under them, is
//! `placed.rs`; blows and bouts are `combat.rs`, the fence and pillars
//! `arena.rs`.

mod apart;
pub mod arena;
pub mod combat;
pub mod feet;
mod locomotion;
mod motion;
mod placed;
mod spawn;
pub mod terrain;
mod tick;

pub use placed::Placer;
pub use terrain::ground_height;

use std::num::NonZeroUsize;
use std::sync::Arc;

use engine::transition::Baked;
use engine::{JointId, Transition};
use glam::{DQuat, DVec3};
use rand_chacha::ChaCha8Rng;

use crate::content::Content;
use crate::input::TickInput;

/// Simulation ticks per second.
pub const TICK_HZ: u32 = 60;
/// The weapons a character cycles through (part labels).
pub const WEAPONS: [&str; 3] = ["sword", "axe", "mace"];
/// The armours a character cycles through (part labels; "none" wears none).
pub const ARMOURS: [&str; 3] = ["plate", "tunic", "none"];
/// Distance under which the player counts as near, metres.
pub const NEAR: f64 = 4.0;
/// How fast a character's height follows the terrain under it, metres a
/// tick (a step of 8 cm in four ticks; the feet pass holds the soles).
pub const CLIMB: f64 = 0.02;

/// Where the current transition's curve comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Curve {
    /// A row of the index table: the paper's linear key frames (D4).
    Row(usize),
    /// Segment `k` of the current state's smooth sequence (D9), from its
    /// pose `k` to the next.
    Segment(usize),
    /// A transition of its own, the track's [`Track::own`]: from the
    /// rotations (and, for smooth motion, the velocities) the character
    /// had when it began, to the pose `to` (D7, D9).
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

/// One layer's cursor over the character's machine (D11): its state, the
/// pose it is reaching, the transition running and the rotations it gives.
/// (Laid out in this order: its own transition, read only while its curve
/// is [`Curve::Own`], last.)
#[derive(Debug, Clone)]
#[repr(C)]
pub struct Track {
    /// Current state of the machine.
    pub state: usize,
    /// Index of the pose being reached in the state's poses.
    pub seq: usize,
    /// The transition running.
    pub motion: Motion,
    /// The rotations this layer gives, for every skeleton joint (the upper
    /// layer's count only on its subtree).
    pub locals: Rotations,
    /// The root offset this layer gives (skeleton scale; the body's is the
    /// character's).
    pub root_offset: DVec3,
    /// Ticks in the current state (saturating).
    pub ticks: u32,
    /// The track's transition of its own while its curve is
    /// [`Curve::Own`]; else what was last there, its storage kept so that
    /// the next costs no allocation.
    pub own: Transition,
}

/// A layer's rotations: a step of the content's baked steps shown where it
/// lies (no copy: a crowd playing the content's transitions writes none),
/// or rotations written into the layer's own storage. Read as a slice
/// (through `Deref`); written only through `write` (every joint), which
/// lets go of a step shown.
#[derive(Clone)]
pub struct Rotations {
    /// The layer's own rotations, read while no step is shown (and kept as
    /// storage while one is, so that writing again allocates nothing).
    written: Vec<DQuat>,
    /// The baked steps and the step shown.
    shown: Option<(Arc<Baked>, u32)>,
}

impl Rotations {
    /// `joints` identity rotations, written.
    fn identity(joints: usize) -> Rotations {
        Rotations {
            written: vec![DQuat::IDENTITY; joints],
            shown: None,
        }
    }

    /// Shows step `k` of `baked` (its bits, [`Baked::rotations`]),
    /// returning the step's root offset.
    fn show(&mut self, baked: &Arc<Baked>, k: u32) -> DVec3 {
        match &mut self.shown {
            Some((b, step)) if Arc::ptr_eq(b, baked) => *step = k,
            shown => *shown = Some((Arc::clone(baked), k)),
        }
        baked.root(k)
    }

    /// Gives what `other` gives: the step it shows, shown too, or its
    /// rotations copied.
    fn show_as(&mut self, other: &Rotations) {
        match &other.shown {
            Some((baked, k)) => {
                self.show(baked, *k);
            }
            None => self.write().clone_from(&other.written),
        }
    }

    /// The layer's own storage to write all of, which becomes what it
    /// gives (a step shown is let go; what the storage held before is
    /// stale, so a writer writes every joint).
    fn write(&mut self) -> &mut Vec<DQuat> {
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

/// What a character keeps of its upper layer and of its fade while they do
/// not play, so that starting them again allocates nothing: the track (its
/// rotations and its own transition) and the fade's rotations. Not state:
/// never hashed, never read but for its storage.
#[derive(Debug, Clone, Default)]
struct Spare {
    track: Option<Box<Track>>,
    fade: Vec<DQuat>,
}

/// The upper layer blending back into the body's motion after its action
/// (D11): from the rotations it had, over a few ticks.
#[derive(Debug, Clone, PartialEq)]
pub struct Fade {
    /// The upper layer's rotations when it was released.
    pub from: Vec<DQuat>,
    /// Ticks of the blend done.
    pub step: u32,
}

/// Ticks the upper layer takes to blend back into the body's motion.
pub const FADE_TICKS: u32 = 10;

/// One character of the arena. (Its fields are laid out in this order,
/// those every pass reads first, the feet's next, the layers', then the
/// rest: the passes read a few neighbouring cache lines of each; the upper
/// layer's track, which plays in a few of a crowd's ticks, and the spare
/// storage, read only when a layer starts or ends, are boxed, so a crowd's
/// characters lie closer together.)
#[derive(Debug, Clone)]
#[repr(C)]
pub struct Character {
    /// Position: on the ground, its height following the terrain under
    /// it ([`terrain::ground_height`], at most [`CLIMB`] a tick).
    pub position: DVec3,
    /// Facing, radians about +Y; 0 faces +Z.
    pub heading: f64,
    /// Index of its body in the content.
    pub body: usize,
    /// Index of its machine in the content.
    pub kind: usize,
    /// Current root offset (skeleton scale).
    pub root_offset: DVec3,
    /// The layers composed (skeleton joints) at its last tick, while a layer
    /// played beside the body or faded; while the body played alone
    /// ([`Character::alone`]) the body's own rotations stand for them and
    /// these are stale. Read through [`Character::composed`]; its current
    /// local rotations are those with [`Character::solved`] over them
    /// ([`Character::locals_now`]).
    pub locals: Vec<DQuat>,
    /// Whether the body played alone when its layers were last composed
    /// (no upper layer, no fade; one may have started since): the layers
    /// composed are then the body's rotations themselves, not copied.
    pub alone: bool,
    /// The feet pass's rotations of the legs' driven joints (a joint and
    /// its rotation, thigh, shin and foot of the left leg then the right),
    /// over [`Character::locals`] from the pass until the next tick
    /// composes the layers again (`None` then, and while the feet are not
    /// planted).
    pub solved: Option<[(JointId, DQuat); 6]>,
    /// How far its hip is lowered for a held foot to be in reach, metres.
    pub drop: f64,
    /// The push of a blow it took, metres a tick (dying away).
    pub knock: DVec3,
    /// Ticks since it was last hit (saturating).
    pub since_hit: u32,
    /// Patrol corner it walks to.
    pub waypoint: u32,
    /// Player presses not yet consumed by a decision.
    pub pending: u8,
    /// Its sparring partner.
    pub partner: Option<usize>,
    /// Where it patrols around.
    pub home: DVec3,
    /// Its feet's contacts (D10), left then right.
    pub feet: [feet::Foot; 2],
    /// The body layer: every joint, the gait, whole-body actions.
    pub base: Track,
    /// The upper layer while it plays an action of its own (D11); its
    /// track moves between here and the spare storage as a box.
    pub upper: Option<Box<Track>>,
    /// The upper layer blending back into the body's motion.
    pub fade: Option<Fade>,
    /// Display name.
    pub name: String,
    /// Its own reproducible random stream.
    pub rng: ChaCha8Rng,
    /// Index into [`WEAPONS`].
    pub weapon: usize,
    /// Index into [`ARMOURS`].
    pub armour: usize,
    /// Wears the shield.
    pub shield: bool,
    /// Wears the helmet.
    pub helmet: bool,
    /// The last blow it took.
    pub struck: Option<combat::Struck>,
    /// Storage of the layers that do not play.
    spare: Box<Spare>,
}

impl Character {
    /// The layers composed at its last tick (skeleton joints): the body's
    /// rotations while it played alone, else [`Character::locals`].
    #[must_use]
    pub fn composed(&self) -> &[DQuat] {
        if self.alone {
            &self.base.locals
        } else {
            &self.locals
        }
    }

    /// Its current local rotations (skeleton joints): the layers composed
    /// ([`Character::composed`]), or where the feet pass solved the legs, a
    /// copy with [`Character::solved`] over it, written into `scratch`.
    pub fn locals_now<'a>(&'a self, scratch: &'a mut Vec<DQuat>) -> &'a [DQuat] {
        let Some(solved) = &self.solved else {
            return self.composed();
        };
        scratch.clear();
        scratch.extend_from_slice(self.composed());
        for &(j, q) in solved {
            scratch[j] = q;
        }
        scratch
    }

    /// Makes its current rotations [`Character::locals`] themselves (the
    /// same rotations): the body's copied there if it played alone, the
    /// solved legs, if any, written over them.
    fn settle_solved(&mut self) {
        if let Some(solved) = self.solved.take() {
            if self.alone {
                self.locals.copy_from_slice(&self.base.locals);
                self.alone = false;
            }
            for (j, q) in solved {
                self.locals[j] = q;
            }
        }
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

/// The arena: every character, the tick, the player's last input.
#[derive(Debug, Clone)]
pub struct World {
    /// The seed it started from.
    pub seed: u64,
    /// Ticks simulated.
    pub tick: u64,
    /// The characters; the player is index 0.
    pub characters: Vec<Character>,
    /// The player's input of the last tick.
    pub input: TickInput,
    /// Smooth motion (D9): states marked smooth play their sequences and
    /// every change of state carries the velocity; else every motion is
    /// the paper's linear form (D4, D7). The player toggles it.
    pub smooth: bool,
    /// Planted feet (D10): held feet and legs solved to them. The player
    /// toggles it.
    pub plant: bool,
    /// Whether the arena's fence and pillars hold the characters (the
    /// demo's arena); a benchmark's crowd stands on open ground.
    pub fenced: bool,
    /// The bouts being fought.
    pub bouts: Vec<combat::Bout>,
    /// Ground speeds (metres per tick at skeleton scale) of walk and run.
    speeds: (f64, f64),
    /// Threads for the passes in which each character reads only itself
    /// and the content (stepping its layers, planting its feet): any count
    /// gives the same bits. Not state: neither hashed nor recorded. The
    /// helper threads are started every tick, which allocates; one thread
    /// allocates nothing (once the separation's scratch has held the most
    /// pairs that push at once: four a character from the start).
    pub threads: NonZeroUsize,
    /// The separation pass's scratch (no state: rebuilt every tick).
    apart: apart::Apart,
    /// The decisions' velocities (scratch).
    velocities: motion::Velocities,
    /// The effects of this tick's arrivals (scratch).
    strikes: Vec<(usize, crate::machine::Effect)>,
}

/// Errors building the world from content that lacks what the arena needs,
/// displayed `PATH:0: the arena needs WHAT, which is missing` with the file
/// that would hold it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}:0: the arena needs {what}, which is missing", path.display())]
pub struct MissingContent {
    /// The file that would hold it, under the content's folder.
    pub path: std::path::PathBuf,
    /// What is missing: `the machine 'patrol'`, `a row rest -> idle_a`...
    pub what: String,
}

impl MissingContent {
    /// `what`, which would be in `file` under `content`'s folder.
    pub(crate) fn new(content: &Content, file: impl AsRef<std::path::Path>, what: String) -> MissingContent {
        MissingContent {
            path: content.root.join(file),
            what,
        }
    }
}

impl World {
    /// The body layer's state name of character `i`.
    #[must_use]
    pub fn state_name<'c>(&self, i: usize, content: &'c Content) -> &'c str {
        let c = &self.characters[i];
        &content.machines[c.kind].states[c.base.state].name
    }

    /// The upper layer's state name of character `i`, while it plays one.
    #[must_use]
    pub fn upper_state_name<'c>(&self, i: usize, content: &'c Content) -> Option<&'c str> {
        let c = &self.characters[i];
        c.upper
            .as_ref()
            .map(|u| content.machines[c.kind].states[u.state].name.as_str())
    }

    /// The state hash of [`crate::hash::state_hash`].
    #[must_use]
    pub fn state_hash(&self) -> u64 {
        crate::hash::state_hash(self)
    }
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
    fn rotations_read_the_step_shown_until_written() {
        let (a, b) = (
            baked("j1 - 0 0 0\nj2 j1 1 0 0\n"),
            baked("j1 - 0 0 0\nj2 j1 0 0 1\n"),
        );
        let mut r = Rotations::identity(2);
        assert_eq!(*r, [DQuat::IDENTITY; 2]);
        assert_eq!(r.show(&a, 2), a.root(2));
        assert_eq!(*r, *a.rotations(2));
        assert_ne!(*r, [DQuat::IDENTITY; 2], "a step of a turn");
        r.show(&a, 9);
        assert_eq!(*r, *a.rotations(4), "past the divisor, the end");
        r.show(&b, 1);
        assert_eq!(*r, *b.rotations(1));
        // Written, the storage is read again: every joint written.
        let q = DQuat::from_rotation_x(0.3);
        r.write().copy_from_slice(&[q, q]);
        assert_eq!(*r, [q, q]);
        r.show(&b, 3);
        assert_eq!(*r, *b.rotations(3));
        let clone = r.clone();
        assert_eq!(*clone, *b.rotations(3));
    }
}
