//! The world: a fixed 60 Hz tick over the arena's characters, pure in (state, input).
//!
//! It is deterministic and knows nothing of wgpu or windows; the game copies a
//! snapshot of it each tick for its renderer.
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
mod character;
pub mod combat;
pub mod contact;
mod decide;
mod grid;
pub mod hash;
mod layers;
mod locomotion;
mod moves;
mod placed;
pub mod plant;
mod pool;
mod spawn;
pub mod terrain;
mod tick;

pub use character::{Blow, Character, Curve, FADE_TICKS, Fade, Foot, Lock, Motion, Rotations, Struck, Track};
pub use placed::Placer;
pub use terrain::ground_height;

use std::num::NonZeroUsize;

use crate::content::Content;
use crate::input::TickInput;

/// Simulation ticks per second.
pub const TICK_HZ: u32 = 60;
pub use crate::body::{ARMOURS, WEAPONS};
/// Distance under which the player counts as near, metres.
pub const NEAR: f64 = 4.0;
/// How fast a character's height follows the terrain under it, metres a tick.
///
/// A step of 8 cm in four ticks; the feet pass holds the soles.
pub const CLIMB: f64 = 0.02;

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
    /// Smooth motion (D9), which the player toggles.
    ///
    /// States marked smooth play their sequences and every change of state
    /// carries the velocity; else every motion is the paper's linear form (D4,
    /// D7).
    pub smooth: bool,
    /// Planted feet (D10): held feet and legs solved to them. The player
    /// toggles it.
    pub plant: bool,
    /// Whether the arena's fence and pillars hold the characters (the
    /// demo's arena); a benchmark's crowd stands on open ground.
    pub fenced: bool,
    /// The bouts being fought.
    pub bouts: Vec<combat::Bout>,
    /// Whether the characters the player does not drive read their
    /// partners' blows (block a strike they see coming, counter an open
    /// one: [`crate::machine::Condition::PartnerAttacks`] and
    /// [`crate::machine::Condition::PartnerOpen`]); off, neither holds, to
    /// measure what reading decides.
    pub reactions: bool,
    /// Ground speeds (metres per tick at skeleton scale) of walk and run.
    speeds: (f64, f64),
    /// Threads for the passes that split the characters between them.
    ///
    /// Those passes step each character's layers and plant its feet
    /// (reading only itself), find the pairs the separation pushes (summed
    /// in the pairs' order), and test every blade against the bodies near
    /// it at the start of the blades pass (the pushes that follow are in
    /// character order); the decisions run on them too, in runs of
    /// neighbours, those linked by partnership to another run after them
    /// (`world::moves`). Any count gives the same bits. Not state: neither
    /// hashed nor recorded. The helper threads
    /// are started at the first tick that asks for them and kept (between
    /// a tick's passes they watch for the next a while before they sleep:
    /// `world::pool`); no tick
    /// allocates after that (nor on one thread, once the separation's
    /// scratch has held the most pairs that push at once: four a character
    /// from the start).
    pub threads: NonZeroUsize,
    /// The helper threads of [`World::threads`] (not state).
    pool: pool::Helpers,
    /// The separation pass's scratch (no state: rebuilt every tick).
    apart: apart::Apart,
    /// The decisions' velocities (scratch).
    velocities: layers::Velocities,
    /// The decisions pass's scratch.
    moves: moves::Scratch,
    /// Places bodies for the contact pass (scratch).
    placer: Placer,
    /// The contact pass's scratch.
    contact: contact::Scratch,
}

/// Errors building the world from content that lacks what the arena needs.
///
/// Displayed `PATH:0: the arena needs WHAT, which is missing`, with the file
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

    /// The state hash of [`hash::state_hash`].
    #[must_use]
    pub fn state_hash(&self) -> u64 {
        hash::state_hash(self)
    }
}
